//! The key names of every table, used to check override paths and to suggest the
//! nearest valid key. Keep in step with `raw.rs` (a unit test checks that every key
//! listed here is accepted by the raw structs, and the bad-scenario corpus checks the
//! reverse for misspellings).

/// Top-level keys.
#[cfg(test)]
pub(crate) const TOP: &[&str] =
    &["name", "bridge", "vehicle", "motion", "solver", "output", "road", "sweep", "vehicles", "run"];

/// Keys of a `[[vehicles]]` entry.
pub(crate) const TRAFFIC_VEHICLE: &[&str] = &[
    "name",
    "model",
    "gravity",
    "parameters",
    "load_transfer",
    "slope_inertia",
    "brake_front_share",
    "entry_state",
    "contact",
    "lane",
    "motion",
    "convoy",
];

/// Keys of `vehicles[k].motion`.
pub(crate) const TRAFFIC_MOTION: &[&str] =
    &["start", "initial_speed", "acceleration", "max_speed", "braking", "direction"];

/// Keys of `vehicles[k].convoy`.
pub(crate) const CONVOY: &[&str] = &["count", "spacing"];

/// Keys of `[run]`.
pub(crate) const RUN: &[&str] = &["free_vibration", "hold_after_stop", "duration"];

/// Keys of `[bridge]`.
pub(crate) const BRIDGE: &[&str] = &[
    "spans",
    "modes",
    "elements_per_span",
    "bearing_stiffness",
    "surface_offset",
    "supports",
    "damping",
    "segments",
    "flexural_rigidity",
    "E",
    "I",
    "mass_per_length",
    "density",
    "area",
    "section",
];

/// Keys of `bridge.damping`.
pub(crate) const DAMPING: &[&str] = &["ratio", "kind"];

/// Keys of `bridge.section` and `bridge.segments[i].section`.
pub(crate) const SHAPE: &[&str] = &["shape", "width", "depth", "taper"];

/// Keys of `[vehicle]`.
pub(crate) const VEHICLE: &[&str] = &[
    "model",
    "gravity",
    "parameters",
    "load_transfer",
    "slope_inertia",
    "brake_front_share",
    "entry_state",
    "contact",
];

/// Keys of `[motion]`.
pub(crate) const MOTION: &[&str] = &[
    "start",
    "initial_speed",
    "acceleration",
    "max_speed",
    "braking",
    "free_vibration",
    "hold_after_stop",
    "duration",
];

/// Keys of `motion.braking`.
pub(crate) const BRAKING: &[&str] = &["position", "deceleration", "rise_time"];

/// Keys of `[solver]`.
pub(crate) const SOLVER: &[&str] = &["time_step", "beta", "gamma", "kernel"];

/// Keys of `[output]`.
pub(crate) const OUTPUT: &[&str] = &["probes"];

/// Keys of `[road]`.
pub(crate) const ROAD: &[&str] = &[
    "class",
    "coefficient",
    "spectrum",
    "cutoff",
    "n_min",
    "n_max",
    "waviness",
    "convention",
    "input",
    "initial",
    "seed",
    "profile_file",
    "patch_length",
    "grid_step",
    "samples",
    "analysis",
    "characteristic_k",
    "pade_order",
    "maximum_method",
    "trailing",
];

/// The paths a `[sweep]` may vary.
pub const SWEEP_PATHS: &[&str] = &[
    "motion.initial_speed",
    "motion.acceleration",
    "motion.braking.position",
    "motion.braking.rise_time",
    "road.class",
    "road.input",
    "road.convention",
    "road.trailing",
    "bridge.bearing_stiffness",
    "vehicle.load_transfer",
    "vehicle.entry_state",
    "vehicles[K].motion.start",
    "vehicles[K].motion.initial_speed",
    "vehicles[K].motion.acceleration",
    "vehicles[K].motion.braking.position",
    "vehicles[K].motion.braking.deceleration",
    "vehicles[K].convoy.spacing",
    "vehicles[K].convoy.count",
    "vehicles[K].lane",
    "vehicles[K].load_transfer",
];

/// True if `path` may be swept: one of [`SWEEP_PATHS`], with a `vehicles[K]` path
/// naming an entry by its index K (0, 1, …).
pub fn is_sweep_path(path: &str) -> bool {
    SWEEP_PATHS.contains(&generic_vehicle_path(path).as_str())
}

/// `vehicles[3].motion.start` → `vehicles[K].motion.start`; other paths unchanged.
pub(crate) fn generic_vehicle_path(path: &str) -> String {
    if let Some((index, rest)) = vehicle_index(path) {
        let _ = index;
        return format!("vehicles[K]{rest}");
    }
    path.to_string()
}

