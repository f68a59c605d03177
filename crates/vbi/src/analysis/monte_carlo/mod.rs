//! The Monte Carlo engine: many road samples through one shared [`StepPlan`].
//!
//! All samples of a scenario share M(t), C(t) and K(t): only the road differs. The
//! plan already holds, for every step, the affine map built from the factored effective
//! matrix, so the engine only applies it to blocks of [`BLOCK`] samples laid out
//! structure-of-arrays (`[dof][sample]`), which the compiler vectorizes. Blocks run in
//! parallel with rayon; each sample draws only from its own random stream (seed, index),
//! and blocks are reduced in index order, so results do not depend on the thread count.

use rayon::prelude::*;

mod cost;
mod modal_sweep;
mod results;
pub use cost::{flops_per_sample_step, plan_flops_per_sample_step, sample_record_bytes};
pub use results::{
    FRACTILE_CONFIDENCE, FractileIntervals, MonteCarloResult, ProbeStatistics, QuantileInterval, SampleResult,
    SummaryStats,
};

use super::entry::Entry;
use super::history::ProbeGeometry;
use super::reference::StaticReference;
use super::single::probe_impact;
use crate::error::VbiError;
use crate::model::Model;
use crate::road::{PreparedInputs, WheelInputGenerator};
use crate::solve::contact::{ContactMaps, ContactRecord, MAX_CONTACT_ITERATIONS, linear_contact_forces, pattern_of};
use crate::solve::{ContactPattern, StepPlan, release_wheels, simulate_sample, step_candidate};

/// Samples advanced together by one worker.
pub const BLOCK: usize = 64;

/// Blocks run in parallel before their partial results are reduced (bounds the memory
/// of a run with many samples).
const GROUP_BLOCKS: usize = 64;

/// Per-block partial results.
struct BlockOutput {
    first: usize,
    count: usize,
    max_deflection: Vec<f64>,
    max_moment: Vec<f64>,
    min_moment: Vec<f64>,
    lifted: Vec<bool>,
    /// Per lane: the most negative contact force of any wheel over the run, N (the
    /// linear contact force G + kt(h − z) + ct(ḣ − ż)).
    min_force: Vec<f64>,
    /// Per lane: time points at which some wheel's contact force was negative.
    lifted_points: Vec<u32>,
    /// Per lane: the first such time point (`u32::MAX`: none).
    first_lifted_point: Vec<u32>,
    /// Per time point and probe: block mean and sum of squared deviations.
    env_mean: Vec<f64>,
    env_m2: Vec<f64>,
    non_finite: bool,
    /// Unilateral contact: per lane (empty with linear contact).
    contact: Vec<ContactRecord>,
}

/// Run `samples` road samples (indices 0..samples) of `generator`.
///
/// `progress` is called with the number of samples each finished block contributed.
pub fn run_monte_carlo(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    generator: &dyn WheelInputGenerator,
    samples: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<MonteCarloResult, VbiError> {
    let never = std::sync::atomic::AtomicBool::new(false);
    run_monte_carlo_cancellable(model, plan, references, generator, samples, progress, &never)
}

/// [`run_monte_carlo`] that stops with [`VbiError::Interrupted`] once `cancel` is set
/// (checked before every group of blocks; the blocks in flight finish first).
pub fn run_monte_carlo_cancellable(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    generator: &dyn WheelInputGenerator,
    samples: usize,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<MonteCarloResult, VbiError> {
    if samples == 0 {
        return Err(VbiError::Samples("a Monte Carlo run needs at least one sample".into()));
    }
    plan.check_model(model)?;
    let entry = Entry::new(model, plan, generator)?;
    let prepared = generator.prepare(entry.input_schedule(plan))?;
    let mut engine = Engine::new(model, plan, &entry, prepared.as_ref());
    let mut reducer = Reducer::new(plan, references, samples);
    engine.run_blocks(0..samples.div_ceil(BLOCK), samples, progress, cancel, |outputs| {
        for out in outputs {
            reducer.add(out.samples(references, &plan.schedule.times), &out.partial());
        }
    })?;
    Ok(reducer.finish(references, engine.contact_maps()))
}

/// What a block of samples contributes to the ensemble envelope: its mean and sum of
/// squared deviations per (time point, probe), `[point·probes + probe]`. A part of a
/// study holds these per block, so that merged parts reduce exactly as one run does.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockPartial {
    /// Index of the block's first sample (a multiple of [`BLOCK`]).
    pub first: usize,
    /// Samples in the block (≤ [`BLOCK`]).
    pub count: usize,
    /// Block mean of the deflection, m.
    pub env_mean: Vec<f64>,
    /// Block sum of squared deviations, m².
    pub env_m2: Vec<f64>,
}

/// Samples `range` of an N-sample Monte Carlo study: what a part of a split study holds.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarloPart {
    /// N, the samples of the whole study.
    pub samples: usize,
    /// The samples computed, half-open.
    pub range: std::ops::Range<usize>,
    /// Per-sample results, in index order.
    pub per_sample: Vec<SampleResult>,
    /// The envelope's per-block partials, in block order.
    pub blocks: Vec<BlockPartial>,
}

/// Check that `range` is a valid part of an N-sample study: 0 ≤ A < B ≤ N, and A and B
/// on the engine's reduction blocks of [`BLOCK`] samples (B may also be N), so that the
/// parts reduce exactly as one run does.
pub fn check_sample_range(samples: usize, range: &std::ops::Range<usize>) -> Result<(), VbiError> {
    let (a, b) = (range.start, range.end);
    if !(a < b && b <= samples) {
        return Err(VbiError::Samples(format!(
            "sample range {a}..{b} is not a non-empty part of 0..{samples} (half-open, A < B ≤ N)"
        )));
    }
    if a % BLOCK != 0 || (b % BLOCK != 0 && b != samples) {
        return Err(VbiError::Samples(format!(
            "sample range {a}..{b}: both ends must be multiples of {BLOCK} (the engine reduces samples in blocks of \
             {BLOCK}, in order), or the end may be N = {samples}; for example {}..{}",
            a - a % BLOCK,
            if b == samples { samples } else { (b.div_ceil(BLOCK) * BLOCK).min(samples) }
        )));
    }
    Ok(())
}

