//! The corpus of bad scenarios in `tests/bad/*.toml`: each must be rejected with a
//! diagnostic that names the offending key. The first line of each file says which:
//! `# expect: <key path>` (or `# expect: syntax` for malformed TOML); the second says
//! what is wrong. The rendered diagnostics are snapshotted so that any change of
//! wording is a visible diff (`INSTA_UPDATE=always cargo test -p vbi-scenario` to
//! accept new ones).

use std::path::PathBuf;

use vbi_scenario::{ErrorKind, parse_scenario};

fn corpus() -> Vec<(String, String)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/bad exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().to_string();
            (name, std::fs::read_to_string(&p).expect("readable file"))
        })
        .collect()
}

#[test]
fn corpus_is_large_enough() {
    assert!(corpus().len() >= 40, "only {} bad scenarios", corpus().len());
}

#[test]
fn every_bad_scenario_is_rejected_naming_its_key() {
    let mut failures = Vec::new();
    for (name, text) in corpus() {
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{name}: first line must be `# expect: <key path>`"))
            .trim()
            .to_string();
        let origin = format!("{name}.toml");
        match parse_scenario(&text, &origin) {
            Ok(_) => failures.push(format!("{name}: accepted, expected an error about `{expect}`")),
            Err(e) => {
                if expect == "syntax" {
                    if e.kind() != ErrorKind::Syntax {
                        failures.push(format!("{name}: expected a syntax error, got {:?}: {e}", e.kind()));
                    }
                } else {
                    if e.key_path() != Some(expect.as_str()) {
                        failures.push(format!("{name}: key path {:?}, expected `{expect}`: {e}", e.key_path()));
                    }
                    if !e.message().contains(&expect) {
                        failures.push(format!("{name}: message does not name `{expect}`: {e}"));
                    }
                }
                if e.span().is_none() && !matches!(name.as_str(), "missing_bridge" | "missing_motion") {
                    failures.push(format!("{name}: no span to point at: {e}"));
                }
                assert!(e.is_input_error());
            }
        }
    }
    assert!(failures.is_empty(), "{} failures:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn rendered_diagnostics_match_snapshots() {
    for (name, text) in corpus() {
        let origin = format!("{name}.toml");
        let rendered = match parse_scenario(&text, &origin) {
            Ok(_) => "accepted".to_string(),
            Err(e) => e.render_plain(),
        };
        insta::assert_snapshot!(name, rendered);
    }
}

/// The misspellings in the corpus get the nearest valid key or word suggested.
#[test]
fn misspellings_get_suggestions() {
    let cases = [
        ("unknown_bridge_key", "did you mean `spans`?"),
        ("unknown_motion_key", "did you mean `initial_speed`?"),
        ("unknown_segment_key", "did you mean `from`?"),
        ("unknown_top_table", "did you mean `bridge`?"),
        ("unknown_vehicle_parameter", "did you mean `kf`?"),
        ("unknown_road_key", "did you mean `class`?"),
        ("unknown_vehicle_model", "did you mean \"truck-5dof\"?"),
        ("misspelt_class", "did you mean \"average\"?"),
        ("unknown_input", "did you mean \"nonstationary\"?"),
        ("sweep_unknown_path", "did you mean `motion.initial_speed`?"),
    ];
    let corpus = corpus();
    for (name, hint) in cases {
        let text = &corpus.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name}")).1;
        let e = parse_scenario(text, name).expect_err(name);
        let help = e.help_text().unwrap_or("");
        assert!(help.contains(hint), "{name}: help {help:?} lacks {hint:?}");
    }
}
