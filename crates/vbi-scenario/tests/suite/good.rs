//! Good scenarios: defaults, the paper's examples, tapered and haunched sections,
//! supports, damping, overrides, sweeps and warnings. Everything here stops at the
//! validated spec (no call into the numerics, which `ScenarioSpec::build` makes).

use std::path::{Path, PathBuf};

use vbi::bridge::{DampingModel, SectionProperties, SectionVariation, Support};
use vbi::motion::{RunLength, SpeedLaw};
use vbi::vehicle::{VehicleKind, VehicleSpec};
use vbi_scenario::road::{AnalysisMethod, Convention, InitialState, InputModel, RandomRoadSettings, SpectrumShape};
use vbi_scenario::{ErrorKind, RoadSettings, ScenarioSpec, parse_scenario, parse_scenario_with_overrides};

const MINIMAL: &str = "\
[bridge]
spans = [30.0]
flexural_rigidity = 9.6e9
mass_per_length = 1.5e4

[motion]
initial_speed = 10.0
";

fn example(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name);
    std::fs::read_to_string(path).expect("example exists")
}

fn parse_ok(text: &str, origin: &str) -> ScenarioSpec {
    parse_scenario(text, origin).unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

fn with(overrides: &[(&str, toml::Value)]) -> Vec<(String, toml::Value)> {
    overrides.iter().map(|(p, v)| (p.to_string(), v.clone())).collect()
}

fn random(spec: &ScenarioSpec) -> &RandomRoadSettings {
    match &spec.road {
        RoadSettings::Random(r) => r,
        other => panic!("expected a random road, got {other:?}"),
    }
}

fn props(v: &SectionVariation, t: f64, x: f64) -> SectionProperties {
    v.at(t, x)
}

/// Relative closeness for values computed two ways in floating point (products and
/// powers of a few decimal inputs: agreement to 1e-12 is rounding, not physics).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

#[test]
fn defaults_are_applied() {
    let spec = parse_ok(MINIMAL, "dir/my_bridge.toml");
    assert_eq!(spec.name, "my_bridge", "name defaults to the file stem");
    assert_eq!(spec.origin, "dir/my_bridge.toml");
    assert_eq!(spec.source, MINIMAL);
    // Bridge.
    assert_eq!(spec.bridge.spans, vec![30.0]);
    assert_eq!(spec.bridge.modes, 3, "3 modes for one span");
    assert_eq!(spec.bridge.elements_per_span, 20);
    assert_eq!(spec.bridge.supports, vec![Support::default(); 2], "rigid supports");
    assert_eq!(spec.bridge.damping, DampingModel::Rayleigh { ratio: 0.02 });
    assert_eq!(spec.bridge.segments.len(), 1);
    assert_eq!((spec.bridge.segments[0].from, spec.bridge.segments[0].to), (0.0, 30.0));
    match &spec.bridge.segments[0].section {
        SectionVariation::Uniform(p) => {
            assert_eq!(*p, SectionProperties { flexural_rigidity: 9.6e9, mass_per_length: 1.5e4 })
        }
        other => panic!("expected a uniform section, got {other:?}"),
    }
    // Vehicle: the 5-DOF truck with the model notes' parameters (§3).
    assert_eq!(spec.vehicle_model, "truck-5dof");
    match &spec.vehicle {
        VehicleSpec::Truck5Dof(t) => {
            assert_eq!((t.mp, t.mb, t.mf, t.mr), (850.0, 21_015.0, 2500.0, 2500.0));
            assert_eq!((t.l1, t.l2, t.l3, t.j), (1.2, 3.0, 1.0, 6.0e4));
            assert_eq!((t.kp, t.kf, t.kr, t.ktf, t.ktr), (230_710.0, 1_932_600.0, 2_029_200.0, 2.08e6, 3.7e6));
            assert_eq!((t.cp, t.cf, t.cr, t.ctf, t.ctr), (8.0e3, 1.0e4, 1.0e4, 0.0, 0.0));
        }
        other => panic!("expected the truck, got {other:?}"),
    }
    assert!(spec.vehicle_parameters.is_empty());
    assert_eq!(spec.gravity, 9.81);
    // Motion and run length.
    assert_eq!(spec.motion.start, 0.0);
    assert_eq!(spec.motion.initial_speed, 10.0);
    assert_eq!(spec.motion.law, SpeedLaw::Constant);
    // No hold_after_stop: the default rule, resolved by the model (issue 27; 2 s before).
    assert_eq!(spec.run_length, RunLength { free_vibration: 0.0, hold_after_stop: None, duration: None });
    // Solver, probes, road.
    assert_eq!((spec.solver.time_step, spec.solver.beta, spec.solver.gamma), (0.005, 0.25, 0.5));
    assert_eq!(spec.probes, vec![15.0], "mid-span");
    assert_eq!(spec.road, RoadSettings::Smooth);
    assert_eq!((spec.samples, spec.seed), (1, 1));
    assert!(spec.sweep.is_empty());
    assert!(spec.warnings.is_empty());
}

#[test]
fn multi_span_defaults() {
    let text = MINIMAL.replace("spans = [30.0]", "spans = [10.0, 20.0, 30.0]");
    let spec = parse_ok(&text, "");
    assert_eq!(spec.name, "scenario", "no file stem: default name");
    assert_eq!(spec.bridge.modes, 4, "4 modes for more than one span");
    assert_eq!(spec.probes, vec![5.0, 20.0, 45.0], "mid-span of each span");
    assert_eq!(spec.bridge.supports.len(), 4);
    assert_eq!(spec.bridge.segments[0].to, 60.0);
}

#[test]
fn example1_is_the_papers_first_bridge() {
    let spec = parse_ok(&example("example1.toml"), "example1.toml");
    assert_eq!(spec.name, "example1");
    // EI = E·I = 2e11 × 0.048 = 9.6e9 N·m² (model notes §2).
    match &spec.bridge.segments[0].section {
        SectionVariation::Uniform(p) => {
            assert!(close(p.flexural_rigidity, 9.6e9), "{}", p.flexural_rigidity);
            assert_eq!(p.mass_per_length, 1.5e4);
        }
        other => panic!("{other:?}"),
    }
    let bearing = Support { vertical_stiffness: Some(1e9), rotational_stiffness: None };
    assert_eq!(spec.bridge.supports, vec![bearing; 2]);
    assert_eq!(spec.bridge.modes, 3);
    assert_eq!(spec.motion.law, SpeedLaw::Uniform { acceleration: 4.0, max_speed: None });
    assert_eq!(spec.probes, vec![15.0]);
    let road = random(&spec);
    assert_eq!(road.spectrum.class.as_deref(), Some("average"));
    assert_eq!(road.road.spectrum.coefficient, 64e-6, "average = ISO B (paper Table 1)");
    assert_eq!(road.road.spectrum.convention, Convention::Iso);
    assert_eq!(road.road.spectrum.shape, SpectrumShape::Shaped { cutoff: 0.011 });
    assert_eq!(road.road.model, InputModel::Nonstationary);
    assert_eq!(road.road.initial, InitialState::Stationary);
    assert_eq!((road.road.grid_step, road.road.patch_length), (0.05, None));
    assert_eq!((road.analysis, road.characteristic_k), (AnalysisMethod::MonteCarlo, 1.645));
    assert_eq!((spec.samples, spec.seed, road.road.seed), (100, 1, 1));
}

#[test]
fn example1_smooth_has_a_smooth_road() {
    let spec = parse_ok(&example("example1_smooth.toml"), "example1_smooth.toml");
    assert_eq!(spec.road, RoadSettings::Smooth);
    assert_eq!(spec.samples, 1);
}

#[test]
fn example2_is_the_stepped_three_span_beam() {
    let spec = parse_ok(&example("example2.toml"), "example2.toml");
    assert_eq!(spec.bridge.spans, vec![20.0; 3]);
    assert_eq!(spec.bridge.modes, 4);
    assert_eq!(spec.bridge.supports, vec![Support::default(); 4]);
    let ei: Vec<f64> = spec
        .bridge
        .segments
        .iter()
        .map(|s| match &s.section {
            SectionVariation::Uniform(p) => p.flexural_rigidity,
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(ei, vec![1.96e9, 3.92e9, 1.96e9]);
    assert_eq!(spec.probes, vec![10.0, 30.0]);
    assert_eq!(random(&spec).road.spectrum.coefficient, 256e-6);
}

/// Example 3's stand-in deck (model notes §2): d(x) = 1.0 + 0.8·(1 − |x − x_s|/6.4)²
/// near x_s = 24 and 56 m, else 1.0 m; EI = E·b·d³/12 and m = ρ·b·d with E = 3e10,
/// ρ = 2400, b = 4. Tolerance: rounding only (1e-12 relative).
#[test]
fn example3_haunches_follow_the_model_notes() {
    let spec = parse_ok(&example("example3.toml"), "example3.toml");
    assert_eq!(spec.bridge.spans, vec![24.0, 32.0, 24.0]);
    assert_eq!(spec.bridge.segments.len(), 7);
    assert_eq!(spec.motion.law, SpeedLaw::Braking { position: 36.8, deceleration: 5.0, rise_time: 0.3 });
    assert_eq!(spec.probes, vec![40.0]);
    let depth = |x: f64| {
        [24.0, 56.0]
            .iter()
            .map(|xs: &f64| {
                let u = (x - xs).abs();
                if u <= 6.4 { 1.0 + 0.8 * (1.0 - u / 6.4).powi(2) } else { 1.0 }
            })
            .fold(1.0, f64::max)
    };
    for k in 0..=800 {
        let x = 0.1 * k as f64;
        let seg = spec.bridge.segments.iter().find(|s| s.from <= x && x <= s.to).expect("segments cover the deck");
        let t = (x - seg.from) / (seg.to - seg.from);
        let p = props(&seg.section, t, x);
        let d = depth(x);
        assert!(close(p.flexural_rigidity, 3e10 * 4.0 * d.powi(3) / 12.0), "EI at x = {x}");
        assert!(close(p.mass_per_length, 2400.0 * 4.0 * d), "m at x = {x}");
    }
}

#[test]
fn tapered_segments_are_linear_or_sampled() {
    let text = "\
[bridge]
spans = [10.0]
[[bridge.segments]]
from = 0.0
to = 4.0
flexural_rigidity = [1.0e9, 2.0e9]
mass_per_length = 1000.0
[[bridge.segments]]
from = 4.0
to = 10.0
E = [2.0e11, 1.0e11]
I = [0.1, 0.2]
density = 7850.0
area = [0.5, 0.25]
[motion]
initial_speed = 5.0
";
    let spec = parse_ok(text, "taper.toml");
    match &spec.bridge.segments[0].section {
        SectionVariation::Linear { start, end } => {
            assert_eq!(*start, SectionProperties { flexural_rigidity: 1.0e9, mass_per_length: 1000.0 });
            assert_eq!(*end, SectionProperties { flexural_rigidity: 2.0e9, mass_per_length: 1000.0 });
        }
        other => panic!("expected linear, got {other:?}"),
    }
    // E and I both tapered: EI is quadratic, sampled as a function of x.
    let second = &spec.bridge.segments[1].section;
    assert!(matches!(second, SectionVariation::Function(_)), "{second:?}");
    let mid = props(second, 0.5, 7.0);
    assert!(close(mid.flexural_rigidity, 1.5e11 * 0.15));
    // density constant × area linear: m is linear, but EI forces the function form.
    assert!(close(mid.mass_per_length, 7850.0 * 0.375));
    let start = props(second, 0.0, 4.0);
    assert!(close(start.flexural_rigidity, 2.0e11 * 0.1));
}

#[test]
fn supports_and_modal_damping() {
    let text = MINIMAL.replace(
        "spans = [30.0]",
        "spans = [15.0, 15.0]\nsupports = [{}, { stiffness = 5e8, rotational_stiffness = 1e9 }, { stiffness = 1e9 }]\n\
         damping = { ratio = [0.01, 0.02, 0.03, 0.04], kind = \"modal\" }",
    );
    let spec = parse_ok(&text, "s.toml");
    assert_eq!(
        spec.bridge.supports,
        vec![
            Support { vertical_stiffness: None, rotational_stiffness: None },
            Support { vertical_stiffness: Some(5e8), rotational_stiffness: Some(1e9) },
            Support { vertical_stiffness: Some(1e9), rotational_stiffness: None },
        ]
    );
    assert_eq!(spec.bridge.damping, DampingModel::Modal { ratios: vec![0.01, 0.02, 0.03, 0.04] });
    let one = MINIMAL.replace("spans = [30.0]", "spans = [30.0]\ndamping = { ratio = 0.05, kind = \"modal\" }");
    assert_eq!(parse_ok(&one, "").bridge.damping, DampingModel::Modal { ratios: vec![0.05] });
}

#[test]
fn vehicle_models_and_parameters() {
    let text = format!(
        "{MINIMAL}\n[vehicle]\nmodel = \"sprung-mass\"\ngravity = 9.80665\nparameters = {{ mass = 6000.0, damping = 0 }}\n"
    );
    let spec = parse_ok(&text, "");
    assert_eq!(spec.vehicle_model, "sprung-mass");
    assert_eq!(spec.vehicle, VehicleSpec::SprungMass { mass: 6000.0, stiffness: 1.595e6, damping: 0.0 });
    assert_eq!(spec.vehicle_parameters, vec![("damping".to_string(), 0.0), ("mass".to_string(), 6000.0)]);
    assert_eq!(spec.gravity, 9.80665);
    // Names are case-sensitive but a case slip is suggested (J is the truck's inertia).
    let bad = format!("{MINIMAL}\n[vehicle.parameters]\nj = 5.0e4\n");
    let e = parse_scenario(&bad, "").unwrap_err();
    assert_eq!(e.key_path(), Some("vehicle.parameters.j"));
    assert!(e.help_text().unwrap().contains("did you mean `J`?"), "{e:?}");
    for model in VehicleKind::ALL.map(VehicleKind::name) {
        let text = format!("{MINIMAL}\n[vehicle]\nmodel = \"{model}\"\n");
        assert_eq!(parse_ok(&text, "").vehicle_model, model);
    }
}

#[test]
fn motion_laws() {
    let accel = MINIMAL
        .replace("initial_speed = 10.0", "start = -5.0\ninitial_speed = 0.0\nacceleration = 2.0\nmax_speed = 15.0");
    let spec = parse_ok(&accel, "");
    assert_eq!(spec.motion.start, -5.0);
    assert_eq!(spec.motion.law, SpeedLaw::Uniform { acceleration: 2.0, max_speed: Some(15.0) });
    // Braking defaults: 5 m/s², 0.3 s.
    let brake = MINIMAL.replace("initial_speed = 10.0", "initial_speed = 10.0\nbraking = { position = 12.0 }");
    let spec = parse_ok(&brake, "");
    assert_eq!(spec.motion.law, SpeedLaw::Braking { position: 12.0, deceleration: 5.0, rise_time: 0.3 });
    // A parked vehicle is fine with a duration.
    let parked = MINIMAL.replace("initial_speed = 10.0", "initial_speed = 0.0\nduration = 3.0\nfree_vibration = 1.0");
    let spec = parse_ok(&parked, "");
    assert_eq!(spec.run_length, RunLength { free_vibration: 1.0, hold_after_stop: None, duration: Some(3.0) });
    // A given hold is kept as given.
    let held = MINIMAL.replace("initial_speed = 10.0", "initial_speed = 10.0\nhold_after_stop = 2.0");
    assert_eq!(parse_ok(&held, "").run_length.hold_after_stop, Some(2.0));
}

#[test]
fn road_variants() {
    let iso = format!(
        "{MINIMAL}\n[road]\ncoefficient = 1e-4\nspectrum = \"iso\"\nn_min = 0.05\nwaviness = 2.5\nconvention = \"paper\"\n\
         input = \"spatial\"\ninitial = \"zero\"\nseed = 42\nsamples = 7\npatch_length = 0.2\ngrid_step = 0.02\n\
         characteristic_k = 2.0\n"
    );
    let spec = parse_ok(&iso, "");
    let r = random(&spec);
    assert_eq!(r.spectrum.class, None);
    assert_eq!(r.road.spectrum.coefficient, 1e-4);
    assert_eq!(r.road.spectrum.shape, SpectrumShape::PowerLaw { n_min: 0.05, n_max: 2.83, waviness: 2.5 });
    assert_eq!(r.road.spectrum.convention, Convention::Paper);
    assert_eq!((r.road.model, r.road.initial), (InputModel::Spatial, InitialState::Zero));
    assert_eq!((r.road.seed, spec.seed, spec.samples), (42, 42, 7));
    assert_eq!((r.road.patch_length, r.road.grid_step, r.characteristic_k), (Some(0.2), 0.02, 2.0));
    assert!(spec.warnings.is_empty());
    // The ISO power law with a time-domain input is allowed, with a warning.
    let iso_time = format!("{MINIMAL}\n[road]\nclass = \"B\"\nspectrum = \"iso\"\ninput = \"stationary\"\n");
    let spec = parse_ok(&iso_time, "");
    assert_eq!(random(&spec).road.model, InputModel::Stationary);
    assert_eq!(spec.warnings.len(), 1);
    assert_eq!(spec.warnings[0].key_path(), Some("road.spectrum"));
    // Letters are case-insensitive and normalized.
    let c = format!("{MINIMAL}\n[road]\nclass = \"c\"\n");
    let r = parse_ok(&c, "");
    assert_eq!(random(&r).spectrum.class.as_deref(), Some("C"));
    assert_eq!(random(&r).road.model, InputModel::Spatial, "spatial is the default input");
    // Covariance analysis with a time-domain input.
    let cov = format!("{MINIMAL}\n[road]\nclass = \"B\"\ninput = \"nonstationary\"\nanalysis = \"covariance\"\n");
    assert_eq!(random(&parse_ok(&cov, "")).analysis, AnalysisMethod::Covariance);
    // input = "smooth" needs no class; samples are ignored with a warning.
    let smooth = format!("{MINIMAL}\n[road]\ninput = \"smooth\"\nsamples = 10\n");
    let spec = parse_ok(&smooth, "");
    assert_eq!((spec.road.clone(), spec.samples), (RoadSettings::Smooth, 1));
    assert_eq!(spec.warnings.len(), 1);
    assert_eq!(spec.warnings[0].key_path(), Some("road.samples"));
    // A measured profile: the path is kept, not read.
    let measured = format!("{MINIMAL}\n[road]\nprofile_file = \"profiles/deck.csv\"\n");
    let spec = parse_ok(&measured, "scenarios/m.toml");
    match &spec.road {
        RoadSettings::Measured { path, span } => {
            assert_eq!(path, Path::new("profiles/deck.csv"));
            assert_eq!(&spec.source[span.clone()], "\"profiles/deck.csv\"");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        spec.road.resolved_profile_path(Path::new("scenarios/m.toml")),
        Some(PathBuf::from("scenarios/profiles/deck.csv"))
    );
}

#[test]
fn overrides_replace_and_create_values() {
    let text = example("example1.toml");
    let spec = parse_scenario_with_overrides(
        &text,
        "example1.toml",
        &with(&[
            ("motion.initial_speed", toml::Value::Float(15.0)),
            ("road.class", toml::Value::String("poor".into())),
            ("road.samples", toml::Value::Integer(5)),
            ("road.seed", toml::Value::Integer(9)),
            ("bridge.bearing_stiffness", toml::Value::Float(1e8)),
            ("vehicle.parameters.kf", toml::Value::Float(2.0e6)),
            ("motion.free_vibration", toml::Value::Integer(1)),
        ]),
    )
    .unwrap_or_else(|e| panic!("{}", e.render_plain()));
    assert_eq!(spec.motion.initial_speed, 15.0);
    assert_eq!(random(&spec).road.spectrum.coefficient, 256e-6);
    assert_eq!((spec.samples, spec.seed), (5, 9));
    assert_eq!(spec.bridge.supports[0].vertical_stiffness, Some(1e8));
    assert_eq!(spec.vehicle_parameters, vec![("kf".to_string(), 2.0e6)]);
    match &spec.vehicle {
        VehicleSpec::Truck5Dof(t) => assert_eq!(t.kf, 2.0e6),
        other => panic!("{other:?}"),
    }
    assert_eq!(spec.run_length.free_vibration, 1.0);
    assert_eq!(spec.source, text, "the source is the file as written");
}

#[test]
fn seed_and_samples_overrides_leave_a_smooth_road_smooth() {
    let spec = parse_scenario_with_overrides(
        MINIMAL,
        "",
        &with(&[("road.samples", toml::Value::Integer(100)), ("road.seed", toml::Value::Integer(3))]),
    )
    .unwrap();
    assert_eq!((spec.road.clone(), spec.samples), (RoadSettings::Smooth, 1));
    // But a class override makes the road random.
    let spec = parse_scenario_with_overrides(
        MINIMAL,
        "",
        &with(&[("road.class", toml::Value::String("A".into())), ("road.samples", toml::Value::Integer(4))]),
    )
    .unwrap();
    assert!(spec.road.is_random());
    assert_eq!(spec.samples, 4);
}

#[test]
fn bad_overrides_are_reported() {
    let e =
        parse_scenario_with_overrides(MINIMAL, "m.toml", &with(&[("motion.intial_speed", toml::Value::Float(1.0))]))
            .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::BadOverride);
    assert!(e.message().contains("motion.intial_speed"), "{e}");
    assert!(e.help_text().unwrap().contains("did you mean `motion.initial_speed`?"), "{e:?}");
    // An invalid overriding value names the path and says it came from an override,
    // pointing at the value it replaced.
    let e =
        parse_scenario_with_overrides(MINIMAL, "m.toml", &with(&[("motion.initial_speed", toml::Value::Float(-1.0))]))
            .unwrap_err();
    assert_eq!(e.key_path(), Some("motion.initial_speed"));
    assert!(e.message().contains("set by the override `motion.initial_speed = -1.0`"), "{e}");
    assert_eq!(e.span().map(|s| &MINIMAL[s]), Some("10.0"));
    // A wrong type in an override of a key that was absent: no span, but the path.
    let e = parse_scenario_with_overrides(
        MINIMAL,
        "m.toml",
        &with(&[("solver.time_step", toml::Value::String("x".into()))]),
    )
    .unwrap_err();
    assert_eq!((e.kind(), e.key_path(), e.span()), (ErrorKind::WrongType, Some("solver.time_step"), None));
    assert!(e.render_plain().contains("solver.time_step"));
    // Tables cannot be set whole.
    let mut table = toml::Table::new();
    table.insert("position".into(), toml::Value::Float(1.0));
    let e = parse_scenario_with_overrides(MINIMAL, "m.toml", &with(&[("motion.braking", toml::Value::Table(table))]))
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::BadOverride);
}

#[test]
fn sweeps_are_parsed_in_file_order() {
    let spec = parse_ok(&example("example1_table3.toml"), "example1_table3.toml");
    let paths: Vec<&str> = spec.sweep.iter().map(|a| a.path.as_str()).collect();
    assert_eq!(paths, vec!["motion.initial_speed", "motion.acceleration", "road.input"]);
    assert_eq!(spec.sweep[0].values, vec![toml::Value::Float(5.0), toml::Value::Float(10.0), toml::Value::Float(15.0)]);
    assert_eq!(
        spec.sweep[2].override_at(1),
        Some(("road.input".to_string(), toml::Value::String("nonstationary".into())))
    );
    assert_eq!(spec.sweep[2].override_at(2), None);
    // Each sweep value, applied as an override, gives a valid scenario.
    for axis in &spec.sweep {
        for k in 0..axis.values.len() {
            let o = axis.override_at(k).unwrap();
            parse_scenario_with_overrides(&spec.source, "t.toml", &[o]).unwrap();
        }
    }
    // Quoted dotted keys are accepted too.
    let quoted =
        format!("{MINIMAL}\n[sweep]\n\"motion.initial_speed\" = [5, 10]\n\"bridge.bearing_stiffness\" = [1e8, 1e9]\n");
    let spec = parse_ok(&quoted, "");
    assert_eq!(spec.sweep.len(), 2);
    assert_eq!(spec.sweep[1].path, "bridge.bearing_stiffness");
    assert_eq!(spec.sweep[0].values, vec![toml::Value::Integer(5), toml::Value::Integer(10)]);
}

#[test]
fn doubtful_solver_settings_warn() {
    let text = format!("{MINIMAL}\n[solver]\nbeta = 0.1\ngamma = 0.6\n");
    let spec = parse_ok(&text, "w.toml");
    assert_eq!((spec.solver.beta, spec.solver.gamma), (0.1, 0.6));
    assert_eq!(spec.warnings.len(), 1);
    assert_eq!(spec.warnings[0].key_path(), Some("solver.beta"));
    let rendered = spec.warnings[0].render_plain();
    assert!(rendered.contains("conditionally stable") && rendered.contains("w.toml"), "{rendered}");
}

#[test]
fn error_at_points_into_the_source() {
    let measured = format!("{MINIMAL}\n[road]\nprofile_file = \"missing.csv\"\n");
    let spec = parse_ok(&measured, "m.toml");
    let RoadSettings::Measured { span, .. } = &spec.road else { panic!() };
    let e = spec.error_at(
        ErrorKind::InvalidValue,
        "road.profile_file",
        Some(span.clone()),
        "cannot read missing.csv",
        None,
    );
    let rendered = e.render_plain();
    assert!(rendered.contains("m.toml") && rendered.contains("cannot read missing.csv"), "{rendered}");
    assert_eq!(spec.table_span("road").map(|s| &spec.source[s]), Some("[road]"));
}

/// Issue 11: the longitudinal keys. Defaults: load transfer on for the truck and the
/// half car only, slope terms off, no couple, equilibrium entry; the keys are read; a
/// body below its axles and load transfer on a model without pitch draw warnings.
#[test]
fn longitudinal_keys_defaults_and_warnings() {
    use vbi::model::EntryState;
    let spec = parse_ok(MINIMAL, "minimal.toml");
    assert!(spec.longitudinal.load_transfer && !spec.longitudinal.slope_inertia);
    assert_eq!(spec.longitudinal.surface_offset, 0.0);
    assert_eq!(spec.longitudinal.brake_front_share, None);
    assert_eq!(spec.entry, EntryState::Equilibrium);
    for (model, on) in [
        ("truck-5dof", true),
        ("half-car", true),
        ("quarter-car", false),
        ("sprung-mass", false),
        ("moving-force", false),
    ] {
        let text = format!("{MINIMAL}\n[vehicle]\nmodel = \"{model}\"\n");
        assert_eq!(parse_ok(&text, "m.toml").longitudinal.load_transfer, on, "{model}");
    }
    let text = MINIMAL.replace("[bridge]\n", "[bridge]\nsurface_offset = 0.5\n")
        + "\n[vehicle]\nload_transfer = false\nslope_inertia = true\nbrake_front_share = 0.7\nentry_state = \"stationary\"\n";
    let spec = parse_ok(&text, "keys.toml");
    let l = spec.longitudinal;
    assert!(!l.load_transfer && l.slope_inertia && l.surface_offset == 0.5 && l.brake_front_share == Some(0.7));
    assert_eq!(spec.entry, EntryState::Stationary);
    assert!(spec.warnings.is_empty());
    // A body below an axle: legal, with a warning at the height.
    let low = format!("{MINIMAL}\n[vehicle.parameters]\nhb = 0.4\n");
    let spec = parse_ok(&low, "low.toml");
    assert_eq!(spec.warnings.len(), 1);
    assert_eq!(spec.warnings[0].key_path(), Some("vehicle.parameters.hb"));
    // Load transfer asked of a quarter car: no pitch, a warning.
    let quarter = format!("{MINIMAL}\n[vehicle]\nmodel = \"quarter-car\"\nload_transfer = true\n");
    let spec = parse_ok(&quarter, "q.toml");
    assert_eq!(spec.warnings.len(), 1);
    assert_eq!(spec.warnings[0].key_path(), Some("vehicle.load_transfer"));
}
