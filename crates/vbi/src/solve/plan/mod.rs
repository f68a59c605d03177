//! Assembly of the coupled matrices and the per-step affine maps.

use nalgebra::{DMatrix, DVector};

use super::modal::ModalSteps;
use crate::error::VbiError;
use crate::model::{Model, StepKernel};
use crate::road::WheelSchedule;

/// How much slower the modal kernel runs per multiply-add than the dense kernel's
/// regular rows (measured on this machine's examples; docs/solver.md).
const MODAL_LOOP_FACTOR: f64 = 1.5;

/// `auto` takes the modal kernel only when it saves at least a fifth of the dense
/// kernel's multiply-adds: where the two counts are close (Examples 2 and 3, 4 modes:
/// measured 6 % apart) the dense kernel, and its results to the last bit, stay.
const AUTO_MODAL_SHARE: f64 = 0.8;

/// `auto` also takes the modal kernel when the dense plan would hold more than this,
/// bytes (256 MB): a long run or a long convoy, where the modal kernel is about as fast
/// and holds a fraction of the memory (ten trucks on Example 1's span: 213 MB against
/// 820 MB, docs/solver.md).
const AUTO_MODAL_BYTES: f64 = 256e6;

mod budget;
mod longitudinal;
mod rigid;

pub use longitudinal::longitudinal_shares;

/// The Newmark-β integration constants, derived once (Bathe's notation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewmarkCoefficients {
    /// Time step, s.
    pub dt: f64,
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
    /// a0 = 1/(β·dt²).
    pub a0: f64,
    /// a1 = γ/(β·dt).
    pub a1: f64,
    /// a2 = 1/(β·dt).
    pub a2: f64,
    /// a3 = 1/(2β) − 1.
    pub a3: f64,
    /// a4 = γ/β − 1.
    pub a4: f64,
    /// a5 = dt/2·(γ/β − 2).
    pub a5: f64,
    /// a6 = dt·(1 − γ).
    pub a6: f64,
    /// a7 = γ·dt.
    pub a7: f64,
}

impl NewmarkCoefficients {
    /// Constants for time step `dt` (s) and parameters β, γ.
    pub fn new(dt: f64, beta: f64, gamma: f64) -> Self {
        Self {
            dt,
            beta,
            gamma,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 1.0 / (2.0 * beta) - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt / 2.0 * (gamma / beta - 2.0),
            a6: dt * (1.0 - gamma),
            a7: gamma * dt,
        }
    }
}

/// One wheel's contact geometry at one time point.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelContact {
    /// True if the wheel is on the deck (0 ≤ x ≤ L) and loads it.
    pub on_deck: bool,
    /// φᵢ(x_j) of every mode (zeros off the deck).
    pub mode_values: Vec<f64>,
    /// φᵢ'(x_j) of every mode (zeros off the deck).
    pub mode_slopes: Vec<f64>,
}

/// The affine map of one step (to time point `n + 1`). Matrices are row-major,
/// `dofs × dofs`; wheel matrices are `dofs × wheels`.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOperator {
    /// ∂u₊/∂u.
    pub(crate) from_displacement: Vec<f64>,
    /// ∂u₊/∂u̇.
    pub(crate) from_velocity: Vec<f64>,
    /// ∂u₊/∂ü.
    pub(crate) from_acceleration: Vec<f64>,
    /// Response to the static axle loads G_j, m.
    pub(crate) from_loads: Vec<f64>,
    /// ∂u₊/∂r₊ (per wheel), 1.
    pub(crate) from_elevation: Vec<f64>,
    /// ∂u₊/∂ṙ₊ (per wheel), s.
    pub(crate) from_elevation_rate: Vec<f64>,
}

