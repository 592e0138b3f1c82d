//! Skeletal takes read back from the database against the same files read directly by
//! the format readers (the oracle): joint positions of every frame agree, through the
//! frame blob and through the relational rows; bad stored data gets an error naming the
//! take, frame and channel.

use fewimu_formats::{asf_amc, bvh};
use fewimu_motiondb::import::{import_files, ImportOptions, SourceFile, Subjects};
use fewimu_motiondb::{apply_schema, skeletal_take, Engine, Indexes, SqliteEngine};
use fewimu_testdata::data_dir;

fn fresh() -> SqliteEngine {
    let mut db = SqliteEngine::open_in_memory().expect("db");
    apply_schema(&mut db, Indexes::With).expect("schema");
    db
}

fn source(rel: &str) -> Option<SourceFile> {
    let dir = data_dir()?;
    Some(SourceFile::new(
        rel,
        std::fs::read(dir.join(rel)).expect("read"),
    ))
}

fn import(db: &mut SqliteEngine, files: &[SourceFile], options: &ImportOptions) {
    let summary = import_files(db, files, options, &mut |_, _, _| true);
    assert!(summary.errors.is_empty(), "{:?}", summary.errors);
}

fn take_id(db: &mut SqliteEngine, table: &str, path: &str) -> i64 {
    db.query(
        &format!("SELECT id FROM {table} WHERE path = ?1"),
        &[path.into()],
    )
    .expect("id")
    .get(0, 0)
    .expect("one take")
}

/// Largest joint-position difference, metres; panics when the shapes differ.
fn max_diff_m(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len(), "position arrays differ in length");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

const HDM05_ASF: &str = "hdm05_asf_amc/asf/HDM_bd.asf";
const HDM05_AMC: &str = "hdm05_asf_amc/amc/HDM_bd_throwBasketball_001_120.amc";
const CMU_ASF: &str = "cmu_asf_amc/02/02.asf";
const CMU_AMC: &str = "cmu_asf_amc/02/02_01.amc";

#[test]
fn amc_takes_match_the_file_reader() {
    let (Some(asf), Some(amc), Some(casf), Some(camc)) = (
        source(HDM05_ASF),
        source(HDM05_AMC),
        source(CMU_ASF),
        source(CMU_AMC),
    ) else {
        return;
    };
    for blobs in [true, false] {
        let mut db = fresh();
        let options = ImportOptions {
            frame_blobs: blobs,
            physics: false,
            ..ImportOptions::default()
        };
        import(
            &mut db,
            &[asf.clone(), amc.clone(), casf.clone(), camc.clone()],
            &options,
        );
        for (asf_file, amc_file, rate) in [(&asf, &amc, 120.0), (&casf, &camc, 120.0)] {
            let parsed = asf_amc::read_asf(&asf_file.bytes).expect("asf");
            let oracle = asf_amc::read_amc_with(&parsed, &amc_file.bytes, rate).expect("amc");
            let id = take_id(&mut db, "amc_file", &amc_file.path);
            let take = skeletal_take(&mut db, "amc_file", id).expect("take");
            assert_eq!(take.file_table, "amc_file");
            assert_eq!(take.path, amc_file.path);
            assert_eq!(take.motion.frames(), oracle.frames());
            assert_eq!(take.motion.rate_hz, rate);
            let names = |m: &fewimu_kinematics::Motion| {
                let mut n: Vec<String> =
                    m.skeleton.joints().iter().map(|j| j.name.clone()).collect();
                n.sort();
                n
            };
            assert_eq!(names(&take.motion), names(&oracle));
            // Same joints, possibly in another order: compare by name.
            let (p, q) = (take.motion.joint_positions(), oracle.joint_positions());
            let (nj, oj) = (take.motion.skeleton.len(), oracle.skeleton.len());
            let order: Vec<usize> = oracle
                .skeleton
                .joints()
                .iter()
                .map(|j| {
                    take.motion
                        .skeleton
                        .joints()
                        .iter()
                        .position(|k| k.name == j.name)
                        .expect("joint")
                })
                .collect();
            let mut worst = 0.0f32;
            for f in 0..oracle.frames() {
                for (j, &k) in order.iter().enumerate() {
                    for c in 0..3 {
                        worst =
                            worst.max((p[(f * nj + k) * 3 + c] - q[(f * oj + j) * 3 + c]).abs());
                    }
                }
            }
            // f32 storage of the file's values (to 6 decimals): well under a millimetre.
            assert!(
                worst < 5e-4,
                "{} (blobs {blobs}): positions differ by {worst} m",
                amc_file.path
            );
        }
    }
}

