//! libFuzzer target: scenario parsing, validation, model building and the step plan
//! (see `vbi_fuzz::exercise`). Run with `scripts/fuzz.sh`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = vbi_fuzz::exercise_bytes(data);
});