/// Everything shared by all road samples of one scenario: kinematics, contact
/// geometry at every time point, and the per-step affine maps.
#[derive(Debug, Clone)]
pub struct StepPlan {
    /// Newmark constants.
    pub coefficients: NewmarkCoefficients,
    /// Kinematics of every time point.
    pub schedule: WheelSchedule,
    /// Number of vehicle DOFs (they come first in the state).
    pub vehicle_dofs: usize,
    /// Number of bridge modes.
    pub modes: usize,
    /// Names of all DOFs, vehicle first, then `mode_1`, `mode_2`, ...
    pub dof_names: Vec<String>,
    /// Static axle loads G_j, N.
    pub static_loads: Vec<f64>,
    /// Tyre stiffness of each wheel, N/m.
    pub tyre_stiffness: Vec<f64>,
    /// Tyre damping of each wheel, N·s/m.
    pub tyre_damping: Vec<f64>,
    /// Vehicle DOF each wheel acts on (`None`: moving force).
    pub wheel_dof: Vec<Option<usize>>,
    /// Contact geometry, `[time point][wheel]`.
    pub contacts: Vec<Vec<WheelContact>>,
    /// Step maps of the dense kernel; `operators[n]` goes from time point n to n + 1.
    /// Empty when the plan uses the modal kernel ([`Self::operator`] builds any of
    /// them on demand).
    pub operators: Vec<StepOperator>,
    /// The modal kernel's data (`None`: the dense kernel, [`Self::operators`]).
    pub(crate) modal: Option<ModalSteps>,
    /// Initial displacement per unit wheel elevation r_j(0): `dofs × wheels` (the
    /// vehicle starts in static equilibrium on the road under it, the bridge at rest).
    pub initial_from_elevation: Vec<f64>,
    /// Initial acceleration from the static loads.
    pub initial_acceleration_from_loads: Vec<f64>,
    /// Initial acceleration per unit r_j(0): `dofs × wheels`.
    pub initial_acceleration_from_elevation: Vec<f64>,
    /// Initial acceleration per unit ṙ_j(0): `dofs × wheels`.
    pub initial_acceleration_from_rate: Vec<f64>,
    /// Initial acceleration per unit departure of the vehicle's displacement from the
    /// equilibrium start: `dofs × vehicle_dofs` (−M⁻¹·K at t = 0; a stationary entry).
    pub(crate) initial_acceleration_from_vehicle_displacement: Vec<f64>,
    /// Initial acceleration per unit vehicle velocity: `dofs × vehicle_dofs` (−M⁻¹·C).
    pub(crate) initial_acceleration_from_vehicle_velocity: Vec<f64>,
    /// Load transfer: generalized force on every DOF per unit s̈, N/(m/s²) (kg·m on the
    /// pitch DOF); empty when load transfer is off.
    pub load_transfer: Vec<f64>,
    /// With several vehicles, the vehicle of each vehicle DOF, whose acceleration
    /// multiplies `load_transfer` there (empty: vehicle 0).
    pub(crate) load_transfer_vehicle: Vec<usize>,
    /// Deck couple per unit s̈ and unit mode slope of each wheel, e·share_j·M (kg·m);
    /// empty when the surface offset is 0.
    pub deck_couple: Vec<f64>,
    /// The paper's slope terms: (DOF, mass kg) of every mass, and per time point the
    /// mode slopes under each mass, `[point][mass·modes + k]` (zeros off the deck);
    /// both empty when off.
    pub(crate) slope_masses: Vec<(usize, f64)>,
    /// See `slope_masses`.
    pub(crate) mass_slopes: Vec<Vec<f64>>,
    /// Unilateral tyres (docs/contact.md): a wheel whose force would go negative
    /// separates, and the step uses the map of its contact pattern.
    pub unilateral: bool,
    /// The position-independent blocks (M, C, K), for the maps of other contact
    /// patterns and for the modal kernel.
    pub(crate) base_blocks: (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
    /// [`Model::fingerprint`] of the model the plan was built from.
    pub(crate) fingerprint: u64,
}

/// A set of wheels off the road: bit j set means wheel j is in flight (its tyre
/// carries nothing). 0 is full contact, the plan's own maps.
pub type ContactPattern = u32;

/// Most wheels a unilateral-contact vehicle may have (one bit each in a pattern).
pub const MAX_UNILATERAL_WHEELS: usize = 16;

/// The Newmark step of the vehicle alone on a rigid road (tyres to ground), shared by
/// every step of a run-up at constant speed: `u₊ = P_u·u + P_v·u̇ + P_a·ü + W_r·r₊ +
/// W_ṙ·ṙ₊`, row-major, `vehicle_dofs × vehicle_dofs` and `vehicle_dofs × wheels`.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidRoadStep {
    /// Vehicle DOFs.
    pub dofs: usize,
    /// Wheels.
    pub wheels: usize,
    /// ∂u₊/∂u.
    pub from_displacement: Vec<f64>,
    /// ∂u₊/∂u̇.
    pub from_velocity: Vec<f64>,
    /// ∂u₊/∂ü.
    pub from_acceleration: Vec<f64>,
    /// ∂u₊/∂r₊.
    pub from_elevation: Vec<f64>,
    /// ∂u₊/∂ṙ₊.
    pub from_elevation_rate: Vec<f64>,
    /// Acceleration per unit displacement, −M⁻¹(K + K_t), for the equations of motion.
    pub acceleration_from_displacement: Vec<f64>,
    /// Acceleration per unit velocity, −M⁻¹(C + C_t).
    pub acceleration_from_velocity: Vec<f64>,
    /// Acceleration per unit r, M⁻¹K_t.
    pub acceleration_from_elevation: Vec<f64>,
    /// Acceleration per unit ṙ, M⁻¹C_t.
    pub acceleration_from_rate: Vec<f64>,
}

