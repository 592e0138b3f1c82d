//! Xsens Xbus: the message framing of MTi and MTw devices over USB serial.
//!
//! A message is `FA BID MID LEN [EXT_HI EXT_LO] DATA… CS`: the preamble `FA`, the bus id
//! (`FF` for the device on the other end of the cable; the Xbus Master addressed its
//! daisy-chained MTs as 1, 2, …), the message id, a length (`FF` means a 16-bit extended
//! length follows), the data, and a checksum byte that makes the sum of every byte after
//! the preamble 0 modulo 256.
//!
//! Measurement data come as MTData2 (`MID 36`): a list of items `DATA_ID(2) SIZE(1)
//! VALUE…`. The data id's low two bits give the precision (float32, fixed-point 12.20,
//! fixed-point 16.32, float64) and the next two the coordinate frame (ENU, NED, NWU; kept
//! as the device sends it). Values are big-endian.
//!
//! The decoder reads the items of [`DataId`] and ignores others (counted nowhere: a
//! device may send more than the app uses). Everything else it meets: acknowledgements of
//! the configuration messages, Error messages, DeviceId, becomes an [`Event`].

use crate::counter::{emit, Counter};
use crate::{Decoder, Event, EventKind, Sample, SensorInfo, Stats, MAX_PENDING_EVENTS};

/// Every message starts with this byte.
pub const PREAMBLE: u8 = 0xFA;
/// The bus id of a device talking directly to the host.
pub const BID_MASTER: u8 = 0xFF;
/// Largest bus id a daisy chain used (the Xbus Master had up to 10 MTs; 32 leaves room).
pub const MAX_CHAIN_BID: u8 = 0x20;
/// Longest message data accepted. MTData2 of every item at float64 is under 300 bytes; the
/// limit keeps a false preamble in garbage from holding the stream up for long.
pub const MAX_DATA_LEN: usize = 2048;
/// The name decoders give the device in [`SensorInfo::device`].
pub const DEVICE: &str = "Xsens (Xbus)";

/// Message ids this crate reads or writes.
pub mod mid {
    /// Request the device id.
    pub const REQ_DID: u8 = 0x00;
    /// The device id (4 or 8 bytes).
    pub const DEVICE_ID: u8 = 0x01;
    /// Switch to measurement mode.
    pub const GO_TO_MEASUREMENT: u8 = 0x10;
    /// Its acknowledgement.
    pub const GO_TO_MEASUREMENT_ACK: u8 = 0x11;
    /// Switch to configuration mode.
    pub const GO_TO_CONFIG: u8 = 0x30;
    /// Its acknowledgement.
    pub const GO_TO_CONFIG_ACK: u8 = 0x31;
    /// Measurement data.
    pub const MT_DATA2: u8 = 0x36;
    /// The device woke up (sent at power-on).
    pub const WAKE_UP: u8 = 0x3E;
    /// An error, with a one-byte code.
    pub const ERROR: u8 = 0x42;
    /// Set the output configuration: pairs of (data id, rate Hz).
    pub const SET_OUTPUT_CONFIGURATION: u8 = 0xC0;
    /// Its acknowledgement, echoing the configuration the device accepted.
    pub const SET_OUTPUT_CONFIGURATION_ACK: u8 = 0xC1;
}

/// The MTData2 items this crate reads and writes (precision bits cleared).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataId {
    /// 16-bit packet counter.
    PacketCounter = 0x1020,
    /// 32-bit sample time in units of 100 µs.
    SampleTimeFine = 0x1060,
    /// Orientation quaternion q0 (w), q1, q2, q3.
    Quaternion = 0x2010,
    /// Calibrated acceleration, m/s².
    Acceleration = 0x4020,
    /// Calibrated rate of turn, rad/s.
    RateOfTurn = 0x8020,
    /// Calibrated magnetic field, a.u.
    MagneticField = 0xC020,
}

impl DataId {
    /// The data id on the wire with precision `p` (counters ignore it).
    pub fn with(self, p: Precision) -> u16 {
        match self {
            DataId::PacketCounter | DataId::SampleTimeFine => self as u16,
            _ => self as u16 | p as u16,
        }
    }
}

