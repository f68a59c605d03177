//! Multi-span Euler–Bernoulli beam bridges: Hermite cubic finite elements with
//! consistent mass, elastic or rigid supports, a mass-normalized modal basis, and
//! static flexibility (modal and FE). Model notes §2.
//!
//! Conventions: `x` in m from the left end of the deck; the vertical displacement `y`
//! is positive **up**; modes are normalized so that φᵀMφ = 1 (units of φ: kg^-1/2).
//! A bending moment `M = EI·y''` is positive when it sags the beam.

use std::fmt;
use std::sync::{Arc, OnceLock};

use nalgebra::DMatrix;

use crate::error::VbiError;

pub mod banded;
mod budget;
mod eigen;
mod element;
mod equilibrium;
mod fe;
mod mesh;
pub mod paper;
mod statics;

use banded::{BandedCholesky, SymBanded};
pub use equilibrium::DeckEquilibrium;

use element::{shape_curvatures, shape_slopes, shape_values};

/// Flexural rigidity and mass per length at one point of the deck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProperties {
    /// Flexural rigidity EI, N·m².
    pub flexural_rigidity: f64,
    /// Mass per unit length m, kg/m.
    pub mass_per_length: f64,
}

/// How section properties vary over one segment.
#[derive(Clone)]
pub enum SectionVariation {
    /// Constant properties.
    Uniform(SectionProperties),
    /// Linear variation of EI and m between the segment's ends.
    Linear {
        /// Properties at the segment's start (`from`).
        start: SectionProperties,
        /// Properties at the segment's end (`to`).
        end: SectionProperties,
    },
    /// Any law of the absolute position `x` (m); it is sampled at the Gauss points of
    /// each element. Used for the haunched deck of the paper's Example 3.
    Function(Arc<dyn Fn(f64) -> SectionProperties + Send + Sync>),
}

impl fmt::Debug for SectionVariation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Uniform(p) => f.debug_tuple("Uniform").field(p).finish(),
            Self::Linear { start, end } => f.debug_struct("Linear").field("start", start).field("end", end).finish(),
            Self::Function(_) => f.write_str("Function(..)"),
        }
    }
}

impl SectionVariation {
    /// Properties at `t` ∈ [0, 1] along a segment whose absolute position is `x`.
    pub fn at(&self, t: f64, x: f64) -> SectionProperties {
        match self {
            Self::Uniform(p) => *p,
            Self::Linear { start, end } => SectionProperties {
                flexural_rigidity: start.flexural_rigidity + t * (end.flexural_rigidity - start.flexural_rigidity),
                mass_per_length: start.mass_per_length + t * (end.mass_per_length - start.mass_per_length),
            },
            Self::Function(f) => f(x),
        }
    }
}

/// A stretch of deck `[from, to]` (m) with its section law.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Start, m from the left end.
    pub from: f64,
    /// End, m from the left end.
    pub to: f64,
    /// Section law over the segment.
    pub section: SectionVariation,
}

/// One support (there are `spans + 1` of them, left to right).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Support {
    /// Vertical spring stiffness, N/m; `None` is a rigid support (default).
    pub vertical_stiffness: Option<f64>,
    /// Rotational spring stiffness, N·m/rad; `None` is a free rotation (default).
    pub rotational_stiffness: Option<f64>,
}

/// Bridge damping.
#[derive(Debug, Clone, PartialEq)]
pub enum DampingModel {
    /// Rayleigh damping C = αM + βK fitted to `ratio` at modes 1 and 2 (the paper's
    /// "Rayleigh type"; default ratio 0.02). With one mode, it is that mode's ratio.
    Rayleigh {
        /// Damping ratio at modes 1 and 2, dimensionless (default 0.02).
        ratio: f64,
    },
    /// A modal damping ratio: one value for every mode, or one per mode.
    Modal {
        /// Ratios, dimensionless; one value applies to all modes.
        ratios: Vec<f64>,
    },
}

impl Default for DampingModel {
    fn default() -> Self {
        Self::Rayleigh { ratio: 0.02 }
    }
}

/// Everything needed to build a bridge.
#[derive(Debug, Clone)]
pub struct BridgeSpec {
    /// Span lengths, m, left to right.
    pub spans: Vec<f64>,
    /// Section segments; together they cover `[0, total length]` without gap or overlap.
    pub segments: Vec<Segment>,
    /// Supports, `spans.len() + 1` of them, left to right.
    pub supports: Vec<Support>,
    /// Number of finite elements in each span (default 20).
    pub elements_per_span: usize,
    /// Number of modes kept (default 3 for one span, 4 otherwise at the scenario level).
    pub modes: usize,
    /// Damping law.
    pub damping: DampingModel,
}

