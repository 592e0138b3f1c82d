#![no_main]
//! The Xbus decoder on any bytes, in chunks whose sizes come from the input, checked
//! against the same bytes in one chunk (split invariance) and for its counts after every
//! push. The first byte's low bits give the number of chunk sizes that follow; its bit 4
//! turns the rest of the input into a list of messages (valid, checksum-damaged,
//! MTData2 items of real data ids, with raw garbage between), so that the fuzzer reaches
//! past the checksum quickly.
use fewimu_sensors::xbus::{self, XbusDecoder};
use fewimu_sensors::Decoder;
use libfuzzer_sys::fuzz_target;

#[path = "sensors_common.rs"]
mod common;
use common::Bytes;

fn make() -> Box<dyn Decoder> {
    Box::new(XbusDecoder::new())
}

/// Messages built from the input: each op byte picks what comes next.
fn structured(data: &[u8]) -> Vec<u8> {
    let mut b = Bytes(data);
    let mut out = Vec::new();
    while !b.is_empty() && out.len() < 1 << 16 {
        let op = b.u8();
        let bid = [0xFF, 1, 2, 3, 0x20, 0x21][(op >> 3) as usize % 6];
        match op & 7 {
            0 | 1 => {
                // A message of any id; long ones use the extended length.
                let mid = b.u8();
                let n = if op & 0x80 != 0 {
                    b.u16() as usize % 400
                } else {
                    b.u8() as usize % 40
                };
                out.extend(xbus::message(bid, mid, &b.take(n)));
            }
            2 => {
                // Raw bytes.
                let n = b.u8() as usize % 24;
                out.extend(b.take(n));
            }
            3 => {
                // A damaged message.
                let mid = b.u8();
                let n = b.u8() as usize % 40;
                let mut m = xbus::message(bid, mid, &b.take(n));
                let k = b.u8() as usize % m.len();
                m[k] ^= 1 << (b.u8() % 8);
                out.extend(m);
            }
            4 => {
                // An acknowledgement, error or device id.
                let mid = [0x01, 0x11, 0x31, 0xC1, 0x3E, 0x42][b.u8() as usize % 6];
                let n = [0, 1, 4, 8, 12][b.u8() as usize % 5];
                out.extend(xbus::message(bid, mid, &b.take(n)));
            }
            _ => {
                // MTData2 of real items, some with the wrong size.
                let items = b.u8() % 8;
                let mut d = Vec::new();
                for _ in 0..items {
                    let sel = b.u8();
                    let p = (sel >> 4) as u16 & 3;
                    let (id, size) = match sel % 8 {
                        0 => (0x1020, 2),
                        1 => (0x1060, 4),
                        2 => (0x2010 | p, 4 * [4, 4, 6, 8][p as usize]),
                        3 => (0x4020 | p, 3 * [4, 4, 6, 8][p as usize]),
                        4 => (0x8020 | p, 3 * [4, 4, 6, 8][p as usize]),
                        5 => (0xC020 | p, 3 * [4, 4, 6, 8][p as usize]),
                        6 => (b.u16(), b.u8() as usize % 16),
                        _ => (0x4020 | p, b.u8() as usize % 40),
                    };
                    d.extend_from_slice(&id.to_be_bytes());
                    d.push(size as u8);
                    d.extend(b.take(size));
                }
                out.extend(xbus::message(bid, xbus::mid::MT_DATA2, &d));
            }
        }
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let (mode, sizes, rest) = common::split(data);
    let bytes = if mode & 1 == 1 {
        structured(rest)
    } else {
        rest.to_vec()
    };
    let run = common::split_invariant(make, &bytes, sizes);
    assert!(run.sensors.len() <= 0x21, "{} sensors", run.sensors.len());
});
