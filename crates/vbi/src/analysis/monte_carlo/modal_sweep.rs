//! The modal kernel's pass over the bridge rows fused with the Newmark update, the
//! observation of the new point and the next step's pass 1 (full contact only).
//!
//! On the modal kernel a step of a block read every mode's rows several times: its
//! pass 1 (h_b, σ_j, ρ_rᵀh_b from u, u̇, ü), its pass 2
//! (x_b = h_b + Σ_j D⁻¹φ_j·weight_j + A⁻¹f), the Newmark update, the probes' deflection and moment, and each wheel's
//! contact force (two more sweeps over the modes per wheel). A long bridge's block
//! state does not fit in L1 (the 10-span viaduct with 30 modes and a truck: 56 kB of
//! state rows), so those sweeps were bound by L2 traffic. Here pass 2, the update, the
//! probes and the next step's pass 1 are one sweep, `SWEEP_LANES` lanes at a time with
//! every sum in registers, and the contact forces' deck terms come from the kernel's
//! own sums in O(wheels) per lane ([`ModalSteps::add_deck_force`]).
//!
//! The state and the probes' values are computed by the same operations in the same
//! order as the separate passes ([`super::run_block_with`]'s update and
//! `observe_point`, [`ModalSteps::step_coupling`]'s pass 1, [`ModalSteps::bridge_pass`]),
//! so they are bit for bit theirs; the contact forces group the same sums differently
//! and agree to round-off (test
//! `modal_kernel::fused_sweep_agrees_with_the_separate_passes_and_the_dense_kernel`).

// The lane loops index several same-length arrays in step (`for s in 0..W`), so that
// each reads as its formula; they vectorize as written.
#![allow(clippy::needless_range_loop)]

use super::{BLOCK, BlockOutput, tyre_force};
use crate::analysis::history::ProbeGeometry;
use crate::solve::{ModalScratch, ModalSteps, StepPlan, first_pass_mode};

/// Lanes per chunk of the fused sweep: with two wheels and one probe it keeps eight
/// sums (two weights, the deflection, the moment, and the next step's two ρᵀh and two
/// σ) in registers. On the viaduct (one thread, interleaved) 8 lanes measured
/// 1.32–1.38e7 sample-steps/s against 1.17–1.21e7 with 4 and 1.16–1.27e7 with 16 in
/// the AVX2 build (machine shared), and 1.55e7 against 1.49–1.51e7 with 16 in the
/// AVX-512 twins (quiet).
const SWEEP_LANES: usize = 8;

/// Lanes per chunk of the modal kernel's own passes over the modes
/// ([`ModalSteps::step_coupling`], [`ModalSteps::bridge_pass`]): its two-wheel pass 1
/// keeps four accumulators, which at 16 lanes fill 16 of the 32 vector registers (32
/// lanes spilled them).
const PASS_LANES: usize = 16;

/// One step of a block on the modal kernel (to point `n + 1`; `state` is
/// `[u; u̇; ü; r₊; ṙ₊]`, `BLOCK` lanes per row, with r₊ and ṙ₊ already at the new
/// point). In full contact (`full_contact`: no unilateral tyres) with at most 4 coupled
/// wheels and 2 probes, the whole step: `state` advanced and point `n + 1` observed
/// into `out`, and `Some(true)` if the sweep also did the next step's pass 1 (then
/// pass `first_pass_done` with it). Otherwise `None`: the candidate u₊ is in `un`,
/// for the caller's update and observation.
///
/// Its two halves (the kernel's coupling, then the sweep) are out of line, each in its
/// own function with AVX2 + FMA and AVX-512 twins. On the viaduct (`vbi bench --case
/// viaduct10-30-modes`, one thread) that measured 1.28e7 sample-steps/s, against
/// 1.16e7 inlined into the block kernel (whose register allocation they no longer
/// share) and 1.25e7 as one function.
#[inline(always)]
pub(super) fn modal_step<const FMA: bool>(
    step: &ModalStepInputs<'_>,
    state: &mut [f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
    out: &mut BlockOutput,
) -> Option<bool> {
    #[cfg(target_arch = "x86_64")]
    if FMA && crate::cpu::avx512_vl() {
        // SAFETY: the CPU has AVX2, FMA, AVX-512F and AVX-512VL (checked just above).
        unsafe {
            coupling_avx512(step, state, un, scratch);
            return finish_avx512(step, state, un, scratch, out);
        }
    }
    #[cfg(target_arch = "x86_64")]
    if FMA && crate::cpu::avx2_fma() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above).
        unsafe {
            coupling_avx2_fma(step, state, un, scratch);
            return finish_avx2_fma(step, state, un, scratch, out);
        }
    }
    coupling_out_of_line::<FMA>(step, state, un, scratch);
    finish_out_of_line::<FMA>(step, state, un, scratch, out)
}

