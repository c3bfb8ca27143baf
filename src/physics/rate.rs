//! Strain-rate effect on the strength of concrete: the dynamic increase factors of fib Model Code
//! 2010 (section 5.1.11.1, eqs 5.1-104 to 5.1-107; the CEB-FIP 1990 form), for impacts.
//!
//! Compression, f_c,imp / f_cm = (r / r_c0)^0.014 up to 30 /s and 0.012 (r / r_c0)^(1/3) above,
//! r_c0 = 30e-6 /s; tension, f_ct,imp / f_ctm = (r / r_t0)^0.018 up to 10 /s and
//! 0.0062 (r / r_t0)^(1/3) above, r_t0 = 1e-6 /s. Both hold up to 300 /s; faster rates are
//! taken at 300 /s, slower than the reference rate at 1.

use crate::real::Real;

/// The rate beyond which the Model Code's relations are not given [1/s].
pub const MAX_RATE: f64 = 300.0;

/// The Model Code's form: with r = min(rate, 300) / `rate_0`, 1 for r <= 1, r^`exponent` up to
/// r = `switch`, `coefficient` r^(1/3) beyond.
#[inline(always)]
fn dynamic_increase<T: Real>(
    rate: T,
    rate_0: f64,
    switch: f64,
    exponent: f64,
    coefficient: f64,
) -> T {
    let r = rate.min(T::c(MAX_RATE)) / T::c(rate_0);
    if r <= T::one() {
        T::one()
    } else if r <= T::c(switch) {
        r.powf(T::c(exponent))
    } else {
        T::c(coefficient) * r.powf(T::c(1.0 / 3.0))
    }
}

/// Dynamic increase factor of the tensile strength at strain rate `rate` [1/s].
#[inline(always)]
pub fn dif_tension<T: Real>(rate: T) -> T {
    dynamic_increase(rate, 1e-6, 1e7, 0.018, 0.0062)
}

/// Dynamic increase factor of the compressive strength at strain rate `rate` [1/s].
#[inline(always)]
pub fn dif_compression<T: Real>(rate: T) -> T {
    dynamic_increase(rate, 30e-6, 1e6, 0.014, 0.012)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_code_values_by_hand() {
        // 1e-6 /s (quasi-static): 1; 1 /s: 1e6^0.018 = 1.2823; 10 /s: 1e7^0.018 = 1.3367, and
        // the branch above starts at 0.0062 * 1e7^(1/3) = 1.3358 (the Model Code's two branches
        // meet to 0.1 %); 100 /s: 0.0062 * 1e8^(1/3) = 2.8778.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-4 * b;
        assert_eq!(dif_tension(1e-7), 1.0);
        assert!(close(dif_tension(1.0), 1e6f64.powf(0.018)));
        assert!(close(dif_tension(10.0), 1e7f64.powf(0.018)));
        assert!((dif_tension(10.0001f64) / dif_tension(10.0) - 1.0).abs() < 2e-3);
        assert!(close(dif_tension(100.0), 0.0062 * 1e8f64.powf(1.0 / 3.0)));
        assert_eq!(dif_tension(1e4), dif_tension(300.0));
        // Compression: 30 /s: 1e6^0.014 = 1.2133; 0.012 * 1e6^(1/3) = 1.2 (1 % apart); 100 /s:
        // 0.012 (100 / 30e-6)^(1/3) = 1.7925.
        assert!(close(dif_compression(30.0), 1e6f64.powf(0.014)));
        assert!(close(
            dif_compression(100.0),
            0.012 * (100.0f64 / 30e-6).powf(1.0 / 3.0)
        ));
        assert_eq!(dif_compression(1e-6), 1.0);
    }
}
