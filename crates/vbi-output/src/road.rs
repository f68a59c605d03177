//! The files of `vbi road`: a sampled profile, and what each wheel of a scenario sees.

use vbi::road::profile::GriddedProfile;

/// A profile as CSV: the header `x,elevation`, then one line per grid point (x in m
/// with 6 decimals, elevation in m, positive up, with 9 significant decimals). The
/// format `road.profile_file` reads.
pub fn profile_csv(profile: &GriddedProfile) -> String {
    let mut text = String::with_capacity(profile.elevation.len() * 28);
    text.push_str("x,elevation\n");
    for (k, z) in profile.elevation.iter().enumerate() {
        text.push_str(&format!("{:.6},{:.9e}\n", profile.start + k as f64 * profile.step, z));
    }
    text
}

/// The wheel inputs of a run as CSV: `time,wheel_1,…` (s; m, positive up), one line
/// per time point; `elevation` holds the `wheels` values of each time point in turn.
pub fn wheel_inputs_csv(times: &[f64], elevation: &[f64], wheels: usize) -> String {
    let mut text = String::from("time");
    for j in 1..=wheels {
        text.push_str(&format!(",wheel_{j}"));
    }
    text.push('\n');
    for (n, t) in times.iter().enumerate() {
        text.push_str(&format!("{t:.6}"));
        for j in 0..wheels {
            text.push_str(&format!(",{:.9e}", elevation[n * wheels + j]));
        }
        text.push('\n');
    }
    text
}

/// The mass-normalized mode shapes as CSV: `x` (m) then `mode_1…` (φᵢ(x), kg^-1/2,
/// vertical, positive up; φᵀMφ = 1) at `points` evenly spaced points over the deck,
/// ends included.
pub fn mode_shapes_csv(bridge: &vbi::bridge::Bridge, points: usize) -> String {
    let modes = bridge.mode_count();
    let mut s = String::from("x");
    for i in 1..=modes {
        s.push_str(&format!(",mode_{i}"));
    }
    s.push('\n');
    let length = bridge.length();
    let mut phi = vec![0.0; modes];
    let points = points.max(2);
    for k in 0..points {
        let x = length * k as f64 / (points - 1) as f64;
        bridge.mode_values(x, &mut phi);
        s.push_str(&format!("{x:.9e}"));
        for v in &phi {
            s.push_str(&format!(",{v:.9e}"));
        }
        s.push('\n');
    }
    s
}
