//! The `vbi` command: vehicle–bridge interaction under random road roughness.
//!
//! Exit codes: 0 success, 2 bad input (scenario, options, input files), 1 a failure at
//! run time (numerical fault, I/O error while writing results).

mod commands;
mod console;
mod embedded;
mod error;
mod load;
mod progress;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Vehicle–bridge interaction dynamics under random road roughness.
#[derive(Debug, Parser)]
#[command(name = "vbi", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The options `vbi run` and `vbi sweep` share.
#[derive(Debug, clap::Args)]
struct StudyArgs {
    /// Output directory (`vbi sweep`: default ./sweep-<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override [road] samples (in every cell of a sweep).
    #[arg(long)]
    samples: Option<u64>,
    /// Override [road] seed.
    #[arg(long)]
    seed: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario: one deterministic run, one random-road sample, or a Monte
    /// Carlo study (`samples` in [road]); prints a summary and, with --out, writes
    /// summary.json, history.csv (and samples.csv, envelope.csv for Monte Carlo).
    Run {
        /// Scenario file (TOML), or the name of a built-in example (example1, ...).
        scenario: String,
        #[command(flatten)]
        study: StudyArgs,
        /// Propagate the exact mean and covariance instead of sampling (as
        /// `analysis = "covariance"` in [road]).
        #[arg(long)]
        covariance: bool,
        /// Compute only samples A..B (half-open) of the N-sample study and write them
        /// to --out as a part for `vbi merge`. A and B are multiples of 64 (B may be N).
        #[arg(long, value_name = "A..B", value_parser = parse_sample_range)]
        sample_range: Option<std::ops::Range<usize>>,
    },
    /// Merge the parts of a split Monte Carlo study (`vbi run --sample-range`) into
    /// exactly what one run writes: summary.json, history.csv, samples.csv,
    /// envelope.csv and manifest.json, byte-identical to `vbi run --samples N --out`;
    /// or the parts of a split sweep (`vbi sweep --cells`) into sweep.csv, sweep.md and
    /// manifest.json, byte-identical to `vbi sweep --out`.
    Merge {
        /// The part directories, in any order, all of one kind; together they must
        /// cover the samples 0..N (or the cells of the grid) once.
        #[arg(required = true, num_args = 1..)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Natural frequencies of the scenario's bridge.
    Modes {
        /// Scenario file or built-in example name.
        scenario: String,
        /// Print {"angular_frequency": [...], "frequency_hz": [...]} and nothing else.
        #[arg(long)]
        json: bool,
        /// Also write the mass-normalized mode shapes to FILE.csv: `x` (m), then
        /// `mode_1…` (φᵢ(x), kg^-1/2, vertical, positive up) at 801 evenly spaced points.
        #[arg(long, value_name = "FILE.csv")]
        shapes: Option<PathBuf>,
    },
    /// Validate a scenario and print what was understood.
    Check {
        /// Scenario file or built-in example name.
        scenario: String,
    },
    /// Write a random road profile (x,elevation) or, with --wheel-inputs, what each
    /// wheel of a scenario sees over its run (time,wheel_1,...).
    Road(commands::road::RoadArgs),
    /// Run the [sweep] grid of a scenario; writes sweep.csv and sweep.md.
    Sweep {
        /// Scenario file or built-in example name.
        scenario: String,
        #[command(flatten)]
        study: StudyArgs,
        /// Run only cells A..B (half-open: A to B−1, counted from 0 in the grid's order,
        /// the first [sweep] axis varying slowest) and write them to --out as a part for
        /// `vbi merge`. 0 ≤ A < B ≤ the number of cells.
        #[arg(long, value_name = "A..B", value_parser = parse_cell_range)]
        cells: Option<std::ops::Range<usize>>,
    },
    /// Throughput of the Monte Carlo engine on Example 1 (truck, 3 modes).
    Bench {
        /// Number of samples (default 10 000).
        #[arg(long, default_value_t = 10_000)]
        samples: usize,
        /// Repetitions (the best is reported).
        #[arg(long, default_value_t = 3)]
        repeat: usize,
        /// Time step, s (default: the scenario's, 0.005).
        #[arg(long)]
        time_step: Option<f64>,
        /// Also time 1k, 10k and 100k samples at the time step and at half of it, each
        /// in a fresh process, with its peak memory (VmHWM).
        #[arg(long)]
        scaling: bool,
        /// The case to time: example1 (default), example3-10-modes, viaduct10-30-modes,
        /// example3-spatial, example4 (three trucks).
        #[arg(long, default_value = "example1")]
        case: String,
        /// Time every case, each in a fresh process with its default samples, and
        /// tabulate sample-steps/s, ns per sample-step, % of peak flops and peak memory.
        #[arg(long)]
        suite: bool,
        /// The step kernel: auto (the case's own choice, default), dense or modal
        /// (`solver.kernel`, docs/solver.md).
        #[arg(long, default_value = "auto")]
        kernel: String,
    },
    /// Reproduce the paper's studies from the built-in examples: writes DIR/index.html
    /// (figures as inline SVG, PNG copies beside it; tables with CSV copies).
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "out/report")]
        out: PathBuf,
        /// Monte Carlo samples per table cell (default 400).
        #[arg(long)]
        samples: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Draw the standard figures (SVG and PNG) for the outputs in DIR: history,
    /// envelope and sweep.
    Plot {
        /// A directory written by `vbi run --out` or `vbi sweep --out`.
        dir: PathBuf,
    },
    /// List the built-in example scenarios, or print one.
    Examples {
        /// Print this example's TOML.
        name: Option<String>,
    },
}

