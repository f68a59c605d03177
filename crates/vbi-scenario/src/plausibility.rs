//! The plausibility findings of the numerics ([`vbi::analysis::plausibility`]) worded as
//! warnings that name the key and the likely unit mistake.

use vbi::analysis::plausibility::{
    Finding, MAX_ACCELERATION_G, MAX_DEFLECTION_PER_SPAN, MAX_ELEVATION, MAX_FIRST_FREQUENCY, MAX_TYRE_DEFLECTION,
    MIN_FIRST_FREQUENCY,
};

use crate::ScenarioSpec;

/// The numbers of `[bridge]` that set its stiffness and mass, as written (the uniform
/// deck's keys and each segment's), for the unit hints.
fn bridge_numbers(source: &str) -> Vec<(String, f64)> {
    let Ok(doc) = source.parse::<toml::Table>() else { return Vec::new() };
    let Some(bridge) = doc.get("bridge").and_then(|b| b.as_table()) else { return Vec::new() };
    let first = |v: &toml::Value| match v {
        toml::Value::Array(a) => a.first().and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64))),
        other => other.as_float().or_else(|| other.as_integer().map(|i| i as f64)),
    };
    let mut out = Vec::new();
    let mut table = |t: &toml::Table, prefix: &str| {
        for key in ["E", "I", "mass_per_length", "flexural_rigidity", "density"] {
            if let Some(x) = t.get(key).and_then(first) {
                out.push((format!("{prefix}{key}"), x));
            }
        }
    };
    table(bridge, "bridge.");
    if let Some(segments) = bridge.get("segments").and_then(|s| s.as_array()) {
        for (i, s) in segments.iter().enumerate() {
            if let Some(t) = s.as_table() {
                table(t, &format!("bridge.segments[{i}]."));
            }
        }
    }
    out
}

/// The unit mistakes that could make the deck too soft (`soft`) or too stiff.
fn bridge_hint(source: &str, soft: bool) -> String {
    let numbers = bridge_numbers(source);
    let mut hints = Vec::new();
    for (key, x) in &numbers {
        let name = key.rsplit('.').next().unwrap_or(key);
        let hint = match (name, soft) {
            ("E", true) if *x <= 1e4 => {
                Some(format!("{key} = {x:?} looks like GPa; E is in Pa (N/m²), e.g. 2.0e11 for steel"))
            }
            ("E", true) if *x <= 1e7 => Some(format!("{key} = {x:e} looks like MPa; E is in Pa (N/m²)")),
            ("E", true) if *x < 1e9 => Some(format!("{key} = {x:e} looks like kPa; E is in Pa (N/m²)")),
            ("mass_per_length", true) if *x > 1e5 => {
                Some(format!("{key} = {x:e} looks like g/m; mass_per_length is in kg/m"))
            }
            ("mass_per_length", false) if *x < 100.0 => {
                Some(format!("{key} = {x:?} looks like t/m; mass_per_length is in kg/m"))
            }
            ("I", false) if *x > 10.0 => Some(format!("{key} = {x:e} looks like cm⁴ or mm⁴; I is in m⁴")),
            ("density", false) if *x < 100.0 => Some(format!("{key} = {x:?} looks like t/m³; density is in kg/m³")),
            _ => None,
        };
        hints.extend(hint);
    }
    if hints.is_empty() {
        "check the units: E in Pa (N/m²), I in m⁴, mass_per_length in kg/m, flexural_rigidity in N·m²".into()
    } else {
        hints.join("; ")
    }
}

impl ScenarioSpec {
    /// The warnings for `findings` (one line each), naming the keys and the likely unit
    /// mistake, e.g. "… `bridge.E` = 200000000 looks like kPa; E is in Pa (N/m²)".
    pub fn plausibility_warnings(&self, findings: &[Finding]) -> Vec<String> {
        findings
            .iter()
            .map(|f| match *f {
                Finding::LowFrequency { frequency } => format!(
                    "the first natural frequency {frequency:.4} Hz is below {MIN_FIRST_FREQUENCY} Hz, implausible for a \
                     road bridge: {}",
                    bridge_hint(&self.source, true)
                ),
                Finding::HighFrequency { frequency } => format!(
                    "the first natural frequency {frequency:.1} Hz is above {MAX_FIRST_FREQUENCY} Hz, implausible for \
                     a road bridge: {}",
                    bridge_hint(&self.source, false)
                ),
                Finding::LargeStaticDeflection { probe, deflection, span } => format!(
                    "the static deflection at x = {probe:.3} m is {:.4} m, above span/{:.0} = {:.4} m: {}",
                    deflection,
                    1.0 / MAX_DEFLECTION_PER_SPAN,
                    MAX_DEFLECTION_PER_SPAN * span,
                    bridge_hint(&self.source, true)
                ),
                Finding::HighElevation { elevation } => format!(
                    "the road profile reaches {elevation:.4} m under the wheels, above {MAX_ELEVATION} m: the \
                     profile looks like mm; `road.profile_file` elevations are in m"
                ),
                Finding::HighAcceleration { acceleration, gravity } => format!(
                    "the {} {:.3} m/s² is above {MAX_ACCELERATION_G} g = {:.2} m/s², beyond tyre friction: \
                     `motion.acceleration` / `motion.braking.deceleration` are in m/s² (not km/h per s, ft/s² or \
                     per cent of g)",
                    if acceleration < 0.0 { "deceleration" } else { "acceleration" },
                    acceleration.abs(),
                    MAX_ACCELERATION_G * gravity
                ),
                Finding::LargeTyreDeflection { wheel, deflection } => format!(
                    "wheel {}'s tyre deflects {deflection:.4} m under its static load, above {MAX_TYRE_DEFLECTION} m: \
                     the tyre stiffness in [vehicle.parameters] looks like kN/m; it is in N/m",
                    wheel + 1
                ),
            })
            .collect()
    }
}
