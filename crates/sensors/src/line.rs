//! The fewimu line protocol: text lines for DIY and microcontroller IMUs (the full
//! specification, with a firmware sketch, is in `docs/sensors.md`).
//!
//! ```text
//! #fewimu-line 1 rate_hz=100 format=csv sensors=lb,lf channels=counter,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z acc_unit=m/s^2 gyr_unit=rad/s checksum=xor
//! lb,0,8.225546,0.091094,5.899778,-0.003527,0.005281,0.000665*3F
//! {"s":"lf","n":0,"acc":[0.1,9.8,0.2],"gyr":[0,0,0.01]}*5A
//! ```
//!
//! * The header starts with `#fewimu-line 1` and has `key=value` fields separated by
//!   spaces: `rate_hz` (required), `format=csv|ndjson` (required), `sensors` (required:
//!   comma-separated ids of `[A-Za-z0-9_.-]`, at most 16), `channels` (required for CSV:
//!   the columns after the sensor id), `acc_unit=m/s^2|g`, `gyr_unit=rad/s|deg/s`,
//!   `mag_unit` (kept as given), `counter_mod` (the counter wraps there; default: never, a plain integer),
//!   `checksum=none|xor`, `device`. Unknown keys are ignored (a later version may add
//!   some); a second header replaces the first (the device restarted).
//! * Channels: `counter`, `time_s`, `acc_x acc_y acc_z`, `gyr_x gyr_y gyr_z`,
//!   `mag_x mag_y mag_z`, `quat_w quat_x quat_y quat_z`, each group complete.
//! * A CSV sample line is the sensor (id or 0-based index in `sensors`) and the channels'
//!   values; an empty group of fields means "not in this sample".
//! * An NDJSON sample line is one flat object: `s` (sensor id or index), `n` (counter),
//!   `t` (time, s), `acc`, `gyr`, `mag` (3 numbers), `q` (4 numbers).
//! * With `checksum=xor` every sample line ends with `*HH`: two hex digits, the XOR of
//!   every byte before the `*`.
//! * Other lines starting with `#` are comments. Lines end with `\n` (a `\r` before it is
//!   dropped).
//!
//! Numbers are parsed straight to `f32`, so a value printed as the shortest decimal that
//! round-trips (`f32`'s `Display`, JavaScript's `Math.fround(x).toString()`) decodes to
//! the same bits.

use crate::counter::{emit, Counter};
use crate::{Decoder, Event, EventKind, Sample, SensorInfo, Stats, MAX_PENDING_EVENTS};

/// What a header line starts with.
pub const MAGIC: &str = "#fewimu-line";
/// The protocol version this crate reads and writes.
pub const VERSION: u32 = 1;
/// Longest line accepted, bytes (the newline excluded). A longer one is skipped to its end.
pub const MAX_LINE: usize = 1024;
/// Most sensors one header may declare.
pub const MAX_SENSORS: usize = 16;
/// Standard gravity, for `acc_unit=g`.
pub const G_MPS2: f64 = 9.80665;

/// CSV or NDJSON sample lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated values in the header's channel order.
    Csv,
    /// One JSON object per line.
    Ndjson,
}

/// One column of a CSV sample line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// The packet counter.
    Counter,
    /// Sample time, s.
    TimeS,
    /// Acceleration axis 0–2.
    Acc(u8),
    /// Angular velocity axis 0–2.
    Gyr(u8),
    /// Magnetic field axis 0–2.
    Mag(u8),
    /// Quaternion component w, x, y, z (0–3).
    Quat(u8),
}

