//! Checks and estimates of a plan without building one: whether a model is the one a
//! plan was built from, and how much memory a plan would take.

use super::StepPlan;
#[cfg(doc)]
use super::{StepOperator, WheelContact};
use crate::error::VbiError;
use crate::model::{Model, StepKernel};

impl StepPlan {
    /// Refuse a `model` this plan was not built from.
    ///
    /// # Errors
    /// [`VbiError::PlanMismatch`] naming the first thing that differs: the DOF count,
    /// the wheel count, the time step, the step count, or (for anything else the plan
    /// depends on) the model's [`Model::fingerprint`].
    pub fn check_model(&self, model: &Model) -> Result<(), VbiError> {
        let mismatch = |what, plan: String, model: String| Err(VbiError::PlanMismatch { what, plan, model });
        let dofs = model.vehicle.dof_count() + model.bridge.mode_count();
        if self.dofs() != dofs {
            return mismatch("DOFs", self.dofs().to_string(), dofs.to_string());
        }
        if self.wheels() != model.vehicle.wheels.len() {
            return mismatch("wheels", self.wheels().to_string(), model.vehicle.wheels.len().to_string());
        }
        if self.schedule.time_step.to_bits() != model.solver.time_step.to_bits() {
            return mismatch(
                "time step",
                format!("{} s", self.schedule.time_step),
                format!("{} s", model.solver.time_step),
            );
        }
        let fingerprint = model.fingerprint();
        if self.fingerprint != fingerprint {
            // The step count is only worked out when something differs.
            if let Ok(steps) = model.step_count()
                && steps != self.steps()
            {
                return mismatch("steps", self.steps().to_string(), steps.to_string());
            }
            return mismatch("fingerprint", format!("{:016x}", self.fingerprint), format!("{fingerprint:016x}"));
        }
        Ok(())
    }

    /// Estimated memory of a step plan, bytes, for `dofs` coupled DOFs (vehicle DOFs +
    /// modes), `wheels` wheels, `modes` bridge modes and `steps` time steps (a count
    /// that may not have been checked yet: see [`crate::motion::raw_step_count`]).
    ///
    /// Per step, the layout of a [`StepOperator`]: the three `dofs × dofs` maps, the
    /// load response and the two `dofs × wheels` maps (8 bytes a value, six vector
    /// headers of 24 bytes), and per wheel its [`WheelContact`] (mode values and slopes,
    /// 72 bytes of headers and flag). Measured on Example 1 (8 DOFs, 2 wheels): 2.6 kB per
    /// step against 2.2 kB counted; the estimate is scaled by 1.25 to cover that.
    pub fn estimated_bytes(dofs: usize, wheels: usize, modes: usize, steps: f64) -> f64 {
        let nd = dofs as f64;
        let nw = wheels as f64;
        let nm = modes as f64;
        let per_step = 8.0 * (3.0 * nd * nd + nd + 2.0 * nd * nw + 2.0 * nw * nm) + 6.0 * 24.0 + nw * 72.0;
        1.25 * per_step * steps
    }

    /// Estimated memory of a modal-kernel plan, bytes ([`Self::estimated_bytes`]'s
    /// counterpart): per step the wheels' [`WheelContact`]s, and the modal step's data
    /// with every wheel on the deck (their w_j and D⁻¹φ_j, `2·wheels·modes` values; the
    /// small system, `(2·wheels)²`; the load response, `dofs`; 9 vector headers), scaled
    /// by 1.25 as the dense estimate.
    pub fn estimated_modal_bytes(dofs: usize, wheels: usize, modes: usize, steps: f64) -> f64 {
        let nd = dofs as f64;
        let nw = wheels as f64;
        let nm = modes as f64;
        let per_step = 8.0 * (2.0 * nw * nm + 2.0 * nw * nm + 4.0 * nw * nw + nd + nw * nw) + 9.0 * 24.0 + nw * 72.0;
        1.25 * per_step * steps
    }

    /// [`Self::estimated_bytes`] (or [`Self::estimated_modal_bytes`], for the kernel
    /// the model's `solver.kernel` resolves to with every wheel on the deck) of the plan
    /// `model` would build, and its (unchecked) number of steps, without building it.
    pub fn estimate_for(model: &Model) -> Result<(f64, f64), VbiError> {
        let steps = crate::motion::raw_step_count(model.run_duration()?, model.solver.time_step);
        let (nv, nm, nw) = (model.vehicle.dof_count(), model.bridge.mode_count(), model.vehicle.wheels.len());
        let coupled = model.vehicle.wheels.iter().filter(|w| w.dof.is_some()).count();
        let dense = Self::estimated_bytes(nv + nm, nw, nm, steps);
        let kernel = Self::resolve_kernel(model.solver.kernel, Self::kernel_costs_of(nv, nm, nw, coupled), dense);
        let bytes = match kernel {
            StepKernel::Modal => Self::estimated_modal_bytes(nv + nm, nw, nm, steps),
            _ => dense,
        };
        Ok((bytes, steps))
    }
}
