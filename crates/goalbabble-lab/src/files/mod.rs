//! The result files, one typed schema per file format, shared by the writer and every reader
//! (docs/files.md is the reference): `epochs.csv` ([`epochs`]), `summary.json` ([`summary`]),
//! `model.json` ([`model`]), `checkpoint.json` ([`checkpoint`]), `train_targets.csv` and
//! `test_targets.csv` ([`targets`]), `oarbf_queries.csv` ([`queries`]), `interest.csv`
//! ([`interest`]), `robot.csv` ([`robot`]), `reps.csv` ([`reps`]), `table1.csv` ([`table`]) and `tune.csv` ([`tune`]).
//! Every file is written to a temporary name and renamed ([`write_atomic`]), so a crash never
//! leaves half a file; a result file is first recorded in its folder's manifest ([`manifest`],
//! [`write_result`]), so that goalbabble can tell its own files from a user's. Numbers are
//! written so that they read back exactly.

pub mod checkpoint;
pub mod epochs;
pub mod interest;
pub mod manifest;
pub mod model;
pub mod queries;
pub mod reps;
pub mod robot;
pub mod summary;
pub mod table;
pub mod targets;
pub mod tune;

use crate::cells::{csv_cell, csv_uncell};
use std::io::Write;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// What is wrong with a result file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FileError {
    /// It cannot be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// It cannot be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// Not JSON at all.
    #[error("{path}: not JSON (truncated or corrupt?): {message}")]
    NotJson {
        /// The file.
        path: String,
        /// What the parser said.
        message: String,
    },
    /// A JSON file of another kind.
    #[error("{path}: not a goalbabble {what} (its format is {found}, expected {expected:?})")]
    Format {
        /// The file.
        path: String,
        /// What it should be ("model", "checkpoint").
        what: &'static str,
        /// Its `format` tag, or "missing".
        found: String,
        /// The tag expected.
        expected: &'static str,
    },
    /// A version this build does not read.
    #[error("{path}: {what} version {found} is not supported (this build reads version {expected})")]
    Version {
        /// The file.
        path: String,
        /// What it is.
        what: &'static str,
        /// Its `version`, or "missing".
        found: String,
        /// The version this build reads.
        expected: u32,
    },
    /// The right kind of file with wrong content.
    #[error("{path}: malformed {what}: {message}")]
    Malformed {
        /// The file.
        path: String,
        /// What it is.
        what: &'static str,
        /// What is wrong.
        message: String,
    },
}

/// The prefix of goalbabble's temporary files: `.goalbabble-tmpPID.NAME` while `NAME` is written.
pub const TEMP_PREFIX: &str = ".goalbabble-tmp";

/// The temporary file this process writes `path` through (in the same folder, its extension kept).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!("{TEMP_PREFIX}{}.{name}", std::process::id()))
}

/// The process and the file name of a temporary file's name made by [`temp_path`].
pub fn temp_of(file_name: &str) -> Option<(u32, &str)> {
    let (pid, name) = file_name.strip_prefix(TEMP_PREFIX)?.split_once('.')?;
    Some((pid.parse().ok()?, name))
}

/// Writes `bytes` to `path` atomically (a synced temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let err = |e: std::io::Error| FileError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(err)?;
    let tmp = temp_path(path);
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        // A full disk or a file size limit: no half-written temporary file stays behind.
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(err)
}

/// Writes the result file `dir/name`: records it in `dir`'s manifest, then writes it atomically.
pub fn write_result(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), FileError> {
    manifest::record(dir, name)?;
    write_atomic(&dir.join(name), bytes)
}

/// A file's text.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    std::fs::read_to_string(path).map_err(|e| FileError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Parses a versioned JSON document and checks its `format` and `version` tags before the rest.
pub(crate) fn versioned<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
    what: &'static str,
    format: &'static str,
    version: u32,
) -> Result<T, FileError> {
    let head: serde_json::Value = serde_json::from_str(text).map_err(|e| FileError::NotJson {
        path: source.into(),
        message: e.to_string(),
    })?;
    let tag = |key: &str| head.get(key).map_or("missing".to_string(), |v| v.to_string());
    if head.get("format").and_then(|f| f.as_str()) != Some(format) {
        return Err(FileError::Format {
            path: source.into(),
            what,
            found: tag("format"),
            expected: format,
        });
    }
    if head.get("version").and_then(|v| v.as_u64()) != Some(version as u64) {
        return Err(FileError::Version {
            path: source.into(),
            what,
            found: tag("version"),
            expected: version,
        });
    }
    serde_json::from_value(head).map_err(|e| FileError::Malformed {
        path: source.into(),
        what,
        message: e.to_string(),
    })
}

