//! Multi-span Euler–Bernoulli beam bridges: Hermite cubic finite elements with
//! consistent mass, elastic or rigid supports, a mass-normalized modal basis, and
//! static flexibility (modal and FE). Model notes §2.
//!
//! Conventions: `x` in m from the left end of the deck; the vertical displacement `y`
//! is positive **up**; modes are normalized so that φᵀMφ = 1 (units of φ: kg^-1/2).
//! A bending moment `M = EI·y''` is positive when it sags the beam.

use std::fmt;
use std::sync::Arc;

use crate::error::VbiError;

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
            Self::Linear { start, end } => f
                .debug_struct("Linear")
                .field("start", start)
                .field("end", end)
                .finish(),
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
                flexural_rigidity: start.flexural_rigidity
                    + t * (end.flexural_rigidity - start.flexural_rigidity),
                mass_per_length: start.mass_per_length
                    + t * (end.mass_per_length - start.mass_per_length),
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
#[derive(Debug, Clone)]
pub struct Bridge {
    spec_spans: Vec<f64>,
    // Filled by the implementation.
    #[allow(dead_code)]
    inner: (),
}

impl Bridge {
    /// Build the FE model, solve the eigenproblem, normalize and keep `spec.modes` modes.
    pub fn build(spec: &BridgeSpec) -> Result<Bridge, VbiError> {
        let _ = spec;
        todo!("bridge helper")
    }

    /// Total deck length, m.
    pub fn length(&self) -> f64 {
        self.spec_spans.iter().sum()
    }

    /// Support positions, m.
    pub fn support_positions(&self) -> Vec<f64> {
        todo!()
    }

    /// Number of kept modes.
    pub fn mode_count(&self) -> usize {
        todo!()
    }

    /// Angular frequencies ωᵢ of the kept modes, rad/s, ascending.
    pub fn angular_frequencies(&self) -> &[f64] {
        todo!()
    }

    /// Damping ratio ζᵢ of each kept mode.
    pub fn damping_ratios(&self) -> &[f64] {
        todo!()
    }

    /// Number of free FE degrees of freedom (after rigid supports are removed).
    pub fn fe_dof_count(&self) -> usize {
        todo!()
    }

    /// φᵢ(x) of every kept mode into `out` (len = mode_count). Zero off the deck.
    pub fn mode_values(&self, x: f64, out: &mut [f64]) {
        let _ = (x, out);
        todo!()
    }

    /// φᵢ'(x), 1/m · kg^-1/2. Zero off the deck.
    pub fn mode_slopes(&self, x: f64, out: &mut [f64]) {
        let _ = (x, out);
        todo!()
    }

    /// φᵢ''(x). Zero off the deck.
    pub fn mode_curvatures(&self, x: f64, out: &mut [f64]) {
        let _ = (x, out);
        todo!()
    }

    /// Section properties at `x`.
    pub fn section_at(&self, x: f64) -> SectionProperties {
        let _ = x;
        todo!()
    }

    /// Downward static deflection at `probe` (m) per unit downward force (N) at
    /// `load_at`, from the kept modes: Σ φᵢ(probe)φᵢ(load_at)/ωᵢ². Zero if `load_at`
    /// is off the deck.
    pub fn modal_static_deflection(&self, probe: f64, load_at: f64) -> f64 {
        let _ = (probe, load_at);
        todo!()
    }

    /// Sagging static moment at `probe` (N·m per N) per unit downward force at
    /// `load_at`, from the kept modes: −EI(probe)·Σ φᵢ''(probe)φᵢ(load_at)/ωᵢ².
    pub fn modal_static_moment(&self, probe: f64, load_at: f64) -> f64 {
        let _ = (probe, load_at);
        todo!()
    }

    /// Downward static deflection at `probe` per unit downward force at `load_at`
    /// from the full FE stiffness (no modal truncation).
    pub fn fe_static_deflection(&self, probe: f64, load_at: f64) -> f64 {
        let _ = (probe, load_at);
        todo!()
    }

    /// Sagging static moment at `probe` per unit downward force at `load_at` from
    /// the full FE model.
    pub fn fe_static_moment(&self, probe: f64, load_at: f64) -> f64 {
        let _ = (probe, load_at);
        todo!()
    }
}