/// Run samples `range` of an N-sample study (see [`check_sample_range`]): the same
/// samples and per-block partials as the N-sample run computes for them. Unilateral
/// contact is refused: the count of contact maps it reports depends on the whole run.
#[allow(clippy::too_many_arguments)]
pub fn run_monte_carlo_part(
    model: &Model,
    plan: &StepPlan,
    references: &[StaticReference],
    generator: &dyn WheelInputGenerator,
    samples: usize,
    range: std::ops::Range<usize>,
    progress: &(dyn Fn(usize) + Sync),
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<MonteCarloPart, VbiError> {
    check_sample_range(samples, &range)?;
    if plan.unilateral {
        return Err(VbiError::Samples(
            "a sample range cannot be run with contact = \"unilateral\" (its count of contact maps belongs to the \
             whole run); run the study whole"
                .into(),
        ));
    }
    plan.check_model(model)?;
    let entry = Entry::new(model, plan, generator)?;
    let prepared = generator.prepare(entry.input_schedule(plan))?;
    let mut engine = Engine::new(model, plan, &entry, prepared.as_ref());
    let mut per_sample = Vec::with_capacity(range.len());
    let mut blocks = Vec::new();
    engine.run_blocks(range.start / BLOCK..range.end.div_ceil(BLOCK), samples, progress, cancel, |outputs| {
        for out in outputs {
            per_sample.extend(out.samples(references, &plan.schedule.times));
            blocks.push(out.partial());
        }
    })?;
    Ok(MonteCarloPart { samples, range, per_sample, blocks })
}

/// Merge the parts of an N-sample study into the result one run of N samples gives, bit
/// for bit: the parts must cover 0..N once, in any order (checked).
pub fn merge_monte_carlo_parts(
    plan: &StepPlan,
    references: &[StaticReference],
    mut parts: Vec<MonteCarloPart>,
) -> Result<MonteCarloResult, VbiError> {
    let Some(samples) = parts.first().map(|p| p.samples) else {
        return Err(VbiError::Samples("no parts to merge".into()));
    };
    parts.sort_by_key(|p| p.range.start);
    let mut next = 0;
    for p in &parts {
        if p.samples != samples {
            return Err(VbiError::Samples(format!("parts of studies of {samples} and {} samples", p.samples)));
        }
        check_sample_range(samples, &p.range)?;
        if p.range.start != next {
            return Err(VbiError::Samples(if p.range.start > next {
                format!("samples {next}..{} are missing", p.range.start)
            } else {
                format!("samples {}..{} are in more than one part", p.range.start, next.min(p.range.end))
            }));
        }
        let points_np = plan.schedule.point_count() * references.len();
        let expected_blocks = p.range.len().div_ceil(BLOCK);
        if p.per_sample.len() != p.range.len()
            || p.blocks.len() != expected_blocks
            || p.blocks.iter().any(|b| b.env_mean.len() != points_np || b.env_m2.len() != points_np)
        {
            return Err(VbiError::Samples(format!(
                "part {}..{} is incomplete or of another model (its samples or blocks do not match)",
                p.range.start, p.range.end
            )));
        }
        next = p.range.end;
    }
    if next != samples {
        return Err(VbiError::Samples(format!("samples {next}..{samples} are missing")));
    }
    let mut reducer = Reducer::new(plan, references, samples);
    for p in parts {
        let mut rest = p.per_sample.into_iter();
        for b in &p.blocks {
            reducer.add(rest.by_ref().take(b.count).collect(), b);
        }
    }
    Ok(reducer.finish(references, 0))
}

/// The shared per-run state of the block engine: entry law, prepared inputs, operators.
struct Engine<'a> {
    plan: &'a StepPlan,
    geometry: ProbeGeometry,
    entry: &'a Entry,
    prepared: &'a dyn PreparedInputs,
    operators: BlockOperators,
    maps: Option<ContactMaps<'a>>,
}

impl<'a> Engine<'a> {
    /// The engine over an entry law and the inputs prepared from its schedule
    /// (`generator.prepare(entry.input_schedule(plan))`).
    fn new(model: &Model, plan: &'a StepPlan, entry: &'a Entry, prepared: &'a dyn PreparedInputs) -> Self {
        Engine {
            plan,
            geometry: ProbeGeometry::new(&model.bridge, &model.probes),
            entry,
            prepared,
            operators: BlockOperators::new(plan),
            maps: plan.unilateral.then(|| ContactMaps::new(plan)),
        }
    }

    fn contact_maps(&self) -> usize {
        self.maps.as_ref().map(|m| m.cached()).unwrap_or(0)
    }

    /// Run `blocks` of an N-sample study in parallel, a group at a time, and hand each
    /// group's outputs to `sink` in block order (so the result does not depend on the
    /// thread count, and the memory held does not grow with the number of samples).
    fn run_blocks(
        &mut self,
        blocks: std::ops::Range<usize>,
        samples: usize,
        progress: &(dyn Fn(usize) + Sync),
        cancel: &std::sync::atomic::AtomicBool,
        mut sink: impl FnMut(&[BlockOutput]),
    ) -> Result<(), VbiError> {
        let (plan, prepared, entry) = (self.plan, self.prepared, self.entry);
        for group in blocks.collect::<Vec<_>>().chunks(GROUP_BLOCKS) {
            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                return Err(VbiError::Interrupted);
            }
            let (operators, geometry, maps) = (&self.operators, &self.geometry, self.maps.as_ref());
            let outputs: Vec<Result<BlockOutput, VbiError>> = group
                .par_iter()
                .map(|&b| {
                    let first = b * BLOCK;
                    let count = BLOCK.min(samples - first);
                    // The road of a block is checked once, before its steps.
                    let inputs = block_inputs(plan, prepared, entry, first, count)?;
                    let out = run_block(plan, operators, geometry, maps, inputs, first, count);
                    progress(count);
                    Ok(out)
                })
                .collect();
            // The first failure in sample order, whatever the thread count.
            let outputs = outputs.into_iter().collect::<Result<Vec<BlockOutput>, VbiError>>()?;
            // A non-finite state: locate it exactly with the single-sample integrator.
            for out in &outputs {
                if out.non_finite {
                    for s in 0..out.count {
                        let (e, r, departure) = entry.sample(plan, prepared, (out.first + s) as u64)?;
                        simulate_sample(plan, &e, &r, departure.as_ref(), maps, &mut ())?;
                    }
                    return Err(VbiError::NonFinite { time: f64::NAN, step: 0, dof: "unknown".into() });
                }
            }
            sink(&outputs);
        }
        Ok(())
    }
}

