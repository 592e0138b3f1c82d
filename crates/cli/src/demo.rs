//! `fewimu demo-db`: the demo image every visitor opens — the procedural motions of
//! `fewimu_motiondb::demo`, plus what the live views need so that they work without any
//! other data: a stored knowledge base and a stored biometrics model, both built from
//! every demo subject except [`HELD_OUT_ACTOR`] (whose walks are the replay's test).

use crate::error::Error;
use fewimu_biometrics::model::feature_set_name;
use fewimu_biometrics::{
    segment_steps, step_features, Demographics, FeatureSet, ForestParams, Gender, Model, Recording,
    SegmentParams, StepTable,
};
use fewimu_motiondb::demo::{DEMO_SOURCE, HELD_OUT_ACTOR};
use fewimu_motiondb::{Engine, KnowledgeBaseRecord};
use serde_json::{json, Value};

/// Name of the demo image's stored knowledge base.
pub const DEMO_BASE: &str = "demo (all but demo-174cm)";
/// Name of the demo image's stored biometrics model.
pub const DEMO_MODEL: &str = "demo lower back (synthetic, all but demo-174cm)";
/// Trees per task of the demo model: fewer than the dissertation's 400, so the image
/// stays small; the estimate of a synthetic subject does not need more.
const DEMO_TREES: usize = 100;

/// The query that selects the base's motions.
pub fn base_query() -> String {
    format!(
        "SELECT m.id FROM motion m WHERE m.source = '{DEMO_SOURCE}' AND NOT EXISTS \
         (SELECT 1 FROM actors_motion am JOIN actors a ON a.id = am.actors_id \
         WHERE am.motion_id = m.id AND a.name = '{HELD_OUT_ACTOR}') ORDER BY m.id"
    )
}

/// Builds the base into the SQLite file `db` and stores it; returns a summary.
pub fn store_base(db: &str, created: &str) -> Result<Value, Error> {
    let query = base_query();
    let (kb, build_ms, notes) = crate::reconstruct::base_from_db(
        db,
        &query,
        &fewimu_reconstruction::BuildParams::default(),
    )?;
    let (mut engine, _) = crate::db::open(db)?;
    let dberr = |e| Error::Db(db.to_owned(), e);
    let takes = fewimu_motiondb::skeletal_takes_of_query(engine.as_mut(), &query)
        .map_err(dberr)?
        .takes
        .iter()
        .map(|t| t.kb_take())
        .collect::<Vec<_>>();
    let bytes = kb.to_bytes();
    let record = KnowledgeBaseRecord {
        name: DEMO_BASE.to_owned(),
        query: Some(query),
        params_json: json!({"rate_hz": kb.rate_hz(), "mirror": false, "left_out_actor": HELD_OUT_ACTOR, "synthesized": true}).to_string(),
        rate_hz: kb.rate_hz(),
        frame_count: kb.frames() as i64,
        clip_count: kb.clips().len() as i64,
        mirrored: kb.mirrored(),
        format_version: i64::from(fewimu_reconstruction::kb::FORMAT_VERSION),
        created: created.to_owned(),
        build_ms: Some(build_ms),
        takes,
        bytes,
    };
    fewimu_motiondb::put_knowledge_base(engine.as_mut(), &record).map_err(dberr)?;
    Ok(
        json!({"name": DEMO_BASE, "frames": record.frame_count, "clips": record.clip_count,
              "takes": record.takes.len(), "bytes": record.bytes.len(), "notes": notes}),
    )
}

/// One labelled lower-back recording of the demo: (actor, gender, height, age, rate,
/// acc, gyr).
struct Labelled {
    actor: String,
    demographics: Demographics,
    rate_hz: f64,
    acc: Vec<f32>,
    gyr: Vec<f32>,
}

