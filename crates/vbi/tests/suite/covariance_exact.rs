//! Covariance propagation against the simulator itself, without sampling error.
//!
//! The response of `simulate` is affine in the wheel inputs, and the time-domain road
//! models are linear in their standard-normal draws: the initial state is L0·ξ0 and
//! every step adds L_n·ξ_n (L L ᵀ = Q). Every response y_n is therefore
//! y_smooth,n + Σ_sources c_n(source)·ξ(source) with independent unit ξ, so its exact
//! ensemble variance is Σ c_n(source)². Each c_n(source) is obtained by running
//! `simulate` on the deterministic input of one unit source (built from the road's own
//! public transition, `RoadStateSpace::transition`, and `lower_cholesky`) and
//! subtracting the smooth run. This is an independent route to the same number: it
//! uses the plan through `simulate`, the contact force through `HistoryRecorder`, and
//! nothing of `propagate_covariance`. The two must agree to rounding.

use crate::common;

use common::*;
use vbi::analysis::covariance::{CovarianceResult, CovarianceSettings, propagate_covariance};
use vbi::analysis::{HistoryRecorder, ProbeGeometry, RunHistory, probe_references, run_once};
use vbi::bridge::{Bridge, paper};
use vbi::model::Model;
use vbi::motion::{Motion, SpeedLaw};
use vbi::road::inputs::{InitialState, InputModel, RandomRoad, lower_cholesky};
use vbi::road::spectrum::{RoadClass, RoadSpectrum};
use vbi::road::{ProfileInputs, SmoothRoad};
use vbi::solve::{StepPlan, simulate};

fn example1(motion: Motion, overrides: &[(&str, f64)]) -> Model {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    model(bridge, vehicle("truck-5dof", overrides), motion, 0.005, vec![7.5, 15.0])
}

fn braking() -> Motion {
    Motion {
        start: 0.0,
        initial_speed: 10.0,
        law: SpeedLaw::Braking { position: 10.0, deceleration: 5.0, rise_time: 0.3 },
    }
}

fn road(model: InputModel, initial: InitialState) -> RandomRoad {
    let mut r = RandomRoad::new(RoadSpectrum::iso_class(RoadClass::B), model, 7);
    r.initial = initial;
    r
}

fn history(model: &Model, plan: &StepPlan, elevation: &[f64], rate: &[f64]) -> RunHistory {
    let geometry = ProbeGeometry::new(&model.bridge, &model.probes);
    let names = model.vehicle.wheels.iter().map(|w| w.name.clone()).collect();
    let mut rec = HistoryRecorder::new(geometry, names, true);
    simulate(plan, elevation, rate, &mut rec).unwrap();
    rec.history
}