impl BlockOutput {
    /// Probe `p` (of `np`) at point `n`: its deflection `d` and moment `m` per lane into
    /// the lanes' extremes, and the envelope's mean and sum of squared deviations over
    /// the block's `count` samples (fixed-order sums, [`lane_sum`]).
    #[inline(always)]
    fn record_probe(&mut self, p: usize, np: usize, n: usize, d: &[f64; BLOCK], m: &[f64; BLOCK]) {
        const B: usize = BLOCK;
        let count = self.count;
        let md = &mut self.max_deflection[p * B..(p + 1) * B];
        let mx = &mut self.max_moment[p * B..(p + 1) * B];
        let mn = &mut self.min_moment[p * B..(p + 1) * B];
        for s in 0..B {
            md[s] = md[s].max(d[s]);
            mx[s] = mx[s].max(m[s]);
            mn[s] = mn[s].min(m[s]);
        }
        let mean = lane_sum(&d[..count]) / count as f64;
        let mut squares = [0.0f64; B];
        for (q, x) in squares.iter_mut().zip(&d[..count]) {
            *q = (x - mean) * (x - mean);
        }
        self.env_mean[n * np + p] = mean;
        self.env_m2[n * np + p] = lane_sum(&squares[..count]);
    }

    /// One wheel's contact force per lane at a point (N): lift-off and the smallest
    /// force into the lanes' records, and the lanes with a negative force into
    /// `negative`.
    #[inline(always)]
    fn record_force(&mut self, force: &[f64; BLOCK], negative: &mut [bool; BLOCK]) {
        let count = self.count;
        for ((lifted, f), (low, neg)) in
            self.lifted[..count].iter_mut().zip(&force[..count]).zip(self.min_force.iter_mut().zip(negative.iter_mut()))
        {
            *lifted |= *f < 0.0;
            *neg |= *f < 0.0;
            *low = low.min(*f);
        }
    }

    /// The lanes with a negative force at point `n` (`negative`, after every wheel's
    /// [`Self::record_force`]): their count of such points and the first one.
    #[inline(always)]
    fn record_lift_offs(&mut self, n: usize, negative: &[bool; BLOCK]) {
        for (s, &neg) in negative[..self.count].iter().enumerate() {
            if neg {
                self.lifted_points[s] += 1;
                if self.first_lifted_point[s] == u32::MAX {
                    self.first_lifted_point[s] = n as u32;
                }
            }
        }
    }
    /// The block's per-sample results.
    /// The block's per-sample results; `times` are the plan's time points, s.
    fn samples(&self, references: &[StaticReference], times: &[f64]) -> Vec<SampleResult> {
        (0..self.count)
            .map(|s| {
                let np = references.len();
                let mut r_dm = Vec::with_capacity(np);
                let mut ifs = Vec::with_capacity(np);
                let mut mifs = Vec::with_capacity(np);
                for (p, reference) in references.iter().enumerate() {
                    let k = p * BLOCK + s;
                    let impact =
                        probe_impact(reference, self.max_deflection[k], self.max_moment[k], self.min_moment[k]);
                    r_dm.push(impact.max_dynamic_deflection);
                    ifs.push(impact.impact_factor);
                    mifs.push(impact.moment_impact_factor);
                }
                SampleResult {
                    index: (self.first + s) as u64,
                    max_dynamic_deflection: r_dm,
                    impact_factor: ifs,
                    moment_impact_factor: mifs,
                    lifted_off: self.lifted[s],
                    min_contact_force: self.min_force[s],
                    lift_off_points: self.lifted_points[s] as usize,
                    first_lift_off_time: (self.first_lifted_point[s] != u32::MAX)
                        .then(|| times[self.first_lifted_point[s] as usize]),
                    contact: self.contact.get(s).cloned(),
                }
            })
            .collect()
    }

    fn partial(&self) -> BlockPartial {
        BlockPartial {
            first: self.first,
            count: self.count,
            env_mean: self.env_mean.clone(),
            env_m2: self.env_m2.clone(),
        }
    }
}

/// The reduction of blocks into a run's result, in block order: the one arithmetic that
/// a whole run and merged parts share.
struct Reducer {
    samples: usize,
    per_sample: Vec<SampleResult>,
    // Chan et al. pairwise combination of block means and M2, in block order.
    mean: Vec<f64>,
    m2: Vec<f64>,
    total: usize,
    points: usize,
    time: Vec<f64>,
    front_position: Vec<f64>,
}

impl Reducer {
    fn new(plan: &StepPlan, references: &[StaticReference], samples: usize) -> Self {
        let points = plan.schedule.point_count();
        let np = references.len();
        Reducer {
            samples,
            per_sample: Vec::with_capacity(samples),
            mean: vec![0.0; points * np],
            m2: vec![0.0; points * np],
            total: 0,
            points,
            time: plan.schedule.times.clone(),
            front_position: plan.schedule.front_position.clone(),
        }
    }

    fn add(&mut self, samples: Vec<SampleResult>, block: &BlockPartial) {
        self.per_sample.extend(samples);
        let nb = block.count as f64;
        let na = self.total as f64;
        let n = na + nb;
        for k in 0..self.mean.len() {
            let delta = block.env_mean[k] - self.mean[k];
            self.mean[k] += delta * nb / n;
            self.m2[k] += block.env_m2[k] + delta * delta * na * nb / n;
        }
        self.total += block.count;
    }