/// How real numbers are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// IEEE float32 (4 bytes), the devices' default.
    Float32 = 0,
    /// Fixed point 12.20 (4 bytes, value · 2²⁰).
    Fp1220 = 1,
    /// Fixed point 16.32 (6 bytes: the 32-bit fraction, then the 16-bit integer part).
    Fp1632 = 2,
    /// IEEE float64 (8 bytes).
    Float64 = 3,
}

impl Precision {
    fn of(id: u16) -> Precision {
        match id & 3 {
            0 => Precision::Float32,
            1 => Precision::Fp1220,
            2 => Precision::Fp1632,
            _ => Precision::Float64,
        }
    }

    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Precision::Float32 | Precision::Fp1220 => 4,
            Precision::Fp1632 => 6,
            Precision::Float64 => 8,
        }
    }

    /// `f32`, `fp1220`, `fp1632`, `f64`.
    pub fn parse(s: &str) -> crate::Result<Precision> {
        match s {
            "f32" | "float32" => Ok(Precision::Float32),
            "fp1220" => Ok(Precision::Fp1220),
            "fp1632" => Ok(Precision::Fp1632),
            "f64" | "float64" => Ok(Precision::Float64),
            other => Err(crate::Error::Parameter(format!(
                "precision {other:?} is not known: use f32, fp1220, fp1632 or f64"
            ))),
        }
    }

    fn read(self, b: &[u8]) -> f64 {
        match self {
            Precision::Float32 => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Precision::Fp1220 => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64 / 1048576.0,
            Precision::Fp1632 => {
                let frac = u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as i64;
                let int = i16::from_be_bytes([b[4], b[5]]) as i64;
                ((int << 32) | frac) as f64 / 4294967296.0
            }
            Precision::Float64 => {
                f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
            }
        }
    }

    fn write(self, v: f32, out: &mut Vec<u8>) {
        match self {
            Precision::Float32 => out.extend_from_slice(&v.to_be_bytes()),
            Precision::Fp1220 => {
                let q = (v as f64 * 1048576.0)
                    .round()
                    .clamp(i32::MIN as f64, i32::MAX as f64);
                out.extend_from_slice(&(q as i32).to_be_bytes());
            }
            Precision::Fp1632 => {
                let q = (v as f64 * 4294967296.0)
                    .round()
                    .clamp(-(1i64 << 47) as f64, ((1i64 << 47) - 1) as f64)
                    as i64;
                out.extend_from_slice(&((q & 0xFFFF_FFFF) as u32).to_be_bytes());
                out.extend_from_slice(&((q >> 32) as i16).to_be_bytes());
            }
            Precision::Float64 => out.extend_from_slice(&(v as f64).to_be_bytes()),
        }
    }
}

/// The checksum byte of a message from its bus id on (preamble excluded, checksum not yet
/// appended).
pub fn checksum(after_preamble: &[u8]) -> u8 {
    let s = after_preamble.iter().fold(0u8, |a, &b| a.wrapping_add(b));
    0u8.wrapping_sub(s)
}

/// A whole message. Data longer than 65535 bytes is truncated by no caller here (the
/// encoders write at most a few hundred).
pub fn message(bid: u8, mid: u8, data: &[u8]) -> Vec<u8> {
    let mut m = Vec::with_capacity(data.len() + 7);
    m.extend_from_slice(&[PREAMBLE, bid, mid]);
    if data.len() < 0xFF {
        m.push(data.len() as u8);
    } else {
        m.push(0xFF);
        m.extend_from_slice(&(data.len() as u16).to_be_bytes());
    }
    m.extend_from_slice(data);
    let cs = checksum(&m[1..]);
    m.push(cs);
    m
}

/// GoToConfig.
pub fn go_to_config() -> Vec<u8> {
    message(BID_MASTER, mid::GO_TO_CONFIG, &[])
}

