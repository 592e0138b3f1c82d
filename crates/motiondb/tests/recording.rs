//! Sensor recordings written through the core (`start_recording`, `append_recording`)
//! and read back as every analysis reads an IMU source (`imu_files`, `stored_imu`).

use fewimu_motiondb::{
    append_recording, apply_schema, imu_files, recording_meta, start_recording, stored_imu,
    AppendExtras, Batch, Engine, Error, Indexes, Site, SqliteEngine, ANNOTATOR,
};
use serde_json::{json, Value as Json};

fn db() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("an in-memory database");
    apply_schema(&mut db, Indexes::With).expect("the schema");
    db
}

fn extras(now: &str) -> AppendExtras {
    AppendExtras {
        now: now.into(),
        ..AppendExtras::default()
    }
}

/// `n` samples of sensor 0 from frame `from`, values from a fixed formula (the oracle).
struct Samples {
    sensor: Vec<u16>,
    frame: Vec<f64>,
    acc: Vec<f32>,
    gyr: Vec<f32>,
    mag: Vec<f32>,
    quat: Vec<f32>,
}

fn value(frame: f64, k: usize) -> f32 {
    (frame as f32) * 0.01 + k as f32
}

fn samples(sensor: u16, frames: impl IntoIterator<Item = i64>) -> Samples {
    let mut s = Samples {
        sensor: vec![],
        frame: vec![],
        acc: vec![],
        gyr: vec![],
        mag: vec![],
        quat: vec![],
    };
    for f in frames {
        let f = f as f64;
        s.sensor.push(sensor);
        s.frame.push(f);
        s.acc.extend((0..3).map(|k| value(f, k)));
        s.gyr.extend((0..3).map(|k| value(f, 3 + k)));
        s.mag.extend([f32::NAN; 3]);
        s.quat.extend([1.0, 0.0, 0.0, 0.0]);
    }
    s
}

fn batch(s: &Samples) -> Batch<'_> {
    Batch {
        sensor: &s.sensor,
        frame: &s.frame,
        acc_mps2: &s.acc,
        gyr_rads: &s.gyr,
        mag: &s.mag,
        quat: &s.quat,
    }
}

fn sensor(key: &str, id: &str, site: Option<&str>) -> Json {
    json!({"key": key, "id": id, "protocol": "line", "site": site, "rateHz": 100.0, "magUnit": "uT"})
}

#[test]
fn a_recording_comes_back_as_the_same_samples_with_a_gap_where_frames_are_missing() {
    let mut db = db();
    let started = start_recording(&mut db, " ", "walking", "2026-12-23T10:00:00Z").unwrap();
    assert_eq!(started.name, "recording 2026-12-23 10:00:00");
    let sensors = [sensor("p1/lb", "demo-lb", Some("trunk"))];
    let first = samples(0, 0..50);
    append_recording(
        &mut db,
        started.motion_id,
        &sensors,
        &batch(&first),
        &extras("t1"),
    )
    .unwrap();
    // Frames 50..60 were dropped on the way.
    let second = samples(0, 60..100);
    let out = append_recording(
        &mut db,
        started.motion_id,
        &sensors,
        &batch(&second),
        &extras("t2"),
    )
    .unwrap();
    assert_eq!(out.appended, 40);
    assert_eq!(out.frames["p1/lb"], 100);

    let files = imu_files(&mut db).unwrap();
    assert_eq!(files.len(), 1);
    let f = &files[0];
    assert_eq!(
        (f.table, f.motion_id, f.frame_count),
        ("imu_file", started.motion_id, 100)
    );
    assert_eq!(f.site, Some(Site::Trunk));
    assert_eq!(f.placement, Some("lb"));
    assert_eq!(f.joint.as_deref(), Some("lowerback"));
    assert_eq!(f.serial.as_deref(), Some("demo-lb"));
    assert!(f.gyroscope);
    assert_eq!(f.source.as_deref(), Some("recorded"));

    let rec = stored_imu(&mut db, f.table, f.id).unwrap();
    assert_eq!(rec.samples(), 100);
    assert_eq!(rec.rate_hz, 100.0);
    let names: Vec<&str> = rec.channels.iter().map(|c| c.name.as_str()).collect();
    // No magnetometer values were sent: no Mag channels; the quaternions came.
    assert_eq!(
        names,
        [
            "Acc_X", "Acc_Y", "Acc_Z", "Gyr_X", "Gyr_Y", "Gyr_Z", "Quat_W", "Quat_X", "Quat_Y",
            "Quat_Z"
        ]
    );
    let acc = rec.xyz(rec.acceleration_channels().unwrap());
    let gyr = rec.xyz(rec.gyroscope_channels().unwrap());
    for frame in 0..100usize {
        for k in 0..3 {
            let (a, g) = (acc[3 * frame + k], gyr[3 * frame + k]);
            if (50..60).contains(&frame) {
                assert!(a.is_nan() && g.is_nan(), "frame {frame} is a gap");
            } else {
                assert_eq!(a, value(frame as f64, k), "acc frame {frame}");
                assert_eq!(g, value(frame as f64, 3 + k), "gyr frame {frame}");
            }
        }
    }
    assert_eq!(rec.gaps.len(), 1);
    assert_eq!((rec.gaps[0].start, rec.gaps[0].missing), (50, 10));
}