fn lower_back_recordings(e: &mut dyn Engine, db: &str) -> Result<Vec<Labelled>, Error> {
    let dberr = |err| Error::Db(db.to_owned(), err);
    let files = e
        .query(
            "SELECT f.id, f.frame_rate, a.name, a.gender, a.height_cm, a.age_years FROM imu_file f \
             JOIN actors_motion am ON am.motion_id = f.motion_id JOIN actors a ON a.id = am.actors_id \
             JOIN motion m ON m.id = f.motion_id \
             WHERE m.source = ?1 AND a.name <> ?2 AND EXISTS (SELECT 1 FROM imu_data d JOIN joints j \
             ON j.id = d.joint_id WHERE d.imu_file_id = f.id AND j.name = 'lowerback') ORDER BY f.id",
            &[DEMO_SOURCE.into(), HELD_OUT_ACTOR.into()],
        )
        .map_err(dberr)?;
    let mut out = Vec::new();
    for r in 0..files.len() {
        let file: i64 = files.get(r, 0).map_err(dberr)?;
        let gender: Option<String> = files.get(r, 3).map_err(dberr)?;
        let rows = e
            .query(
                "SELECT acc_x_mps2, acc_y_mps2, acc_z_mps2, gyr_x_rads, gyr_y_rads, gyr_z_rads \
                 FROM imu_data WHERE imu_file_id = ?1 ORDER BY frame",
                &[file.into()],
            )
            .map_err(dberr)?;
        let (mut acc, mut gyr) = (Vec::new(), Vec::new());
        for i in 0..rows.len() {
            for k in 0..3 {
                acc.push(rows.get::<f64>(i, k).map_err(dberr)? as f32);
                gyr.push(rows.get::<f64>(i, 3 + k).map_err(dberr)? as f32);
            }
        }
        out.push(Labelled {
            actor: files.get(r, 2).map_err(dberr)?,
            demographics: Demographics {
                gender: gender.as_deref().and_then(Gender::parse),
                height_cm: files.get(r, 4).map_err(dberr)?,
                age_years: files
                    .get::<Option<i64>>(r, 5)
                    .map_err(dberr)?
                    .map(|a| a as f64),
            },
            rate_hz: files.get(r, 1).map_err(dberr)?,
            acc,
            gyr,
        });
    }
    Ok(out)
}

/// Trains the lower-back model on the demo subjects (all but the held-out one) and
/// stores it in the SQLite file `db`; returns a summary.
pub fn store_model(db: &str, created: &str) -> Result<Value, Error> {
    let (mut engine, _) = crate::db::open(db)?;
    let recordings = lower_back_recordings(engine.as_mut(), db)?;
    let bio = |what: &str| {
        let what = what.to_owned();
        move |e: fewimu_biometrics::Error| {
            Error::Usage(format!("demo biometrics model: {what}: {e}"))
        }
    };
    let mut subjects: Vec<String> = Vec::new();
    let mut demographics = Vec::new();
    let mut table = StepTable::default();
    let mut rate_hz = None;
    let params = SegmentParams::for_sensor("lb");
    for r in &recordings {
        let rec = Recording::new(r.rate_hz, &r.acc, &r.gyr).map_err(bio(&r.actor))?;
        let seg = segment_steps(&rec, &params).map_err(bio(&r.actor))?;
        let features = step_features(&rec, &seg.steps).map_err(bio(&r.actor))?;
        let index = match subjects.iter().position(|s| *s == r.actor) {
            Some(i) => i,
            None => {
                subjects.push(r.actor.clone());
                demographics.push(r.demographics);
                subjects.len() - 1
            }
        };
        table.push(index, &features).map_err(bio(&r.actor))?;
        rate_hz.get_or_insert(r.rate_hz);
    }
    let rate_hz = rate_hz
        .ok_or_else(|| Error::Usage("demo biometrics model: no lower-back recording".into()))?;
    let forest = ForestParams {
        trees: DEMO_TREES,
        ..ForestParams::default()
    };
    let mut model = Model::train(
        &table,
        &demographics,
        "lb",
        FeatureSet::All,
        rate_hz,
        &forest,
    )
    .map_err(bio("training"))?;
    model.subjects = subjects.clone();
    let record = fewimu_motiondb::BiometricsModelRecord {
        name: DEMO_MODEL.to_owned(),
        placement: "lb".to_owned(),
        feature_set: feature_set_name(FeatureSet::All).to_owned(),
        rate_hz,
        trained_subjects: model.trained_subjects as i64,
        trained_steps: model.trained_steps as i64,
        subjects,
        synthesized: true,
        created: created.to_owned(),
        bytes: model.to_bytes(),
    };
    fewimu_motiondb::put_biometrics_model(engine.as_mut(), &record)
        .map_err(|e| Error::Db(db.to_owned(), e))?;
    Ok(
        json!({"name": DEMO_MODEL, "subjects": record.trained_subjects, "steps": record.trained_steps,
              "trees_per_task": DEMO_TREES, "bytes": record.bytes.len()}),
    )
}
