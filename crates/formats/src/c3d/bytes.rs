//! Byte order and number formats of the three C3D processor types.

use super::Processor;

/// Decodes 16-bit integers and 32-bit floats in one processor's format. Implemented by
/// zero-sized types so the data-block loops are monomorphised per format (no branch on
/// the processor inside the loops).
pub(crate) trait Decode: Copy {
    fn i16(b: [u8; 2]) -> i16;
    fn f32(b: [u8; 4]) -> f32;
    #[inline(always)]
    fn u16(b: [u8; 2]) -> u16 {
        Self::i16(b) as u16
    }
}

#[derive(Clone, Copy)]
pub(crate) struct Intel;
#[derive(Clone, Copy)]
pub(crate) struct Dec;
#[derive(Clone, Copy)]
pub(crate) struct Mips;

impl Decode for Intel {
    #[inline(always)]
    fn i16(b: [u8; 2]) -> i16 {
        i16::from_le_bytes(b)
    }
    #[inline(always)]
    fn f32(b: [u8; 4]) -> f32 {
        f32::from_le_bytes(b)
    }
}

impl Decode for Dec {
    #[inline(always)]
    fn i16(b: [u8; 2]) -> i16 {
        i16::from_le_bytes(b)
    }
    #[inline(always)]
    fn f32(b: [u8; 4]) -> f32 {
        dec_to_f32(b)
    }
}

impl Decode for Mips {
    #[inline(always)]
    fn i16(b: [u8; 2]) -> i16 {
        i16::from_be_bytes(b)
    }
    #[inline(always)]
    fn f32(b: [u8; 4]) -> f32 {
        f32::from_be_bytes(b)
    }
}

/// VAX F-floating (as stored by DEC PDP-11/VAX C3D writers) to IEEE single.
///
/// The F-float occupies two little-endian 16-bit words, the first holding the sign, the
/// 8-bit exponent (bias 128) and the top 7 fraction bits, the second the low 16 fraction
/// bits. Swapping the words gives IEEE's bit layout, but with a hidden-bit convention of
/// 0.1f × 2^(e−128) instead of 1.f × 2^(e−127): the same bits read as IEEE are 4 times
/// the DEC value. Exponent 0 is zero (or, with the sign set, a reserved operand, which
/// we also read as 0).
#[inline(always)]
pub(crate) fn dec_to_f32(b: [u8; 4]) -> f32 {
    let bits = u32::from_le_bytes([b[2], b[3], b[0], b[1]]);
    if bits & 0x7f80_0000 == 0 {
        0.0
    } else {
        f32::from_bits(bits) * 0.25
    }
}

/// IEEE single to VAX F-float bytes (used by tests; the writer writes Intel).
#[cfg(test)]
pub(crate) fn f32_to_dec(v: f32) -> [u8; 4] {
    let b = (v * 4.0).to_bits().to_le_bytes();
    [b[2], b[3], b[0], b[1]]
}

impl Processor {
    pub(crate) fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Intel => Intel::i16(b),
            Processor::Dec => Dec::i16(b),
            Processor::Mips => Mips::i16(b),
        }
    }

    pub(crate) fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => Intel::f32(b),
            Processor::Dec => Dec::f32(b),
            Processor::Mips => Mips::f32(b),
        }
    }
}

/// `N` bytes at `at`, or `None` past the end.
#[inline]
pub(crate) fn array<const N: usize>(bytes: &[u8], at: usize) -> Option<[u8; N]> {
    bytes.get(at..at.checked_add(N)?)?.try_into().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dec_floats() {
        for v in [1.0f32, -1.0, 0.5, 3.25, 50.0, -0.08333, 1.0e-30, 1.0e30] {
            assert_eq!(dec_to_f32(f32_to_dec(v)), v);
        }
        // 1.0 in VAX F-float: exponent 129, fraction 0 → word 0x4080, word 0x0000.
        assert_eq!(dec_to_f32([0x80, 0x40, 0, 0]), 1.0);
        assert_eq!(dec_to_f32([0, 0, 0x12, 0x34]), 0.0);
    }
}
