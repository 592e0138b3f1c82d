//! `fewimu` — the command-line side of fewimu: the same Rust crates as the browser app,
//! for batch work on files.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod biometrics;
mod contacts;
mod convert;
mod db;
mod demo;
mod error;
mod inspect;
mod load;
mod preprocess;
mod reconstruct;
mod sensors;
mod virtual_imu;

use error::Error;

#[derive(Parser)]
#[command(
    name = "fewimu",
    version,
    about = "Full-body motion analysis from very few inertial sensors"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Pre-process a 3-axis accelerometer recording as the dissertation does (§3.3.1):
    /// resample (anti-aliased), moving average, then ‖a‖ − g. Reads Xsens MT / Awinda text,
    /// GENEActiv CSV and the Mobilise-D CSV as they are (rate from the file; packet-counter
    /// gaps are filled by linear interpolation and reported), or any delimited table
    /// whose header names the --columns (then --rate-in-hz is needed).
    Preprocess(PreprocessCmd),
    /// Print what a motion file holds: format, frames, rate, duration, labels, units,
    /// events, warnings (ASF/AMC, BVH, C3D, TRC, .mot/.sto, Xsens, GENEActiv, Mobilise-D).
    Inspect(InspectCmd),
    /// Convert between formats: to .bvh (from AMC/BVH), .c3d and .trc (from markers),
    /// .csv (joint positions, markers or IMU channels).
    Convert(ConvertCmd),
    /// Simulate IMUs on the bones of a motion, plus foot contacts, as CSV.
    VirtualImu(VirtualImuCmd),
    /// Ground contacts from a lower-trunk IMU (accelerometer + gyroscope).
    Contacts {
        #[command(subcommand)]
        command: ContactsCommand,
    },
    /// Gender, height and age from single walking steps of one IMU (dissertation ch. 4):
    /// evaluate, export the step features, train a model, predict.
    Biometrics {
        #[command(subcommand)]
        command: BiometricsCommand,
    },
    /// Full-body motion from accelerometers on both wrists and the lower trunk plus foot
    /// ground contacts (dissertation ch. 3): evaluate, build a knowledge base, time it.
    Reconstruct {
        #[command(subcommand)]
        command: ReconstructCommand,
    },
    /// Live-sensor byte streams (Xsens Xbus MTData2, the fewimu line protocol): make a
    /// device-like capture from recordings, or check a capture.
    Sensors {
        #[command(subcommand)]
        command: SensorsCommand,
    },
    /// Print the SQL that creates the motion database (SQLite, or PostgreSQL 15).
    Schema(SchemaCmd),
    /// Import motion files and folders into the motion database (a SQLite file, created
    /// if needed, or a postgres:// URL): ASF/AMC, BVH, C3D, TRC, Xsens and other IMU text.
    /// One transaction per file; files imported before (same bytes) are skipped. Prints
    /// a summary (`--json`: files, rows, seconds, errors, warnings); exit status 1 if any
    /// file failed.
    Import(ImportCmd),
    /// Run a saved query (schema/queries/) or SQL on a motion database.
    Query(QueryCmd),
    /// List the saved queries with their parameters, and the dissertation's as printed.
    Queries,
    /// Build the demo database (procedural motions, marked synthesized) into a new
    /// SQLite file.
    DemoDb(DemoDbCmd),
    /// PostgreSQL beyond one machine: create the schema with the data tables
    /// (`amc_data`, `bvh_data`, `c3d_data`, `xsens_data`, `imu_data`) hash-partitioned by
    /// file id, optionally with some partitions on a second server (postgres_fdw), before
    /// `import`.
    Partition(PartitionCmd),
}

#[derive(clap::Args)]
struct PartitionCmd {
    /// The database: `postgres://user@host:port/db` (its current schema, created if needed).
    #[arg(long)]
    db: String,
    /// Hash partitions per data table.
    #[arg(long, default_value_t = 4)]
    partitions: u32,
    /// A second server for some partitions: `postgres://user@host:port/db`, as the first
    /// server reaches it.
    #[arg(long)]
    remote: Option<String>,
    /// The partitions (remainders) that live on `--remote`, e.g. `2,3`.
    #[arg(long, value_delimiter = ',')]
    remainders: Vec<u32>,
    /// The schema on `--remote` that holds them.
    #[arg(long, default_value = "fewimu_shard")]
    remote_schema: String,
}

#[derive(Subcommand)]
enum ContactsCommand {
    /// Detect steps and per-frame contact states in one recording (Xsens, Mobilise-D CSV,
    /// GENEActiv): CSV `time_s,left,right` with C contact, S swing, U unreliable, or JSON.
    Detect(ContactsDetectCmd),
    /// Evaluate against a dataset's reference (Table 3.1 columns, initial-contact
    /// precision/recall/F1 at ±0.5 s and ±0.1 s, timing error, reliable frames).
    Eval(ContactsEvalCmd),
}

