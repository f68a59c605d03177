//! The default `vehicle.entry_state` (model notes §5b, docs/vehicle.md §4): a single
//! vehicle that reaches the bridge over a random road arrives in its stationary random
//! state, so "stationary" is the default there; "equilibrium" stays the default where
//! the stationary state does not exist or is not the natural start — a smooth road, a
//! measured profile, `road.initial = "zero"`, a moving force (no vehicle DOFs), a
//! vehicle at rest, an undamped vehicle (the built-in "sprung-mass" has no damping) and
//! `[[vehicles]]`. A given value is kept, and a given "stationary" that cannot be met
//! keeps its error. Exact comparisons: these are choices, not numbers.

use vbi::model::EntryState;
use vbi_scenario::{ScenarioSpec, parse_scenario};

const BASE: &str = "\
[bridge]
spans = [30.0]
flexural_rigidity = 9.6e9
mass_per_length = 1.5e4
modes = 2

[motion]
initial_speed = 10.0
";

const ROUGH: &str = "\n[road]\nclass = \"average\"\ninput = \"nonstationary\"\n";

fn parse(text: &str) -> ScenarioSpec {
    parse_scenario(text, "entry.toml").unwrap_or_else(|e| panic!("{}", e.render_plain()))
}

fn vehicle(model: &str, entry: Option<&str>) -> String {
    let entry = entry.map_or(String::new(), |e| format!("entry_state = \"{e}\"\n"));
    format!("\n[vehicle]\nmodel = \"{model}\"\n{entry}")
}

/// The entry state of the built model (what the run uses, summary.json reports).
fn built(text: &str) -> EntryState {
    parse(text).build_model().unwrap_or_else(|e| panic!("{}", e.render_plain())).entry
}

#[test]
fn stationary_is_the_default_on_a_random_road() {
    for model in ["quarter-car", "half-car", "truck-5dof"] {
        let spec = parse(&format!("{BASE}{}{ROUGH}", vehicle(model, None)));
        assert_eq!((spec.entry, spec.entry_explicit), (EntryState::Stationary, false), "{model}");
        assert_eq!(built(&format!("{BASE}{}{ROUGH}", vehicle(model, None))), EntryState::Stationary, "{model}");
        for input in ["spatial", "stationary"] {
            let road = ROUGH.replace("nonstationary", input);
            assert_eq!(parse(&format!("{BASE}{}{road}", vehicle(model, None))).entry, EntryState::Stationary);
        }
    }
    // The default vehicle (truck-5dof) without a [vehicle] table too.
    assert_eq!(parse(&format!("{BASE}{ROUGH}")).entry, EntryState::Stationary);
}

#[test]
fn equilibrium_stays_the_default_where_stationary_is_not_natural_or_possible() {
    // A smooth road; road.initial = "zero"; a vehicle at rest (with a duration).
    assert_eq!(parse(BASE).entry, EntryState::Equilibrium);
    let zero = format!("{BASE}{ROUGH}initial = \"zero\"\n");
    assert_eq!(parse(&zero).entry, EntryState::Equilibrium);
    let parked = format!("{}{ROUGH}", BASE.replace("initial_speed = 10.0", "initial_speed = 0.0\nduration = 2.0"));
    assert_eq!(parse(&parked).entry, EntryState::Equilibrium);
    // A measured profile (the file is read later, not by the parser).
    let measured = format!("{BASE}\n[road]\nprofile_file = \"profile.csv\"\n");
    assert_eq!(parse(&measured).entry, EntryState::Equilibrium);
    // A moving force has no DOFs to set.
    assert_eq!(parse(&format!("{BASE}{}{ROUGH}", vehicle("moving-force", None))).entry, EntryState::Equilibrium);
    // The built-in sprung mass is undamped: no stationary state, so the model falls back.
    let sprung = format!("{BASE}{}{ROUGH}", vehicle("sprung-mass", None));
    assert_eq!(parse(&sprung).entry, EntryState::Stationary);
    assert_eq!(built(&sprung), EntryState::Equilibrium);
    // [[vehicles]]: equilibrium (a stationary entry is not available with several).
    let traffic = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\n\
                   model = \"truck-5dof\"\nmotion = { initial_speed = 10.0 }\n"
        .to_string()
        + ROUGH;
    assert_eq!(parse(&traffic).entry, EntryState::Equilibrium);
}

#[test]
fn a_given_entry_state_is_kept_and_its_errors_too() {
    let given = format!("{BASE}{}{ROUGH}", vehicle("truck-5dof", Some("equilibrium")));
    let spec = parse(&given);
    assert_eq!((spec.entry, spec.entry_explicit), (EntryState::Equilibrium, true));
    assert_eq!(built(&given), EntryState::Equilibrium);
    // A given "stationary" on the undamped sprung mass is bad input naming the key, at
    // the build, before any step (issue 29: the run failed with exit 1 and no key path).
    let sprung = format!("{BASE}{}{ROUGH}", vehicle("sprung-mass", Some("stationary")));
    let error = parse(&sprung).build_model().expect_err("an undamped vehicle has no stationary state");
    assert!(error.is_input_error(), "{}", error.render_plain());
    assert_eq!(error.key_path(), Some("vehicle.entry_state"));
    assert!(error.span().is_some(), "it points at the key");
    let message = error.message().to_string();
    assert!(message.contains("no stationary random state") && message.contains("equilibrium"), "{message}");
    assert!(!message.contains("e0"), "no zero in scientific notation: {message}");
    // A given "stationary" that contradicts the road is refused by the parser, naming the key.
    let zero = format!("{BASE}{}{ROUGH}initial = \"zero\"\n", vehicle("truck-5dof", Some("stationary")));
    let error = parse_scenario(&zero, "entry.toml").expect_err("refused").render_plain();
    assert!(error.contains("vehicle.entry_state") && error.contains("road.initial"), "{error}");
}
