//! The decoders on hand-made bytes (the oracle is the Xbus specification and the line
//! protocol's text, written out here, not the crate's encoder), and the encoders' faults.

use fewimu_sensors::encode::{encode, interleave, Faults, Options};
use fewimu_sensors::line::{Format, LineDecoder};
use fewimu_sensors::xbus::{self, Precision, XbusDecoder};
use fewimu_sensors::{decode_all, AutoDecoder, Decoder, EventKind, Protocol, Sample, SensorInfo};

/// An MTData2 message written byte by byte from the Xbus specification: packet counter
/// 0x0102, sample time fine 12345 (1.2345 s), acceleration (1.0, -2.5, 9.75) float32.
fn hand_message() -> Vec<u8> {
    let mut data = vec![0x10, 0x20, 0x02, 0x01, 0x02];
    data.extend([0x10, 0x60, 0x04, 0x00, 0x00, 0x30, 0x39]);
    data.extend([0x40, 0x20, 0x0C]);
    data.extend([0x3F, 0x80, 0x00, 0x00]); // 1.0
    data.extend([0xC0, 0x20, 0x00, 0x00]); // -2.5
    data.extend([0x41, 0x1C, 0x00, 0x00]); // 9.75
    let mut m = vec![0xFA, 0xFF, 0x36, data.len() as u8];
    m.extend(&data);
    let sum: u32 = m[1..].iter().map(|&b| b as u32).sum();
    m.push(((256 - sum % 256) % 256) as u8);
    m
}

fn decode_chunks(d: &mut dyn Decoder, bytes: &[u8], sizes: &[usize]) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut k = 0;
    while i < bytes.len() {
        let n = sizes[k % sizes.len()].max(1).min(bytes.len() - i);
        d.push(&bytes[i..i + n], &mut out);
        i += n;
        k += 1;
    }
    d.finish(&mut out);
    out
}

#[test]
fn xbus_reads_a_message_written_from_the_specification() {
    let m = hand_message();
    assert_eq!(
        xbus::message(0xFF, 0x36, &m[4..m.len() - 1]),
        m,
        "the crate frames it identically"
    );
    let (s, sensors, st) = decode_all(Protocol::Xbus, &m);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].counter, Some(0x0102));
    assert_eq!(s[0].time_s, Some(1.2345));
    assert_eq!(s[0].acc_mps2, Some([1.0, -2.5, 9.75]));
    assert_eq!(s[0].gyr_rads, None);
    assert_eq!(sensors[0].id, "bus-FF");
    assert_eq!(
        (
            st.messages,
            st.checksum_errors,
            st.resyncs,
            st.discarded_bytes
        ),
        (1, 0, 0, 0)
    );
}

#[test]
fn xbus_split_at_every_byte_and_after_garbage() {
    let m = hand_message();
    let mut stream = b"\x00\x13garbage".to_vec();
    stream.extend(&m);
    stream.extend([0x01, 0x02, 0x03]);
    stream.extend(&m);
    for cut in 0..stream.len() {
        let mut d = XbusDecoder::new();
        let mut out = Vec::new();
        d.push(&stream[..cut], &mut out);
        d.push(&stream[cut..], &mut out);
        d.finish(&mut out);
        assert_eq!(out.len(), 2, "cut at {cut}");
        let st = d.stats();
        assert_eq!(st.discarded_bytes, 12, "cut at {cut}");
        assert_eq!(
            st.resyncs, 1,
            "leading bytes are not a resync, the 3 between are (cut {cut})"
        );
        // Same counter twice: the second is a restart, not 65535 dropped packets.
        assert_eq!(st.dropped_packets, 0);
    }
}

