//! The demo database: what the generator made is what the tables hold.

use fewimu_kinematics::gait::generate;
use fewimu_motiondb::demo::{build_demo, demo_clips, demo_subjects, DEMO_SOURCE, HELD_OUT_ACTOR};
use fewimu_motiondb::{apply_schema, run_saved, Engine, Indexes, SqliteEngine};

fn count(db: &mut SqliteEngine, sql: &str) -> i64 {
    db.query(sql, &[]).expect(sql).get(0, 0).expect("count")
}

#[test]
fn demo_database_holds_the_generated_clips() {
    let mut db = SqliteEngine::open_in_memory().unwrap();
    apply_schema(&mut db, Indexes::With).unwrap();
    let s = build_demo(&mut db, "2026-01-01T00:00:00Z").expect("demo");
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    let clips = demo_clips();
    assert_eq!(
        count(&mut db, "SELECT count(*) FROM motion"),
        clips.len() as i64
    );
    assert_eq!(
        count(
            &mut db,
            "SELECT count(*) FROM motion WHERE synthesized = 1 AND source = 'fewimu demo'"
        ),
        clips.len() as i64
    );
    let mut slots_by_actor = std::collections::HashMap::new();
    for c in &clips {
        let clip = generate(&c.params).unwrap();
        let frames = clip.motion.frames() as i64;
        let m: i64 = db
            .query(
                "SELECT id FROM motion WHERE name = ?1",
                &[c.name.as_str().into()],
            )
            .unwrap()
            .get(0, 0)
            .unwrap();
        let f: i64 = db
            .query(
                "SELECT frame_count FROM amc_file WHERE motion_id = ?1",
                &[m.into()],
            )
            .unwrap()
            .get(0, 0)
            .unwrap();
        assert_eq!(f, frames, "{}", c.name);
        // Contact spans: one annotation per run of contact frames, counted here.
        for (side, kw) in ["left foot contact", "right foot contact"]
            .iter()
            .enumerate()
        {
            let runs = (0..clip.contacts.len())
                .filter(|&i| clip.contacts[i][side] && (i == 0 || !clip.contacts[i - 1][side]))
                .count() as i64;
            let got: i64 = db
                .query("SELECT count(*) FROM annotations a JOIN keywords k ON k.id = a.keyword_id WHERE a.motion_id = ?1 AND k.keyword = ?2", &[m.into(), (*kw).into()])
                .unwrap()
                .get(0, 0)
                .unwrap();
            assert_eq!(got, runs, "{} {kw}", c.name);
        }
        // Three virtual IMUs per frame, the trunk's specific force about g on average.
        let imu: i64 = db.query("SELECT count(*) FROM imu_data d JOIN imu_file f ON f.id = d.imu_file_id WHERE f.motion_id = ?1", &[m.into()]).unwrap().get(0, 0).unwrap();
        assert_eq!(imu, 3 * frames);
        // One file per sensor, each holding one sensor at one joint, as a device records.
        let per_file = db
            .query("SELECT f.path, count(DISTINCT d.sensor_id), count(DISTINCT d.joint_id), count(*), min(s.serial) FROM imu_file f JOIN imu_data d ON d.imu_file_id = f.id JOIN imu_sensor s ON s.id = d.sensor_id WHERE f.motion_id = ?1 GROUP BY f.id ORDER BY f.path", &[m.into()])
            .unwrap();
        assert_eq!(per_file.len(), 3, "{}: one imu_file per sensor", c.name);
        let mut serials = Vec::new();
        for r in 0..per_file.len() {
            let (sensors, joints, n): (i64, i64, i64) = (
                per_file.get(r, 1).unwrap(),
                per_file.get(r, 2).unwrap(),
                per_file.get(r, 3).unwrap(),
            );
            assert_eq!((sensors, joints, n), (1, 1, frames), "{}", c.name);
            let serial: String = per_file.get(r, 4).unwrap();
            // Every replay protocol can send it as a sensor id.
            assert!(
                serial.len() <= 32
                    && serial
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b"_.-".contains(&b)),
                "{serial}"
            );
            serials.push(serial);
        }
        assert_eq!(
            serials,
            ["virtual-lowerback", "virtual-lwrist", "virtual-rwrist"]
        );
        let g: f64 = db
            .query("SELECT avg(acc_x_mps2*acc_x_mps2 + acc_y_mps2*acc_y_mps2 + acc_z_mps2*acc_z_mps2) FROM imu_data d JOIN imu_file f ON f.id = d.imu_file_id JOIN joints j ON j.id = d.joint_id WHERE f.motion_id = ?1 AND j.name = 'lowerback'", &[m.into()])
            .unwrap()
            .get(0, 0)
            .unwrap();
        let g = g.sqrt(); // RMS specific force (this SQLite has no sqrt)
        assert!(
            (9.0..16.0).contains(&g) && (c.class != "walk" || (g - 9.81).abs() < 1.0),
            "{}: RMS |a| of the trunk {g}",
            c.name
        );
        let slots = clip
            .motion
            .skeleton
            .joints()
            .iter()
            .filter(|j| !j.channels.is_empty())
            .count() as i64;
        // `walk` has the circle walks below it in the hierarchy.
        if c.class == "walk" || c.class == "walkLeftCircle" {
            *slots_by_actor.entry(c.actor.clone()).or_insert(0) += frames * slots;
        }
        let actor = db.query("SELECT a.name, a.gender, a.height_cm, a.age_years FROM actors a JOIN actors_motion am ON am.actors_id = a.id WHERE am.motion_id = ?1", &[m.into()]).unwrap();
        assert_eq!(actor.get::<String>(0, 0).unwrap(), c.actor);
        let subject = demo_subjects()
            .into_iter()
            .find(|s| s.actor == c.actor)
            .unwrap();
        assert_eq!(actor.get::<String>(0, 1).unwrap(), subject.gender);
        assert_eq!(actor.get::<f64>(0, 2).unwrap(), c.params.height_m * 100.0);
        assert_eq!(actor.get::<i64>(0, 3).unwrap(), subject.age_years);
    }
    // The held-out subject walks, and both genders are among the others (a model can train).
    assert!(clips
        .iter()
        .any(|c| c.actor == HELD_OUT_ACTOR && c.class == "walk"));
    let genders = count(
        &mut db,
        &format!("SELECT count(DISTINCT gender) FROM actors WHERE name <> '{HELD_OUT_ACTOR}'"),
    );
    assert_eq!(genders, 2);
    assert_eq!(
        count(&mut db, "SELECT count(*) FROM imu_sensor"),
        3,
        "one virtual sensor per site"
    );
    // A saved query over the demo: every AMC row of one actor's walks.
    for (actor, rows) in slots_by_actor {
        let got = run_saved(
            &mut db,
            "amc_data_of_event",
            &[
                ("event".into(), "walk".into()),
                ("actor".into(), actor.clone()),
                ("source".into(), DEMO_SOURCE.into()),
            ],
        )
        .unwrap();
        assert_eq!(got.len() as i64, rows, "{actor}");
    }
    // Building again into the same database adds nothing.
    let tables = [
        "motion",
        "annotations",
        "amc_data",
        "imu_data",
        "actors",
        "keywords",
    ];
    let before: Vec<i64> = tables
        .iter()
        .map(|t| count(&mut db, &format!("SELECT count(*) FROM {t}")))
        .collect();
    build_demo(&mut db, "2026-01-01T00:00:00Z").unwrap();
    let after: Vec<i64> = tables
        .iter()
        .map(|t| count(&mut db, &format!("SELECT count(*) FROM {t}")))
        .collect();
    assert_eq!(before, after);
    assert!(db
        .query("PRAGMA foreign_key_check", &[])
        .unwrap()
        .is_empty());
}

#[test]
fn foot_contact_labels_read_back_the_generators_contacts() {
    let mut db = SqliteEngine::open_in_memory().unwrap();
    apply_schema(&mut db, Indexes::With).unwrap();
    build_demo(&mut db, "2026-01-01T00:00:00Z").expect("demo");
    for c in demo_clips().iter().take(3) {
        let clip = generate(&c.params).unwrap();
        let m: i64 = db
            .query(
                "SELECT id FROM motion WHERE name = ?1",
                &[c.name.as_str().into()],
            )
            .unwrap()
            .get(0, 0)
            .unwrap();
        let labels = fewimu_motiondb::foot_contact_labels(&mut db, m, clip.motion.frames())
            .unwrap()
            .expect("the demo annotates contacts");
        assert_eq!(labels, clip.contacts, "{}", c.name);
        assert!(labels.iter().any(|l| l[0]) && labels.iter().any(|l| !l[1]));
    }
    // A motion without contact annotations has none.
    db.execute(
        "INSERT INTO motion (id, name, file_type) VALUES (9999, 'bare', 'amc')",
        &[],
    )
    .unwrap();
    assert_eq!(
        fewimu_motiondb::foot_contact_labels(&mut db, 9999, 10).unwrap(),
        None
    );
}