/// A built bridge: FE matrices, modal basis and static flexibility.
///
/// Mesh: a node at every support, `elements_per_span` equal elements (length h) per
/// span, and a node at every segment boundary inside a span. A boundary closer than h/4
/// to a regular interior node moves that node instead of adding a tiny element (which
/// would only inflate the top of the spectrum); no element is then shorter than h/4
/// unless a boundary lies that close to a support or to another boundary. Element
/// matrices use 6-point Gauss–Legendre quadrature of EI(x) and m(x). Rigid supports
/// remove the w DOF; springs add to the diagonal of K.
///
/// Modes: dense M = LLᵀ reduction and symmetric QR (nalgebra), polished by one step of
/// shifted subspace iteration; sorted ascending; φᵀMφ = 1; the largest nodal w (the
/// leftmost of peaks equal within 1e-6) is positive; every kept mode's residual is
/// checked ([`Bridge::eigen_residuals`]). Above [`DENSE_EIGEN_MAX_DOFS`] free DOFs the
/// matrices stay banded and the kept modes come from shift-invert Lanczos on the banded
/// factor of K, finished by a Rayleigh–Ritz step with K and M ([`EigenSolver`]). The static flexibility K⁻¹ is formed once at
/// build for a dense bridge, so each static query costs O(1); a banded bridge solves
/// for the column of K⁻¹ at each probe DOF once (O(n)), then answers in O(1).
///
/// Evaluation: φ, φ', φ'' at any `x` by Hermite interpolation on the element holding `x`
/// (`x = L` belongs to the last element), zero off the deck `[0, L]`. At an interior
/// node, where the FE curvature jumps, curvatures and moments are the mean of both sides.
#[derive(Clone)]
pub struct Bridge {
    spec_spans: Vec<f64>,
    /// Node positions, m, ascending; first 0, last the deck length.
    nodes: Vec<f64>,
    /// Segment index of each element.
    element_segment: Vec<usize>,
    /// Sorted section segments.
    segments: Vec<Segment>,
    /// Support positions, m.
    support_positions: Vec<f64>,
    /// The supports as specified, left to right.
    supports: Vec<Support>,
    /// Node index of each support.
    support_nodes: Vec<usize>,
    /// Global DOF (2·node + {0: w, 1: θ}) → free DOF.
    dof_map: Vec<Option<usize>>,
    /// Free-DOF stiffness, consistent mass and static flexibility.
    matrices: FeMatrices,
    /// Kept mass-normalized shapes, one column per mode, free DOFs.
    shapes: DMatrix<f64>,
    /// Nodal mode values laid out `[(node·modes + mode)·2 + {0: w, 1: θ}]`.
    nodal: Vec<f64>,
    omegas: Vec<f64>,
    omega_squared: Vec<f64>,
    damping_ratios: Vec<f64>,
    rayleigh: Option<(f64, f64)>,
    residuals: Vec<f64>,
}

/// Which eigensolver [`Bridge::build_with_solver`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EigenSolver {
    /// Dense up to [`DENSE_EIGEN_MAX_DOFS`] free DOFs (every paper example), banded
    /// above (default).
    #[default]
    Auto,
    /// Dense M = LLᵀ reduction and symmetric QR of the whole n×n problem, polished by
    /// one subspace step: O(n³) time, O(n²) memory. The cross-check of the banded path.
    Dense,
    /// Banded factor of K and shift-invert Lanczos for the kept modes only (inverse
    /// subspace iteration if Lanczos has not converged within max(4·modes, modes + 100)
    /// vectors): O(n·b) per Lanczos vector plus O(n·j) to reorthogonalize the j-th,
    /// O(n·(b + m)) memory (b = 3, m ≤ max(4·modes, modes + 100) vectors).
    Banded,
}

/// Largest free-DOF count that [`EigenSolver::Auto`] solves densely. Measured for 8
/// modes of uniform viaducts (release build, one loaded core): dense 1.8 ms / banded
/// 0.4 ms at 79 DOFs, 39 ms / 0.8 ms at 196, 165 ms / 3 ms at 391, 1.06 s / 4 ms at 781.
/// Up to here the dense solve stays below ≈40 ms, and it keeps the outputs of every
/// bridge of this size exactly what they were before the banded solver existed (the
/// paper's examples have 42, 118 and 158 free DOFs).
pub const DENSE_EIGEN_MAX_DOFS: usize = 200;

