//! Numbers as a reader expects them in running text and table cells: no signed zero.

/// `text` with every signed zero written as a plain zero: "-0.000", "−0.0 %" and "+0.000"
/// become "0.000", "0.0 %" and "0.000"; a zero in scientific notation ("0.0e0", "-0.00e0")
/// becomes "0". A sign stands for a number only at the start of the text or after a
/// character that is not a letter, digit, dot or sign, so "1e-0" keeps its exponent; and a
/// zero touching another sign is a string of signs, not a number ("−0+", the signs of a
/// trend at three levels, stays as it is).
pub fn tidy_numbers(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let is_sign = |c: char| matches!(c, '-' | '+' | '\u{2212}');
    while i < chars.len() {
        let c = chars[i];
        let starts_number =
            |k: usize| k == 0 || !(chars[k - 1].is_alphanumeric() || chars[k - 1] == '.' || is_sign(chars[k - 1]));
        let digits_from = if matches!(c, '-' | '+' | '\u{2212}') && starts_number(i) { i + 1 } else { i };
        if (digits_from > i || starts_number(i)) && chars.get(digits_from).is_some_and(|d| d.is_ascii_digit()) {
            // The number's mantissa: digits and at most one dot.
            let mut end = digits_from;
            let mut dot = false;
            while end < chars.len() && (chars[end].is_ascii_digit() || (chars[end] == '.' && !dot)) {
                dot |= chars[end] == '.';
                end += 1;
            }
            // An exponent "e[+-]digits".
            let mut exponent_end = end;
            if end < chars.len() && matches!(chars[end], 'e' | 'E') {
                let mut k = end + 1;
                if k < chars.len() && matches!(chars[k], '-' | '+') {
                    k += 1;
                }
                let first_digit = k;
                while k < chars.len() && chars[k].is_ascii_digit() {
                    k += 1;
                }
                if k > first_digit {
                    exponent_end = k;
                }
            }
            let followed_by_word =
                chars.get(exponent_end).is_some_and(|d| d.is_alphanumeric() || *d == '_' || is_sign(*d));
            let mantissa: String = chars[digits_from..end].iter().collect();
            let zero = mantissa.chars().all(|d| d == '0' || d == '.') && !mantissa.ends_with('.');
            if zero && !followed_by_word {
                if exponent_end > end {
                    out.push('0');
                } else {
                    out.push_str(&mantissa);
                }
            } else {
                out.extend(&chars[i..exponent_end]);
            }
            i = exponent_end;
            continue;
        }
        out.push(c);
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::tidy_numbers;

    /// Issue 27: the report printed "-0.000", "0.0e0 mm" and "-0.0 %".
    #[test]
    fn signed_and_scientific_zeros_read_as_zero() {
        assert_eq!(tidy_numbers("-0.000"), "0.000");
        assert_eq!(tidy_numbers("slope −0.000 [−0.002, +0.000]"), "slope 0.000 [−0.002, 0.000]");
        assert_eq!(tidy_numbers("-0.0 % and 0.0e0 mm and -0.00e+0"), "0.0 % and 0 mm and 0");
        assert_eq!(tidy_numbers("+0.012 −0.003 -0.0009 1.0e-3 1e-0"), "+0.012 −0.003 -0.0009 1.0e-3 1e-0");
        assert_eq!(tidy_numbers("x-0.0 v0 = 10 m/s, table2, 0.5"), "x-0.0 v0 = 10 m/s, table2, 0.5");
        assert_eq!(tidy_numbers("(−0.000–0.120)"), "(0.000–0.120)");
        assert_eq!(tidy_numbers("-0.000 ± 0.001"), "0.000 ± 0.001");
        // The signs of a trend at each level are not numbers (the report printed "0+" for "−0+").
        assert_eq!(tidy_numbers("at v0 = 5, 10, 15: −0+ (paper +++)"), "at v0 = 5, 10, 15: −0+ (paper +++)");
        assert_eq!(tidy_numbers("+−0 and 0−− and −0"), "+−0 and 0−− and 0");
    }
}
