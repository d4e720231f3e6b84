//! A fast `sin_cos` for the solvers' forward kinematics, which is the hot loop of an iteration.
//! Cody-Waite reduction by pi/2 and the minimax kernels of FreeBSD's and musl's `__sin`/`__cos`
//! (error below 2 ulp on the reduced range); exact reduction for |x| < 2^19 * pi/2, beyond
//! which it calls the standard library.

// The coefficients are kept digit for digit as published.
#![allow(clippy::excessive_precision)]

use std::f64::consts::FRAC_2_PI;

use glam::DVec2;

/// First 33 bits of pi/2 (exact products with integers below 2^20).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
/// pi/2 - PIO2_1.
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
/// Largest argument reduced here.
const FAST_LIMIT: f64 = 8.0e5;

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// `(sin x, cos x)`.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !fast(x) {
        return x.sin_cos();
    }
    kernel(x)
}

/// Each `(angle, 0)` into `(cos angle, sin angle)`: with [`kernel`] in a loop without
/// branches (which the compiler vectorises) when it takes every angle, else one by one.
#[inline]
pub(crate) fn directions(dirs: &mut [DVec2]) {
    if dirs.iter().all(|d| fast(d.x)) {
        for d in dirs.iter_mut() {
            let (s, c) = kernel(d.x);
            *d = DVec2::new(c, s);
        }
    } else {
        for d in dirs.iter_mut() {
            let (s, c) = sin_cos(d.x);
            *d = DVec2::new(c, s);
        }
    }
}

/// Whether [`kernel`] takes `x` (not NaN, below the reduction's limit).
#[inline(always)]
pub(crate) fn fast(x: f64) -> bool {
    x.abs() < FAST_LIMIT
}

/// The reduction and the kernels, for `|x| < FAST_LIMIT`.
#[inline(always)]
pub(crate) fn kernel(x: f64) -> (f64, f64) {
    // Round to nearest by the 1.5 * 2^52 trick (no libm call on plain x86-64); the low bits of
    // the shifted value are k, whose last two bits pick the quadrant.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let shifted = x * FRAC_2_PI + SHIFT;
    let q = shifted.to_bits();
    let k = shifted - SHIFT;
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    // Quadrant 0: (s, c); 1: (c, -s); 2: (-s, -c); 3: (-c, s). Branch-free selects.
    let swap = q & 1 != 0;
    let (a, b) = if swap { (c, s) } else { (s, c) };
    let sin_sign = (q & 2) << 62;
    let cos_sign = (q.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(a.to_bits() ^ sin_sign),
        f64::from_bits(b.to_bits() ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_to_a_few_ulp() {
        let mut worst = 0.0f64;
        let mut x = -2000.0;
        while x < 2000.0 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x += 0.000_731;
        }
        assert!(worst < 4e-16, "worst {worst:e}");
        for x in [0.0, -0.0, 1e-300, 7e5, -7.9e5, 1e6, 1e300] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!((s - s0).abs() < 1e-12 && (c - c0).abs() < 1e-12, "{x}");
        }
    }
}
