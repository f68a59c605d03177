//! The moments recorded at every time point (deflection, moment, contact force).

use super::super::history::ProbeGeometry;
use super::step::Layout;
use crate::error::VbiError;
use crate::solve::StepPlan;

/// The recorded moments.
pub(super) struct Outputs {
    pub(super) mean_deflection: Vec<Vec<f64>>,
    pub(super) std_deflection: Vec<Vec<f64>>,
    pub(super) mean_moment: Vec<Vec<f64>>,
    pub(super) std_moment: Vec<Vec<f64>>,
    pub(super) mean_contact_force: Vec<Vec<f64>>,
    pub(super) std_contact_force: Vec<Vec<f64>>,
    /// E[d/dt deflection], m/s, `[probe][time point]`.
    pub(super) mean_deflection_rate: Vec<Vec<f64>>,
    /// std of the deflection rate, m/s.
    pub(super) std_deflection_rate: Vec<Vec<f64>>,
    /// Cov(deflection, its rate), m²/s.
    pub(super) deflection_rate_covariance: Vec<Vec<f64>>,
    /// E[d/dt moment], N·m/s.
    pub(super) mean_moment_rate: Vec<Vec<f64>>,
    /// std of the moment rate, N·m/s.
    pub(super) std_moment_rate: Vec<Vec<f64>>,
    /// Cov(moment, its rate), (N·m)²/s.
    pub(super) moment_rate_covariance: Vec<Vec<f64>>,
}

impl Outputs {
    pub(super) fn new(np: usize, nw: usize, points: usize) -> Self {
        let table = |rows: usize| (0..rows).map(|_| Vec::with_capacity(points)).collect::<Vec<Vec<f64>>>();
        Self {
            mean_deflection: table(np),
            std_deflection: table(np),
            mean_moment: table(np),
            std_moment: table(np),
            mean_contact_force: table(nw),
            std_contact_force: table(nw),
            mean_deflection_rate: table(np),
            std_deflection_rate: table(np),
            deflection_rate_covariance: table(np),
            mean_moment_rate: table(np),
            std_moment_rate: table(np),
            moment_rate_covariance: table(np),
        }
    }

    /// Record time point `point` from the covariance `cov` (N×N) and the mean (u, u̇).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn observe(
        &mut self,
        plan: &StepPlan,
        geometry: &ProbeGeometry,
        layout: Layout,
        h: &[f64],
        cov: &[f64],
        mu: &[f64],
        mv: &[f64],
        point: usize,
        coeff: &mut [f64],
    ) -> Result<(), VbiError> {
        let n = layout.size();
        let nv = plan.vehicle_dofs;
        let nm = plan.modes;
        let d = layout.d;
        let dt = plan.coefficients.dt;
        for i in 0..n {
            let v = cov[i * n + i];
            if !v.is_finite() {
                let dof = if i < 3 * layout.nd {
                    plan.dof_names[i % layout.nd].clone()
                } else {
                    format!("road filter state {}", (i - 3 * layout.nd) % d.max(1))
                };
                return Err(VbiError::NonFinite { time: plan.schedule.times[point], step: point, dof });
            }
        }
        // rᵀ·P_(block a, block b)·r over the modal coordinates, for the displacement
        // (offset 0) and velocity (offset nd) blocks.
        let modal_form = |row: &[f64], left: usize, right: usize| {
            let mut s = 0.0;
            for a in 0..nm {
                let ra = row[a];
                if ra == 0.0 {
                    continue;
                }
                let base = (left + nv + a) * n + right + nv;
                let r: f64 = (0..nm).map(|b| cov[base + b] * row[b]).sum();
                s += ra * r;
            }
            s
        };
        let velocity = layout.velocity();
        let xi = &mu[nv..];
        let xi_rate = &mv[nv..];
        let dot = |row: &[f64], x: &[f64]| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>();
        for p in 0..geometry.positions.len() {
            let dr = &geometry.deflection_rows[p];
            let mr = &geometry.moment_rows[p];
            self.mean_deflection[p].push(dot(dr, xi));
            self.std_deflection[p].push(modal_form(dr, 0, 0).max(0.0).sqrt());
            self.mean_moment[p].push(dot(mr, xi));
            self.std_moment[p].push(modal_form(mr, 0, 0).max(0.0).sqrt());
            self.mean_deflection_rate[p].push(dot(dr, xi_rate));
            self.std_deflection_rate[p].push(modal_form(dr, velocity, velocity).max(0.0).sqrt());
            self.deflection_rate_covariance[p].push(modal_form(dr, 0, velocity));
            self.mean_moment_rate[p].push(dot(mr, xi_rate));
            self.std_moment_rate[p].push(modal_form(mr, velocity, velocity).max(0.0).sqrt());
            self.moment_rate_covariance[p].push(modal_form(mr, 0, velocity));
        }
        // Contact force P = G + kt·(h − z) + ct·(ḣ − ż), h = H·x + φᵀξ,
        // ḣ = H·(x − x_prev)/dt + φᵀξ̇ + v·ψᵀξ.
        let speed = plan.schedule.speed[point];
        for j in 0..plan.wheels() {
            let g = plan.static_loads[j];
            let Some(dof) = plan.wheel_dof[j] else {
                self.mean_contact_force[j].push(g);
                self.std_contact_force[j].push(0.0);
                continue;
            };
            let kt = plan.tyre_stiffness[j];
            let ct = plan.tyre_damping[j];
            let contact = &plan.contacts[point][j];
            coeff.fill(0.0);
            coeff[dof] -= kt;
            coeff[layout.velocity() + dof] -= ct;
            if contact.on_deck {
                for k in 0..nm {
                    coeff[nv + k] += kt * contact.mode_values[k] + ct * speed * contact.mode_slopes[k];
                    coeff[layout.velocity() + nv + k] += ct * contact.mode_values[k];
                }
            }
            for m in 0..d {
                coeff[layout.filter() + m] += kt * h[j * d + m];
                if layout.dp > 0 {
                    coeff[layout.filter() + m] += ct * h[j * d + m] / dt;
                    coeff[layout.previous() + m] -= ct * h[j * d + m] / dt;
                }
            }
            let mean = g + (0..layout.nd).map(|i| coeff[i] * mu[i] + coeff[layout.velocity() + i] * mv[i]).sum::<f64>();
            let mut var = 0.0;
            for a in 0..n {
                let ca = coeff[a];
                if ca == 0.0 {
                    continue;
                }
                let row = &cov[a * n..(a + 1) * n];
                var += ca * row.iter().zip(coeff.iter()).map(|(x, y)| x * y).sum::<f64>();
            }
            self.mean_contact_force[j].push(mean);
            self.std_contact_force[j].push(var.max(0.0).sqrt());
        }
        Ok(())
    }
}