/// Forest options.
#[derive(clap::Args, Clone, Copy)]
struct ForestOpts {
    /// Trees per forest.
    #[arg(long, default_value_t = 400)]
    trees: usize,
    /// Seed of the forests and the folds.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Threads that grow trees (0 = all cores); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Seed of the 10-fold assignment (default: --seed), to vary the forests over fixed
    /// folds.
    #[arg(long)]
    fold_seed: Option<u64>,
    /// Bins per feature (2–65536): features with no more distinct values keep every
    /// threshold; 65536 makes every split exact.
    #[arg(long, default_value_t = 256)]
    max_bins: usize,
    /// Largest tree depth (default: unlimited, the dissertation's; a method may set one).
    #[arg(long)]
    max_depth: Option<usize>,
}

impl From<ForestOpts> for biometrics::ForestArgs {
    fn from(o: ForestOpts) -> Self {
        biometrics::ForestArgs {
            trees: o.trees,
            seed: o.seed,
            threads: o.threads,
            fold_seed: o.fold_seed,
            max_bins: o.max_bins,
            max_depth: o.max_depth,
        }
    }
}

#[derive(Subcommand)]
enum SensorsCommand {
    /// Encode recordings as a device would send them: IN… OUT.bin. Inputs are IMU text
    /// files the importers read (one sensor each, named after the file: `1-1_lb.txt` → `lb`;
    /// the packets a file lacks are not sent, so its counter jumps) or samples CSV files
    /// written by `decode --csv` (any number of sensors). The sensors' samples are
    /// interleaved by time; faults can be injected.
    Encode(SensorsEncodeCmd),
    /// Decode a capture (bytes as read from the serial port) and report what it holds:
    /// samples per sensor, checksum errors, dropped packets (from the packet counter),
    /// resyncs, discarded, malformed and truncated bytes, device events.
    Decode(SensorsDecodeCmd),
}

#[derive(Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once
enum ReconstructCommand {
    /// Reconstruct test motions from their simulated sensors, searching a knowledge base
    /// built from other motions (never the test motion itself), and report the RMS
    /// joint-position error (cm, root-aligned) and the time per stage, for every
    /// scenario × setup × method × contacts × M × I given.
    Eval(ReconstructEvalCmd),
    /// Build a knowledge base and write it to a .fwkb file and/or store it in the
    /// database as a derived entity (knowledge_base).
    Build(ReconstructBuildCmd),
    /// Per-frame stage times with the real base and with it tiled up to --frames (for
    /// timing only), default parameters, setup E, GCCMR.
    Bench(ReconstructBenchCmd),
}

#[derive(Subcommand)]
enum BiometricsCommand {
    /// Run every task (gender; height and age classes, also within each gender; height and
    /// age regression) × sensor × feature set × validation (stratified 10-fold over steps,
    /// leave one subject out) and print the tables; with --test, train on PATH and test on
    /// the subjects of the other folder.
    Eval(BiometricsEvalCmd),
    /// Write DIR/steps.csv: every step's subject, demographics, 56 features and its
    /// 10-fold fold per task (the input of scripts/bench/biometrics_sklearn.py).
    Features(BiometricsFeaturesCmd),
    /// Train the five tasks' forests on every subject of a dataset and save them
    /// (.bin compact, .json readable).
    Train(BiometricsTrainCmd),
    /// Estimate gender, height and age from one recording's steps with a saved model.
    Predict(BiometricsPredictCmd),
    /// Time training and prediction on a random matrix with random binary labels, one
    /// thread (the anchor: 10,000 × 56, 400 trees).
    Bench(BiometricsBenchCmd),
}

// One arguments struct per subcommand, each with its `run`.

#[derive(clap::Args)]
struct PreprocessCmd {
    /// The recording.
    file: PathBuf,
    /// x, y, z acceleration columns of a generic table, comma-separated (default
    /// `Acc_X,Acc_Y,Acc_Z` when the format is not recognised).
    #[arg(long, value_delimiter = ',')]
    columns: Option<Vec<String>>,
    /// The --columns are in g rather than m/s².
    #[arg(long)]
    g_units: bool,
    /// Sampling rate of the recording, Hz (overrides the file's).
    #[arg(long)]
    rate_in_hz: Option<f64>,
    /// Analysis rate, Hz.
    #[arg(long, default_value_t = 25.0)]
    rate_out_hz: f64,
    /// Moving-average window, samples at the analysis rate (odd).
    #[arg(long, default_value_t = 5)]
    window: usize,
    /// Gravity removed, m/s².
    #[arg(long, default_value_t = fewimu_signal::STANDARD_GRAVITY_MPS2)]
    g_mps2: f32,
    /// Output format.
    #[arg(long, value_enum, default_value_t = preprocess::Output::Csv)]
    format: preprocess::Output,
    /// JSON: the same as `--format json` (every command that can print JSON takes it).
    #[arg(long, conflicts_with = "format")]
    json: bool,
}

