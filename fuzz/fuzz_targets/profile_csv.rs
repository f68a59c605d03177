//! libFuzzer target: the measured-profile CSV reader (`road.profile_file`), see
//! `vbi_fuzz::exercise_profile`. Run with `scripts/fuzz.sh SECONDS libfuzzer profile_csv`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = vbi_fuzz::exercise_profile(data);
});
