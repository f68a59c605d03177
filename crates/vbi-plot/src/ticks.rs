//! Tick positions on the 1-2-5 rule and number formatting without floating-point noise.

/// Tick values for the range `[lo, hi]` with about `target` intervals, on the 1-2-5 rule, and the
/// step between them. Of the 1-2-5 steps near span/target, the one whose number of ticks inside
/// the range is closest to `target + 1` wins (on a tie, the larger step): the smallest step that is
/// at least span/target could leave as few as two ticks (−17…35 with a target of 5 gave 0 and 20).
/// Ticks are exact multiples of the step (k·step, so 0 is a tick when in range). A degenerate or
/// non-finite range gives no ticks and step 0.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (Vec::new(), 0.0);
    }
    let target = target.max(1);
    let wanted = target as i64 + 1;
    let base = nice_step(span / target as f64);
    // The candidates: the step at least span/target, and the 1-2-5 steps just below and above it.
    let mut best: Option<(i64, f64)> = None;
    for step in [smaller_step(smaller_step(base)), smaller_step(base), base, larger_step(base)] {
        let n = tick_range(lo, hi, step).map(|(a, b)| b - a + 1).unwrap_or(0);
        let better = match best {
            None => true,
            Some((m, s)) => {
                let (d, e) = ((n - wanted).abs(), (m - wanted).abs());
                d < e || (d == e && step > s)
            }
        };
        if better {
            best = Some((n, step));
        }
    }
    let step = best.map(|b| b.1).unwrap_or(base);
    let ticks = match tick_range(lo, hi, step) {
        Some((first, last)) => (first..=last).map(|k| k as f64 * step).collect(),
        None => Vec::new(),
    };
    (ticks, step)
}

/// The first and last multiple k of `step` with k·step in [lo, hi] (a tolerance of 1e-9 step).
fn tick_range(lo: f64, hi: f64, step: f64) -> Option<(i64, i64)> {
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    (first.is_finite() && last.is_finite() && first <= last && last - first < 1e6)
        .then_some((first as i64, last as i64))
}

/// The 1-2-5 step below `step` (itself a 1-2-5 step).
fn smaller_step(step: f64) -> f64 {
    let magnitude = 10f64.powf((step.log10() + 1e-9).floor());
    let factor = (step / magnitude).round();
    if factor >= 5.0 {
        2.0 * magnitude
    } else if factor >= 2.0 {
        magnitude
    } else {
        0.5 * magnitude
    }
}

/// The 1-2-5 step above `step` (itself a 1-2-5 step).
fn larger_step(step: f64) -> f64 {
    let magnitude = 10f64.powf((step.log10() + 1e-9).floor());
    let factor = (step / magnitude).round();
    if factor >= 5.0 {
        10.0 * magnitude
    } else if factor >= 2.0 {
        5.0 * magnitude
    } else {
        2.0 * magnitude
    }
}

/// The smallest of 1, 2, 5 × 10ᵏ that is at least `raw`.
pub(crate) fn nice_step(raw: f64) -> f64 {
    let magnitude = 10f64.powf(raw.log10().floor());
    let normalized = raw / magnitude;
    let factor = if normalized <= 1.0 + 1e-9 {
        1.0
    } else if normalized <= 2.0 + 1e-9 {
        2.0
    } else if normalized <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    factor * magnitude
}

/// Formats a tick value of an axis whose ticks are `step` apart and whose largest magnitude is
/// `magnitude`: as many decimals as the step needs, the same for every tick, a true minus sign,
/// and scientific notation only for very large or very small axes.
pub(crate) fn format_tick(value: f64, step: f64, magnitude: f64) -> String {
    if !(step.is_finite() && step > 0.0) {
        return minus(format_number(value, 4));
    }
    let value = if (value / step).abs() < 1e-9 { 0.0 } else { value };
    let step_exponent = (step.log10() + 1e-9).floor() as i32;
    let text = if !(1e-3..1e6).contains(&magnitude) {
        if value == 0.0 {
            "0".to_string()
        } else {
            // The same number of significant digits on every tick: those the largest needs.
            let exponent = (magnitude.log10() + 1e-9).floor() as i32;
            let decimals = (exponent - step_exponent).clamp(0, 6) as usize;
            format!("{value:.decimals$e}")
        }
    } else {
        let decimals = (-step_exponent).max(0) as usize;
        format!("{value:.decimals$}")
    };
    minus(text)
}

