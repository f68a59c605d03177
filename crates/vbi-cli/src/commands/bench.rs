//! `vbi bench`: Monte Carlo throughput on Example 1 with the 5-DOF truck.

use std::time::Instant;

use vbi::analysis::{probe_references, run_monte_carlo};
use vbi::solve::StepPlan;

use crate::error::CliError;
use crate::load::{load_source, read_source};

/// Floating-point operations of one sample-step of the block engine, counted from the
/// loops of `vbi::analysis::monte_carlo` (an FMA counts as 2).
pub fn flops_per_sample_step(dofs: usize, modes: usize, wheels: usize, probes: usize, damped_tyres: bool) -> f64 {
    let (nd, nm, nw, np) = (dofs as f64, modes as f64, wheels as f64, probes as f64);
    let update = 2.0 * 3.0 * nd * nd + 2.0 * nw * nd * if damped_tyres { 2.0 } else { 1.0 };
    let newmark = 8.0 * nd;
    let observe = np * (4.0 * nm + 3.0 + 4.0) + nw * (6.0 * nm + 6.0);
    update + newmark + observe
}

/// Peak double-precision rate of this machine, flop/s: cores × clock × 16 (two
/// 4-wide FMA units per core, AVX2), with the clock read from /proc/cpuinfo.
pub fn peak_flops() -> (f64, String) {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1) as f64;
    let mhz = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| t.lines().find(|l| l.starts_with("cpu MHz")).and_then(|l| l.split(':').nth(1)).and_then(|v| v.trim().parse::<f64>().ok()))
        .unwrap_or(2000.0);
    let peak = cores * mhz * 1e6 * 16.0;
    (peak, format!("{cores} cores × {mhz:.0} MHz × 16 flop/cycle"))
}

/// `vbi bench [--samples N] [--repeat R]`.
pub fn bench(samples: usize, repeat: usize) -> Result<(), CliError> {
    if samples == 0 || repeat == 0 {
        return Err(CliError::input("--samples and --repeat must be at least 1"));
    }
    let source = read_source("example1")?;
    let start = Instant::now();
    let loaded = load_source(source, &[])?;
    let plan = StepPlan::new(&loaded.model)?;
    let references = probe_references(&loaded.model);
    let setup = start.elapsed().as_secs_f64();
    let mut best = f64::INFINITY;
    let mut mean_if = 0.0;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let mc = run_monte_carlo(&loaded.model, &plan, &references, loaded.generator.as_ref(), samples, &|_| {})?;
        best = best.min(t0.elapsed().as_secs_f64());
        mean_if = mc.probes[0].impact_factor.mean;
    }
    let sample_steps = samples as f64 * plan.steps() as f64;
    let rate = sample_steps / best;
    let damped = plan.tyre_damping.iter().any(|&c| c != 0.0);
    let flops = flops_per_sample_step(plan.dofs(), plan.modes, plan.wheels(), loaded.model.probes.len(), damped);
    let (peak, how) = peak_flops();
    println!("vbi bench: {} ({}), {} DOFs, {} steps of {} s", loaded.spec.name, loaded.road.description, plan.dofs(), plan.steps(), plan.coefficients.dt);
    println!("threads:              {}", rayon::current_num_threads());
    println!("setup (parse, modes, plan, R_sm): {:.4} s", setup);
    println!("samples:              {samples} (best of {repeat}: {best:.4} s), mean I = {mean_if:.4}");
    println!("sample-steps/s:       {rate:.3e}");
    println!("flop per sample-step: {flops:.0} (structural solve only; road generation not counted)");
    println!("achieved:             {:.3e} flop/s = {:.2} % of peak {:.3e} flop/s ({how})", rate * flops, 100.0 * rate * flops / peak, peak);
    Ok(())
}
