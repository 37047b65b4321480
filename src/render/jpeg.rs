//! A baseline JPEG encoder for rendered frames (ITU-T T.81, JFIF): YCbCr
//! 4:2:0, the Annex K quantisation tables scaled by quality as the IJG
//! library does, the Annex K typical Huffman tables, and the floating-point
//! AAN (Arai–Agui–Nakajima) forward DCT with its scale factors folded into
//! quantisation.
//!
//! Made for faces on a plain background: a 16×16 macroblock (MCU) whose
//! pixels are all one colour is coded from that colour alone, and so is any
//! single-coloured 8×8 luminance block, with no colour conversion and no DCT
//! (a constant block's only non-zero coefficient is its DC, 8 × the sample
//! value minus 128). The DCT works on eight columns or rows at once in plain
//! arrays, which the compiler turns into SIMD operations.
//!
//! It does not write progressive, arithmetic-coded, restart-marked or
//! optimised-Huffman JPEGs, and reads nothing.

use super::jpeg_bits::{category, BitWriter};
use super::jpeg_dct::{fdct, AAN_SCALE};
use super::jpeg_tables::{
    huffman_codes, quant_tables, HuffSpec, CHROMA_AC, CHROMA_DC, LUMA_AC, LUMA_DC, ZIGZAG,
};

/// Per zig-zag position, the index into the DCT output (transposed, see
/// [`fdct`]). A constant, not a field of [`Tables`]: that alone took 8 % off
/// the instructions of a frame's encoding (callgrind).
const SOURCE: [u8; 64] = {
    let mut source = [0u8; 64];
    let mut k = 0;
    while k < 64 {
        let n = ZIGZAG[k] as usize;
        source[k] = ((n % 8) * 8 + n / 8) as u8;
        k += 1;
    }
    source
};

/// Tables derived from one quality setting.
struct Tables {
    quality: u8,
    quant: [[u8; 64]; 2],
    /// Per component class, per index of the DCT output (transposed, see
    /// [`fdct`]): the factor turning it into a quantised coefficient.
    scale: [[f32; 64]; 2],
    dc: [[(u16, u8); 256]; 2],
    ac: [[(u16, u8); 256]; 2],
    /// Whether a quantiser of 1 can let a coefficient pass the baseline
    /// limits (|DCT output| < 8·2¹⁰ / 8 ≈ 1024 · quantiser⁻¹; from 2 on it
    /// cannot).
    clamp: bool,
}

impl Tables {
    fn new(quality: u8) -> Tables {
        let quant = quant_tables(quality);
        let mut scale = [[0.0f32; 64]; 2];
        for &n in &ZIGZAG {
            let (v, u) = (n as usize / 8, n as usize % 8);
            for c in 0..2 {
                let q = quant[c][n as usize] as f32;
                scale[c][u * 8 + v] = 1.0 / (q * AAN_SCALE[u] * AAN_SCALE[v] * 8.0);
            }
        }
        Tables {
            clamp: quant.iter().flatten().any(|&q| q < 2),
            quality,
            quant,
            scale,
            dc: [huffman_codes(&LUMA_DC), huffman_codes(&CHROMA_DC)],
            ac: [huffman_codes(&LUMA_AC), huffman_codes(&CHROMA_AC)],
        }
    }
}

/// Encodes RGBA8 frames as JPEG, keeping its tables between calls.
#[derive(Default)]
pub struct JpegEncoder {
    tables: Option<Box<Tables>>,
}

impl std::fmt::Debug for JpegEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JpegEncoder").finish_non_exhaustive()
    }
}

/// Rounds to the nearest integer (halves to even) for |v| < 2²²: adding
/// 1.5·2²³ leaves the integer in the low mantissa bits.
#[inline(always)]
fn round(v: f32) -> i32 {
    (v + 12_582_912.0).to_bits() as i32 - 0x4b40_0000
}

