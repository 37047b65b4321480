//! Bit output of the JPEG encoder's entropy-coded segment (ITU-T T.81
//! F.1.2): codes and extra bits packed most significant bit first, a zero
//! byte stuffed after every 0xFF, the end padded with 1-bits; and the size
//! category of a coefficient.

/// Appends `bits` (right-aligned, `len` ≤ 27 of them) to the entropy-coded
/// segment, stuffing a zero byte after every 0xFF (T.81 B.1.1.5).
pub(crate) struct BitWriter<'a> {
    pub out: &'a mut Vec<u8>,
    pub acc: u64,
    pub n: u32,
}

impl BitWriter<'_> {
    #[inline(always)]
    pub fn put(&mut self, bits: u32, len: u32) {
        self.acc = (self.acc << len) | bits as u64;
        self.n += len;
        if self.n >= 32 {
            self.n -= 32;
            let word = ((self.acc >> self.n) as u32).to_be_bytes();
            if word.contains(&0xff) {
                for b in word {
                    self.out.push(b);
                    if b == 0xff {
                        self.out.push(0);
                    }
                }
            } else {
                self.out.extend_from_slice(&word);
            }
        }
    }

    /// Pads the last byte with 1-bits (T.81 F.1.2.3) and writes what is left.
    pub fn finish(mut self) {
        let pad = (8 - self.n % 8) % 8;
        self.put((1 << pad) - 1, pad);
        while self.n >= 8 {
            self.n -= 8;
            let b = (self.acc >> self.n) as u8;
            self.out.push(b);
            if b == 0xff {
                self.out.push(0);
            }
        }
    }
}

/// Size category of a coefficient and its extra bits (T.81 F.1.2.1).
#[inline(always)]
pub(crate) fn category(v: i32) -> (u32, u32) {
    let s = 32 - v.unsigned_abs().leading_zeros();
    let bits = if v < 0 { v - 1 } else { v } as u32 & ((1u32 << s) - 1);
    (s, bits)
}
