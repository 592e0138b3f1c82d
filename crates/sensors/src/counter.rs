//! Packet counters: unwrapping and dropped-packet counting, shared by both decoders.

use crate::{Event, EventKind, Sample, Stats, MAX_PENDING_EVENTS};

/// Hands a decoded sample out, the same way for both decoders: its counter unwrapped by
/// `counter` (the packets it skipped counted as dropped, a restart reported as an event
/// naming sensor `id` and byte `at`), the sample counted.
pub(crate) fn emit(
    mut s: Sample,
    counter: &mut Counter,
    id: &str,
    at: u64,
    stats: &mut Stats,
    events: &mut Vec<Event>,
    out: &mut Vec<Sample>,
) {
    if let Some(c) = s.counter {
        let step = counter.next(c);
        s.counter = Some(step.unwrapped);
        stats.dropped_packets += step.dropped;
        if step.reset && events.len() < MAX_PENDING_EVENTS {
            events.push(Event {
                kind: EventKind::Reset,
                offset: at,
                message: format!("{id}: packet counter restarted at {c} (byte {at})"),
            });
        }
    }
    stats.samples += 1;
    out.push(s);
}

/// What one counter value says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Step {
    /// The counter continued past its wraps.
    pub unwrapped: u64,
    /// Packets missing before this one.
    pub dropped: u64,
    /// The counter went backwards or repeated: the device restarted (or the packet is a
    /// duplicate); unwrapping starts again from this value.
    pub reset: bool,
}

/// One sensor's counter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Counter {
    modulus: u64,
    last: Option<(u64, u64)>, // (raw, unwrapped)
}

impl Counter {
    /// A counter that wraps at `modulus` (65536 for Xbus); `0` means it never wraps.
    pub fn new(modulus: u64) -> Counter {
        Counter {
            modulus,
            last: None,
        }
    }

    pub fn next(&mut self, raw: u64) -> Step {
        let step = match self.last {
            None => Step {
                unwrapped: raw,
                dropped: 0,
                reset: false,
            },
            Some((last_raw, last_unwrapped)) => {
                // u128: a modulus near 2⁶⁴ must not overflow.
                let (delta, half) = if self.modulus == 0 {
                    (raw.wrapping_sub(last_raw) as u128, (u64::MAX / 2) as u128)
                } else {
                    let m = self.modulus as u128;
                    ((raw as u128 + m - (last_raw as u128 % m)) % m, m / 2)
                };
                if delta == 0 || delta > half {
                    Step {
                        unwrapped: raw,
                        dropped: 0,
                        reset: true,
                    }
                } else {
                    Step {
                        unwrapped: last_unwrapped.wrapping_add(delta as u64),
                        dropped: delta as u64 - 1,
                        reset: false,
                    }
                }
            }
        };
        self.last = Some((raw, step.unwrapped));
        step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_drops_and_resets() {
        let mut c = Counter::new(65536);
        assert_eq!(c.next(65534).unwrapped, 65534);
        let s = c.next(1);
        assert_eq!((s.unwrapped, s.dropped, s.reset), (65537, 2, false));
        let s = c.next(2);
        assert_eq!((s.unwrapped, s.dropped), (65538, 0));
        let s = c.next(2);
        assert!(s.reset);
        let s = c.next(0);
        assert!(s.reset, "backwards by 2 is a restart");
        let mut c = Counter::new(0);
        c.next(10);
        assert_eq!(c.next(15).dropped, 4);
        assert!(c.next(3).reset);
        let mut c = Counter::new(0);
        c.next(u64::MAX - 1);
        let s = c.next(5);
        assert_eq!((s.dropped, s.reset), (6, false), "wraps through 2⁶⁴");
        let mut c = Counter::new(u64::MAX);
        c.next(u64::MAX - 2);
        assert_eq!(c.next(1).dropped, 2);
    }
}
