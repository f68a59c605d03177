//! Every scenario shipped in `examples/` parses and validates.

use std::path::PathBuf;

use vbi_scenario::parse_scenario;

fn examples_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

#[test]
fn every_example_parses() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(examples_dir())
        .expect("examples/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    // example1, example1_smooth, example2, example3 at least.
    assert!(files.len() >= 4, "found only {files:?}");
    for file in files {
        let text = std::fs::read_to_string(&file).expect("readable example");
        let origin = file.file_name().unwrap().to_string_lossy().to_string();
        match parse_scenario(&text, &origin) {
            Ok(spec) => assert!(spec.warnings.is_empty(), "{origin}: unexpected warnings {:?}", spec.warnings),
            Err(e) => panic!("{origin} does not parse:\n{}", e.render_plain()),
        }
    }
}