    fn finish(self, references: &[StaticReference], contact_maps: usize) -> MonteCarloResult {
        let Reducer { samples, per_sample, mean, m2, points, time, front_position, .. } = self;
        let np = references.len();
        let denom = if samples > 1 { (samples - 1) as f64 } else { 1.0 };
        let envelope_mean = (0..np).map(|p| (0..points).map(|n| mean[n * np + p]).collect()).collect();
        let envelope_std =
            (0..np).map(|p| (0..points).map(|n| (m2[n * np + p] / denom).max(0.0).sqrt()).collect()).collect();
        let probes = references
            .iter()
            .enumerate()
            .map(|(p, reference)| {
                let col = |f: &dyn Fn(&SampleResult) -> f64| per_sample.iter().map(f).collect::<Vec<_>>();
                ProbeStatistics {
                    position: reference.probe,
                    reference: *reference,
                    max_dynamic_deflection: SummaryStats::of(&col(&|s| s.max_dynamic_deflection[p])),
                    impact_factor: SummaryStats::of(&col(&|s| s.impact_factor[p])),
                    moment_impact_factor: SummaryStats::of(&col(&|s| s.moment_impact_factor[p])),
                }
            })
            .collect();
        let lift_off_samples = per_sample.iter().filter(|s| s.lifted_off).count();
        MonteCarloResult {
            samples,
            per_sample,
            probes,
            time,
            front_position,
            envelope_mean,
            envelope_std,
            lift_off_samples,
            contact_maps,
        }
    }
}

/// `a·b + c`: fused (one rounding) in the FMA kernel, which halves the kernel's
/// arithmetic instructions; separate in the plain one (never a slow software fma).
/// Which kernel runs is chosen once per process from the CPU ([`fma_kernel`]), so
/// every sample and every thread count gets the same arithmetic on one machine.
#[inline(always)]
fn multiply_add<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// Whether this CPU runs the FMA kernel: x86-64 with AVX2 and FMA (detected at run
/// time, once), or a build that targets FMA anyway. A portable build (no
/// `target-cpu`) then gives the same bits as a native one (the road fills and the
/// ChaCha8 refill dispatch at run time too, [`crate::cpu`], [`crate::road::chacha`]),
/// and on this machine it is the faster one (docs/monte-carlo.md §7).
pub fn fma_kernel() -> bool {
    static FMA: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FMA.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                return true;
            }
        }
        cfg!(target_feature = "fma")
    })
}

/// [`run_block_with`] compiled for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA ([`fma_kernel`] checks it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_block_avx2_fma(
    plan: &StepPlan,
    operators: &BlockOperators,
    geometry: &ProbeGeometry,
    maps: Option<&ContactMaps<'_>>,
    inputs: BlockInputs,
    first: usize,
    count: usize,
) -> BlockOutput {
    run_block_with::<true>(plan, operators, geometry, maps, inputs, first, count)
}

/// [`run_block_with`] compiled for AVX-512 (F and VL) as well: the native build's
/// instruction set on this machine (32 vector registers), the same bits (Rust never
/// contracts or reassociates, so only the explicit fused multiply-adds fuse).
///
/// # Safety
/// The CPU must have AVX2, FMA, AVX-512F and AVX-512VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
unsafe fn run_block_avx512(
    plan: &StepPlan,
    operators: &BlockOperators,
    geometry: &ProbeGeometry,
    maps: Option<&ContactMaps<'_>>,
    inputs: BlockInputs,
    first: usize,
    count: usize,
) -> BlockOutput {
    run_block_with::<true>(plan, operators, geometry, maps, inputs, first, count)
}

/// Advance samples `first..first + count` (count ≤ BLOCK) together, with the kernel
/// this CPU runs ([`fma_kernel`]).
fn run_block(
    plan: &StepPlan,
    operators: &BlockOperators,
    geometry: &ProbeGeometry,
    maps: Option<&ContactMaps<'_>>,
    inputs: BlockInputs,
    first: usize,
    count: usize,
) -> BlockOutput {
    #[cfg(target_arch = "x86_64")]
    if fma_kernel() && crate::cpu::avx512_vl() {
        // SAFETY: the CPU has AVX2, FMA, AVX-512F and AVX-512VL (checked just above).
        return unsafe { run_block_avx512(plan, operators, geometry, maps, inputs, first, count) };
    }
    #[cfg(target_arch = "x86_64")]
    if fma_kernel() && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 and FMA (checked just above and by fma_kernel).
        return unsafe { run_block_avx2_fma(plan, operators, geometry, maps, inputs, first, count) };
    }
    if fma_kernel() {
        return run_block_with::<true>(plan, operators, geometry, maps, inputs, first, count);
    }
    run_block_with::<false>(plan, operators, geometry, maps, inputs, first, count)
}

/// Wheel `j`'s contact force at point `n` without the deck's motion, per lane of a
/// block (N): G + k_t (h − z) + c_t (ḣ − ż), from the wheel inputs (`[point][wheel][lane]`)
/// and its vehicle DOF's rows of `u`, `u̇`. `None` for a wheel without a DOF (a moving
/// force). Shared by `observe_point` and the modal sweep, so the two are the same bits.
#[inline(always)]
fn tyre_force(
    plan: &StepPlan,
    elevation: &[f64],
    rate: &[f64],
    u: &[f64],
    v: &[f64],
    n: usize,
    j: usize,
) -> Option<[f64; BLOCK]> {
    let dof = plan.wheel_dof[j]?;
    let nw = plan.wheels();
    let (g, kt, ct) = (plan.static_loads[j], plan.tyre_stiffness[j], plan.tyre_damping[j]);
    let (h, h_dot) = (lanes(elevation, n * nw + j), lanes(rate, n * nw + j));
    let (z, z_dot) = (lanes(u, dof), lanes(v, dof));
    let mut force = [0.0f64; BLOCK];
    for s in 0..BLOCK {
        force[s] = g + kt * (h[s] - z[s]) + ct * (h_dot[s] - z_dot[s]);
    }
    Some(force)
}

/// Row `i` of a structure-of-arrays block (its `BLOCK` lanes).
#[inline(always)]
fn lanes(x: &[f64], i: usize) -> &[f64; BLOCK] {
    x[i * BLOCK..(i + 1) * BLOCK].try_into().expect("a block row has BLOCK lanes")
}

