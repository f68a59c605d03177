//! The modal step kernel: one Newmark step in O(modes·wheels + vehicle DOFs²) per
//! sample, with O(modes·wheels) stored per step (docs/solver.md, "Step kernels").
//!
//! In modal coordinates the bridge's mass, damping and stiffness are diagonal, the
//! vehicle's blocks do not change along the run, and each wheel on the deck couples
//! the two through its mode values φ_j = φ(x_j) and slopes ψ_j = φ'(x_j). The effective
//! matrix of a step, A = K + a0·M + a1·C at the new time point, is therefore
//!
//! ```text
//! A = A0 + Σ_j U_j V_jᵀ + Σ_d U_d V_dᵀ,    A0 = diag(A0_vv, D)   (constant)
//! U_j = [0; φ_j],  V_j = [−κ_j e_d; w_j],  w_j = κ_j φ_j + c_j·v_j·ψ_j,  κ_j = k_j + a1·c_j
//! U_d = [e_d; 0],  V_d = [0; r_d],         r_d = −Σ_{j at d} w_j + Σ_{masses q at d} t_q
//! ```
//!
//! for the wheels j on the deck (k_j, c_j the tyre's stiffness and damping, v_j the
//! wheel's velocity, d its vehicle DOF) and t_q = −m_q·s̈·y'_q the paper's slope terms.
//! A0_vv holds the vehicle with its tyres on a rigid road, D = ω² + a0 + a1·2ζω. The
//! Woodbury identity solves A·x = b as x = y − Z·S·Vᵀy with y = A0⁻¹b, Z = A0⁻¹U and
//! S = (I + VᵀZ)⁻¹, a k×k matrix (k = wheels on the deck + their vehicle DOFs) worked
//! out once per step. The right-hand side `M·p + C·q + E·r₊ + R·ṙ₊` has the same
//! structure, so a step touches every mode a fixed number of times plus once per
//! wheel on the deck: the bridge's part of the dense map is never formed. The static
//! axle loads' response A⁻¹f is stored per step (as the dense kernel's `from_loads`).
//!
//! The dense map ([`StepPlan::pattern_operator`]) and this kernel give the same numbers
//! to round-off (tests `modal_kernel::*`: 1e-12 relative on the histories of every
//! built-in example).

// The lane loops index several same-length arrays in step (`for s in 0..L`), so that
// each reads as its formula; they vectorize as written.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

use super::plan::{NewmarkCoefficients, StepPlan};
use crate::error::VbiError;

/// The non-zero coefficients of the rows of a small matrix: row `i` holds
/// `entries[starts[i]..starts[i + 1]]`, each (column, coefficient).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SparseMatrix {
    starts: Vec<usize>,
    entries: Vec<(u32, f64)>,
}

impl SparseMatrix {
    /// The non-zeros of the rows of `rows × cols` matrix `value(i, k)`.
    fn from_fn(rows: usize, cols: usize, value: impl Fn(usize, usize) -> f64) -> Self {
        let mut starts = Vec::with_capacity(rows + 1);
        let mut entries = Vec::new();
        for i in 0..rows {
            starts.push(entries.len());
            for k in 0..cols {
                let x = value(i, k);
                if x != 0.0 {
                    entries.push((k as u32, x));
                }
            }
        }
        starts.push(entries.len());
        Self { starts, entries }
    }

    #[inline(always)]
    fn row(&self, i: usize) -> &[(u32, f64)] {
        &self.entries[self.starts[i]..self.starts[i + 1]]
    }
}

/// What one step of the modal kernel needs beyond the plan's contact geometry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ModalStep {
    /// The wheels with a vehicle DOF on the deck at the new point (the rank-one terms).
    wheels: Vec<u32>,
    /// Bridge vectors ρ, `modes` each: the w_j of `wheels`, then the slope terms t_q.
    rows: Vec<f64>,
    /// D⁻¹φ_j of `wheels`, `modes` each.
    spread: Vec<f64>,
    /// ρ_rᵀ·D⁻¹φ_j, `[ρ][wheel]`.
    cross: Vec<f64>,
    /// The vehicle DOFs of the small system's DOF columns.
    dofs: Vec<u32>,
    /// V_dᵀy = Σ coefficient·ρ_rᵀy_b: (DOF column, ρ index, coefficient).
    dof_terms: Vec<(u32, u32, f64)>,
    /// S = (I + VᵀZ)⁻¹, row-major k×k, the wheel columns first.
    inverse: Vec<f64>,
    /// A⁻¹·f: the response to the static axle loads (and the longitudinal loads), m.
    from_loads: Vec<f64>,
    /// w_jᵀ(A⁻¹f)_b of `wheels`, N.
    load_forces: Vec<f64>,
}