/// The FE matrices kept by a [`Bridge`], dense or banded.
#[derive(Clone)]
enum FeMatrices {
    /// Small models: dense K, M and K⁻¹ (each static query costs O(1)).
    Dense { stiffness: DMatrix<f64>, mass: DMatrix<f64>, flexibility: DMatrix<f64> },
    /// Large models: banded K, M and the factor of K; dense copies only on request, and
    /// the columns of K⁻¹ at the DOFs a static query asks for, computed once each.
    Banded {
        stiffness: SymBanded,
        mass: SymBanded,
        factor: BandedCholesky,
        dense: OnceLock<(DMatrix<f64>, DMatrix<f64>)>,
        flexibility_columns: Vec<OnceLock<Box<[f64]>>>,
    },
}

impl FeMatrices {
    fn dense(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        match self {
            Self::Dense { stiffness, mass, .. } => (stiffness, mass),
            Self::Banded { stiffness, mass, dense, .. } => {
                let (k, m) = dense.get_or_init(|| (stiffness.to_dense(), mass.to_dense()));
                (k, m)
            }
        }
    }

    fn dof_count(&self) -> usize {
        match self {
            Self::Dense { stiffness, .. } => stiffness.nrows(),
            Self::Banded { stiffness, .. } => stiffness.dim(),
        }
    }

    /// K⁻¹·b in place (free DOFs), with one step of iterative refinement: the
    /// reactions sum to the loads to ≈ 1e-12 instead of the ≈ cond(K)·ε of a plain solve.
    fn solve_in_place(&self, b: &mut [f64]) {
        let rhs = b.to_vec();
        let apply = |x: &mut [f64]| match self {
            Self::Dense { flexibility, .. } => {
                let y: Vec<f64> =
                    (0..x.len()).map(|i| (0..x.len()).map(|j| flexibility[(i, j)] * x[j]).sum()).collect();
                x.copy_from_slice(&y);
            }
            Self::Banded { factor, .. } => factor.solve_in_place(x),
        };
        apply(b);
        let mut residual = vec![0.0; b.len()];
        match self {
            Self::Dense { stiffness, .. } => {
                for (i, r) in residual.iter_mut().enumerate() {
                    *r = rhs[i] - (0..b.len()).map(|j| stiffness[(i, j)] * b[j]).sum::<f64>();
                }
            }
            Self::Banded { stiffness, .. } => {
                stiffness.mul_vec(b, &mut residual);
                for (r, f) in residual.iter_mut().zip(&rhs) {
                    *r = f - *r;
                }
            }
        }
        apply(&mut residual);
        for (x, d) in b.iter_mut().zip(&residual) {
            *x += d;
        }
    }

    /// Entry (i, j) of K⁻¹, m/N (or rad/(N·m), m/(N·m), rad/N).
    #[inline]
    fn flexibility(&self, i: usize, j: usize) -> f64 {
        match self {
            Self::Dense { flexibility, .. } => flexibility[(i, j)],
            Self::Banded { factor, flexibility_columns, .. } => {
                let column = flexibility_columns[i].get_or_init(|| {
                    let mut e = vec![0.0; factor.dim()];
                    e[i] = 1.0;
                    factor.solve_in_place(&mut e);
                    e.into_boxed_slice()
                });
                column[j]
            }
        }
    }
}

impl Bridge {
    /// Feed what a step plan depends on (the mesh, the nodal mode values, the
    /// frequencies and the damping) to `hasher`, bit for bit. A bridge cannot change
    /// after [`Bridge::build`], so this is its identity for [`crate::model::Model::fingerprint`].
    pub(crate) fn hash_modal(&self, hasher: &mut impl std::hash::Hasher) {
        for values in [&self.spec_spans, &self.nodes, &self.nodal, &self.omegas, &self.damping_ratios] {
            hasher.write_usize(values.len());
            for v in values.iter() {
                hasher.write_u64(v.to_bits());
            }
        }
    }
}

impl fmt::Debug for Bridge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The FE matrices are summarized: a model's debug print stays readable.
        f.debug_struct("Bridge")
            .field("spans", &self.spec_spans)
            .field("segments", &self.segments)
            .field("nodes", &self.nodes.len())
            .field("free_dofs", &self.fe_dof_count())
            .field("angular_frequencies", &self.omegas)
            .field("damping_ratios", &self.damping_ratios)
            .field("eigen_residuals", &self.residuals)
            .finish_non_exhaustive()
    }
}

