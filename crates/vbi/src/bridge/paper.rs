//! The paper's three bridges (Yin et al. 2010, §4; model notes §2) as ready specs.
//!
//! Each uses 20 elements per span and the default Rayleigh damping (ζ = 0.02 at modes
//! 1 and 2); change the returned fields as needed.

use std::sync::Arc;

use super::{BridgeSpec, DampingModel, SectionProperties, SectionVariation, Segment, Support};

/// Example 1: one 30 m span, m = 1.5e4 kg/m, EI = 2e11 × 0.048 = 9.6e9 N·m², 3 modes,
/// on elastomeric bearings of `bearing_stiffness` N/m at both ends (the paper gives no
/// value: the model notes take 1e9 N/m as default, 1e8 N/m as the soft case);
/// `None` gives rigid supports.
pub fn example1_spec(bearing_stiffness: Option<f64>) -> BridgeSpec {
    let support = Support { vertical_stiffness: bearing_stiffness, rotational_stiffness: None };
    BridgeSpec {
        spans: vec![30.0],
        segments: vec![Segment {
            from: 0.0,
            to: 30.0,
            section: SectionVariation::Uniform(SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 }),
        }],
        supports: vec![support; 2],
        elements_per_span: 20,
        modes: 3,
        damping: DampingModel::default(),
    }
}

/// Example 2: three 20 m spans, ρA = 1000 kg/m, EI = 1.96e9 N·m² in the side spans and
/// 3.92e9 N·m² in the centre span, rigid supports, 4 modes.
pub fn example2_spec() -> BridgeSpec {
    let section =
        |ei: f64| SectionVariation::Uniform(SectionProperties { flexural_rigidity: ei, mass_per_length: 1000.0 });
    BridgeSpec {
        spans: vec![20.0; 3],
        segments: vec![
            Segment { from: 0.0, to: 20.0, section: section(1.96e9) },
            Segment { from: 20.0, to: 40.0, section: section(3.92e9) },
            Segment { from: 40.0, to: 60.0, section: section(1.96e9) },
        ],
        supports: vec![Support::default(); 4],
        elements_per_span: 20,
        modes: 4,
        damping: DampingModel::default(),
    }
}

/// Depth of the Example 3 stand-in deck at `x`, m: 1.0 m, rising to 1.8 m over the
/// interior supports x_s = 24 m and 56 m as d = 1.0 + 0.8·(1 − |x − x_s|/6.4)² within
/// 6.4 m of them (model notes §2; the paper's Fig. 11 geometry is not available).
pub fn example3_depth(x: f64) -> f64 {
    [24.0, 56.0]
        .iter()
        .map(|&xs: &f64| {
            let r = (x - xs).abs() / 6.4;
            if r <= 1.0 { 0.8 * (1.0 - r) * (1.0 - r) } else { 0.0 }
        })
        .fold(1.0, |d, bump| d + bump)
}

/// Section of the Example 3 stand-in at `x`: a solid rectangle 4.0 m wide of depth
/// [`example3_depth`], E = 3e10 N/m², ρ = 2400 kg/m³ (EI = E·b·d³/12, m = ρ·b·d).
pub fn example3_section(x: f64) -> SectionProperties {
    let (e, rho, b) = (3e10, 2400.0, 4.0);
    let d = example3_depth(x);
    SectionProperties { flexural_rigidity: e * b * d * d * d / 12.0, mass_per_length: rho * b * d }
}

/// Example 3 **stand-in** (model notes §2): a three-span continuous haunched deck,
/// spans 24/32/24 m, section [`example3_section`] as a `Function` law, rigid supports,
/// 4 modes.
pub fn example3_spec() -> BridgeSpec {
    BridgeSpec {
        spans: vec![24.0, 32.0, 24.0],
        segments: vec![Segment {
            from: 0.0,
            to: 80.0,
            section: SectionVariation::Function(Arc::new(example3_section)),
        }],
        supports: vec![Support::default(); 4],
        elements_per_span: 20,
        modes: 4,
        damping: DampingModel::default(),
    }
}