#[derive(clap::Args)]
struct InspectCmd {
    /// The file.
    file: PathBuf,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    load: LoadArgs,
}

#[derive(clap::Args)]
struct ConvertCmd {
    /// Input file.
    input: PathBuf,
    /// Output file; its extension chooses the format.
    output: PathBuf,
    #[command(flatten)]
    load: LoadArgs,
}

#[derive(clap::Args)]
struct VirtualImuCmd {
    /// AMC (with its ASF) or BVH.
    motion: PathBuf,
    /// A sensor: `BONE` or `BONE:x,y,z` (offset in the bone's frame, metres); repeat.
    #[arg(long = "sensor", required = true)]
    sensors: Vec<String>,
    /// Output rate, Hz (the motion is resampled first, anti-aliased).
    #[arg(long = "rate", default_value_t = 25.0)]
    rate_hz: f64,
    /// The CSV to write.
    #[arg(long = "out")]
    output: PathBuf,
    #[command(flatten)]
    load: LoadArgs,
}

#[derive(clap::Args)]
struct SchemaCmd {
    /// `sqlite` or `postgres`.
    #[arg(long, default_value = "sqlite")]
    dialect: String,
    /// Leave out the `*_indexes.sql` files.
    #[arg(long)]
    no_indexes: bool,
}

#[derive(clap::Args)]
struct ImportCmd {
    /// The database: `out.sqlite` or `postgres://user@host:port/db`.
    #[arg(long)]
    db: String,
    /// Whose motions: `human` (actors) or `quadruped` (animals).
    #[arg(long, default_value = "human")]
    schema: String,
    /// Collection name for files whose names do not give one.
    #[arg(long)]
    source: Option<String>,
    /// Mark the motions as synthesized.
    #[arg(long)]
    synthesized: bool,
    /// Build a new database without the secondary indexes (Table 2.4 comparison).
    #[arg(long)]
    no_indexes: bool,
    /// CMU trial descriptions: lines `<subject>_<trial> <description>`.
    #[arg(long)]
    descriptions: Option<PathBuf>,
    /// Annotation timestamp, ISO 8601 (default: now).
    #[arg(long)]
    timestamp: Option<String>,
    /// The summary as JSON (`files`, `rows` per table, `seconds`, `errors`, `warnings`, …)
    /// instead of text.
    #[arg(long)]
    json: bool,
    /// Files and folders.
    #[arg(required = true)]
    paths: Vec<PathBuf>,
}

