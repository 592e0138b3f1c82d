//! TRC and OpenSim `.mot` readers, the TRC writer and the marker CSV round trip, on the
//! shared real data and on hand-made bad input.

mod common;

use fewimu_formats::csv_export::{read_marker_csv, write_joint_positions_csv, write_marker_csv};
use fewimu_formats::markers::MarkerData;
use fewimu_formats::trc::mot::read_mot;
use fewimu_formats::trc::{read_trc, write_trc};
use fewimu_formats::{Error, Format, Location};

const WALK: &str = "opensim_trc/gait2354_subject01/subject01_walk1.trc";
const GRF: &str = "opensim_trc/gait2354_subject01/subject01_walk1_grf.mot";
const IK: &str = "opensim_trc/gait2354_subject01/subject01_walk1_ik.mot";
const PYOMECA: &str = "opensim_trc/pyomeca_csv_flavoured/markers.trc";

fn line(line: usize, column: Option<usize>) -> Location {
    Location::Line { line, column }
}

#[test]
fn opensim_walk_has_41_markers_at_60_hz_in_mm() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let trc = read_trc(&common::read(&dir, WALK)).unwrap();
    let h = &trc.header;
    assert_eq!(h.delimiter, b'\t');
    assert_eq!(h.path_file_type, "4");
    assert_eq!(h.coordinates, "(X/Y/Z)");
    assert_eq!(h.file_name, "subject01_walk1.trc");
    assert_eq!(h.data_rate_hz, 60.0);
    assert_eq!(h.camera_rate_hz, Some(60.0));
    assert_eq!((h.num_frames, h.num_markers), (151, 41));
    assert_eq!(h.units, "mm");
    assert_eq!(h.orig_data_rate_hz, Some(60.0));
    assert_eq!(h.orig_data_start_frame, Some(1));
    assert_eq!(h.orig_num_frames, Some(151));
    let m = &trc.markers;
    assert_eq!(m.labels.len(), 41);
    assert_eq!(m.frames(), 151);
    assert_eq!(
        (m.rate_hz, m.first_frame, m.units.as_str()),
        (60.0, 1, "mm")
    );
    assert_eq!(m.metres_per_unit(), Some(0.001));
    assert_eq!(&m.labels[..3], ["R.ASIS", "L.ASIS", "V.Sacral"]);
    assert_eq!(
        m.position(0, 0),
        [617.24762_f64, 1055.27502, 170.78198].map(|v| v as f32)
    );
    assert_eq!(trc.frame_numbers.first(), Some(&1));
    assert_eq!(trc.frame_numbers.last(), Some(&151));
    assert!((trc.time_s[150] - 2.5).abs() < 1e-9, "{}", trc.time_s[150]);
    // Real gait: every marker is present and the pelvis is about a metre up (y up).
    assert!(m.positions.iter().all(|v| v.is_finite()));
    assert!(m.residuals.iter().all(|&r| r == 0.0));
    let asis_y = m.position(75, 0)[1];
    assert!((800.0..1200.0).contains(&asis_y), "{asis_y}");
}

#[test]
fn grf_mot_has_two_plates_at_600_hz() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let t = read_mot(&common::read(&dir, GRF)).unwrap();
    assert_eq!(t.title.as_deref(), Some("subject01_walk1_grf.mot"));
    assert_eq!(t.meta("nRows"), Some("1501"));
    assert_eq!(t.in_degrees, Some(true));
    assert_eq!((t.rows(), t.cols()), (1501, 19));
    let rate = t.rate_hz().unwrap();
    assert!((rate - 600.0).abs() < 1e-6, "{rate}");
    for plate in ["", "1_"] {
        for q in ["vx", "vy", "vz", "px", "py", "pz"] {
            assert!(
                t.column(&format!("{plate}ground_force_{q}")).is_some(),
                "{plate}{q}"
            );
        }
        for q in ["x", "y", "z"] {
            assert!(t.column(&format!("{plate}ground_torque_{q}")).is_some());
        }
    }
    // Vertical force of the right plate: body weight range, never pulling.
    let vy = t.column_values(t.column("ground_force_vy").unwrap());
    let max = vy.iter().copied().fold(f64::MIN, f64::max);
    assert!((500.0..1500.0).contains(&max), "{max}");
    assert!(vy.iter().all(|&v| v > -1.0));
    assert_eq!(t.value(0, 1), 101.5119767);
}