/// What [`modal_step`] reads.
pub(super) struct ModalStepInputs<'a> {
    pub plan: &'a StepPlan,
    pub modal: &'a ModalSteps,
    pub geometry: &'a ProbeGeometry,
    /// Wheel inputs at the plan's points, `[point][wheel][lane]` (m, m/s).
    pub elevation: &'a [f64],
    pub rate: &'a [f64],
    /// The step (from point n to n + 1).
    pub n: usize,
    /// No unilateral tyres: the fused sweep may finish the step.
    pub full_contact: bool,
    /// The previous step's sweep did this step's pass 1 (what [`modal_step`] returned).
    pub first_pass_done: bool,
}

#[inline(never)]
fn coupling_out_of_line<const FMA: bool>(
    step: &ModalStepInputs<'_>,
    state: &[f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
) {
    coupling::<FMA>(step, state, un, scratch)
}

/// [`coupling`] compiled for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn coupling_avx2_fma(step: &ModalStepInputs<'_>, state: &[f64], un: &mut [f64], scratch: &mut ModalScratch) {
    coupling::<true>(step, state, un, scratch)
}

/// [`coupling`] compiled for AVX-512 (F and VL) as well (the same bits).
///
/// # Safety
/// The CPU must have AVX2, FMA, AVX-512F and AVX-512VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
#[inline(never)]
unsafe fn coupling_avx512(step: &ModalStepInputs<'_>, state: &[f64], un: &mut [f64], scratch: &mut ModalScratch) {
    coupling::<true>(step, state, un, scratch)
}

