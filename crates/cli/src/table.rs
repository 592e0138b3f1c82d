//! A delimited numeric table: enough to feed the pre-processing from any IMU text export
//! until the formats crate reads each vendor's format properly.

use std::path::{Path, PathBuf};

/// What can go wrong reading a table or processing it; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Writing the output failed.
    #[error("writing output: {0}")]
    Output(#[from] std::io::Error),
    /// The command line is inconsistent.
    #[error("{0}")]
    Usage(String),
    /// The file is not text.
    #[error("{}: byte {byte}: not UTF-8 text", path.display())]
    NotText { path: PathBuf, byte: usize },
    /// No line names all the columns.
    #[error("{}: no header line names all of the columns {columns:?}", path.display())]
    NoHeader { path: PathBuf, columns: Vec<String> },
    /// A row is too short or a value is not a number.
    #[error("{}:{line}: column '{column}': {problem}", path.display())]
    BadValue {
        path: PathBuf,
        line: usize,
        column: String,
        problem: String,
    },
    /// The pre-processing rejected the data or the parameters.
    #[error("{}: {source}", path.display())]
    Signal {
        path: PathBuf,
        source: fewimu_signal::Error,
    },
}

/// The requested columns, frames × columns row-major.
pub struct Table {
    pub values: Vec<f32>,
}

fn split(line: &str) -> Vec<&str> {
    let delimiter = ['\t', ',', ';'].into_iter().find(|d| line.contains(*d));
    match delimiter {
        Some(d) => line.split(d).map(str::trim).collect(),
        None => line.split_whitespace().collect(),
    }
}

/// Reads the named columns of the first header line that names them all; every
/// non-empty line after it is a row.
pub fn read(path: &Path, bytes: &[u8], columns: &[String]) -> Result<Table, Error> {
    let text = std::str::from_utf8(bytes).map_err(|e| Error::NotText {
        path: path.to_owned(),
        byte: e.valid_up_to(),
    })?;
    let mut lines = text.lines().enumerate();
    let indices = loop {
        let Some((_, line)) = lines.next() else {
            return Err(Error::NoHeader {
                path: path.to_owned(),
                columns: columns.to_vec(),
            });
        };
        let fields = split(line);
        let found: Option<Vec<usize>> = columns
            .iter()
            .map(|c| fields.iter().position(|f| f == c))
            .collect();
        if let Some(found) = found {
            break found;
        }
    };
    let mut values = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields = split(line);
        for (&col, name) in indices.iter().zip(columns) {
            let bad = |problem: String| Error::BadValue {
                path: path.to_owned(),
                line: i + 1,
                column: name.clone(),
                problem,
            };
            let field = fields.get(col).ok_or_else(|| {
                bad(format!(
                    "row has {} fields, the column is field {}",
                    fields.len(),
                    col + 1
                ))
            })?;
            let v: f32 = field
                .parse()
                .map_err(|_| bad(format!("'{field}' is not a number")))?;
            values.push(v);
        }
    }
    Ok(Table { values })
}
