//! Beyond the paper: the Padé rear wheel against the exact delay and the spatial road.

use super::*;

/// Beyond the paper: how much the paper's Padé rear wheel (Eq. 24) moves the impact
/// factor, against the exact delay (`road.trailing = "exact"`) and the spatial road.
pub(super) fn rear_wheel_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    let mut biases = Vec::new();
    for v0 in SPEEDS {
        for a in [0.0, 4.0] {
            let base = [("motion.initial_speed", f(v0)), ("motion.acceleration", f(a)), ("road.class", s("average"))];
            let run = |study: &mut Study, extra: &[(&str, toml::Value)]| {
                let mut pairs = base.to_vec();
                pairs.extend_from_slice(extra);
                study.cell("example1", ov(&pairs))
            };
            let spatial = run(study, &[("road.input", s("spatial"))])?;
            let mut time_domain = Vec::new();
            for input in ["nonstationary", "stationary"] {
                for trailing in ["pade", "exact"] {
                    time_domain.push(run(study, &[("road.input", s(input)), ("road.trailing", s(trailing))])?);
                }
            }
            let stat = |c: &Cell| c.mc.probes[0].impact_factor;
            let (pade, exact, exact_road) = (stat(&time_domain[0]), stat(&time_domain[1]), stat(&spatial));
            let difference = |x: &SummaryStats, y: &SummaryStats| {
                let d = x.mean - y.mean;
                (d, d / x.sem.hypot(y.sem))
            };
            let (bias, bias_z) = difference(&pade, &exact);
            let (gap, gap_z) = difference(&exact_road, &exact);
            biases.push((bias / exact.mean, bias_z, gap_z));
            rows.push(vec![
                format!("{v0}"),
                format!("{a}"),
                spatial.ci(0),
                time_domain[0].ci(0),
                time_domain[1].ci(0),
                time_domain[2].ci(0),
                time_domain[3].ci(0),
                format!("{bias:+.3} ({bias_z:+.1} SE)"),
                format!("{gap:+.3} ({gap_z:+.1} SE)"),
            ]);
        }
    }
    let t = table(
        out,
        Table {
            id: "rear_wheel".into(),
            caption: "Example 1, truck, Average road (ISO): mid-span impact factor with the paper's Padé rear wheel \
                      and with the exact delay"
                .into(),
            header: vec![
                "v0 (m/s)".into(),
                "a (m/s²)".into(),
                "spatial".into(),
                "non-stationary, Padé (paper)".into(),
                "non-stationary, exact delay".into(),
                "stationary, Padé (paper)".into(),
                "stationary, exact delay".into(),
                "Padé − exact, non-stationary".into(),
                "spatial − exact, non-stationary".into(),
            ],
            rows,
        },
    )?;
    let fold = |pick: &dyn Fn(&(f64, f64, f64)) -> f64| {
        biases.iter().map(pick).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), b| (l.min(b), h.max(b)))
    };
    let (lo, hi) = fold(&|b| b.0);
    let (z_lo, z_hi) = fold(&|b| b.1);
    let gap_worst = biases.iter().map(|b| b.2.abs()).fold(0.0, f64::max);
    Ok(Section {
        heading: "Beyond the paper — the rear wheel's Padé delay against the exact delay".into(),
        paragraphs: vec![
            "The paper gives the truck's rear wheel the front wheel's input through a first-order Padé approximation of the delay τ = l/v (its Eq. 24). The three input models share one PSD per wheel, but a two-axle vehicle also feels the cross-correlation of its two wheel inputs, which the Padé delay gets wrong: its correlation with the exact delay is 0.92 at the truck's 4.2 m wheelbase (docs/road.md §3). With <code>road.trailing = \"exact\"</code> each trailing wheel sees the road the front wheel saw at the same point, as on the spatial road.".into(),
            format!("<b>Measured here:</b> the Padé delay moves the non-stationary mean impact factor by {:+.1} % to {:+.1} % of its exact-delay value ({z_lo:+.1} to {z_hi:+.1} combined SE){}. The non-stationary model with the exact delay and the spatial road differ by at most {gap_worst:.1} combined SE. Longer runs settle both questions (docs/monte-carlo.md §4: 10 000 samples per model on the Poor road at a constant 10 m/s put the Padé model +0.030 (+15 SE) above the spatial road, while the exact delay is within 1 SE of it, at constant speed and while accelerating at 4 m/s²). Intervals are 95 % (mean ± 1.96 SE); the SE columns treat the two estimates as independent, although every cell uses the same seed.", 100.0 * lo, 100.0 * hi, if lo < 0.0 && hi > 0.0 { ", in both directions: its sign depends on the case" } else { "" }),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}
