//! Numbers with a fixed count of decimals, as `format!("{:.N}")` writes them, without its
//! exact big-number path: most of a robot program's and an OBJ's bytes are such numbers.
//!
//! The fast path scales by 10^N in floating point and rounds; it gives the same text as the
//! standard library whenever the scaled value is not within a hundredth of a half (then, and
//! for numbers too large for the fast path, the standard library writes it). This module does
//! not choose precisions: its callers do.

use std::fmt::Write;

/// Powers of ten the fast path scales by.
const POW10: [f64; 10] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
const POW10_INT: [u64; 10] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000, 1_000_000_000];

/// Largest scaled magnitude of the fast path: its floating-point error stays far below the
/// hundredth of a unit that decides whether a value is near a half.
const FAST_LIMIT: f64 = (1u64 << 43) as f64;

/// Appends `x` with `digits` decimals (at most 9), exactly as `write!(out, "{:.digits$}", x)`.
pub(crate) fn push_fixed(out: &mut String, x: f64, digits: usize) {
    debug_assert!(digits < POW10.len());
    let scaled = x * POW10[digits];
    let frac = (scaled - scaled.trunc()).abs();
    if scaled.is_nan() || scaled.abs() >= FAST_LIMIT || (frac - 0.5).abs() < 0.01 {
        let _ = write!(out, "{x:.digits$}");
        return;
    }
    let units = scaled.abs().round() as u64;
    if x.is_sign_negative() {
        out.push('-');
    }
    let (whole, part) = (units / POW10_INT[digits], units % POW10_INT[digits]);
    let _ = write!(out, "{whole}");
    if digits > 0 {
        out.push('.');
        let mut buf = [b'0'; 9];
        let mut rest = part;
        for k in (0..digits).rev() {
            buf[k] = b'0' + (rest % 10) as u8;
            rest /= 10;
        }
        out.push_str(std::str::from_utf8(&buf[..digits]).expect("ASCII digits"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fast(x: f64, digits: usize) -> String {
        let mut s = String::new();
        push_fixed(&mut s, x, digits);
        s
    }

    #[test]
    fn writes_what_the_standard_library_writes() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..200_000 {
            let bits = next();
            let magnitude = 10f64.powi((bits % 13) as i32 - 6);
            let x = ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * magnitude;
            for digits in [0, 1, 4, 5, 6, 7, 8] {
                assert_eq!(fast(x, digits), format!("{x:.digits$}"), "{x:e} with {digits} decimals");
            }
        }
        for x in [0.0, -0.0, 0.5, -0.5, 1.5, 2.5, 0.125, 1e300, -1e300, f64::MAX, 1e-300, 0.1 + 0.2, 123456.78905] {
            for digits in [0, 1, 2, 4, 7, 8] {
                assert_eq!(fast(x, digits), format!("{x:.digits$}"), "{x:e} with {digits} decimals");
            }
        }
        assert_eq!(fast(f64::NAN, 3), "NaN");
        assert_eq!(fast(f64::INFINITY, 3), "inf");
    }
}