/// Σ x in a fixed order that vectorizes: eight interleaved partial sums (element `i`
/// into partial `i mod 8`), then combined pairwise. The order depends only on the
/// length, so the result is reproducible.
#[inline(always)]
fn lane_sum(x: &[f64]) -> f64 {
    let mut partial = [0.0f64; 8];
    let mut chunks = x.chunks_exact(8);
    for chunk in &mut chunks {
        for (p, v) in partial.iter_mut().zip(chunk) {
            *p += v;
        }
    }
    for (p, v) in partial.iter_mut().zip(chunks.remainder()) {
        *p += v;
    }
    ((partial[0] + partial[1]) + (partial[2] + partial[3])) + ((partial[4] + partial[5]) + (partial[6] + partial[7]))
}

/// Lanes of one SIMD-friendly chunk of samples.
const LANES: usize = 32;

/// The per-step maps rearranged for the block kernel: for each step, the row-major
/// `dofs × (3·dofs + 2·wheels)` matrix acting on `[u; u̇; ü; r₊; ṙ₊]`, then the load
/// column. Built once per run, shared by all blocks.
pub(crate) struct BlockOperators {
    width: usize,
    rows: Vec<f64>,
    loads: Vec<f64>,
    /// Several vehicles: every row's non-zero coefficients, so that a step costs what
    /// its couplings cost. A vehicle off the deck is coupled to nothing but its own
    /// wheels, and its block of the step map is exactly zero elsewhere (the LU keeps
    /// exact zeros), so the vehicles waiting on the approach or gone cost only their
    /// own small blocks. `None` for one vehicle (its dense kernel, bit for bit).
    sparse: Option<SparseRows>,
}

/// The non-zero coefficients of every row of every step: row `r = n·dofs + i` holds
/// `entries[starts[r]..starts[r + 1]]`, each (column, coefficient).
pub(crate) struct SparseRows {
    starts: Vec<usize>,
    entries: Vec<(u32, f64)>,
}

impl BlockOperators {
    pub(crate) fn new(plan: &StepPlan) -> Self {
        let nd = plan.dofs();
        let nw = plan.wheels();
        let width = 3 * nd + 2 * nw;
        let steps = plan.steps();
        if plan.modal.is_some() {
            // The modal kernel reads the plan's own data.
            return Self { width, rows: Vec::new(), loads: Vec::new(), sparse: None };
        }
        let mut rows = Vec::with_capacity(steps * nd * width);
        let mut loads = Vec::with_capacity(steps * nd);
        for op in &plan.operators {
            for i in 0..nd {
                rows.extend_from_slice(&op.from_displacement[i * nd..(i + 1) * nd]);
                rows.extend_from_slice(&op.from_velocity[i * nd..(i + 1) * nd]);
                rows.extend_from_slice(&op.from_acceleration[i * nd..(i + 1) * nd]);
                rows.extend_from_slice(&op.from_elevation[i * nw..(i + 1) * nw]);
                rows.extend_from_slice(&op.from_elevation_rate[i * nw..(i + 1) * nw]);
            }
            loads.extend_from_slice(&op.from_loads);
        }
        let mut sparse = (plan.schedule.vehicles.len() > 1).then(|| {
            let damped_tyres = plan.tyre_damping.iter().any(|&ct| ct != 0.0);
            let active = if damped_tyres { width } else { 3 * nd + nw };
            let mut starts = Vec::with_capacity(steps * nd + 1);
            let mut entries = Vec::new();
            for row in rows.chunks(width) {
                starts.push(entries.len());
                entries
                    .extend(row[..active].iter().enumerate().filter(|(_, c)| **c != 0.0).map(|(k, &c)| (k as u32, c)));
            }
            starts.push(entries.len());
            SparseRows { starts, entries }
        });
        // The sparse rows replace the dense ones (which are then not kept).
        if let Some(s) = sparse.as_mut() {
            s.entries.shrink_to_fit();
            rows = Vec::new();
        }
        Self { width, rows, loads, sparse }
    }
}