/// Codes one block: the DC difference from `pred`, then run/size symbols
/// for the non-zero AC coefficients and an end-of-block.
#[inline(always)]
fn encode_block(bw: &mut BitWriter<'_>, zz: &[i32; 64], pred: &mut i32, t: &Tables, c: usize) {
    let (s, bits) = category(zz[0] - *pred);
    *pred = zz[0];
    let (code, len) = t.dc[c][s as usize];
    bw.put((code as u32) << s | bits, len as u32 + s);
    // Bit k set for each non-zero AC coefficient k: the 64 flags as 0/1
    // bytes in one straight loop (it vectorises), then eight at a time
    // gathered into a byte by one multiplication.
    let mut flags = [0u8; 64];
    for (f, &v) in flags.iter_mut().zip(zz) {
        *f = (v != 0) as u8;
    }
    let mut nonzero = 0u64;
    for (i, chunk) in flags.chunks_exact(8).enumerate() {
        let eight = u64::from_le_bytes(chunk.try_into().expect("8 flags"));
        nonzero |= (eight.wrapping_mul(0x0102_0408_1020_4080) >> 56) << (8 * i);
    }
    nonzero &= !1;
    let mut next = 1u32;
    while nonzero != 0 {
        let k = nonzero.trailing_zeros();
        nonzero &= nonzero - 1;
        let mut run = k - next;
        while run >= 16 {
            let (code, len) = t.ac[c][0xf0];
            bw.put(code as u32, len as u32);
            run -= 16;
        }
        let (s, bits) = category(zz[k as usize]);
        let (code, len) = t.ac[c][(run << 4 | s) as usize];
        bw.put((code as u32) << s | bits, len as u32 + s);
        next = k + 1;
    }
    if next < 64 {
        let (code, len) = t.ac[c][0x00];
        bw.put(code as u32, len as u32);
    }
}

/// A block with only a DC coefficient: the quantised DC of a constant
/// block of level-shifted `sample`.
#[inline(always)]
fn encode_constant(bw: &mut BitWriter<'_>, sample: f32, pred: &mut i32, t: &Tables, c: usize) {
    // The DCT's DC output of a constant block is 64 × the sample.
    let dc = round(64.0 * sample * t.scale[c][0]).clamp(-1023, 1023);
    let (s, bits) = category(dc - *pred);
    *pred = dc;
    let (code, len) = t.dc[c][s as usize];
    bw.put((code as u32) << s | bits, len as u32 + s);
    let (eob, eob_len) = t.ac[c][0x00];
    bw.put(eob as u32, eob_len as u32);
}

/// DCT, quantisation and coding of one block of level-shifted samples.
fn encode_samples(
    bw: &mut BitWriter<'_>,
    d: &mut [[f32; 8]; 8],
    pred: &mut i32,
    t: &Tables,
    c: usize,
) {
    fdct(d);
    let mut q = [0i32; 64];
    let scaled = q.iter_mut().zip(d.as_flattened()).zip(&t.scale[c]);
    if t.clamp {
        for ((q, &v), &s) in scaled {
            // Baseline limits: AC magnitudes below 2¹⁰, DC within ±2¹⁰.
            *q = round(v * s).clamp(-1023, 1023);
        }
    } else {
        for ((q, &v), &s) in scaled {
            *q = round(v * s);
        }
    }
    let mut zz = [0i32; 64];
    for (z, &i) in zz.iter_mut().zip(&SOURCE) {
        *z = q[i as usize];
    }
    encode_block(bw, &zz, pred, t, c);
}

/// JFIF Cb and Cr (level-shifted) of the sum of `n` RGB pixels.
#[inline(always)]
fn chroma(r: f32, g: f32, b: f32, n: f32) -> (f32, f32) {
    let k = 1.0 / n;
    (
        (-0.168_736 * r - 0.331_264 * g + 0.5 * b) * k,
        (0.5 * r - 0.418_688 * g - 0.081_312 * b) * k,
    )
}

impl JpegEncoder {
    pub fn new() -> JpegEncoder {
        JpegEncoder::default()
    }