#[test]
fn bvh_takes_match_the_file_reader() {
    let Some(dog) = source("mann_dog_mocap_bvh/D1_001_KAN01_001.bvh") else {
        return;
    };
    let Some(human) = source("bvh_misc_bvhtoolbox/test_freebvh.bvh") else {
        return;
    };
    for blobs in [true, false] {
        for (file, subjects, unit) in [
            (&dog, Subjects::Quadruped, 0.01),
            (&human, Subjects::Human, 0.0254),
        ] {
            let mut db = fresh();
            let options = ImportOptions {
                subjects,
                frame_blobs: blobs,
                physics: false,
                bvh_length_unit_m: unit,
                ..ImportOptions::default()
            };
            import(&mut db, std::slice::from_ref(file), &options);
            let oracle = bvh::read_with(
                &file.bytes,
                &bvh::ReadOptions {
                    length_unit_m: unit,
                },
            )
            .expect("bvh")
            .motion;
            let id = take_id(&mut db, "bvh_file", &file.path);
            let take = skeletal_take(&mut db, "bvh_file", id).expect("take");
            assert_eq!(take.motion.frames(), oracle.frames());
            assert!((take.motion.rate_hz - oracle.rate_hz).abs() < 1e-9);
            let names: Vec<&str> = take
                .motion
                .skeleton
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect();
            let oracle_names: Vec<&str> = oracle
                .skeleton
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect();
            assert_eq!(names, oracle_names, "{}: joint order", file.path);
            let d = max_diff_m(&take.motion.joint_positions(), &oracle.joint_positions());
            assert!(
                d < 5e-4,
                "{} (blobs {blobs}): positions differ by {d} m",
                file.path
            );
        }
    }
}

#[test]
fn bad_stored_takes_get_errors_naming_the_take() {
    let (Some(asf), Some(amc)) = (source(HDM05_ASF), source(HDM05_AMC)) else {
        return;
    };
    let mut db = fresh();
    let options = ImportOptions {
        frame_blobs: false,
        physics: false,
        ..ImportOptions::default()
    };
    import(&mut db, &[asf, amc], &options);
    let id = take_id(&mut db, "amc_file", HDM05_AMC);

    let e = skeletal_take(&mut db, "amc_file", id + 100)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("amc_file {}", id + 100)) && e.contains("no such take"),
        "{e}"
    );
    let e = skeletal_take(&mut db, "c3d_file", 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c3d_file") && e.contains("amc_file, bvh_file"),
        "{e}"
    );

    // A value lost from the rows: the error names the frame and the channel.
    db.execute(
        "UPDATE amc_data SET rx = NULL WHERE amc_file_id = ?1 AND frame = 7 AND joint_id = \
         (SELECT id FROM joints WHERE name = 'lfemur')",
        &[id.into()],
    )
    .expect("update");
    let e = skeletal_take(&mut db, "amc_file", id)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&format!("amc_file {id}")) && e.contains("frame 7") && e.contains("lfemur.rx"),
        "{e}"
    );

    // A skeleton row with a dof the ASF does not know.
    db.execute(
        "UPDATE amc_data SET rx = 0 WHERE amc_file_id = ?1 AND rx IS NULL",
        &[id.into()],
    )
    .expect("restore");
    assert!(skeletal_take(&mut db, "amc_file", id).is_ok());
    db.execute(
        "UPDATE skeleton SET dof = 'rx qq' WHERE joint_id = (SELECT id FROM joints WHERE name = 'lfemur')",
        &[],
    )
    .expect("update");
    let e = skeletal_take(&mut db, "amc_file", id)
        .unwrap_err()
        .to_string();
    assert!(e.contains("skeleton") && e.contains("qq"), "{e}");
}
