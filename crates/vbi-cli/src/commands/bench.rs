//! `vbi bench`: Monte Carlo throughput on Example 1 with the 5-DOF truck.
//!
//! `vbi bench --scaling` adds a table of time, throughput and peak memory for 1k, 10k
//! and 100k samples, at the scenario's time step and at half of it (twice the steps), to
//! show that the cost is linear in samples and in steps and that memory grows with the
//! samples only by what each sample keeps. Each cell runs in a fresh `vbi bench`
//! process, so that its peak RSS (VmHWM) is its own: within one process the allocator
//! keeps freed memory, and a later, smaller run would reuse it unseen.

use std::process::Command;
use std::time::Instant;

use vbi::analysis::SampleResult;
use vbi::simulation::{MonteCarloOptions, Simulation};

use crate::console::say;
use crate::error::CliError;
use crate::load::{load_source, read_source};

/// Double-precision flop per cycle and core of this CPU's widest vector unit, assuming
/// two FMA pipes (an FMA counts as 2): 32 with AVX-512, 16 with AVX2 + FMA, 4 otherwise
/// (SSE2, a 2-wide multiply and a 2-wide add per cycle). Returns the figure and its name.
fn flop_per_cycle() -> (f64, &'static str) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return (32.0, "AVX-512: 2 FMA pipes × 8 doubles × 2");
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            return (16.0, "AVX2: 2 FMA pipes × 4 doubles × 2");
        }
    }
    (4.0, "2-wide multiply + 2-wide add")
}

/// Peak double-precision rate of this machine, flop/s: cores × clock × flop per cycle
/// ([`flop_per_cycle`]), with the clock read from /proc/cpuinfo (2000 MHz if absent).
/// Returns the peak and how it was computed.
pub fn peak_flops() -> (f64, String) {
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1) as f64;
    let mhz = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("cpu MHz"))
                .and_then(|l| l.split(':').nth(1))
                .and_then(|v| v.trim().parse::<f64>().ok())
        })
        .unwrap_or(2000.0);
    let (per_cycle, unit) = flop_per_cycle();
    let peak = cores * mhz * 1e6 * per_cycle;
    (peak, format!("{cores} cores × {mhz:.0} MHz × {per_cycle:.0} flop/cycle, {unit}"))
}

/// A field of /proc/self/status in bytes (`VmHWM`, `VmRSS`), if readable.
fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let rest = status.lines().find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))?;
    let kb: u64 = rest.trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / 1_048_576.0
}

/// Prefix of the output line that reports the peak RSS (parsed by `--scaling`).
const PEAK_LINE: &str = "peak RSS:";

/// `vbi bench [--samples N] [--repeat R] [--time-step DT] [--scaling]`.
///
/// `time_step` overrides the scenario's time step, s (default: the scenario's, 0.005).
/// The cases of `vbi bench --case` and `--suite`: (name, what it is, default samples
/// in the suite).
pub const BENCH_CASES: &[(&str, &str, usize)] = &[
    ("example1", "Example 1: the truck on a 30 m span, 3 modes, non-stationary inputs", 10_000),
    ("example3-10-modes", "Example 3's deck with 10 modes, the braking truck, non-stationary inputs", 2_000),
    ("viaduct10-30-modes", "a 10-span viaduct (10 × 30 m) with 30 modes, the truck at 25 m/s, spatial inputs", 1_000),
    (
        "example3-spatial",
        "Example 3's deck, 4 modes, one truck at 10 m/s, spatial inputs (the single-truck twin of example4)",
        2_000,
    ),
    ("example4", "Example 4: three trucks (two in convoy, one oncoming) on Example 3's deck, spatial inputs", 2_000),
];

/// A 10-span viaduct for `--case viaduct10-30-modes` (the issue "Long bridges at full
/// speed": 10 × 30 m, EI 9.6e9 N·m², m 1.5e4 kg/m, rigid supports, 30 modes).
const VIADUCT10: &str = "name = \"viaduct10\"\n[bridge]\nspans = [30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0]\n\
flexural_rigidity = 9.6e9\nmass_per_length = 1.5e4\nmodes = 30\nelements_per_span = 20\n\
damping = { ratio = 0.02, kind = \"rayleigh\" }\n[vehicle]\nmodel = \"truck-5dof\"\n[motion]\ninitial_speed = 25.0\n\
[output]\nprobes = [165.0]\n[road]\nclass = \"poor\"\ninput = \"spatial\"\n";

