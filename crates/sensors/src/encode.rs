//! The encoders: samples to the bytes a device would send, with faults injected on
//! request so that the decoders can be tested on what serial links really deliver.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::line::{self, Channel, Format, Header};
use crate::xbus::{self, Precision};
use crate::{Error, Protocol, Result, Sample, SensorInfo};

/// Faults to inject. `0` turns a fault off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Faults {
    /// Seed of the generator that picks garbage bytes and bit positions.
    pub seed: u64,
    /// Garbage before every n-th frame (after the first; not right after a corrupted one).
    pub garbage_every: usize,
    /// Bytes per garbage run (at least 1). Xbus garbage never holds the preamble `FA`
    /// and line garbage is binary (bytes ≥ 0x80) ending with a newline, so that the
    /// counts a decoder reports can be compared with [`Injected`] exactly; garbage that
    /// mimics frames is the fuzzers' job.
    pub garbage_len: usize,
    /// One flipped bit (Xbus) or one changed digit (line) in every n-th frame: a checksum
    /// error. The line protocol needs `checksum` for it.
    pub corrupt_every: usize,
    /// Every n-th sample is not sent: a dropped packet.
    pub drop_every: usize,
}

/// What an encoder wrote and injected.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Injected {
    /// Indices (into the input) of the samples a decoder cannot return: the dropped and
    /// the corrupted ones, in order.
    pub lost_samples: Vec<usize>,
    /// Sample frames or lines written (corrupted ones included).
    pub frames: usize,
    /// Other messages written (acknowledgements, the header).
    pub messages: usize,
    /// Samples left out by `drop_every`.
    pub dropped: usize,
    /// Frames corrupted.
    pub corrupted: usize,
    /// Garbage runs.
    pub garbage_runs: usize,
    /// Garbage bytes.
    pub garbage_bytes: usize,
    /// The resyncs a decoder should count: one per garbage run, and one per corrupted Xbus
    /// frame. (No garbage follows a corrupted frame directly: the decoder's search for the
    /// next frame could then meet a false preamble in the damaged frame's data.)
    pub expected_resyncs: usize,
}

/// How to encode.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Xbus real-number precision.
    pub precision: Precision,
    /// Line protocol: CSV or NDJSON.
    pub line_format: Format,
    /// Line protocol: `*HH` checksums.
    pub line_checksum: bool,
    /// The sensors' sample rate, Hz (the Xbus output-configuration acknowledgement and the
    /// line header carry it).
    pub rate_hz: f64,
    /// Faults to inject.
    pub faults: Faults,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            precision: Precision::Float32,
            line_format: Format::Csv,
            line_checksum: true,
            rate_hz: 100.0,
            faults: Faults::default(),
        }
    }
}