#[derive(clap::Args)]
struct QueryCmd {
    /// The database (SQLite file or postgres:// URL).
    db: String,
    /// A saved query by name (`fewimu queries` lists them); `dissertation:<id>` runs one
    /// of the dissertation's queries as printed.
    #[arg(long, conflicts_with = "sql")]
    saved: Option<String>,
    /// SQL text; `:name` parameters take --param values.
    #[arg(long)]
    sql: Option<String>,
    /// A parameter, `name=value`; repeat.
    #[arg(long = "param")]
    params: Vec<String>,
    /// JSON (`columns`, `rows`, `row_count`, `ms`) instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct DemoDbCmd {
    /// The SQLite file to write (replaced if it exists).
    #[arg(long)]
    out: PathBuf,
    /// Annotation timestamp, ISO 8601 (default: a fixed date, so builds are
    /// reproducible).
    #[arg(long, default_value = "2026-01-01T00:00:00Z")]
    timestamp: String,
    /// The summary as JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ContactsDetectCmd {
    /// The recording.
    file: PathBuf,
    /// `gait` (the step detector), `dissertation` (§3.3) or `peaks` (the baseline).
    #[arg(long, value_enum, default_value_t = contacts::Method::Gait)]
    method: contacts::Method,
    /// Sensor-frame axis pointing forward, `x,y,z` (Mobilise-D: 0,0,1; an Xsens MTw
    /// flat on the lower back: 0,0,-1).
    #[arg(long, default_value = "0,0,1", value_parser = contacts::parse_axis)]
    forward: [f32; 3],
    /// The causal (live) detector: states final 0.24 s after each frame at 100 Hz,
    /// final contacts detected.
    #[arg(long)]
    stream: bool,
    /// With --stream: assume the final contacts (20 % of the step) instead.
    #[arg(long, requires = "stream")]
    assume_fc: bool,
    /// One JSON object instead of CSV.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ContactsEvalCmd {
    /// Dataset layout.
    #[arg(long, value_enum)]
    dataset: contacts::Dataset,
    /// The dataset's folder.
    path: PathBuf,
    /// `gait`, `dissertation` or `peaks` (the baseline).
    #[arg(long, value_enum, default_value_t = contacts::Method::Gait)]
    method: contacts::Method,
    /// Mobilise-D reference system.
    #[arg(long, value_enum, default_value_t = contacts::System::Indip)]
    reference: contacts::System,
    /// Override the dataset's forward axis, `x,y,z`.
    #[arg(long, value_parser = contacts::parse_axis)]
    forward: Option<[f32; 3]>,
    /// The causal (live) detector instead of the batch one; the JSON adds `latency_s`,
    /// the final contacts' F1 and the per-frame columns with final contacts assumed.
    #[arg(long)]
    stream: bool,
    /// With --stream: assume the final contacts (20 % of the step) instead.
    #[arg(long, requires = "stream")]
    assume_fc: bool,
    /// Only these subjects, comma-separated (Voisard: `1,2`; Mobilise-D: `HA_001`).
    #[arg(long, value_delimiter = ',')]
    subjects: Vec<String>,
    /// One JSON object (pooled metrics and a `trials` list).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ReconstructEvalCmd {
    /// The base: motion files and folders (AMC with their ASF, BVH), a .fwkb file, or
    /// with --db an SQL query selecting motions (a motion_id or id column).
    #[arg(long, num_args = 1.., required = true)]
    kb: Vec<String>,
    /// The database a --kb query runs on (SQLite file or postgres:// URL).
    #[arg(long)]
    db: Option<String>,
    /// Test motions: files and folders.
    #[arg(long, num_args = 1.., required = true)]
    test: Vec<PathBuf>,
    /// Sensor setups of Table 3.2 (A–H, or site numbers like "1 5"), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "E")]
    setup: Vec<String>,
    /// Retrieval methods, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "gccmr")]
    method: Vec<String>,
    /// GCCMR's contacts: the test motion's labels, or estimated from its trunk sensor.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "annotated")]
    contacts: Vec<reconstruct::ContactSource>,
    /// Scenarios of §3.5.2.1: db1 (all actors), db2 (the test actor only), db3 (other
    /// actors only); style (other styles only: Bandai Namco leave-one-style-out),
    /// comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "db1")]
    scenario: Vec<reconstruct::Scenario>,
    /// Add every base clip mirrored left↔right (the …M bases).
    #[arg(long)]
    mirror: bool,
    /// Sites on a skeleton whose joint names the rules do not know: a JSON file keyed by
    /// site (`{"left ankle": {"joint": "shin_L", "towards": "foot_L", "share": 0.9},
    /// "5": "pelvis"}`); the base keeps it.
    #[arg(long)]
    sites: Option<PathBuf>,
    /// Neighbours per frame (default: 4096 · N / 6·10⁵, at least 256).
    #[arg(long)]
    k: Option<usize>,
    /// Graph window M, comma-separated for a sweep.
    #[arg(long, value_delimiter = ',', default_value = "13")]
    window: Vec<usize>,
    /// Candidate poses I, comma-separated for a sweep.
    #[arg(long, value_delimiter = ',', default_value = "64")]
    candidates: Vec<usize>,
    /// Largest index step between a path's consecutive nodes.
    #[arg(long, default_value_t = 3)]
    max_step: usize,
    /// Most Gauss–Newton steps per frame.
    #[arg(long, default_value_t = 8)]
    iterations: usize,
    /// Candidate weights: exp(−(cost − best) / (KERNEL · best)); 0 weighs 1 / cost.
    #[arg(long, default_value_t = 0.1)]
    kernel: f64,
    /// Energy weights pose,motion,smooth,control (Eq. 3.8; docs/reconstruction.md).
    #[arg(long, value_delimiter = ',')]
    weights: Option<Vec<f64>>,
    /// Shares of the control term: LINEAR (the previous frame's measurement against
    /// the exact stencil) and TILT (this frame's, the linear part one frame behind).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 1.0])]
    control_split: Vec<f64>,
    /// Annotated contacts: frames either side of a change of state that count as
    /// unreliable.
    #[arg(long, default_value_t = 1)]
    contact_margin: usize,
    /// Contacts are unreliable where the trunk sensor (when the setup has it) is
    /// tilted more than this many degrees from upright; 180 never.
    #[arg(long, default_value_t = 45.0)]
    max_tilt: f64,
    /// Add accelerometer noise (Xsens MTx/MTw: 0.002 m/s²/√Hz, bias σ 0.02 m/s²).
    #[arg(long)]
    noise: bool,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Threads over the test motions (the per-frame times are per thread).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Also report each run's retrieval lower bound (`lower_bound_cm`: the closest base
    /// pose per frame, root-aligned, by brute force over the scenario's base).
    #[arg(long)]
    lower_bound: bool,
    /// One JSON object with a `runs` list.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ReconstructBuildCmd {
    /// Motion files and folders, or with --db an SQL query selecting motions.
    #[arg(long, num_args = 1.., required = true)]
    kb: Vec<String>,
    /// The database (where a query runs and --name stores the base).
    #[arg(long)]
    db: Option<String>,
    /// Name to store the base under in the database.
    #[arg(long)]
    name: Option<String>,
    /// Write the base to this .fwkb file.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Add every clip mirrored.
    #[arg(long)]
    mirror: bool,
    /// Sites on a skeleton whose joint names the rules do not know: a JSON file keyed by
    /// site (`{"left ankle": {"joint": "shin_L", "towards": "foot_L", "share": 0.9},
    /// "5": "pelvis"}`); the base keeps it.
    #[arg(long)]
    sites: Option<PathBuf>,
    /// The summary as JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ReconstructBenchCmd {
    /// Base motion files and folders.
    #[arg(long, num_args = 1.., required = true)]
    kb: Vec<String>,
    /// A test motion.
    #[arg(long, num_args = 1.., required = true)]
    test: Vec<PathBuf>,
    /// Frames of the tiled base.
    #[arg(long, default_value_t = 600_000)]
    frames: usize,
    /// Seconds per base.
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct SensorsEncodeCmd {
    /// `xbus` or `line`.
    #[arg(long)]
    protocol: String,
    /// Input files, then the output file.
    #[arg(num_args = 2.., required = true)]
    paths: Vec<PathBuf>,
    /// Sample rate, Hz (default: the inputs').
    #[arg(long)]
    rate_hz: Option<f64>,
    /// Line protocol: NDJSON sample lines instead of CSV.
    #[arg(long)]
    ndjson: bool,
    /// Line protocol: no `*HH` checksums.
    #[arg(long)]
    no_checksum: bool,
    /// Xbus real-number precision: f32, fp1220, fp1632, f64.
    #[arg(long, default_value = "f32")]
    precision: String,
    /// Garbage before every N-th frame (0: none).
    #[arg(long, default_value_t = 0)]
    garbage_every: usize,
    /// Bytes per garbage run.
    #[arg(long, default_value_t = 16)]
    garbage_len: usize,
    /// A checksum-breaking change in every N-th frame (0: none).
    #[arg(long, default_value_t = 0)]
    corrupt_every: usize,
    /// Leave out every N-th sample, as a dropped packet (0: none).
    #[arg(long, default_value_t = 0)]
    drop_every: usize,
    /// Seed of the fault generator.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct SensorsDecodeCmd {
    /// `xbus`, `line` or `auto`.
    #[arg(long, default_value = "auto")]
    protocol: String,
    /// The capture.
    input: PathBuf,
    /// Write the samples as CSV (readable by `encode`).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Feed the decoder in chunks of this many bytes, as reads from a port arrive.
    #[arg(long, default_value_t = 4096)]
    chunk: usize,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct BiometricsEvalCmd {
    /// Dataset layout (`voisard`: GaitData/<s>-<t>_{lb,lf,rf}.txt, <s>-<t>.json,
    /// participants.csv; `sisfall`: <subject>/D01_<subject>_R01.txt …, participants.csv).
    #[arg(long, value_enum, default_value = "voisard")]
    dataset: biometrics::Layout,
    /// The dataset's folders (several are combined: same layout, placement and rate).
    #[arg(required = true)]
    path: Vec<PathBuf>,
    /// Train on PATH, test on these folders' subjects (comma-separated or repeated).
    #[arg(long, value_delimiter = ',')]
    test: Vec<PathBuf>,
    /// Only these subjects: `dev` (the development split), `test` (the held-out
    /// subjects) or `all` (fewimu_biometrics::split).
    #[arg(long)]
    split: Option<String>,
    /// Train on the development subjects of PATH, test on its held-out ones.
    #[arg(long)]
    holdout_split: bool,
    /// Only these sensors (lb, lf, rf; waist for SisFall), comma-separated.
    #[arg(long, value_delimiter = ',')]
    sensor: Vec<String>,
    /// Only these tasks (gender, height, age, height_female, height_male, age_female,
    /// age_male, age_group, height_cm, age_years).
    #[arg(long, value_delimiter = ',')]
    task: Vec<String>,
    /// Feature sets of the dissertation's method (all, acc, gyr).
    #[arg(long, value_delimiter = ',')]
    features: Vec<String>,
    /// Methods: dissertation, gait, candidate (default: dissertation and gait).
    #[arg(long, value_delimiter = ',')]
    method: Vec<String>,
    /// The candidate method: a feature set (all, acc, gyr, gait, gait-step, all+gait),
    /// `:grouped` for the subject-grouped bootstrap.
    #[arg(long)]
    candidate: Option<String>,
    /// Only these validations (10fold, subject; also 10fold_steps, loso).
    #[arg(long, value_delimiter = ',')]
    validation: Vec<String>,
    #[command(flatten)]
    forest: ForestOpts,
    /// One JSON object with a `rows` list.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct BiometricsFeaturesCmd {
    /// Dataset layout.
    #[arg(long, value_enum, default_value = "voisard")]
    dataset: biometrics::Layout,
    /// The dataset's folders.
    #[arg(required = true)]
    path: Vec<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the folds.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(clap::Args)]
struct BiometricsTrainCmd {
    /// Dataset layout.
    #[arg(long, value_enum, default_value = "voisard")]
    dataset: biometrics::Layout,
    /// The dataset's folders.
    #[arg(required = true)]
    path: Vec<PathBuf>,
    /// Sensor placement (lb, lf, rf; waist for SisFall; default: the layout's first).
    #[arg(long)]
    sensor: Option<String>,
    /// Method: dissertation (the 56, bootstrap over steps) or gait.
    #[arg(long, default_value = "dissertation")]
    method: String,
    /// Feature set (all, acc, gyr, gait, gait-step, all+gait; default: the method's).
    #[arg(long)]
    features: Option<String>,
    #[command(flatten)]
    forest: ForestOpts,
    /// The model file (.bin or .json).
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
struct BiometricsPredictCmd {
    /// The recording (Xsens, Mobilise-D CSV, …: acceleration and gyroscope).
    file: PathBuf,
    /// The model file.
    #[arg(long)]
    model: PathBuf,
    /// One JSON object (steps, per-step probabilities, aggregates).
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct BiometricsBenchCmd {
    /// Rows.
    #[arg(long, default_value_t = 10_000)]
    rows: usize,
    /// Columns.
    #[arg(long, default_value_t = 56)]
    cols: usize,
    /// Trees.
    #[arg(long, default_value_t = 400)]
    trees: usize,
    /// One JSON object.
    #[arg(long)]
    json: bool,
}

/// How to read files whose format leaves something open.
#[derive(clap::Args)]
struct LoadArgs {
    /// The ASF skeleton of an AMC (default: the only .asf beside it or in ../asf/).
    #[arg(long)]
    asf: Option<PathBuf>,
    /// Frame rate of an AMC, Hz.
    #[arg(long)]
    amc_rate_hz: Option<f64>,
    /// Metres per BVH length unit (default 0.01: centimetres; CMU cgspeed BVH: 0.056444).
    #[arg(long)]
    bvh_unit_m: Option<f64>,
}

impl LoadArgs {
    fn options(self) -> load::LoadOptions {
        load::LoadOptions {
            asf: self.asf,
            bvh_length_unit_m: self.bvh_unit_m,
            amc_rate_hz: self.amc_rate_hz,
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // `fewimu … | head`: the reader left, which is not an error.
        Err(Error::Output(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fewimu: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), Error> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let out = &mut out;
    match cli.command {
        Command::Contacts { command } => match command {
            ContactsCommand::Detect(c) => c.run(out)?,
            ContactsCommand::Eval(c) => c.run(out)?,
        },
        Command::Biometrics { command } => match command {
            BiometricsCommand::Eval(c) => c.run(out)?,
            BiometricsCommand::Features(c) => c.run(out)?,
            BiometricsCommand::Train(c) => c.run(out)?,
            BiometricsCommand::Predict(c) => c.run(out)?,
            BiometricsCommand::Bench(c) => c.run(out)?,
        },
        Command::Reconstruct { command } => match command {
            ReconstructCommand::Eval(c) => c.run(out)?,
            ReconstructCommand::Build(c) => c.run(out)?,
            ReconstructCommand::Bench(c) => c.run(out)?,
        },
        Command::Sensors { command } => match command {
            SensorsCommand::Encode(c) => c.run(out)?,
            SensorsCommand::Decode(c) => c.run(out)?,
        },
        Command::Schema(c) => c.run(out)?,
        Command::Import(c) => c.run(out)?,
        Command::Query(c) => c.run(out)?,
        Command::DemoDb(c) => c.run(out)?,
        Command::Partition(c) => db::partition(
            &c.db,
            c.partitions,
            c.remote.as_deref(),
            &c.remainders,
            &c.remote_schema,
            out,
        )?,
        Command::Queries => queries(out)?,
        Command::Inspect(c) => inspect::run(&c.file, &c.load.options(), c.json, out)?,
        Command::Convert(c) => eprintln!(
            "fewimu: {}",
            convert::run(&c.input, &c.output, &c.load.options())?
        ),
        Command::VirtualImu(c) => eprintln!(
            "fewimu: {}",
            virtual_imu::run(
                &c.motion,
                &c.sensors,
                c.rate_hz,
                &c.output,
                &c.load.options()
            )?
        ),
        Command::Preprocess(c) => c.run(out)?,
    }
    out.flush()?;
    Ok(())
}

impl ContactsDetectCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let mode = contacts::mode(self.stream, self.assume_fc);
        contacts::detect(&self.file, self.method, mode, self.forward, self.json, out)
    }
}

impl ContactsEvalCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        contacts::eval(
            &contacts::EvalOptions {
                dataset: c.dataset,
                root: c.path,
                method: c.method,
                mode: contacts::mode(c.stream, c.assume_fc),
                system: c.reference,
                forward: c.forward,
                subjects: c.subjects,
                json: c.json,
            },
            out,
        )
    }
}

impl BiometricsEvalCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let split = self
            .split
            .as_deref()
            .map(|s| {
                fewimu_biometrics::split::Split::parse(s)
                    .ok_or_else(|| Error::Usage(format!("--split {s}: expected all, dev or test")))
            })
            .transpose()?;
        let candidate = self
            .candidate
            .as_deref()
            .map(|c| {
                let (set, grouped) = match c.strip_suffix(":grouped") {
                    Some(s) => (s, true),
                    None => (c, false),
                };
                fewimu_biometrics::model::parse_feature_set(set)
                    .map(|f| (f, grouped))
                    .ok_or_else(|| {
                        Error::Usage(format!(
                            "--candidate {c}: expected a feature set (all, acc, gyr, gait, \
                             gait-step, all+gait), optionally with :grouped"
                        ))
                    })
            })
            .transpose()?;
        let sel = biometrics::Selection {
            sensors: self.sensor,
            tasks: self.task,
            features: self.features,
            validations: self.validation,
            methods: self.method,
            candidate,
            split,
            holdout_split: self.holdout_split,
        };
        let forest = self.forest.into();
        biometrics::eval(
            self.dataset,
            &self.path,
            &self.test,
            &sel,
            forest,
            self.json,
            out,
        )
    }
}

impl BiometricsFeaturesCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        biometrics::features(self.dataset, &self.path, &self.out, self.seed, out)
    }
}