/// Where a deck position falls in the mesh.
#[derive(Debug, Clone, Copy)]
struct Location {
    element: usize,
    xi: f64,
    h: f64,
    /// `x` is exactly an interior node: the element on its left also touches it.
    at_interior_node: bool,
}

impl Bridge {
    /// Build the FE model, solve the eigenproblem, normalize and keep `spec.modes` modes.
    ///
    /// # Errors
    /// [`VbiError::Bridge`] for an inconsistent spec (spans, segments that do not tile
    /// `[0, L]` within 1e-9·L, non-positive or non-finite EI, m or spring stiffness,
    /// wrong support count, zero elements or modes, more modes than free DOFs, damping
    /// ratios outside [0, 1) or a modal list of the wrong length), for a mechanism
    /// (supports that leave a rigid-body motion) and for an eigen-solution that fails
    /// its residual check; [`VbiError::NotPositiveDefinite`] if the mass matrix is not.
    pub fn build(spec: &BridgeSpec) -> Result<Bridge, VbiError> {
        Self::build_with_solver(spec, EigenSolver::Auto)
    }

    /// [`Bridge::build`] with a chosen eigensolver (the dense one is the cross-check
    /// of the banded one in the tests).
    ///
    /// # Errors
    /// As [`Bridge::build`]; the banded solver also fails if its iteration does not
    /// converge.
    pub fn build_with_solver(spec: &BridgeSpec, solver: EigenSolver) -> Result<Bridge, VbiError> {
        let mesh = mesh::validate_and_mesh(spec)?;
        let asm = fe::assemble(&mesh, &spec.supports)?;
        let free = asm.stiffness.dim();
        if spec.modes > free {
            return Err(VbiError::TooManyModes { requested: spec.modes, free });
        }
        let dense = match solver {
            EigenSolver::Auto => free <= DENSE_EIGEN_MAX_DOFS,
            EigenSolver::Dense => true,
            EigenSolver::Banded => false,
        };
        let (matrices, modes) = if dense {
            let (stiffness, mass) = (asm.stiffness.to_dense(), asm.mass.to_dense());
            let flexibility = fe::factor_stiffness(&stiffness)?.inverse();
            let view = fe::DenseMatrices { dof_map: &asm.dof_map, stiffness: &stiffness, mass: &mass };
            let modes = fe::solve_modes(&view, mesh.nodes.len(), spec.modes)?;
            (FeMatrices::Dense { stiffness, mass, flexibility }, modes)
        } else {
            let factor = fe::factor_banded_stiffness(&asm.stiffness)?;
            let modes = eigen::solve_modes_banded(&asm, &factor, mesh.nodes.len(), spec.modes)?;
            let matrices = FeMatrices::Banded {
                stiffness: asm.stiffness.clone(),
                mass: asm.mass.clone(),
                factor,
                dense: OnceLock::new(),
                flexibility_columns: (0..free).map(|_| OnceLock::new()).collect(),
            };
            (matrices, modes)
        };
        let omegas: Vec<f64> = modes.omega_squared.iter().map(|w2| w2.sqrt()).collect();
        let (damping_ratios, rayleigh) = damping_ratios(&spec.damping, &omegas);

        let count = spec.modes;
        let mut nodal = vec![0.0; mesh.nodes.len() * count * 2];
        for node in 0..mesh.nodes.len() {
            for c in 0..2 {
                if let Some(d) = asm.dof_map[2 * node + c] {
                    for i in 0..count {
                        nodal[(node * count + i) * 2 + c] = modes.shapes[(d, i)];
                    }
                }
            }
        }
        Ok(Bridge {
            spec_spans: spec.spans.clone(),
            nodes: mesh.nodes,
            element_segment: mesh.element_segment,
            segments: mesh.segments,
            support_positions: mesh.support_positions,
            supports: spec.supports.clone(),
            support_nodes: mesh.support_nodes,
            dof_map: asm.dof_map,
            matrices,
            shapes: modes.shapes,
            nodal,
            omegas,
            omega_squared: modes.omega_squared,
            damping_ratios,
            rayleigh,
            residuals: modes.residuals,
        })
    }

    /// Total deck length, m.
    pub fn length(&self) -> f64 {
        self.spec_spans.iter().sum()
    }