#[test]
fn ik_mot_keeps_notes_and_angles() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let t = read_mot(&common::read(&dir, IK)).unwrap();
    assert_eq!(t.title.as_deref(), Some("Coordinates"));
    assert_eq!((t.rows(), t.cols()), (73, 24));
    assert_eq!(t.in_degrees, Some(true));
    assert!(
        t.notes.iter().any(|n| n.starts_with("Units are S.I.")),
        "{:?}",
        t.notes
    );
    assert_eq!(t.names[0], "time");
    assert_eq!(t.value(0, 0), 0.4);
    assert!((t.rate_hz().unwrap() - 60.0).abs() < 1e-3);
}

#[test]
fn the_pyomeca_trc_declares_652_frames_but_has_93() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let e = read_trc(&common::read(&dir, PYOMECA)).unwrap_err();
    assert_eq!(
        e,
        Error::Count {
            format: Format::Trc,
            at: line(3, Some(3)),
            what: "NumFrames (data rows)".into(),
            declared: 652,
            found: 93,
        }
    );
    assert_eq!(
        e.to_string(),
        "TRC line 3, column 3: NumFrames (data rows): declared 652, found 93"
    );
}

#[test]
fn the_pyomeca_flavour_reads_once_the_count_is_fixed() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let bytes = common::read(&dir, PYOMECA);
    let text = String::from_utf8(bytes).unwrap();
    let fixed = text.replacen(
        "100,100,652,51,mm,100,0,652",
        "100,100,93,51,mm,100,0,652",
        1,
    );
    let trc = read_trc(fixed.as_bytes()).unwrap();
    assert_eq!(trc.header.delimiter, b',');
    assert_eq!(trc.header.orig_num_frames, Some(652));
    assert_eq!(trc.header.orig_data_start_frame, Some(0));
    let m = &trc.markers;
    assert_eq!((m.labels.len(), m.frames(), m.rate_hz), (51, 93, 100.0));
    assert_eq!(m.labels[0], "ASISl");
    assert_eq!(m.position(0, 0), [733.7041, 80.9832, 191.8668]);
    assert_eq!(trc.time_s[1], 0.01);
}

#[test]
fn every_trc_and_mot_in_the_shared_data_parses() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    let mut seen = 0;
    let mut stack = vec![dir.join("opensim_trc")];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let bytes = std::fs::read(&p).unwrap();
            let name = p.display().to_string();
            match p.extension().and_then(|e| e.to_str()) {
                Some("trc") if name.ends_with(PYOMECA) => {
                    assert!(matches!(read_trc(&bytes), Err(Error::Count { .. })));
                }
                Some("trc") => {
                    read_trc(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
                }
                Some("mot" | "sto") => {
                    read_mot(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
                }
                _ => continue,
            }
            assert_eq!(
                fewimu_formats::imu_text::detect(&bytes),
                Some(if name.ends_with(".trc") {
                    Format::Trc
                } else {
                    Format::Mot
                }),
                "{name}"
            );
            seen += 1;
        }
    }
    assert_eq!(seen, 4);
}

/// A small TRC with `rows` (already tab-joined) under a 2-marker header.
fn small_trc(num_frames: &str, rows: &str) -> String {
    format!(
        "PathFileType\t4\t(X/Y/Z)\tx.trc\n\
         DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n\
         100\t100\t{num_frames}\t2\tm\n\
         Frame#\tTime\tA\t\t\tB\t\t\n\
         \t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
         \n{rows}"
    )
}