/// Advance samples `first..first + count` (count ≤ BLOCK) together; `FMA` chooses
/// fused multiply-adds.
///
/// Layout: `state` holds `[u; u̇; ü; r₊; ṙ₊]`, one row of `BLOCK` samples per entry, so
/// that one step is a small dense matrix times a `(3·dofs + 2·wheels) × BLOCK` block,
/// computed `LANES` samples at a time.
#[inline(always)]
fn run_block_with<const FMA: bool>(
    plan: &StepPlan,
    operators: &BlockOperators,
    geometry: &ProbeGeometry,
    maps: Option<&ContactMaps<'_>>,
    inputs: BlockInputs,
    first: usize,
    count: usize,
) -> BlockOutput {
    const B: usize = BLOCK;
    let nd = plan.dofs();
    let nv = plan.vehicle_dofs;
    let nw = plan.wheels();
    let np = geometry.positions.len();
    let points = plan.schedule.point_count();
    let c = plan.coefficients;
    let width = operators.width;
    let damped_tyres = plan.tyre_damping.iter().any(|&ct| ct != 0.0);
    // Columns of the operator that can be non-zero.
    let active = if damped_tyres { width } else { 3 * nd + nw };

    // Wheel inputs, [point][wheel][sample], and a stationary entry's departures.
    let (elev, rate, departures) = (inputs.elevation(), inputs.rate(), &inputs.departures);

    // state rows: u (nd), v (nd), a (nd), r₊ (nw), ṙ₊ (nw).
    let mut state = vec![0.0f64; width * B];
    let mut un = vec![0.0f64; nd * B];
    for i in 0..nd {
        let a_row = &mut state[(2 * nd + i) * B..(2 * nd + i + 1) * B];
        a_row.fill(plan.initial_acceleration_from_loads[i]);
        for j in 0..nw {
            let ca = plan.initial_acceleration_from_elevation[i * nw + j];
            let cr = plan.initial_acceleration_from_rate[i * nw + j];
            for s in 0..B {
                a_row[s] += ca * elev[j * B + s] + cr * rate[j * B + s];
            }
        }
        let ce: Vec<f64> = (0..nw).map(|j| plan.initial_from_elevation[i * nw + j]).collect();
        let u_row = &mut state[i * B..(i + 1) * B];
        for j in 0..nw {
            for s in 0..B {
                u_row[s] += ce[j] * elev[j * B + s];
            }
        }
    }
    if let Some((departure_u, departure_v)) = &departures {
        for i in 0..nd {
            for k in 0..nv {
                let cu = plan.initial_acceleration_from_vehicle_displacement[i * nv + k];
                let cv = plan.initial_acceleration_from_vehicle_velocity[i * nv + k];
                for s in 0..B {
                    state[(2 * nd + i) * B + s] += cu * departure_u[k * B + s] + cv * departure_v[k * B + s];
                }
            }
        }
        for i in 0..nv {
            for s in 0..B {
                state[i * B + s] += departure_u[i * B + s];
                state[(nd + i) * B + s] = departure_v[i * B + s];
            }
        }
    }

    let mut out = BlockOutput {
        first,
        count,
        max_deflection: vec![f64::NEG_INFINITY; np * B],
        max_moment: vec![f64::NEG_INFINITY; np * B],
        min_moment: vec![f64::INFINITY; np * B],
        lifted: vec![false; B],
        min_force: vec![f64::INFINITY; B],
        lifted_points: vec![0; B],
        first_lifted_point: vec![u32::MAX; B],
        env_mean: vec![0.0; points * np],
        env_m2: vec![0.0; points * np],
        non_finite: false,
        contact: if maps.is_some() { vec![ContactRecord::new(nw); count] } else { Vec::new() },
    };
    // Unilateral contact: each lane's pattern (wheels in flight) and landed wheels.
    let mut lane_pattern: Vec<ContactPattern> = vec![0; B];
    let mut lane_landed: Vec<ContactPattern> = vec![0; B];
    let mut lane = LaneScratch::new(nd, nw);
    let mut modal_scratch = plan.modal.as_ref().map(|m| m.scratch(B, nw));
    if maps.is_some() {
        for s in 0..count {
            lane.gather_state(&state, s);
            lane.gather_inputs(elev, rate, 0, s);
            linear_contact_forces(plan, 0, &lane.u, &lane.v, &lane.e, &lane.r, &mut lane.forces);
            let p = pattern_of(plan, &lane.forces);
            if p != 0 {
                release_wheels(plan, 0, p, &lane.forces, &mut lane.a);
                for i in 0..nd {
                    state[(2 * nd + i) * B + s] = lane.a[i];
                }
            }
            lane_pattern[s] = p;
            out.contact[s].observe(0.0, 0, p, &lane.forces, &mut lane_landed[s]);
            out.lifted[s] |= p != 0;
        }
    }

    // A function, not a closure: a closure is compiled for the CPU features of the
    // function that defines it, not for those of the kernel it is called from, and
    // this one is too large to be inlined; `#[inline(always)]` compiles it into each
    // kernel ([`run_block_avx2_fma`] included).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn observe_point(
        plan: &StepPlan,
        geometry: &ProbeGeometry,
        elev: &[f64],
        rate: &[f64],
        n: usize,
        state: &[f64],
        out: &mut BlockOutput,
    ) {
        let nd = plan.dofs();
        let nv = plan.vehicle_dofs;
        let nm = plan.modes;
        let nw = plan.wheels();
        let np = geometry.positions.len();
        let u = &state[..nd * B];
        let v = &state[nd * B..2 * nd * B];
        for p in 0..np {
            let mut d = [0.0f64; B];
            let mut m = [0.0f64; B];
            for k in 0..nm {
                let cd = geometry.deflection_rows[p][k];
                let cm = geometry.moment_rows[p][k];
                let xi = lanes(u, nv + k);
                for s in 0..B {
                    d[s] += cd * xi[s];
                    m[s] += cm * xi[s];
                }
            }
            out.record_probe(p, np, n, &d, &m);
        }
        // Contact forces: P = G + kt (h − z) + ct (ḣ − ż).
        let mut negative = [false; B];
        for j in 0..nw {
            let Some(mut force) = tyre_force(plan, elev, rate, u, v, n, j) else { continue };
            let contact = &plan.contacts[n][j];
            let (kt, ct) = (plan.tyre_stiffness[j], plan.tyre_damping[j]);
            if contact.on_deck {
                for k in 0..nm {
                    let kphi = kt * contact.mode_values[k];
                    let cphi = ct * contact.mode_values[k];
                    let cconv = ct * plan.schedule.wheel_velocity(n, j) * contact.mode_slopes[k];
                    let (xi, xi_dot) = (lanes(u, nv + k), lanes(v, nv + k));
                    for s in 0..B {
                        force[s] += (kphi + cconv) * xi[s] + cphi * xi_dot[s];
                    }
                }
            }
            out.record_force(&force, &mut negative);
        }
        out.record_lift_offs(n, &negative);
    }
    observe_point(plan, geometry, elev, rate, 0, &state, &mut out);

    // The modal kernel: whether the last step's sweep did this step's pass 1.
    let mut first_pass_done = false;
    for n in 0..plan.steps() {
        let next = n + 1;
        // Bring r₊ and ṙ₊ into the state block.
        for j in 0..nw {
            let src = (next * nw + j) * B;
            state[(3 * nd + j) * B..(3 * nd + j + 1) * B].copy_from_slice(&elev[src..src + B]);
            state[(3 * nd + nw + j) * B..(3 * nd + nw + j + 1) * B].copy_from_slice(&rate[src..src + B]);
        }
        if let (Some(modal), Some(scratch)) = (&plan.modal, modal_scratch.as_mut()) {
            let inputs = modal_sweep::ModalStepInputs {
                plan,
                modal,
                geometry,
                elevation: elev,
                rate,
                n,
                full_contact: maps.is_none(),
                first_pass_done,
            };
            first_pass_done = false;
            if let Some(next_done) = modal_sweep::modal_step::<FMA>(&inputs, &mut state, &mut un, scratch, &mut out) {
                first_pass_done = next_done;
                continue;
            }
        } else if let Some(sparse) = &operators.sparse {
            let loads = &operators.loads[n * nd..(n + 1) * nd];
            for i in 0..nd {
                let r = n * nd + i;
                let row = &sparse.entries[sparse.starts[r]..sparse.starts[r + 1]];
                for chunk in 0..B / LANES {
                    let mut acc = [loads[i]; LANES];
                    for &(k, coef) in row {
                        let k = k as usize;
                        let x = &state[k * B + chunk * LANES..k * B + chunk * LANES + LANES];
                        for l in 0..LANES {
                            acc[l] = multiply_add::<FMA>(coef, x[l], acc[l]);
                        }
                    }
                    un[i * B + chunk * LANES..i * B + chunk * LANES + LANES].copy_from_slice(&acc);
                }
            }
        } else {
            let loads = &operators.loads[n * nd..(n + 1) * nd];
            let rows = &operators.rows[n * nd * width..(n + 1) * nd * width];
            for i in 0..nd {
                let row = &rows[i * width..i * width + active];
                for chunk in 0..B / LANES {
                    let mut acc = [loads[i]; LANES];
                    for (k, &coef) in row.iter().enumerate() {
                        let x = &state[k * B + chunk * LANES..k * B + chunk * LANES + LANES];
                        for l in 0..LANES {
                            acc[l] = multiply_add::<FMA>(coef, x[l], acc[l]);
                        }
                    }
                    un[i * B + chunk * LANES..i * B + chunk * LANES + LANES].copy_from_slice(&acc);
                }
            }
        }
        if let Some(maps) = maps
            && !unilateral_step(
                plan,
                maps,
                n,
                &state,
                elev,
                rate,
                &mut un,
                &mut lane,
                &mut lane_pattern,
                &mut lane_landed,
                &mut out,
            )
        {
            out.non_finite = true;
            return out;
        }
        {
            // Disjoint rows so that the update vectorizes.
            let (u, rest) = state.split_at_mut(nd * B);
            let (v, rest) = rest.split_at_mut(nd * B);
            let a = &mut rest[..nd * B];
            for (((ui, vi), ai), uni) in u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut()).zip(un.iter()) {
                let an = c.a0 * (uni - *ui) - c.a2 * *vi - c.a3 * *ai;
                *vi += c.a6 * *ai + c.a7 * an;
                *ai = an;
                *ui = *uni;
            }
        }
        observe_point(plan, geometry, elev, rate, next, &state, &mut out);
    }
    out.non_finite = state[..2 * nd * B].chunks(B).any(|row| row[..count].iter().any(|x| !x.is_finite()))
        || out.max_deflection.iter().any(|x| x.is_nan());
    out
}