#[test]
fn xbus_checksum_errors_extended_length_and_precisions() {
    let mut bad = hand_message();
    let n = bad.len();
    bad[n - 2] ^= 0x10;
    let mut stream = bad.clone();
    stream.extend(hand_message());
    let (s, _, st) = decode_all(Protocol::Xbus, &stream);
    assert_eq!((s.len(), st.checksum_errors, st.resyncs), (1, 1, 1));
    assert_eq!(
        st.discarded_bytes as usize,
        bad.len(),
        "the damaged message is skipped whole"
    );

    // Extended length: 300 bytes of an item the decoder does not read, then acceleration.
    let mut data = vec![0x08, 0x10, 0xFF];
    data.extend(vec![0u8; 255]);
    data.extend([0x40, 0x23, 24]);
    for v in [0.5f64, -0.25, 9.81] {
        data.extend(v.to_be_bytes());
    }
    let m = xbus::message(0xFF, 0x36, &data);
    assert_eq!(m[3], 0xFF);
    assert_eq!(u16::from_be_bytes([m[4], m[5]]) as usize, data.len());
    let (s, _, st) = decode_all(Protocol::Xbus, &m);
    assert_eq!(st.malformed, 0);
    assert_eq!(s[0].acc_mps2, Some([0.5, -0.25, 9.81f64 as f32]));

    // Fixed point: 12.20 of -1.5 is -1572864 = 0xFFE80000; 16.32 of 2.75 is fraction
    // 0xC0000000, integer 2.
    let mut data = vec![0x80, 0x21, 12];
    for _ in 0..3 {
        data.extend([0xFF, 0xE8, 0x00, 0x00]);
    }
    data.extend([0xC0, 0x22, 18]);
    for _ in 0..3 {
        data.extend([0xC0, 0x00, 0x00, 0x00, 0x00, 0x02]);
    }
    let (s, _, _) = decode_all(Protocol::Xbus, &xbus::message(0xFF, 0x36, &data));
    assert_eq!(s[0].gyr_rads, Some([-1.5; 3]));
    assert_eq!(s[0].mag, Some([2.75; 3]));

    // The encoder's precisions round-trip where the format is exact.
    for p in [
        Precision::Float32,
        Precision::Fp1220,
        Precision::Fp1632,
        Precision::Float64,
    ] {
        let x = Sample {
            acc_mps2: Some([1.5, -9.75, 0.125]),
            quat: Some([1.0, 0.0, -0.5, 0.25]),
            ..Sample::default()
        };
        let (s, _, _) = decode_all(
            Protocol::Xbus,
            &xbus::message(0xFF, 0x36, &xbus::mtdata2(&x, p)),
        );
        assert_eq!(s[0].acc_mps2, x.acc_mps2, "{p:?}");
        assert_eq!(s[0].quat, x.quat, "{p:?}");
    }
}

#[test]
fn xbus_malformed_items_config_acks_errors_and_device_ids() {
    // Acceleration with 8 bytes: malformed, counted, no sample.
    let m = xbus::message(0xFF, 0x36, &[0x40, 0x20, 8, 0, 0, 0, 0, 0, 0, 0, 0]);
    let mut d = XbusDecoder::new();
    let mut out = Vec::new();
    d.push(&m, &mut out);
    assert!(out.is_empty());
    assert_eq!(d.stats().malformed, 1);
    let e = d.drain_events();
    assert!(e[0].message.contains("item 4020 has 8 bytes"), "{e:?}");

    let cfg = xbus::configure(100).unwrap();
    // GoToConfig, SetOutputConfiguration (6 items × 4 bytes), GoToMeasurement.
    assert_eq!(&cfg[..5], &[0xFA, 0xFF, 0x30, 0x00, 0xD1]);
    assert_eq!(&cfg[5..9], &[0xFA, 0xFF, 0xC0, 24]);
    assert_eq!(&cfg[9..13], &[0x10, 0x20, 0xFF, 0xFF]);
    assert_eq!(&cfg[cfg.len() - 5..], &[0xFA, 0xFF, 0x10, 0x00, 0xF1]);
    assert!(xbus::configure(0).is_err());

    // A device's answers.
    let mut answers = xbus::message(0xFF, 0x31, &[]);
    answers.extend(xbus::message(0xFF, 0xC1, &[0x40, 0x20, 0x00, 0x64]));
    answers.extend(xbus::message(0xFF, 0x42, &[0x21]));
    answers.extend(xbus::message(0xFF, 0x01, &[0x00, 0xB4, 0x01, 0x23]));
    answers.extend(xbus::message(0xFF, 0x11, &[]));
    d.push(&answers, &mut out);
    let e = d.drain_events();
    let kinds: Vec<EventKind> = e.iter().map(|e| e.kind).collect();
    assert_eq!(
        kinds,
        [
            EventKind::Ack,
            EventKind::Ack,
            EventKind::Error,
            EventKind::DeviceId,
            EventKind::Ack
        ]
    );
    assert!(e[1].message.contains("4020@100 Hz"), "{}", e[1].message);
    assert!(e[2].message.contains("0x21"), "{}", e[2].message);
    assert_eq!(d.sensors()[0].id, "0x00B40123");
    assert_eq!(d.sensors()[0].rate_hz, Some(100.0));
}

