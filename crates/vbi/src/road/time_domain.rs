//! The time-domain wheel inputs (`nonstationary`, `stationary`) prepared for one
//! schedule: the exact per-step transitions, the Padé states or the exact delay taps,
//! and the block recursion that fills many samples at once.

use super::ChaCha8;
use rand::RngExt;
use rand_distr::StandardNormal;

use super::config::InitialState;
use super::{PreparedInputs, sample_rng};
use crate::error::VbiError;

/// What every sample of a time-domain model shares on one schedule.
pub(super) struct TimeDomainPlan {
    pub(super) dim: usize,
    pub(super) index: Vec<usize>,
    pub(super) wheels: usize,
    pub(super) points: usize,
    pub(super) time_step: f64,
    pub(super) seed: u64,
    pub(super) initial: InitialState,
    pub(super) initial_factor: Vec<f64>,
    /// Per step: index into `factors`, or `None` when the vehicle does not move.
    pub(super) steps: Vec<Option<usize>>,
    /// Distinct (transition Φ, lower Cholesky factor of Q), row-major dim².
    pub(super) factors: Vec<(Vec<f64>, Vec<f64>)>,
    /// [`TrailingWheels::Exact`]: how every wheel's input is read off the front
    /// process (`None` for the Padé model, whose state holds the trailing wheels).
    pub(super) delay: Option<DelayTaps>,
}

/// Most grid points of [`DelayTaps`]' backward continuation (its step is `grid_step`, or
/// longest offset / this when that is coarser: 0.42 mm for a 4.2 m wheelbase).
pub(super) const MAX_BEHIND_POINTS: usize = 10_000;

/// The exact delay of [`TrailingWheels::Exact`], shared by all samples.
///
/// The front process is the road at the front axle's (possibly virtual) positions
/// `P_n`; a wheel at offset `l` is at `P_n − l`. Behind the start (`P_n − l < P_0`) the
/// road continues backwards from the front's initial value on a grid of step `h`, with
/// the exact backward OU step (the stationary OU process is reversible), or is zero for
/// a zero initial state. Values between grid points are interpolated linearly, as the
/// spatial model does on its grid.
pub(super) struct DelayTaps {
    /// Backward grid points (each h further behind P_0).
    pub(super) behind: usize,
    /// exp(−Ω_c·h), the backward OU transition over one grid step.
    pub(super) behind_transition: f64,
    /// √(σ²·(1 − exp(−2Ω_c·h))), its noise standard deviation, m.
    pub(super) behind_noise: f64,
    /// Per `[point][wheel]`: `(a, b, w)`, the input being `v[a] + w·(v[b] − v[a])` with
    /// `v` = the front values at the `points` time points, then the `behind` backward
    /// grid values.
    pub(super) taps: Vec<(usize, usize, f64)>,
}

impl DelayTaps {
    /// Taps for `wheels` wheels, wheel j being `distance_behind(n, j)` m behind the front
    /// positions `positions` (non-decreasing) at point n: its offset for one vehicle,
    /// its distance behind the lane leader's front axle for several (a wheel 0 m behind
    /// is the front process itself).
    pub(super) fn new(
        positions: &[f64],
        distance_behind: impl Fn(usize, usize) -> f64,
        wheels: usize,
        grid_step: f64,
        rate: f64,
        variance: f64,
    ) -> Self {
        let points = positions.len();
        let start = positions.first().copied().unwrap_or(0.0);
        // The farthest any wheel is behind the front (≥ how far behind the start it gets).
        let longest = (0..points)
            .flat_map(|n| (0..wheels).map(move |j| (n, j)))
            .fold(0.0f64, |m, (n, j)| m.max(distance_behind(n, j)));
        // At most MAX_BEHIND_POINTS grid points behind the start, whatever `grid_step`.
        let grid_step = grid_step.max(longest / MAX_BEHIND_POINTS as f64);
        let behind = if longest > 0.0 { (longest / grid_step).ceil() as usize + 1 } else { 0 };
        let behind_transition = (-rate * grid_step).exp();
        let behind_noise = (variance * (1.0 - behind_transition * behind_transition)).max(0.0).sqrt();
        // Backward value k (k = 0 is the front's initial value, index 0 of `v`).
        let back = |k: usize| if k == 0 { 0 } else { points + k - 1 };
        let mut taps = Vec::with_capacity(points * wheels);
        for (n, &p) in positions.iter().enumerate() {
            for d in (0..wheels).map(|j| distance_behind(n, j)) {
                if d <= 0.0 {
                    taps.push((n, n, 0.0));
                    continue;
                }
                let x = p - d;
                if x >= start {
                    // Last m with P_m ≤ x (x ≤ P_n, so m ≤ n).
                    let m = positions.partition_point(|&q| q <= x).saturating_sub(1);
                    let tap = match positions.get(m + 1) {
                        Some(&next) if next > positions[m] => {
                            (m, m + 1, ((x - positions[m]) / (next - positions[m])).clamp(0.0, 1.0))
                        }
                        _ => (m, m, 0.0),
                    };
                    taps.push(tap);
                } else {
                    let y = (start - x) / grid_step;
                    let k = (y.floor() as usize).min(behind.saturating_sub(1));
                    taps.push((back(k), back(k + 1), (y - k as f64).clamp(0.0, 1.0)));
                }
            }
        }
        Self { behind, behind_transition, behind_noise, taps }
    }
}