    /// Support positions, m.
    pub fn support_positions(&self) -> Vec<f64> {
        self.support_positions.clone()
    }

    /// Number of kept modes.
    pub fn mode_count(&self) -> usize {
        self.omegas.len()
    }

    /// Angular frequencies ωᵢ of the kept modes, rad/s, ascending.
    pub fn angular_frequencies(&self) -> &[f64] {
        &self.omegas
    }

    /// Damping ratio ζᵢ of each kept mode.
    pub fn damping_ratios(&self) -> &[f64] {
        &self.damping_ratios
    }

    /// Number of free FE degrees of freedom (after rigid supports are removed).
    pub fn fe_dof_count(&self) -> usize {
        self.matrices.dof_count()
    }

    /// Rayleigh coefficients (α in 1/s, β in s) of C = αM + βK when the damping is
    /// Rayleigh; `None` for modal damping.
    pub fn rayleigh_coefficients(&self) -> Option<(f64, f64)> {
        self.rayleigh
    }

    /// Free-DOF FE stiffness matrix K (N/m, N, N·m blocks), DOFs ordered node by node
    /// (w then θ) with the w of rigid supports removed.
    ///
    /// A bridge solved with the banded solver forms this dense copy (n² values) on the
    /// first call; [`Bridge::banded_stiffness`] is the O(n) form.
    pub fn stiffness_matrix(&self) -> &DMatrix<f64> {
        self.matrices.dense().0
    }

    /// K in banded storage (half-bandwidth 3), same ordering as
    /// [`Bridge::stiffness_matrix`].
    pub fn banded_stiffness(&self) -> SymBanded {
        match &self.matrices {
            FeMatrices::Dense { stiffness, .. } => SymBanded::from_dense_lower(stiffness, 3),
            FeMatrices::Banded { stiffness, .. } => stiffness.clone(),
        }
    }

    /// M in banded storage, same ordering as [`Bridge::mass_matrix`].
    pub fn banded_mass(&self) -> SymBanded {
        match &self.matrices {
            FeMatrices::Dense { mass, .. } => SymBanded::from_dense_lower(mass, 3),
            FeMatrices::Banded { mass, .. } => mass.clone(),
        }
    }