/// The scenario of bench case `case`.
fn case_source(case: &str) -> Result<(vbi_scenario::Source, Vec<(String, toml::Value)>), CliError> {
    let set = |path: &str, value: toml::Value| vec![(path.to_string(), value)];
    Ok(match case {
        "example1" => (read_source("example1")?, Vec::new()),
        "example3-10-modes" => (read_source("example3")?, set("bridge.modes", toml::Value::Integer(10))),
        "viaduct10-30-modes" => (
            vbi_scenario::Source { origin: "viaduct10 (bench)".into(), text: VIADUCT10.into(), base_dir: ".".into() },
            Vec::new(),
        ),
        "example3-spatial" => {
            let mut o = set("road.input", toml::Value::String("spatial".into()));
            o.push(("motion.braking.position".into(), toml::Value::Float(1e4)));
            (read_source("example3")?, o)
        }
        "example4" => (read_source("example4")?, Vec::new()),
        other => {
            let names: Vec<&str> = BENCH_CASES.iter().map(|c| c.0).collect();
            return Err(CliError::input(format!("--case {other:?} is not a bench case; cases: {}", names.join(", "))));
        }
    })
}

pub fn bench(
    samples: usize,
    repeat: usize,
    time_step: Option<f64>,
    scaling: bool,
    case: &str,
    suite: bool,
    kernel: &str,
) -> Result<(), CliError> {
    if samples == 0 || repeat == 0 {
        return Err(CliError::input("--samples and --repeat must be at least 1"));
    }
    if let Some(dt) = time_step.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        return Err(CliError::input(format!("--time-step must be a positive number of seconds, got {dt}")));
    }
    let (source, mut overrides) = case_source(case)?;
    // The bench times the Monte Carlo engine from an equilibrium start at the entry, so
    // that its figures compare with earlier ones (issue 36); a random road's default
    // steady-state entry adds its own, measured cost (docs/vehicle.md §4). Several
    // vehicles always start in equilibrium.
    if case != "example4" {
        overrides.push(("vehicle.entry_state".into(), toml::Value::String("equilibrium".into())));
    }
    // Any other word than "auto" is checked by the scenario's own `solver.kernel` rule.
    if kernel != "auto" {
        overrides.push(("solver.kernel".into(), toml::Value::String(kernel.into())));
    }
    if suite {
        return suite_table(repeat);
    }
    let start = Instant::now();
    let mut loaded = load_source(source, &overrides)?;
    if let Some(dt) = time_step {
        loaded.model.solver.time_step = dt;
    }
    let loaded = loaded.simulation(true)?;
    let simulation = &loaded.simulation;
    let plan = simulation.plan();
    let setup = start.elapsed().as_secs_f64();
    let rss_before = status_bytes("VmRSS");
    let mut best = f64::INFINITY;
    let mut mean_if = 0.0;
    for _ in 0..repeat {
        let t0 = Instant::now();
        let mc = simulation.monte_carlo(samples, &MonteCarloOptions::default())?;
        best = best.min(t0.elapsed().as_secs_f64());
        mean_if = mc.probes[0].impact_factor.mean;
    }
    let sample_steps = samples as f64 * plan.steps() as f64;
    let rate = sample_steps / best;
    let flops = vbi::analysis::monte_carlo::plan_flops_per_sample_step(plan, simulation.model().probes.len());
    let (peak, how) = peak_flops();
    say!(
        "vbi bench: {} ({}), {} DOFs, {} steps of {} s",
        loaded.spec.name,
        loaded.facts.description,
        plan.dofs(),
        plan.steps(),
        plan.coefficients.dt
    );
    let (dense_cost, modal_cost) = plan.kernel_costs();
    say!(
        "step kernel:          {} (solver.kernel = {}; estimated multiply-adds per sample-step: dense {:.0}, modal {:.0})",
        plan.kernel().name(),
        simulation.model().solver.kernel.name(),
        dense_cost,
        modal_cost
    );
    say!("threads:              {}", rayon::current_num_threads());
    say!("setup (parse, modes, plan, R_sm): {:.4} s", setup);
    say!("samples:              {samples} (best of {repeat}: {best:.4} s), mean I = {mean_if:.4}");
    say!("sample-steps/s:       {rate:.3e}");
    say!("flop per sample-step: {flops:.0} (structural solve only; road generation not counted)");
    say!(
        "flop bound:           {:.3e} sample-steps/s (peak / flop per sample-step; measured = {:.2} % of it)",
        peak / flops,
        100.0 * rate * flops / peak
    );
    say!(
        "achieved:             {:.3e} flop/s = {:.2} % of peak {:.3e} flop/s ({how})",
        rate * flops,
        100.0 * rate * flops / peak,
        peak
    );
    if let (Some(hwm), Some(before)) = (status_bytes("VmHWM"), rss_before) {
        say!("{PEAK_LINE:<21} {:.1} MiB (VmHWM; {:.1} MiB before the Monte Carlo runs)", mib(hwm), mib(before));
    }
    if case != "example1" {
        return Ok(());
    }
    deterministic_run(repeat)?;
    if scaling {
        scaling_table(repeat, simulation.model().solver.time_step)?;
    }
    Ok(())
}