#[inline(never)]
fn finish_out_of_line<const FMA: bool>(
    step: &ModalStepInputs<'_>,
    state: &mut [f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
    out: &mut BlockOutput,
) -> Option<bool> {
    finish::<FMA>(step, state, un, scratch, out)
}

/// [`finish`] compiled for AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline(never)]
unsafe fn finish_avx2_fma(
    step: &ModalStepInputs<'_>,
    state: &mut [f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
    out: &mut BlockOutput,
) -> Option<bool> {
    finish::<true>(step, state, un, scratch, out)
}

/// [`finish`] compiled for AVX-512 (F and VL) as well (the same bits).
///
/// # Safety
/// The CPU must have AVX2, FMA, AVX-512F and AVX-512VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
#[inline(never)]
unsafe fn finish_avx512(
    step: &ModalStepInputs<'_>,
    state: &mut [f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
    out: &mut BlockOutput,
) -> Option<bool> {
    finish::<true>(step, state, un, scratch, out)
}

/// [`ModalSteps::step_coupling`] on the block.
#[inline(always)]
fn coupling<const FMA: bool>(step: &ModalStepInputs<'_>, state: &[f64], un: &mut [f64], scratch: &mut ModalScratch) {
    const B: usize = BLOCK;
    let (plan, n) = (step.plan, step.n);
    let (nd, nw) = (plan.dofs(), plan.wheels());
    let (u, rest) = state.split_at(nd * B);
    let (v, rest) = rest.split_at(nd * B);
    let (a, rest) = rest.split_at(nd * B);
    let (e, r) = rest.split_at(nw * B);
    step.modal.step_coupling::<FMA, B, PASS_LANES>(
        plan,
        n,
        u,
        v,
        a,
        e,
        &r[..nw * B],
        un,
        scratch,
        step.first_pass_done,
    );
}

/// The fused sweep where it has a version (`Some`: whether it did the next step's
/// pass 1), else pass 2 into `un` (`None`).
#[inline(always)]
fn finish<const FMA: bool>(
    step: &ModalStepInputs<'_>,
    state: &mut [f64],
    un: &mut [f64],
    scratch: &mut ModalScratch,
    out: &mut BlockOutput,
) -> Option<bool> {
    const W: usize = SWEEP_LANES;
    let &ModalStepInputs { plan, modal, geometry, n, full_contact, .. } = step;
    if full_contact {
        let nj = modal.coupled_wheels(n).len();
        // The next step's pass 1 rides along when it has as many coupled wheels and no
        // slope terms (its bridge vectors are then its wheels').
        let next =
            n + 1 < plan.steps() && modal.coupled_wheels(n + 1).len() == nj && modal.bridge_vectors(n + 1).0 == nj;
        let mut args = Sweep { step, un, scratch };
        let done = match (nj, geometry.positions.len(), next) {
            (0, 1, false) => args.run::<FMA, W, 0, 1, false>(state, out),
            (1, 1, false) => args.run::<FMA, W, 1, 1, false>(state, out),
            (2, 1, false) => args.run::<FMA, W, 2, 1, false>(state, out),
            (3, 1, false) => args.run::<FMA, W, 3, 1, false>(state, out),
            (4, 1, false) => args.run::<FMA, W, 4, 1, false>(state, out),
            (0, 2, false) => args.run::<FMA, W, 0, 2, false>(state, out),
            (1, 2, false) => args.run::<FMA, W, 1, 2, false>(state, out),
            (2, 2, false) => args.run::<FMA, W, 2, 2, false>(state, out),
            (3, 2, false) => args.run::<FMA, W, 3, 2, false>(state, out),
            (4, 2, false) => args.run::<FMA, W, 4, 2, false>(state, out),
            (0, 1, true) => args.run::<FMA, W, 0, 1, true>(state, out),
            (1, 1, true) => args.run::<FMA, W, 1, 1, true>(state, out),
            (2, 1, true) => args.run::<FMA, W, 2, 1, true>(state, out),
            (3, 1, true) => args.run::<FMA, W, 3, 1, true>(state, out),
            (4, 1, true) => args.run::<FMA, W, 4, 1, true>(state, out),
            (0, 2, true) => args.run::<FMA, W, 0, 2, true>(state, out),
            (1, 2, true) => args.run::<FMA, W, 1, 2, true>(state, out),
            (2, 2, true) => args.run::<FMA, W, 2, 2, true>(state, out),
            (3, 2, true) => args.run::<FMA, W, 3, 2, true>(state, out),
            (4, 2, true) => args.run::<FMA, W, 4, 2, true>(state, out),
            _ => None,
        };
        if done.is_some() {
            return done;
        }
    }
    modal.bridge_pass::<FMA, BLOCK, PASS_LANES>(n, un, scratch);
    None
}

/// One fused sweep: the step's inputs and the work space it writes.
struct Sweep<'a> {
    step: &'a ModalStepInputs<'a>,
    un: &'a mut [f64],
    scratch: &'a mut ModalScratch,
}

impl Sweep<'_> {
    /// The sweep for `NJ` coupled wheels and `NP` probes, `W` lanes at a time; with
    /// `NEXT`, also pass 1 of step n + 1 (which must have `NJ` coupled wheels and
    /// bridge vectors), as [`ModalSteps::step_coupling`] would do it. `Some(NEXT)`.
    #[inline(always)]
    fn run<const FMA: bool, const W: usize, const NJ: usize, const NP: usize, const NEXT: bool>(
        &mut self,
        state: &mut [f64],
        out: &mut BlockOutput,
    ) -> Option<bool> {
        const B: usize = BLOCK;
        let &ModalStepInputs { plan, modal, geometry, elevation, rate, n, .. } = self.step;
        let (un, scratch) = (&mut *self.un, &mut *self.scratch);
        let nd = plan.dofs();
        let nv = plan.vehicle_dofs;
        let nm = modal.modes();
        let nw = plan.wheels();
        let next = n + 1;
        let c = plan.coefficients;
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        let (u, rest) = state.split_at_mut(nd * B);
        let (v, rest) = rest.split_at_mut(nd * B);
        let a = &mut rest[..nd * B];

        // The vehicle rows' Newmark update (as the separate pass).
        for idx in 0..nv * B {
            let an = c.a0 * (un[idx] - u[idx]) - c.a2 * v[idx] - c.a3 * a[idx];
            v[idx] += c.a6 * a[idx] + c.a7 * an;
            a[idx] = an;
            u[idx] = un[idx];
        }

        // Contact forces P = G + kt (h − z) + ct (ḣ − ż), then the deck's part of the
        // coupled wheels' in the sweep (exactly the wheels with a DOF on the deck).
        let coupled = modal.coupled_wheels(n);
        let mut negative = [false; B];
        let mut w = 0;
        for j in 0..nw {
            let Some(mut f) = tyre_force(plan, elevation, rate, u, v, next, j) else { continue };
            if w < NJ && coupled[w] as usize == j {
                modal.add_deck_force::<FMA, B>(plan, n, w, scratch, &mut f);
                w += 1;
            }
            out.record_force(&f, &mut negative);
        }

        // Pass 2, the update and the observation, mode by mode.
        let spreads: [&[f64]; NJ] = std::array::from_fn(|w| &modal.spread(n, w)[..nm]);
        let deflection_rows: [&[f64]; NP] = std::array::from_fn(|p| &geometry.deflection_rows[p][..nm]);
        let moment_rows: [&[f64]; NP] = std::array::from_fn(|p| &geometry.moment_rows[p][..nm]);
        let loads = &modal.bridge_loads(n)[..nm];
        // Step n + 1's pass 1: its wheels' mode values at point n + 2 and its ρ.
        let next_phis: [&[f64]; NJ] = std::array::from_fn(|w| {
            if NEXT { &plan.contacts[n + 2][modal.coupled_wheels(n + 1)[w] as usize].mode_values[..nm] } else { &[] }
        });
        let next_rhos: [&[f64]; NJ] =
            std::array::from_fn(|r| if NEXT { &modal.bridge_vectors(n + 1).1[r * nm..(r + 1) * nm] } else { &[] });
        let ([cu, cv, ca], damped) = modal.first_pass_coefficients();
        let (cu, cv, ca) = (&cu[..nm], &cv[..nm], &ca[..nm]);
        let (weight_all, sigma_all, hat_all) = scratch.sweep_parts();
        let mut deflection = [[0.0f64; B]; NP];
        let mut moment = [[0.0f64; B]; NP];
        for o in (0..B).step_by(W) {
            let weights: [[f64; W]; NJ] =
                std::array::from_fn(|w| weight_all[w * B + o..w * B + o + W].try_into().expect("W lanes"));
            let mut d = [[0.0f64; W]; NP];
            let mut m = [[0.0f64; W]; NP];
            let mut sigma = [[0.0f64; W]; NJ];
            let mut hat = [[0.0f64; W]; NJ];
            for i in 0..nm {
                let at = (nv + i) * B + o;
                let mut x: [f64; W] = un[at..at + W].try_into().expect("W lanes");
                for w in 0..NJ {
                    let spread = spreads[w][i];
                    for s in 0..W {
                        x[s] = fma(spread, weights[w][s], x[s]);
                    }
                }
                let load = loads[i];
                for s in 0..W {
                    x[s] += load;
                }
                let ui: &mut [f64; W] = (&mut u[at..at + W]).try_into().expect("W lanes");
                let vi: &mut [f64; W] = (&mut v[at..at + W]).try_into().expect("W lanes");
                let ai: &mut [f64; W] = (&mut a[at..at + W]).try_into().expect("W lanes");
                for s in 0..W {
                    let an = c.a0 * (x[s] - ui[s]) - c.a2 * vi[s] - c.a3 * ai[s];
                    vi[s] += c.a6 * ai[s] + c.a7 * an;
                    ai[s] = an;
                    ui[s] = x[s];
                }
                for p in 0..NP {
                    let (cd, cm) = (deflection_rows[p][i], moment_rows[p][i]);
                    for s in 0..W {
                        d[p][s] += cd * x[s];
                        m[p][s] += cm * x[s];
                    }
                }
                if NEXT {
                    // Step n + 1's pass 1 on the new state, as `first_pass`: h_b into
                    // `un`, σ_j = φ_jᵀq_b and ρ_rᵀh_b.
                    let h = first_pass_mode::<FMA, W, NJ, NJ>(
                        (cu[i], cv[i], ca[i]),
                        damped,
                        &c,
                        (ui, vi, ai),
                        std::array::from_fn(|w| next_phis[w][i]),
                        std::array::from_fn(|r| next_rhos[r][i]),
                        &mut sigma,
                        &mut hat,
                    );
                    un[at..at + W].copy_from_slice(&h);
                }
            }
            for p in 0..NP {
                deflection[p][o..o + W].copy_from_slice(&d[p]);
                moment[p][o..o + W].copy_from_slice(&m[p]);
            }
            if NEXT {
                for w in 0..NJ {
                    sigma_all[w * B + o..w * B + o + W].copy_from_slice(&sigma[w]);
                    hat_all[w * B + o..w * B + o + W].copy_from_slice(&hat[w]);
                }
            }
        }

        // The probes' extremes and the envelope's moments, as `observe_point`.
        for p in 0..NP {
            out.record_probe(p, NP, next, &deflection[p], &moment[p]);
        }
        out.record_lift_offs(next, &negative);
        Some(NEXT)
    }
}
