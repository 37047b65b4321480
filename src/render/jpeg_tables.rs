//! Constant tables of baseline JPEG (ITU-T T.81 | ISO/IEC 10918-1) used by
//! the frame encoder in `jpeg`: the zig-zag order (T.81 fig. A.6), the
//! example quantisation tables of Annex K.1 (tables K.1 and K.2, natural
//! order), and the typical Huffman tables of Annex K.3 (tables K.3–K.6) as
//! code-length counts and symbol values. Also the IJG quality scaling of the
//! quantisation tables and canonical Huffman code construction (T.81
//! Annex C). Nothing here encodes pixels.

/// `ZIGZAG[k]` = natural (row-major) index of the k-th coefficient in
/// zig-zag order (T.81 figure A.6).
pub(crate) const ZIGZAG: [u8; 64] = [
    0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5, 12, 19, 26, 33, 40, 48, 41, 34, 27, 20,
    13, 6, 7, 14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51, 58, 59,
    52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63,
];

/// T.81 table K.1: luminance quantisation, natural order.
const LUMA_QUANT: [u8; 64] = [
    16, 11, 10, 16, 24, 40, 51, 61, //
    12, 12, 14, 19, 26, 58, 60, 55, //
    14, 13, 16, 24, 40, 57, 69, 56, //
    14, 17, 22, 29, 51, 87, 80, 62, //
    18, 22, 37, 56, 68, 109, 103, 77, //
    24, 35, 55, 64, 81, 104, 113, 92, //
    49, 64, 78, 87, 103, 121, 120, 101, //
    72, 92, 95, 98, 112, 100, 103, 99,
];

/// T.81 table K.2: chrominance quantisation, natural order.
const CHROMA_QUANT: [u8; 64] = [
    17, 18, 24, 47, 99, 99, 99, 99, //
    18, 21, 26, 66, 99, 99, 99, 99, //
    24, 26, 56, 99, 99, 99, 99, 99, //
    47, 66, 99, 99, 99, 99, 99, 99, //
    99, 99, 99, 99, 99, 99, 99, 99, //
    99, 99, 99, 99, 99, 99, 99, 99, //
    99, 99, 99, 99, 99, 99, 99, 99, //
    99, 99, 99, 99, 99, 99, 99, 99,
];

/// The Annex K tables scaled for a quality of 1–100 as the IJG library does
/// (scale 5000/q below 50, 200 − 2q from 50; entries rounded and clamped to
/// 1–255 for 8-bit tables), luminance then chrominance, natural order.
pub(crate) fn quant_tables(quality: u8) -> [[u8; 64]; 2] {
    let q = quality.clamp(1, 100) as u32;
    let scale = if q < 50 { 5000 / q } else { 200 - 2 * q };
    [LUMA_QUANT, CHROMA_QUANT]
        .map(|base| base.map(|b| ((b as u32 * scale + 50) / 100).clamp(1, 255) as u8))
}

/// A Huffman table as stored in a DHT segment: the number of codes of each
/// length 1–16, then the symbols in code order.
pub(crate) struct HuffSpec {
    pub counts: [u8; 16],
    pub symbols: &'static [u8],
}

/// T.81 table K.3: luminance DC differences.
pub(crate) const LUMA_DC: HuffSpec = HuffSpec {
    counts: [0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0],
    symbols: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11],
};

/// T.81 table K.4: chrominance DC differences.
pub(crate) const CHROMA_DC: HuffSpec = HuffSpec {
    counts: [0, 3, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0],
    symbols: &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11],
};

/// T.81 table K.5: luminance AC coefficients (run/size symbols).
pub(crate) const LUMA_AC: HuffSpec = HuffSpec {
    counts: [0, 2, 1, 3, 3, 2, 4, 3, 5, 5, 4, 4, 0, 0, 1, 0x7d],
    symbols: &[
        0x01, 0x02, 0x03, 0x00, 0x04, 0x11, 0x05, 0x12, 0x21, 0x31, 0x41, 0x06, 0x13, 0x51, 0x61,
        0x07, 0x22, 0x71, 0x14, 0x32, 0x81, 0x91, 0xa1, 0x08, 0x23, 0x42, 0xb1, 0xc1, 0x15, 0x52,
        0xd1, 0xf0, 0x24, 0x33, 0x62, 0x72, 0x82, 0x09, 0x0a, 0x16, 0x17, 0x18, 0x19, 0x1a, 0x25,
        0x26, 0x27, 0x28, 0x29, 0x2a, 0x34, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44, 0x45,
        0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63, 0x64,
        0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a, 0x83,
        0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97, 0x98, 0x99,
        0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4, 0xb5, 0xb6,
        0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca, 0xd2, 0xd3,
        0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe1, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7, 0xe8,
        0xe9, 0xea, 0xf1, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa,
    ],
};

