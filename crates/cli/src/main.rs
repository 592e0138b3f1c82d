//! `fewimu` — the command-line side of fewimu: the same Rust crates as the browser app,
//! for batch work on files.

use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod table;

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
    /// resample (anti-aliased), moving average, then ‖a‖ − g. Reads a delimited text table
    /// (tab, comma, semicolon or spaces) whose header row names the three columns; lines
    /// before the header (e.g. `Acquisition frequency: 100 Hz`) are skipped.
    Preprocess {
        /// The recording.
        file: PathBuf,
        /// The x, y, z acceleration columns in m/s², comma-separated.
        #[arg(long, default_value = "Acc_X,Acc_Y,Acc_Z", value_delimiter = ',')]
        columns: Vec<String>,
        /// Sampling rate of the recording, Hz.
        #[arg(long)]
        rate_in_hz: f64,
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
        #[arg(long, value_enum, default_value_t = Format::Csv)]
        format: Format,
    },
    /// Print the SQL that creates the motion database.
    Schema,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    /// `time_s,dyn_acc_mps2` rows.
    Csv,
    /// One JSON object: rate, sample count, summary statistics and the samples.
    Json,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fewimu: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), table::Error> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    match cli.command {
        Command::Schema => write!(out, "{}", fewimu::SCHEMA_SQL)?,
        Command::Preprocess {
            file,
            columns,
            rate_in_hz,
            rate_out_hz,
            window,
            g_mps2,
            format,
        } => {
            if columns.len() != 3 {
                return Err(table::Error::Usage(format!(
                    "--columns needs the x, y, z columns, got {}: {columns:?}",
                    columns.len()
                )));
            }
            let bytes = std::fs::read(&file).map_err(|source| table::Error::Io {
                path: file.clone(),
                source,
            })?;
            let table = table::read(&file, &bytes, &columns)?;
            let params = fewimu_signal::PreprocessParams {
                rate_in_hz,
                rate_out_hz,
                window,
                g_mps2,
            };
            let dyn_acc =
                fewimu_signal::preprocess_acc(&table.values, params).map_err(|source| {
                    table::Error::Signal {
                        path: file.clone(),
                        source,
                    }
                })?;
            match format {
                Format::Csv => {
                    writeln!(out, "time_s,dyn_acc_mps2")?;
                    for (k, a) in dyn_acc.iter().enumerate() {
                        writeln!(out, "{:.4},{a:.6}", k as f64 / rate_out_hz)?;
                    }
                }
                Format::Json => {
                    let n = dyn_acc.len().max(1) as f64;
                    let mean = dyn_acc.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
                    let rms =
                        (dyn_acc.iter().map(|&v| f64::from(v).powi(2)).sum::<f64>() / n).sqrt();
                    let summary = serde_json::json!({
                        "file": file.display().to_string(),
                        "frames_in": table.values.len() / 3,
                        "rate_in_hz": rate_in_hz,
                        "rate_out_hz": rate_out_hz,
                        "window": window,
                        "frames_out": dyn_acc.len(),
                        "mean_mps2": mean,
                        "rms_mps2": rms,
                        "dyn_acc_mps2": dyn_acc,
                    });
                    serde_json::to_writer(&mut out, &summary).map_err(std::io::Error::from)?;
                    writeln!(out)?;
                }
            }
        }
    }
    out.flush()?;
    Ok(())
}