#[test]
fn xbus_truncated_stream_and_false_preamble() {
    let m = hand_message();
    let mut d = XbusDecoder::new();
    let mut out = Vec::new();
    d.push(&m[..m.len() - 3], &mut out);
    d.finish(&mut out);
    assert!(out.is_empty());
    assert_eq!(d.stats().truncated_bytes as usize, m.len() - 3);
    assert!(d.drain_events()[0]
        .message
        .contains("ended inside a message"));

    // A false preamble announcing a long message holds the real one behind it back until
    // its claimed bytes have arrived (or the stream ends); then it fails its checksum and
    // the real message is decoded: late, never lost.
    let mut s = vec![0xFA, 0x01, 0x36, 0xFF, 0x07, 0x00];
    s.extend(&m);
    let mut d = XbusDecoder::new();
    let mut out = Vec::new();
    d.push(&s, &mut out);
    assert_eq!(out.len(), 0, "waiting for the 1792 bytes claimed");
    d.finish(&mut out);
    assert_eq!(out.len(), 1, "the end of the stream decides");
    let mut d = XbusDecoder::new();
    let mut out = Vec::new();
    d.push(&s, &mut out);
    for _ in 0..60 {
        d.push(&m, &mut out);
    }
    assert_eq!(out.len(), 61, "once the claimed bytes are there");
    assert_eq!(d.stats().checksum_errors, 1);
}

/// Decoding the same bytes in one chunk, byte by byte and in odd pieces gives the same
/// samples, counts and events: on streams made to confuse a decoder.
#[test]
fn decoders_do_not_depend_on_how_the_stream_is_cut() {
    let m = hand_message();
    let goto_config = xbus::go_to_config(); // FA FF 30 00 D1
    let mut streams: Vec<(Protocol, Vec<u8>)> = Vec::new();
    // A false header whose claimed bytes hold a complete message, then a message.
    let mut a = vec![0xFA, 0xFF, 0x00, 0x08];
    a.extend(&goto_config);
    a.extend([1, 2, 3, 4]);
    a.extend(&m);
    streams.push((Protocol::Xbus, a));
    // A genuine message whose data holds a complete message (GoToConfig inside floats).
    let mut data = vec![0x40, 0x20, 12];
    data.extend(&goto_config);
    data.extend([0x3F, 0x80, 0x00, 0x00, 0x00, 0x00, 0x00]);
    let mut b = xbus::message(0xFF, 0x36, &data);
    b.extend(&m);
    b.extend(&m[..7]);
    streams.push((Protocol::Xbus, b));
    // A damaged message followed by garbage holding FA bytes, then messages.
    let mut c = m.clone();
    c[10] ^= 4;
    c.extend([0xFA, 0x02, 0x36, 0x10, 0xFA, 0xFF]);
    c.extend(&m);
    c.extend(&m);
    streams.push((Protocol::Xbus, c));
    // Lines: an over-long line, CRLF, a header later, garbage.
    let mut l =
        b"#fewimu-line 1 rate_hz=10 format=csv sensors=a channels=counter,acc_x,acc_y,acc_z\r\n"
            .to_vec();
    l.extend(b"a,1,0,0,9.8\r\n");
    l.extend(vec![b'5'; 1100]);
    l.extend(b"\na,2,0,0,9.8\n");
    l.extend([0xFF, 0xFE, b'\n']);
    l.extend(b"a,4,0,0,9.8\n#fewimu-line 1 rate_hz=10 format=csv sensors=a channels=counter,acc_x,acc_y,acc_z\na,0,1,1,1\na,1,1");
    streams.push((Protocol::Line, l));
    for (k, (p, bytes)) in streams.iter().enumerate() {
        let run = |sizes: &[usize]| {
            let mut d = fewimu_sensors::decoder(*p);
            let mut out = Vec::new();
            let mut events = Vec::new();
            let mut i = 0;
            let mut j = 0;
            while i < bytes.len() {
                let n = sizes[j % sizes.len()].min(bytes.len() - i);
                d.push(&bytes[i..i + n], &mut out);
                events.extend(d.drain_events());
                i += n;
                j += 1;
            }
            d.finish(&mut out);
            events.extend(d.drain_events());
            (out, d.stats(), events)
        };
        let whole = run(&[bytes.len()]);
        assert!(!whole.0.is_empty(), "stream {k}");
        for sizes in [&[1usize][..], &[2, 3], &[7, 1, 64]] {
            let cut = run(sizes);
            assert_eq!(cut.0, whole.0, "stream {k}, pieces {sizes:?}: samples");
            assert_eq!(cut.1, whole.1, "stream {k}, pieces {sizes:?}: stats");
            assert_eq!(cut.2, whole.2, "stream {k}, pieces {sizes:?}: events");
        }
        if k == 0 {
            assert_eq!(whole.0.len(), 1);
            assert_eq!(
                whole.1.messages, 2,
                "the GoToConfig inside the false frame is read"
            );
        }
        if k == 1 {
            assert_eq!(whole.0.len(), 2, "the genuine message and the one after it");
            assert_eq!(whole.1.truncated_bytes, 7);
        }
        if k == 3 {
            assert_eq!(whole.0.len(), 4);
            assert_eq!(whole.1.resyncs, 2, "the over-long line and the binary one");
            assert_eq!(whole.1.truncated_bytes, 5);
            let e = &whole.2;
            assert!(
                e.iter()
                    .any(|e| e.message == "line 3 at byte 96: longer than 1024 bytes, skipped"),
                "{e:?}"
            );
            let h: Vec<u64> = e
                .iter()
                .filter(|e| e.kind == EventKind::Header)
                .map(|e| e.offset)
                .collect();
            assert_eq!(h, [0, 1224], "a header's offset is its own line's");
        }
    }
}

