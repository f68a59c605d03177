//! Design codes' dynamic allowances, to read beside a computed impact factor.
//!
//! Each code defines its allowance differently (a fixed increment on the design truck,
//! a function of the first frequency, a function of the axles on the span), for its own
//! design vehicle and load model; none is the I = R_dm/R_sm − 1 of a given vehicle on a
//! given road. They are reported for orientation only (docs/design-codes.md).

/// AASHTO LRFD Bridge Design Specifications, Art. 3.6.2.1, Table 3.6.2.1-1: the dynamic
/// load allowance IM on the design truck or tandem (not the design lane load) for all
/// components other than deck joints, all limit states except fatigue and fracture.
pub const AASHTO_LRFD_IM: f64 = 0.33;

/// AASHTO LRFD Art. 3.6.2.1, Table 3.6.2.1-1: IM for the fatigue and fracture limit
/// state.
pub const AASHTO_LRFD_IM_FATIGUE: f64 = 0.15;

/// China JTG D60-2015 (General Specifications for Design of Highway Bridges and
/// Culverts), clause 4.3.2: the impact coefficient μ from the structure's fundamental
/// frequency `f`, Hz: 0.05 for f < 1.5 Hz; 0.1767·ln f − 0.0157 for 1.5 ≤ f ≤ 14 Hz;
/// 0.45 for f > 14 Hz. NaN for a frequency that is not finite or not positive.
pub fn jtg_d60_2015(f: f64) -> f64 {
    if !(f.is_finite() && f > 0.0) {
        f64::NAN
    } else if f < 1.5 {
        0.05
    } else if f <= 14.0 {
        0.1767 * f.ln() - 0.0157
    } else {
        0.45
    }
}

/// Canadian Highway Bridge Design Code, CSA S6 (S6-14 and S6-19), clause 3.8.4.5.3: the
/// dynamic load allowance of the CL-W truck for components other than deck joints
/// (0.50 for deck joints is not used here), by the number of the truck's axles that load
/// the component: 0.40 for one axle, 0.30 for two axles, 0.25 for three or more axles.
/// `axles` = 0 gives NaN.
pub fn chbdc_dla(axles: usize) -> f64 {
    match axles {
        0 => f64::NAN,
        1 => 0.40,
        2 => 0.30,
        _ => 0.25,
    }
}

/// The three codes' allowances for a bridge with first frequency `f1` (Hz) crossed by
/// a vehicle with `axles` axles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CodeImpactFactors {
    /// AASHTO LRFD IM, all limit states except fatigue ([`AASHTO_LRFD_IM`]).
    pub aashto_lrfd: f64,
    /// AASHTO LRFD IM, fatigue and fracture ([`AASHTO_LRFD_IM_FATIGUE`]).
    pub aashto_lrfd_fatigue: f64,
    /// JTG D60-2015 μ ([`jtg_d60_2015`]).
    pub jtg_d60_2015: f64,
    /// CSA S6 dynamic load allowance ([`chbdc_dla`]).
    pub chbdc: f64,
}

impl CodeImpactFactors {
    /// The allowances for first frequency `f1`, Hz, and `axles` axles.
    pub fn new(f1: f64, axles: usize) -> Self {
        Self {
            aashto_lrfd: AASHTO_LRFD_IM,
            aashto_lrfd_fatigue: AASHTO_LRFD_IM_FATIGUE,
            jtg_d60_2015: jtg_d60_2015(f1),
            chbdc: chbdc_dla(axles),
        }
    }
}

/// The reminder every report of [`CodeImpactFactors`] carries.
pub const CODE_NOTE: &str = "design codes define their allowances differently (AASHTO LRFD Art. 3.6.2.1: a fixed IM on the design truck only; JTG D60-2015 cl. 4.3.2: from the first frequency; CSA S6 cl. 3.8.4.5.3: from the axles on the span, CL-W truck); they are not the computed I of this vehicle on this road";

#[cfg(test)]
mod tests {
    use super::*;

    /// JTG D60-2015 clause 4.3.2: the three branches, and continuity of the formula's
    /// ends with the constants to the code's 4 significant figures (0.1767·ln 1.5 −
    /// 0.0157 = 0.0559, ln 14 gives 0.4506).
    #[test]
    fn jtg_d60_2015_clause_4_3_2() {
        assert_eq!(jtg_d60_2015(1.0), 0.05);
        assert_eq!(jtg_d60_2015(20.0), 0.45);
        assert!((jtg_d60_2015(1.5) - 0.0559).abs() < 1e-4);
        assert!((jtg_d60_2015(14.0) - 0.4506).abs() < 1e-4);
        // Example 1's first mode, 8.712 rad/s = 1.3866 Hz: below 1.5 Hz.
        assert_eq!(jtg_d60_2015(8.712 / (2.0 * std::f64::consts::PI)), 0.05);
        // 5 Hz: 0.1767·ln 5 − 0.0157 = 0.2687.
        assert!((jtg_d60_2015(5.0) - 0.2687).abs() < 1e-4);
        assert!(jtg_d60_2015(0.0).is_nan() && jtg_d60_2015(f64::NAN).is_nan());
    }

    /// AASHTO LRFD Table 3.6.2.1-1: 33 % (all other components, all limit states but
    /// fatigue), 15 % (fatigue and fracture).
    #[test]
    fn aashto_lrfd_table_3_6_2_1_1() {
        let c = CodeImpactFactors::new(2.0, 2);
        assert_eq!((c.aashto_lrfd, c.aashto_lrfd_fatigue), (0.33, 0.15));
    }

    /// CSA S6 clause 3.8.4.5.3 (b)–(d): 0.40 one axle, 0.30 two, 0.25 three or more.
    #[test]
    fn chbdc_clause_3_8_4_5_3() {
        assert_eq!(chbdc_dla(1), 0.40);
        assert_eq!(chbdc_dla(2), 0.30);
        assert_eq!(chbdc_dla(3), 0.25);
        assert_eq!(chbdc_dla(5), 0.25);
        assert!(chbdc_dla(0).is_nan());
    }
}
