//! Real recordings through the encoders and decoders: the Voisard et al. (IPOL 2023)
//! Xsens MTw lower-back and feet sensors, with their own dropped packets, plus injected
//! garbage, corrupted frames and drops, fed in chunks of random sizes. The decoded
//! samples must be the file's values, bit for bit.

use fewimu_formats::imu_text;
use fewimu_sensors::encode::{encode, interleave, Faults, Options};
use fewimu_sensors::line::Format;
use fewimu_sensors::{Decoder, Protocol, Sample, SensorInfo};
use rand::{Rng, SeedableRng};

const DIR: &str = "voisard2023_ipol_gait_imu/GaitData";

/// One sensor file's samples (the rebuilt timeline's gap rows are not samples: the device
/// never sent them) and the packets its counter says are missing.
fn samples_of(bytes: &[u8]) -> (Vec<Sample>, usize) {
    let r = imu_text::read(bytes).expect("a Voisard file");
    let acc = r.acceleration_channels().expect("acc");
    let gyr = r.gyroscope_channels().expect("gyr");
    let mag = ["Mag_X", "Mag_Y", "Mag_Z"].map(|n| r.channel(n).expect(n));
    let counter = r.packet_counter.as_ref().expect("PacketCounter");
    let n = r.channels.len();
    let mut out = Vec::new();
    for (i, row) in r.data.chunks_exact(n).enumerate() {
        if row[acc[0]].is_nan() {
            continue;
        }
        out.push(Sample {
            counter: Some(counter[i]),
            acc_mps2: Some(acc.map(|c| row[c])),
            gyr_rads: Some(gyr.map(|c| row[c])),
            mag: Some(mag.map(|c| row[c])),
            ..Sample::default()
        });
    }
    let missing = r.gaps.iter().map(|g| g.missing).sum();
    (out, missing)
}

fn decode_random_chunks(d: &mut dyn Decoder, bytes: &[u8], seed: u64) -> Vec<Sample> {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let n = rng.gen_range(1..=300).min(bytes.len() - i);
        d.push(&bytes[i..i + n], &mut out);
        i += n;
    }
    d.finish(&mut out);
    out
}

#[test]
fn voisard_lower_back_and_feet_survive_the_wire_exactly() {
    let Some(data) = fewimu_testdata::data_dir() else {
        return;
    };
    // 1-1 is clean; 6-1 lost packets on the radio link.
    for trial in ["1-1", "6-1"] {
        let mut per = Vec::new();
        let mut source_gaps = 0;
        let mut sensors = Vec::new();
        for site in ["lb", "lf", "rf"] {
            let (s, missing) = samples_of(&fewimu_testdata::read(
                &data,
                &format!("{DIR}/{trial}_{site}.txt"),
            ));
            assert!(s.len() > 1000, "{trial}_{site}: {} samples", s.len());
            per.push(s);
            source_gaps += missing;
            sensors.push(SensorInfo {
                id: site.into(),
                ..SensorInfo::default()
            });
        }
        if trial == "6-1" {
            assert!(source_gaps > 0, "6-1 has dropped packets");
        }
        let samples = interleave(&per, 100.0);
        for (protocol, format) in [
            (Protocol::Xbus, Format::Csv),
            (Protocol::Line, Format::Csv),
            (Protocol::Line, Format::Ndjson),
        ] {
            let o = Options {
                line_format: format,
                faults: Faults {
                    seed: 42,
                    garbage_every: 53,
                    garbage_len: 29,
                    corrupt_every: 211,
                    drop_every: 0,
                },
                ..Options::default()
            };
            let (bytes, inj) = encode(protocol, &sensors, &samples, &o).unwrap();
            let mut d = fewimu_sensors::decoder(protocol);
            let got = decode_random_chunks(d.as_mut(), &bytes, 9);
            let want: Vec<Sample> = samples
                .iter()
                .enumerate()
                .filter(|(i, _)| !inj.lost_samples.contains(i))
                .map(|(_, s)| *s)
                .collect();
            let what = format!("{trial} {protocol:?} {format:?}");
            assert_eq!(got.len(), want.len(), "{what}");
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g, w, "{what}: sample {k}");
            }
            let st = d.stats();
            assert_eq!(st.checksum_errors as usize, inj.corrupted, "{what}");
            assert_eq!(st.resyncs as usize, inj.expected_resyncs, "{what}");
            assert_eq!(
                st.dropped_packets as usize,
                source_gaps + inj.corrupted,
                "{what}"
            );
            assert_eq!(st.samples as usize, want.len(), "{what}");
            let ids: Vec<&str> = d.sensors().iter().map(|s| s.id.as_str()).collect();
            match protocol {
                Protocol::Line => assert_eq!(ids, ["lb", "lf", "rf"]),
                Protocol::Xbus => assert_eq!(ids, ["bus-01", "bus-02", "bus-03"]),
            }
            assert_eq!(d.sensors()[0].rate_hz, Some(100.0), "{what}");
        }
    }
}

#[test]
fn voisard_standing_start_calibrates_and_walking_does_not() {
    let Some(data) = fewimu_testdata::data_dir() else {
        return;
    };
    let (s, _) = samples_of(&fewimu_testdata::read(&data, &format!("{DIR}/1-1_lb.txt")));
    let acc: Vec<f32> = s.iter().flat_map(|s| s.acc_mps2.unwrap()).collect();
    let gyr: Vec<f32> = s.iter().flat_map(|s| s.gyr_rads.unwrap()).collect();
    let p = fewimu_sensors::calibrate::StillParams::default();
    // The first second: standing still.
    let c = fewimu_sensors::calibrate::calibrate_still(
        &acc[..300],
        &gyr[..300],
        100.0,
        Some([0.0, 1.0, 0.0]),
        &p,
    )
    .expect("the trial starts standing still");
    // The sensor is tilted: gravity is split between X and Z (data README).
    assert!(c.gravity[0] > 0.6 && c.gravity[2] > 0.4, "{:?}", c.gravity);
    let mut a = acc[..300].to_vec();
    c.apply_acc(&mut a);
    let mean_y = a.iter().skip(1).step_by(3).map(|&v| v as f64).sum::<f64>() / 100.0;
    assert!(
        (mean_y - c.acc_norm_mps2).abs() < 1e-3,
        "rotated onto the segment's up: {mean_y}"
    );
    // Mid-walk (samples 800–1100) is no still pose.
    let e = fewimu_sensors::calibrate::calibrate_still(
        &acc[2400..3300],
        &gyr[2400..3300],
        100.0,
        None,
        &p,
    )
    .unwrap_err();
    assert!(e.to_string().contains("moved during calibration"), "{e}");
}