#[test]
fn counters_unwrap_and_count_drops() {
    let sensors = [SensorInfo {
        id: "a".into(),
        ..SensorInfo::default()
    }];
    let samples: Vec<Sample> = (65530u64..65550)
        .filter(|c| c % 7 != 0)
        .map(|c| Sample {
            counter: Some(c),
            acc_mps2: Some([c as f32, 0.0, 0.0]),
            ..Sample::default()
        })
        .collect();
    for p in [Protocol::Xbus, Protocol::Line] {
        let (bytes, _) = encode(p, &sensors, &samples, &Options::default()).unwrap();
        let (s, _, st) = decode_all(p, &bytes);
        assert_eq!(s.len(), samples.len());
        let got: Vec<u64> = s.iter().map(|s| s.counter.unwrap()).collect();
        let want: Vec<u64> = samples.iter().map(|s| s.counter.unwrap()).collect();
        assert_eq!(got, want, "{p:?}: unwrapped past 65535");
        assert_eq!(
            st.dropped_packets, 3,
            "{p:?}: 65534, 65541 and 65548 are missing"
        );
    }
}

#[test]
fn line_protocol_from_text() {
    let text = "\
#fewimu-line 1 rate_hz=50 format=csv sensors=lw,rw channels=counter,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z acc_unit=g gyr_unit=deg/s
# a comment
lw,7,0,1,0,0,0,180
1,8,0.5,0.5,0,,,
rw,9,0,1
lw,x,0,1,0,0,0,0
lw,10,0,1,0,0,0,0\r
";
    let mut d = LineDecoder::new();
    let s = decode_chunks(&mut d, text.as_bytes(), &[3, 17, 1]);
    let st = d.stats();
    assert_eq!(s.len(), 3, "{s:?}");
    assert_eq!(s[0].acc_mps2, Some([0.0, 9.80665, 0.0]));
    assert_eq!(s[0].gyr_rads, Some([0.0, 0.0, std::f32::consts::PI]));
    assert_eq!(
        (s[1].sensor, s[1].gyr_rads),
        (1, None),
        "index 1 is rw; empty gyroscope"
    );
    assert_eq!(s[2].counter, Some(10));
    assert_eq!(st.malformed, 2, "a short line and a non-number");
    assert_eq!(st.dropped_packets, 2, "lw's counter goes 7 → 10");
    assert_eq!(d.sensors()[0].rate_hz, Some(50.0));
    let e = d.drain_events();
    assert!(
        e.iter()
            .any(|e| e.message.contains("line 5") && e.message.contains("3 values")),
        "{e:?}"
    );
    assert!(
        e.iter().any(|e| e.message.contains("counter \"x\"")),
        "{e:?}"
    );
}