#[test]
fn bad_trc_input_gives_exact_errors() {
    let good_row = "1\t0\t1\t2\t3\t4\t5\t6\n";
    assert!(read_trc(small_trc("1", good_row).as_bytes()).is_ok());
    let cases: Vec<(&str, Vec<u8>, Error)> = vec![
        (
            "non-numeric cell",
            small_trc("2", "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\tx3\t4\t5\t6\n").into_bytes(),
            Error::BadNumber {
                format: Format::Trc,
                at: line(8, Some(5)),
                text: "x3".into(),
                expected: "a number",
            },
        ),
        (
            "short row",
            small_trc("2", "1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\n").into_bytes(),
            Error::Count {
                format: Format::Trc,
                at: line(8, None),
                what: "fields in the row (Frame#, Time and 3 × 2 markers)".into(),
                declared: 8,
                found: 5,
            },
        ),
        (
            "long row",
            small_trc("1", "1\t0\t1\t2\t3\t4\t5\t6\t7\n").into_bytes(),
            Error::Count {
                format: Format::Trc,
                at: line(7, None),
                what: "fields in the row (Frame#, Time and 3 × 2 markers)".into(),
                declared: 8,
                found: 9,
            },
        ),
        (
            "too many rows",
            small_trc("1", &good_row.repeat(2)).into_bytes(),
            Error::Count {
                format: Format::Trc,
                at: line(3, Some(3)),
                what: "NumFrames (data rows)".into(),
                declared: 1,
                found: 2,
            },
        ),
        (
            "labels disagree with NumMarkers",
            small_trc("1", good_row).replace("\t2\tm", "\t3\tm").into_bytes(),
            Error::Count {
                format: Format::Trc,
                at: line(3, Some(4)),
                what: "NumMarkers (labels on line 4)".into(),
                declared: 3,
                found: 2,
            },
        ),
        (
            "missing NumFrames",
            small_trc("1", good_row)
                .replace("NumFrames\t", "")
                .replace("\t1\t2\tm", "\t2\tm")
                .into_bytes(),
            Error::Syntax {
                format: Format::Trc,
                at: line(2, None),
                message: "no 'NumFrames' in the header".into(),
            },
        ),
        (
            "missing header lines",
            b"PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tNumFrames\tNumMarkers\tUnits\n100\t1\t1\tmm\n"
                .to_vec(),
            Error::Syntax {
                format: Format::Trc,
                at: Location::File,
                message: "the file ends before the marker labels (line 4)".into(),
            },
        ),
        (
            "garbage bytes",
            vec![0xff, 0x00, 0x13, 0x37, b'\n', 0x80],
            Error::Syntax {
                format: Format::Trc,
                at: line(1, None),
                message: "expected 'PathFileType' at the start of a TRC file, found '\u{fffd}\0\u{13}7'"
                    .into(),
            },
        ),
        (
            "bad rate",
            small_trc("1", good_row).replace("100\t100", "-5\t100").into_bytes(),
            Error::BadNumber {
                format: Format::Trc,
                at: line(3, Some(1)),
                text: "-5".into(),
                expected: "a positive rate in Hz",
            },
        ),
    ];
    for (name, bytes, expected) in cases {
        assert_eq!(read_trc(&bytes).unwrap_err(), expected, "{name}");
    }
}

#[test]
fn bad_mot_input_gives_exact_errors() {
    let ok = "t\nnRows=2\nnColumns=2\nendheader\ntime\tf\n0\t1\n1\t2\n";
    assert_eq!(read_mot(ok.as_bytes()).unwrap().rows(), 2);
    let cases: Vec<(&str, String, Error)> = vec![
        (
            "no endheader",
            "t\nnRows=2\ntime\tf\n".into(),
            Error::Syntax {
                format: Format::Mot,
                at: line(3, None),
                message: "no 'endheader' line: not a .mot/.sto file or a truncated header".into(),
            },
        ),
        (
            "nRows disagrees",
            ok.replace("nRows=2", "nRows=3"),
            Error::Count {
                format: Format::Mot,
                at: line(2, Some(7)),
                what: "nRows (data rows)".into(),
                declared: 3,
                found: 2,
            },
        ),
        (
            "nColumns disagrees",
            ok.replace("nColumns=2", "nColumns=3"),
            Error::Count {
                format: Format::Mot,
                at: line(3, Some(10)),
                what: "nColumns (names on line 5)".into(),
                declared: 3,
                found: 2,
            },
        ),
        (
            "non-numeric cell",
            ok.replace("1\t2\n", "1\tabc\n"),
            Error::BadNumber {
                format: Format::Mot,
                at: line(7, Some(2)),
                text: "abc".into(),
                expected: "a number",
            },
        ),
        (
            "short row",
            ok.replace("1\t2\n", "1\n"),
            Error::Count {
                format: Format::Mot,
                at: line(7, None),
                what: "values in the row (one per column name)".into(),
                declared: 2,
                found: 1,
            },
        ),
    ];
    for (name, text, expected) in cases {
        assert_eq!(read_mot(text.as_bytes()).unwrap_err(), expected, "{name}");
    }
}