    /// Appends the JPEG of an RGBA8 image (`width × height`, rows top first,
    /// alpha ignored) to `out`, at quality 1–100 (clamped).
    pub fn encode(
        &mut self,
        rgba: &[u8],
        width: u16,
        height: u16,
        quality: u8,
        out: &mut Vec<u8>,
    ) -> Result<(), JpegError> {
        let expected = width as usize * height as usize * 4;
        if width == 0 || height == 0 || rgba.len() != expected {
            return Err(JpegError {
                width,
                height,
                got: rgba.len(),
            });
        }
        let quality = quality.clamp(1, 100);
        if self.tables.as_ref().is_none_or(|t| t.quality != quality) {
            self.tables = Some(Box::new(Tables::new(quality)));
        }
        let t = self.tables.as_deref().expect("tables were just made");
        write_headers(out, t, width, height);
        let (w, h) = (width as usize, height as usize);
        let mut bw = BitWriter { out, acc: 0, n: 0 };
        let mut pred = [0i32; 3];
        let mut edge = [0u8; 16 * 64];
        let mut scratch = Scratch {
            luma: [0.0; 256],
            block: [[0.0; 8]; 8],
        };
        for my in 0..h.div_ceil(16) {
            for mx in 0..w.div_ceil(16) {
                let mcu = if (mx + 1) * 16 <= w && (my + 1) * 16 <= h {
                    Mcu {
                        px: &rgba[(my * 16 * w + mx * 16) * 4..],
                        stride: w * 4,
                    }
                } else {
                    // Past the image's edge, its last column and row repeat.
                    for y in 0..16 {
                        let row = (my * 16 + y).min(h - 1) * w;
                        for x in 0..16 {
                            let i = (row + (mx * 16 + x).min(w - 1)) * 4;
                            edge[y * 64 + x * 4..][..4].copy_from_slice(&rgba[i..i + 4]);
                        }
                    }
                    Mcu {
                        px: &edge,
                        stride: 64,
                    }
                };
                encode_mcu(&mut bw, &mcu, &mut pred, t, &mut scratch);
            }
        }
        bw.finish();
        out.extend_from_slice(&[0xff, 0xd9]);
        Ok(())
    }
}

/// An image the encoder cannot take: an empty side, or pixel data that is
/// not `width × height × 4` bytes.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot encode a {width}x{height} JPEG from {got} bytes of RGBA (need both sides ≥ 1 and width × height × 4 bytes)")]
pub struct JpegError {
    pub width: u16,
    pub height: u16,
    pub got: usize,
}

/// A 16×16 macroblock of RGBA bytes: row y starts at `px[y * stride]`.
struct Mcu<'a> {
    px: &'a [u8],
    stride: usize,
}

impl Mcu<'_> {
    #[inline(always)]
    fn row(&self, y: usize) -> &[u8] {
        &self.px[y * self.stride..][..64]
    }

    /// Whether the `side`×`side` square at (x, y) is all one RGBA value.
    #[inline(always)]
    fn uniform(&self, x: usize, y: usize, side: usize) -> bool {
        let first = self.pixel(x, y) as u64;
        let pair = first | first << 32;
        (y..y + side).all(|r| {
            let row = &self.row(r)[x * 4..][..side * 4];
            row.chunks_exact(8)
                .all(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")) == pair)
        })
    }

    /// The RGBA pixel at (x, y) as `r | g<<8 | b<<16 | a<<24`.
    #[inline(always)]
    fn pixel(&self, x: usize, y: usize) -> u32 {
        let p = &self.row(y)[x * 4..][..4];
        u32::from_le_bytes([p[0], p[1], p[2], p[3]])
    }

    fn rgb(&self, x: usize, y: usize) -> (f32, f32, f32) {
        let p = self.pixel(x, y) as i32;
        (
            (p & 0xff) as f32,
            (p >> 8 & 0xff) as f32,
            (p >> 16 & 0xff) as f32,
        )
    }
}

/// Per-MCU working memory, reused (no zeroing per MCU).
struct Scratch {
    luma: [f32; 256],
    block: [[f32; 8]; 8],
}