#[test]
fn line_protocol_ndjson_checksums_garbage_and_headers() {
    let body = r#"{"s":"lb","n":1,"t":0.01,"acc":[0.25,9.5,-1],"gyr":[0,0.1,0],"q":[1,0,0,0]}"#;
    let cs = fewimu_sensors::line::xor(body.as_bytes());
    let mut text =
        String::from("#fewimu-line 1 rate_hz=100 format=ndjson sensors=lb checksum=xor\n");
    text += &format!("{body}*{cs:02X}\n");
    text += &format!("{body}*{:02X}\n", cs ^ 1);
    text += &format!("{body}\n");
    let mut bytes = text.into_bytes();
    bytes.extend([0xF0, 0x9F, 0x00, 0x80, b'\n']);
    bytes.extend(vec![b'7'; 3000]);
    bytes.extend(b"\n#fewimu-line 2 rate_hz=1\n#fewimu-line 1 rate_hz=100 format=csv sensors=lb\n");
    let mut d = LineDecoder::new();
    let s = decode_chunks(&mut d, &bytes, &[64]);
    let st = d.stats();
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].acc_mps2, Some([0.25, 9.5, -1.0]));
    assert_eq!(s[0].quat, Some([1.0, 0.0, 0.0, 0.0]));
    assert_eq!(s[0].time_s, Some(0.01));
    assert_eq!(st.checksum_errors, 1);
    assert_eq!(st.resyncs, 2, "a binary line and an over-long one");
    assert_eq!(
        st.malformed, 3,
        "no checksum, version 2, a CSV header without channels"
    );
    let e = d.drain_events();
    assert!(
        e.iter()
            .any(|e| e.message.contains("version 2 is not supported")),
        "{e:?}"
    );
    assert!(
        e.iter().any(|e| e.message.contains("needs channels")),
        "{e:?}"
    );
}

#[test]
fn line_protocol_before_header_and_truncated_last_line() {
    let mut d = LineDecoder::new();
    let s = decode_chunks(&mut d, b"lb,1,2,3\n#fewimu-line 1 rate_hz=10 format=csv sensors=lb channels=acc_x,acc_y,acc_z\nlb,1,2,3\nlb,4,5", &[5]);
    assert_eq!(s.len(), 1);
    let st = d.stats();
    assert_eq!((st.malformed, st.truncated_bytes), (1, 6));
}

#[test]
fn auto_detection() {
    let x = hand_message();
    let mut junk = vec![0x00, 0x41];
    junk.extend(&x);
    let mut d = AutoDecoder::new();
    let s = decode_chunks(&mut d, &junk, &[1]);
    assert_eq!((d.protocol(), s.len()), (Some(Protocol::Xbus), 1));
    let mut d = AutoDecoder::new();
    let s = decode_chunks(
        &mut d,
        b"boot...\n#fewimu-line 1 rate_hz=10 format=csv sensors=a channels=acc_x,acc_y,acc_z\na,1,2,3\n",
        &[4],
    );
    assert_eq!((d.protocol(), s.len()), (Some(Protocol::Line), 1));
}

fn procedural(sensors: usize, n: usize) -> (Vec<SensorInfo>, Vec<Sample>) {
    let info: Vec<SensorInfo> = (0..sensors)
        .map(|k| SensorInfo {
            id: format!("s{k}"),
            ..SensorInfo::default()
        })
        .collect();
    let per: Vec<Vec<Sample>> = (0..sensors)
        .map(|k| {
            (0..n)
                .map(|i| {
                    let t = i as f32 / 100.0;
                    Sample {
                        counter: Some(i as u64 + 1000 * k as u64),
                        acc_mps2: Some([
                            (t * 7.0).sin(),
                            9.81 + (t * 3.0).cos() / 3.0,
                            k as f32 / 7.0,
                        ]),
                        gyr_rads: Some([t.sin() / 10.0, 0.0, -0.001 * i as f32]),
                        mag: Some([0.3, -0.1, 0.9]),
                        ..Sample::default()
                    }
                })
                .collect()
        })
        .collect();
    (info, interleave(&per, 100.0))
}

