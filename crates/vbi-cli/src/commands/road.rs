//! `vbi road`: write a random profile or a scenario's wheel inputs.

use std::path::PathBuf;

use clap::Args;

use vbi::road::inputs::InitialState;
use vbi::road::profile::{MAX_PROFILE_POINTS, generate_profile};
use vbi::road::sample_rng;
use vbi::road::spectrum::{Convention, RoadSpectrum, SpectrumShape};
use vbi_scenario::road::{ROAD_CLASSES, class_coefficient};

use crate::console::say;
use crate::error::CliError;
use vbi_output::transaction::write_atomic;

/// Options of `vbi road`.
#[derive(Debug, Args)]
pub struct RoadArgs {
    /// Road class: A–H, good, average, poor, very-poor.
    #[arg(long)]
    pub class: Option<String>,
    /// Roughness coefficient Gd(n0), m³ (instead of --class).
    #[arg(long)]
    pub coefficient: Option<f64>,
    /// Profile length, m.
    #[arg(long, default_value_t = 1000.0)]
    pub length: f64,
    /// Grid step, m.
    #[arg(long, default_value_t = 0.05)]
    pub dx: f64,
    /// Seed (default 1 for a profile; the scenario's seed for --wheel-inputs).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Convention: iso (default) or paper.
    #[arg(long, default_value = "iso")]
    pub convention: String,
    /// Spectrum shape: shaped (default) or iso.
    #[arg(long, default_value = "shaped")]
    pub spectrum: String,
    /// Write what each wheel of this scenario sees (time,wheel_1,...) instead.
    #[arg(long, value_name = "SCENARIO")]
    pub wheel_inputs: Option<String>,
    /// Summarize a measured profile (CSV with the header `x,elevation`, m): points,
    /// spacing, RMS, and the ISO 8608 class estimated from its PSD. Writes nothing.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "wheel_inputs")]
    pub analyze: Option<PathBuf>,
    /// Output CSV file (not with --analyze).
    #[arg(long, required_unless_present = "analyze")]
    pub out: Option<PathBuf>,
}

/// `vbi road ...`.
pub fn road(args: &RoadArgs) -> Result<(), CliError> {
    if let Some(file) = &args.analyze {
        return analyze(file);
    }
    let out = args.out.as_deref().ok_or_else(|| CliError::input("give --out FILE.csv"))?;
    match &args.wheel_inputs {
        Some(scenario) => wheel_inputs(scenario, args, out),
        None => profile(args, out),
    }
}

fn spectrum_from_args(args: &RoadArgs) -> Result<RoadSpectrum, CliError> {
    let coefficient = match (&args.class, args.coefficient) {
        (Some(_), Some(_)) => return Err(CliError::input("give --class or --coefficient, not both")),
        (None, None) => {
            return Err(CliError::input("give --class (A–H, good, average, poor, very-poor) or --coefficient (m³)"));
        }
        (Some(c), None) => class_coefficient(c).ok_or_else(|| {
            let names: Vec<&str> = ROAD_CLASSES.iter().map(|(name, _)| *name).collect();
            CliError::input(format!("--class `{c}` is not a road class; allowed: {}", names.join(", ")))
        })?,
        (None, Some(v)) => v,
    };
    let convention = match args.convention.trim().to_ascii_lowercase().as_str() {
        "iso" => Convention::Iso,
        "paper" => Convention::Paper,
        _ => {
            return Err(CliError::input(format!(
                "--convention `{}` is not allowed; use `iso` or `paper`",
                args.convention
            )));
        }
    };
    let shape = match args.spectrum.as_str() {
        "shaped" => SpectrumShape::default(),
        "iso" => SpectrumShape::default_power_law(),
        other => return Err(CliError::input(format!("--spectrum `{other}` is not allowed; use `shaped` or `iso`"))),
    };
    let spectrum = RoadSpectrum { coefficient, convention, shape };
    spectrum.validate().map_err(|e| CliError::input(format!("--coefficient: {e}")))?;
    Ok(spectrum)
}