/// Cut points: every byte of the first `head` bytes, then `n` spread over the rest.
pub fn cut_points(len: usize, head: usize, n: usize) -> Vec<usize> {
    let mut cuts: Vec<usize> = (0..head.min(len)).collect();
    cuts.extend((0..=n).map(|k| head.min(len) + (len - head.min(len)) * k / n));
    cuts
}

#[test]
fn no_prefix_of_a_real_file_panics_or_reads_short() {
    let Some(dir) = common::data_dir() else {
        return;
    };
    for rel in [WALK, PYOMECA] {
        let bytes = common::read(&dir, rel);
        for cut in cut_points(bytes.len(), 1500, 60) {
            let r = read_trc(&bytes[..cut]);
            if cut < bytes.len() || rel == PYOMECA {
                assert!(
                    r.is_err(),
                    "{rel}: prefix of {cut} bytes read without error"
                );
            } else {
                assert!(r.is_ok());
            }
        }
    }
    for rel in [GRF, IK] {
        let bytes = common::read(&dir, rel);
        for cut in cut_points(bytes.len(), 800, 60) {
            // A cut may land right after a row; nRows still catches it.
            let r = read_mot(&bytes[..cut]);
            assert_eq!(
                r.is_ok(),
                cut == bytes.len(),
                "{rel}: prefix of {cut} bytes"
            );
        }
    }
}

/// Marker sets that must survive every writer → reader pair.
fn marker_cases() -> Vec<(String, MarkerData)> {
    let mut cases = vec![
        (
            "two markers with a gap".to_string(),
            MarkerData {
                labels: vec!["LASI".into(), "R.Knee".into()],
                rate_hz: 120.0,
                first_frame: 7,
                units: "mm".into(),
                positions: vec![
                    1.0,
                    -2.5,
                    3.25,
                    1e-7,
                    123456.78,
                    -0.0, //
                    f32::NAN,
                    f32::NAN,
                    f32::NAN,
                    4.0,
                    5.0,
                    6.0, //
                    7.5,
                    8.5,
                    9.5,
                    f32::NAN,
                    f32::NAN,
                    f32::NAN,
                ],
                residuals: vec![0.0, 0.0, -1.0, 0.0, 0.0, -1.0],
            },
        ),
        (
            "one frame".to_string(),
            MarkerData {
                labels: vec!["x".into()],
                rate_hz: 60.0,
                first_frame: 1,
                units: "m".into(),
                positions: vec![0.1, 0.2, 0.3],
                residuals: vec![0.0],
            },
        ),
    ];
    if let Some(dir) = common::data_dir() {
        let walk = read_trc(&common::read(&dir, WALK)).expect("the walk reads");
        cases.push((WALK.into(), walk.markers));
    }
    cases
}

