//! `train_targets.csv` and `test_targets.csv`: per target, the target, the position the model's
//! posture reaches, the posture (one column per joint, named as the robot names its joints:
//! `q1, q2, …` for planar arms, the URDF's joint names), and the noise-free and observed errors.

use std::path::Path;

use super::{csv_line, read_text, FileError, Table};

/// One target of a run and how the model reaches it.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetRow {
    /// The target (`n` values, m).
    pub target: Vec<f64>,
    /// The noise-free position reached.
    pub reached: Vec<f64>,
    /// The posture `q = clip(g(x*))`.
    pub q: Vec<f64>,
    /// `‖f(q) − x*‖` (m).
    pub error_m: f64,
    /// The error as observed through the body's noise (m), for noisy bodies.
    pub observed_error_m: Option<f64>,
}

const WHAT: &str = "targets file";

/// The name of task coordinate `i`: `x`, `y`, `z`, then `x3`, ….
pub fn axis(i: usize) -> String {
    ["x", "y", "z"].get(i).map_or(format!("x{i}"), |a| a.to_string())
}

fn is_joint(h: &str) -> bool {
    !(h.starts_with("target_") || h.starts_with("reached_") || h == "error_m" || h == "observed_error_m")
}

/// The file for these rows (every row with the same sizes); `joints` names the posture's columns.
pub fn write(rows: &[TargetRow], joints: &[String]) -> String {
    let n = rows.first().map_or(0, |r| r.target.len());
    let mut head: Vec<String> = (0..n).map(|i| format!("target_{}", axis(i))).collect();
    head.extend((0..n).map(|i| format!("reached_{}", axis(i))));
    head.extend(joints.iter().cloned());
    head.push("error_m".into());
    head.push("observed_error_m".into());
    let mut s = csv_line(&head);
    for r in rows {
        let mut f: Vec<String> = r
            .target
            .iter()
            .chain(&r.reached)
            .chain(&r.q)
            .map(f64::to_string)
            .collect();
        f.push(r.error_m.to_string());
        f.push(r.observed_error_m.map(|v| v.to_string()).unwrap_or_default());
        s.push_str(&csv_line(&f));
    }
    s
}

/// Parses the file's text.
pub fn parse(text: &str, source: &str) -> Result<Vec<TargetRow>, FileError> {
    let t = Table::parse(text, source, WHAT)?;
    let tc = t.cols(|h| h.starts_with("target_"));
    let rc = t.cols(|h| h.starts_with("reached_"));
    let qc = t.cols(is_joint);
    if tc.is_empty() || tc.len() != rc.len() {
        return Err(FileError::Malformed {
            path: source.into(),
            what: WHAT,
            message: format!("{} target and {} reached columns", tc.len(), rc.len()),
        });
    }
    let (ec, oc) = (t.col(WHAT, "error_m")?, t.col(WHAT, "observed_error_m")?);
    (0..t.rows().len())
        .map(|i| {
            let get = |cs: &[usize]| cs.iter().map(|&k| t.num(WHAT, i, k)).collect::<Result<Vec<f64>, _>>();
            Ok(TargetRow {
                target: get(&tc)?,
                reached: get(&rc)?,
                q: get(&qc)?,
                error_m: t.num(WHAT, i, ec)?,
                observed_error_m: t.opt(WHAT, i, oc)?,
            })
        })
        .collect()
}

/// Reads a targets file.
pub fn read(path: &Path) -> Result<Vec<TargetRow>, FileError> {
    parse(&read_text(path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let rows = vec![TargetRow {
            target: vec![0.1, 0.2],
            reached: vec![0.11, 0.19],
            q: vec![0.5, -0.25, 1.0],
            error_m: 0.014142135623730963,
            observed_error_m: None,
        }];
        let text = write(&rows, &["q1".into(), "q2".into(), "q3".into()]);
        assert!(text.starts_with("target_x,target_y,reached_x,reached_y,q1,q2,q3,error_m,observed_error_m\n"));
        assert_eq!(parse(&text, "t.csv").unwrap(), rows);
        let named = write(
            &rows,
            &["arm/shoulder".into(), "elbow, the second".into(), "wrist".into()],
        );
        assert!(named.starts_with("target_x,target_y,reached_x,reached_y,arm/shoulder,\"elbow, the second\",wrist,"));
        assert_eq!(parse(&named, "t.csv").unwrap(), rows);
    }
}
