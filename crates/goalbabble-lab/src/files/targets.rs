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

fn is_joint(h: &str) -> bool {
    !(h.starts_with("target_") || h.starts_with("reached_") || h == "error_m" || h == "observed_error_m")
}

/// The file for these rows (every row with the same sizes); `task` names the task coordinates
/// (`Kinematics::task_names`: `x`, `y`, `z` or the axes a URDF body keeps), `joints` the
/// posture's columns.
pub fn write(rows: &[TargetRow], task: &[String], joints: &[String]) -> String {
    let mut head: Vec<String> = task.iter().map(|a| format!("target_{a}")).collect();
    head.extend(task.iter().map(|a| format!("reached_{a}")));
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
        let xy = ["x".to_string(), "y".to_string()];
        let text = write(&rows, &xy, &["q1".into(), "q2".into(), "q3".into()]);
        assert!(text.starts_with("target_x,target_y,reached_x,reached_y,q1,q2,q3,error_m,observed_error_m\n"));
        assert_eq!(parse(&text, "t.csv").unwrap(), rows);
        let named = write(
            &rows,
            &xy,
            &["arm/shoulder".into(), "elbow, the second".into(), "wrist".into()],
        );
        assert!(named.starts_with("target_x,target_y,reached_x,reached_y,arm/shoulder,\"elbow, the second\",wrist,"));
        assert_eq!(parse(&named, "t.csv").unwrap(), rows);
        // Names a spreadsheet would run as formulas are written as text, and read back.
        let hostile = write(
            &rows,
            &xy,
            &["=cmd|' /C calc'!A0".into(), "-x".into(), "'quoted".into()],
        );
        assert!(
            hostile.starts_with("target_x,target_y,reached_x,reached_y,'=cmd|' /C calc'!A0,'-x,''quoted,error_m"),
            "{hostile}"
        );
        assert_eq!(parse(&hostile, "t.csv").unwrap(), rows);
        assert!(hostile.contains(",-0.25,"), "numbers stay numbers: {hostile}");
        // A URDF arm's plane x–z (`body.axes`) names its columns so, and reads back.
        let xz = write(
            &rows,
            &["x".to_string(), "z".to_string()],
            &["a".into(), "b".into(), "c".into()],
        );
        assert!(xz.starts_with("target_x,target_z,reached_x,reached_z,a,b,c,"), "{xz}");
        assert_eq!(parse(&xz, "t.csv").unwrap(), rows);
    }
}
