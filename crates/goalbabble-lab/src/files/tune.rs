//! `tune.csv`: the trace of a pattern search, one [`TuneRow`] per evaluation: `eval`, the searched
//! parameters (by their config keys), `objective_m`, `step`, `improved`.

use super::csv_line;

/// One evaluation of the search's objective.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneRow {
    /// Evaluation number, from 1.
    pub eval: usize,
    /// The parameters' values.
    pub x: Vec<f64>,
    /// The objective: the mean final validation RMSE over the seeds (m).
    pub objective_m: f64,
    /// The step (fraction of the ranges) at which the point was polled.
    pub step: f64,
    /// Whether it was the best point so far.
    pub improved: bool,
}

/// The file for a search over the parameters `keys`.
pub fn write(keys: &[String], rows: &[TuneRow]) -> String {
    let mut head = vec!["eval".to_string()];
    head.extend(keys.iter().cloned());
    head.extend(["objective_m", "step", "improved"].map(String::from));
    let mut s = csv_line(&head);
    for t in rows {
        let mut f = vec![t.eval.to_string()];
        f.extend(t.x.iter().map(f64::to_string));
        f.extend([t.objective_m.to_string(), t.step.to_string(), t.improved.to_string()]);
        s.push_str(&csv_line(&f));
    }
    s
}