#[test]
fn a_frame_not_after_the_last_stored_refuses_the_whole_batch() {
    let mut db = db();
    let m = start_recording(&mut db, "r", "", "2026-12-23T10:00:00Z")
        .unwrap()
        .motion_id;
    let sensors = [sensor("a", "s-a", None), sensor("b", "s-b", None)];
    let mut s = samples(0, 0..10);
    append_recording(&mut db, m, &sensors, &batch(&s), &extras("t")).unwrap();
    // A new batch: sensor b's frames are new, sensor a repeats frame 9.
    s = samples(1, 0..5);
    let again = samples(0, 9..10);
    s.sensor.extend(&again.sensor);
    s.frame.extend(&again.frame);
    s.acc.extend(&again.acc);
    s.gyr.extend(&again.gyr);
    s.mag.extend(&again.mag);
    s.quat.extend(&again.quat);
    let err = append_recording(&mut db, m, &sensors, &batch(&s), &extras("t")).unwrap_err();
    assert!(matches!(err, Error::Recording(_)), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("sample 5 of a: frame 9 is not after the last stored (9)"),
        "{msg}"
    );
    let rows = db
        .query("SELECT count(*) FROM imu_data", &[])
        .unwrap()
        .get::<i64>(0, 0)
        .unwrap();
    assert_eq!(
        rows, 10,
        "sensor b's five rows were rolled back with the batch"
    );
    // A sample of a sensor the list lacks, and arrays of the wrong length, are refused too.
    let stray = samples(2, 20..21);
    let msg = append_recording(&mut db, m, &sensors, &batch(&stray), &extras("t"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("sensor 2 is not among the 2 listed"), "{msg}");
    let mut short = samples(0, 20..22);
    short.acc.pop();
    let msg = append_recording(&mut db, m, &sensors, &batch(&short), &extras("t"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("acc has 5 values for 2 samples (needs 6)"),
        "{msg}"
    );
    let msg = append_recording(
        &mut db,
        999,
        &sensors,
        &batch(&samples(0, 0..1)),
        &extras("t"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("recording 999: is not in the open database"),
        "{msg}"
    );
}

#[test]
fn a_site_set_while_recording_applies_to_the_rows_already_stored() {
    let mut db = db();
    let m = start_recording(&mut db, "r", "", "2026-12-23T10:00:00Z")
        .unwrap()
        .motion_id;
    append_recording(
        &mut db,
        m,
        &[sensor("a", "s-a", None)],
        &batch(&samples(0, 0..10)),
        &extras("t"),
    )
    .unwrap();
    assert_eq!(imu_files(&mut db).unwrap()[0].site, None);
    append_recording(
        &mut db,
        m,
        &[sensor("a", "s-a", Some("lwrist"))],
        &batch(&samples(0, 10..20)),
        &extras("t"),
    )
    .unwrap();
    let joints = db
        .query(
            "SELECT DISTINCT j.name FROM imu_data d JOIN joints j ON j.id = d.joint_id",
            &[],
        )
        .unwrap();
    assert_eq!(joints.column::<String>(0).unwrap(), ["lwrist"]);
    let files = imu_files(&mut db).unwrap();
    assert_eq!(files[0].site, Some(Site::Lwrist));
    let meta = recording_meta(&mut db, m).unwrap().unwrap();
    assert_eq!(meta["sensors"]["a"]["site"], "lwrist");
    assert_eq!(
        meta["sensors"]["a"]["magUnit"], "uT",
        "what the page sent is kept"
    );
}

#[test]
fn typed_keywords_follow_the_import_mapping_and_span_the_recording() {
    let mut db = db();
    // The seeded hierarchy has `walk` (under `locomotion`); the importers find keywords by exact name.
    let m = start_recording(&mut db, "r", "walk; Walk, new thing\nnew  thing", "t0")
        .unwrap()
        .motion_id;
    append_recording(
        &mut db,
        m,
        &[sensor("a", "s-a", None)],
        &batch(&samples(0, 0..30)),
        &extras("t1"),
    )
    .unwrap();
    let rows = db
        .query(
            "SELECT k.keyword, p.keyword, n.startframe, n.endframe FROM annotations n \
             JOIN keywords k ON k.id = n.keyword_id LEFT JOIN keywords p ON p.id = k.parent_id \
             WHERE n.motion_id = ?1 AND n.annotator = ?2 ORDER BY k.keyword",
            &[m.into(), ANNOTATOR.into()],
        )
        .unwrap();
    let got: Vec<(String, Option<String>, i64, i64)> = (0..rows.len())
        .map(|r| {
            (
                rows.get(r, 0).unwrap(),
                rows.get(r, 1).unwrap(),
                rows.get(r, 2).unwrap(),
                rows.get(r, 3).unwrap(),
            )
        })
        .collect();
    let walking_parent: Option<String> = db
        .query(
            "SELECT p.keyword FROM keywords k LEFT JOIN keywords p ON p.id = k.parent_id \
             WHERE k.keyword = 'walk'",
            &[],
        )
        .unwrap()
        .get(0, 0)
        .unwrap();
    assert_ne!(walking_parent.as_deref(), Some("miscellaneous"));
    // Case-sensitive, as the importers' keyword rule: `Walk` is a new keyword (the
    // page's old copy of this rule matched it to `walk`).
    assert_eq!(
        got,
        [
            ("Walk".into(), Some("miscellaneous".into()), 0, 29),
            ("new thing".into(), Some("miscellaneous".into()), 0, 29),
            ("walk".into(), walking_parent, 0, 29),
        ]
    );
    // Changed annotations replace the recorder's rows.
    let mut x = extras("t2");
    x.annotations = Some("run".into());
    x.stopped_at = Some("t2".into());
    append_recording(
        &mut db,
        m,
        &[sensor("a", "s-a", None)],
        &batch(&samples(0, 30..40)),
        &x,
    )
    .unwrap();
    let words = db
        .query(
            "SELECT k.keyword, n.endframe FROM annotations n JOIN keywords k ON k.id = n.keyword_id \
             WHERE n.motion_id = ?1",
            &[m.into()],
        )
        .unwrap();
    assert_eq!(words.column::<String>(0).unwrap(), ["run"]);
    assert_eq!(words.column::<i64>(1).unwrap(), [39]);
    let stopped: Option<String> = db
        .query(
            "SELECT stopped_at FROM imu_recording WHERE motion_id = ?1",
            &[m.into()],
        )
        .unwrap()
        .get(0, 0)
        .unwrap();
    assert_eq!(stopped.as_deref(), Some("t2"));
}

#[test]
fn imported_files_list_their_site_from_the_path_and_their_one_actor() {
    let mut db = db();
    db.execute_batch(
        "INSERT INTO motion (id, name, file_type) VALUES (1, 'walk 1', 'imu'), (2, 'walk 2', 'imu');
         INSERT INTO actors (id, name, gender, height_cm, age_years) VALUES (1, 'P1', 'F', 166, 24), (2, 'P2', 'M', 180, 30);
         INSERT INTO actors_motion (actors_id, motion_id) VALUES (1, 1), (1, 2), (2, 2);
         INSERT INTO imu_sensor (id, device, serial) VALUES (1, 'Xsens', NULL);
         INSERT INTO imu_file (id, motion_id, path, frame_count, frame_rate) VALUES
           (1, 1, 'data/GaitData/1-1_lb.txt', 3, 100), (2, 2, 'x/derived_csv/HA_001/walk_rf.csv', 2, 50);
         INSERT INTO imu_data (imu_file_id, frame, sensor_id, acc_x_mps2, acc_y_mps2, acc_z_mps2) VALUES
           (1, 0, 1, 1, 2, 3), (1, 2, 1, 4, 5, 6), (2, 0, 1, 0, 0, 9.8), (2, 3, 1, 0, 0, 9.8);",
    )
    .unwrap();
    let files = imu_files(&mut db).unwrap();
    assert_eq!(files.len(), 2);
    let (w2, w1) = (&files[0], &files[1]);
    assert_eq!(
        (w1.motion.as_str(), w1.short_path.as_str()),
        ("walk 1", "GaitData/1-1_lb.txt")
    );
    assert_eq!(w1.site, Some(Site::Trunk));
    assert_eq!(
        w1.actor.as_ref().map(|a| (a.name.as_str(), a.height_cm)),
        Some(("P1", Some(166.0)))
    );
    assert!(!w1.gyroscope);
    assert_eq!(w2.short_path, "HA_001/walk_rf.csv");
    assert_eq!(w2.placement, Some("rf"));
    assert_eq!(w2.actors, "P1, P2");
    assert!(w2.actor.is_none(), "two actors: no single subject");
    // Rows past frame_count are read, with a warning; no gyroscope, no Gyr channels.
    let rec = stored_imu(&mut db, "imu_file", 2).unwrap();
    assert_eq!(rec.samples(), 4);
    assert_eq!(rec.channels.len(), 3);
    assert!(
        rec.warnings[0].contains("rows up to frame 3 although frame_count is 2"),
        "{:?}",
        rec.warnings
    );
    let msg = stored_imu(&mut db, "imu_file", 7).unwrap_err().to_string();
    assert_eq!(msg, "imu_file 7 is not in the open database");
    let msg = stored_imu(&mut db, "amc_file", 1).unwrap_err().to_string();
    assert!(msg.contains("no IMU table 'amc_file'"), "{msg}");
}