/// The modal kernel's data: the constant blocks and one [`ModalStep`] per step.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSteps {
    vehicle_dofs: usize,
    modes: usize,
    /// y_b = h∘u + … : the coefficients of u, u̇, ü of every mode in D⁻¹(M p + C q).
    mode_from_displacement: Vec<f64>,
    mode_from_velocity: Vec<f64>,
    mode_from_acceleration: Vec<f64>,
    /// A0_vv⁻¹(M_v p + C_v q) as rows over `[u_v; u̇_v; ü_v]`.
    vehicle_rows: SparseMatrix,
    /// Column d of A0_vv⁻¹ (its non-zeros, (row, value)), `[dof]`.
    dof_response: Vec<Vec<(u32, f64)>>,
    /// κ_j = k_j + a1·c_j of every wheel, N/m.
    kappa: Vec<f64>,
    /// Whether any tyre has damping (else σ_j is never needed).
    damped: bool,
    /// Largest ρ count and small-system size over the steps (scratch sizes).
    max_rows: usize,
    max_rank: usize,
    pub(crate) steps: Vec<ModalStep>,
}

impl ModalSteps {
    /// Bytes held, for the memory estimate and the bench.
    pub fn bytes(&self) -> usize {
        let per: usize = self
            .steps
            .iter()
            .map(|s| {
                8 * (s.rows.len() + s.spread.len() + s.cross.len() + s.inverse.len() + s.from_loads.len())
                    + 4 * (s.wheels.len() + s.dofs.len())
                    + 16 * s.dof_terms.len()
                    + 8 * 24
            })
            .sum();
        per + 8 * 3 * self.modes + 16 * self.vehicle_rows.entries.len()
    }

    /// Floating-point operations of one sample's step `n` (an FMA counts as 2),
    /// counted from the loops of [`Self::step`].
    pub fn flops_per_step(&self, plan: &StepPlan, n: usize) -> f64 {
        let step = &self.steps[n];
        let (nv, nm) = (self.vehicle_dofs as f64, self.modes as f64);
        let nj = step.wheels.len() as f64;
        let nr = (step.rows.len() / self.modes.max(1)) as f64;
        let k = nj + step.dofs.len() as f64;
        let coupled_wheels = plan.wheel_dof.iter().filter(|d| d.is_some()).count() as f64;
        let response: f64 = plan.wheel_dof.iter().flatten().map(|&d| self.dof_response[d].len() as f64).sum::<f64>();
        let dof_response: f64 = step.dofs.iter().map(|&d| self.dof_response[d as usize].len() as f64).sum();
        let sigma = if self.damped && nj > 0.0 { 5.0 * nm + 2.0 * nj * nm } else { 0.0 };
        2.0 * (3.0 * nm
            + nr * nm
            + nr * nj
            + self.vehicle_rows.entries.len() as f64
            + response
            + k * k
            + nj * nm
            + dof_response)
            + sigma
            + nj * 10.0
            + coupled_wheels * 4.0
            + nv
            + nm
    }

    /// [`Self::flops_per_step`] averaged over the steps.
    pub fn mean_flops_per_step(&self, plan: &StepPlan) -> f64 {
        let steps = self.steps.len().max(1);
        (0..self.steps.len()).map(|n| self.flops_per_step(plan, n)).sum::<f64>() / steps as f64
    }

    /// The kernel's data for `plan` (whose contacts, longitudinal terms and base blocks
    /// are in place).
    pub(crate) fn new(plan: &StepPlan) -> Result<Self, VbiError> {
        let nv = plan.vehicle_dofs;
        let nm = plan.modes;
        let nw = plan.wheels();
        let c = plan.coefficients;
        let (mass, damping, stiffness) = &plan.base_blocks;
        // The vehicle on a rigid road, tyres included (full contact).
        let mut damping_v = damping.view((0, 0), (nv, nv)).into_owned();
        let mut stiffness_v = stiffness.view((0, 0), (nv, nv)).into_owned();
        for j in 0..nw {
            if let Some(d) = plan.wheel_dof[j] {
                damping_v[(d, d)] += plan.tyre_damping[j];
                stiffness_v[(d, d)] += plan.tyre_stiffness[j];
            }
        }
        let mass_v = mass.view((0, 0), (nv, nv)).into_owned();
        let effective_v = &stiffness_v + &mass_v * c.a0 + &damping_v * c.a1;
        let inverse_v = if nv == 0 {
            DMatrix::zeros(0, 0)
        } else {
            effective_v.lu().try_inverse().ok_or(VbiError::SingularSystem { step: 0, time: plan.schedule.times[0] })?
        };
        let p_u = &inverse_v * (&mass_v * c.a0 + &damping_v * c.a1);
        let p_v = &inverse_v * (&mass_v * c.a2 + &damping_v * c.a4);
        let p_a = &inverse_v * (&mass_v * c.a3 + &damping_v * c.a5);
        let vehicle_rows = SparseMatrix::from_fn(nv, 3 * nv, |i, k| match k / nv.max(1) {
            0 => p_u[(i, k)],
            1 => p_v[(i, k - nv)],
            _ => p_a[(i, k - 2 * nv)],
        });
        let dof_response: Vec<Vec<(u32, f64)>> = (0..nv)
            .map(|d| (0..nv).filter(|&i| inverse_v[(i, d)] != 0.0).map(|i| (i as u32, inverse_v[(i, d)])).collect())
            .collect();
        let diagonal: Vec<f64> = (0..nm)
            .map(|i| stiffness[(nv + i, nv + i)] + c.a0 * mass[(nv + i, nv + i)] + c.a1 * damping[(nv + i, nv + i)])
            .collect();
        let mode_coefficient =
            |m: f64, d: f64, i: usize| (m * mass[(nv + i, nv + i)] + d * damping[(nv + i, nv + i)]) / diagonal[i];
        let kappa: Vec<f64> = (0..nw).map(|j| plan.tyre_stiffness[j] + c.a1 * plan.tyre_damping[j]).collect();
        let mut modal = ModalSteps {
            vehicle_dofs: nv,
            modes: nm,
            mode_from_displacement: (0..nm).map(|i| mode_coefficient(c.a0, c.a1, i)).collect(),
            mode_from_velocity: (0..nm).map(|i| mode_coefficient(c.a2, c.a4, i)).collect(),
            mode_from_acceleration: (0..nm).map(|i| mode_coefficient(c.a3, c.a5, i)).collect(),
            vehicle_rows,
            dof_response,
            kappa,
            damped: plan.tyre_damping.iter().any(|&ct| ct != 0.0),
            max_rows: 0,
            max_rank: 0,
            steps: Vec::with_capacity(plan.schedule.point_count().saturating_sub(1)),
        };
        let steps = plan.schedule.point_count() - 1;
        for n in 0..steps {
            let step = modal.step_at(plan, &diagonal, n)?;
            modal.max_rows = modal.max_rows.max(step.rows.len() / nm.max(1));
            modal.max_rank = modal.max_rank.max(step.wheels.len() + step.dofs.len());
            modal.steps.push(step);
        }
        Ok(modal)
    }

