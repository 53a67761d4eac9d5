//! `oarbf_queries.csv`: every output-feedback query of the OARBF at the end of a run, from every
//! phase's home, of the training and the test targets.

use std::path::Path;

use super::{csv_line, read_text, FileError, Table};

/// One feedback query.
#[derive(Debug, Clone, PartialEq)]
pub struct QueryRow {
    /// `train` or `test`.
    pub set: String,
    /// Target index within its set.
    pub target: usize,
    /// The phase whose home posture the query started from.
    pub start: usize,
    /// `‖f(q) − x*‖` (m).
    pub error_m: f64,
    /// Whether `q` lies in the start's solution branch.
    pub consistent: bool,
    /// Whether the iteration converged.
    pub converged: bool,
    /// Iterations made.
    pub iterations: usize,
    /// The network's own residual at the answer, `max |ẑ(z) − z|` in normalised units
    /// ([`goalbabble::learner::Feedback::residual`]); `None` in files written before it was
    /// recorded (or if it was not finite).
    pub residual: Option<f64>,
    /// Joint-space distances to the start phase's own LLM solution, to the other phase's, and
    /// between those two (rad), for arms judged by the phases' solutions.
    pub distances: Option<[f64; 3]>,
    /// The posture reached.
    pub q: Vec<f64>,
}

const WHAT: &str = "oarbf_queries.csv";

/// The file for these rows; `joints` names the posture's columns.
pub fn write(rows: &[QueryRow], joints: &[String]) -> String {
    let mut head: Vec<String> = [
        "set",
        "target",
        "start",
        "error_m",
        "consistent",
        "converged",
        "iterations",
        "residual",
        "own_solution_rad",
        "other_solution_rad",
        "solutions_apart_rad",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    head.extend(joints.iter().cloned());
    let mut s = csv_line(&head);
    for r in rows {
        let mut f = vec![
            r.set.clone(),
            r.target.to_string(),
            r.start.to_string(),
            r.error_m.to_string(),
            r.consistent.to_string(),
            r.converged.to_string(),
            r.iterations.to_string(),
            r.residual
                .filter(|v| v.is_finite())
                .map_or(String::new(), |v| v.to_string()),
        ];
        match r.distances {
            Some(d) => f.extend(d.iter().map(f64::to_string)),
            None => f.extend([String::new(), String::new(), String::new()]),
        }
        f.extend(r.q.iter().map(f64::to_string));
        s.push_str(&csv_line(&f));
    }
    s
}

/// Parses the file's text.
pub fn parse(text: &str, source: &str) -> Result<Vec<QueryRow>, FileError> {
    let t = Table::parse(text, source, WHAT)?;
    let c = |name: &str| t.col(WHAT, name);
    let (set, target, start, error, consistent, converged, iterations) = (
        c("set")?,
        c("target")?,
        c("start")?,
        c("error_m")?,
        c("consistent")?,
        c("converged")?,
        c("iterations")?,
    );
    let dist = [
        c("own_solution_rad")?,
        c("other_solution_rad")?,
        c("solutions_apart_rad")?,
    ];
    // Files of earlier versions lack it.
    let residual = t.cols(|name| name == "residual").first().copied();
    // The joints' columns follow the fixed ones.
    let last = dist[2].max(residual.unwrap_or(0));
    let qc: Vec<usize> = ((last + 1)..t.width()).collect();
    (0..t.rows().len())
        .map(|i| {
            let r = &t.rows()[i];
            let d = [
                t.opt(WHAT, i, dist[0])?,
                t.opt(WHAT, i, dist[1])?,
                t.opt(WHAT, i, dist[2])?,
            ];
            Ok(QueryRow {
                set: r[set].clone(),
                target: t.count(WHAT, i, target)?,
                start: t.count(WHAT, i, start)?,
                error_m: t.num(WHAT, i, error)?,
                consistent: r[consistent] == "true",
                converged: r[converged] == "true",
                iterations: t.count(WHAT, i, iterations)?,
                residual: match residual {
                    Some(k) => t.opt(WHAT, i, k)?,
                    None => None,
                },
                distances: match d {
                    [Some(a), Some(b), Some(c)] => Some([a, b, c]),
                    _ => None,
                },
                q: qc.iter().map(|&k| t.num(WHAT, i, k)).collect::<Result<_, _>>()?,
            })
        })
        .collect()
}

/// Reads `dir/oarbf_queries.csv`.
pub fn read(dir: &Path) -> Result<Vec<QueryRow>, FileError> {
    let path = dir.join("oarbf_queries.csv");
    parse(&read_text(&path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let rows = vec![
            QueryRow {
                set: "train".into(),
                target: 3,
                start: 1,
                error_m: 0.002,
                consistent: true,
                converged: false,
                iterations: 200,
                residual: Some(1e-5),
                distances: None,
                q: vec![0.1, 0.2],
            },
            QueryRow {
                set: "test".into(),
                target: 0,
                start: 0,
                error_m: 0.5,
                consistent: false,
                converged: true,
                iterations: 9,
                residual: None,
                distances: Some([0.1, 1.5, 1.4]),
                q: vec![-0.1, 0.3],
            },
        ];
        let text = write(&rows, &["q1".into(), "q2".into()]);
        assert!(text.starts_with("set,target,start,error_m,consistent,converged,iterations,residual,own_solution_rad,other_solution_rad,solutions_apart_rad,q1,q2\n"));
        assert_eq!(parse(&text, "q.csv").unwrap(), rows);
    }

    #[test]
    fn files_without_the_residual_still_read() {
        let text = "set,target,start,error_m,consistent,converged,iterations,own_solution_rad,other_solution_rad,solutions_apart_rad,q1,q2\n\
                    train,0,1,0.01,true,false,50,,,,0.5,-0.25\n";
        let rows = parse(text, "old.csv").unwrap();
        assert_eq!(rows[0].residual, None);
        assert_eq!(rows[0].iterations, 50);
        assert_eq!(rows[0].q, vec![0.5, -0.25]);
    }
}
