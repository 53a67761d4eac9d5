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
    #[error("line {line}, column {column}: \"{text}\" should be a finite number")]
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
    /// Fields separated by something else than a comma. `example` is already escaped and
    /// bounded ([`goalbabble::echo::echo`]): it is shown as it is, not escaped again.
    #[error("line {line}: the fields are separated by {found:?}, but goalbabble reads comma-separated values: write \"{example}\"")]
    Separator {
        /// 1-based line.
        line: u64,
        /// The separator seen.
        found: char,
        /// The line with commas.
        example: String,
    },
    /// No rows.
    #[error("no rows of numbers (a CSV with one point per row, comma-separated, an optional header row of names)")]
    Empty,
}

/// Reads points from a CSV source. With `width = Some(k)` every row must have `k` values;
/// otherwise every row must have as many as the first.
pub fn read(source: impl Read, width: Option<usize>) -> Result<Vec<Vec<f64>>, PointsError> {
    read_table(source, width).map(|t| t.rows)
}

/// Rows of numbers and the header row of names above them, if there is one.
#[derive(Debug, Clone, PartialEq)]
pub struct PointsTable {
    /// The header's names.
    pub header: Option<Vec<String>>,
    /// The rows.
    pub rows: Vec<Vec<f64>>,
}

/// A CSV reader's error, with its line.
fn csv_error(e: csv::Error) -> PointsError {
    PointsError::Csv {
        line: e.position().map_or(0, |p| p.line()),
        message: e.to_string(),
    }
}

