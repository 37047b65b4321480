//! The forward DCT of the JPEG encoder: the floating-point AAN
//! (Arai–Agui–Nakajima) factorisation of the 8-point DCT, applied to eight
//! columns at once, transposed, and to eight rows at once, in plain arrays
//! that the compiler turns into SIMD operations. Its outputs are scaled by
//! [`AAN_SCALE`] per frequency, which the encoder folds into quantisation.

/// AAN scale factors: `cos(kπ/16)·√2` for k ≥ 1, 1 for k = 0.
pub(crate) const AAN_SCALE: [f32; 8] = [
    1.0,
    1.387_039_8,
    1.306_563,
    1.175_875_6,
    1.0,
    0.785_694_96,
    0.541_196_1,
    0.275_899_38,
];

/// One 1-D AAN DCT pass over eight vectors (`d[i]` = sample i of eight
/// independent signals), in place (outputs unscaled, see [`AAN_SCALE`]).
// `lane` runs over the eight signals of every vector in lockstep.
#[allow(clippy::needless_range_loop)]
#[inline(always)]
fn dct_pass(d: &mut [[f32; 8]; 8]) {
    for lane in 0..8 {
        let x = |i: usize| d[i][lane];
        let (t0, t7) = (x(0) + x(7), x(0) - x(7));
        let (t1, t6) = (x(1) + x(6), x(1) - x(6));
        let (t2, t5) = (x(2) + x(5), x(2) - x(5));
        let (t3, t4) = (x(3) + x(4), x(3) - x(4));
        // Even part.
        let (t10, t13) = (t0 + t3, t0 - t3);
        let (t11, t12) = (t1 + t2, t1 - t2);
        let z1 = (t12 + t13) * std::f32::consts::FRAC_1_SQRT_2;
        // Odd part.
        let (o10, o11, o12) = (t4 + t5, t5 + t6, t6 + t7);
        let z5 = (o10 - o12) * 0.382_683_43;
        let z2 = 0.541_196_1 * o10 + z5;
        let z4 = 1.306_563 * o12 + z5;
        let z3 = o11 * std::f32::consts::FRAC_1_SQRT_2;
        let (z11, z13) = (t7 + z3, t7 - z3);
        d[0][lane] = t10 + t11;
        d[4][lane] = t10 - t11;
        d[2][lane] = t13 + z1;
        d[6][lane] = t13 - z1;
        d[5][lane] = z13 + z2;
        d[3][lane] = z13 - z2;
        d[1][lane] = z11 + z4;
        d[7][lane] = z11 - z4;
    }
}

#[allow(clippy::needless_range_loop)]
fn transpose(d: &mut [[f32; 8]; 8]) {
    for i in 0..8 {
        for j in i + 1..8 {
            let t = d[i][j];
            d[i][j] = d[j][i];
            d[j][i] = t;
        }
    }
}

/// 2-D forward DCT of rows of samples; the result is transposed:
/// `d[u][v]` is the coefficient of horizontal frequency u, vertical v.
pub(crate) fn fdct(d: &mut [[f32; 8]; 8]) {
    dct_pass(d);
    transpose(d);
    dct_pass(d);
}
