//! `interest.csv`: the interest of every goal (columns `goal_0`, `goal_1`, …: the training targets
//! in order, then `x_home` when it is a goal) after every epoch (rows, `epoch` first; Fig. 7a).

use super::{csv_line, FileError, Table};

/// `interest.csv` of these rows (one per epoch, epoch 0 first).
pub fn write(interest: &[Vec<f64>]) -> String {
    let goals = interest.first().map_or(0, Vec::len);
    let mut head = vec!["epoch".to_string()];
    head.extend((0..goals).map(|g| format!("goal_{g}")));
    let mut s = csv_line(&head);
    for (e, row) in interest.iter().enumerate() {
        let mut fields = vec![e.to_string()];
        fields.extend(row.iter().map(f64::to_string));
        s.push_str(&csv_line(&fields));
    }
    s
}

/// Parses `interest.csv` text into its rows (without the epoch column).
pub fn parse(text: &str, source: &str) -> Result<Vec<Vec<f64>>, FileError> {
    const WHAT: &str = "interest.csv";
    let t = Table::parse(text, source, WHAT)?;
    let goals = t.cols(|h| h.starts_with("goal_"));
    (0..t.rows().len())
        .map(|i| goals.iter().map(|&k| t.num(WHAT, i, k)).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn rows_round_trip() {
        let rows = vec![vec![1.0, 1.0, 1.0], vec![0.25, 0.5, 0.125]];
        let text = super::write(&rows);
        assert!(text.starts_with("epoch,goal_0,goal_1,goal_2\n0,1,1,1\n"));
        assert_eq!(super::parse(&text, "i.csv").unwrap(), rows);
    }
}