/// Exact variances by superposition of unit sources: (deflection, moment, contact force),
/// each `[row][time point]`.
fn impulse_variances(model: &Model, plan: &StepPlan, road: &RandomRoad) -> [Vec<Vec<f64>>; 3] {
    let schedule = &plan.schedule;
    let (space, index) = road.state_space(schedule).unwrap();
    let d = space.dimension();
    let nw = plan.wheels();
    let points = schedule.point_count();
    let dt = schedule.time_step;
    // Per-step transitions and noise factors, as the generator takes Δs.
    let mut phis = Vec::with_capacity(points - 1);
    let mut factors = Vec::with_capacity(points - 1);
    for n in 0..points - 1 {
        let ds = match road.model {
            InputModel::Stationary => schedule.speed[0] * dt,
            _ => schedule.front_position[n + 1] - schedule.front_position[n],
        }
        .max(0.0);
        let (mut phi, mut q, mut l) = (vec![0.0; d * d], vec![0.0; d * d], vec![0.0; d * d]);
        space.transition(ds, &mut phi, &mut q);
        lower_cholesky(&q, d, &mut l);
        phis.push(phi);
        factors.push(l);
    }
    let mut sources: Vec<(usize, Vec<f64>)> = Vec::new(); // (time point where it enters, x)
    if road.initial == InitialState::Stationary {
        let mut l0 = vec![0.0; d * d];
        lower_cholesky(&space.stationary_covariance(), d, &mut l0);
        for i in 0..d {
            sources.push((0, (0..d).map(|r| l0[r * d + i]).collect()));
        }
    }
    for (n, l) in factors.iter().enumerate() {
        for i in 0..d {
            let col: Vec<f64> = (0..d).map(|r| l[r * d + i]).collect();
            if col.iter().any(|v| *v != 0.0) {
                sources.push((n + 1, col));
            }
        }
    }
    let zeros = vec![0.0; points * nw];
    let base = history(model, plan, &zeros, &zeros);
    let np = model.probes.len();
    let mut var = [vec![vec![0.0; points]; np], vec![vec![0.0; points]; np], vec![vec![0.0; points]; nw]];
    let (mut e, mut r) = (vec![0.0; points * nw], vec![0.0; points * nw]);
    for (start, x0) in &sources {
        e.fill(0.0);
        let mut x = x0.clone();
        for k in *start..points {
            if k > *start {
                let phi = &phis[k - 1];
                x = (0..d).map(|i| (0..d).map(|m| phi[i * d + m] * x[m]).sum()).collect();
            }
            for (j, &w) in index.iter().enumerate() {
                e[k * nw + j] = if w == 0 { x[0] } else { x[w] - x[0] };
            }
        }
        r[..nw].fill(0.0);
        for k in 1..points {
            for j in 0..nw {
                r[k * nw + j] = (e[k * nw + j] - e[(k - 1) * nw + j]) / dt;
            }
        }
        let h = history(model, plan, &e, &r);
        for (target, (now, before)) in var.iter_mut().zip([
            (&h.deflection, &base.deflection),
            (&h.moment, &base.moment),
            (&h.contact_force, &base.contact_force),
        ]) {
            for (row, (a, b)) in target.iter_mut().zip(now.iter().zip(before)) {
                for (v, (x, y)) in row.iter_mut().zip(a.iter().zip(b)) {
                    *v += (x - y) * (x - y);
                }
            }
        }
    }
    var
}

