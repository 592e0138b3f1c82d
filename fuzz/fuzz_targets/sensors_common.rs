//! Shared by the `sensors_*` targets: decoding in chunks whose sizes come from the input,
//! the invariants every decoder keeps after every push, and a bit-exact view of samples
//! (NaN included) for comparing two decodings.
#![allow(dead_code)]

use fewimu_sensors::{Decoder, EventKind, Sample, SensorInfo, Stats};

/// A whole decoding: the samples, sensors, counts and events (kind and message; offsets
/// are compared separately where they are meant to agree).
#[derive(Debug, PartialEq)]
pub struct Run {
    pub samples: Vec<Bits>,
    pub sensors: Vec<SensorInfo>,
    pub stats: Stats,
    pub events: Vec<(EventKind, String)>,
}

/// A sample with its reals as bit patterns, so that two decodings of a NaN compare equal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bits {
    pub sensor: u16,
    pub counter: Option<u64>,
    pub time_s: Option<u64>,
    pub acc: Option<[u32; 3]>,
    pub gyr: Option<[u32; 3]>,
    pub mag: Option<[u32; 3]>,
    pub quat: Option<[u32; 4]>,
}

pub fn bits(s: &Sample) -> Bits {
    Bits {
        sensor: s.sensor,
        counter: s.counter,
        time_s: s.time_s.map(f64::to_bits),
        acc: s.acc_mps2.map(|v| v.map(f32::to_bits)),
        gyr: s.gyr_rads.map(|v| v.map(f32::to_bits)),
        mag: s.mag.map(|v| v.map(f32::to_bits)),
        quat: s.quat.map(|v| v.map(f32::to_bits)),
    }
}

fn check(d: &dyn Decoder, out: &[Sample], pushed: usize, when: &str) {
    let st = d.stats();
    assert_eq!(
        st.samples,
        out.len() as u64,
        "{when}: stats.samples vs samples returned"
    );
    assert_eq!(
        st.bytes, pushed as u64,
        "{when}: stats.bytes vs bytes pushed"
    );
    assert!(
        st.discarded_bytes + st.truncated_bytes <= st.bytes,
        "{when}: more bytes discarded or truncated than pushed: {st:?}"
    );
    let n = d.sensors().len();
    if let Some(s) = out.iter().find(|s| s.sensor as usize >= n) {
        panic!("{when}: sample of sensor {} with {n} sensors", s.sensor);
    }
}

/// Decodes `bytes` with `d`, pushing chunks of the sizes in `sizes` (cycled; a size 0
/// pushes an empty chunk; no sizes, or only zeros: one chunk), then finishes. Checks the
/// invariants after every push and after `finish`.
pub fn decode(mut d: Box<dyn Decoder>, bytes: &[u8], sizes: &[u8]) -> Run {
    let mut out = Vec::new();
    let mut at = 0;
    if sizes.iter().all(|&s| s == 0) {
        d.push(bytes, &mut out);
        at = bytes.len();
        check(&*d, &out, at, "after the push");
    } else {
        let mut k = 0;
        while at < bytes.len() {
            let n = (sizes[k % sizes.len()] as usize).min(bytes.len() - at);
            d.push(&bytes[at..at + n], &mut out);
            at += n;
            k += 1;
            check(&*d, &out, at, "after a push");
        }
    }
    let before = out.len();
    d.finish(&mut out);
    check(&*d, &out, at, "after finish");
    let st = d.stats();
    let _ = before;
    let events = d
        .drain_events()
        .into_iter()
        .inspect(|e| assert!(e.offset <= st.bytes, "event past the end: {e:?}"))
        .map(|e| (e.kind, e.message))
        .collect();
    Run {
        samples: out.iter().map(bits).collect(),
        sensors: d.sensors().to_vec(),
        stats: st,
        events,
    }
}

/// The input as (chunk sizes, the rest): the first byte's low 4 bits say how many sizes
/// follow (0: the rest is decoded in one chunk only); its high bits are the target's.
pub fn split(data: &[u8]) -> (u8, &[u8], &[u8]) {
    let Some((&c, rest)) = data.split_first() else {
        return (0, &[], &[]);
    };
    let k = ((c & 0x0F) as usize).min(rest.len());
    (c >> 4, &rest[..k], &rest[k..])
}

/// Chunked and one-chunk decodings must agree exactly (split invariance).
pub fn split_invariant(make: fn() -> Box<dyn Decoder>, bytes: &[u8], sizes: &[u8]) -> Run {
    let whole = decode(make(), bytes, &[]);
    if !sizes.is_empty() {
        let chunked = decode(make(), bytes, sizes);
        if chunked != whole {
            let hex: Vec<String> = bytes.iter().map(|b| format!("{b:02X}")).collect();
            eprintln!(
                "stream ({} bytes): {}\nchunk sizes: {sizes:?}",
                bytes.len(),
                hex.join(" ")
            );
        }
        assert_eq!(
            chunked.stats, whole.stats,
            "stats differ: chunked vs one chunk"
        );
        assert_eq!(
            chunked.samples, whole.samples,
            "samples differ: chunked vs one chunk"
        );
        assert_eq!(
            chunked.sensors, whole.sensors,
            "sensors differ: chunked vs one chunk"
        );
        assert_eq!(
            chunked.events, whole.events,
            "events differ: chunked vs one chunk"
        );
    }
    whole
}

/// Reads bytes off the front of the input, zeros once it runs out.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, r)) => {
                self.0 = r;
                b
            }
            None => 0,
        }
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub fn take(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.u8()).collect()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