fn profile(args: &RoadArgs, out: &std::path::Path) -> Result<(), CliError> {
    let spectrum = spectrum_from_args(args)?;
    if !(args.length.is_finite() && args.length > 0.0) {
        return Err(CliError::input(format!("--length must be a positive length in m, got {}", args.length)));
    }
    if !(args.dx.is_finite() && args.dx > 0.0 && args.dx <= args.length) {
        return Err(CliError::input(format!("--dx must be a positive step in m, at most --length, got {}", args.dx)));
    }
    let points = args.length / args.dx;
    if points > MAX_PROFILE_POINTS as f64 {
        return Err(CliError::input(format!(
            "--length / --dx = {points:.3e} points, above the limit of {MAX_PROFILE_POINTS}"
        )));
    }
    // Each line is `x,elevation` with 6 and 9 decimals: about 28 bytes; the text and
    // the elevations (8 B) are held together before the file is written.
    let file_bytes = 28.0 * (points + 1.0);
    crate::commands::limits::check_memory(
        &[("profile text", file_bytes), ("elevations", 8.0 * (points + 1.0))],
        "lower --length or raise --dx",
    )?;
    if file_bytes > vbi_scenario::fsread::PROFILE_LIMIT as f64 {
        eprintln!(
            "warning: the profile will be about {} on disk ({points:.3e} points), above the {} that \
             `road.profile_file` reads: a scenario cannot use it as a measured road",
            crate::commands::limits::gb(file_bytes),
            vbi_scenario::fsread::human_bytes(vbi_scenario::fsread::PROFILE_LIMIT)
        );
    }
    check_out_file(out)?;
    let seed = args.seed.unwrap_or(1);
    let mut rng = sample_rng(seed, 0);
    let profile = generate_profile(&spectrum, 0.0, args.length, args.dx, InitialState::Stationary, &mut rng)
        .map_err(|e| CliError::input(e.to_string()))?;
    let rms = profile.rms_about_mean();
    let text = vbi_output::road::profile_csv(&profile);
    write_atomic(out, text.as_bytes())?;
    say!("{}", spectrum.summary());
    say!("profile: {} points over {} m (dx = {} m), seed {}", profile.elevation.len(), args.length, args.dx, seed);
    say!("sample RMS {:.4} mm, theoretical RMS {:.4} mm", rms * 1e3, spectrum.rms() * 1e3);
    say!("wrote {}", out.display());
    Ok(())
}

/// `--out` of `vbi road` must be a new path or a regular file (replaced atomically):
/// checked before the profile is generated.
fn check_out_file(out: &std::path::Path) -> Result<(), CliError> {
    match std::fs::metadata(out) {
        Ok(m) if !m.is_file() => Err(CliError::runtime(format!(
            "I/O error: cannot write `{}`: it is {}",
            out.display(),
            vbi_scenario::fsread::kind_of(&m)
        ))),
        _ => Ok(()),
    }
}

fn wheel_inputs(scenario: &str, args: &RoadArgs, out: &std::path::Path) -> Result<(), CliError> {
    let overrides = crate::load::overrides(None, args.seed)?;
    let loaded = crate::load::load(scenario, &overrides)?;
    crate::commands::limits::check_plan_size(&loaded)?;
    check_out_file(out)?;
    let loaded = loaded.simulation(true)?;
    let simulation = &loaded.simulation;
    let plan = simulation.plan();
    let nw = plan.wheels();
    let points = plan.schedule.point_count();
    // What the run integrates: with a run-up entry, the tail of the run-up's inputs.
    let (e, _, _) = vbi::analysis::wheel_inputs(simulation.model(), plan, simulation.generator(), 0)?;
    let text = vbi_output::road::wheel_inputs_csv(&plan.schedule.times[..points], &e, nw);
    write_atomic(out, text.as_bytes())?;
    say!("road: {}", loaded.facts.description);
    if let Some(rms) = loaded.facts.rms {
        let realized = loaded.facts.rms_realized.unwrap_or(rms);
        say!(
            "theoretical RMS {:.4} mm of the inputs realized ({}); {:.4} mm of the spectrum named; seed {}",
            realized * 1e3,
            loaded.facts.realized_spectrum.as_deref().unwrap_or(""),
            rms * 1e3,
            loaded.facts.seed.unwrap_or(0)
        );
    }
    say!("wheel inputs of sample 0: {points} time points × {nw} wheels (wheel 1 = front axle), m, positive up");
    say!("wrote {}", out.display());
    Ok(())
}

/// `vbi road --analyze FILE.csv`: the profile's grid, RMS and estimated ISO 8608 class.
fn analyze(file: &std::path::Path) -> Result<(), CliError> {
    let text = vbi_scenario::fsread::read_text_bounded(file, vbi_scenario::fsread::PROFILE_LIMIT)
        .map_err(|e| CliError::input(format!("--analyze `{}`: cannot read it ({e})", file.display())))?;
    let profile = vbi::road::profile::MeasuredProfile::parse_csv(&text)
        .map_err(|e| CliError::input(format!("--analyze `{}`: {e}", file.display())))?;
    let a = vbi::road::classify::analyze_profile(&profile)
        .map_err(|e| CliError::input(format!("--analyze `{}`: {e}", file.display())))?;
    for line in analysis_lines(&a) {
        say!("{line}");
    }
    Ok(())
}

/// The lines that describe a profile analysis (also printed by `vbi check` for a
/// measured road).
pub fn analysis_lines(a: &vbi::road::classify::ProfileAnalysis) -> Vec<String> {
    vec![
        format!(
            "profile:  {} points over {:.3} m, dx = {:.6} m{}",
            a.points,
            a.length,
            a.dx,
            if a.uniform { "" } else { " (median spacing; interpolated onto a uniform grid)" }
        ),
        format!("          RMS elevation {:.3} mm (about the mean)", a.rms * 1e3),
        format!(
            "          ISO 8608 class {} (estimated): Gd(n0 = 0.1 cycles/m) = {:.1}e-6 m³, fitted with waviness 2 over {} octave band(s) {:.3}–{:.3} cycles/m, {} Welch segments",
            a.class.letter(),
            a.coefficient * 1e6,
            a.bands,
            a.band.0,
            a.band.1,
            a.segments
        ),
    ]
}
