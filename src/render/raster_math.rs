//! Rounding and clamping helpers of the rasterizer and span shaders, written
//! to compile to a few instructions on baseline x86-64 (no SSE4.1 rounding,
//! no libm calls, no panicking casts), and the random numbers of the render
//! property tests. They do no rasterizing themselves.

/// `x.ceil()` without a libm call (the crate builds for baseline x86-64,
/// which has no SSE4.1 rounding instruction); exact for |x| < 2²³.
#[inline(always)]
pub(crate) fn ceil_fast(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t < x {
        t + 1.0
    } else {
        t
    }
}

/// `x.floor()` without a libm call; exact for |x| < 2²³.
#[inline(always)]
pub(crate) fn floor_fast(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// `v` rounded to the nearest integer, for |v| < 2³¹, without the checks of a
/// saturating `as` cast (adding 1.5·2⁵² leaves the integer in the low bits
/// of the double). Non-finite input gives an unspecified value, never UB.
#[inline(always)]
pub(crate) fn round_i32(v: f32) -> i32 {
    (v as f64 + 6_755_399_441_055_744.0).to_bits() as i32
}

/// A value clamped to `[lo, hi]` (for `lo ≤ hi`), NaN to `lo`; written as
/// two selects that compile to `maxss` and `minss`.
#[inline(always)]
pub(crate) fn clamp_or_lo(v: f32, lo: f32, hi: f32) -> f32 {
    let v = if v > lo { v } else { lo };
    if v < hi {
        v
    } else {
        hi
    }
}

/// Uniform `f32`s in `[lo, hi]` from a xorshift32 generator seeded with
/// `seed` (non-zero): the render property tests' reproducible randomness.
#[cfg(test)]
pub(crate) fn test_uniform(mut seed: u32) -> impl FnMut(f32, f32) -> f32 {
    move |lo, hi| {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        lo + (hi - lo) * (seed as f32 / u32::MAX as f32)
    }
}