impl BiometricsTrainCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        biometrics::train(
            c.dataset,
            &c.path,
            c.sensor.as_deref(),
            &c.method,
            c.features.as_deref(),
            c.forest.into(),
            &c.out,
            out,
        )
    }
}

impl BiometricsPredictCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        biometrics::predict(&self.file, &self.model, self.json, out)
    }
}

impl BiometricsBenchCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        biometrics::bench(self.rows, self.cols, self.trees, self.json, out)
    }
}

impl ReconstructEvalCmd {
    /// `--control-split` as `[linear, tilt]`.
    fn control_split(&self) -> Result<[f64; 2], Error> {
        match self.control_split[..] {
            [a, b] => Ok([a, b]),
            _ => Err(Error::Usage(
                "--control-split: two numbers LINEAR,TILT".into(),
            )),
        }
    }

    /// `--weights`, or the defaults.
    fn weights(&self) -> Result<fewimu_reconstruction::SynthesisWeights, Error> {
        match self.weights.as_deref() {
            None => Ok(fewimu_reconstruction::SynthesisWeights::default()),
            Some(&[pose, motion, smooth, control]) => Ok(fewimu_reconstruction::SynthesisWeights {
                pose,
                motion,
                smooth,
                control,
            }),
            Some(_) => Err(Error::Usage(
                "--weights: four numbers pose,motion,smooth,control".into(),
            )),
        }
    }

    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let control_split = self.control_split()?;
        let weights = self.weights()?;
        let methods = self
            .method
            .iter()
            .map(|m| {
                fewimu_reconstruction::Method::parse(m)
                    .ok_or_else(|| Error::Usage(format!("--method {m}: expected gccmr or olng")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let c = self;
        let args = reconstruct::EvalArgs {
            kb: c.kb,
            db: c.db,
            test: c.test,
            setups: c.setup,
            methods,
            contacts: c.contacts,
            scenarios: c.scenario,
            mirror: c.mirror,
            sites: reconstruct::site_map(c.sites.as_deref())?,
            k: c.k,
            windows: c.window,
            candidates: c.candidates,
            max_step: c.max_step,
            iterations: c.iterations,
            kernel: c.kernel,
            weights,
            control_split,
            contact_margin: c.contact_margin,
            max_tilt_deg: (c.max_tilt < 180.0).then_some(c.max_tilt),
            noise: c.noise,
            seed: c.seed,
            threads: c.threads,
            lower_bound: c.lower_bound,
            json: c.json,
        };
        reconstruct::eval(&args, out)
    }
}

impl ReconstructBuildCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        if self.name.is_some() != self.db.is_some() && self.out.is_none() {
            return Err(Error::Usage(
                "reconstruct build: give --out FILE, or --db DB with --name NAME".into(),
            ));
        }
        let params = fewimu_reconstruction::BuildParams {
            mirror: self.mirror,
            sites: reconstruct::site_map(self.sites.as_deref())?,
            ..Default::default()
        };
        reconstruct::build(
            &self.kb,
            self.db.as_deref(),
            self.name.as_deref(),
            self.out.as_deref(),
            &params,
            self.json,
            out,
        )
    }
}

impl ReconstructBenchCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        reconstruct::bench(&c.kb, &c.test, c.frames, c.seconds, c.json, out)
    }
}