/// Encodes `samples` (in the order they are to be sent; `sensor` indexes `sensors`).
///
/// Xbus: one sensor is bus id `FF`; several are bus ids 1, 2, … (as on an Xbus Master).
/// Each sensor's stream starts with the output-configuration acknowledgement a device
/// sends after configuration, which carries the rate. Counters are sent modulo 65536.
///
/// Line: a header with the sensors' ids and the channels the samples have, then one line
/// per sample.
pub fn encode(
    protocol: Protocol,
    sensors: &[SensorInfo],
    samples: &[Sample],
    o: &Options,
) -> Result<(Vec<u8>, Injected)> {
    if sensors.is_empty() {
        return Err(Error::Parameter("no sensors to encode".into()));
    }
    if !(o.rate_hz.is_finite() && o.rate_hz > 0.0) {
        return Err(Error::Parameter(format!(
            "rate {} Hz is not positive",
            o.rate_hz
        )));
    }
    let f = o.faults;
    if f.corrupt_every > 0 && protocol == Protocol::Line && !o.line_checksum {
        return Err(Error::Parameter(
            "corrupted lines can only be detected with checksums: turn them on".into(),
        ));
    }
    if let Some((i, s)) = samples
        .iter()
        .enumerate()
        .find(|(_, s)| s.sensor as usize >= sensors.len())
    {
        return Err(Error::Sample {
            index: i,
            reason: format!("sensor {} of {} sensors", s.sensor, sensors.len()),
        });
    }
    match protocol {
        Protocol::Xbus if sensors.len() > xbus::MAX_CHAIN_BID as usize => {
            return Err(Error::Parameter(format!(
                "{} sensors: one Xbus stream carries at most {}",
                sensors.len(),
                xbus::MAX_CHAIN_BID
            )))
        }
        Protocol::Line if sensors.len() > line::MAX_SENSORS => {
            return Err(Error::Parameter(format!(
                "{} sensors: one line stream carries at most {}",
                sensors.len(),
                line::MAX_SENSORS
            )))
        }
        _ => {}
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(f.seed);
    let mut out = Vec::with_capacity(samples.len() * 64);
    let mut inj = Injected::default();
    let header = match protocol {
        Protocol::Xbus => {
            let rate = o.rate_hz.round().clamp(1.0, 65534.0) as u16;
            for k in 0..sensors.len() {
                let ack = xbus::message(
                    bid(k, sensors.len()),
                    xbus::mid::SET_OUTPUT_CONFIGURATION_ACK,
                    &[0x40, 0x20, (rate >> 8) as u8, rate as u8],
                );
                out.extend(ack);
                inj.messages += 1;
            }
            None
        }
        Protocol::Line => {
            let h = line_header(sensors, samples, o)?;
            out.extend_from_slice(h.to_line().as_bytes());
            out.push(b'\n');
            inj.messages += 1;
            Some(h)
        }
    };
    let mut last_corrupted = false;
    let mut sent = 0usize;
    for (i, s) in samples.iter().enumerate() {
        if f.drop_every > 0 && (i + 1) % f.drop_every == 0 {
            inj.dropped += 1;
            inj.lost_samples.push(i);
            continue;
        }
        sent += 1;
        if f.garbage_every > 0 && sent > 1 && sent % f.garbage_every == 0 && !last_corrupted {
            let n = f.garbage_len.max(1);
            match protocol {
                Protocol::Xbus => {
                    for _ in 0..n {
                        let mut b: u8 = rng.gen();
                        while b == xbus::PREAMBLE {
                            b = rng.gen();
                        }
                        out.push(b);
                    }
                    inj.expected_resyncs += 1;
                }
                Protocol::Line => {
                    for _ in 0..n {
                        out.push(rng.gen_range(0x80..=0xFF));
                    }
                    out.push(b'\n');
                    inj.expected_resyncs += 1;
                }
            }
            inj.garbage_runs += 1;
            inj.garbage_bytes += n + usize::from(protocol == Protocol::Line);
        }
        let mut frame = match protocol {
            Protocol::Xbus => xbus::message(
                bid(s.sensor as usize, sensors.len()),
                xbus::mid::MT_DATA2,
                &xbus::mtdata2(s, o.precision),
            ),
            Protocol::Line => {
                let mut l = sample_line(header.as_ref().expect("line header"), sensors, s);
                l.push(b'\n');
                l
            }
        };
        last_corrupted = false;
        if f.corrupt_every > 0 && sent % f.corrupt_every == 0 {
            match protocol {
                Protocol::Xbus => {
                    // A bit of the data or the checksum: the framing stays, the sum fails.
                    let h = if frame[3] == 0xFF { 6 } else { 4 };
                    let k = rng.gen_range(h..frame.len());
                    frame[k] ^= 1 << rng.gen_range(0..8);
                    inj.expected_resyncs += 1;
                }
                Protocol::Line => {
                    let star = frame.iter().rposition(|&b| b == b'*').expect("checksummed");
                    let digits: Vec<usize> =
                        (0..star).filter(|&k| frame[k].is_ascii_digit()).collect();
                    if let Some(&k) = digits.get(rng.gen_range(0..digits.len().max(1))) {
                        frame[k] = b'0' + (frame[k] - b'0' + rng.gen_range(1..10)) % 10;
                    } else {
                        // No digit to change: change the checksum's first hex digit.
                        let c = &mut frame[star + 1];
                        *c = if *c == b'0' { b'1' } else { b'0' };
                    }
                }
            }
            inj.corrupted += 1;
            inj.lost_samples.push(i);
            last_corrupted = true;
        }
        out.extend(frame);
        inj.frames += 1;
    }
    Ok((out, inj))
}

fn bid(sensor: usize, sensors: usize) -> u8 {
    if sensors == 1 {
        xbus::BID_MASTER
    } else {
        sensor as u8 + 1
    }
}

/// The line header for `samples`: the channels any of them has.
pub fn line_header(sensors: &[SensorInfo], samples: &[Sample], o: &Options) -> Result<Header> {
    let mut channels = Vec::new();
    let any = |f: fn(&Sample) -> bool| samples.iter().any(f);
    if any(|s| s.counter.is_some()) {
        channels.push(Channel::Counter);
    }
    if any(|s| s.time_s.is_some()) {
        channels.push(Channel::TimeS);
    }
    for (has, f) in [
        (
            any(|s| s.acc_mps2.is_some()),
            Channel::Acc as fn(u8) -> Channel,
        ),
        (any(|s| s.gyr_rads.is_some()), Channel::Gyr),
        (any(|s| s.mag.is_some()), Channel::Mag),
    ] {
        if has {
            channels.extend((0..3).map(f));
        }
    }
    if any(|s| s.quat.is_some()) {
        channels.extend((0..4).map(Channel::Quat));
    }
    if let Some(s) = sensors.iter().find(|s| !line::valid_id(&s.id)) {
        return Err(Error::Parameter(format!(
            "sensor id {:?} cannot be sent: use 1–32 of A–Z a–z 0–9 _ . -",
            s.id
        )));
    }
    let ids: Vec<String> = sensors.iter().map(|s| s.id.clone()).collect();
    let h = Header {
        rate_hz: o.rate_hz,
        format: o.line_format,
        sensors: ids,
        channels,
        acc_in_g: false,
        gyr_in_deg: false,
        mag_unit: sensors[0].mag_unit.replace(' ', "_"),
        counter_mod: 0,
        checksum: o.line_checksum,
        device: sensors[0].device.as_ref().map(|d| d.replace(' ', "_")),
    };
    // Round-trip through the parser: the ids must be valid ones.
    Header::parse(&h.to_line()).map_err(|e| Error::Parameter(format!("line header: {e}")))?;
    Ok(h)
}

/// One sample line (without the newline).
pub fn sample_line(h: &Header, sensors: &[SensorInfo], s: &Sample) -> Vec<u8> {
    use std::fmt::Write;
    let id = &sensors[s.sensor as usize].id;
    let mut l = String::with_capacity(128);
    match h.format {
        Format::Csv => {
            l.push_str(id);
            for c in &h.channels {
                l.push(',');
                let v = match c {
                    Channel::Counter => s.counter.map(|v| v.to_string()),
                    Channel::TimeS => s.time_s.map(|v| v.to_string()),
                    Channel::Acc(a) => s.acc_mps2.map(|v| v[*a as usize].to_string()),
                    Channel::Gyr(a) => s.gyr_rads.map(|v| v[*a as usize].to_string()),
                    Channel::Mag(a) => s.mag.map(|v| v[*a as usize].to_string()),
                    Channel::Quat(a) => s.quat.map(|v| v[*a as usize].to_string()),
                };
                if let Some(v) = v {
                    l.push_str(&v);
                }
            }
        }
        Format::Ndjson => {
            let _ = write!(l, "{{\"s\":\"{id}\"");
            if let Some(n) = s.counter {
                let _ = write!(l, ",\"n\":{n}");
            }
            if let Some(t) = s.time_s {
                let _ = write!(l, ",\"t\":{t}");
            }
            let arr = |l: &mut String, k: &str, v: &[f32]| {
                let items: Vec<String> = v.iter().map(|x| x.to_string()).collect();
                let _ = write!(l, ",\"{k}\":[{}]", items.join(","));
            };
            if let Some(v) = s.acc_mps2 {
                arr(&mut l, "acc", &v);
            }
            if let Some(v) = s.gyr_rads {
                arr(&mut l, "gyr", &v);
            }
            if let Some(v) = s.mag {
                arr(&mut l, "mag", &v);
            }
            if let Some(v) = s.quat {
                arr(&mut l, "q", &v);
            }
            l.push('}');
        }
    }
    if h.checksum {
        let cs = line::xor(l.as_bytes());
        let _ = write!(l, "*{cs:02X}");
    }
    l.into_bytes()
}

/// Interleaves per-sensor sample lists into one stream, as the sensors' packets would
/// arrive: by time (the counter on the sensor's rate where there is no time, else the
/// sample's index), ties in sensor order.
pub fn interleave(per_sensor: &[Vec<Sample>], rate_hz: f64) -> Vec<Sample> {
    let key = |s: &Sample, i: usize, first: Option<u64>| -> f64 {
        match (s.time_s, s.counter, first) {
            (Some(t), _, _) => t,
            (None, Some(c), Some(c0)) => (c.saturating_sub(c0)) as f64 / rate_hz,
            _ => i as f64 / rate_hz,
        }
    };
    let mut all: Vec<(f64, usize, usize)> = Vec::new();
    for (k, v) in per_sensor.iter().enumerate() {
        let first = v.first().and_then(|s| s.counter);
        for (i, s) in v.iter().enumerate() {
            all.push((key(s, i, first), k, i));
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    all.into_iter()
        .map(|(_, k, i)| Sample {
            sensor: k as u16,
            ..per_sensor[k][i]
        })
        .collect()
}
