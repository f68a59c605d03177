//! The equilibrium of the deck as a whole: the vertical support reactions per unit load
//! and the integrals of the deck's inertia, from which the recorder builds the reactions
//! and the shear force at the probes (docs/shear-and-reactions.md).
//!
//! Method (the mode-acceleration method: Williams 1945; Craig & Kurdila, *Fundamentals
//! of Structural Dynamics*, 2nd ed. 2006, §14.4): at each instant the deck is in static
//! equilibrium under the wheel forces, the deck couples and its d'Alembert inertia load
//! −m·ÿ(x), ÿ = Σ φᵢ(x)·ξ̈ᵢ from the kept modes. The reactions are the full FE model's
//! static reactions under these loads: for a rigid support, the nodal force balance
//! K·u − f at its constrained DOF; for an elastic bearing, −k_b·w at the bearing, with
//! u = K⁻¹f the static solution. They are linear in the loads, so each support carries
//! one vector of reaction weights over the nodal loads, computed once.
//!
//! Why not the modal displacements: K·Φξ at a support converges slowly with the number
//! of modes (it is a third derivative of the truncated shape), and with elastic bearings
//! k_b·(Φξ)(x_b) misses the static part of the truncated modes; neither balances the
//! loads. The static solution under the actual loads does, exactly: the rigid-body
//! translation e (w = 1, θ = 0) is exact in the Hermite basis, so eᵀK = 0 away from the
//! bearing springs and Σ R = eᵀ(−f) = Σ P + ∫ m·ÿ dx. For a statically determinate deck
//! (one span on two supports) the reactions are those of rigid-body equilibrium, whatever
//! the mesh or the modes.
//!
//! The bridge's damping is taken as internal (material) damping: it acts through the
//! same internal forces as the stiffness, so it never enters a reaction.

use super::Bridge;
use super::element::{element_matrices, gauss_points_unit, shape_slopes, shape_values};

/// Vertical support reactions per unit load, and per unit modal acceleration, from the
/// static equilibrium of the full FE deck (module docs). Built by
/// [`Bridge::deck_equilibrium`].
///
/// Signs: a reaction is positive **up** (a support pushing the deck up); a force is
/// positive **down** (as the contact forces), a couple counter-clockwise with x to the
/// right and y up (as [`Bridge::modal_static_displacement_under_couple`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DeckEquilibrium {
    /// FE node positions, m.
    nodes: Vec<f64>,
    /// Support positions, m, left to right.
    support_positions: Vec<f64>,
    /// `[support][global DOF 2·node + {0: w, 1: θ}]`: upward reaction per unit upward
    /// nodal load (N/N on w, N/(N·m) on θ).
    weights: Vec<Vec<f64>>,
    /// `[support][mode]`: upward reaction per unit modal acceleration ξ̈ᵢ, i.e. under
    /// the deck's d'Alembert load −m·φᵢ (N per kg^½·m/s²).
    modal_inertia: Vec<Vec<f64>>,
}

impl DeckEquilibrium {
    /// Support positions, m, left to right (the order of the bridge spec's supports).
    pub fn support_positions(&self) -> &[f64] {
        &self.support_positions
    }

    /// Number of supports.
    pub fn support_count(&self) -> usize {
        self.support_positions.len()
    }

    /// (element, ξ, h) of `x`, or `None` off the deck (as [`Bridge`]'s own location).
    fn locate(&self, x: f64) -> Option<(usize, f64, f64)> {
        let last = *self.nodes.last()?;
        if !(x >= 0.0 && x <= last) {
            return None;
        }
        let elements = self.nodes.len() - 1;
        let element = self.nodes.partition_point(|&p| p <= x).saturating_sub(1).min(elements - 1);
        let h = self.nodes[element + 1] - self.nodes[element];
        Some((element, ((x - self.nodes[element]) / h).clamp(0.0, 1.0), h))
    }

    fn weighted(&self, support: usize, x: f64, shape: fn(f64, f64) -> [f64; 4]) -> f64 {
        let Some((element, xi, h)) = self.locate(x) else { return 0.0 };
        let w = &self.weights[support][2 * element..2 * element + 4];
        shape(xi, h).iter().zip(w).map(|(n, g)| n * g).sum()
    }

    /// Upward reaction of support `support` per unit **downward** force at `x` (N/N):
    /// its static influence line. Zero off the deck.
    pub fn reaction_per_force(&self, support: usize, x: f64) -> f64 {
        -self.weighted(support, x, shape_values)
    }

    /// Upward reaction of support `support` per unit counter-clockwise couple at `x`
    /// (N per N·m; the couple's nodal load is N′(x)). Zero off the deck.
    pub fn reaction_per_couple(&self, support: usize, x: f64) -> f64 {
        self.weighted(support, x, shape_slopes)
    }

    /// Upward reaction of support `support` per unit modal acceleration of each kept
    /// mode (the deck's inertia load −m·φᵢ·ξ̈ᵢ), N per kg^½·m/s².
    pub fn reaction_per_modal_acceleration(&self, support: usize) -> &[f64] {
        &self.modal_inertia[support]
    }
}