impl TimeDomainPlan {
    /// Run the state recursion of one sample from `rng` and hand the state at every
    /// time point to `visit(n, state)`, for any dimension (the block version below
    /// specializes dimensions 1–4 and does the same arithmetic).
    pub(super) fn run_any(&self, rng: &mut ChaCha8, mut visit: impl FnMut(usize, &[f64])) {
        let dim = self.dim;
        let mut state = vec![0.0f64; dim];
        let mut noise = vec![0.0f64; dim];
        let mut next = vec![0.0f64; dim];
        if self.initial == InitialState::Stationary {
            draw(&self.initial_factor, dim, &mut noise, rng);
            state.copy_from_slice(&noise);
        }
        for n in 0..self.points {
            visit(n, &state);
            if n + 1 == self.points {
                break;
            }
            let Some(f) = self.steps[n] else { continue };
            let (transition, factor) = &self.factors[f];
            draw(factor, dim, &mut noise, rng);
            for i in 0..dim {
                let row = &transition[i * dim..(i + 1) * dim];
                next[i] = row.iter().zip(state.iter()).map(|(a, x)| a * x).sum::<f64>() + noise[i];
            }
            state.copy_from_slice(&next);
        }
    }

    /// [`Self::run_any`] for `rngs.len()` samples at once, with the dimension a
    /// constant so that the small matrix products unroll. The state is handed to
    /// `visit(n, state)` laid out `[component][lane]` (`rngs.len()` lanes). Each lane
    /// draws from its own stream in the same order and does the same arithmetic as
    /// `run_any`, so the values do not depend on the block; the update runs across
    /// lanes, which vectorizes.
    #[inline(always)]
    pub(super) fn run_block_fixed<const D: usize>(&self, rngs: &mut [ChaCha8], mut visit: impl FnMut(usize, &[f64])) {
        let count = rngs.len();
        let mut state = vec![0.0f64; D * count];
        let mut xi = vec![0.0f64; D * count];
        let mut next = vec![0.0f64; D * count];
        let draw_all = |xi: &mut [f64], rngs: &mut [ChaCha8]| {
            for (lane, rng) in rngs.iter_mut().enumerate() {
                for d in 0..D {
                    xi[d * count + lane] = rng.sample(StandardNormal);
                }
            }
        };
        // out[i] = Σ_{k<D} a[i,k]·x[k] (+ Σ_{k≤i} l[i,k]·ξ[k]) lane by lane.
        let affine = |a: &[f64], x: &[f64], lower: &[f64], xi: &[f64], with_drift: bool, out: &mut [f64]| {
            for i in 0..D {
                let row = &mut out[i * count..(i + 1) * count];
                for (lane, value) in row.iter_mut().enumerate() {
                    let mut noise = lower[i * D] * xi[lane];
                    for k in 1..=i {
                        noise += lower[i * D + k] * xi[k * count + lane];
                    }
                    *value = if with_drift {
                        let mut sum = a[i * D] * x[lane];
                        for k in 1..D {
                            sum += a[i * D + k] * x[k * count + lane];
                        }
                        sum + noise
                    } else {
                        noise
                    };
                }
            }
        };
        if self.initial == InitialState::Stationary {
            draw_all(&mut xi, rngs);
            let factor = &self.initial_factor[..D * D];
            affine(factor, &[], factor, &xi, false, &mut state);
        }
        for n in 0..self.points {
            visit(n, &state);
            if n + 1 == self.points {
                break;
            }
            let Some(f) = self.steps[n] else { continue };
            let (transition, factor) = &self.factors[f];
            draw_all(&mut xi, rngs);
            affine(&transition[..D * D], &state, &factor[..D * D], &xi, true, &mut next);
            std::mem::swap(&mut state, &mut next);
        }
    }

    /// The states of `rngs.len()` samples, `[component][lane]`, at every time point.
    #[inline(always)]
    pub(super) fn run_block(&self, rngs: &mut [ChaCha8], mut visit: impl FnMut(usize, &[f64])) {
        let count = rngs.len();
        match self.dim {
            1 => self.run_block_fixed::<1>(rngs, visit),
            2 => self.run_block_fixed::<2>(rngs, visit),
            3 => self.run_block_fixed::<3>(rngs, visit),
            4 => self.run_block_fixed::<4>(rngs, visit),
            dim => {
                // One lane at a time, gathered into the block layout per time point.
                let mut states = vec![0.0f64; self.points * dim * count];
                for (lane, rng) in rngs.iter_mut().enumerate() {
                    self.run_any(rng, |n, state| {
                        for (d, x) in state.iter().enumerate() {
                            states[(n * dim + d) * count + lane] = *x;
                        }
                    });
                }
                for n in 0..self.points {
                    visit(n, &states[n * dim * count..(n + 1) * dim * count]);
                }
            }
        }
    }

