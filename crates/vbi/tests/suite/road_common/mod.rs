//! Helpers shared by the road tests: schedules in closed form and simple statistics.
#![allow(dead_code)]

use vbi::road::WheelSchedule;

/// Uniform acceleration `a` (m/s², negative brakes to rest and then holds) from speed
/// `v0` (m/s) at position `start` (m), sampled every `dt` s for `steps` steps, with the
/// given wheel offsets (m behind the front axle). Closed-form kinematics.
pub fn uniform_schedule(start: f64, v0: f64, a: f64, dt: f64, steps: usize, offsets: &[f64]) -> WheelSchedule {
    let stop = if a < 0.0 { Some(v0 / -a) } else { None };
    let mut times = Vec::with_capacity(steps + 1);
    let mut position = Vec::with_capacity(steps + 1);
    let mut speed = Vec::with_capacity(steps + 1);
    let mut acceleration = Vec::with_capacity(steps + 1);
    for n in 0..=steps {
        let t = n as f64 * dt;
        let te = stop.map_or(t, |ts| t.min(ts));
        times.push(t);
        position.push(start + v0 * te + 0.5 * a * te * te);
        let moving = stop.is_none_or(|ts| t < ts);
        speed.push(if moving { v0 + a * t } else { 0.0 });
        acceleration.push(if moving { a } else { 0.0 });
    }
    WheelSchedule {
        time_step: dt,
        times,
        front_position: position,
        speed,
        acceleration,
        wheel_offsets: offsets.to_vec(),
        vehicles: Vec::new(),
        wheel_vehicle: Vec::new(),
    }
}

/// Distance travelled by time t under [`uniform_schedule`]'s law, m.
pub fn distance(v0: f64, a: f64, t: f64) -> f64 {
    let te = if a < 0.0 { t.min(v0 / -a) } else { t };
    v0 * te + 0.5 * a * te * te
}

/// Mean and standard error of the mean of independent values.
pub fn mean_and_se(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}