/// T.81 table K.6: chrominance AC coefficients (run/size symbols).
pub(crate) const CHROMA_AC: HuffSpec = HuffSpec {
    counts: [0, 2, 1, 2, 4, 4, 3, 4, 7, 5, 4, 4, 0, 1, 2, 0x77],
    symbols: &[
        0x00, 0x01, 0x02, 0x03, 0x11, 0x04, 0x05, 0x21, 0x31, 0x06, 0x12, 0x41, 0x51, 0x07, 0x61,
        0x71, 0x13, 0x22, 0x32, 0x81, 0x08, 0x14, 0x42, 0x91, 0xa1, 0xb1, 0xc1, 0x09, 0x23, 0x33,
        0x52, 0xf0, 0x15, 0x62, 0x72, 0xd1, 0x0a, 0x16, 0x24, 0x34, 0xe1, 0x25, 0xf1, 0x17, 0x18,
        0x19, 0x1a, 0x26, 0x27, 0x28, 0x29, 0x2a, 0x35, 0x36, 0x37, 0x38, 0x39, 0x3a, 0x43, 0x44,
        0x45, 0x46, 0x47, 0x48, 0x49, 0x4a, 0x53, 0x54, 0x55, 0x56, 0x57, 0x58, 0x59, 0x5a, 0x63,
        0x64, 0x65, 0x66, 0x67, 0x68, 0x69, 0x6a, 0x73, 0x74, 0x75, 0x76, 0x77, 0x78, 0x79, 0x7a,
        0x82, 0x83, 0x84, 0x85, 0x86, 0x87, 0x88, 0x89, 0x8a, 0x92, 0x93, 0x94, 0x95, 0x96, 0x97,
        0x98, 0x99, 0x9a, 0xa2, 0xa3, 0xa4, 0xa5, 0xa6, 0xa7, 0xa8, 0xa9, 0xaa, 0xb2, 0xb3, 0xb4,
        0xb5, 0xb6, 0xb7, 0xb8, 0xb9, 0xba, 0xc2, 0xc3, 0xc4, 0xc5, 0xc6, 0xc7, 0xc8, 0xc9, 0xca,
        0xd2, 0xd3, 0xd4, 0xd5, 0xd6, 0xd7, 0xd8, 0xd9, 0xda, 0xe2, 0xe3, 0xe4, 0xe5, 0xe6, 0xe7,
        0xe8, 0xe9, 0xea, 0xf2, 0xf3, 0xf4, 0xf5, 0xf6, 0xf7, 0xf8, 0xf9, 0xfa,
    ],
};

/// Canonical codes (T.81 Annex C, figures C.1–C.3): for every symbol value,
/// `(code, length)`; length 0 for symbols the table lacks.
pub(crate) fn huffman_codes(spec: &HuffSpec) -> [(u16, u8); 256] {
    let mut codes = [(0u16, 0u8); 256];
    let mut code = 0u32;
    let mut symbols = spec.symbols.iter();
    for (len, &count) in (1u8..=16).zip(&spec.counts) {
        for _ in 0..count {
            if let Some(&s) = symbols.next() {
                codes[s as usize] = (code as u16, len);
            }
            code += 1;
        }
        code <<= 1;
    }
    codes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huffman_tables_are_complete_and_prefix_free() {
        for spec in [LUMA_DC, CHROMA_DC, LUMA_AC, CHROMA_AC] {
            let total: usize = spec.counts.iter().map(|&c| c as usize).sum();
            assert_eq!(total, spec.symbols.len());
            let codes = huffman_codes(&spec);
            let used: Vec<(u16, u8)> = spec.symbols.iter().map(|&s| codes[s as usize]).collect();
            for (i, &(a, la)) in used.iter().enumerate() {
                assert!(la > 0 && (a as u32) < (1 << la));
                // No code is all ones (T.81 C: reserved), none prefixes another.
                assert_ne!(a as u32, (1u32 << la) - 1);
                for &(b, lb) in &used[i + 1..] {
                    let l = la.min(lb);
                    assert_ne!(a >> (la - l), b >> (lb - l), "prefix clash");
                }
            }
        }
        // Table K.3: category 0 is "00", category 11 is "111111110".
        let dc = huffman_codes(&LUMA_DC);
        assert_eq!(dc[0], (0b00, 2));
        assert_eq!(dc[11], (0b1_1111_1110, 9));
        // Table K.5: EOB is "1010", ZRL "11111111001".
        let ac = huffman_codes(&LUMA_AC);
        assert_eq!(ac[0x00], (0b1010, 4));
        assert_eq!(ac[0xf0], (0b111_1111_1001, 11));
    }

    #[test]
    fn quality_scales_the_tables_as_ijg() {
        assert_eq!(quant_tables(50), [LUMA_QUANT, CHROMA_QUANT]);
        assert_eq!(quant_tables(100), [[1; 64]; 2]);
        let q80 = quant_tables(80);
        assert_eq!((q80[0][0], q80[0][63], q80[1][63]), (6, 40, 40));
        assert_eq!(quant_tables(1)[0][0], 255);
        let mut seen = [false; 64];
        ZIGZAG.iter().for_each(|&i| seen[i as usize] = true);
        assert!(seen.iter().all(|&s| s));
    }
}