impl Channel {
    /// The channel named `s`.
    pub fn parse(s: &str) -> Option<Channel> {
        let axis = |c: &str| match c {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        Some(match s {
            "counter" => Channel::Counter,
            "time_s" => Channel::TimeS,
            "quat_w" => Channel::Quat(0),
            "quat_x" => Channel::Quat(1),
            "quat_y" => Channel::Quat(2),
            "quat_z" => Channel::Quat(3),
            _ => {
                let (group, a) = s.split_once('_')?;
                let a = axis(a)?;
                match group {
                    "acc" => Channel::Acc(a),
                    "gyr" => Channel::Gyr(a),
                    "mag" => Channel::Mag(a),
                    _ => return None,
                }
            }
        })
    }

    /// The channel's name.
    pub fn name(self) -> String {
        const XYZ: [&str; 3] = ["x", "y", "z"];
        const WXYZ: [&str; 4] = ["w", "x", "y", "z"];
        match self {
            Channel::Counter => "counter".into(),
            Channel::TimeS => "time_s".into(),
            Channel::Acc(a) => format!("acc_{}", XYZ[a as usize]),
            Channel::Gyr(a) => format!("gyr_{}", XYZ[a as usize]),
            Channel::Mag(a) => format!("mag_{}", XYZ[a as usize]),
            Channel::Quat(a) => format!("quat_{}", WXYZ[a as usize]),
        }
    }
}

/// A parsed header line.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// CSV or NDJSON.
    pub format: Format,
    /// The sensors' ids.
    pub sensors: Vec<String>,
    /// The CSV columns after the sensor (for NDJSON: informative only).
    pub channels: Vec<Channel>,
    /// Accelerations are in g (else m/s²).
    pub acc_in_g: bool,
    /// Angular velocities are in deg/s (else rad/s).
    pub gyr_in_deg: bool,
    /// The magnetometer's unit.
    pub mag_unit: String,
    /// Where the counter wraps (0: never, i.e. it is a plain integer).
    pub counter_mod: u64,
    /// Sample lines end with `*HH`.
    pub checksum: bool,
    /// The device's description.
    pub device: Option<String>,
}

impl Header {
    /// The header line (without the newline).
    pub fn to_line(&self) -> String {
        let mut s = format!(
            "{MAGIC} {VERSION} rate_hz={} format={} sensors={}",
            self.rate_hz,
            match self.format {
                Format::Csv => "csv",
                Format::Ndjson => "ndjson",
            },
            self.sensors.join(",")
        );
        if !self.channels.is_empty() {
            let c: Vec<String> = self.channels.iter().map(|c| c.name()).collect();
            s += &format!(" channels={}", c.join(","));
        }
        s += if self.acc_in_g {
            " acc_unit=g"
        } else {
            " acc_unit=m/s^2"
        };
        s += if self.gyr_in_deg {
            " gyr_unit=deg/s"
        } else {
            " gyr_unit=rad/s"
        };
        if !self.mag_unit.is_empty() {
            s += &format!(" mag_unit={}", self.mag_unit);
        }
        if self.counter_mod != 0 {
            s += &format!(" counter_mod={}", self.counter_mod);
        }
        s += if self.checksum {
            " checksum=xor"
        } else {
            " checksum=none"
        };
        if let Some(d) = &self.device {
            s += &format!(" device={d}");
        }
        s
    }