/// One deterministic run of Example 1 on a smooth road (the truck, 8 DOFs): building
/// the step plan, and integrating with the history recorder, in steps per second.
fn deterministic_run(repeat: usize) -> Result<(), CliError> {
    let loaded = load_source(read_source("example1_smooth")?, &[])?;
    let runs = 200 * repeat;
    let (mut plan_time, mut run_time) = (f64::INFINITY, f64::INFINITY);
    let mut steps = 0;
    for _ in 0..runs {
        let model = loaded.model.clone();
        let t0 = Instant::now();
        // The step plan and the static references.
        let simulation = Simulation::new(model, loaded.road.clone())?;
        let t1 = Instant::now();
        let report = simulation.run(0)?;
        let t2 = Instant::now();
        steps = report.steps;
        plan_time = plan_time.min((t1 - t0).as_secs_f64());
        run_time = run_time.min((t2 - t1).as_secs_f64());
    }
    say!(
        "deterministic run:    {steps} steps, {} DOFs: plan {:.3} ms + integration {:.3} ms = {:.3e} steps/s ({:.3} ms per 1000 steps; best of {runs})",
        loaded.model.vehicle.dof_count() + loaded.model.bridge.mode_count(),
        plan_time * 1e3,
        run_time * 1e3,
        steps as f64 / (plan_time + run_time),
        (plan_time + run_time) * 1e3 / steps as f64 * 1000.0
    );
    Ok(())
}

/// `--suite`: every case of [`BENCH_CASES`] in a fresh `vbi bench --case` process
/// (its peak RSS is its own), with its default samples: sample-steps/s, ns per
/// sample-step, the flop-based fraction of peak and the peak memory.
fn suite_table(repeat: usize) -> Result<(), CliError> {
    say!(
        "vbi bench --suite: each case a fresh `vbi bench --case` process, best of {repeat}, {} thread(s)",
        rayon::current_num_threads()
    );
    say!(
        "{:<20} {:>5} {:>6} {:>7} {:>14} {:>12} {:>9} {:>11}",
        "case",
        "DOFs",
        "steps",
        "samples",
        "sample-steps/s",
        "ns/smp-step",
        "% peak",
        "peak (MiB)"
    );
    let mut rates = Vec::new();
    for &(case, what, samples) in BENCH_CASES {
        let exe = std::env::current_exe()?;
        let output = Command::new(exe)
            .args(["bench", "--case", case, "--samples", &samples.to_string(), "--repeat", &repeat.to_string()])
            .output()?;
        let text = String::from_utf8_lossy(&output.stdout);
        if !output.status.success() {
            return Err(CliError::runtime(format!(
                "vbi bench --case {case} failed: {}",
                String::from_utf8_lossy(&output.stderr)
            )));
        }
        let report =
            parse_report(&text).ok_or_else(|| CliError::runtime(format!("unexpected output of vbi bench:\n{text}")))?;
        let sample_steps = samples as f64 * report.steps as f64;
        let rate = sample_steps / report.best;
        say!(
            "{:<20} {:>5} {:>6} {:>7} {:>14.3e} {:>12.2} {:>9.2} {:>11}",
            case,
            report.dofs,
            report.steps,
            samples,
            rate,
            1e9 / rate,
            report.peak_fraction,
            report.peak.map_or("n/a".to_string(), |b| format!("{:.1}", mib(b)))
        );
        rates.push((case, what, rate));
    }
    say!();
    for (case, what, _) in &rates {
        say!("  {case}: {what}");
    }
    let of = |name: &str| rates.iter().find(|r| r.0 == name).map(|r| r.2);
    if let (Some(one), Some(three)) = (of("example3-spatial"), of("example4")) {
        say!(
            "three trucks against one on the same deck: {:.2}× the sample-step time ({:.3e} against {:.3e} sample-steps/s)",
            one / three,
            three,
            one
        );
    }
    Ok(())
}

/// What one child `vbi bench --case` printed.
struct CaseReport {
    dofs: usize,
    steps: usize,
    best: f64,
    peak_fraction: f64,
    peak: Option<u64>,
}