    /// The data of step `n` (to point n + 1).
    fn step_at(&self, plan: &StepPlan, diagonal: &[f64], n: usize) -> Result<ModalStep, VbiError> {
        let nm = self.modes;
        let point = n + 1;
        let speed_of = |j: usize| plan.schedule.wheel_velocity(point, j);
        let wheels: Vec<u32> = (0..plan.wheels())
            .filter(|&j| plan.contacts[point][j].on_deck && plan.wheel_dof[j].is_some())
            .map(|j| j as u32)
            .collect();
        let nj = wheels.len();
        let mut rows = Vec::with_capacity(nj * nm);
        let mut spread = Vec::with_capacity(nj * nm);
        for &j in &wheels {
            let j = j as usize;
            let contact = &plan.contacts[point][j];
            let (kappa, damping, speed) = (self.kappa[j], plan.tyre_damping[j], speed_of(j));
            rows.extend((0..nm).map(|i| kappa * contact.mode_values[i] + damping * speed * contact.mode_slopes[i]));
            spread.extend((0..nm).map(|i| contact.mode_values[i] / diagonal[i]));
        }
        // The slope terms t_q = −m_q·s̈·y'_q of the masses under way (model notes §5a).
        let mut slope_dofs = Vec::new();
        if let Some(slopes) = plan.mass_slopes.get(point) {
            for (q, &(dof, mass)) in plan.slope_masses.iter().enumerate() {
                let accel = plan.dof_acceleration(point, dof);
                let slope = &slopes[q * nm..(q + 1) * nm];
                if accel != 0.0 && slope.iter().any(|&s| s != 0.0) {
                    rows.extend(slope.iter().map(|s| -mass * accel * s));
                    slope_dofs.push(dof);
                }
            }
        }
        let nr = rows.len() / nm.max(1);
        let mut cross = vec![0.0; nr * nj];
        for r in 0..nr {
            for w in 0..nj {
                cross[r * nj + w] = dot(&rows[r * nm..(r + 1) * nm], &spread[w * nm..(w + 1) * nm]);
            }
        }
        // The DOF columns: every vehicle DOF a coupled wheel or a slope term acts on.
        let mut dofs: Vec<u32> = Vec::new();
        let mut dof_terms = Vec::new();
        let column_of = |dofs: &mut Vec<u32>, d: usize| match dofs.iter().position(|&x| x as usize == d) {
            Some(c) => c,
            None => {
                dofs.push(d as u32);
                dofs.len() - 1
            }
        };
        for (w, &j) in wheels.iter().enumerate() {
            let d = plan.wheel_dof[j as usize].expect("coupled wheels have a DOF");
            let col = column_of(&mut dofs, d);
            dof_terms.push((col as u32, w as u32, -1.0));
        }
        for (q, &d) in slope_dofs.iter().enumerate() {
            let col = column_of(&mut dofs, d);
            dof_terms.push((col as u32, (nj + q) as u32, 1.0));
        }
        let k = nj + dofs.len();
        // G = I + VᵀZ.
        let mut g = DMatrix::<f64>::identity(k, k);
        for (w, &j) in wheels.iter().enumerate() {
            let d = plan.wheel_dof[j as usize].expect("coupled wheels have a DOF");
            for w2 in 0..nj {
                g[(w, w2)] += cross[w * nj + w2];
            }
            for (e, &de) in dofs.iter().enumerate() {
                let z = self.dof_response[de as usize].iter().find(|(i, _)| *i as usize == d).map_or(0.0, |x| x.1);
                g[(w, nj + e)] -= self.kappa[j as usize] * z;
            }
        }
        for &(e, r, coef) in &dof_terms {
            for w2 in 0..nj {
                g[(nj + e as usize, w2)] += coef * cross[r as usize * nj + w2];
            }
        }
        let singular = || VbiError::SingularSystem { step: n, time: plan.schedule.times[point] };
        let inverse = if k == 0 { DMatrix::zeros(0, 0) } else { g.lu().try_inverse().ok_or_else(singular)? };
        if inverse.iter().any(|x| !x.is_finite()) {
            return Err(singular());
        }
        let mut step = ModalStep {
            wheels,
            rows,
            spread,
            cross,
            dofs,
            dof_terms,
            inverse: inverse.transpose().as_slice().to_vec(),
            from_loads: Vec::new(),
            load_forces: Vec::new(),
        };
        step.from_loads = self.load_response(plan, &step, diagonal, point);
        step.load_forces =
            (0..nj).map(|w| dot(&step.rows[w * nm..(w + 1) * nm], &step.from_loads[self.vehicle_dofs..])).collect();
        Ok(step)
    }