    /// Parses a header line (without the newline).
    pub fn parse(line: &str) -> Result<Header, String> {
        let mut words = line.split_ascii_whitespace();
        if words.next() != Some(MAGIC) {
            return Err(format!("a header starts with {MAGIC}"));
        }
        match words.next().map(str::parse::<u32>) {
            Some(Ok(VERSION)) => {}
            Some(Ok(v)) => {
                return Err(format!(
                    "version {v} is not supported (this reader knows {VERSION})"
                ))
            }
            _ => {
                return Err(format!(
                    "{MAGIC} must be followed by the version, {VERSION}"
                ))
            }
        }
        let mut h = Header {
            rate_hz: 0.0,
            format: Format::Csv,
            sensors: Vec::new(),
            channels: Vec::new(),
            acc_in_g: false,
            gyr_in_deg: false,
            mag_unit: "a.u.".into(),
            counter_mod: 0,
            checksum: false,
            device: None,
        };
        let (mut rate, mut format) = (false, false);
        let mut seen: Vec<&str> = Vec::new();
        for w in words {
            let Some((k, v)) = w.split_once('=') else {
                return Err(format!("{w:?} is not key=value"));
            };
            if seen.contains(&k) {
                return Err(format!("{k} is given twice"));
            }
            seen.push(k);
            match k {
                "rate_hz" => {
                    h.rate_hz = v
                        .parse::<f64>()
                        .ok()
                        .filter(|r| r.is_finite() && *r > 0.0 && *r <= 100_000.0)
                        .ok_or_else(|| format!("rate_hz={v} is not a rate in (0, 100000] Hz"))?;
                    rate = true;
                }
                "format" => {
                    h.format = match v {
                        "csv" => Format::Csv,
                        "ndjson" => Format::Ndjson,
                        _ => return Err(format!("format={v}: use csv or ndjson")),
                    };
                    format = true;
                }
                "sensors" => {
                    for id in v.split(',') {
                        if !valid_id(id) {
                            return Err(format!("sensor id {id:?}: use 1–32 of A–Z a–z 0–9 _ . -"));
                        }
                        if h.sensors.iter().any(|s| s == id) {
                            return Err(format!("sensor id {id:?} is declared twice"));
                        }
                        h.sensors.push(id.to_string());
                    }
                    if h.sensors.len() > MAX_SENSORS {
                        return Err(format!(
                            "{} sensors declared, at most {MAX_SENSORS}",
                            h.sensors.len()
                        ));
                    }
                }
                "channels" => {
                    for c in v.split(',') {
                        let ch = Channel::parse(c)
                            .ok_or_else(|| format!("channel {c:?} is not known"))?;
                        if h.channels.contains(&ch) {
                            return Err(format!("channel {c} is declared twice"));
                        }
                        h.channels.push(ch);
                    }
                    for (group, n, f) in [
                        ("acc", 3, Channel::Acc as fn(u8) -> Channel),
                        ("gyr", 3, Channel::Gyr),
                        ("mag", 3, Channel::Mag),
                        ("quat", 4, Channel::Quat),
                    ] {
                        let have = (0..n).filter(|&a| h.channels.contains(&f(a))).count();
                        if have != 0 && have != n as usize {
                            return Err(format!(
                                "channels: {group} has {have} of its {n} components"
                            ));
                        }
                    }
                }
                "acc_unit" => {
                    h.acc_in_g = match v {
                        "m/s^2" | "m/s2" => false,
                        "g" => true,
                        _ => return Err(format!("acc_unit={v}: use m/s^2 or g")),
                    }
                }
                "gyr_unit" => {
                    h.gyr_in_deg = match v {
                        "rad/s" => false,
                        "deg/s" | "dps" => true,
                        _ => return Err(format!("gyr_unit={v}: use rad/s or deg/s")),
                    }
                }
                "mag_unit" => h.mag_unit = v.to_string(),
                "counter_mod" => {
                    h.counter_mod = v
                        .parse::<u64>()
                        .ok()
                        .filter(|&m| m >= 2)
                        .ok_or_else(|| format!("counter_mod={v} is not an integer ≥ 2"))?
                }
                "checksum" => {
                    h.checksum = match v {
                        "none" => false,
                        "xor" => true,
                        _ => return Err(format!("checksum={v}: use none or xor")),
                    }
                }
                "device" => h.device = Some(v.to_string()),
                _ => {}
            }
        }
        if !rate {
            return Err("the header has no rate_hz".into());
        }
        if !format {
            return Err("the header has no format".into());
        }
        if h.sensors.is_empty() {
            return Err("the header declares no sensors".into());
        }
        if h.format == Format::Csv && h.channels.is_empty() {
            return Err("a CSV header needs channels".into());
        }
        Ok(h)
    }
}

/// Whether `id` can name a sensor: 1–32 of `A–Z a–z 0–9 _ . -`.
pub fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 32
        && id
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"_.-".contains(&b))
}

/// XOR of `bytes`, the line checksum.
pub fn xor(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |a, &b| a ^ b)
}

