//! Beyond the paper: the vehicle's state when it enters the bridge.

use vbi_plot::{Section, Table};

use super::verdict;
use super::{LiftOffTally, SPEEDS, Study, f, ov, s, table};
use crate::error::CliError;
use vbi_output::OutputDir;

/// Example 1 at constant speed on the Poor road: equilibrium against stationary entry,
/// for the non-stationary and spatial inputs.
pub(super) fn section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let mut rows = Vec::new();
    let mut lift = LiftOffTally::default();
    // stationary − equilibrium by input: (v0, difference, combined SE)
    let mut growth: [Vec<(f64, f64, f64)>; 2] = [Vec::new(), Vec::new()];
    let mut z = Vec::new();
    let mut ratios = Vec::new();
    for v0 in SPEEDS {
        for (k, (input, label)) in [("nonstationary", "non-stationary"), ("spatial", "spatial")].into_iter().enumerate()
        {
            let mut stats = Vec::new();
            let mut shown = Vec::new();
            for entry in ["equilibrium", "stationary"] {
                let c = study.cell(
                    "example1",
                    ov(&[
                        ("motion.initial_speed", f(v0)),
                        ("motion.acceleration", f(0.0)),
                        ("road.class", s("poor")),
                        ("road.input", s(input)),
                        ("vehicle.entry_state", s(entry)),
                    ]),
                )?;
                lift.add(&c, &format!("v0 = {v0} m/s, {label} inputs, {entry} entry"));
                stats.push(c.mc.probes[0].impact_factor);
                shown.push(c.ci(0));
            }
            let (d, se) = verdict::difference(&stats[1], &stats[0]);
            growth[k].push((v0, d, se));
            z.push(d / se);
            ratios.push(stats[1].mean / stats[0].mean);
            rows.push(vec![
                format!("{v0}"),
                label.to_string(),
                shown[0].clone(),
                shown[1].clone(),
                format!("{d:+.3} ± {:.3}", 1.96 * se),
                format!("{:+.1}", d / se),
                format!("{:.2}", stats[1].mean / stats[0].mean),
            ]);
        }
    }
    let t = table(
        out,
        Table {
            id: "entry_state".into(),
            caption: format!(
                "Example 1, constant speed, Poor road (ISO C): mid-span impact factor with the vehicle entering in static equilibrium and in its stationary random state, mean ± 95 % half-width, {} samples",
                study.samples
            ),
            header: vec![
                "v0 (m/s)".into(),
                "input".into(),
                "equilibrium entry".into(),
                "stationary entry".into(),
                "stationary − equilibrium (95 %)".into(),
                "difference (combined SE)".into(),
                "ratio".into(),
            ],
            rows,
        },
    )?;
    let significant = z.iter().filter(|&&v| v.abs() > 1.96).count();
    let positive = z.iter().filter(|&&v| v > 1.96).count();
    let fold = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    let (z_lo, z_hi) = fold(&z);
    let (r_lo, r_hi) = fold(&ratios);
    let direction = if positive == z.len() {
        "the stationary entry raises the mean impact factor in every case".to_string()
    } else if significant == 0 {
        "no difference is resolved".to_string()
    } else {
        format!("the difference is significant in {significant} of {} cases, positive in {positive}", z.len())
    };
    study.conclude(
        super::conclusions::Topic::EntryState,
        format!(
            "<b>Entry state and contact:</b> a truck that enters in its random steady state gives {r_lo:.2}–{r_hi:.2}× the mean I of one that starts in equilibrium at the entry (Example 1, constant speed, Poor road, {z_lo:+.1} to {z_hi:+.1} combined SE; table “entry state”)"
        ),
    );
    let mut slopes = Vec::new();
    for (k, label) in ["non-stationary", "spatial"].iter().enumerate() {
        let x: Vec<f64> = growth[k].iter().map(|g| g.0).collect();
        let d: Vec<f64> = growth[k].iter().map(|g| g.1).collect();
        let se: Vec<f64> = growth[k].iter().map(|g| g.2).collect();
        let slope = verdict::slope(&x, &d, &se);
        let how = match slope.significant_sign() {
            Some(s) if s > 0.0 => "grows with speed",
            Some(_) => "shrinks with speed",
            None => "has no resolved trend with speed",
        };
        let name = if *label == "spatial" { "Spatial" } else { "Non-stationary" };
        slopes.push(format!("{name}: the difference {how}, slope {} per m/s", slope.show()));
    }
    Ok(Section {
        heading: "Beyond the paper — the vehicle's state at entry".into(),
        paragraphs: vec![
            "A truck that has been driving on the rough road arrives at the bridge already bouncing and pitching. On a random road vbi therefore starts it, by default, in its random steady state of driving at the initial speed on that road (<code>vehicle.entry_state = \"stationary\"</code>), jointly with the road: a Lyapunov-conditional draw for the time-domain Padé inputs, a run-up for the spatial road. The paper's zero initial conditions correspond to a start at rest in static equilibrium at the entry (<code>entry_state = \"equilibrium\"</code>), as if the truck had driven onto the rough road from a smooth one. Example 1 at constant speed (a = 0), Poor road.".into(),
            format!(
                "<b>Measured:</b> {direction}: stationary − equilibrium is {z_lo:+.1} to {z_hi:+.1} combined SE, and the stationary-entry mean is {r_lo:.2}–{r_hi:.2}× the equilibrium one. {}.",
                slopes.join("; ")
            ),
            lift.sentence(),
        ],
        figures: Vec::new(),
        tables: vec![t],
    })
}