    /// A⁻¹·f at `point`, by the same Woodbury solve (y = A0⁻¹f, then the correction).
    fn load_response(&self, plan: &StepPlan, step: &ModalStep, diagonal: &[f64], point: usize) -> Vec<f64> {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let f = plan.full_contact_load(point);
        let mut y = vec![0.0; nv + nm];
        for d in 0..nv {
            for &(i, z) in &self.dof_response[d] {
                y[i as usize] += z * f[d];
            }
        }
        for i in 0..nm {
            y[nv + i] = f[nv + i] / diagonal[i];
        }
        let nj = step.wheels.len();
        let k = nj + step.dofs.len();
        let hat: Vec<f64> =
            (0..step.rows.len() / nm.max(1)).map(|r| dot(&step.rows[r * nm..(r + 1) * nm], &y[nv..])).collect();
        let mut vty = vec![0.0; k];
        for (w, &j) in step.wheels.iter().enumerate() {
            let d = plan.wheel_dof[j as usize].expect("coupled wheels have a DOF");
            vty[w] = -self.kappa[j as usize] * y[d] + hat[w];
        }
        for &(e, r, coef) in &step.dof_terms {
            vty[nj + e as usize] += coef * hat[r as usize];
        }
        let t = DMatrix::from_row_slice(k, k, &step.inverse) * DVector::from_column_slice(&vty);
        for w in 0..nj {
            for i in 0..nm {
                y[nv + i] -= step.spread[w * nm + i] * t[w];
            }
        }
        for (e, &d) in step.dofs.iter().enumerate() {
            for &(i, z) in &self.dof_response[d as usize] {
                y[i as usize] -= z * t[nj + e];
            }
        }
        y
    }

    /// The bridge's mode count.
    pub(crate) fn modes(&self) -> usize {
        self.modes
    }

    /// The wheels coupled to the deck by step `n` (to point n + 1): those with a
    /// vehicle DOF on the deck at point n + 1, in ascending order.
    pub(crate) fn coupled_wheels(&self, n: usize) -> &[u32] {
        &self.steps[n].wheels
    }

    /// D⁻¹φ_j of coupled wheel `w` (its position in [`Self::coupled_wheels`]) in step
    /// `n`, one value per mode.
    pub(crate) fn spread(&self, n: usize, w: usize) -> &[f64] {
        &self.steps[n].spread[w * self.modes..(w + 1) * self.modes]
    }

    /// The bridge rows of A⁻¹·f of step `n` (the static loads' response), one per mode.
    pub(crate) fn bridge_loads(&self, n: usize) -> &[f64] {
        &self.steps[n].from_loads[self.vehicle_dofs..]
    }

    /// The deck's part of coupled wheel `w`'s contact force at point n + 1 after step
    /// `n` ([`Self::step_coupling`] on `L` lanes), added to `force`, N:
    /// Σ_i (k_t φ_i + c_t v ψ_i) ξ₊,i + c_t φ_i ξ̇₊,i = w_jᵀξ₊ − c_t σ_j,
    /// since ξ̇₊ = a1·ξ₊ − q (q = a1·u + a4·u̇ + a5·ü of the old state, the Newmark
    /// update) and w_j = κ_j φ_j + c_t v ψ_j. w_jᵀξ₊ comes from the step's own sums:
    /// ŝ_j − Σ_w' (w_jᵀD⁻¹φ_w') t_w' + w_jᵀ(A⁻¹f)_b, so the force costs O(wheels) per
    /// lane instead of O(modes).
    #[inline(always)]
    pub(crate) fn add_deck_force<const FMA: bool, const L: usize>(
        &self,
        plan: &StepPlan,
        n: usize,
        w: usize,
        scratch: &ModalScratch,
        force: &mut [f64; L],
    ) {
        let step = &self.steps[n];
        let nj = step.wheels.len();
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        let ct = plan.tyre_damping[step.wheels[w] as usize];
        let mut deck = *lanes::<L>(&scratch.hat, w);
        for w2 in 0..nj {
            let (x, t) = (step.cross[w * nj + w2], lanes::<L>(&scratch.t, w2));
            for s in 0..L {
                deck[s] = fma(-x, t[s], deck[s]);
            }
        }
        let load = step.load_forces[w];
        if ct != 0.0 {
            let sigma = lanes::<L>(&scratch.sigma, w);
            for s in 0..L {
                deck[s] = fma(-ct, sigma[s], deck[s] + load);
            }
        } else {
            for s in 0..L {
                deck[s] += load;
            }
        }
        for s in 0..L {
            force[s] += deck[s];
        }
    }