/// Reads line-protocol lines from a byte stream.
pub struct LineDecoder {
    buf: Vec<u8>,
    offset: u64,
    /// Skipping the rest of an over-long line.
    skipping: bool,
    line_no: u64,
    header: Option<Header>,
    /// Decoder sensor index of each header sensor.
    map: Vec<usize>,
    sensors: Vec<SensorInfo>,
    counters: Vec<Counter>,
    stats: Stats,
    events: Vec<Event>,
    errors_reported: u32,
}

impl Default for LineDecoder {
    fn default() -> Self {
        Self::new()
    }
}

/// How a line failed.
enum Bad {
    /// Not text: garbage on the wire.
    Garbage,
    /// A checksum mismatch.
    Checksum,
    /// Text that breaks the protocol.
    Malformed(String),
}

impl LineDecoder {
    /// A decoder that has not seen a byte.
    pub fn new() -> LineDecoder {
        LineDecoder {
            buf: Vec::new(),
            offset: 0,
            skipping: false,
            line_no: 0,
            header: None,
            map: Vec::new(),
            sensors: Vec::new(),
            counters: Vec::new(),
            stats: Stats::default(),
            events: Vec::new(),
            errors_reported: 0,
        }
    }

    /// The header in force.
    pub fn header(&self) -> Option<&Header> {
        self.header.as_ref()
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

    fn error(&mut self, offset: u64, message: String) {
        if self.errors_reported < 16 {
            self.errors_reported += 1;
            self.event(EventKind::Error, offset, message);
        }
    }

    fn overlong(&mut self, no: u64, at: u64) {
        self.error(
            at,
            format!("line {no} at byte {at}: longer than {MAX_LINE} bytes, skipped"),
        );
    }

    fn run(&mut self, out: &mut Vec<Sample>) {
        let mut start = 0;
        while let Some(nl) = self.buf[start..].iter().position(|&b| b == b'\n') {
            let end = start + nl;
            let at = self.offset + start as u64;
            self.line_no += 1;
            if self.skipping {
                self.skipping = false;
                self.stats.discarded_bytes += (end + 1 - start) as u64;
            } else {
                let line = std::mem::take(&mut self.buf);
                self.line(&line[start..end], at, out);
                self.buf = line;
            }
            start = end + 1;
        }
        self.buf.drain(..start);
        self.offset += start as u64;
        if self.buf.len() > MAX_LINE {
            // No newline within the limit: garbage, or a line too long to be ours.
            if !self.skipping {
                self.stats.resyncs += 1;
                let (no, at) = (self.line_no + 1, self.offset);
                self.overlong(no, at);
            }
            self.skipping = true;
            self.stats.discarded_bytes += self.buf.len() as u64;
            self.offset += self.buf.len() as u64;
            self.buf.clear();
        }
    }

    fn line(&mut self, raw: &[u8], at: u64, out: &mut Vec<Sample>) {
        let n = raw.len() as u64 + 1;
        if raw.len() > MAX_LINE {
            // The same as when the line arrives in pieces (see `run`).
            self.stats.resyncs += 1;
            self.stats.discarded_bytes += n;
            self.overlong(self.line_no, at);
            return;
        }
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if raw.iter().all(|b| b.is_ascii_whitespace()) {
            return;
        }
        match self.parse_line(raw, at, out) {
            Ok(()) => self.stats.messages += 1,
            Err(bad) => {
                self.stats.discarded_bytes += n;
                let no = self.line_no;
                match bad {
                    Bad::Garbage => {
                        self.stats.resyncs += 1;
                    }
                    Bad::Checksum => {
                        self.stats.checksum_errors += 1;
                        self.error(at, format!("line {no} at byte {at}: checksum error"));
                    }
                    Bad::Malformed(why) => {
                        self.stats.malformed += 1;
                        self.error(at, format!("line {no} at byte {at}: {why}"));
                    }
                }
            }
        }
    }

    fn parse_line(&mut self, raw: &[u8], at: u64, out: &mut Vec<Sample>) -> Result<(), Bad> {
        if raw
            .iter()
            .any(|&b| !(b == b'\t' || (0x20..0x7F).contains(&b)))
        {
            return Err(Bad::Garbage);
        }
        // Checked above: printable ASCII.
        let text = std::str::from_utf8(raw).map_err(|_| Bad::Garbage)?;
        if text.starts_with(MAGIC) {
            let h = Header::parse(text).map_err(|e| Bad::Malformed(format!("header: {e}")))?;
            self.set_header(h, text, at);
            return Ok(());
        }
        if text.starts_with('#') {
            return Ok(()); // a comment
        }
        let Some(h) = &self.header else {
            return Err(Bad::Malformed("a sample line before any header".into()));
        };
        let body = if h.checksum {
            let Some(star) = text.rfind('*') else {
                return Err(Bad::Malformed("no *HH checksum".into()));
            };
            let hex = &text[star + 1..];
            let want = (hex.len() == 2 && hex.bytes().all(|b| b.is_ascii_hexdigit()))
                .then(|| u8::from_str_radix(hex, 16).ok())
                .flatten()
                .ok_or_else(|| Bad::Malformed(format!("checksum {hex:?} is not two hex digits")))?;
            if xor(&raw[..star]) != want {
                return Err(Bad::Checksum);
            }
            &text[..star]
        } else {
            text
        };
        let mut s = match h.format {
            Format::Csv => self.csv(body)?,
            Format::Ndjson => self.ndjson(body)?,
        };
        let h = self.header.as_ref().expect("checked");
        if h.acc_in_g {
            if let Some(a) = &mut s.acc_mps2 {
                for v in a {
                    *v = (*v as f64 * G_MPS2) as f32;
                }
            }
        }
        if h.gyr_in_deg {
            if let Some(g) = &mut s.gyr_rads {
                for v in g {
                    *v = (*v as f64).to_radians() as f32;
                }
            }
        }
        let sensor = s.sensor as usize;
        if let Some(c) = s.counter {
            if h.counter_mod != 0 && c >= h.counter_mod {
                return Err(Bad::Malformed(format!(
                    "counter {c} ≥ counter_mod {}",
                    h.counter_mod
                )));
            }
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
        Ok(())
    }

    fn set_header(&mut self, h: Header, text: &str, at: u64) {
        self.map.clear();
        for id in &h.sensors {
            let i = match self.sensors.iter().position(|s| &s.id == id) {
                Some(i) => i,
                None => {
                    self.sensors.push(SensorInfo {
                        id: id.clone(),
                        ..SensorInfo::default()
                    });
                    self.counters.push(Counter::new(h.counter_mod));
                    self.sensors.len() - 1
                }
            };
            self.sensors[i].rate_hz = Some(h.rate_hz);
            self.sensors[i].device = h.device.clone();
            self.sensors[i].mag_unit = h.mag_unit.clone();
            // A new header is a new session of the device: its counter starts afresh.
            self.counters[i] = Counter::new(h.counter_mod);
            self.map.push(i);
        }
        self.header = Some(h);
        self.event(EventKind::Header, at, text.to_string());
    }

    fn sensor(&self, field: &str) -> Result<u16, Bad> {
        let h = self.header.as_ref().expect("a header");
        let k = match h.sensors.iter().position(|s| s == field) {
            Some(k) => k,
            None => match field.parse::<usize>() {
                Ok(k) if k < h.sensors.len() => k,
                _ => {
                    return Err(Bad::Malformed(format!(
                        "sensor {field:?} is not in the header ({})",
                        h.sensors.join(",")
                    )))
                }
            },
        };
        Ok(self.map[k] as u16)
    }

    fn csv(&self, body: &str) -> Result<Sample, Bad> {
        let h = self.header.as_ref().expect("a header");
        let mut fields = body.split(',');
        let sensor = self.sensor(fields.next().unwrap_or("").trim())?;
        let values: Vec<&str> = fields.map(str::trim).collect();
        if values.len() != h.channels.len() {
            return Err(Bad::Malformed(format!(
                "{} values, the header has {} channels",
                values.len(),
                h.channels.len()
            )));
        }
        let mut s = Sample {
            sensor,
            ..Sample::default()
        };
        let (mut acc, mut gyr, mut mag, mut quat) = ([None; 3], [None; 3], [None; 3], [None; 4]);
        for (c, v) in h.channels.iter().zip(&values) {
            if v.is_empty() {
                continue;
            }
            match c {
                Channel::Counter => {
                    s.counter = Some(v.parse::<u64>().map_err(|_| {
                        Bad::Malformed(format!("counter {v:?} is not a non-negative integer"))
                    })?)
                }
                Channel::TimeS => s.time_s = Some(number::<f64>(c, v)?),
                Channel::Acc(a) => acc[*a as usize] = Some(number::<f32>(c, v)?),
                Channel::Gyr(a) => gyr[*a as usize] = Some(number::<f32>(c, v)?),
                Channel::Mag(a) => mag[*a as usize] = Some(number::<f32>(c, v)?),
                Channel::Quat(a) => quat[*a as usize] = Some(number::<f32>(c, v)?),
            }
        }
        s.acc_mps2 = group("acc", &acc, h)?;
        s.gyr_rads = group("gyr", &gyr, h)?;
        s.mag = group("mag", &mag, h)?;
        s.quat = group("quat", &quat, h)?;
        Ok(s)
    }

    fn ndjson(&self, body: &str) -> Result<Sample, Bad> {
        let fields = flat_object(body).map_err(Bad::Malformed)?;
        let mut s = Sample::default();
        let mut sensor = None;
        for (k, v) in fields {
            match (k, v) {
                ("s", Value::Text(t)) => sensor = Some(self.sensor(t)?),
                ("s", Value::Numbers(n)) if n.len() == 1 => sensor = Some(self.sensor(n[0])?),
                ("n", Value::Numbers(n)) if n.len() == 1 => {
                    s.counter = Some(n[0].parse::<u64>().map_err(|_| {
                        Bad::Malformed(format!("n {:?} is not a non-negative integer", n[0]))
                    })?)
                }
                ("t", Value::Numbers(n)) if n.len() == 1 => {
                    s.time_s = Some(number::<f64>(&Channel::TimeS, n[0])?)
                }
                ("acc", Value::Numbers(n)) => s.acc_mps2 = Some(array::<3>("acc", &n)?),
                ("gyr", Value::Numbers(n)) => s.gyr_rads = Some(array::<3>("gyr", &n)?),
                ("mag", Value::Numbers(n)) => s.mag = Some(array::<3>("mag", &n)?),
                ("q", Value::Numbers(n)) => s.quat = Some(array::<4>("q", &n)?),
                ("s" | "n" | "t" | "acc" | "gyr" | "mag" | "q", _) => {
                    return Err(Bad::Malformed(format!("{k:?} has the wrong type")))
                }
                _ => {} // a key a later version may add
            }
        }
        s.sensor = sensor.ok_or_else(|| Bad::Malformed("no \"s\" (sensor)".into()))?;
        Ok(s)
    }
}

fn number<T: std::str::FromStr + Copy + Into<f64>>(c: &Channel, v: &str) -> Result<T, Bad> {
    let x: T = v
        .parse()
        .map_err(|_| Bad::Malformed(format!("{} {v:?} is not a number", c.name())))?;
    if !x.into().is_finite() {
        return Err(Bad::Malformed(format!("{} {v:?} is not finite", c.name())));
    }
    Ok(x)
}

fn array<const N: usize>(key: &str, v: &[&str]) -> Result<[f32; N], Bad> {
    if v.len() != N {
        return Err(Bad::Malformed(format!(
            "{key} has {} numbers, not {N}",
            v.len()
        )));
    }
    let mut a = [0.0; N];
    for (x, s) in a.iter_mut().zip(v) {
        *x = s
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| Bad::Malformed(format!("{key}: {s:?} is not a finite number")))?;
    }
    Ok(a)
}

fn group<const N: usize>(
    name: &str,
    v: &[Option<f32>; N],
    h: &Header,
) -> Result<Option<[f32; N]>, Bad> {
    let have = v.iter().filter(|x| x.is_some()).count();
    if have == 0 {
        return Ok(None);
    }
    if have != N {
        let _ = h;
        return Err(Bad::Malformed(format!(
            "{name} has {have} of its {N} values"
        )));
    }
    let mut a = [0.0; N];
    for (x, y) in a.iter_mut().zip(v) {
        *x = y.expect("counted");
    }
    Ok(Some(a))
}

enum Value<'a> {
    Text(&'a str),
    /// One number, or an array of them, as their text.
    Numbers(Vec<&'a str>),
}

/// A flat JSON object of strings (no escapes), numbers and arrays of numbers: what the
/// protocol's NDJSON lines hold. Numbers stay text so that they parse straight to `f32`.
fn flat_object(s: &str) -> Result<Vec<(&str, Value<'_>)>, String> {
    let s = s.trim();
    let inner = s
        .strip_prefix('{')
        .and_then(|r| r.strip_suffix('}'))
        .ok_or("an NDJSON line is one {…} object")?;
    let mut out = Vec::new();
    let mut rest = inner.trim_start();
    while !rest.is_empty() {
        let r = rest.strip_prefix('"').ok_or("a key must be a \"string\"")?;
        let q = r.find('"').ok_or("unterminated key")?;
        let key = &r[..q];
        let r = r[q + 1..]
            .trim_start()
            .strip_prefix(':')
            .ok_or("a key must be followed by :")?
            .trim_start();
        let (value, r) = if let Some(r) = r.strip_prefix('"') {
            let q = r.find('"').ok_or("unterminated string")?;
            if r[..q].contains('\\') {
                return Err("escapes in strings are not supported".into());
            }
            (Value::Text(&r[..q]), &r[q + 1..])
        } else if let Some(r) = r.strip_prefix('[') {
            let q = r.find(']').ok_or("unterminated array")?;
            let items: Vec<&str> = r[..q]
                .split(',')
                .map(str::trim)
                .filter(|x| !x.is_empty())
                .collect();
            (Value::Numbers(items), &r[q + 1..])
        } else {
            let q = r.find([',', '}']).unwrap_or(r.len());
            let v = r[..q].trim();
            if v.is_empty() || v.starts_with(['{', 't', 'f', 'n']) {
                return Err(format!(
                    "{key:?}: only strings, numbers and arrays of numbers are read"
                ));
            }
            (Value::Numbers(vec![v]), &r[q..])
        };
        out.push((key, value));
        let r = r.trim_start();
        rest = match r.strip_prefix(',') {
            Some(r) => r.trim_start(),
            None if r.is_empty() => r,
            None => {
                return Err(format!(
                    "unexpected {:?} after {key:?}",
                    r.chars().next().unwrap_or(' ')
                ))
            }
        };
    }
    Ok(out)
}

impl Decoder for LineDecoder {
    fn push(&mut self, bytes: &[u8], out: &mut Vec<Sample>) {
        self.stats.bytes += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        self.run(out);
    }

    fn finish(&mut self, out: &mut Vec<Sample>) {
        self.run(out);
        if self.skipping {
            self.stats.discarded_bytes += self.buf.len() as u64;
        } else if !self.buf.is_empty() {
            // A last line without its newline: a line is complete only with one (a sample
            // cut off mid-number would decode to a wrong value), so it is truncated.
            self.stats.truncated_bytes += self.buf.len() as u64;
            let at = self.offset;
            let n = self.buf.len();
            self.error(
                at,
                format!("the stream ended inside a line: {n} bytes from byte {at}"),
            );
        }
        let _ = out;
        self.offset += self.buf.len() as u64;
        self.buf.clear();
        self.skipping = false;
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
