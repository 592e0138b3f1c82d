//! The fewimu motion database (dissertation chapter 2): the schema of `schema/` applied
//! to SQLite or PostgreSQL, an SQL-engine trait the rest of the mapping is written
//! against, and the hierarchical keyword vocabulary.
//!
//! - [`Engine`]: execute a batch, execute or query with bound parameters, rows as typed
//!   [`Value`]s, transactions ([`transaction`]). SQL given to an engine is written in the
//!   SQLite dialect with `?1`, `?2`, … placeholders; the SQL of this crate is portable to
//!   PostgreSQL 15 apart from those placeholders.
//! - [`SqliteEngine`] (feature `native`): rusqlite with a bundled SQLite. In the browser,
//!   the wasm crate implements [`Engine`] over sql.js.
//! - [`apply_schema`] / [`schema_sql`]: every file of `schema/` in name order, with or
//!   without the index files ([`Indexes`]), in either [`Dialect`]; [`to_dialect`] is the
//!   one place where the SQLite text becomes PostgreSQL.
//! - [`insert_keyword`], [`descendants`], [`ancestors`]: the keyword hierarchy.
//! - [`put_knowledge_base`], [`knowledge_bases`], [`knowledge_base_bytes`]: stored motion
//!   knowledge bases (for full-body reconstruction); [`skeletal_takes_of_query`]: the
//!   skeletal takes of the motions a query selects.
//!
//! The crate does no file I/O: the schema is compiled in with `include_str!`.
//!
//! ```
//! # #[cfg(feature = "native")] {
//! use fewimu_motiondb::{apply_schema, descendants, insert_keyword, Indexes, SqliteEngine};
//! let mut db = SqliteEngine::open_in_memory()?;
//! apply_schema(&mut db, Indexes::With)?;
//! insert_keyword(&mut db, "jumping jack", Some("sports"))?;
//! let under_sports: Vec<String> =
//!     descendants(&mut db, "sports")?.into_iter().map(|k| k.keyword).collect();
//! assert!(under_sports.contains(&"jumping jack".to_owned()));
//! # }
//! # Ok::<(), fewimu_motiondb::Error>(())
//! ```

pub mod datasets;
pub mod demo;
mod dialect;
mod engine;
mod error;
mod frames;
pub mod import;
mod imu;
mod keywords;
mod knowledge;
mod library;
pub mod migrate;
mod models;
#[cfg(feature = "postgres")]
pub mod partition;
mod physics;
mod playback;
#[cfg(feature = "postgres")]
mod postgres;
mod queries;
mod recording;
mod schema;
mod sites;
#[cfg(feature = "native")]
mod sqlite;
mod tensor;
mod value;

pub use dialect::{to_dialect, Dialect};
pub use engine::{has_table, multi_row_insert, transaction, whole_rows, Engine};
pub use error::{Error, Result};
pub use frames::{
    decode_blob, frames_from_rows, load_frames, put_frame_blob, refresh_frame_blob, Frames,
    FRAME_TABLES,
};
pub use imu::{imu_files, short_path, stored_imu, ActorInfo, ImuFile, IMU_TABLES};
pub use keywords::{ancestors, descendants, insert_keyword, keyword_id, Keyword};
pub use knowledge::{
    delete_knowledge_base, foot_contact_labels, knowledge_base_bytes, knowledge_base_takes,
    knowledge_bases, put_knowledge_base, skeletal_takes_of_query, KnowledgeBaseInfo,
    KnowledgeBaseRecord, KnowledgeBaseTake, QueryTakes, TakeRef, FOOT_CONTACT_KEYWORDS,
};
pub use library::{
    default_base_query, first_skeletal_take, has_knowledge_bases, missing_motions, motion_detail,
    motion_number, search_motions, search_options, skeletal_motions, AnnotationSpan, FoundMotion,
    ImuPlacement, KeywordCount, MotionDetail, MotionSearch, NamedQuery, SearchOptions,
    SearchResult, SkeletalMotion, TakeEvent, TakeInfo, SEARCH_LIMIT,
};
pub use models::{
    biometrics_model_bytes, biometrics_models, put_biometrics_model, BiometricsModelRecord,
};
pub use playback::{skeletal_take, StoredTake, SKELETAL_TABLES};
#[cfg(feature = "postgres")]
pub use postgres::PgEngine;
pub use queries::{
    bind_named, bind_values, dissertation_queries, parse_saved_query, run_saved, saved_queries,
    saved_query, DissertationQuery, Param, ParamType, SavedQuery, QUERY_FILES,
};
pub use recording::{
    append_recording, keywords_of, recording_meta, start_recording, AppendExtras, Appended, Batch,
    Started, ANNOTATOR, MAX_EVENTS, MAX_KEYWORD_CHARS, NEW_KEYWORD_PARENT,
};
pub use schema::{
    apply_indexes, apply_schema, schema_sql, FileKind, Indexes, SchemaFile, SCHEMA_FILES,
};
pub use sites::Site;
#[cfg(feature = "native")]
pub use sqlite::SqliteEngine;
pub use tensor::{motion_tensor, time_normalise, MotionTensor, TensorSpec};
pub use value::{FromValue, Rows, Value};