fn parse_report(text: &str) -> Option<CaseReport> {
    // "vbi bench: example1 (...), 8 DOFs, 467 steps of 0.005 s"
    let first = text.lines().next()?;
    let steps = first.split(" steps of").next()?.rsplit(' ').next()?.parse().ok()?;
    let dofs = first.split(" DOFs").next()?.rsplit(' ').next()?.parse().ok()?;
    let best = text
        .lines()
        .find(|l| l.starts_with("samples:"))?
        .split_once("best of ")?
        .1
        .split_once(": ")?
        .1
        .split(" s)")
        .next()?
        .trim()
        .parse()
        .ok()?;
    // "achieved:             1.234e9 flop/s = 3.21 % of peak ..."
    let peak_fraction = text
        .lines()
        .find(|l| l.starts_with("achieved:"))?
        .split_once(" = ")?
        .1
        .split(" %")
        .next()?
        .trim()
        .parse()
        .ok()?;
    let peak = text
        .lines()
        .find_map(|l| l.strip_prefix(PEAK_LINE))
        .and_then(|l| l.split_whitespace().next()?.parse::<f64>().ok())
        .map(|m| (m * 1_048_576.0) as u64);
    Some(CaseReport { dofs, steps, best, peak_fraction, peak })
}

/// What one child `vbi bench` reported.
struct Cell {
    samples: usize,
    steps: usize,
    /// Best wall time of the Monte Carlo call, s.
    best: f64,
    /// Peak RSS of the process, bytes.
    peak: Option<u64>,
}

/// Run `vbi bench --samples N --repeat R --time-step DT` in a fresh process and read its
/// step count, best time and peak RSS from its output.
fn run_cell(samples: usize, repeat: usize, time_step: f64) -> Result<Cell, CliError> {
    let exe = std::env::current_exe()?;
    let output = Command::new(exe)
        .args(["bench", "--samples", &samples.to_string(), "--repeat", &repeat.to_string()])
        .args(["--time-step", &format!("{time_step:e}")])
        .output()?;
    let text = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        return Err(CliError::runtime(format!(
            "vbi bench --samples {samples} --time-step {time_step} failed: {}",
            String::from_utf8_lossy(&output.stderr)
        )));
    }
    let unreadable = || CliError::runtime(format!("unexpected output of vbi bench:\n{text}"));
    // "vbi bench: ..., 8 DOFs, 467 steps of 0.005 s"
    let steps = text
        .lines()
        .next()
        .and_then(|l| l.split(" steps of").next()?.rsplit(' ').next()?.parse().ok())
        .ok_or_else(unreadable)?;
    // "samples:              10000 (best of 3: 0.3787 s), mean I = ..."
    let best = text
        .lines()
        .find(|l| l.starts_with("samples:"))
        .and_then(|l| l.split_once("best of ")?.1.split_once(": ")?.1.split(" s)").next()?.trim().parse().ok())
        .ok_or_else(unreadable)?;
    // "peak RSS:             45.9 MiB (VmHWM; ...)"
    let peak = text
        .lines()
        .find_map(|l| l.strip_prefix(PEAK_LINE))
        .and_then(|l| l.split_whitespace().next()?.parse::<f64>().ok())
        .map(|m| (m * 1_048_576.0) as u64);
    Ok(Cell { samples, steps, best, peak })
}

/// `--scaling`: 1k, 10k and 100k samples at the time step `time_step` (steps ×1) and at
/// half of it (steps ×2), each in its own process.
fn scaling_table(repeat: usize, time_step: f64) -> Result<(), CliError> {
    say!();
    say!("scaling: each cell a fresh `vbi bench` process, best of {repeat}; peak RSS = its VmHWM");
    say!(
        "{:>8} {:>6} {:>10} {:>14} {:>12} {:>11}",
        "samples",
        "steps",
        "time (s)",
        "sample-steps/s",
        "ns/smp-step",
        "peak (MiB)"
    );
    let mut cells = Vec::new();
    for factor in [1.0, 2.0] {
        for samples in [1_000usize, 10_000, 100_000] {
            let cell = run_cell(samples, repeat, time_step / factor)?;
            let sample_steps = cell.samples as f64 * cell.steps as f64;
            say!(
                "{:>8} {:>6} {:>10.4} {:>14.3e} {:>12.2} {:>11}",
                cell.samples,
                cell.steps,
                cell.best,
                sample_steps / cell.best,
                1e9 * cell.best / sample_steps,
                cell.peak.map_or("n/a".to_string(), |b| format!("{:.1}", mib(b)))
            );
            cells.push(cell);
        }
    }
    let per_sample = std::mem::size_of::<SampleResult>() + 3 * std::mem::size_of::<f64>();
    for row in cells.chunks(3) {
        if let (Some(a), Some(b)) = (row[1].peak, row[2].peak) {
            let growth = (b as f64 - a as f64) / (row[2].samples - row[1].samples) as f64;
            say!(
                "memory per added sample, {} steps (10k → 100k): {growth:.0} B \
                 (a per-sample result holds {per_sample} B for one probe, plus allocator overhead)",
                row[1].steps
            );
        }
    }
    Ok(())
}