/// Equality with NaN == NaN, positions bit for bit.
fn assert_same_markers(name: &str, a: &MarkerData, b: &MarkerData, exact_rate: bool) {
    assert_eq!(a.labels, b.labels, "{name}");
    assert_eq!(
        (a.first_frame, &a.units),
        (b.first_frame, &b.units),
        "{name}"
    );
    if exact_rate {
        assert_eq!(a.rate_hz, b.rate_hz, "{name}");
    } else {
        assert!(
            (a.rate_hz / b.rate_hz - 1.0).abs() < 1e-9,
            "{name}: {} {}",
            a.rate_hz,
            b.rate_hz
        );
    }
    assert_eq!(a.positions.len(), b.positions.len(), "{name}");
    for (i, (x, y)) in a.positions.iter().zip(&b.positions).enumerate() {
        assert!(
            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
            "{name}[{i}]: {x} vs {y}"
        );
    }
    assert_eq!(a.residuals, b.residuals, "{name}");
}

#[test]
fn markers_round_trip_through_trc_and_csv() {
    for (name, m) in marker_cases() {
        let trc = read_trc(&write_trc(&m, "case.trc").unwrap()).unwrap();
        assert_same_markers(&name, &m, &trc.markers, true);
        assert_eq!(trc.header.num_frames, m.frames());
        let csv = write_marker_csv(&m).unwrap();
        assert_eq!(fewimu_formats::imu_text::detect(&csv), Some(Format::Csv));
        let back = read_marker_csv(&csv, &m.units, Some(m.rate_hz)).unwrap();
        assert_same_markers(&name, &m, &back, true);
        if m.frames() > 1 {
            let derived = read_marker_csv(&csv, &m.units, None).unwrap();
            assert_same_markers(&name, &m, &derived, false);
        }
    }
}

#[test]
fn marker_csv_header_is_frame_time_and_xyz_per_label() {
    let m = &marker_cases()[0].1;
    let csv = String::from_utf8(write_marker_csv(m).unwrap()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("Frame#,Time,LASI_X,LASI_Y,LASI_Z,R.Knee_X,R.Knee_Y,R.Knee_Z")
    );
    assert_eq!(lines.next(), Some("7,0,1,-2.5,3.25,0.0000001,123456.78,-0"));
    assert_eq!(lines.next(), Some("8,0.008333333333333333,,,,4,5,6"));
}

#[test]
fn writers_refuse_what_cannot_be_read_back() {
    let mut m = marker_cases()[1].1.clone();
    m.labels[0] = "a,b".into();
    assert!(matches!(write_marker_csv(&m), Err(Error::Write { .. })));
    m.labels[0] = "a\tb".into();
    assert!(matches!(write_trc(&m, "x"), Err(Error::Write { .. })));
    m.labels[0] = "a".into();
    m.positions.pop();
    assert!(matches!(write_trc(&m, "x"), Err(Error::Write { .. })));
}

#[test]
fn joint_positions_csv_reads_back_as_markers_in_metres() {
    use fewimu_kinematics::{demo, Motion};
    let skeleton = demo::skeleton();
    let (rate, frames) = (30.0, 12);
    let mut translations = Vec::new();
    let mut rotations = Vec::new();
    for f in 0..frames {
        let (root, rot) = demo::walk_pose(&skeleton, f as f64 / rate);
        for (j, joint) in skeleton.joints().iter().enumerate() {
            let t = if j == 0 {
                root
            } else {
                joint.offset_in_parent_m
            };
            translations.extend(t.iter().map(|&v| v as f32));
            let q = rot[j].coords;
            rotations.extend([q.x, q.y, q.z, q.w].map(|v| v as f32));
        }
    }
    let motion = Motion::new(skeleton, rate, translations, rotations).unwrap();
    let csv = write_joint_positions_csv(&motion).unwrap();
    let m = read_marker_csv(&csv, "m", None).unwrap();
    assert_eq!(m.labels.len(), motion.skeleton.len());
    assert_eq!(m.labels[0], "hips");
    assert_eq!(m.frames(), frames);
    assert!((m.rate_hz - rate).abs() < 1e-9);
    assert_eq!(m.positions, motion.joint_positions());
    // The demo's hips walk forward along +z at about 1.2 m/s.
    let dz = m.position(frames - 1, 0)[2] - m.position(0, 0)[2];
    assert!((dz - 1.2 * 11.0 / 30.0).abs() < 0.05, "{dz}");
}
