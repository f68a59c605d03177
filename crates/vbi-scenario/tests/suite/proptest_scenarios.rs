//! Property tests over generated scenarios (house style habit 8; issue 6). Short by
//! design (a few hundred cases in all), so that they run in the normal test suite; the
//! long-running search is the fuzz target in fuzz/ (docs/robustness.md).
//!
//! 1. A scenario generated inside the documented ranges (docs/scenario.md) parses,
//!    keeps the values it was given, and builds a model.
//! 2. The same scenario with one value replaced by a bad one (out of range, not finite,
//!    the wrong type) is rejected with a diagnostic whose key path is that value's and
//!    whose message names it.
//! 3. Arbitrary `key = value` lines put into any table never make the parser panic, and
//!    every error other than a TOML syntax error names a key path.

use std::panic::{AssertUnwindSafe, catch_unwind};

use proptest::prelude::*;
use vbi_scenario::{ErrorKind, RoadSettings, parse_scenario};

const VEHICLES: &[&str] = &["moving-force", "sprung-mass", "quarter-car", "half-car", "truck-5dof"];
const CLASSES: &[&str] = &["A", "B", "C", "D", "good", "average", "poor", "very-poor"];
const INPUTS: &[&str] = &["spatial", "stationary", "nonstationary"];

/// A scenario inside the documented ranges.
#[derive(Debug, Clone)]
struct Generated {
    spans: Vec<f64>,
    flexural_rigidity: f64,
    mass_per_length: f64,
    elements_per_span: usize,
    modes: usize,
    bearing_stiffness: Option<f64>,
    damping_ratio: f64,
    vehicle: &'static str,
    initial_speed: f64,
    acceleration: f64,
    time_step: f64,
    probe_fractions: Vec<f64>,
    road: Option<(&'static str, &'static str, u32, u32)>,
}

impl Generated {
    fn length(&self) -> f64 {
        self.spans.iter().sum()
    }

    fn probes(&self) -> Vec<f64> {
        self.probe_fractions.iter().map(|f| f * self.length()).collect()
    }

    /// The tables as (table, [(key, TOML value)]), in file order.
    fn tables(&self) -> Vec<(&'static str, Vec<(&'static str, String)>)> {
        let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", "));
        let mut bridge = vec![
            ("spans", list(&self.spans)),
            ("flexural_rigidity", format!("{:?}", self.flexural_rigidity)),
            ("mass_per_length", format!("{:?}", self.mass_per_length)),
            ("elements_per_span", self.elements_per_span.to_string()),
            ("modes", self.modes.to_string()),
            ("damping", format!("{{ ratio = {:?}, kind = \"rayleigh\" }}", self.damping_ratio)),
        ];
        if let Some(k) = self.bearing_stiffness {
            bridge.push(("bearing_stiffness", format!("{k:?}")));
        }
        let mut tables = vec![
            ("bridge", bridge),
            ("vehicle", vec![("model", format!("\"{}\"", self.vehicle))]),
            (
                "motion",
                vec![
                    ("initial_speed", format!("{:?}", self.initial_speed)),
                    ("acceleration", format!("{:?}", self.acceleration)),
                ],
            ),
            ("solver", vec![("time_step", format!("{:?}", self.time_step))]),
            ("output", vec![("probes", list(&self.probes()))]),
        ];
        if let Some((class, input, samples, seed)) = self.road {
            tables.push((
                "road",
                vec![
                    ("class", format!("\"{class}\"")),
                    ("input", format!("\"{input}\"")),
                    ("samples", samples.to_string()),
                    ("seed", seed.to_string()),
                ],
            ));
        }
        tables
    }

    /// The TOML text, with `replace` = (table, key, value) put in place of that key.
    fn toml(&self, replace: Option<(&str, &str, &str)>) -> String {
        let mut out = String::from("name = \"generated\"\n");
        for (table, keys) in self.tables() {
            out.push_str(&format!("\n[{table}]\n"));
            for (key, value) in keys {
                let value = match replace {
                    Some((t, k, v)) if t == table && k == key => v.to_string(),
                    _ => value,
                };
                out.push_str(&format!("{key} = {value}\n"));
            }
        }
        out
    }
}

