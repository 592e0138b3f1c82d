//! `fewimu` — the command-line side of fewimu: the same Rust crates as the browser app,
//! for batch work on files.

use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod convert;
mod error;
mod inspect;
mod load;
mod preprocess;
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
    Preprocess {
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
    },
    /// Print what a motion file holds: format, frames, rate, duration, labels, units,
    /// events, warnings (ASF/AMC, BVH, C3D, TRC, .mot/.sto, Xsens, GENEActiv, Mobilise-D).
    Inspect {
        /// The file.
        file: PathBuf,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Convert between formats: to .bvh (from AMC/BVH), .c3d and .trc (from markers),
    /// .csv (joint positions, markers or IMU channels).
    Convert {
        /// Input file.
        input: PathBuf,
        /// Output file; its extension chooses the format.
        output: PathBuf,
        #[command(flatten)]
        load: LoadArgs,
    },
    /// Simulate IMUs on the bones of a motion, plus foot contacts, as CSV.
    VirtualImu {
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
    },
    /// Print the SQL that creates the motion database.
    Schema,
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
    match cli.command {
        Command::Schema => write!(out, "{}", fewimu::SCHEMA_SQL)?,
        Command::Inspect { file, json, load } => {
            inspect::run(&file, &load.options(), json, &mut out)?
        }
        Command::Convert {
            input,
            output,
            load,
        } => eprintln!(
            "fewimu: {}",
            convert::run(&input, &output, &load.options())?
        ),
        Command::VirtualImu {
            motion,
            sensors,
            rate_hz,
            output,
            load,
        } => {
            eprintln!(
                "fewimu: {}",
                virtual_imu::run(&motion, &sensors, rate_hz, &output, &load.options())?
            );
        }
        Command::Preprocess {
            file,
            columns,
            g_units,
            rate_in_hz,
            rate_out_hz,
            window,
            g_mps2,
            format,
        } => {
            let opts = preprocess::Options {
                columns: columns.as_deref(),
                unit_g: g_units,
                rate_in_hz,
                rate_out_hz,
                window,
                g_mps2,
                output: format,
            };
            preprocess::run(&file, &opts, &mut out)?;
        }
    }
    out.flush()?;
    Ok(())
}