/// The coupled matrices at one time point.
struct Coupled {
    mass: DMatrix<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    /// Right-hand side from G_j.
    load: DVector<f64>,
    /// Right-hand side per unit r_j (columns).
    elevation: DMatrix<f64>,
    /// Right-hand side per unit ṙ_j (columns).
    rate: DMatrix<f64>,
}

impl StepPlan {
    /// Build the schedule and all step maps of `model`.
    pub fn new(model: &Model) -> Result<StepPlan, VbiError> {
        let bridge = &model.bridge;
        let vehicle = &model.vehicle;
        let settings = model.solver;
        let coefficients = NewmarkCoefficients::new(settings.time_step, settings.beta, settings.gamma);
        let schedule = model.schedule()?;
        let steps = schedule.point_count() - 1;

        let nv = vehicle.dof_count();
        let nm = bridge.mode_count();
        let wheels = vehicle.wheels.len();
        let mut dof_names = vehicle.dof_names.clone();
        dof_names.extend((1..=nm).map(|i| format!("mode_{i}")));

        let static_loads = vehicle.static_axle_loads(model.gravity);
        let mut contacts = Vec::with_capacity(schedule.point_count());
        let length = bridge.length();
        for n in 0..schedule.point_count() {
            let mut row = Vec::with_capacity(wheels);
            for j in 0..wheels {
                let x = schedule.wheel_position(n, j);
                let on_deck = (0.0..=length).contains(&x);
                let mut values = vec![0.0; nm];
                let mut slopes = vec![0.0; nm];
                if on_deck {
                    bridge.mode_values(x, &mut values);
                    bridge.mode_slopes(x, &mut slopes);
                }
                row.push(WheelContact { on_deck, mode_values: values, mode_slopes: slopes });
            }
            contacts.push(row);
        }

        let mut plan = StepPlan {
            coefficients,
            schedule,
            vehicle_dofs: nv,
            modes: nm,
            dof_names,
            tyre_stiffness: vehicle.wheels.iter().map(|w| w.tyre_stiffness).collect(),
            tyre_damping: vehicle.wheels.iter().map(|w| w.tyre_damping).collect(),
            wheel_dof: vehicle.wheels.iter().map(|w| w.dof).collect(),
            static_loads,
            contacts,
            operators: Vec::new(),
            modal: None,
            initial_from_elevation: Vec::new(),
            initial_acceleration_from_loads: Vec::new(),
            initial_acceleration_from_elevation: Vec::new(),
            initial_acceleration_from_rate: Vec::new(),
            initial_acceleration_from_vehicle_displacement: Vec::new(),
            initial_acceleration_from_vehicle_velocity: Vec::new(),
            load_transfer: Vec::new(),
            load_transfer_vehicle: Vec::new(),
            deck_couple: Vec::new(),
            slope_masses: Vec::new(),
            mass_slopes: Vec::new(),
            unilateral: model.contact == crate::model::ContactModel::Unilateral,
            base_blocks: (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)),
            fingerprint: model.fingerprint(),
        };
        if plan.unilateral && wheels > MAX_UNILATERAL_WHEELS {
            return Err(VbiError::Vehicle(format!(
                "unilateral contact supports at most {MAX_UNILATERAL_WHEELS} wheels, the vehicle has {wheels}"
            )));
        }
        plan.longitudinal_terms(model)?;