impl SensorsEncodeCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        sensors::encode(
            sensors::EncodeArgs {
                protocol: c.protocol,
                paths: c.paths,
                rate_hz: c.rate_hz,
                ndjson: c.ndjson,
                no_checksum: c.no_checksum,
                precision: c.precision,
                faults: fewimu_sensors::encode::Faults {
                    seed: c.seed,
                    garbage_every: c.garbage_every,
                    garbage_len: c.garbage_len,
                    corrupt_every: c.corrupt_every,
                    drop_every: c.drop_every,
                },
                json: c.json,
            },
            out,
        )
    }
}

impl SensorsDecodeCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        sensors::decode(
            &c.protocol,
            &c.input,
            c.csv.as_deref(),
            c.chunk,
            c.json,
            out,
        )
    }
}

impl SchemaCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let d = match self.dialect.as_str() {
            "sqlite" => fewimu_motiondb::Dialect::Sqlite,
            "postgres" | "postgresql" => fewimu_motiondb::Dialect::Postgres,
            other => {
                return Err(Error::Usage(format!(
                    "--dialect {other}: expected sqlite or postgres"
                )))
            }
        };
        let i = if self.no_indexes {
            fewimu_motiondb::Indexes::Without
        } else {
            fewimu_motiondb::Indexes::With
        };
        let sql = fewimu_motiondb::schema_sql(d, i).map_err(|e| Error::Db("schema".into(), e))?;
        write!(out, "{sql}")?;
        Ok(())
    }
}