/// "A..B" → A..B (half-open, A < B).
fn parse_sample_range(text: &str) -> Result<std::ops::Range<usize>, String> {
    let bad = || format!("`{text}` is not a sample range A..B (two integers, A < B, for example 0..5000)");
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let (a, b) = (a.trim().parse::<usize>().map_err(|_| bad())?, b.trim().parse::<usize>().map_err(|_| bad())?);
    if a >= b {
        return Err(bad());
    }
    Ok(a..b)
}

/// "A..B" → A..B, a range of sweep cells (half-open, A < B; the cell count is checked
/// once the scenario is read).
fn parse_cell_range(text: &str) -> Result<std::ops::Range<usize>, String> {
    let allowed = "a cell range is A..B, two integers with A < B: cells A to B−1 of the grid, counted from 0 \
                   (for example 0..4)";
    let Some((a, b)) = text.split_once("..") else { return Err(format!("`{text}` is not A..B; {allowed}")) };
    let (Ok(a), Ok(b)) = (a.trim().parse::<usize>(), b.trim().parse::<usize>()) else {
        return Err(format!("`{text}` is not two whole numbers A..B; {allowed}"));
    };
    if a == b {
        return Err(format!("`{text}` is empty (it holds no cell); {allowed}"));
    }
    if a > b {
        return Err(format!("`{text}` is reversed (A > B); {allowed}"));
    }
    Ok(a..b)
}

fn main() -> ExitCode {
    // A diagnostic wraps at spaces only: a path such as `runs/out-first/a` is never broken
    // at its hyphen or its slashes, so it can be copied from the terminal whole.
    let _ = miette::set_hook(Box::new(|_| {
        Box::new(
            miette::MietteHandlerOpts::new()
                .break_words(false)
                .word_separator(textwrap::WordSeparator::AsciiSpace)
                .word_splitter(textwrap::WordSplitter::NoHyphenation)
                .build(),
        )
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    if let Command::Run { study: StudyArgs { quiet: true, .. }, .. }
    | Command::Sweep { study: StudyArgs { quiet: true, .. }, .. }
    | Command::Reproduce { quiet: true, .. }
    | Command::Merge { quiet: true, .. } = &cli.command
    {
        progress::set_quiet(true);
    }
    let result = match cli.command {
        Command::Run { scenario, study: StudyArgs { out, samples, seed, quiet }, covariance, sample_range } => {
            commands::run::run(&scenario, out.as_deref(), samples, seed, quiet, covariance, sample_range)
        }
        Command::Merge { parts, out, quiet } => commands::merge::merge(&parts, &out, quiet),
        Command::Modes { scenario, json, shapes } => commands::info::modes(&scenario, json, shapes.as_deref()),
        Command::Check { scenario } => commands::info::check(&scenario),
        Command::Road(args) => commands::road::road(&args),
        Command::Sweep { scenario, study: StudyArgs { out, samples, seed, quiet }, cells } => {
            commands::sweep::sweep(&commands::sweep::SweepRequest {
                scenario: &scenario,
                out: out.as_deref(),
                samples,
                seed,
                quiet,
                cells,
            })
        }
        Command::Bench { samples, repeat, time_step, scaling, case, suite, kernel } => {
            commands::bench::bench(samples, repeat, time_step, scaling, &case, suite, &kernel)
        }
        Command::Examples { name } => commands::info::examples(name.as_deref()),
        Command::Reproduce { out, samples, quiet } => commands::reproduce::reproduce(&out, samples, quiet),
        Command::Plot { dir } => commands::plot::plot(&dir),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
