//! Figs. 2 and 3: the wheel inputs over time, one sample with the exact ±σ(t).

use super::*;

/// A schedule for wheel-input figures: the two axles of the paper's truck.
fn wheel_schedule(motion: Motion, duration: f64, dt: f64) -> Result<WheelSchedule, CliError> {
    let truck = vbi::vehicle::VehicleKind::Truck5Dof.defaults().build()?;
    let offsets = truck.wheels.iter().map(|w| w.offset).collect();
    Ok(WheelSchedule::from_motion(&motion, offsets, dt, (duration / dt).round() as usize))
}

/// Figs. 2 and 3: wheel inputs over time, one sample with the theoretical ±σ(t).
pub(super) fn wheel_input_section(out: &mut OutputDir, study: &mut Study) -> Result<Section, CliError> {
    let spectrum = RoadSpectrum::iso_class(vbi::road::spectrum::RoadClass::B);
    let cases: [(&str, &str, InputModel, InitialState, Motion, f64); 4] = [
        (
            "fig2ab",
            "Fig. 2(a, b): non-stationary inputs, accelerating from rest at 2 m/s² (zero initial state, as in the paper)",
            InputModel::Nonstationary,
            InitialState::Zero,
            Motion { start: 0.0, initial_speed: 0.0, law: SpeedLaw::Uniform { acceleration: 2.0, max_speed: None } },
            10.0,
        ),
        (
            "fig2cd",
            "Fig. 2(c, d): non-stationary inputs, decelerating from 20 m/s at −4 m/s² (stops at 5 s; zero initial state)",
            InputModel::Nonstationary,
            InitialState::Zero,
            Motion { start: 0.0, initial_speed: 20.0, law: SpeedLaw::Uniform { acceleration: -4.0, max_speed: None } },
            7.0,
        ),
        (
            "fig3a",
            "Fig. 3(a): stationary inputs at 5 m/s",
            InputModel::Stationary,
            InitialState::Stationary,
            Motion { start: 0.0, initial_speed: 5.0, law: SpeedLaw::Constant },
            10.0,
        ),
        (
            "fig3b",
            "Fig. 3(b): stationary inputs at 10 m/s",
            InputModel::Stationary,
            InitialState::Stationary,
            Motion { start: 0.0, initial_speed: 10.0, law: SpeedLaw::Constant },
            10.0,
        ),
    ];
    let mut figures = Vec::new();
    let mut envelopes = Vec::new();
    for (id, caption, model, initial, motion, duration) in cases {
        let sch = wheel_schedule(motion, duration, 0.005)?;
        let mut road = RandomRoad::new(spectrum, model, 7);
        road.initial = initial;
        let points = sch.point_count();
        let (mut e, mut r) = (vec![0.0; points * 2], vec![0.0; points * 2]);
        vbi::road::WheelInputGenerator::generate(&road, &sch, 0, &mut e, &mut r)?;
        let sigma = road.input_std(&sch)?;
        let title = match id {
            "fig2ab" => "Fig. 2(a, b): from rest at 2 m/s², non-stationary",
            "fig2cd" => "Fig. 2(c, d): from 20 m/s at −4 m/s², non-stationary",
            "fig3a" => "Fig. 3(a): 5 m/s, stationary",
            _ => "Fig. 3(b): 10 m/s, stationary",
        };
        let mut chart = Chart::new(title, "time (s)", "wheel input q (mm)");
        for (w, name) in [(0usize, "front wheel"), (1, "rear wheel")] {
            let y: Vec<f64> = (0..points).map(|n| e[n * 2 + w] * 1e3).collect();
            chart.series.push(Series {
                label: format!("{name}, one sample"),
                x: sch.times.clone(),
                y,
                style: LineStyle::Solid,
                color: Some(w),
            });
            let sg: Vec<f64> = sigma[w].iter().map(|v| v * 1e3).collect();
            chart.bands.push(Band {
                label: format!("{name}, theoretical ±σ(t)"),
                x: sch.times.clone(),
                lower: sg.iter().map(|v| -v).collect(),
                upper: sg.clone(),
                color: Some(w),
            });
        }
        figures.push(figure(out, id, caption, &chart)?);
        study.bar.inc(1);
        envelopes.push((id, sch.times.clone(), sigma));
    }
    // What the exact envelopes show, measured.
    let mut measured = Vec::new();
    let flat = envelopes
        .iter()
        .filter(|(id, ..)| id.starts_with("fig3"))
        .flat_map(|(_, _, sigma)| sigma.iter())
        .map(|sg| {
            let (lo, hi) = sg.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
            (hi - lo) / hi
        })
        .fold(0.0, f64::max);
    let class = if flat < 0.01 { Class::Reproduced } else { Class::Unexplained };
    measured.push(format!(
        "Stationary model (Fig. 3): σ(t) of both wheels varies by at most {:.2} % of its largest value over the run (the paper's Fig. 3 shows a constant envelope; criterion: under 1 %): <b>{}</b>.",
        100.0 * flat,
        class.word()
    ));
    study.find(
        "Fig. 3, stationary inputs: a constant envelope",
        class,
        format!("σ(t) varies by {:.2} % over the run", 100.0 * flat),
        "constant".into(),
        "under 1 % of its largest value",
    );
    if let Some((_, times, sigma)) = envelopes.iter().find(|(id, ..)| *id == "fig2cd") {
        // Decelerating from 20 m/s at −4 m/s²: stops at 5 s.
        let front = &sigma[0];
        let stop = times.iter().position(|&t| t >= 5.0).unwrap_or(times.len() - 1);
        let largest_drop = front[..=stop].windows(2).map(|w| w[0] - w[1]).fold(0.0, f64::max);
        let after = front[stop..].iter().fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
        let frozen = (after.1 - after.0) / after.1;
        // The paper reads its Fig. 2(c, d) as an amplitude that shrinks with the speed; the
        // exact σ(t) never decreases (model notes §6): where it does not, the paper errs.
        let class = if largest_drop <= 1e-6 * front[stop] { Class::PaperError } else { Class::Unexplained };
        measured.push(format!(
            "Non-stationary model, Fig. 2(c, d): the paper reads the amplitude as shrinking with the speed. The exact front-wheel σ(t) grows from {:.2} mm at t = 0 to {:.2} mm at the stop while the speed falls from 20 m/s to 0; its largest decrease between two steps is {:.1e} mm. After the stop σ stays within {:.2} % of {:.2} mm: it freezes. The paper's reading: <b>{}</b>. In distance travelled, the front-wheel variance obeys dV/ds = −4π n<sub>c</sub> V + b² whatever the speed (model notes §6): it depends on how far the wheel has gone, not on how fast; what changes with speed is how quickly the input varies in time. The front-wheel model is therefore exactly the spatial road sampled at s(t); only the rear wheel's first-order Padé delay differs.",
            1e3 * front[0],
            1e3 * front[stop],
            1e3 * largest_drop,
            100.0 * frozen,
            1e3 * front[stop],
            if class == Class::PaperError { "not borne out (paper-error)" } else { "borne out" }
        ));
        study.find(
            "Fig. 2(c, d): the non-stationary amplitude shrinking with speed while braking",
            class,
            format!("the exact front-wheel σ never decreases: largest step decrease {:.1e} mm", 1e3 * largest_drop),
            "shrinks with speed".into(),
            "σ(t) must decrease somewhere while the speed falls; model notes §6: dV/ds = −4π n_c V + b² depends on the distance, not the speed",
        );
    }
    let mut paragraphs = vec![
        "Road class Average (ISO B, G<sub>d</sub>(n<sub>0</sub>) = 64·10⁻⁶ m³), ISO convention, shaped spectrum with n<sub>c</sub> = 0.011 cycles/m. The shaded bands are the exact ±σ(t) of each model, propagated step by step with the same exact discretization the samples use. The non-stationary cases start from the paper's zero initial state.".into(),
    ];
    paragraphs.extend(measured);
    Ok(Section { heading: "Figs. 2 and 3 — wheel inputs over time".into(), paragraphs, figures, tables: Vec::new() })
}
