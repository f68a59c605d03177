//! Frýba's series solution for a constant force crossing a simply supported beam.
//!
//! L. Frýba, *Vibration of Solids and Structures under Moving Loads* (1972/1999), §1:
//! an undamped Euler–Bernoulli beam (span L, EI, m) under a force P entering at t = 0
//! with speed v. With Ω = πv/L, ω_n = (nπ/L)²√(EI/m) and α = Ω/ω₁,
//!
//! ```text
//! y(x,t) = (2PL³/π⁴EI) Σ_n  [sin(nΩt) − (α/n)·sin(ω_n t)] / (n⁴(1 − α²/n²)) · sin(nπx/L)
//! ```
//! (downward positive, valid while the force is on the beam, 0 ≤ t ≤ L/v).

use std::f64::consts::PI;

/// Downward deflection at `x` and time `t` (0 ≤ t ≤ L/v) of a simply supported,
/// undamped beam under a force `load` (N) moving at `speed` (m/s), summed over `terms`
/// modes. Units: m, N·m², kg/m, s.
pub fn fryba_deflection(
    x: f64,
    t: f64,
    length: f64,
    flexural_rigidity: f64,
    mass_per_length: f64,
    load: f64,
    speed: f64,
    terms: usize,
) -> f64 {
    let omega1 = (PI / length).powi(2) * (flexural_rigidity / mass_per_length).sqrt();
    let big_omega = PI * speed / length;
    let alpha = big_omega / omega1;
    let scale = 2.0 * load * length.powi(3) / (PI.powi(4) * flexural_rigidity);
    let mut sum = 0.0;
    for n in 1..=terms {
        let nf = n as f64;
        let omega_n = nf * nf * omega1;
        let denominator = nf.powi(4) * (1.0 - alpha * alpha / (nf * nf));
        let time_part = (nf * big_omega * t).sin() - alpha / nf * (omega_n * t).sin();
        sum += time_part / denominator * (nf * PI * x / length).sin();
    }
    scale * sum
}

/// The largest mid-span dynamic amplification during the crossing: max over
/// 0 ≤ t ≤ L/v of y(L/2, t) / (P·L³/(48·EI)), for speed parameter α = πv/(ω₁L).
/// Evaluated on `samples` equally spaced times with `terms` modes.
pub fn fryba_midspan_daf(alpha: f64, terms: usize, samples: usize) -> f64 {
    // The amplification depends on α alone: use a unit beam.
    let (length, ei, m, load) = (1.0, 1.0, 1.0, 1.0);
    let omega1 = PI * PI;
    let speed = alpha * omega1 * length / PI;
    let crossing = length / speed;
    let static_midspan = load * length.powi(3) / (48.0 * ei);
    (0..=samples)
        .map(|k| {
            let t = crossing * k as f64 / samples as f64;
            fryba_deflection(0.5 * length, t, length, ei, m, load, speed, terms)
        })
        .fold(f64::NEG_INFINITY, f64::max)
        / static_midspan
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Model notes §8 (Frýba): mid-span DAF 1.0965 (α = 0.1), 1.0653 (0.2), 1.4105 (0.3),
    /// 1.7054 (0.5), 1.7317 (0.617). The series with 60 terms on 20 000 time samples
    /// reproduces them to 0.1 %: the series converges as 1/n⁴ and the time grid
    /// resolves the peak to better than 1e-5 relative.
    #[test]
    fn series_reproduces_frybas_published_amplification() {
        for (alpha, target) in [(0.1, 1.0965), (0.2, 1.0653), (0.3, 1.4105), (0.5, 1.7054), (0.617, 1.7317)] {
            let daf = fryba_midspan_daf(alpha, 60, 20_000);
            assert!((daf / target - 1.0).abs() < 1e-3, "alpha {alpha}: {daf} vs {target}");
        }
    }

    /// A crawling force gives the static influence line: y(L/2) with the force at
    /// mid-span equals P·L³/(48·EI) (to the series truncation, 1e-6).
    #[test]
    fn crawling_force_gives_static_midspan_deflection() {
        let (l, ei, m, p, v) = (30.0, 9.6e9, 1.5e4, 1.0e5, 1e-4);
        let t = 0.5 * l / v;
        let y = fryba_deflection(0.5 * l, t, l, ei, m, p, v, 200);
        let target = p * l.powi(3) / (48.0 * ei);
        assert!((y / target - 1.0).abs() < 1e-6, "{y} vs {target}");
    }
}