#[test]
fn faults_are_counted_exactly_and_nothing_else_is_lost() {
    let (sensors, samples) = procedural(3, 400);
    for protocol in [Protocol::Xbus, Protocol::Line] {
        for format in [Format::Csv, Format::Ndjson] {
            let o = Options {
                line_format: format,
                faults: Faults {
                    seed: 7,
                    garbage_every: 23,
                    garbage_len: 17,
                    corrupt_every: 41,
                    drop_every: 97,
                },
                ..Options::default()
            };
            let (bytes, inj) = encode(protocol, &sensors, &samples, &o).unwrap();
            assert!(
                inj.garbage_runs > 30 && inj.corrupted > 20 && inj.dropped > 10,
                "{inj:?}"
            );
            let mut d = fewimu_sensors::decoder(protocol);
            let got = decode_chunks(d.as_mut(), &bytes, &[1, 7, 64, 13, 200, 2]);
            let want: Vec<Sample> = samples
                .iter()
                .enumerate()
                .filter(|(i, _)| !inj.lost_samples.contains(i))
                .map(|(_, s)| *s)
                .collect();
            assert_eq!(got, want, "{protocol:?} {format:?}");
            let st = d.stats();
            assert_eq!(st.checksum_errors as usize, inj.corrupted, "{protocol:?}");
            assert_eq!(st.resyncs as usize, inj.expected_resyncs, "{protocol:?}");
            assert_eq!(
                st.dropped_packets as usize,
                inj.lost_samples.len(),
                "{protocol:?}"
            );
            assert_eq!((st.malformed, st.truncated_bytes), (0, 0));
            assert_eq!(st.bytes as usize, bytes.len());
            if protocol == Protocol::Xbus {
                break;
            }
        }
    }
}

#[test]
fn encoder_refuses_what_it_cannot_send() {
    let (sensors, mut samples) = procedural(2, 3);
    samples[4].sensor = 5;
    let e = encode(Protocol::Xbus, &sensors, &samples, &Options::default()).unwrap_err();
    assert_eq!(e.to_string(), "sample 4: sensor 5 of 2 sensors");
    let o = Options {
        line_checksum: false,
        faults: Faults {
            corrupt_every: 3,
            ..Faults::default()
        },
        ..Options::default()
    };
    assert!(encode(Protocol::Line, &sensors, &samples[..2], &o).is_err());
    let bad = [SensorInfo {
        id: "left wrist".into(),
        ..SensorInfo::default()
    }];
    let e = encode(Protocol::Line, &bad, &samples[..1], &Options::default()).unwrap_err();
    assert!(e.to_string().contains("sensor id"), "{e}");
}

#[test]
fn line_header_and_checksum_strictness() {
    let e = fewimu_sensors::line::Header::parse(
        "#fewimu-line 1 rate_hz=10 format=csv sensors=a sensors=b channels=acc_x,acc_y,acc_z",
    )
    .unwrap_err();
    assert_eq!(e, "sensors is given twice");
    let body = "a,1,2,3";
    let cs = fewimu_sensors::line::xor(body.as_bytes());
    let text = format!(
        "#fewimu-line 1 rate_hz=10 format=csv sensors=a channels=acc_x,acc_y,acc_z checksum=xor\n{body}*+F\n{body}*{cs:02x}\n"
    );
    let (s, _, st) = decode_all(Protocol::Line, text.as_bytes());
    assert_eq!(
        (s.len(), st.malformed, st.checksum_errors),
        (1, 1, 0),
        "lower-case hex is fine, a sign is not"
    );
}

/// The fuzzers' case: a damaged Xbus message whose data holds a complete, valid message
/// (`FA 10 F0 00 00`). Framing cannot tell it from a real one, so it is read, and the
/// damaged message's other bytes are skipped around it: one checksum error, two resyncs,
/// and the message after them decoded.
#[test]
fn a_message_hidden_in_a_damaged_one_is_read() {
    let mut data = vec![0x40, 0x20, 12, 0x3F, 0x80, 0, 0];
    data.extend([0xFA, 0x10, 0xF0, 0x00, 0x00]);
    data.extend([0x3F, 0x80, 0, 0, 0x3F, 0x80, 0, 0]);
    data.truncate(15);
    let mut bad = xbus::message(0x01, 0x36, &data);
    let n = bad.len();
    bad[n - 1] ^= 0x40;
    let mut stream = xbus::message(0xFF, 0x31, &[]);
    stream.extend(&bad);
    stream.extend(hand_message());
    for sizes in [stream.len(), 1] {
        let mut d = XbusDecoder::new();
        let s = decode_chunks(&mut d, &stream, &[sizes]);
        let st = d.stats();
        assert_eq!(s.len(), 1, "the message after the damaged one");
        assert_eq!(
            (st.checksum_errors, st.resyncs, st.messages),
            (1, 2, 3),
            "{st:?}"
        );
    }
}
