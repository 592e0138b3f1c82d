//! The files of `schema/`, compiled in, and their application to an engine.

use crate::dialect::{to_dialect, Dialect};
use crate::engine::{transaction, Engine};
use crate::error::Result;
use crate::migrate::{migrate, Migration};

/// What a schema file does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FileKind {
    /// `CREATE TABLE IF NOT EXISTS …`.
    Tables,
    /// Rows every database starts with (`INSERT OR IGNORE`).
    Seed,
    /// `CREATE INDEX IF NOT EXISTS …` (files named `*_indexes.sql`).
    Indexes,
}

/// One file of `schema/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SchemaFile {
    /// File name, e.g. `001_motion.sql`.
    pub name: &'static str,
    /// What it does.
    pub kind: FileKind,
    /// Its text, SQLite dialect, as written.
    pub sql: &'static str,
}

macro_rules! schema_file {
    ($name:literal, $kind:ident) => {
        SchemaFile {
            name: $name,
            kind: FileKind::$kind,
            sql: include_str!(concat!("../../../schema/", $name)),
        }
    };
}

/// Every file of `schema/`, in name order (the order they run in). A test checks this
/// list against the folder.
pub const SCHEMA_FILES: &[SchemaFile] = &[
    schema_file!("001_motion.sql", Tables),
    schema_file!("002_skeleton.sql", Tables),
    schema_file!("003_amc.sql", Tables),
    schema_file!("004_c3d.sql", Tables),
    schema_file!("005_xsens.sql", Tables),
    schema_file!("006_bvh.sql", Tables),
    schema_file!("007_trc.sql", Tables),
    schema_file!("008_imu.sql", Tables),
    schema_file!("009_physics.sql", Tables),
    schema_file!("010_keywords_seed.sql", Seed),
    schema_file!("011_c3d_analog.sql", Tables),
    schema_file!("012_sources.sql", Tables),
    schema_file!("013_knowledge_base.sql", Tables),
    schema_file!("014_sensor_recording.sql", Tables),
    schema_file!("015_biometrics_model.sql", Tables),
    schema_file!("020_quadruped.sql", Tables),
    schema_file!("900_indexes.sql", Indexes),
    schema_file!("920_quadruped_indexes.sql", Indexes),
];

/// Whether to build the B-tree indexes of the `*_indexes.sql` files (dissertation
/// §2.1.5.1). The indexes the engines build for primary keys and UNIQUE constraints
/// exist either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Indexes {
    /// Every file.
    With,
    /// Every file except the index files (for the Table 2.4 comparison, or to load in
    /// bulk and call [`apply_indexes`] afterwards).
    Without,
}

fn selected(indexes: Indexes) -> impl Iterator<Item = &'static SchemaFile> {
    SCHEMA_FILES
        .iter()
        .filter(move |f| indexes == Indexes::With || f.kind != FileKind::Indexes)
}

/// The schema as one SQL text in `dialect`: the selected files in order, each preceded
/// by a `-- file: <name>` line.
pub fn schema_sql(dialect: Dialect, indexes: Indexes) -> Result<String> {
    let mut out = String::new();
    for f in selected(indexes) {
        out.push_str("-- file: ");
        out.push_str(f.name);
        out.push('\n');
        out.push_str(&to_dialect(f.sql, dialect, f.name)?);
        out.push('\n');
    }
    Ok(out)
}

/// Creates the schema in `engine` (in its dialect), in one transaction (so call it
/// outside one), after migrating an image of an older schema ([`migrate`], whose
/// report it returns). Idempotent: applying it to a database that has it changes nothing.
pub fn apply_schema<E: Engine + ?Sized>(engine: &mut E, indexes: Indexes) -> Result<Migration> {
    let migration = migrate(engine)?;
    let dialect = engine.dialect();
    let texts = selected(indexes)
        .map(|f| to_dialect(f.sql, dialect, f.name))
        .collect::<Result<Vec<_>>>()?;
    transaction(engine, |e| {
        texts.iter().try_for_each(|sql| e.execute_batch(sql))
    })?;
    Ok(migration)
}

/// Creates the indexes of the `*_indexes.sql` files (after a bulk load into a database
/// built with [`Indexes::Without`]), in one transaction (so call it outside one).
/// Idempotent.
pub fn apply_indexes<E: Engine + ?Sized>(engine: &mut E) -> Result<()> {
    let dialect = engine.dialect();
    let texts = SCHEMA_FILES
        .iter()
        .filter(|f| f.kind == FileKind::Indexes)
        .map(|f| to_dialect(f.sql, dialect, f.name))
        .collect::<Result<Vec<_>>>()?;
    transaction(engine, |e| {
        texts.iter().try_for_each(|sql| e.execute_batch(sql))
    })
}