/// Replaces a leading ASCII hyphen with a true minus sign and removes a negative zero.
fn minus(text: String) -> String {
    if let Some(rest) = text.strip_prefix('-') {
        if rest.chars().all(|c| c == '0' || c == '.') { rest.to_string() } else { format!("\u{2212}{rest}") }
    } else {
        text
    }
}

/// A number for a table: `significant` significant digits, plain notation between 10⁻³ and 10⁶,
/// scientific outside; "—" for a value that is not finite.
pub fn format_number(x: f64, significant: usize) -> String {
    let significant = significant.max(1);
    if !x.is_finite() {
        return "\u{2014}".to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let exponent = x.abs().log10().floor() as i32;
    if (-3..6).contains(&exponent) {
        let decimals = (significant as i32 - 1 - exponent).max(0) as usize;
        let text = format!("{x:.decimals$}");
        // Rounding can carry into a new digit (9.996 → "10.00"); that is still correct text.
        if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { "0".to_string() } else { text }
    } else {
        let decimals = significant - 1;
        format!("{x:.decimals$e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_exact_multiples_and_print_cleanly() {
        let (ticks, step) = nice_ticks(0.0, 1.0, 10);
        assert_eq!(step, 0.1);
        let labels: Vec<String> = ticks.iter().map(|v| format_tick(*v, step, 1.0)).collect();
        assert_eq!(labels, ["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"]);
    }

    #[test]
    fn negative_ticks_use_minus_sign_and_no_negative_zero() {
        let (ticks, step) = nice_ticks(-2.2, 1.1, 8);
        assert_eq!(step, 0.5);
        let labels: Vec<String> = ticks.iter().map(|v| format_tick(*v, step, 2.2)).collect();
        assert_eq!(labels, ["\u{2212}2.0", "\u{2212}1.5", "\u{2212}1.0", "\u{2212}0.5", "0.0", "0.5", "1.0"]);
    }

    #[test]
    fn tiny_and_huge_axes_switch_to_scientific() {
        assert_eq!(format_tick(2e-5, 1e-5, 5e-5), "2e-5");
        assert_eq!(format_tick(1.5e7, 5e6, 2e7), "1.5e7");
        // Same significant digits on one axis: 5e6 next to 1.0e7 reads as 5.0e6.
        assert_eq!(format_tick(5e6, 5e6, 1e7), "5.0e6");
        assert_eq!(format_tick(1e7, 5e6, 1e7), "1.0e7");
    }

    /// Issue 15: Fig. 2(a, b) labelled only 0 and 20 on a y axis of −17…35 mm.
    #[test]
    fn issue_15_a_y_axis_of_minus_17_to_35_gets_five_to_eight_labels() {
        let (ticks, step) = nice_ticks(-17.0, 35.0, 6);
        assert_eq!(step, 10.0);
        assert_eq!(ticks, [-10.0, 0.0, 10.0, 20.0, 30.0]);
    }

    /// Over ranges of every size and offset, a target of 6 intervals gives 3 to 10 ticks, and
    /// 5 to 8 in nearly every case (consecutive 1-2-5 steps are up to 2.5× apart, so a range can
    /// fall between 3 and 10 ticks with nothing in between).
    #[test]
    fn tick_counts_stay_near_the_target() {
        let mut within = 0;
        let mut total = 0;
        for e in -4..=6 {
            for m in 1..=99 {
                for offset in [0.0, 0.13, 0.5, 0.77] {
                    let span = m as f64 / 10.0 * 10f64.powi(e);
                    let lo = -offset * span;
                    let (ticks, step) = nice_ticks(lo, lo + span, 6);
                    assert!(
                        (3..=10).contains(&ticks.len()),
                        "{} ticks (step {step}) on [{lo}, {}]",
                        ticks.len(),
                        lo + span
                    );
                    within += usize::from((5..=8).contains(&ticks.len()));
                    total += 1;
                }
            }
        }
        assert!(within as f64 >= 0.85 * total as f64, "{within} of {total} axes have 5–8 ticks");
    }

    #[test]
    fn degenerate_range_has_no_ticks() {
        assert!(nice_ticks(1.0, 1.0, 5).0.is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).0.is_empty());
    }

    #[test]
    fn table_numbers() {
        assert_eq!(format_number(0.123456, 3), "0.123");
        assert_eq!(format_number(38.9834, 4), "38.98");
        assert_eq!(format_number(1.5e-5, 3), "1.50e-5");
        assert_eq!(format_number(f64::NAN, 3), "\u{2014}");
        assert_eq!(format_number(-0.0, 3), "0");
    }
}
