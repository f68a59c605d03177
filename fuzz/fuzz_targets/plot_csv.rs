//! libFuzzer target: the CSV readers of `vbi plot` (history, envelope, sweep) and the
//! SVG drawing of what they read, see `vbi_fuzz::exercise_plot`. Run with
//! `scripts/fuzz.sh SECONDS libfuzzer plot_csv`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = vbi_fuzz::exercise_plot(data);
});