impl ImportCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let subjects = match self.schema.as_str() {
            "human" => fewimu_motiondb::import::Subjects::Human,
            "quadruped" => fewimu_motiondb::import::Subjects::Quadruped,
            other => {
                return Err(Error::Usage(format!(
                    "--schema {other}: expected human or quadruped"
                )))
            }
        };
        let c = self;
        let ok = db::import(
            db::ImportArgs {
                db: c.db,
                subjects,
                source: c.source,
                synthesized: c.synthesized,
                no_indexes: c.no_indexes,
                descriptions: c.descriptions,
                timestamp: c.timestamp,
                paths: c.paths,
                json: c.json,
            },
            out,
        )?;
        out.flush()?;
        if !ok {
            return Err(Error::Usage(
                "some files were not imported (see above)".into(),
            ));
        }
        Ok(())
    }
}

impl QueryCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let c = self;
        db::query(
            &c.db,
            c.saved.as_deref(),
            c.sql.as_deref(),
            &c.params,
            c.json,
            out,
        )
    }
}

impl DemoDbCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        db::demo(&self.out, &self.timestamp, self.json, out)
    }
}

/// `fewimu queries`: the saved queries with their parameters.
fn queries(out: &mut impl Write) -> Result<(), Error> {
    for q in fewimu_motiondb::saved_queries().map_err(|e| Error::Db("queries".into(), e))? {
        let params: Vec<String> = q
            .params
            .iter()
            .map(|p| format!("{}={} ({})", p.name, p.default, p.kind.name()))
            .collect();
        writeln!(
            out,
            "{}\t[{}] {} {}",
            q.name,
            q.schema,
            q.title,
            params.join(" ")
        )?;
    }
    for q in fewimu_motiondb::dissertation_queries() {
        writeln!(
            out,
            "{}{}\t[dissertation] {}",
            db::DISSERTATION,
            q.id,
            q.title
        )?;
    }
    Ok(())
}

impl PreprocessCmd {
    fn run(self, out: &mut impl Write) -> Result<(), Error> {
        let opts = preprocess::Options {
            columns: self.columns.as_deref(),
            unit_g: self.g_units,
            rate_in_hz: self.rate_in_hz,
            rate_out_hz: self.rate_out_hz,
            window: self.window,
            g_mps2: self.g_mps2,
            output: if self.json {
                preprocess::Output::Json
            } else {
                self.format
            },
        };
        preprocess::run(&self.file, &opts, out)
    }
}
