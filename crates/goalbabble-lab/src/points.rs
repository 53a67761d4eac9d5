//! Reading rows of numbers from CSV (target sets, joint vectors): one point per row, an optional
//! header row of names, comma-separated; lines starting with `#` are comments.

use std::io::Read;
use std::path::Path;

use thiserror::Error;

/// What is wrong with a CSV of points.
#[derive(Debug, Error)]
pub enum PointsError {
    /// The file cannot be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        message: String,
    },
    /// Malformed CSV.
    #[error("line {line}: {message}")]
    Csv {
        /// 1-based line.
        line: u64,
        /// What went wrong.
        message: String,
    },
    /// A field is not a finite number.
    #[error("line {line}, column {column}: {text:?} should be a finite number")]
    NotANumber {
        /// 1-based line.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The field.
        text: String,
    },
    /// A row of the wrong width.
    #[error("line {line} has {got} values, but {expected} were expected")]
    Width {
        /// 1-based line.
        line: u64,
        /// Expected columns.
        expected: usize,
        /// Columns in the row.
        got: usize,
    },
    /// No rows.
    #[error("no rows of numbers")]
    Empty,
}

/// Reads points from a CSV source. With `width = Some(k)` every row must have `k` values;
/// otherwise every row must have as many as the first.
pub fn read(source: impl Read, width: Option<usize>) -> Result<Vec<Vec<f64>>, PointsError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(source);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut expected = width;
    for (i, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| PointsError::Csv {
            line: e.position().map_or(0, |p| p.line()),
            message: e.to_string(),
        })?;
        let line = rec.position().map_or(i as u64 + 1, |p| p.line());
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        let parsed: Vec<Option<f64>> = rec
            .iter()
            .map(|f| f.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect();
        if rows.is_empty() && i == 0 && parsed.iter().all(Option::is_none) {
            continue; // a header row of names
        }
        if let Some((column, _)) = parsed.iter().enumerate().find(|(_, v)| v.is_none()) {
            return Err(PointsError::NotANumber {
                line,
                column: column + 1,
                text: rec[column].to_string(),
            });
        }
        let row: Vec<f64> = parsed.into_iter().flatten().collect();
        match expected {
            Some(k) if k != row.len() => {
                return Err(PointsError::Width {
                    line,
                    expected: k,
                    got: row.len(),
                })
            }
            None => expected = Some(row.len()),
            _ => {}
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(PointsError::Empty);
    }
    Ok(rows)
}

/// [`read`] from a file.
pub fn read_file(path: &Path, width: Option<usize>) -> Result<Vec<Vec<f64>>, PointsError> {
    let file = std::fs::File::open(path).map_err(|e| PointsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    read(std::io::BufReader::new(file), width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_with_and_without_header() {
        assert_eq!(
            read("x,y\n0.1, 0.2\n# c\n3,4\n".as_bytes(), Some(2)).unwrap(),
            vec![vec![0.1, 0.2], vec![3.0, 4.0]]
        );
        assert_eq!(read("1,2,3\n".as_bytes(), None).unwrap(), vec![vec![1.0, 2.0, 3.0]]);
    }

    #[test]
    fn errors_say_where() {
        assert_eq!(
            read("1,2\n3,abc\n".as_bytes(), None).unwrap_err().to_string(),
            "line 2, column 2: \"abc\" should be a finite number"
        );
        assert_eq!(
            read("1,2\n3\n".as_bytes(), None).unwrap_err().to_string(),
            "line 2 has 1 values, but 2 were expected"
        );
        assert_eq!(
            read("1,2\n".as_bytes(), Some(3)).unwrap_err().to_string(),
            "line 1 has 2 values, but 3 were expected"
        );
        assert!(matches!(read("x,y\n".as_bytes(), None), Err(PointsError::Empty)));
        assert!(read("1,nan\n".as_bytes(), None).is_err());
    }
}