/// GoToMeasurement.
pub fn go_to_measurement() -> Vec<u8> {
    message(BID_MASTER, mid::GO_TO_MEASUREMENT, &[])
}

/// ReqDID.
pub fn req_device_id() -> Vec<u8> {
    message(BID_MASTER, mid::REQ_DID, &[])
}

/// SetOutputConfiguration with (data id, rate Hz) pairs; a rate of `0xFFFF` means "with
/// every packet" (the counters).
pub fn set_output_configuration(items: &[(u16, u16)]) -> Vec<u8> {
    let mut d = Vec::with_capacity(items.len() * 4);
    for (id, rate) in items {
        d.extend_from_slice(&id.to_be_bytes());
        d.extend_from_slice(&rate.to_be_bytes());
    }
    message(BID_MASTER, mid::SET_OUTPUT_CONFIGURATION, &d)
}

/// The messages that set a device to send packet counter, sample time, quaternion,
/// acceleration, rate of turn and magnetic field (float32) at `rate_hz`: GoToConfig,
/// SetOutputConfiguration, GoToMeasurement. The device answers each with an
/// acknowledgement, or with an Error message when it does not support the rate (MTi
/// devices accept divisors of their internal rate, e.g. 1–400 Hz; the magnetometer often
/// only up to 100 Hz).
pub fn configure(rate_hz: u32) -> crate::Result<Vec<u8>> {
    if !(1..=4000).contains(&rate_hz) {
        return Err(crate::Error::Parameter(format!(
            "output rate {rate_hz} Hz is out of range: 1–4000 Hz"
        )));
    }
    let r = rate_hz as u16;
    let f = Precision::Float32;
    let mut m = go_to_config();
    m.extend(set_output_configuration(&[
        (DataId::PacketCounter.with(f), 0xFFFF),
        (DataId::SampleTimeFine.with(f), 0xFFFF),
        (DataId::Quaternion.with(f), r),
        (DataId::Acceleration.with(f), r),
        (DataId::RateOfTurn.with(f), r),
        (DataId::MagneticField.with(f), r),
    ]));
    m.extend(go_to_measurement());
    Ok(m)
}

/// The MTData2 payload of `s` in precision `p`: only the fields it has.
pub fn mtdata2(s: &Sample, p: Precision) -> Vec<u8> {
    let mut d = Vec::with_capacity(96);
    if let Some(c) = s.counter {
        d.extend_from_slice(&DataId::PacketCounter.with(p).to_be_bytes());
        d.push(2);
        d.extend_from_slice(&((c % 65536) as u16).to_be_bytes());
    }
    if let Some(t) = s.time_s {
        let ticks = (t * 10_000.0).round().rem_euclid(4294967296.0) as u32;
        d.extend_from_slice(&DataId::SampleTimeFine.with(p).to_be_bytes());
        d.push(4);
        d.extend_from_slice(&ticks.to_be_bytes());
    }
    let mut put = |id: DataId, v: &[f32]| {
        d.extend_from_slice(&id.with(p).to_be_bytes());
        d.push((v.len() * p.size()) as u8);
        for &x in v {
            p.write(x, &mut d);
        }
    };
    if let Some(q) = s.quat {
        put(DataId::Quaternion, &q);
    }
    if let Some(a) = s.acc_mps2 {
        put(DataId::Acceleration, &a);
    }
    if let Some(g) = s.gyr_rads {
        put(DataId::RateOfTurn, &g);
    }
    if let Some(m) = s.mag {
        put(DataId::MagneticField, &m);
    }
    d
}

