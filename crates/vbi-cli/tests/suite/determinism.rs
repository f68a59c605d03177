//! Results do not depend on the number of threads (issue 4, "Must show"; house style
//! habit 8): each Monte Carlo sample has its own random stream derived from (seed,
//! index), and the statistics are reduced in a fixed order.

use crate::common::*;

fn run_with_threads(threads: &str, out: &std::path::Path, seed: &str) {
    let o = run(vbi()
        .env("RAYON_NUM_THREADS", threads)
        .args(["run", "example1", "--samples", "300", "--seed", seed, "--quiet", "--out"])
        .arg(out));
    assert_code(&o, 0);
}

/// Example 1 with 300 samples (several 64-sample blocks, so two threads really split the
/// work) under RAYON_NUM_THREADS=1 and =2: summary.json, samples.csv, envelope.csv,
/// history.csv and manifest.json are byte-identical. A different seed changes
/// samples.csv, so the comparison can fail.
#[test]
fn one_and_two_threads_give_identical_files() {
    let dir = TempDir::new("threads");
    let (one, two, other) = (dir.join("t1"), dir.join("t2"), dir.join("seed2"));
    run_with_threads("1", &one, "1");
    run_with_threads("2", &two, "1");
    let names = ["summary.json", "samples.csv", "envelope.csv", "history.csv", "manifest.json"];
    assert_eq!(entries(&one), {
        let mut v = names.to_vec();
        v.sort();
        v
    });
    for name in names {
        let a = std::fs::read(one.join(name)).unwrap();
        let b = std::fs::read(two.join(name)).unwrap();
        assert!(a == b, "{name} differs between RAYON_NUM_THREADS=1 and 2");
    }
    let (_, rows) = csv(&std::fs::read_to_string(one.join("samples.csv")).unwrap());
    assert_eq!(rows.len(), 300);
    run_with_threads("2", &other, "2");
    assert_ne!(std::fs::read(one.join("samples.csv")).unwrap(), std::fs::read(other.join("samples.csv")).unwrap());
}
