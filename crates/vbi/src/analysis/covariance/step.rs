//! The augmented state's block layout and one exact step of its mean and covariance.

use crate::solve::{NewmarkCoefficients, StepOperator};

/// Block layout of the augmented state.
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    /// DOFs.
    pub(super) nd: usize,
    /// Filter states.
    pub(super) d: usize,
    /// Previous filter states carried (d with tyre dampers, else 0).
    pub(super) dp: usize,
}

impl Layout {
    pub(super) fn size(&self) -> usize {
        3 * self.nd + self.d + self.dp
    }
    pub(super) fn velocity(&self) -> usize {
        self.nd
    }
    pub(super) fn acceleration(&self) -> usize {
        2 * self.nd
    }
    pub(super) fn filter(&self) -> usize {
        3 * self.nd
    }
    pub(super) fn previous(&self) -> usize {
        3 * self.nd + self.d
    }
}

/// `output = Φ·input` for `input` of N rows of length `k` (row-major, N = layout size),
/// with Φ applied block by block: u₊ rows from the plan's operator plus `wx` on the
/// filter rows; ü₊ and u̇₊ by the Newmark relations; x₊ = F·x; x_prev₊ = x.
#[allow(clippy::too_many_arguments)]
pub(super) fn apply_step(
    op: &StepOperator,
    c: &NewmarkCoefficients,
    layout: Layout,
    wx: &[f64],
    f: &[f64],
    input: &[f64],
    output: &mut [f64],
    k: usize,
) {
    let Layout { nd, d, dp } = layout;
    let (in_u, rest) = input.split_at(nd * k);
    let (in_v, rest) = rest.split_at(nd * k);
    let (in_a, rest) = rest.split_at(nd * k);
    let in_x = &rest[..d * k];
    let (out_u, rest) = output.split_at_mut(nd * k);
    let (out_v, rest) = rest.split_at_mut(nd * k);
    let (out_a, rest) = rest.split_at_mut(nd * k);
    let (out_x, out_xp) = rest.split_at_mut(d * k);
    for i in 0..nd {
        let row = &mut out_u[i * k..(i + 1) * k];
        row.fill(0.0);
        for m in 0..nd {
            let cu = op.from_displacement[i * nd + m];
            let cv = op.from_velocity[i * nd + m];
            let ca = op.from_acceleration[i * nd + m];
            let ru = &in_u[m * k..(m + 1) * k];
            let rv = &in_v[m * k..(m + 1) * k];
            let ra = &in_a[m * k..(m + 1) * k];
            for (o, ((xu, xv), xa)) in row.iter_mut().zip(ru.iter().zip(rv).zip(ra)) {
                *o += cu * xu + cv * xv + ca * xa;
            }
        }
        for m in 0..d {
            let w = wx[i * d + m];
            if w != 0.0 {
                for (o, x) in row.iter_mut().zip(&in_x[m * k..(m + 1) * k]) {
                    *o += w * x;
                }
            }
        }
    }
    for (((un, u), (v, a)), (vn, an)) in
        out_u.iter().zip(in_u).zip(in_v.iter().zip(in_a)).zip(out_v.iter_mut().zip(out_a.iter_mut()))
    {
        let acc = c.a0 * (un - u) - c.a2 * v - c.a3 * a;
        *an = acc;
        *vn = v + c.a6 * a + c.a7 * acc;
    }
    for i in 0..d {
        let row = &mut out_x[i * k..(i + 1) * k];
        row.fill(0.0);
        for m in 0..d {
            let fm = f[i * d + m];
            if fm != 0.0 {
                for (o, x) in row.iter_mut().zip(&in_x[m * k..(m + 1) * k]) {
                    *o += fm * x;
                }
            }
        }
    }
    if dp > 0 {
        out_xp.copy_from_slice(in_x);
    }
}

/// The wheel terms of one step: u₊ gets W_n·x₊ − W_ṙ·H·x/dt with W_n = (W_r + W_ṙ/dt)·H
/// and x₊ = F·x + ε, so the filter block of Φ is `wx` = W_n·F − W_ṙ·H/dt and Γ_u =
/// `wn` = W_n (`h` = H, `f` = F; `damped_dt` = the time step when a tyre has a damper).
#[allow(clippy::too_many_arguments)]
pub(super) fn wheel_terms(
    op: &StepOperator,
    h: &[f64],
    layout: Layout,
    nw: usize,
    damped_dt: Option<f64>,
    f: &[f64],
    wn: &mut [f64],
    wx: &mut [f64],
) {
    let (nd, d) = (layout.nd, layout.d);
    for i in 0..nd {
        for m in 0..d {
            let (mut s, mut r) = (0.0, 0.0);
            for j in 0..nw {
                let hj = h[j * d + m];
                s += op.from_elevation[i * nw + j] * hj;
                if let Some(dt) = damped_dt {
                    r += op.from_elevation_rate[i * nw + j] * hj / dt;
                }
            }
            wn[i * d + m] = s + r;
            wx[i * d + m] = -r;
        }
        for m in 0..d {
            let s: f64 = (0..d).map(|l| wn[i * d + l] * f[l * d + m]).sum();
            wx[i * d + m] += s;
        }
    }
}

/// `cov += Γ·Q·Γᵀ` with Γ = [W_n; a7·a0·W_n; a0·W_n; I; 0] (`wn` = W_n; `gamma` and
/// `gq` are scratch of N × d).
pub(super) fn add_noise(
    c: &NewmarkCoefficients,
    layout: Layout,
    wn: &[f64],
    q: &[f64],
    gamma: &mut [f64],
    gq: &mut [f64],
    cov: &mut [f64],
) {
    let (nd, d, n) = (layout.nd, layout.d, layout.size());
    gamma.fill(0.0);
    for i in 0..nd {
        for m in 0..d {
            let w = wn[i * d + m];
            gamma[i * d + m] = w;
            gamma[(layout.velocity() + i) * d + m] = c.a7 * c.a0 * w;
            gamma[(layout.acceleration() + i) * d + m] = c.a0 * w;
        }
    }
    for m in 0..d {
        gamma[(layout.filter() + m) * d + m] = 1.0;
    }
    for i in 0..n {
        for m in 0..d {
            gq[i * d + m] = (0..d).map(|l| gamma[i * d + l] * q[l * d + m]).sum();
        }
    }
    for i in 0..n {
        let gi = &gq[i * d..(i + 1) * d];
        let row = &mut cov[i * n..(i + 1) * n];
        for (j, o) in row.iter_mut().enumerate() {
            let gj = &gamma[j * d..(j + 1) * d];
            *o += gi.iter().zip(gj).map(|(x, y)| x * y).sum::<f64>();
        }
    }
}