/// Whether a message plausibly starts at `i` of `b`: preamble, a bus id the protocol uses,
/// and (when it is there) a length within [`MAX_DATA_LEN`].
pub fn plausible_at(b: &[u8], i: usize) -> bool {
    header(&b[i.min(b.len())..]) != Header::Invalid
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Header {
    Invalid,
    NeedMore,
    /// (header length, data length)
    Ok(usize, usize),
}

fn header(b: &[u8]) -> Header {
    if b.is_empty() {
        return Header::NeedMore;
    }
    if b[0] != PREAMBLE {
        return Header::Invalid;
    }
    if b.len() < 2 {
        return Header::NeedMore;
    }
    if b[1] != BID_MASTER && !(1..=MAX_CHAIN_BID).contains(&b[1]) {
        return Header::Invalid;
    }
    if b.len() < 4 {
        return Header::NeedMore;
    }
    if b[3] != 0xFF {
        return Header::Ok(4, b[3] as usize);
    }
    if b.len() < 6 {
        return Header::NeedMore;
    }
    let len = u16::from_be_bytes([b[4], b[5]]) as usize;
    if len > MAX_DATA_LEN {
        Header::Invalid
    } else {
        Header::Ok(6, len)
    }
}

/// Whether a complete message with a valid checksum starts at `i` of `b`.
pub fn message_at(b: &[u8], i: usize) -> bool {
    i < b.len() && complete_at(&b[i..]).is_some()
}

/// A complete message with a valid checksum at the start of `b`: its length.
fn complete_at(b: &[u8]) -> Option<usize> {
    match header(b) {
        Header::Ok(h, n) if b.len() > h + n => {
            let total = h + n + 1;
            (checksum(&b[1..total - 1]) == b[total - 1]).then_some(total)
        }
        _ => None,
    }
}

/// Reads Xbus messages from a byte stream.
pub struct XbusDecoder {
    buf: Vec<u8>,
    /// The first byte of `buf` not yet read (bytes before it go at the end of `run`).
    pos: usize,
    /// Stream offset of `buf[0]`.
    offset: u64,
    stats: Stats,
    sensors: Vec<SensorInfo>,
    bids: Vec<u8>,
    counters: Vec<Counter>,
    events: Vec<Event>,
    /// Inside a run of skipped bytes (one resync per run).
    searching: bool,
    started: bool,
    /// [`Decoder::finish`] is running: no more bytes will come.
    at_end: bool,
}

impl Default for XbusDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl XbusDecoder {
    /// A decoder that has not seen a byte.
    pub fn new() -> XbusDecoder {
        XbusDecoder {
            buf: Vec::new(),
            pos: 0,
            offset: 0,
            stats: Stats::default(),
            sensors: Vec::new(),
            bids: Vec::new(),
            counters: Vec::new(),
            events: Vec::new(),
            searching: false,
            started: false,
            at_end: false,
        }
    }

    fn event(&mut self, kind: EventKind, offset: u64, message: String) {
        if self.events.len() < MAX_PENDING_EVENTS {
            self.events.push(Event {
                kind,
                offset,
                message,
            });
        }
    }

    fn sensor_of(&mut self, bid: u8) -> usize {
        if let Some(i) = self.bids.iter().position(|&b| b == bid) {
            return i;
        }
        self.bids.push(bid);
        self.sensors.push(SensorInfo {
            id: format!("bus-{bid:02X}"),
            rate_hz: None,
            device: Some(DEVICE.to_string()),
            mag_unit: "a.u.".to_string(),
        });
        self.counters.push(Counter::new(65536));
        self.bids.len() - 1
    }

    /// Skips `n` bytes that are not part of a message.
    fn skip(&mut self, n: usize) {
        if n == 0 {
            return;
        }
        if !self.searching && self.started {
            self.stats.resyncs += 1;
        }
        self.searching = true;
        self.stats.discarded_bytes += n as u64;
        self.pos += n;
    }

    /// Whether a complete message with a valid checksum starts in `b` after its first
    /// byte (and ends inside it).
    fn holds_message(b: &[u8]) -> bool {
        (1..b.len()).any(|q| b[q] == PREAMBLE && complete_at(&b[q..]).is_some())
    }

    /// Every decision below looks only at bytes that have arrived and waits until it can
    /// be made, so the result does not depend on how the stream was cut into chunks.
    fn run(&mut self, out: &mut Vec<Sample>) {
        loop {
            let rest = &self.buf[self.pos..];
            let Some(p) = rest.iter().position(|&b| b == PREAMBLE) else {
                let n = rest.len();
                self.skip(n);
                break;
            };
            self.skip(p);
            let rest = &self.buf[self.pos..];
            let (h, n) = match header(rest) {
                Header::Invalid => {
                    self.skip(1);
                    continue;
                }
                Header::NeedMore => {
                    // At the end, a start that cannot complete is not one if a message
                    // follows it.
                    if self.at_end && Self::holds_message(rest) {
                        self.skip(1);
                        continue;
                    }
                    break;
                }
                Header::Ok(h, n) => (h, n),
            };
            let total = h + n + 1;
            if rest.len() < total {
                if self.at_end && Self::holds_message(rest) {
                    self.skip(1);
                    continue;
                }
                break;
            }
            if checksum(&rest[1..total - 1]) != rest[total - 1] {
                // A damaged message is followed by the next message's start; a false
                // preamble (in garbage or in another message's data) usually is not, or
                // hides real messages in what it claimed. Skip the whole message in the
                // first case, one byte (and search on) in the second.
                let next = match header(&rest[total..]) {
                    Header::NeedMore if !self.at_end => break,
                    Header::Invalid => false,
                    _ => true,
                };
                let whole = next && !Self::holds_message(&rest[..total]);
                self.stats.checksum_errors += 1;
                let at = self.offset + self.pos as u64;
                if self.stats.checksum_errors <= 8 {
                    self.event(
                        EventKind::Error,
                        at,
                        format!("checksum error in the message at byte {at}"),
                    );
                }
                self.started = true;
                self.searching = false;
                self.skip(if whole { total } else { 1 });
                continue;
            }
            let (bid, mid) = (rest[1], rest[2]);
            let data: Vec<u8> = rest[h..h + n].to_vec();
            let at = self.offset + self.pos as u64;
            self.pos += total;
            self.searching = false;
            self.started = true;
            self.stats.messages += 1;
            self.handle(bid, mid, &data, at, out);
        }
        self.buf.drain(..self.pos);
        self.offset += self.pos as u64;
        self.pos = 0;
    }

    fn handle(&mut self, bid: u8, mid: u8, data: &[u8], at: u64, out: &mut Vec<Sample>) {
        match mid {
            mid::MT_DATA2 => self.mtdata2(bid, data, at, out),
            mid::DEVICE_ID if data.len() == 4 || data.len() == 8 => {
                let id: String = data.iter().map(|b| format!("{b:02X}")).collect();
                let s = self.sensor_of(bid);
                self.sensors[s].id = format!("0x{id}");
                self.event(
                    EventKind::DeviceId,
                    at,
                    format!("device 0x{id} on bus id {bid:02X}"),
                );
            }
            mid::GO_TO_CONFIG_ACK => {
                self.event(EventKind::Ack, at, "configuration mode".into());
            }
            mid::GO_TO_MEASUREMENT_ACK => {
                self.event(EventKind::Ack, at, "measurement mode".into());
            }
            mid::SET_OUTPUT_CONFIGURATION_ACK => {
                let items: Vec<String> = data
                    .chunks_exact(4)
                    .map(|c| {
                        let id = u16::from_be_bytes([c[0], c[1]]);
                        let rate = u16::from_be_bytes([c[2], c[3]]);
                        if rate == 0xFFFF {
                            format!("{id:04X}")
                        } else {
                            format!("{id:04X}@{rate} Hz")
                        }
                    })
                    .collect();
                let rate = data
                    .chunks_exact(4)
                    .map(|c| u16::from_be_bytes([c[2], c[3]]))
                    .filter(|&r| r != 0xFFFF && r != 0)
                    .max();
                if let Some(r) = rate {
                    let s = self.sensor_of(bid);
                    self.sensors[s].rate_hz = Some(r as f64);
                }
                self.event(
                    EventKind::Ack,
                    at,
                    format!("output configuration {}", items.join(" ")),
                );
            }
            mid::WAKE_UP => self.event(EventKind::Ack, at, "device woke up".into()),
            mid::ERROR => {
                let code = data.first().copied();
                let text = match code {
                    Some(0x03) => "invalid period (the output rate is not supported)",
                    Some(0x04) => "invalid message",
                    Some(0x1E) => "timer overflow",
                    Some(0x20) => "invalid baud rate",
                    Some(0x21) => "invalid parameter (e.g. an output rate the device cannot give)",
                    Some(0x28) => "device error",
                    _ => "error",
                };
                let code = code.map_or("none".to_string(), |c| format!("0x{c:02X}"));
                self.event(EventKind::Error, at, format!("device error {code}: {text}"));
            }
            _ => {}
        }
    }

    fn mtdata2(&mut self, bid: u8, d: &[u8], at: u64, out: &mut Vec<Sample>) {
        let sensor = self.sensor_of(bid);
        let mut s = Sample {
            sensor: sensor as u16,
            ..Sample::default()
        };
        let mut i = 0;
        let mut bad: Option<String> = None;
        while i < d.len() {
            if i + 3 > d.len() {
                bad = Some(format!("{} stray bytes after the last item", d.len() - i));
                break;
            }
            let id = u16::from_be_bytes([d[i], d[i + 1]]);
            let size = d[i + 2] as usize;
            let v = &d[(i + 3).min(d.len())..(i + 3 + size).min(d.len())];
            if v.len() != size {
                bad = Some(format!(
                    "item {id:04X} claims {size} bytes, {} left",
                    v.len()
                ));
                break;
            }
            i += 3 + size;
            let p = Precision::of(id);
            let vec = |k: usize| -> Option<Vec<f32>> {
                (size == k * p.size())
                    .then(|| v.chunks_exact(p.size()).map(|c| p.read(c) as f32).collect())
            };
            let ok = match id & 0xFFF0 {
                0x1020 if size == 2 => {
                    s.counter = Some(u16::from_be_bytes([v[0], v[1]]) as u64);
                    true
                }
                0x1060 if size == 4 => {
                    s.time_s = Some(u32::from_be_bytes([v[0], v[1], v[2], v[3]]) as f64 / 10_000.0);
                    true
                }
                0x2010 => vec(4)
                    .map(|q| s.quat = Some([q[0], q[1], q[2], q[3]]))
                    .is_some(),
                0x4020 => vec(3)
                    .map(|a| s.acc_mps2 = Some([a[0], a[1], a[2]]))
                    .is_some(),
                0x8020 => vec(3)
                    .map(|g| s.gyr_rads = Some([g[0], g[1], g[2]]))
                    .is_some(),
                0xC020 => vec(3).map(|m| s.mag = Some([m[0], m[1], m[2]])).is_some(),
                0x1020 | 0x1060 => false,
                _ => true, // an item this crate does not read
            };
            if !ok {
                bad = Some(format!(
                    "item {id:04X} has {size} bytes, which fits no value"
                ));
                break;
            }
        }
        if let Some(why) = bad {
            self.stats.malformed += 1;
            if self.stats.malformed <= 8 {
                self.event(EventKind::Error, at, format!("MTData2 at byte {at}: {why}"));
            }
            return;
        }
        emit(
            s,
            &mut self.counters[sensor],
            &self.sensors[sensor].id,
            at,
            &mut self.stats,
            &mut self.events,
            out,
        );
    }
}

impl Decoder for XbusDecoder {
    fn push(&mut self, bytes: &[u8], out: &mut Vec<Sample>) {
        self.stats.bytes += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        self.run(out);
    }

    fn finish(&mut self, out: &mut Vec<Sample>) {
        self.at_end = true;
        self.run(out);
        // What is left is an unfinished message that no complete message follows.
        if !self.buf.is_empty() {
            let n = self.buf.len();
            let at = self.offset;
            self.stats.truncated_bytes += n as u64;
            self.event(
                EventKind::Error,
                at,
                format!("the stream ended inside a message: {n} bytes from byte {at}"),
            );
            self.buf.clear();
            self.offset += n as u64;
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn sensors(&self) -> &[SensorInfo] {
        &self.sensors
    }

    fn drain_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }
}