impl Bridge {
    /// Consistent element stiffness and mass of `element`, exactly as the assembly
    /// forms them.
    fn element_matrices_of(&self, element: usize) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let (x0, h) = (self.nodes[element], self.nodes[element + 1] - self.nodes[element]);
        element_matrices(h, |xi| {
            let p = self.element_section(element, x0 + xi * h);
            (p.flexural_rigidity, p.mass_per_length)
        })
    }

    /// Section of `element` at `x`, as the assembly samples it.
    fn element_section(&self, element: usize, x: f64) -> super::SectionProperties {
        let segment = &self.segments[self.element_segment[element]];
        let t = ((x - segment.from) / (segment.to - segment.from)).clamp(0.0, 1.0);
        segment.section.at(t, x)
    }

    /// Nodal values `[w₁, θ₁, w₂, θ₂]` of mode `mode` on `element`.
    fn element_mode(&self, element: usize, mode: usize) -> [f64; 4] {
        let count = self.omegas.len();
        let a = (element * count + mode) * 2;
        let b = ((element + 1) * count + mode) * 2;
        [self.nodal[a], self.nodal[a + 1], self.nodal[b], self.nodal[b + 1]]
    }

    /// The reaction weights of every support and their response to the modal inertia
    /// loads (module docs). Costs one static solve per support.
    pub fn deck_equilibrium(&self) -> DeckEquilibrium {
        let nodes = self.nodes.len();
        let globals = 2 * nodes;
        let free = self.fe_dof_count();
        let elements: Vec<_> = (0..nodes - 1).map(|e| self.element_matrices_of(e)).collect();
        let mut weights = Vec::with_capacity(self.supports.len());
        for (support, &node) in self.supports.iter().zip(&self.support_nodes) {
            let mut b = vec![0.0; free];
            let mut w = vec![0.0; globals];
            match self.dof_map[2 * node] {
                None => {
                    // R_c = K_cf·K⁻¹·f_f − f_c: the column of the full K at the
                    // constrained w, on the free DOFs of the elements that touch it.
                    for (e, local) in [(node.wrapping_sub(1), 2), (node, 0)] {
                        let Some((ke, _)) = elements.get(e) else { continue };
                        for (k, row) in ke.iter().enumerate() {
                            if let Some(d) = self.dof_map[2 * e + k] {
                                b[d] += row[local];
                            }
                        }
                    }
                    self.matrices.solve_in_place(&mut b);
                    for (g, slot) in w.iter_mut().enumerate() {
                        if let Some(d) = self.dof_map[g] {
                            *slot = b[d];
                        }
                    }
                    w[2 * node] = -1.0;
                }
                Some(d) => {
                    // R = −k_b·w_b, w_b = (K⁻¹f)_b.
                    let k = support.vertical_stiffness.unwrap_or(0.0);
                    b[d] = 1.0;
                    self.matrices.solve_in_place(&mut b);
                    for (g, slot) in w.iter_mut().enumerate() {
                        if let Some(d) = self.dof_map[g] {
                            *slot = -k * b[d];
                        }
                    }
                }
            }
            weights.push(w);
        }
        // The consistent inertia load of each mode, M̄·φ̄ᵢ over every DOF (the rows of
        // the constrained DOFs included: that load goes straight into the support).
        let modes = self.omegas.len();
        let mut inertia = vec![vec![0.0; globals]; modes];
        for (e, (_, me)) in elements.iter().enumerate() {
            for (i, load) in inertia.iter_mut().enumerate() {
                let phi = self.element_mode(e, i);
                for (k, row) in me.iter().enumerate() {
                    load[2 * e + k] += row.iter().zip(&phi).map(|(m, p)| m * p).sum::<f64>();
                }
            }
        }
        let modal_inertia = weights
            .iter()
            .map(|w| inertia.iter().map(|load| -w.iter().zip(load).map(|(g, f)| g * f).sum::<f64>()).collect())
            .collect();
        DeckEquilibrium {
            nodes: self.nodes.clone(),
            support_positions: self.support_positions.clone(),
            weights,
            modal_inertia,
        }
    }

    /// ∫₀ˣ m(x′)·φᵢ(x′) dx′ of every kept mode into `out` (kg^½), by the 6-point Gauss
    /// rule of the element matrices on each element (and on the part of the element
    /// that holds `x`); `x` is clamped to the deck. Times ξ̈ᵢ, it is the upward inertia
    /// force m·ÿ of the deck left of `x`, N.
    pub fn modal_mass_integral(&self, x: f64, out: &mut [f64]) {
        out.fill(0.0);
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, self.length()) };
        for e in 0..self.nodes.len() - 1 {
            let (x0, x1) = (self.nodes[e], self.nodes[e + 1]);
            if x0 >= x {
                break;
            }
            let (h, part) = (x1 - x0, x1.min(x) - x0);
            for (t, weight) in gauss_points_unit() {
                let xi = t * part / h;
                let m = self.element_section(e, x0 + xi * h).mass_per_length;
                let n = shape_values(xi, h);
                for (i, o) in out.iter_mut().enumerate().take(self.omegas.len()) {
                    let phi = self.element_mode(e, i);
                    *o += weight * part * m * n.iter().zip(&phi).map(|(a, b)| a * b).sum::<f64>();
                }
            }
        }
    }
}
