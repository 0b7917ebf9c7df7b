//! `sin` for the random plant's terms: the same function as `f64::sin` to within one unit in
//! the last place, at about half its cost (the plant evaluates eleven sines per integrator
//! stage, a third of a verified case's instructions).
//!
//! The argument is reduced by `pi/2` in parts (Cody and Waite: `x - n p1 - n p1t`, `p1`
//! with 33 significant bits so that `n p1` is exact for `|n| < 2^20`, the tail kept as a
//! correction, and near a multiple of `pi/2` the next parts, as fdlibm's
//! `__ieee754_rem_pio2` does), and the sine or cosine of the remainder `|r| <= pi/4` is the minimax
//! polynomial of fdlibm's `__kernel_sin` / `__kernel_cos` (Sun Microsystems, 1993; the same
//! coefficients as musl's and FreeBSD's `libm`). Arguments beyond `|x| = 2^19 pi/2` (none
//! of the plant's: its phases, frequencies and horizon keep them below a few hundred) and
//! non-finite ones go to `f64::sin`.

// The constants as fdlibm prints them (21 significant digits; each is the f64 it names).
#![allow(clippy::excessive_precision)]

/// `pi/2` to 33 bits, its next 53 bits, and `2/pi`.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
const INV_PIO2: f64 = core::f64::consts::FRAC_2_PI;
/// The next parts of `pi/2` (33 bits each) and their tails.
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
const PIO2_3T: f64 = 8.478_427_660_368_899_569_97e-32;

/// `1.5 2^52`: `v + TO_INTEGER - TO_INTEGER` rounds `v` to an integer.
const TO_INTEGER: f64 = 6_755_399_441_055_744.0;

/// `|x|` up to which the two-part reduction is used.
const REDUCTION_LIMIT: f64 = 823_549.6;

/// `sin(x)`, within one ulp of `f64::sin` (see the module documentation).
#[inline]
pub fn sin(x: f64) -> f64 {
    let ax = x.abs();
    if ax <= core::f64::consts::FRAC_PI_4 {
        return if ax < 7.45e-9 { x } else { kernel_sin(x, 0.0) };
    }
    if !(ax < REDUCTION_LIMIT) {
        return x.sin();
    }
    // The nearest integer to x 2/pi (ties to even), by adding and removing 1.5 2^52: exact
    // for |x 2/pi| < 2^51, and a few instructions where `f64::round` is a library call.
    let n = (x * INV_PIO2 + TO_INTEGER) - TO_INTEGER;
    // Exact: n has at most 20 bits, PIO2_1 33.
    let mut r = x - n * PIO2_1;
    let mut w = n * PIO2_1T;
    let mut hi = r - w;
    // Where the remainder cancels (x near a multiple of pi/2), the next parts of pi/2, as
    // fdlibm's __ieee754_rem_pio2 takes them: good to 118 bits, then to 151.
    let exponent = |v: f64| ((v.to_bits() >> 52) & 0x7ff) as i32;
    let lost = exponent(x) - exponent(hi);
    if lost > 16 {
        let t = r;
        w = n * PIO2_2;
        r = t - w;
        w = n * PIO2_2T - ((t - r) - w);
        hi = r - w;
        if exponent(x) - exponent(hi) > 49 {
            let t = r;
            w = n * PIO2_3;
            r = t - w;
            w = n * PIO2_3T - ((t - r) - w);
            hi = r - w;
        }
    }
    let lo = (r - hi) - w;
    match (n as i64) & 3 {
        0 => kernel_sin(hi, lo),
        1 => kernel_cos(hi, lo),
        2 => -kernel_sin(hi, lo),
        _ => -kernel_cos(hi, lo),
    }
}

/// `sin(x + y)` for `|x| <= pi/4`, `|y|` below half an ulp of `x` (fdlibm's `__kernel_sin`).
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// `cos(x + y)` for `|x| <= pi/4` (fdlibm's `__kernel_cos`, as musl writes it).
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in units in the last place.
    fn ulps(a: f64, b: f64) -> u64 {
        let key = |v: f64| {
            let bits = v.to_bits() as i64;
            if bits < 0 {
                i64::MIN - bits
            } else {
                bits
            }
        };
        key(a).abs_diff(key(b))
    }

    #[test]
    fn within_one_ulp_of_std_over_the_plants_arguments_and_beyond() {
        // A deterministic sweep (a Weyl sequence) over |x| < 2000 and tiny arguments, the
        // multiples of pi/2 and their neighbours (where the reduction cancels), and the edges.
        let mut worst = 0;
        let mut check = |x: f64| {
            let d = ulps(sin(x), x.sin());
            assert!(
                d <= 1,
                "sin({x:e}) = {:e}, std {:e}: {d} ulps",
                sin(x),
                x.sin()
            );
            worst = worst.max(d);
        };
        let mut u = 0.5f64;
        for _ in 0..2_000_000 {
            u = (u + 0.618_033_988_749_894_8).fract();
            check((u - 0.5) * 4000.0);
            check((u - 0.5) * 4.0);
            check((u - 0.5) * 1e-6);
        }
        for k in -2000i32..=2000 {
            let m = f64::from(k) * core::f64::consts::FRAC_PI_2;
            for x in [m, m.next_up(), m.next_down(), m + 1e-9, m - 1e-9] {
                check(x);
            }
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            7.45e-9,
            core::f64::consts::FRAC_PI_4,
            8e5,
            9e5,
            1e10,
        ] {
            check(x);
            check(-x);
        }
        assert!(sin(f64::NAN).is_nan() && sin(f64::INFINITY).is_nan());
        assert_eq!(sin(-0.0).to_bits(), (-0.0f64).to_bits());
        assert!(worst <= 1);
    }
}