fn generated() -> impl Strategy<Value = Generated> {
    (
        (
            prop::collection::vec(5.0f64..80.0, 1..=3),
            1e8f64..1e11,
            500.0f64..3e4,
            2usize..=10,
            1usize..=4,
            prop::option::of(1e7f64..1e11),
            0.0f64..0.1,
        ),
        (
            prop::sample::select(VEHICLES),
            2.0f64..30.0,
            0.0f64..5.0,
            0.002f64..0.02,
            prop::collection::vec(0.0f64..=1.0, 1..=3),
            prop::option::of((prop::sample::select(CLASSES), prop::sample::select(INPUTS), 1u32..=50, any::<u32>())),
        ),
    )
        .prop_map(|((spans, ei, m, elements, modes, bearing, ratio), (vehicle, v0, a, dt, probes, road))| {
            Generated {
                spans,
                flexural_rigidity: ei,
                mass_per_length: m,
                elements_per_span: elements,
                modes,
                bearing_stiffness: bearing,
                damping_ratio: ratio,
                vehicle,
                initial_speed: v0,
                acceleration: a,
                time_step: dt,
                probe_fractions: probes,
                road,
            }
        })
}

/// (table, key, bad value, key path the diagnostic must name).
const BAD_VALUES: &[(&str, &str, &str, &str)] = &[
    ("bridge", "spans", "[-1.0]", "bridge.spans[0]"),
    ("bridge", "spans", "[nan]", "bridge.spans[0]"),
    ("bridge", "spans", "[0.0]", "bridge.spans[0]"),
    ("bridge", "spans", "[30.0, inf]", "bridge.spans[1]"),
    ("bridge", "spans", "\"long\"", "bridge.spans"),
    ("bridge", "flexural_rigidity", "-5.0", "bridge.flexural_rigidity"),
    ("bridge", "flexural_rigidity", "inf", "bridge.flexural_rigidity"),
    ("bridge", "flexural_rigidity", "\"stiff\"", "bridge.flexural_rigidity"),
    ("bridge", "mass_per_length", "0.0", "bridge.mass_per_length"),
    ("bridge", "mass_per_length", "1e300", "bridge.mass_per_length"),
    ("bridge", "modes", "0", "bridge.modes"),
    ("bridge", "modes", "2.5", "bridge.modes"),
    ("bridge", "elements_per_span", "0", "bridge.elements_per_span"),
    ("bridge", "elements_per_span", "-4", "bridge.elements_per_span"),
    ("bridge", "damping", "{ ratio = 1.5, kind = \"rayleigh\" }", "bridge.damping.ratio"),
    ("bridge", "damping", "{ ratio = 0.02, kind = \"viscous\" }", "bridge.damping.kind"),
    ("vehicle", "model", "\"bicycle\"", "vehicle.model"),
    ("motion", "initial_speed", "-3.0", "motion.initial_speed"),
    ("motion", "initial_speed", "nan", "motion.initial_speed"),
    ("motion", "initial_speed", "1e9", "motion.initial_speed"),
    ("motion", "initial_speed", "\"fast\"", "motion.initial_speed"),
    ("motion", "acceleration", "nan", "motion.acceleration"),
    ("solver", "time_step", "0.0", "solver.time_step"),
    ("solver", "time_step", "-0.001", "solver.time_step"),
    ("solver", "time_step", "2.0", "solver.time_step"),
    ("solver", "time_step", "nan", "solver.time_step"),
    ("output", "probes", "[-1.0]", "output.probes[0]"),
    ("output", "probes", "[1e6]", "output.probes[0]"),
    ("output", "probes", "[]", "output.probes"),
    ("road", "samples", "0", "road.samples"),
    ("road", "samples", "1.5", "road.samples"),
    ("road", "class", "\"Q\"", "road.class"),
    ("road", "seed", "-1", "road.seed"),
    ("road", "input", "\"sideways\"", "road.input"),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Property 1: valid by construction → parses with the given values and builds.
    /// The deck length is the sum of the spans (to 1e-12 relative: a sum of at most three
    /// doubles); the bridge's angular frequencies are positive and ascending.
    #[test]
    fn generated_scenarios_parse_and_build(g in generated()) {
        let text = g.toml(None);
        let spec = parse_scenario(&text, "generated.toml")
            .map_err(|e| TestCaseError::fail(format!("{}\n{text}", e.render_plain())))?;
        prop_assert_eq!(&spec.bridge.spans, &g.spans);
        prop_assert_eq!(spec.bridge.modes, g.modes);
        prop_assert_eq!(&spec.vehicle_model, g.vehicle);
        let probes = g.probes();
        prop_assert_eq!(spec.probes.len(), probes.len());
        for (a, b) in spec.probes.iter().zip(&probes) {
            prop_assert!((a - b).abs() <= 1e-12 * g.length());
        }
        match g.road {
            Some((_, _, samples, seed)) => {
                prop_assert!(matches!(spec.road, RoadSettings::Random(_)));
                prop_assert_eq!(spec.samples, samples as usize);
                prop_assert_eq!(spec.seed, u64::from(seed));
            }
            None => {
                prop_assert!(matches!(spec.road, RoadSettings::Smooth));
                prop_assert_eq!(spec.samples, 1);
            }
        }
        let model = spec.build_model().map_err(|e| TestCaseError::fail(format!("{}\n{text}", e.render_plain())))?;
        prop_assert!((model.bridge.length() - g.length()).abs() <= 1e-12 * g.length());
        let omega = model.bridge.angular_frequencies();
        prop_assert_eq!(omega.len(), g.modes);
        prop_assert!(omega.iter().all(|w| w.is_finite() && *w > 0.0));
        prop_assert!(omega.windows(2).all(|w| w[0] <= w[1]));
    }

    /// Property 2: one bad value → rejected, naming exactly that key path, with a span
    /// inside the text (the diagnostic points at the file).
    #[test]
    fn one_bad_value_is_named(g in generated(), pick in 0usize..BAD_VALUES.len()) {
        let (table, key, bad, path) = BAD_VALUES[pick];
        // Road values need a [road] table.
        let g = if table == "road" && g.road.is_none() { Generated { road: Some(("B", "spatial", 2, 1)), ..g } } else { g };
        let text = g.toml(Some((table, key, bad)));
        match parse_scenario(&text, "generated.toml") {
            Ok(_) => prop_assert!(false, "accepted `{key} = {bad}`:\n{text}"),
            Err(e) => {
                prop_assert_eq!(e.key_path(), Some(path), "{}", e.render_plain());
                prop_assert!(e.message().contains(path), "message does not name `{}`: {}", path, e.message());
                let span = e.span().expect("a span");
                prop_assert!(span.end <= text.len());
                prop_assert!(e.is_input_error());
            }
        }
    }

    /// Property 3: arbitrary lines in any table never panic; errors name a key path.
    #[test]
    fn arbitrary_lines_never_panic(
        g in generated(),
        table in prop::sample::select(&["bridge", "vehicle", "motion", "solver", "output", "road", "sweep", "bridge.damping", "vehicle.parameters"][..]),
        key in prop::sample::select(&["spans", "modes", "kf", "J", "load", "class", "samples", "seed", "probes", "time_step",
            "beta", "gamma", "initial_speed", "braking", "duration", "profile_file", "motion.initial_speed", "ratio",
            "kind", "segments", "supports", "spnas", "x"][..]),
        value in prop_oneof![
            Just("nan".to_string()), Just("-inf".to_string()), Just("[]".to_string()), Just("{}".to_string()),
            Just("\"\"".to_string()), Just("true".to_string()), Just("[[1.0], 2]".to_string()),
            any::<f64>().prop_map(|x| format!("{x:?}")), any::<i64>().prop_map(|x| x.to_string()),
            "[a-z\\[\\]{}=., \"0-9-]{0,12}",
        ],
    ) {
        // Into the table if the scenario has it (a second header would be a syntax error).
        let base = g.toml(None);
        let header = format!("\n[{table}]\n");
        let text = if base.contains(&header) {
            base.replacen(&header, &format!("{header}{key} = {value}\n"), 1)
        } else {
            format!("{base}{header}{key} = {value}\n")
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| match parse_scenario(&text, "generated.toml") {
            Ok(spec) => {
                let _ = spec.build_model();
                None
            }
            Err(e) => {
                let _ = e.render_plain();
                Some((e.kind(), e.key_path().map(str::to_string)))
            }
        }));
        let outcome = outcome.map_err(|_| TestCaseError::fail(format!("panic on\n{text}")))?;
        if let Some((kind, key_path)) = outcome {
            prop_assert!(kind == ErrorKind::Syntax || key_path.is_some(), "{kind:?} error without a key path on\n{text}");
        }
    }
}