/// The wheel inputs of samples `first..first + count` over the plan's points
/// (`[point][wheel][lane]`), and each lane's departure from the equilibrium start for a
/// stationary entry (`(δu, u̇)`, `[dof][lane]`; `None` for the equilibrium start). A
/// run-up's inputs come first in the generated block (and are skipped by the plan's
/// steps). Kept out of line so that the block kernel's loop compiles as it did without
/// entry states.
#[inline(never)]
fn block_inputs(
    plan: &StepPlan,
    inputs: &dyn PreparedInputs,
    entry: &Entry,
    first: usize,
    count: usize,
) -> Result<BlockInputs, VbiError> {
    const B: usize = BLOCK;
    let nv = plan.vehicle_dofs;
    let nw = plan.wheels();
    let input_points = entry.input_schedule(plan).point_count();
    let mut elev = vec![0.0; input_points * nw * B];
    let mut rate = vec![0.0; input_points * nw * B];
    inputs.fill_block(first as u64, count, &mut elev, &mut rate, B)?;
    let mut departure_u = vec![0.0; nv * B];
    let mut departure_v = vec![0.0; nv * B];
    let random_entry = entry.departures(&elev, &rate, count, B, first as u64, |lane, du, dv| {
        for i in 0..nv {
            departure_u[i * B + lane] = du[i];
            departure_v[i * B + lane] = dv[i];
        }
    });
    Ok(BlockInputs {
        elevation: elev,
        rate,
        start: entry.run_up_steps() * nw * B,
        departures: random_entry.then_some((departure_u, departure_v)),
    })
}

/// A block's wheel inputs (elevation, rate; `[point][wheel][lane]`, the run-up's
/// points first) and its lanes' entry departures.
struct BlockInputs {
    elevation: Vec<f64>,
    rate: Vec<f64>,
    /// Where the plan's first point starts in `elevation` and `rate` (after the
    /// run-up's points).
    start: usize,
    /// `(δu, u̇)`, `[dof][lane]`; `None` for the equilibrium start.
    departures: Option<(Vec<f64>, Vec<f64>)>,
}

impl BlockInputs {
    /// Elevations at the plan's points, `[point][wheel][lane]`, m.
    fn elevation(&self) -> &[f64] {
        &self.elevation[self.start..]
    }

    /// Elevation rates at the plan's points, `[point][wheel][lane]`, m/s.
    fn rate(&self) -> &[f64] {
        &self.rate[self.start..]
    }
}