    /// Free-DOF consistent mass matrix M (kg, kg·m, kg·m²), same ordering as
    /// [`Bridge::stiffness_matrix`].
    ///
    /// Formed on the first call for a banded bridge, as [`Bridge::stiffness_matrix`].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        self.matrices.dense().1
    }

    /// Kept mass-normalized mode shapes over the free DOFs, one column per mode
    /// (ΦᵀMΦ = I, ΦᵀKΦ = diag ωᵢ²).
    pub fn fe_mode_shapes(&self) -> &DMatrix<f64> {
        &self.shapes
    }

    /// FE node positions, m, ascending.
    pub fn node_positions(&self) -> &[f64] {
        &self.nodes
    }

    /// Relative eigen-residual ‖Kφ − ω²Mφ‖/(ω²‖Mφ‖) of each kept mode. The build fails
    /// above 1e-6 plus 100 times the rounding level of evaluating Kφ (≈ 1e-11 for 20
    /// elements per span, growing as the fourth power of the mesh density).
    pub fn eigen_residuals(&self) -> &[f64] {
        &self.residuals
    }

    fn locate(&self, x: f64) -> Option<Location> {
        let last = *self.nodes.last()?;
        if !(x >= 0.0 && x <= last) {
            return None;
        }
        let elements = self.nodes.len() - 1;
        let element = self.nodes.partition_point(|&p| p <= x).saturating_sub(1).min(elements - 1);
        let x0 = self.nodes[element];
        let h = self.nodes[element + 1] - x0;
        let offset = x - x0;
        Some(Location { element, xi: (offset / h).clamp(0.0, 1.0), h, at_interior_node: offset == 0.0 && element > 0 })
    }

    /// Σ_k weights[k]·(nodal DOF k of `element`) for mode `mode`.
    #[inline]
    fn combine(&self, element: usize, weights: &[f64; 4], mode: usize) -> f64 {
        let count = self.omegas.len();
        let a = (element * count + mode) * 2;
        let b = ((element + 1) * count + mode) * 2;
        weights[0] * self.nodal[a]
            + weights[1] * self.nodal[a + 1]
            + weights[2] * self.nodal[b]
            + weights[3] * self.nodal[b + 1]
    }

    /// Writes one interpolated value per mode; entries of `out` beyond the mode count
    /// are zeroed, and modes beyond `out.len()` are skipped.
    fn fill(&self, x: f64, out: &mut [f64], shape: fn(f64, f64) -> [f64; 4]) {
        out.fill(0.0);
        if let Some(loc) = self.locate(x) {
            let w = shape(loc.xi, loc.h);
            for (i, o) in out.iter_mut().enumerate().take(self.omegas.len()) {
                *o = self.combine(loc.element, &w, i);
            }
        }
    }

    /// φᵢ(x) of every kept mode into `out` (len = mode_count). Zero off the deck.
    ///
    /// Allocation-free: a binary search for the element and one Hermite combination
    /// per mode.
    pub fn mode_values(&self, x: f64, out: &mut [f64]) {
        self.fill(x, out, shape_values);
    }

    /// φᵢ'(x), 1/m · kg^-1/2. Zero off the deck.
    pub fn mode_slopes(&self, x: f64, out: &mut [f64]) {
        self.fill(x, out, shape_slopes);
    }

    /// φᵢ''(x). Zero off the deck.
    pub fn mode_curvatures(&self, x: f64, out: &mut [f64]) {
        self.fill(x, out, shape_curvatures);
        if let Some(loc) = self.locate(x).filter(|l| l.at_interior_node) {
            let left = loc.element - 1;
            let w = shape_curvatures(1.0, self.nodes[loc.element] - self.nodes[left]);
            for (i, o) in out.iter_mut().enumerate().take(self.omegas.len()) {
                *o = 0.5 * (*o + self.combine(left, &w, i));
            }
        }
    }

    fn segment_index(&self, x: f64) -> usize {
        self.segments.partition_point(|s| s.from <= x).saturating_sub(1)
    }

    fn section_in_segment(&self, segment: usize, x: f64) -> SectionProperties {
        let s = &self.segments[segment];
        let t = ((x - s.from) / (s.to - s.from)).clamp(0.0, 1.0);
        s.section.at(t, x)
    }

    /// Section properties at `x` (clamped to the deck; at a segment boundary, the
    /// segment on the right).
    pub fn section_at(&self, x: f64) -> SectionProperties {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, self.length()) };
        self.section_in_segment(self.segment_index(x), x)
    }

    /// EI of `element` at `x`, N·m².
    fn element_rigidity(&self, element: usize, x: f64) -> f64 {
        self.section_in_segment(self.element_segment[element], x).flexural_rigidity
    }

    /// Calls `f(element, EI·N''(x) weights, side weight)` for the element holding `x`,
    /// or for both elements (weight ½ each) at an interior node.
    fn moment_weights(&self, loc: Location, x: f64, mut f: impl FnMut(usize, [f64; 4], f64)) {
        let scaled = |element: usize, xi: f64, h: f64| {
            let ei = self.element_rigidity(element, x);
            shape_curvatures(xi, h).map(|b| ei * b)
        };
        if loc.at_interior_node {
            let left = loc.element - 1;
            let h_left = self.nodes[loc.element] - self.nodes[left];
            f(left, scaled(left, 1.0, h_left), 0.5);
            f(loc.element, scaled(loc.element, loc.xi, loc.h), 0.5);
        } else {
            f(loc.element, scaled(loc.element, loc.xi, loc.h), 1.0);
        }
    }
}

/// Damping ratio of every kept mode and, for Rayleigh damping, (α, β).
fn damping_ratios(damping: &DampingModel, omegas: &[f64]) -> (Vec<f64>, Option<(f64, f64)>) {
    match damping {
        DampingModel::Rayleigh { ratio } => {
            let zeta = *ratio;
            if omegas.len() < 2 {
                // One mode: C = αM with α = 2ζω₁ gives exactly ζ₁ = ζ.
                let alpha = 2.0 * zeta * omegas[0];
                return (vec![zeta], Some((alpha, 0.0)));
            }
            let (w1, w2) = (omegas[0], omegas[1]);
            let alpha = 2.0 * zeta * w1 * w2 / (w1 + w2);
            let beta = 2.0 * zeta / (w1 + w2);
            let ratios = omegas.iter().map(|&w| alpha / (2.0 * w) + beta * w / 2.0).collect();
            (ratios, Some((alpha, beta)))
        }
        DampingModel::Modal { ratios } => {
            let values = if ratios.len() == 1 { vec![ratios[0]; omegas.len()] } else { ratios.clone() };
            (values, None)
        }
    }
}