    /// Scratch for [`ModalSteps::step`] with `lanes` samples.
    pub(crate) fn scratch(&self, lanes: usize, wheels: usize) -> ModalScratch {
        ModalScratch {
            q: vec![0.0; self.modes * lanes],
            sigma: vec![0.0; wheels * lanes],
            beta: vec![0.0; wheels * lanes],
            hat: vec![0.0; self.max_rows * lanes],
            vty: vec![0.0; self.max_rank * lanes],
            t: vec![0.0; self.max_rank * lanes],
            weight: vec![0.0; wheels * lanes],
            coupled: vec![usize::MAX; wheels],
        }
    }

    /// One step of `L` samples: `un` (`dofs` rows of `L` lanes) gets u₊ from the
    /// state rows `u`, `v`, `a` (`dofs × L` each) and the road at the new point
    /// (`elevation`, `rate`: `wheels × L`). `FMA` chooses fused multiply-adds, as in
    /// the dense block kernel; the passes over the modes take `W` lanes at a time (`W`
    /// divides `L`; 32 keeps a two-wheel pass's accumulators in registers).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step<const FMA: bool, const L: usize, const W: usize>(
        &self,
        plan: &StepPlan,
        n: usize,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        elevation: &[f64],
        rate: &[f64],
        un: &mut [f64],
        scratch: &mut ModalScratch,
    ) {
        self.step_coupling::<FMA, L, W>(plan, n, u, v, a, elevation, rate, un, scratch, false);
        self.bridge_pass::<FMA, L, W>(n, un, scratch);
    }

    /// Step `n`'s bridge vectors ρ (the w_j of its coupled wheels, then its slope
    /// terms), `modes` each, for a caller's fused pass 1: (their count, their values).
    pub(crate) fn bridge_vectors(&self, n: usize) -> (usize, &[f64]) {
        let rows = &self.steps[n].rows;
        (rows.len() / self.modes.max(1), rows)
    }

    /// Pass 1's coefficients of u, u̇, ü of every mode in h_b = D⁻¹(M p + C q), and
    /// whether any tyre has damping (σ_j needed): the inputs of [`first_pass_mode`].
    pub(crate) fn first_pass_coefficients(&self) -> ([&[f64]; 3], bool) {
        (
            [&self.mode_from_displacement[..], &self.mode_from_velocity[..], &self.mode_from_acceleration[..]],
            self.damped,
        )
    }

    /// Pass 2 of [`Self::step`], after [`Self::step_coupling`]: the bridge rows of `un`
    /// go from h_b to x_b = h_b + Σ_j D⁻¹φ_j (β_j − t_j) + A⁻¹f.
    #[inline(always)]
    pub(crate) fn bridge_pass<const FMA: bool, const L: usize, const W: usize>(
        &self,
        n: usize,
        un: &mut [f64],
        scratch: &ModalScratch,
    ) {
        let step = &self.steps[n];
        match step.wheels.len() {
            1 => self.second_pass::<FMA, L, W, 1>(step, un, scratch),
            2 => self.second_pass::<FMA, L, W, 2>(step, un, scratch),
            3 => self.second_pass::<FMA, L, W, 3>(step, un, scratch),
            4 => self.second_pass::<FMA, L, W, 4>(step, un, scratch),
            _ => self.second_pass_general::<FMA, L>(step, un, scratch),
        }
    }

    /// [`Self::step`] but for its pass 2 over the bridge rows: `un`'s vehicle rows get
    /// their u₊, its bridge rows h_b, and `scratch` the weights β_j − t_j of the coupled
    /// wheels ([`ModalScratch::sweep_parts`]), so that a caller can fuse pass 2 with its own
    /// sweep over the modes: x_b,i = h_b,i + Σ_j spread_j,i·weight_j (fused
    /// multiply-adds in the order of [`Self::coupled_wheels`], as `FMA` says), then
    /// + [`Self::bridge_loads`]ᵢ ([`Self::spread`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step_coupling<const FMA: bool, const L: usize, const W: usize>(
        &self,
        plan: &StepPlan,
        n: usize,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        elevation: &[f64],
        rate: &[f64],
        un: &mut [f64],
        scratch: &mut ModalScratch,
        first_pass_done: bool,
    ) {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let c = plan.coefficients;
        let step = &self.steps[n];
        let point = n + 1;
        let nj = step.wheels.len();
        let nr = step.rows.len() / nm.max(1);
        let k = nj + step.dofs.len();
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        for (w, &j) in step.wheels.iter().enumerate() {
            scratch.coupled[j as usize] = w;
        }

        // Pass 1 over the modes: h_b = D⁻¹(p_b + c_b∘q_b) into the bridge rows of `un`,
        // σ_j = φ_jᵀ·q_b (q = a1·u + a4·u̇ + a5·ü) and ρ_rᵀh_b.
        // (`first_pass_done`: a caller's sweep over the modes did it already, with the
        // same operations in the same order.)
        let phi = |w: usize| -> &[f64] { &plan.contacts[point][step.wheels[w] as usize].mode_values };
        match (nj, nr) {
            _ if first_pass_done => {}
            (1, 1) => self.first_pass::<FMA, L, W, 1, 1>(step, phi, u, v, a, un, scratch, &c),
            (2, 2) => self.first_pass::<FMA, L, W, 2, 2>(step, phi, u, v, a, un, scratch, &c),
            (3, 3) => self.first_pass::<FMA, L, W, 3, 3>(step, phi, u, v, a, un, scratch, &c),
            (4, 4) => self.first_pass::<FMA, L, W, 4, 4>(step, phi, u, v, a, un, scratch, &c),
            _ => self.first_pass_general::<FMA, L>(step, phi, u, v, a, un, scratch, &c),
        }
        // β_j = c_j(σ_j − q_d) − k_j r_j − c_j ṙ_j, and ŝ_r = ρ_rᵀ(h_b + Σ D⁻¹φ_j β_j).
        for (w, &j) in step.wheels.iter().enumerate() {
            let j = j as usize;
            let d = plan.wheel_dof[j].expect("coupled wheels have a DOF");
            let (kt, ct) = (plan.tyre_stiffness[j], plan.tyre_damping[j]);
            let (r, rd) = (lanes::<L>(elevation, j), lanes::<L>(rate, j));
            let sigma = lanes::<L>(&scratch.sigma, w);
            let (ud, vd, ad) = (lanes::<L>(u, d), lanes::<L>(v, d), lanes::<L>(a, d));
            let beta = &mut scratch.beta[w * L..(w + 1) * L];
            for s in 0..L {
                let qd = fma(c.a5, ad[s], fma(c.a4, vd[s], c.a1 * ud[s]));
                beta[s] = ct * (sigma[s] - qd) - kt * r[s] - ct * rd[s];
            }
        }
        for r in 0..nr {
            for w in 0..nj {
                let x = step.cross[r * nj + w];
                let (hat, beta) = (&mut scratch.hat[r * L..(r + 1) * L], &scratch.beta[w * L..(w + 1) * L]);
                for s in 0..L {
                    hat[s] = fma(x, beta[s], hat[s]);
                }
            }
        }

        // y_v = A0_vv⁻¹(M_v p_v + C_v q_v) + Σ_j z_d ω_j, ω_j = k_j r_j + c_j ṙ_j − c_j σ_j.
        for i in 0..nv {
            let mut acc = [0.0; L];
            for &(col, x) in self.vehicle_rows.row(i) {
                let col = col as usize;
                let source = match col / nv {
                    0 => lanes::<L>(u, col),
                    1 => lanes::<L>(v, col - nv),
                    _ => lanes::<L>(a, col - 2 * nv),
                };
                for s in 0..L {
                    acc[s] = fma(x, source[s], acc[s]);
                }
            }
            un[i * L..(i + 1) * L].copy_from_slice(&acc);
        }
        for j in 0..plan.wheels() {
            let Some(d) = plan.wheel_dof[j] else { continue };
            let (kt, ct) = (plan.tyre_stiffness[j], plan.tyre_damping[j]);
            let (r, rd) = (lanes::<L>(elevation, j), lanes::<L>(rate, j));
            let coupled = scratch.coupled[j];
            let mut omega = [0.0; L];
            for s in 0..L {
                omega[s] = kt * r[s] + ct * rd[s];
                if coupled != usize::MAX && self.damped {
                    omega[s] -= ct * scratch.sigma[coupled * L + s];
                }
            }
            for &(i, z) in &self.dof_response[d] {
                let target = &mut un[i as usize * L..(i as usize + 1) * L];
                for s in 0..L {
                    target[s] = fma(z, omega[s], target[s]);
                }
            }
        }

        // Vᵀy and t = S·Vᵀy.
        for (w, &j) in step.wheels.iter().enumerate() {
            let d = plan.wheel_dof[j as usize].expect("coupled wheels have a DOF");
            let kappa = self.kappa[j as usize];
            let (yd, hat) = (lanes::<L>(un, d), lanes::<L>(&scratch.hat, w));
            for s in 0..L {
                scratch.vty[w * L + s] = hat[s] - kappa * yd[s];
            }
        }
        scratch.vty[nj * L..k * L].fill(0.0);
        for &(e, r, coef) in &step.dof_terms {
            let hat = lanes::<L>(&scratch.hat, r as usize);
            let target = &mut scratch.vty[(nj + e as usize) * L..(nj + e as usize + 1) * L];
            for s in 0..L {
                target[s] = fma(coef, hat[s], target[s]);
            }
        }
        for p in 0..k {
            let mut acc = [0.0; L];
            for q in 0..k {
                let (x, y) = (step.inverse[p * k + q], lanes::<L>(&scratch.vty, q));
                for s in 0..L {
                    acc[s] = fma(x, y[s], acc[s]);
                }
            }
            scratch.t[p * L..(p + 1) * L].copy_from_slice(&acc);
        }

        // The weights of pass 2 (x_b = h_b + Σ_j D⁻¹φ_j (β_j − t_j) + A⁻¹f, left to the
        // caller), and x_v = y_v − Σ_d z_d t_d + A⁻¹f.
        for w in 0..nj {
            for s in 0..L {
                scratch.weight[w * L + s] = scratch.beta[w * L + s] - scratch.t[w * L + s];
            }
        }
        for (e, &d) in step.dofs.iter().enumerate() {
            let t = lanes::<L>(&scratch.t, nj + e);
            for &(i, z) in &self.dof_response[d as usize] {
                let target = &mut un[i as usize * L..(i as usize + 1) * L];
                for s in 0..L {
                    target[s] = fma(-z, t[s], target[s]);
                }
            }
        }
        for (i, &f) in step.from_loads[..nv].iter().enumerate() {
            let target = &mut un[i * L..(i + 1) * L];
            for s in 0..L {
                target[s] += f;
            }
        }
        for &j in &step.wheels {
            scratch.coupled[j as usize] = usize::MAX;
        }
    }
}