/// Codes one 16×16 MCU: four luminance blocks, then Cb and Cr of the
/// 2×2-averaged pixels. Uniform MCUs and uniform luminance blocks skip the
/// colour conversion of their pixels and the DCT.
fn encode_mcu(
    bw: &mut BitWriter<'_>,
    mcu: &Mcu<'_>,
    pred: &mut [i32; 3],
    t: &Tables,
    scratch: &mut Scratch,
) {
    if mcu.uniform(0, 0, 16) {
        let (r, g, b) = mcu.rgb(0, 0);
        let y = 0.299 * r + 0.587 * g + 0.114 * b - 128.0;
        for _ in 0..4 {
            encode_constant(bw, y, &mut pred[0], t, 0);
        }
        let (cb, cr) = chroma(r, g, b, 1.0);
        encode_constant(bw, cb, &mut pred[1], t, 1);
        encode_constant(bw, cr, &mut pred[2], t, 1);
        return;
    }
    let Scratch { luma, block: d } = scratch;
    for (y, out) in luma.chunks_exact_mut(16).enumerate() {
        let mut px = [0i32; 16];
        for (o, p) in px.iter_mut().zip(mcu.row(y).chunks_exact(4)) {
            *o = u32::from_le_bytes([p[0], p[1], p[2], p[3]]) as i32;
        }
        // A separate straight loop over i32s, so that it vectorises.
        for (o, &p) in out.iter_mut().zip(&px) {
            let (r, g, b) = (
                (p & 0xff) as f32,
                (p >> 8 & 0xff) as f32,
                (p >> 16 & 0xff) as f32,
            );
            *o = 0.299 * r + 0.587 * g + 0.114 * b - 128.0;
        }
    }
    for (by, bx) in [(0, 0), (0, 8), (8, 0), (8, 8)] {
        if mcu.uniform(bx, by, 8) {
            encode_constant(bw, luma[by * 16 + bx], &mut pred[0], t, 0);
            continue;
        }
        for (y, row) in d.iter_mut().enumerate() {
            row.copy_from_slice(&luma[(by + y) * 16 + bx..][..8]);
        }
        encode_samples(bw, d, &mut pred[0], t, 0);
    }
    // Chroma from the 2×2 sums of each channel.
    let mut cr = [[0.0f32; 8]; 8];
    for y in 0..8 {
        let (top, bottom) = (mcu.row(2 * y), mcu.row(2 * y + 1));
        let px = |row: &[u8], i: usize| {
            u32::from_le_bytes([row[i], row[i + 1], row[i + 2], row[i + 3]]) as i32
        };
        for x in 0..8 {
            let q = [
                px(top, 8 * x),
                px(top, 8 * x + 4),
                px(bottom, 8 * x),
                px(bottom, 8 * x + 4),
            ];
            // Red and blue summed in 16-bit lanes, green alone.
            let rb: i32 = q.iter().map(|p| p & 0x00ff_00ff).sum();
            let g: i32 = q.iter().map(|p| p >> 8 & 0xff).sum();
            let (u, v) = chroma((rb & 0xffff) as f32, g as f32, (rb >> 16) as f32, 4.0);
            d[y][x] = u;
            cr[y][x] = v;
        }
    }
    encode_samples(bw, d, &mut pred[1], t, 1);
    encode_samples(bw, &mut cr, &mut pred[2], t, 1);
}

/// SOI, JFIF APP0, DQT, SOF0 (4:2:0), DHT and SOS (T.81 annex B).
fn write_headers(out: &mut Vec<u8>, t: &Tables, width: u16, height: u16) {
    out.extend_from_slice(&[0xff, 0xd8]);
    // JFIF 1.01, no units, 1:1 aspect, no thumbnail.
    out.extend_from_slice(&[
        0xff, 0xe0, 0, 16, b'J', b'F', b'I', b'F', 0, 1, 1, 0, 0, 1, 0, 1,
    ]);
    out.extend_from_slice(&[0, 0]);
    out.extend_from_slice(&[0xff, 0xdb, 0, 132]);
    for (id, table) in t.quant.iter().enumerate() {
        out.push(id as u8);
        out.extend(ZIGZAG.iter().map(|&n| table[n as usize]));
    }
    let [hh, hl] = height.to_be_bytes();
    let [wh, wl] = width.to_be_bytes();
    // Components: Y sampled 2×2 with table 0, Cb and Cr 1×1 with table 1.
    out.extend_from_slice(&[0xff, 0xc0, 0, 17, 8, hh, hl, wh, wl, 3]);
    out.extend_from_slice(&[1, 0x22, 0, 2, 0x11, 1, 3, 0x11, 1]);
    let specs: [(u8, &HuffSpec); 4] = [
        (0x00, &LUMA_DC),
        (0x10, &LUMA_AC),
        (0x01, &CHROMA_DC),
        (0x11, &CHROMA_AC),
    ];
    for (class_id, spec) in specs {
        let len = 2 + 1 + 16 + spec.symbols.len();
        out.extend_from_slice(&[0xff, 0xc4, (len >> 8) as u8, len as u8, class_id]);
        out.extend_from_slice(&spec.counts);
        out.extend_from_slice(spec.symbols);
    }
    out.extend_from_slice(&[0xff, 0xda, 0, 12, 3, 1, 0x00, 2, 0x11, 3, 0x11, 0, 63, 0]);
}
