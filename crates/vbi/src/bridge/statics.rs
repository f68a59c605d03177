//! Static flexibility of a bridge: the deflection and moment at a probe under a unit
//! load (or couple) at a point, from the kept modes and from the full FE model.

use super::element::{shape_slopes, shape_values};
use super::{Bridge, Location};

impl Bridge {
    /// Downward static deflection at `probe` (m) per unit downward force (N) at
    /// `load_at`, from the kept modes: Σ φᵢ(probe)φᵢ(load_at)/ωᵢ². Zero if `load_at`
    /// is off the deck.
    pub fn modal_static_deflection(&self, probe: f64, load_at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(load_at)) else {
            return 0.0;
        };
        let (np, na) = (shape_values(p.xi, p.h), shape_values(a.xi, a.h));
        (0..self.omegas.len())
            .map(|i| self.combine(p.element, &np, i) * self.combine(a.element, &na, i) / self.omega_squared[i])
            .sum()
    }

    /// Sagging static moment at `probe` (N·m per N) per unit downward force at
    /// `load_at`, from the kept modes: −EI(probe)·Σ φᵢ''(probe)φᵢ(load_at)/ωᵢ².
    pub fn modal_static_moment(&self, probe: f64, load_at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(load_at)) else {
            return 0.0;
        };
        let na = shape_values(a.xi, a.h);
        let mut moment = 0.0;
        self.moment_weights(p, probe, |element, weights, side| {
            for i in 0..self.omegas.len() {
                moment -=
                    side * self.combine(element, &weights, i) * self.combine(a.element, &na, i) / self.omega_squared[i];
            }
        });
        moment
    }

    /// Free DOFs of `element` (None where a rigid support removes w).
    fn element_dofs(&self, element: usize) -> [Option<usize>; 4] {
        [0, 1, 2, 3].map(|k| self.dof_map[2 * element + k])
    }

    /// Upward static displacement at `probe` (m) per unit concentrated couple (N·m,
    /// counter-clockwise with x to the right and y up, i.e. turning the section towards
    /// +y′) at `at`, from the kept modes: Σ φᵢ(probe)φᵢ′(at)/ωᵢ². A couple does the
    /// virtual work C·y′(at), so its modal load is C·φᵢ′(at). Zero off the deck.
    pub fn modal_static_displacement_under_couple(&self, probe: f64, at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(at)) else {
            return 0.0;
        };
        let (np, na) = (shape_values(p.xi, p.h), shape_slopes(a.xi, a.h));
        (0..self.omegas.len())
            .map(|i| self.combine(p.element, &np, i) * self.combine(a.element, &na, i) / self.omega_squared[i])
            .sum()
    }

    /// The same from the full FE stiffness: the couple enters as its consistent nodal
    /// load N′(at) (no modal truncation). Zero off the deck.
    pub fn fe_static_displacement_under_couple(&self, probe: f64, at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(at)) else {
            return 0.0;
        };
        self.flexibility_form_with(p.element, &shape_values(p.xi, p.h), a, shape_slopes(a.xi, a.h))
    }

    /// wᵀ K⁻¹ N(load) for element weights `w` on `element` and a load location.
    fn flexibility_form(&self, element: usize, w: &[f64; 4], load: Location) -> f64 {
        self.flexibility_form_with(element, w, load, shape_values(load.xi, load.h))
    }

    /// wᵀ K⁻¹ l for a load vector `na` on the element of `load`.
    fn flexibility_form_with(&self, element: usize, w: &[f64; 4], load: Location, na: [f64; 4]) -> f64 {
        let (dp, da) = (self.element_dofs(element), self.element_dofs(load.element));
        let mut sum = 0.0;
        for (wp, dp) in w.iter().zip(dp) {
            let Some(dp) = dp else { continue };
            for (wa, da) in na.iter().zip(da) {
                let Some(da) = da else { continue };
                sum += wp * self.matrices.flexibility(dp, da) * wa;
            }
        }
        sum
    }

    /// Downward static deflection at `probe` per unit downward force at `load_at`
    /// from the full FE stiffness (no modal truncation).
    ///
    /// The unit load enters as its consistent nodal load vector (the Hermite shape
    /// functions at `load_at`); the deflection is interpolated at `probe`. Zero if
    /// either point is off the deck.
    pub fn fe_static_deflection(&self, probe: f64, load_at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(load_at)) else {
            return 0.0;
        };
        self.flexibility_form(p.element, &shape_values(p.xi, p.h), a)
    }

    /// Sagging static moment at `probe` per unit downward force at `load_at` from
    /// the full FE model.
    ///
    /// `M = EI·y''` from the interpolated FE solution (linear in each element); at an
    /// interior node the two sides are averaged. Zero if either point is off the deck.
    pub fn fe_static_moment(&self, probe: f64, load_at: f64) -> f64 {
        let (Some(p), Some(a)) = (self.locate(probe), self.locate(load_at)) else {
            return 0.0;
        };
        let mut moment = 0.0;
        self.moment_weights(p, probe, |element, weights, side| {
            // y = −K⁻¹N(load); M = EI·N''ᵀy.
            moment -= side * self.flexibility_form(element, &weights, a);
        });
        moment
    }
}