impl ModalSteps {
    /// Pass 1 of [`Self::step`] for `NJ` coupled wheels and `NR = NJ` bridge vectors:
    /// one sweep over the modes, `W` lanes at a time, with every accumulator in
    /// registers. The same operations in the same order as [`Self::first_pass_general`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn first_pass<'p, const FMA: bool, const L: usize, const W: usize, const NJ: usize, const NR: usize>(
        &self,
        step: &ModalStep,
        phi: impl Fn(usize) -> &'p [f64],
        u: &[f64],
        v: &[f64],
        a: &[f64],
        un: &mut [f64],
        scratch: &mut ModalScratch,
        c: &NewmarkCoefficients,
    ) {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let phis: [&[f64]; NJ] = std::array::from_fn(|w| &phi(w)[..nm]);
        let rhos: [&[f64]; NR] = std::array::from_fn(|r| &step.rows[r * nm..(r + 1) * nm]);
        let damped = self.damped;
        for o in (0..L).step_by(W) {
            let mut sigma = [[0.0; W]; NJ];
            let mut hat = [[0.0; W]; NR];
            for i in 0..nm {
                let at = (nv + i) * L + o;
                let (ui, vi, ai): (&[f64; W], &[f64; W], &[f64; W]) = (
                    u[at..at + W].try_into().expect("W lanes"),
                    v[at..at + W].try_into().expect("W lanes"),
                    a[at..at + W].try_into().expect("W lanes"),
                );
                let h = first_pass_mode::<FMA, W, NJ, NR>(
                    (self.mode_from_displacement[i], self.mode_from_velocity[i], self.mode_from_acceleration[i]),
                    damped,
                    c,
                    (ui, vi, ai),
                    std::array::from_fn(|w| phis[w][i]),
                    std::array::from_fn(|r| rhos[r][i]),
                    &mut sigma,
                    &mut hat,
                );
                un[at..at + W].copy_from_slice(&h);
            }
            for w in 0..NJ {
                scratch.sigma[w * L + o..w * L + o + W].copy_from_slice(&sigma[w]);
            }
            for r in 0..NR {
                scratch.hat[r * L + o..r * L + o + W].copy_from_slice(&hat[r]);
            }
        }
    }

    /// Pass 1 of [`Self::step`] for any number of wheels and bridge vectors.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn first_pass_general<'p, const FMA: bool, const L: usize>(
        &self,
        step: &ModalStep,
        phi: impl Fn(usize) -> &'p [f64],
        u: &[f64],
        v: &[f64],
        a: &[f64],
        un: &mut [f64],
        scratch: &mut ModalScratch,
        c: &NewmarkCoefficients,
    ) {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let nj = step.wheels.len();
        let nr = step.rows.len() / nm.max(1);
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        for i in 0..nm {
            let at = (nv + i) * L;
            let (cu, cv, ca) =
                (self.mode_from_displacement[i], self.mode_from_velocity[i], self.mode_from_acceleration[i]);
            for s in 0..L {
                un[at + s] = fma(ca, a[at + s], fma(cv, v[at + s], cu * u[at + s]));
                scratch.q[i * L + s] = fma(c.a5, a[at + s], fma(c.a4, v[at + s], c.a1 * u[at + s]));
            }
        }
        for w in 0..nj {
            let sigma = &mut scratch.sigma[w * L..(w + 1) * L];
            sigma.fill(0.0);
            if self.damped {
                for (i, &p) in phi(w)[..nm].iter().enumerate() {
                    for s in 0..L {
                        sigma[s] = fma(p, scratch.q[i * L + s], sigma[s]);
                    }
                }
            }
        }
        for r in 0..nr {
            let hat = &mut scratch.hat[r * L..(r + 1) * L];
            hat.fill(0.0);
            for (i, &x) in step.rows[r * nm..(r + 1) * nm].iter().enumerate() {
                for s in 0..L {
                    hat[s] = fma(x, un[(nv + i) * L + s], hat[s]);
                }
            }
        }
    }

    /// Pass 2 of [`Self::step`] on the bridge rows for `NJ` coupled wheels:
    /// `un_b += Σ_j D⁻¹φ_j·weight_j + A⁻¹f`, `W` lanes at a time. The same operations
    /// in the same order as [`Self::second_pass_general`].
    #[inline(always)]
    fn second_pass<const FMA: bool, const L: usize, const W: usize, const NJ: usize>(
        &self,
        step: &ModalStep,
        un: &mut [f64],
        scratch: &ModalScratch,
    ) {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        let spreads: [&[f64]; NJ] = std::array::from_fn(|w| &step.spread[w * nm..(w + 1) * nm]);
        for o in (0..L).step_by(W) {
            let weights: [[f64; W]; NJ] =
                std::array::from_fn(|w| scratch.weight[w * L + o..w * L + o + W].try_into().expect("W lanes"));
            for i in 0..nm {
                let at = (nv + i) * L + o;
                let target: &mut [f64; W] = (&mut un[at..at + W]).try_into().expect("W lanes");
                for w in 0..NJ {
                    let x = spreads[w][i];
                    for s in 0..W {
                        target[s] = fma(x, weights[w][s], target[s]);
                    }
                }
                let f = step.from_loads[nv + i];
                for s in 0..W {
                    target[s] += f;
                }
            }
        }
    }

    /// Pass 2 of [`Self::step`] for any number of wheels.
    #[inline(always)]
    fn second_pass_general<const FMA: bool, const L: usize>(
        &self,
        step: &ModalStep,
        un: &mut [f64],
        scratch: &ModalScratch,
    ) {
        let (nv, nm) = (self.vehicle_dofs, self.modes);
        let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
        for i in 0..nm {
            let at = (nv + i) * L;
            for w in 0..step.wheels.len() {
                let x = step.spread[w * nm + i];
                for s in 0..L {
                    un[at + s] = fma(x, scratch.weight[w * L + s], un[at + s]);
                }
            }
            let f = step.from_loads[nv + i];
            for s in 0..L {
                un[at + s] += f;
            }
        }
    }
}

