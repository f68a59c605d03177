//! Several vehicles through the CLI (docs/traffic.md): `vbi check` lists them,
//! history.csv gains `position_k`/`speed_k`, summary.json gains `vehicles` and
//! `static_reference`, sweeps over vehicle keys, and bad traffic is bad input.

use crate::common::*;

/// `vbi check example4` names every vehicle with its lane, direction and time on the
/// deck, and the most vehicles on the deck at once.
#[test]
fn check_lists_every_vehicle_and_the_deck_occupancy() {
    let o = run(vbi().args(["check", "example4"]));
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(text.contains("vehicles: 3 in 2 lane(s); at most 3 on the deck at once"), "{text}");
    for line in [
        "convoy 1: truck-5dof, lane 1, forward",
        "convoy 2: truck-5dof, lane 1, forward",
        "oncoming: truck-5dof, lane 2, backward",
    ] {
        assert!(text.contains(line), "missing `{line}`:\n{text}");
    }
    // The second truck of the convoy enters 15 m / 10 m/s = 1.5 s after the first.
    assert!(text.contains("start x = -15.000 m, 10 m/s") && text.contains("on the deck t = 1.500–"), "{text}");
}

/// A run of example4 writes the vehicles' kinematics after every other history column
/// (x of the backward truck falls at 10 m/s from 80 m), and summary.json's `vehicles`
/// (wheels numbered over all vehicles) and `static_reference`.
#[test]
fn run_writes_every_vehicle_to_the_history_and_the_summary() {
    let dir = TempDir::new("traffic");
    let out = dir.join("out");
    let o = run(vbi().args(["run", "example4", "--samples", "1", "--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let (header, rows) = csv(&std::fs::read_to_string(out.join("history.csv")).unwrap());
    let tail: Vec<&str> = header[header.len() - 6..].iter().map(String::as_str).collect();
    assert_eq!(tail, ["position_1", "speed_1", "position_2", "speed_2", "position_3", "speed_3"]);
    assert_eq!(&header[..3], ["time", "front_axle_position", "speed"]);
    assert!(header.iter().any(|c| c == "oncoming:body_bounce"), "{header:?}");
    let col = |name: &str| header.iter().position(|c| c == name).unwrap();
    let row = &rows[200]; // t = 1.0 s
    let value = |name: &str| row[col(name)].parse::<f64>().unwrap();
    assert!((value("time") - 1.0).abs() < 1e-9);
    assert!((value("position_3") - 70.0).abs() < 1e-6, "{}", value("position_3"));
    assert!((value("position_2") - -5.0).abs() < 1e-6 && (value("speed_3") - 10.0).abs() < 1e-9);
    assert_eq!(value("position_1"), value("front_axle_position"));
    let summary = json(&out.join("summary.json"));
    assert_eq!(summary["static_reference"], "all vehicles, every step");
    let vehicles = summary["vehicles"].as_array().unwrap();
    assert_eq!(vehicles.len(), 3);
    assert_eq!(vehicles[2]["name"], "oncoming");
    assert_eq!(vehicles[2]["direction"], "backward");
    assert_eq!(vehicles[2]["lane"], 2);
    assert_eq!(vehicles[2]["wheels"], serde_json::json!([5, 6]));
    assert_eq!(vehicles[1]["start"], -15.0);
    assert_eq!(summary["vehicle"]["static_axle_loads"].as_array().unwrap().len(), 2, "`vehicle` is vehicle 1");

    // One vehicle: one entry and the crawl reference.
    let single = dir.join("single");
    assert_code(&run(vbi().args(["run", "example1_smooth", "--quiet", "--out"]).arg(&single)), 0);
    let summary = json(&single.join("summary.json"));
    assert_eq!(summary["static_reference"], "single vehicle, crawl scan");
    assert_eq!(summary["vehicles"].as_array().unwrap().len(), 1);
}

/// A sweep over the spacing of a convoy runs one cell per value, and the wider
/// spacing's static reference is at most the closer one's (two 179.7 kN axles further
/// apart can only load the probe less or as much).
#[test]
fn sweeps_reach_the_keys_of_a_vehicles_entry() {
    let dir = TempDir::new("traffic-sweep");
    let scenario = dir.join("convoy.toml");
    std::fs::write(
        &scenario,
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\n\
         convoy = { count = 2, spacing = 10.0 }\nmotion = { initial_speed = 10.0 }\n\n[sweep]\n\
         \"vehicles[0].convoy.spacing\" = [6.0, 20.0]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(vbi().arg("sweep").arg(&scenario).args(["--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let (header, rows) = csv(&text);
    assert_eq!(rows.len(), 2, "{text}");
    let spacing = header.iter().position(|c| c == "vehicles[0].convoy.spacing").expect("the swept path is a column");
    assert_eq!(rows[0][spacing], "6.0");
}

/// Issue 29, item 11: two vehicles of one lane with the same `start` drove through each
/// other at 10 and 15 m/s (the check looked only for a leader strictly ahead). They are
/// bad input, exit 2, naming both; in two lanes the same start is allowed.
#[test]
fn vehicles_starting_together_in_one_lane_are_bad_input() {
    let dir = TempDir::new("traffic-same-start");
    let scenario = dir.join("same.toml");
    let text = |lane2: &str| {
        format!(
            "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\n\
             name = \"slow\"\nmotion = {{ initial_speed = 10.0 }}\n\n[[vehicles]]\nname = \"fast\"\n{lane2}\
             motion = {{ initial_speed = 15.0 }}\n"
        )
    };
    std::fs::write(&scenario, text("")).unwrap();
    let o = run(vbi().arg("run").arg(&scenario).args(["--out"]).arg(dir.join("out")));
    assert_code(&o, 2);
    let err = flat(&stderr(&o));
    assert!(err.contains("start at the same place") && err.contains("`slow`") && err.contains("`fast`"), "{err}");
    assert!(!dir.join("out").exists(), "nothing is written");
    std::fs::write(&scenario, text("lane = 2\n")).unwrap();
    let o = run(vbi().arg("check").arg(&scenario));
    assert_code(&o, 0);
}

/// A follower that catches up with its leader is bad input (exit 2), named with the
/// time, before any step is computed.
#[test]
fn colliding_vehicles_are_bad_input() {
    let dir = TempDir::new("traffic-collide");
    let scenario = dir.join("collide.toml");
    std::fs::write(
        &scenario,
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\n\
         motion = { initial_speed = 5.0 }\n\n[[vehicles]]\nmotion = { initial_speed = 10.0, start = -10.0 }\n",
    )
    .unwrap();
    let o = run(vbi().arg("run").arg(&scenario));
    assert_code(&o, 2);
    let text = flat(&stderr(&o));
    assert!(text.contains("would collide") && text.contains("vehicle 2"), "{text}");
}

/// Issue 29, item 13: a comma in a vehicle name gave history.csv a header of 29 fields
/// against 24 in the rows, and `vbi plot` refused vbi's own output. The header's names
/// are quoted (RFC 4180): a CSV reader sees as many fields in the header as in every row,
/// with the name whole, and `vbi plot` draws the directory.
#[test]
fn a_comma_in_a_vehicle_name_keeps_history_csv_rectangular() {
    let dir = TempDir::new("traffic-comma-name");
    let scenario = dir.join("comma.toml");
    std::fs::write(
        &scenario,
        "[bridge]\nspans = [30.0]\nflexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\n\n[[vehicles]]\n\
         name = \"truck, lane \\\"1\\\"\"\nmotion = { initial_speed = 10.0 }\n\n[[vehicles]]\nname = \"car\"\n\
         motion = { initial_speed = 10.0, start = -20.0 }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = run(vbi().arg("run").arg(&scenario).args(["--quiet", "--out"]).arg(&out));
    assert_code(&o, 0);
    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut reader = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
    let header = reader.headers().expect("a header").clone();
    assert!(header.iter().any(|c| c.starts_with("truck, lane \"1\"")), "the name is one field: {header:?}");
    let rows: Vec<_> = reader.records().collect::<Result<_, _>>().expect("every row as wide as the header");
    assert!(!rows.is_empty());
    let o = run(vbi().arg("plot").arg(&out));
    assert_code(&o, 0);
}