/// [`read`], keeping the header row.
pub fn read_table(source: impl Read, width: Option<usize>) -> Result<PointsTable, PointsError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(source);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut header = None;
    let mut expected = width;
    for (i, rec) in reader.records().enumerate() {
        let rec = rec.map_err(csv_error)?;
        let line = rec.position().map_or(i as u64 + 1, |p| p.line());
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        let parsed: Vec<Option<f64>> = rec
            .iter()
            .map(|f| f.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect();
        for sep in [';', '\t'] {
            if rec.len() == 1 && rec[0].contains(sep) {
                let parts: Vec<&str> = rec[0].split(sep).map(str::trim).collect();
                if parts.iter().all(|p| p.parse::<f64>().is_ok()) || i == 0 {
                    return Err(PointsError::Separator {
                        line,
                        found: sep,
                        example: goalbabble::echo::echo(&parts.join(",")),
                    });
                }
            }
        }
        if rows.is_empty() && i == 0 && parsed.iter().all(Option::is_none) {
            header = Some(rec.iter().map(|h| crate::cells::csv_uncell(h).to_string()).collect());
            continue; // a header row of names
        }
        if let Some((column, _)) = parsed.iter().enumerate().find(|(_, v)| v.is_none()) {
            return Err(PointsError::NotANumber {
                line,
                column: column + 1,
                text: goalbabble::echo::echo(&rec[column]),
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
    Ok(PointsTable { header, rows })
}

/// [`read`] from a file.
pub fn read_file(path: &Path, width: Option<usize>) -> Result<Vec<Vec<f64>>, PointsError> {
    read_table_file(path, width).map(|t| t.rows)
}

/// [`read_table`] from a file.
pub fn read_table_file(path: &Path, width: Option<usize>) -> Result<PointsTable, PointsError> {
    let file = std::fs::File::open(path).map_err(|e| PointsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    read_table(std::io::BufReader::new(file), width)
}

/// Joint vectors from a CSV, in the order of a robot's joints `names`. A header naming every
/// joint (in any order, beside other columns such as goalbabble's own result files have) selects
/// those columns, and only they must hold numbers; otherwise the rows must hold exactly the `m`
/// joint values, under no header, a `q1, q2, …` header or one of the joint names
/// ([`joint_columns`] says what does not match).
pub fn read_joints(text: &str, names: &[String]) -> Result<Vec<Vec<f64>>, JointsError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let first = records.next().transpose().map_err(csv_error)?;
    let named: Option<Vec<usize>> = first.as_ref().and_then(|h| {
        let h: Vec<&str> = h.iter().collect();
        let is_header = h.iter().all(|f| f.parse::<f64>().is_err());
        let cols: Option<Vec<usize>> = names.iter().map(|n| h.iter().position(|c| c == n)).collect();
        cols.filter(|_| is_header && h.len() > names.len())
    });
    let Some(cols) = named else {
        let table = read_table(text.as_bytes(), Some(names.len()))?;
        let cols = joint_columns(table.header.as_deref(), names).map_err(JointsError::Header)?;
        return Ok(table
            .rows
            .iter()
            .map(|r| cols.iter().map(|&c| r[c]).collect())
            .collect());
    };
    let mut rows = Vec::new();
    for (i, rec) in records.enumerate() {
        let rec = rec.map_err(csv_error)?;
        let line = rec.position().map_or(i as u64 + 2, |p| p.line());
        if rec.iter().all(|f| f.is_empty()) {
            continue;
        }
        let row: Result<Vec<f64>, PointsError> = cols
            .iter()
            .map(|&c| {
                let text = rec.get(c).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| PointsError::NotANumber {
                        line,
                        column: c + 1,
                        text: goalbabble::echo::echo(text),
                    })
            })
            .collect();
        rows.push(row?);
    }
    if rows.is_empty() {
        return Err(JointsError::Points(PointsError::Empty));
    }
    Ok(rows)
}

/// Why joint vectors could not be read ([`read_joints`]).
#[derive(Debug, Error)]
pub enum JointsError {
    /// The CSV itself.
    #[error(transparent)]
    Points(#[from] PointsError),
    /// A header that does not name the robot's joints.
    #[error("{0}")]
    Header(String),
}

/// [`read_joints`] from a file.
pub fn read_joints_file(path: &Path, names: &[String]) -> Result<Vec<Vec<f64>>, JointsError> {
    let text = std::fs::read_to_string(path).map_err(|e| PointsError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    read_joints(&text, names)
}

/// The columns of a table of joint vectors in the order of a robot's joints `names`: a header
/// of the robot's names (in any order) is matched by name; `q1, q2, …` or no header is taken in
/// order. Returns the column of each joint, or what does not match.
pub fn joint_columns(header: Option<&[String]>, names: &[String]) -> Result<Vec<usize>, String> {
    let m = names.len();
    let Some(h) = header else {
        return Ok((0..m).collect());
    };
    let generic = |c: &str| {
        c.strip_prefix('q')
            .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
    };
    let mut seen = std::collections::HashSet::new();
    if let Some(twice) = h.iter().find(|c| !seen.insert(c.as_str())) {
        return Err(format!(
            "the header names the column {:?} twice; each joint has one column",
            twice.chars().take(80).collect::<String>()
        ));
    }
    if h.iter().all(|c| generic(c)) && !names.iter().all(|n| h.contains(n)) {
        // q1 … qm in any order: column of joint j is where q{j+1} is.
        let cols: Option<Vec<usize>> = (1..=m).map(|j| h.iter().position(|c| *c == format!("q{j}"))).collect();
        return match cols {
            Some(cols) if h.len() == m => Ok(cols),
            _ => Err(format!(
                "the header's columns should be q1 … q{m}, one per joint (or the robot's joint names), but are {}",
                h.iter().take(20).map(String::as_str).collect::<Vec<_>>().join(", ")
            )),
        };
    }
    let unknown: Vec<&str> = h.iter().filter(|c| !names.contains(c)).map(String::as_str).collect();
    let missing: Vec<&str> = names.iter().filter(|n| !h.contains(n)).map(String::as_str).collect();
    if !unknown.is_empty() || !missing.is_empty() {
        return Err(format!(
            "the header's columns {} are not the robot's joints; missing: {}; the robot's joints are: {}",
            if unknown.is_empty() {
                "(none)".into()
            } else {
                unknown.join(", ")
            },
            if missing.is_empty() {
                "(none)".into()
            } else {
                missing.join(", ")
            },
            names.join(", ")
        ));
    }
    Ok(names
        .iter()
        .map(|n| h.iter().position(|c| c == n).unwrap_or(0))
        .collect())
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
    fn headers_and_joint_names() {
        let t = read_table("b,a\n1,2\n".as_bytes(), Some(2)).unwrap();
        assert_eq!(t.header, Some(vec!["b".to_string(), "a".to_string()]));
        let names = vec!["a".to_string(), "b".to_string()];
        assert_eq!(joint_columns(t.header.as_deref(), &names), Ok(vec![1, 0]));
        assert_eq!(joint_columns(None, &names), Ok(vec![0, 1]));
        // q1 … qm in any order map by their number; a repeated or missing one is refused.
        let h = |cols: &[&str]| cols.iter().map(|c| c.to_string()).collect::<Vec<_>>();
        assert_eq!(joint_columns(Some(&h(&["q2", "q1"])), &names), Ok(vec![1, 0]));
        let e = joint_columns(Some(&h(&["q1", "q1"])), &names).unwrap_err();
        assert!(e.contains("names the column \"q1\" twice"), "{e}");
        let e = joint_columns(Some(&h(&["q1", "q3"])), &names).unwrap_err();
        assert!(e.contains("should be q1 … q2, one per joint"), "{e}");
        assert!(joint_columns(Some(&h(&["a", "a"])), &names)
            .unwrap_err()
            .contains("twice"));
        assert_eq!(joint_columns(Some(&["q1".into(), "q2".into()]), &names), Ok(vec![0, 1]));
        let e = joint_columns(Some(&["a".into(), "c".into()]), &names).unwrap_err();
        assert!(e.contains("columns c are not the robot's joints; missing: b"), "{e}");
        assert_eq!(
            read("0;0.5\n".as_bytes(), None).unwrap_err().to_string(),
            "line 1: the fields are separated by ';', but goalbabble reads comma-separated values: write \"0,0.5\""
        );
    }

    #[test]
    fn joint_columns_are_picked_by_name_from_wider_tables() {
        let names: Vec<String> = ["a", "b"].iter().map(|s| s.to_string()).collect();
        // A result file's layout: other columns, some empty; the joints by name.
        let text = "target_x,b,a,error_m,observed_error_m\n0.5,2,1,0.1,\n0.6,4,3,0.2,\n";
        assert_eq!(read_joints(text, &names).unwrap(), vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
        assert_eq!(read_joints("1,2\n", &names).unwrap(), vec![vec![1.0, 2.0]]);
        assert_eq!(read_joints("q1,q2\n1,2\n", &names).unwrap(), vec![vec![1.0, 2.0]]);
        let e = read_joints("target_x,b,a\n0.5,x,1\n", &names).unwrap_err().to_string();
        assert_eq!(e, "line 2, column 2: \"x\" should be a finite number");
        let e = read_joints("c,a\n1,2\n", &names).unwrap_err().to_string();
        assert!(
            e.contains("the header's columns c are not the robot's joints; missing: b"),
            "{e}"
        );
        let e = read_joints("a,b\n1,2,3\n", &names).unwrap_err().to_string();
        assert!(e.contains("line 2 has 3 values, but 2 were expected"), "{e}");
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

    #[test]
    fn a_line_of_invisible_characters_is_echoed_within_the_bound() {
        // The byte-order mark is not a control character: shown as it is, once, not as
        // `\u{feff}` eight characters each.
        let text = format!("q1;{};q2\n", "\u{feff}".repeat(300));
        let e = read(text.as_bytes(), None).unwrap_err().to_string();
        assert!(e.chars().count() < 400, "{} characters", e.chars().count());
        assert!(e.contains("… (306 characters)"), "{e}");
    }
}