/// Largest |σ²_cov − σ²_exact| over all time points and rows, relative to the peak
/// exact variance of the row. (Variances, not std: where σ → 0, e.g. the tyre force of
/// a statically determinate vehicle at t = 0, the quadratic form cancels terms ~1e9
/// times larger, and the square root would turn rounding of 1e-15 into 3e-8.)
fn worst(cov: &[Vec<f64>], exact_var: &[Vec<f64>]) -> f64 {
    cov.iter()
        .zip(exact_var)
        .map(|(c, v)| {
            let peak = v.iter().fold(0.0f64, |m, x| m.max(*x));
            c.iter().zip(v).map(|(s, x)| (s * s - x).abs() / peak).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn check(name: &str, model: &Model, road: &RandomRoad) -> CovarianceResult {
    let plan = StepPlan::new(model).unwrap();
    let references = probe_references(model);
    let cov = propagate_covariance(model, &plan, &references, road, &CovarianceSettings::default()).unwrap();
    let [vd, vm, vf] = impulse_variances(model, &plan, road);
    let (ed, em, ef) =
        (worst(&cov.std_deflection, &vd), worst(&cov.std_moment, &vm), worst(&cov.std_contact_force, &vf));
    println!(
        "{name}: {} states, {} steps; max |Δσ²|/peak σ²: deflection {ed:.2e}, moment {em:.2e}, contact force {ef:.2e}; \
         peak std: deflection at the last probe {:.3e} m, last wheel's force {:.3e} N",
        cov.state_dimension,
        plan.steps(),
        cov.std_deflection.last().unwrap().iter().fold(0.0f64, |a, b| a.max(*b)),
        cov.std_contact_force.last().unwrap().iter().fold(0.0f64, |a, b| a.max(*b)),
    );
    // Both are exact double-precision evaluations of the same sum; they differ by
    // rounding (the covariance is accumulated over ~500 steps, the superposition
    // subtracts a smooth run ~100× larger than one source). 1e-9 of the peak variance
    // is ~1000× the measured differences and far below any modelling error (a wrong
    // Δs, rate or initial term changes the variance by > 1e-3).
    for (what, e) in [("deflection", ed), ("moment", em), ("contact force", ef)] {
        assert!(e < 1e-9, "{name}: {what} variance differs from the superposition by {e:.3e} of its peak");
    }
    cov
}

/// Example 1 accelerating (10 m/s, 4 m/s²), nonstationary inputs from the stationary
/// initial state: std(t) of deflection, moment and both contact forces is the exact
/// ensemble std of `simulate`.
#[test]
fn accelerating_nonstationary_equals_superposition_of_simulated_sources() {
    let m = example1(accelerating(10.0, 4.0), &[]);
    check(
        "accelerating, nonstationary, stationary start",
        &m,
        &road(InputModel::Nonstationary, InitialState::Stationary),
    );
}

/// Example 1 braking to rest on the deck (from 10 m/s at x = 10 m, 5 m/s², rise 0.3 s,
/// then held 2 s), from the paper's zero initial state: covers Δs → 0, the frozen
/// inputs after the stop, and a zero initial covariance.
#[test]
fn braking_nonstationary_zero_start_equals_superposition() {
    let m = example1(braking(), &[]);
    let cov = check("braking, nonstationary, zero start", &m, &road(InputModel::Nonstationary, InitialState::Zero));
    // Zero initial state: no randomness at t = 0.
    assert_eq!(cov.std_contact_force[0][0], 0.0);
}

/// Tyre dampers (ctf = ctr = 5e3 N·s/m) under the stationary model: exercises the
/// rate input ṙ = H·(x_n − x_{n−1})/dt through the carried previous filter state, in
/// the step maps, in the initial acceleration and in the contact force.
#[test]
fn damped_tyres_stationary_model_equals_superposition() {
    let m = example1(accelerating(10.0, 4.0), &[("ctf", 5e3), ("ctr", 5e3)]);
    let cov = check("damped tyres, stationary model", &m, &road(InputModel::Stationary, InitialState::Stationary));
    assert_eq!(cov.state_dimension, 3 * 8 + 2 + 2);
}

/// A quarter car (one wheel, one filter state) with a tyre damper, nonstationary.
#[test]
fn quarter_car_with_tyre_damper_equals_superposition() {
    let bridge = Bridge::build(&paper::example1_spec(Some(1e9))).unwrap();
    let m = model(bridge, vehicle("quarter-car", &[("ct", 2e3)]), accelerating(15.0, -2.0), 0.005, vec![15.0]);
    let cov = check("quarter car, ct = 2e3", &m, &road(InputModel::Nonstationary, InitialState::Stationary));
    assert_eq!(cov.filter_dimension, 1);
}

/// The mean response of a zero-mean road is the smooth-road response (the filters start
/// at mean zero and the noise has mean zero; the system is affine). Compared with the
/// deterministic `run_once` on a smooth road, to 1e-9 of the peak (both use the same
/// step maps; only the summation could differ).
#[test]
fn mean_equals_smooth_road_run() {
    for (name, motion, model_kind, initial) in [
        ("accelerating", accelerating(10.0, 4.0), InputModel::Nonstationary, InitialState::Stationary),
        ("braking", braking(), InputModel::Nonstationary, InitialState::Zero),
        ("accelerating, spatial", accelerating(10.0, 4.0), InputModel::Spatial, InitialState::Stationary),
    ] {
        let m = example1(motion, &[]);
        let plan = StepPlan::new(&m).unwrap();
        let references = probe_references(&m);
        let cov =
            propagate_covariance(&m, &plan, &references, &road(model_kind, initial), &CovarianceSettings::default())
                .unwrap();
        let smooth = ProfileInputs { profile: SmoothRoad, label: "smooth".into() };
        let run = run_once(&m, &plan, &references, &smooth, 0, true).unwrap();
        let h = &run.history;
        let rel = |a: &[Vec<f64>], b: &[Vec<f64>]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| {
                    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    x.iter().zip(y).map(|(p, q)| (p - q).abs() / peak).fold(0.0, f64::max)
                })
                .fold(0.0, f64::max)
        };
        let (d, mo, f) = (
            rel(&cov.mean_deflection, &h.deflection),
            rel(&cov.mean_moment, &h.moment),
            rel(&cov.mean_contact_force, &h.contact_force),
        );
        println!("mean vs smooth run ({name}): deflection {d:.1e}, moment {mo:.1e}, contact force {f:.1e}");
        assert!(d < 1e-9 && mo < 1e-9 && f < 1e-9, "{name}: {d:e} {mo:e} {f:e}");
    }
}
