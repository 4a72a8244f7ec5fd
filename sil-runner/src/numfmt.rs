//! Number formatting of the runner's outputs, in one place.
//!
//! * [`exact`] — CSV cells and values quoted back in error messages: the shortest text that
//!   reads back to the same number (Rust's round-trip formatting), in exponent form outside
//!   [1e-5, 1e16), so 1e308 is `1e308` and not a 309-digit integer.
//! * [`time_s`] — simulated times in `reason` texts and messages: rounded to the nanosecond
//!   (time is `k × period_ns`, so nothing finer is real), trailing zeros dropped: `264.9`, not
//!   `264.90000000000003`.
//! * [`approx`] — measured figures in `reason` texts and console lines: six significant
//!   digits, exponent form outside [1e-3, 1e9).

use std::fmt::{Display, LowerExp};

/// Below this magnitude (and above zero) [`exact`] switches to exponent form.
const EXACT_MIN_PLAIN: f64 = 1e-5;
/// From this magnitude on [`exact`] switches to exponent form (integers up to here are exact in
/// f64 and still read as integers).
const EXACT_MAX_PLAIN: f64 = 1e16;

/// Shortest round-trip text of `x` (f64 or f32): plain in [1e-5, 1e16), exponent form outside;
/// `NaN`, `inf` and `-inf` as Rust writes them.
pub fn exact<T: Display + LowerExp + Into<f64> + Copy>(x: T) -> String {
    let v: f64 = x.into();
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (EXACT_MIN_PLAIN..EXACT_MAX_PLAIN).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A simulated time (s) for reading: rounded to 1 ns, trailing zeros dropped (`264.9`, `20`,
/// `0.05`); non-finite or out-of-range values as [`exact`] writes them.
pub fn time_s(t: f64) -> String {
    if !t.is_finite() || t.abs() >= EXACT_MAX_PLAIN {
        return exact(t);
    }
    trim(format!("{t:.9}"))
}

/// A measured figure for reading: 6 significant digits, trailing zeros dropped; exponent form
/// outside [1e-3, 1e9) (`-12.1534`, `1.2e-7`, `5.03096e133`).
pub fn approx(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return exact(x);
    }
    if (1e-3..1e9).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{x:.decimals$}"))
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m.to_string())),
            None => s,
        }
    }
}

/// Drop trailing zeros after a decimal point (and the point itself when nothing is left).
fn trim(mut s: String) -> String {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_round_trips_and_never_prints_hundreds_of_digits() {
        for x in [
            1e308,
            -1e308,
            f64::MIN_POSITIVE,
            1.6275289627465166e-16,
            0.1,
            12.19,
            -1.254,
            264.90000000000003,
            1e15,
            1e16,
            123456789.0,
            5e-324,
        ] {
            let s = exact(x);
            assert!(s.len() <= 24, "{x}: {s}");
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(exact(1e308), "1e308");
        assert_eq!(exact(0.05), "0.05");
        assert_eq!(exact(600.0), "600");
        assert_eq!(exact(1.6275289627465166e-16), "1.6275289627465166e-16");
        let f = 0.1f32;
        assert_eq!(exact(f), "0.1");
        assert_eq!(exact(3.0e-7f32).parse::<f32>().unwrap(), 3.0e-7f32);
        assert_eq!(exact(f64::NAN), "NaN");
        assert_eq!(exact(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn times_are_rounded_to_the_nanosecond_for_reading() {
        assert_eq!(time_s(264.90000000000003), "264.9");
        assert_eq!(time_s(5298.0 * 0.05), "264.9");
        assert_eq!(time_s(20.0), "20");
        assert_eq!(time_s(0.05), "0.05");
        assert_eq!(time_s(0.0), "0");
        assert_eq!(time_s(1e308), "1e308");
        assert_eq!(time_s(-0.0), "0");
    }

    #[test]
    fn figures_keep_six_significant_digits() {
        assert_eq!(approx(-12.153_412_345), "-12.1534");
        assert_eq!(approx(12.19), "12.19");
        assert_eq!(approx(0.0301), "0.0301");
        assert_eq!(approx(1.2e-7), "1.2e-7");
        assert_eq!(approx(-5.030_961_558_9e133), "-5.03096e133");
        assert_eq!(approx(99_999.95), "99999.9");
        assert_eq!(approx(0.0), "0");
    }
}