/// Pass 1 at one mode on `W` lanes of its u, u̇, ü (`state`): h = D⁻¹(M p + C q) of
/// the mode (`coefficients`: those of u, u̇, ü in h, [`ModalSteps::first_pass_coefficients`]),
/// returned; φ_j·q (q = a1·u + a4·u̇ + a5·ü) added to `sigma[w]` when a tyre has
/// damping (`damped`), and ρ_r·h to `hat[r]` (`phi`, `rho`: the wheels' mode values
/// and the bridge vectors at the mode). Shared by [`ModalSteps::first_pass`] and the
/// Monte Carlo sweep that does the next step's pass 1, so that the two are the same
/// bits. The caller hoists the coefficients' and `damped`'s loads out of its loops.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn first_pass_mode<const FMA: bool, const W: usize, const NJ: usize, const NR: usize>(
    coefficients: (f64, f64, f64),
    damped: bool,
    c: &NewmarkCoefficients,
    state: (&[f64; W], &[f64; W], &[f64; W]),
    phi: [f64; NJ],
    rho: [f64; NR],
    sigma: &mut [[f64; W]; NJ],
    hat: &mut [[f64; W]; NR],
) -> [f64; W] {
    let fma = |x: f64, y: f64, z: f64| if FMA { x.mul_add(y, z) } else { x * y + z };
    let (ui, vi, ai) = state;
    let (cu, cv, ca) = coefficients;
    let mut h = [0.0; W];
    for s in 0..W {
        h[s] = fma(ca, ai[s], fma(cv, vi[s], cu * ui[s]));
    }
    if damped {
        let mut q = [0.0; W];
        for s in 0..W {
            q[s] = fma(c.a5, ai[s], fma(c.a4, vi[s], c.a1 * ui[s]));
        }
        for w in 0..NJ {
            for s in 0..W {
                sigma[w][s] = fma(phi[w], q[s], sigma[w][s]);
            }
        }
    }
    for r in 0..NR {
        for s in 0..W {
            hat[r][s] = fma(rho[r], h[s], hat[r][s]);
        }
    }
    h
}

/// Work space of [`ModalSteps::step`], sized once per block.
#[derive(Debug, Clone)]
pub(crate) struct ModalScratch {
    q: Vec<f64>,
    sigma: Vec<f64>,
    beta: Vec<f64>,
    hat: Vec<f64>,
    vty: Vec<f64>,
    t: Vec<f64>,
    /// β_j − t_j of the coupled wheels.
    weight: Vec<f64>,
    /// Position of each wheel among the step's coupled wheels (`usize::MAX`: none).
    coupled: Vec<usize>,
}

impl ModalScratch {
    /// For a caller's sweep that fuses pass 2 of one step with pass 1 of the next:
    /// this step's weights, and the next step's σ_j and ρ_rᵀh_b to fill
    /// (`[wheel][lane]`, `[ρ][lane]`).
    pub(crate) fn sweep_parts(&mut self) -> (&[f64], &mut [f64], &mut [f64]) {
        (&self.weight, &mut self.sigma, &mut self.hat)
    }
}

/// Row `i` of a structure-of-arrays block of `L` lanes.
#[inline(always)]
fn lanes<const L: usize>(x: &[f64], i: usize) -> &[f64; L] {
    x[i * L..(i + 1) * L].try_into().expect("L lanes")
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
