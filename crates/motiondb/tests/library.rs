//! The motion library on the demo image: searches agree with plain SQL written here
//! (the oracle), a motion's detail lists its takes, sensors and annotations, and the
//! IMU files list every virtual sensor at its site.

use fewimu_motiondb::demo::{build_demo, DEMO_SOURCE};
use fewimu_motiondb::{
    apply_schema, default_base_query, imu_files, missing_motions, motion_detail, search_motions,
    search_options, skeletal_motions, Engine, Error, Indexes, MotionSearch, Site, SqliteEngine,
};

fn demo() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("an in-memory database");
    apply_schema(&mut db, Indexes::With).expect("the schema");
    let s = build_demo(&mut db, "2026-01-01T00:00:00Z").expect("the demo");
    assert!(s.errors.is_empty(), "{:?}", s.errors);
    db
}

fn ids(db: &mut SqliteEngine, sql: &str) -> Vec<i64> {
    db.query(sql, &[]).expect(sql).column(0).expect("ids")
}

/// One demo image for every check (it takes seconds to generate).
#[test]
fn the_library_on_the_demo_image() {
    let mut db = demo();
    searches_agree_with_plain_sql(&mut db);
    a_motions_detail_lists_its_take_sensors_and_annotations(&mut db);
    skeletal_motions_the_default_query_and_the_virtual_sensors(&mut db);
}

fn searches_agree_with_plain_sql(db: &mut SqliteEngine) {
    let opts = search_options(db).expect("ok");
    assert!(opts.sources.contains(&DEMO_SOURCE.to_owned()));
    assert!(opts.actors.iter().any(|a| a == "demo-174cm"));
    let walk = opts
        .keywords
        .iter()
        .find(|k| k.keyword == "walk")
        .expect("ok");
    assert!(walk.motions > 0);

    let all = search_motions(db, &MotionSearch::default()).expect("ok");
    let want = ids(db, "SELECT id FROM motion ORDER BY name, id");
    assert_eq!(all.motions.iter().map(|m| m.id).collect::<Vec<_>>(), want);
    assert_eq!(all.total, want.len());

    // An event takes the keywords below it: `locomotion` finds the walks and the runs.
    let loco = search_motions(
        db,
        &MotionSearch {
            event: Some(" locomotion ".into()),
            ..MotionSearch::default()
        },
    )
    .expect("ok");
    let want = ids(
        db,
        "SELECT DISTINCT m.id FROM motion m JOIN annotations n ON n.motion_id = m.id \
         JOIN keywords k ON k.id = n.keyword_id LEFT JOIN keywords p ON p.id = k.parent_id \
         WHERE k.keyword = 'locomotion' OR p.keyword = 'locomotion' \
            OR p.parent_id = (SELECT id FROM keywords WHERE keyword = 'locomotion') \
         ORDER BY m.name, m.id",
    );
    assert!(!want.is_empty());
    assert_eq!(loco.motions.iter().map(|m| m.id).collect::<Vec<_>>(), want);

    let by_actor = search_motions(
        db,
        &MotionSearch {
            actor: Some("demo-174cm".into()),
            ..MotionSearch::default()
        },
    )
    .expect("ok");
    let want = ids(
        db,
        "SELECT m.id FROM motion m JOIN actors_motion am ON am.motion_id = m.id \
         JOIN actors a ON a.id = am.actors_id WHERE a.name = 'demo-174cm' ORDER BY m.name, m.id",
    );
    assert_eq!(
        by_actor.motions.iter().map(|m| m.id).collect::<Vec<_>>(),
        want
    );
    assert!(by_actor.motions.iter().all(|m| m.playable));

    let err = search_motions(
        db,
        &MotionSearch {
            event: Some("noSuchKeyword".into()),
            ..MotionSearch::default()
        },
    )
    .expect_err("an error");
    assert!(matches!(err, Error::Query(_)));
    assert!(
        err.to_string().contains("no keyword 'noSuchKeyword'"),
        "{err}"
    );
}

fn a_motions_detail_lists_its_take_sensors_and_annotations(db: &mut SqliteEngine) {
    let id = ids(db, "SELECT id FROM motion ORDER BY id LIMIT 1")[0];
    let d = motion_detail(db, id).expect("ok");
    let skel = d
        .skeletal
        .as_ref()
        .expect("a demo motion has a skeletal take");
    let want: (String, i64) = {
        let r = db
            .query(
                "SELECT 'bvh_file', id FROM bvh_file WHERE motion_id = ?1 UNION ALL \
                 SELECT 'amc_file', id FROM amc_file WHERE motion_id = ?1",
                &[id.into()],
            )
            .expect("ok");
        (r.get(0, 0).expect("ok"), r.get(0, 1).expect("ok"))
    };
    assert_eq!((skel.table.clone(), skel.file_id), want);
    assert_eq!(d.actors.len(), 1);
    // Three virtual sensors, one per site of the reconstruction.
    let mut joints: Vec<&str> = d.imus.iter().map(|p| p.joint.as_str()).collect();
    joints.sort_unstable();
    assert_eq!(joints, ["lowerback", "lwrist", "rwrist"]);
    assert!(!d.annotations.is_empty());
    assert!(d.annotations.windows(2).all(|w| w[0].start <= w[1].start));
    let msg = motion_detail(db, 987_654)
        .expect_err("an error")
        .to_string();
    assert_eq!(msg, "motion 987654 is not in the database");
    assert_eq!(missing_motions(db, &[id, 987_654]).expect("ok"), [987_654]);
}

fn skeletal_motions_the_default_query_and_the_virtual_sensors(db: &mut SqliteEngine) {
    let motions = skeletal_motions(db, 2000).expect("ok");
    let want = ids(
        db,
        "SELECT count(*) FROM motion m WHERE EXISTS (SELECT 1 FROM bvh_file b WHERE b.motion_id = m.id) \
         OR EXISTS (SELECT 1 FROM amc_file a WHERE a.motion_id = m.id)",
    )[0];
    assert_eq!(motions.len() as i64, want);
    assert_eq!(skeletal_motions(db, 3).expect("ok").len(), 3);
    let q = default_base_query(db).expect("ok");
    assert_eq!(q.name, DEMO_SOURCE);
    assert_eq!(ids(db, &q.sql).len() as i64, want);

    let files = imu_files(db).expect("ok");
    let motions_with_imus = ids(db, "SELECT count(DISTINCT motion_id) FROM imu_file")[0];
    assert_eq!(files.len() as i64, 3 * motions_with_imus);
    for site in [Site::Trunk, Site::Lwrist, Site::Rwrist] {
        let n = files.iter().filter(|f| f.site == Some(site)).count() as i64;
        assert_eq!(n, motions_with_imus, "{site:?}");
    }
    assert!(files.iter().all(|f| f.actor.is_some() && f.gyroscope));
}