        let base = plan.base_matrices(model);
        plan.base_blocks = base.clone();
        plan.initial_conditions(&base)?;
        if Self::resolve_kernel(settings.kernel, plan.kernel_costs(), plan.dense_plan_bytes()) == StepKernel::Modal {
            plan.modal = Some(ModalSteps::new(&plan)?);
        } else {
            plan.operators.reserve_exact(steps);
            for n in 0..steps {
                let op = plan.step_operator(&base, n)?;
                plan.operators.push(op);
            }
        }
        Ok(plan)
    }

    /// [`Self::estimated_bytes`] of this plan's dense kernel (whichever kernel it uses).
    pub fn dense_plan_bytes(&self) -> f64 {
        Self::estimated_bytes(self.dofs(), self.wheels(), self.modes, self.steps() as f64)
    }

    /// The kernel this plan uses: [`StepKernel::Dense`] or [`StepKernel::Modal`].
    pub fn kernel(&self) -> StepKernel {
        if self.modal.is_some() { StepKernel::Modal } else { StepKernel::Dense }
    }

    /// Multiply-adds per sample-step of the two kernels, (dense, modal), with the most
    /// wheels this plan has on the deck at once ([`Self::kernel_costs_of`]).
    pub fn kernel_costs(&self) -> (f64, f64) {
        let on_deck = self
            .contacts
            .iter()
            .map(|row| row.iter().zip(&self.wheel_dof).filter(|(c, d)| c.on_deck && d.is_some()).count())
            .max()
            .unwrap_or(0);
        Self::kernel_costs_of(self.vehicle_dofs, self.modes, self.wheels(), on_deck)
    }

    /// Multiply-adds per sample-step of the two kernels, (dense, modal), for
    /// `vehicle_dofs` vehicle DOFs, `modes` modes, `wheels` wheels of which at most
    /// `on_deck` are coupled to the deck at once: dense `dofs·(3·dofs + 2·wheels)`;
    /// modal `modes·(7 + 3·on_deck) + 3·vehicle_dofs² + (2·on_deck)² + 4·wheels·vehicle_dofs`,
    /// times [`MODAL_LOOP_FACTOR`] for its less regular loops.
    pub fn kernel_costs_of(vehicle_dofs: usize, modes: usize, wheels: usize, on_deck: usize) -> (f64, f64) {
        let (nv, nm, nw, on_deck) = (vehicle_dofs as f64, modes as f64, wheels as f64, on_deck as f64);
        let nd = nv + nm;
        let dense = nd * (3.0 * nd + 2.0 * nw);
        let rank = 2.0 * on_deck;
        let modal = MODAL_LOOP_FACTOR * (nm * (7.0 + 3.0 * on_deck) + 3.0 * nv * nv + rank * rank + 4.0 * nw * nv);
        (dense, modal)
    }

    /// The kernel `requested` resolves to for a model with these [`Self::kernel_costs_of`]
    /// counts and a dense plan of `dense_bytes` ([`Self::estimated_bytes`]).
    /// [`StepKernel::Auto`] takes the modal kernel when its count is below
    /// [`AUTO_MODAL_SHARE`] of the dense one's, or when the dense plan would hold more
    /// than [`AUTO_MODAL_BYTES`].
    pub fn resolve_kernel(requested: StepKernel, costs: (f64, f64), dense_bytes: f64) -> StepKernel {
        match requested {
            StepKernel::Auto if costs.1 < AUTO_MODAL_SHARE * costs.0 || dense_bytes > AUTO_MODAL_BYTES => {
                StepKernel::Modal
            }
            StepKernel::Auto => StepKernel::Dense,
            other => other,
        }
    }

    /// The dense map of step `n` (to point n + 1) in full contact: the stored one of
    /// the dense kernel, else built now (as [`Self::pattern_operator`] with pattern 0).
    pub fn operator(&self, n: usize) -> Result<std::borrow::Cow<'_, StepOperator>, VbiError> {
        match self.operators.get(n) {
            Some(op) => Ok(std::borrow::Cow::Borrowed(op)),
            None => Ok(std::borrow::Cow::Owned(self.pattern_operator(&self.base_blocks, n, 0)?)),
        }
    }

    /// The modal kernel's data, if the plan uses it.
    pub fn modal_steps(&self) -> Option<&ModalSteps> {
        self.modal.as_ref()
    }

    /// Total number of DOFs.
    pub fn dofs(&self) -> usize {
        self.vehicle_dofs + self.modes
    }

    /// Number of wheels.
    pub fn wheels(&self) -> usize {
        self.static_loads.len()
    }

    /// Number of steps (time points − 1).
    pub fn steps(&self) -> usize {
        self.schedule.point_count() - 1
    }

    /// The position-independent blocks: vehicle suspension and modal diagonal.
    fn base_matrices(&self, model: &Model) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let nv = self.vehicle_dofs;
        let nd = self.dofs();
        let mut mass = DMatrix::zeros(nd, nd);
        let mut damping = DMatrix::zeros(nd, nd);
        let mut stiffness = DMatrix::zeros(nd, nd);
        let vehicle = &model.vehicle;
        for r in 0..nv {
            for c in 0..nv {
                mass[(r, c)] = vehicle.mass[(r, c)];
                damping[(r, c)] = vehicle.damping[(r, c)];
                stiffness[(r, c)] = vehicle.stiffness[(r, c)];
            }
        }
        let omega = model.bridge.angular_frequencies();
        let zeta = model.bridge.damping_ratios();
        for i in 0..self.modes {
            mass[(nv + i, nv + i)] = 1.0;
            damping[(nv + i, nv + i)] = 2.0 * zeta[i] * omega[i];
            stiffness[(nv + i, nv + i)] = omega[i] * omega[i];
        }
        (mass, damping, stiffness)
    }

    /// Add the wheel terms of time point `n` to copies of the base blocks.
    fn coupled_at(&self, base: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>), n: usize) -> Coupled {
        self.coupled_in(base, n, 0)
    }

    /// [`Self::coupled_at`] with the wheels of `pattern` in flight: no tyre terms, no
    /// load on the deck, and the gravity their tyre carried at equilibrium, −G_j, on
    /// their DOF (the DOFs are measured from static equilibrium).
    fn coupled_in(
        &self,
        base: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        n: usize,
        pattern: ContactPattern,
    ) -> Coupled {
        let nv = self.vehicle_dofs;
        let nm = self.modes;
        let nd = self.dofs();
        let nw = self.wheels();
        let mut damping = base.1.clone();
        let mut stiffness = base.2.clone();
        let mut elevation = DMatrix::zeros(nd, nw);
        let mut rate = DMatrix::zeros(nd, nw);
        for j in 0..nw {
            let contact = &self.contacts[n][j];
            let kt = self.tyre_stiffness[j];
            let ct = self.tyre_damping[j];
            let phi = &contact.mode_values;
            let psi = &contact.mode_slopes;
            // dx_j/dt: the vehicle's speed, negative for a backward vehicle.
            let speed = self.schedule.wheel_velocity(n, j);
            if pattern & (1 << j) != 0 {
                continue;
            }
            let Some(d) = self.wheel_dof[j] else { continue };
            // Tyre on the axle: kt (z − h) + ct (ż − ḣ), h = φᵀξ + r, ḣ = φᵀξ̇ + v ψᵀξ + ṙ.
            stiffness[(d, d)] += kt;
            damping[(d, d)] += ct;
            elevation[(d, j)] += kt;
            rate[(d, j)] += ct;
            if contact.on_deck {
                for i in 0..nm {
                    stiffness[(d, nv + i)] -= kt * phi[i] + ct * speed * psi[i];
                    damping[(d, nv + i)] -= ct * phi[i];
                    stiffness[(nv + i, d)] -= kt * phi[i];
                    damping[(nv + i, d)] -= ct * phi[i];
                    for k in 0..nm {
                        stiffness[(nv + i, nv + k)] += kt * phi[i] * phi[k] + ct * speed * phi[i] * psi[k];
                        damping[(nv + i, nv + k)] += ct * phi[i] * phi[k];
                    }
                    elevation[(nv + i, j)] -= kt * phi[i];
                    rate[(nv + i, j)] -= ct * phi[i];
                }
            }
        }
        if let Some(slopes) = self.mass_slopes.get(n) {
            for (q, &(dof, mass)) in self.slope_masses.iter().enumerate() {
                let accel = self.dof_acceleration(n, dof);
                if accel == 0.0 {
                    continue;
                }
                for k in 0..nm {
                    stiffness[(dof, nv + k)] -= mass * accel * slopes[q * nm + k];
                }
            }
        }
        let load = self.load_in(n, pattern);
        Coupled { mass: base.0.clone(), damping, stiffness, load, elevation, rate }
    }

    /// The acceleration s̈ (m/s²) at point `n` of the vehicle that vehicle DOF `dof`
    /// belongs to (the one that multiplies its load transfer and slope terms).
    pub(crate) fn dof_acceleration(&self, n: usize, dof: usize) -> f64 {
        self.schedule.vehicle_acceleration(n, self.load_transfer_vehicle.get(dof).copied().unwrap_or(0))
    }

    /// The right-hand side from the static axle loads at point `n` with the wheels of
    /// `pattern` in flight: −G_j·φ(x_j) on the modes for each wheel on the deck (−G_j
    /// on the DOF of a wheel in flight), the load transfer and the deck couples.
    fn load_in(&self, n: usize, pattern: ContactPattern) -> DVector<f64> {
        let nv = self.vehicle_dofs;
        let nm = self.modes;
        let mut load = DVector::zeros(self.dofs());
        for j in 0..self.wheels() {
            let contact = &self.contacts[n][j];
            let g = self.static_loads[j];
            if pattern & (1 << j) != 0 {
                if let Some(d) = self.wheel_dof[j] {
                    load[d] -= g;
                }
                continue;
            }
            if contact.on_deck {
                for i in 0..nm {
                    load[nv + i] -= contact.mode_values[i] * g;
                }
            }
        }
        let accelerations: Vec<f64> =
            (0..self.schedule.vehicle_count()).map(|v| self.schedule.vehicle_acceleration(n, v)).collect();
        if accelerations.iter().any(|&a| a != 0.0) {
            let of_dof = |i: usize| accelerations[self.load_transfer_vehicle.get(i).copied().unwrap_or(0)];
            for (i, (l, f)) in load.iter_mut().zip(&self.load_transfer).enumerate() {
                *l += of_dof(i) * f;
            }
            for (j, &couple) in self.deck_couple.iter().enumerate() {
                let contact = &self.contacts[n][j];
                if contact.on_deck && pattern & (1 << j) == 0 {
                    let vehicle = self.schedule.vehicle_of(j);
                    // The tyre force points along the vehicle's travel: −x backward.
                    let accel = accelerations[vehicle] * self.schedule.vehicle_direction(vehicle);
                    for i in 0..nm {
                        load[nv + i] += accel * couple * contact.mode_slopes[i];
                    }
                }
            }
        }
        load
    }

    /// [`Self::load_in`] in full contact.
    pub(crate) fn full_contact_load(&self, n: usize) -> DVector<f64> {
        self.load_in(n, 0)
    }

    /// Initial state: bridge at rest, vehicle in static equilibrium on the road under
    /// its wheels; initial acceleration from the equations of motion at t = 0.
    fn initial_conditions(&mut self, base: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)) -> Result<(), VbiError> {
        let nv = self.vehicle_dofs;
        let nd = self.dofs();
        let nw = self.wheels();
        let at0 = self.coupled_at(base, 0);
        // Vehicle displacement per unit r_j(0): K_vv z = kt_j e_d (bridge held at rest).
        let mut initial = DMatrix::zeros(nd, nw);
        if nv > 0 {
            let kvv = at0.stiffness.view((0, 0), (nv, nv)).into_owned();
            let lu = kvv.lu();
            for j in 0..nw {
                if let Some(d) = self.wheel_dof[j] {
                    let mut rhs = DVector::zeros(nv);
                    rhs[d] = self.tyre_stiffness[j];
                    let z = lu.solve(&rhs).ok_or_else(|| VbiError::NotPositiveDefinite {
                        what: "vehicle stiffness on a rigid road".into(),
                    })?;
                    for r in 0..nv {
                        initial[(r, j)] = z[r];
                    }
                }
            }
        }
        let mass_lu = at0.mass.clone().lu();
        let solve = |rhs: &DVector<f64>| {
            mass_lu.solve(rhs).ok_or_else(|| VbiError::NotPositiveDefinite { what: "coupled mass matrix".into() })
        };
        let a_load = solve(&at0.load)?;
        let mut a_elev = DMatrix::zeros(nd, nw);
        let mut a_rate = DMatrix::zeros(nd, nw);
        for j in 0..nw {
            let rhs = at0.elevation.column(j) - &at0.stiffness * initial.column(j);
            a_elev.set_column(j, &solve(&rhs)?);
            a_rate.set_column(j, &solve(&at0.rate.column(j).into_owned())?);
        }
        let mut from_displacement = DMatrix::zeros(nd, nv);
        let mut from_velocity = DMatrix::zeros(nd, nv);
        for d in 0..nv {
            from_displacement.set_column(d, &(-solve(&at0.stiffness.column(d).into_owned())?));
            from_velocity.set_column(d, &(-solve(&at0.damping.column(d).into_owned())?));
        }
        self.initial_acceleration_from_vehicle_displacement = row_major(&from_displacement);
        self.initial_acceleration_from_vehicle_velocity = row_major(&from_velocity);
        self.initial_from_elevation = row_major(&initial);
        self.initial_acceleration_from_loads = a_load.iter().copied().collect();
        self.initial_acceleration_from_elevation = row_major(&a_elev);
        self.initial_acceleration_from_rate = row_major(&a_rate);
        Ok(())
    }

    fn step_operator(
        &self,
        base: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        n: usize,
    ) -> Result<StepOperator, VbiError> {
        self.pattern_operator(base, n, 0)
    }

    /// The map of step `n` (to time point n + 1) with the wheels of `pattern` in
    /// flight at n + 1. `pattern = 0` is `operators[n]`, bit for bit.
    pub fn pattern_operator(
        &self,
        base: &(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
        n: usize,
        pattern: ContactPattern,
    ) -> Result<StepOperator, VbiError> {
        let c = &self.coefficients;
        let m = self.coupled_in(base, n + 1, pattern);
        let effective = &m.stiffness + &m.mass * c.a0 + &m.damping * c.a1;
        let lu = effective.lu();
        let singular = || VbiError::SingularSystem { step: n, time: self.schedule.times[n + 1] };
        let inverse = lu.try_inverse().ok_or_else(singular)?;
        if inverse.iter().any(|v| !v.is_finite()) {
            return Err(singular());
        }
        let pu = &inverse * (&m.mass * c.a0 + &m.damping * c.a1);
        let pv = &inverse * (&m.mass * c.a2 + &m.damping * c.a4);
        let pa = &inverse * (&m.mass * c.a3 + &m.damping * c.a5);
        let g = &inverse * &m.load;
        let we = &inverse * &m.elevation;
        let wr = &inverse * &m.rate;
        Ok(StepOperator {
            from_displacement: row_major(&pu),
            from_velocity: row_major(&pv),
            from_acceleration: row_major(&pa),
            from_loads: g.iter().copied().collect(),
            from_elevation: row_major(&we),
            from_elevation_rate: row_major(&wr),
        })
    }

    /// Coupled matrices (M, C, K) at time point `n`, row-major. For tests and for the
    /// covariance propagation.
    pub fn matrices_at(&self, model: &Model, n: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let base = self.base_matrices(model);
        let c = self.coupled_at(&base, n);
        (c.mass, c.damping, c.stiffness)
    }

    /// Right-hand side at time point `n` for given wheel elevations and rates.
    pub fn load_at(&self, model: &Model, n: usize, elevation: &[f64], rate: &[f64]) -> DVector<f64> {
        let base = self.base_matrices(model);
        let c = self.coupled_at(&base, n);
        let r = DVector::from_column_slice(elevation);
        let rd = DVector::from_column_slice(rate);
        c.load + c.elevation * r + c.rate * rd
    }
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.nrows() * m.ncols());
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            out.push(m[(r, c)]);
        }
    }
    out
}