    /// The wheel input of state index `k` (0: the front process; k ≥ 1: p_k − q_f).
    #[inline(always)]
    pub(super) fn wheel_value(state: &[f64], k: usize, stride: usize, lane: usize) -> f64 {
        if k == 0 { state[lane] } else { state[k * stride + lane] - state[lane] }
    }

    /// The backward continuation behind the start of [`DelayTaps`], drawn from `rng`
    /// after the front process: `values[points + k − 1]` is the road k grid steps
    /// behind P_0 (zero for a zero initial state, where the road starts flat at P_0).
    #[inline(always)]
    pub(super) fn fill_behind(
        &self,
        delay: &DelayTaps,
        rng: &mut ChaCha8,
        values: &mut [f64],
        stride: usize,
        lane: usize,
    ) {
        if self.initial == InitialState::Zero {
            return;
        }
        let mut g = values[lane];
        for k in 0..delay.behind {
            let xi: f64 = rng.sample(StandardNormal);
            g = delay.behind_transition * g + delay.behind_noise * xi;
            values[(self.points + k) * stride + lane] = g;
        }
    }
}

impl PreparedInputs for TimeDomainPlan {
    /// A block of one sample.
    fn fill(&self, sample: u64, elevation: &mut [f64], rate: &mut [f64]) -> Result<(), VbiError> {
        self.fill_block(sample, 1, elevation, rate, 1)
    }

    /// With the AVX2 and FMA twin where the CPU has them ([`crate::cpu::fill_block`]).
    fn fill_block(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), VbiError> {
        crate::cpu::fill_block(self, first, count, elevation, rate, stride)
    }
}

impl crate::cpu::BlockFill for TimeDomainPlan {
    /// [`PreparedInputs::fill_block`], inlined into its callers (so that it is
    /// compiled for the CPU features of each).
    #[inline(always)]
    fn fill_block_with(
        &self,
        first: u64,
        count: usize,
        elevation: &mut [f64],
        rate: &mut [f64],
        stride: usize,
    ) -> Result<(), VbiError> {
        let wheels = self.wheels;
        let mut rngs: Vec<ChaCha8> = (0..count).map(|lane| sample_rng(self.seed, first + lane as u64)).collect();
        match &self.delay {
            None => self.run_block(&mut rngs, |n, state| {
                for (j, &k) in self.index.iter().enumerate() {
                    let row = &mut elevation[(n * wheels + j) * stride..(n * wheels + j) * stride + count];
                    for (lane, e) in row.iter_mut().enumerate() {
                        *e = Self::wheel_value(state, k, count, lane);
                    }
                }
            }),
            Some(delay) => {
                // [front value at each point, then the backward grid][lane]
                let mut values = vec![0.0; (self.points + delay.behind) * count];
                self.run_block(&mut rngs, |n, state| {
                    values[n * count..(n + 1) * count].copy_from_slice(&state[..count])
                });
                for (lane, rng) in rngs.iter_mut().enumerate() {
                    self.fill_behind(delay, rng, &mut values, count, lane);
                }
                for (i, &(a, b, w)) in delay.taps.iter().enumerate() {
                    let (va, vb) = (&values[a * count..(a + 1) * count], &values[b * count..(b + 1) * count]);
                    for ((e, xa), xb) in elevation[i * stride..i * stride + count].iter_mut().zip(va).zip(vb) {
                        *e = xa + w * (xb - xa);
                    }
                }
            }
        }
        let dt = self.time_step;
        for row in rate[..wheels * stride].chunks_mut(stride) {
            row[..count].fill(0.0);
        }
        for i in wheels..self.points * wheels {
            let (before, current) = elevation.split_at(i * stride);
            let previous = &before[(i - wheels) * stride..(i - wheels) * stride + count];
            for ((r, e), e_prev) in rate[i * stride..i * stride + count].iter_mut().zip(&current[..count]).zip(previous)
            {
                *r = (e - e_prev) / dt;
            }
        }
        Ok(())
    }
}

/// x = L·ξ with ξ standard normal (L lower triangular, row-major, `dim`²).
pub(super) fn draw<R: rand::Rng + ?Sized>(factor: &[f64], dim: usize, out: &mut [f64], rng: &mut R) {
    let mut xi = [0.0f64; 8];
    let mut heap = Vec::new();
    let xi: &mut [f64] = if dim <= xi.len() {
        &mut xi[..dim]
    } else {
        heap.resize(dim, 0.0);
        &mut heap
    };
    for value in xi.iter_mut() {
        *value = rng.sample(StandardNormal);
    }
    for i in 0..dim {
        out[i] = (0..=i).map(|k| factor[i * dim + k] * xi[k]).sum();
    }
}
