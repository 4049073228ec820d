//! Float formatting as Python prints it (`repr`, `'.{p}g'`), where Rust's
//! `Display` differs: the case files are compared byte for byte with the ones
//! the peers' decks were run on. Fixed-point (`'.{p}f'`) needs nothing here:
//! Rust's `{:.p}` is already exact and rounds ties to even, as Python does.

/// Python's `format(v, f".{precision}g")`: `precision` significant digits
/// (0 counts as 1), fixed notation for decimal exponents -4 ..= precision - 1,
/// otherwise `d.ddde±XX`; trailing zeros and a trailing point removed.
pub fn general(v: f64, precision: usize) -> String {
    if let Some(s) = non_finite(v) {
        return s;
    }
    let p = precision.max(1);
    // the exponent after rounding to p digits decides the notation
    let sci = format!("{:.*e}", p - 1, v);
    let (mantissa, exponent) = split_exponent(&sci);
    if (-4..p as i32).contains(&exponent) {
        let decimals = (p as i32 - 1 - exponent) as usize;
        strip_zeros(&format!("{v:.decimals$}")).to_string()
    } else {
        format!("{}{}", strip_zeros(mantissa), python_exponent(exponent))
    }
}

/// Python's `repr(v)` (and `str(v)`): the shortest digits that read back to
/// `v`, fixed for decimal exponents -4 ..= 15 (with `.0` on whole numbers),
/// otherwise `d.ddde±XX`.
pub fn repr(v: f64) -> String {
    if let Some(s) = non_finite(v) {
        return s;
    }
    let sci = format!("{v:e}");
    let (mantissa, exponent) = split_exponent(&sci);
    if (-4..16).contains(&exponent) {
        let fixed = format!("{v}");
        if fixed.contains('.') {
            fixed
        } else {
            fixed + ".0"
        }
    } else {
        format!("{mantissa}{}", python_exponent(exponent))
    }
}

fn non_finite(v: f64) -> Option<String> {
    if v.is_nan() {
        Some("nan".into())
    } else if v.is_infinite() {
        Some(if v > 0.0 { "inf" } else { "-inf" }.into())
    } else {
        None
    }
}

/// `"1.5e-7"` → (`"1.5"`, -7).
fn split_exponent(sci: &str) -> (&str, i32) {
    let (m, e) = sci.split_once('e').expect("Rust's {:e} has an exponent");
    (m, e.parse().expect("Rust's {:e} exponent is an integer"))
}

/// Python writes at least two exponent digits and always a sign.
fn python_exponent(exponent: i32) -> String {
    let sign = if exponent < 0 { '-' } else { '+' };
    format!("e{sign}{:02}", exponent.unsigned_abs())
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn general_matches_python() {
        // (value, format(value, '.6g')) as CPython 3 prints them
        let cases = [
            (0.0, "0"),
            (1e6, "1e+06"),
            (2.6e6, "2.6e+06"),
            (0.3, "0.3"),
            (2050.0, "2050"),
            (294117.64705882355, "294118"),
            (3.0737341226539063e-05, "3.07373e-05"),
            (0.000307373, "0.000307373"),
            (1234567.0, "1.23457e+06"),
            (999999.5, "1e+06"),
            (9999995.0, "1e+07"),
            (0.0001, "0.0001"),
            (1e-05, "1e-05"),
            (123456.5, "123456"),
            (-0.5, "-0.5"),
            (1e16, "1e+16"),
            (1.5e-300, "1.5e-300"),
            (f64::INFINITY, "inf"),
            (100000.0, "100000"),
            (0.000999999999, "0.001"),
        ];
        for (v, want) in cases {
            assert_eq!(general(v, 6), want, "{v:e}");
        }
    }

    #[test]
    fn repr_matches_python() {
        let cases = [
            (0.021, "0.021"),
            (2.0e-4, "0.0002"),
            (1e-5, "1e-05"),
            (2050.0, "2050.0"),
            (1e16, "1e+16"),
            (1e15, "1000000000000000.0"),
            (0.1 + 0.2, "0.30000000000000004"),
        ];
        for (v, want) in cases {
            assert_eq!(repr(v), want, "{v:e}");
        }
    }
}