/// A JSON document of type `T` (no format tag).
pub(crate) fn json<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
    what: &'static str,
) -> Result<T, FileError> {
    serde_json::from_str(text).map_err(|e| FileError::Malformed {
        path: source.into(),
        what,
        message: e.to_string(),
    })
}

/// A CSV file's row type: read by serde (columns by header name), written field by field with
/// Rust's `Display` for numbers (the shortest decimal that reads back exactly, no exponent).
/// [`CsvRow::HEADER`] is the struct's field list; each module's tests check that it is.
pub(crate) trait CsvRow: serde::de::DeserializeOwned {
    /// The header line: the field names in order.
    const HEADER: &'static str;
    /// The fields, in the header's order.
    fn fields(&self) -> Vec<String>;
}

/// `Display` of an optional number: empty when `None`.
pub(crate) fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// Writes rows as CSV with their header.
pub(crate) fn csv_of<T: CsvRow>(rows: &[T]) -> String {
    let mut s = format!("{}\n", T::HEADER);
    for r in rows {
        s.push_str(&csv_line(&r.fields()));
    }
    s
}

/// The header serde derives for `T` (what the reader expects), from one row: tests compare it with
/// [`CsvRow::HEADER`].
#[cfg(test)]
pub(crate) fn serde_header<T: CsvRow + serde::Serialize>(row: &T) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.serialize(row).unwrap();
    let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
    text.lines().next().unwrap().to_string()
}

/// A CSV table read back: its header and rows of fields, with the file named in errors.
pub(crate) struct Table {
    source: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// Parses CSV text with a header row.
    pub fn parse(text: &str, source: &str, what: &'static str) -> Result<Self, FileError> {
        let bad = |message: String| FileError::Malformed {
            path: source.into(),
            what,
            message,
        };
        let mut r = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(e.to_string()))?
            .iter()
            .map(|h| csv_uncell(h).to_string())
            .collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(
                rec.map_err(|e| bad(e.to_string()))?
                    .iter()
                    .map(|f| csv_uncell(f).to_string())
                    .collect(),
            );
        }
        Ok(Self {
            source: source.into(),
            header,
            rows,
        })
    }

    fn bad(&self, what: &'static str, message: String) -> FileError {
        FileError::Malformed {
            path: self.source.clone(),
            what,
            message,
        }
    }

    /// The index of column `name`.
    pub fn col(&self, what: &'static str, name: &str) -> Result<usize, FileError> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| self.bad(what, format!("no column {name:?}")))
    }

    /// The number of columns.
    pub fn width(&self) -> usize {
        self.header.len()
    }

    /// The indices of the columns whose names `pick` accepts, in order.
    pub fn cols(&self, pick: impl Fn(&str) -> bool) -> Vec<usize> {
        (0..self.header.len()).filter(|&k| pick(&self.header[k])).collect()
    }

    /// The rows.
    pub fn rows(&self) -> &[Vec<String>] {
        &self.rows
    }

    /// Field `k` of row `i` as a number (line numbers in errors count the header).
    pub fn num(&self, what: &'static str, i: usize, k: usize) -> Result<f64, FileError> {
        let s = &self.rows[i][k];
        s.parse::<f64>()
            .map_err(|_| self.bad(what, format!("line {}, column {}: {s:?} is not a number", i + 2, k + 1)))
    }

    /// Field `k` of row `i` as a number, or `None` when empty.
    pub fn opt(&self, what: &'static str, i: usize, k: usize) -> Result<Option<f64>, FileError> {
        if self.rows[i][k].is_empty() {
            Ok(None)
        } else {
            self.num(what, i, k).map(Some)
        }
    }

    /// Field `k` of row `i` as a count.
    pub fn count(&self, what: &'static str, i: usize, k: usize) -> Result<usize, FileError> {
        let s = &self.rows[i][k];
        s.parse::<usize>()
            .map_err(|_| self.bad(what, format!("line {}, column {}: {s:?} is not a count", i + 2, k + 1)))
    }
}

/// Reads CSV records of type `T` (columns by header name).
pub(crate) fn rows_of<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &str,
    what: &'static str,
) -> Result<Vec<T>, FileError> {
    let mut r = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
    r.deserialize()
        .enumerate()
        .map(|(i, rec)| {
            rec.map_err(|e| FileError::Malformed {
                path: source.into(),
                what,
                message: format!("line {}: {e}", i + 2),
            })
        })
        .collect()
}

/// Writes fields as one CSV line: quoted where needed, and each text field a spreadsheet would
/// run as a formula kept as text ([`crate::cells::csv_cell`]).
pub fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let _ = w.write_record(fields.iter().map(|f| csv_cell(f).into_owned()));
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}