/// `vehicles[3].motion.start` → (3, ".motion.start").
pub(crate) fn vehicle_index(path: &str) -> Option<(usize, &str)> {
    let rest = path.strip_prefix("vehicles[")?;
    let close = rest.find(']')?;
    let index = rest[..close].parse().ok()?;
    Some((index, &rest[close + 1..]))
}

/// Every dotted path an override may set. `vehicle.parameters.<name>` is accepted for
/// any name here; the name is checked against the vehicle model by the validation.
pub(crate) fn override_paths() -> Vec<String> {
    let mut paths: Vec<String> = vec!["name".into()];
    let mut add = |prefix: &str, keys: &[&str]| {
        for k in keys {
            paths.push(format!("{prefix}.{k}"));
        }
    };
    add("bridge", BRIDGE);
    add("bridge.damping", DAMPING);
    add("bridge.section", SHAPE);
    add("vehicle", VEHICLE);
    add("motion", MOTION);
    add("motion.braking", BRAKING);
    add("solver", SOLVER);
    add("output", OUTPUT);
    add("road", ROAD);
    add("run", RUN);
    add("vehicles[K]", TRAFFIC_VEHICLE);
    add("vehicles[K].motion", TRAFFIC_MOTION);
    add("vehicles[K].motion.braking", BRAKING);
    add("vehicles[K].convoy", CONVOY);
    paths
}

/// True if `path` may be set by an override.
pub(crate) fn is_override_path(path: &str) -> bool {
    if let Some(name) = path.strip_prefix("vehicle.parameters.") {
        return !name.is_empty() && !name.contains('.');
    }
    if path.starts_with("vehicles[") && vehicle_index(path).is_none() {
        return false;
    }
    let generic = generic_vehicle_path(path);
    if let Some(name) = generic.strip_prefix("vehicles[K].parameters.") {
        return !name.is_empty() && !name.contains('.');
    }
    override_paths().contains(&generic)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ErrorKind, parse_scenario_with_overrides};

    const BASE: &str = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[motion]\ninitial_speed = 10.0\n";

    /// Every path listed here is a key the raw structs accept: setting it by an
    /// override may give a wrong-type or range error, never an unknown key.
    #[test]
    fn every_listed_path_is_accepted_by_the_raw_structs() {
        for key in TOP {
            let text = match *key {
                "bridge" | "motion" => BASE.to_string(),
                "vehicles" | "run" => continue,
                "name" => format!("name = true\n{BASE}"),
                other => format!("{BASE}\n[{other}]\n"),
            };
            if let Err(e) = crate::parse_scenario(&text, "schema.toml") {
                assert!(e.kind() != ErrorKind::UnknownKey, "{key}: {e}");
            }
        }
        const TRAFFIC: &str = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\nmotion = { initial_speed = 10.0 }\n";
        for path in override_paths() {
            let value = toml::Value::Boolean(true);
            let (base, path) = if path.starts_with("vehicles[K]") || path.starts_with("run.") {
                (TRAFFIC, path.replace("[K]", "[0]"))
            } else {
                (BASE, path)
            };
            if let Err(e) = parse_scenario_with_overrides(base, "schema.toml", &[(path.clone(), value)]) {
                assert!(!matches!(e.kind(), ErrorKind::UnknownKey | ErrorKind::BadOverride), "{path}: {e}");
            }
        }
    }

    /// An override reaches a `[[vehicles]]` entry by its index; an entry that does not
    /// exist is a bad override, named.
    #[test]
    fn overrides_reach_vehicles_entries() {
        const TRAFFIC: &str = "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\nmotion = { initial_speed = 10.0 }\n\n[[vehicles]]\nmotion = { initial_speed = 10.0, start = -20.0 }\n";
        let set =
            |path: &str, value: toml::Value| parse_scenario_with_overrides(TRAFFIC, "t.toml", &[(path.into(), value)]);
        let spec = set("vehicles[1].lane", toml::Value::Integer(2)).unwrap();
        assert_eq!(spec.traffic[1].lane, 2);
        let spec = set("vehicles[0].parameters.kf", toml::Value::Float(9.0e5)).unwrap();
        assert_eq!(spec.traffic[0].parameters, vec![("kf".to_string(), 9.0e5)]);
        let e = set("vehicles[5].lane", toml::Value::Integer(2)).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::BadOverride);
        assert!(e.message().contains("no `[[vehicles]]` entry 5"), "{e}");
        let e = set("vehicles[x].lane", toml::Value::Integer(2)).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::BadOverride);
    }

    #[test]
    fn sweep_paths_are_override_paths() {
        for p in SWEEP_PATHS {
            let p = p.replace("[K]", "[0]");
            assert!(is_override_path(&p), "{p}");
        }
    }
}