/// Unilateral contact, step `n` of a block whose full-contact candidate is in `un`:
/// every lane that was in flight, or whose candidate calls for a separation, is solved
/// again, alone, with the map of its pattern until the pattern is consistent at the end
/// of the step (module docs of [`crate::solve::contact`]). Lanes in full contact keep
/// the kernel's result, so a sample that never separates is the linear model's. False
/// if a map could not be built (the caller re-runs the block's samples one by one,
/// which reports the error).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn unilateral_step(
    plan: &StepPlan,
    maps: &ContactMaps<'_>,
    n: usize,
    state: &[f64],
    elevation: &[f64],
    rate: &[f64],
    un: &mut [f64],
    lane: &mut LaneScratch,
    lane_pattern: &mut [ContactPattern],
    lane_landed: &mut [ContactPattern],
    out: &mut BlockOutput,
) -> bool {
    let nd = plan.dofs();
    let next = n + 1;
    let c = plan.coefficients;
    let kernel_candidate = |lane: &mut LaneScratch, un: &[f64], s: usize| {
        for i in 0..nd {
            lane.un[i] = un[i * BLOCK + s];
            lane.an[i] = c.a0 * (lane.un[i] - lane.u[i]) - c.a2 * lane.v[i] - c.a3 * lane.a[i];
            lane.vn[i] = lane.v[i] + (c.a6 * lane.a[i] + c.a7 * lane.an[i]);
        }
    };
    // Vectorized pre-check over the block: the would-be forces of the full-contact
    // candidate. Only lanes that were in flight, or whose candidate calls for a
    // separation, or that have landed (their landing force is tracked), go on alone.
    let nv = plan.vehicle_dofs;
    let nw = plan.wheels();
    let mut flagged = [false; BLOCK];
    for s in 0..out.count {
        flagged[s] = lane_pattern[s] != 0;
    }
    let mut forces = vec![[0.0f64; BLOCK]; nw];
    for j in 0..nw {
        let Some(dof) = plan.wheel_dof[j] else { continue };
        let contact = &plan.contacts[next][j];
        let (g, kt, ct) = (plan.static_loads[j], plan.tyre_stiffness[j], plan.tyre_damping[j]);
        let speed = plan.schedule.wheel_velocity(next, j);
        let (h, h_dot) = (lanes(elevation, next * nw + j), lanes(rate, next * nw + j));
        let mut force = [0.0f64; BLOCK];
        let candidate_velocity = |i: usize, s: usize| {
            let (u, v, a) = (state[i * BLOCK + s], state[(nd + i) * BLOCK + s], state[(2 * nd + i) * BLOCK + s]);
            let an = c.a0 * (un[i * BLOCK + s] - u) - c.a2 * v - c.a3 * a;
            v + (c.a6 * a + c.a7 * an)
        };
        for s in 0..BLOCK {
            force[s] = g + kt * (h[s] - un[dof * BLOCK + s]);
        }
        if contact.on_deck {
            for k in 0..plan.modes {
                let kphi = kt * contact.mode_values[k];
                let row = &un[(nv + k) * BLOCK..(nv + k + 1) * BLOCK];
                for s in 0..BLOCK {
                    force[s] += kphi * row[s];
                }
            }
        }
        if ct != 0.0 {
            for s in 0..out.count {
                let mut hd = h_dot[s];
                if contact.on_deck {
                    for k in 0..plan.modes {
                        hd += contact.mode_values[k] * candidate_velocity(nv + k, s)
                            + speed * contact.mode_slopes[k] * un[(nv + k) * BLOCK + s];
                    }
                }
                force[s] += ct * (hd - candidate_velocity(dof, s));
            }
        }
        for s in 0..out.count {
            flagged[s] |= force[s] < 0.0;
        }
        forces[j] = force;
    }
    for s in 0..out.count {
        if !flagged[s] {
            // In full contact at both ends of the step: only a landed wheel's force is
            // tracked (its landing force).
            if lane_landed[s] != 0 {
                for (j, force) in forces.iter().enumerate() {
                    if lane_landed[s] & (1 << j) != 0 {
                        let peak = &mut out.contact[s].landing_force[j];
                        *peak = peak.max(force[s]);
                    }
                }
            }
            continue;
        }
        lane.gather_state(state, s);
        lane.gather_inputs(elevation, rate, next, s);
        let previous = lane_pattern[s];
        let mut pattern = previous;
        let mut iterations = 0;
        loop {
            if pattern == 0 {
                kernel_candidate(lane, un, s);
            } else {
                let Ok(map) = maps.operator(n, pattern) else { return false };
                let l = &mut *lane;
                step_candidate(&map, &c, &l.u, &l.v, &l.a, &l.e, &l.r, &mut l.un, &mut l.vn, &mut l.an);
            }
            linear_contact_forces(plan, next, &lane.un, &lane.vn, &lane.e, &lane.r, &mut lane.forces);
            let wanted = pattern_of(plan, &lane.forces);
            if wanted == pattern {
                break;
            }
            iterations += 1;
            if iterations > MAX_CONTACT_ITERATIONS {
                out.contact[s].unresolved_steps += 1;
                break;
            }
            pattern = wanted;
        }
        out.contact[s].iterations += iterations.min(MAX_CONTACT_ITERATIONS);
        if pattern != 0 {
            for i in 0..nd {
                un[i * BLOCK + s] = lane.un[i];
            }
            out.lifted[s] = true;
        }
        lane_pattern[s] = pattern;
        out.contact[s].observe(c.dt, previous, pattern, &lane.forces, &mut lane_landed[s]);
    }
    true
}

/// One lane of a block, gathered for the scalar unilateral-contact step.
struct LaneScratch {
    nd: usize,
    nw: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    un: Vec<f64>,
    vn: Vec<f64>,
    an: Vec<f64>,
    /// Road under the wheels at the point being checked.
    e: Vec<f64>,
    r: Vec<f64>,
    forces: Vec<f64>,
}

impl LaneScratch {
    fn new(nd: usize, nw: usize) -> Self {
        let z = |n: usize| vec![0.0; n];
        Self {
            nd,
            nw,
            u: z(nd),
            v: z(nd),
            a: z(nd),
            un: z(nd),
            vn: z(nd),
            an: z(nd),
            e: z(nw),
            r: z(nw),
            forces: z(nw),
        }
    }

    /// u, u̇, ü of lane `s` from the block state `[row][lane]`.
    fn gather_state(&mut self, state: &[f64], s: usize) {
        let nd = self.nd;
        for i in 0..nd {
            self.u[i] = state[i * BLOCK + s];
            self.v[i] = state[(nd + i) * BLOCK + s];
            self.a[i] = state[(2 * nd + i) * BLOCK + s];
        }
    }

    /// The road under the wheels at point `n` for lane `s` (`[point][wheel][lane]`).
    fn gather_inputs(&mut self, elevation: &[f64], rate: &[f64], n: usize, s: usize) {
        for j in 0..self.nw {
            self.e[j] = elevation[(n * self.nw + j) * BLOCK + s];
            self.r[j] = rate[(n * self.nw + j) * BLOCK + s];
        }
    }
}
