//! `table1.csv`: one [`Table1Row`] per row of the paper's Table I that `goalbabble table1` ran,
//! our figures beside the paper's (mm); `table1.json` ([`TableMark`]): which table a folder holds.

use serde::{Deserialize, Serialize};

use super::{csv_of, opt, rows_of, CsvRow, FileError};

/// One row of `table1.csv` (definitions in docs/results.md, "What the figures are").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Row {
    /// The row's key (its folder).
    pub method: String,
    /// As the paper names it.
    pub label: String,
    /// Repetitions.
    pub reps: usize,
    /// Mean final validation RMSE (mm).
    pub val_rmse_mm: f64,
    /// Mean test RMSE (mm).
    pub test_rmse_mm: f64,
    /// Std of the final validation RMSE across repetitions (mm).
    pub std_mm: f64,
    /// Median final validation RMSE (mm).
    pub median_mm: f64,
    /// Across-repetition std of the validation RMSE, averaged over the epochs (mm).
    pub std_epochs_mm: f64,
    /// First epoch of the mean validation RMSE within 10 % of its final value.
    pub converge_epoch: usize,
    /// Mean training targets missed by > 1 cm.
    pub missed_targets: f64,
    /// Mean test targets missed by > 1 cm.
    pub missed_test: f64,
    /// Mean prototypes.
    pub prototypes: f64,
    /// Mean share of consistent OARBF queries (AGB rows).
    pub consistency: Option<f64>,
    /// Mean OARBF neurons (AGB rows).
    pub neurons: Option<f64>,
    /// Sum of the repetitions' wall times (s).
    pub wall_s: f64,
    /// The paper's validation RMSE (mm).
    pub paper_val_rmse_mm: f64,
    /// The paper's test RMSE (mm).
    pub paper_test_rmse_mm: f64,
    /// The paper's RMSE std (mm).
    pub paper_std_mm: f64,
    /// Executed samples of a repetition (the most of any; absent in files from before it was
    /// kept).
    #[serde(default)]
    pub samples: Option<u64>,
    /// Of `wall_s`, the repetitions' time spent evaluating (s; absent in files from before it
    /// was kept).
    #[serde(default)]
    pub eval_s: Option<f64>,
}

impl CsvRow for Table1Row {
    const HEADER: &'static str = "method,label,reps,val_rmse_mm,test_rmse_mm,std_mm,median_mm,std_epochs_mm,converge_epoch,missed_targets,missed_test,prototypes,consistency,neurons,wall_s,paper_val_rmse_mm,paper_test_rmse_mm,paper_std_mm,samples,eval_s";
    fn fields(&self) -> Vec<String> {
        let f = |v: f64| v.to_string();
        vec![
            self.method.clone(),
            self.label.clone(),
            self.reps.to_string(),
            f(self.val_rmse_mm),
            f(self.test_rmse_mm),
            f(self.std_mm),
            f(self.median_mm),
            f(self.std_epochs_mm),
            self.converge_epoch.to_string(),
            f(self.missed_targets),
            f(self.missed_test),
            f(self.prototypes),
            opt(self.consistency),
            opt(self.neurons),
            f(self.wall_s),
            f(self.paper_val_rmse_mm),
            f(self.paper_test_rmse_mm),
            f(self.paper_std_mm),
            self.samples.map_or_else(String::new, |n| n.to_string()),
            opt(self.eval_s),
        ]
    }
}

/// `table1.json`: the table a `table1` folder holds (its shards must all be of it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableMark {
    /// Always `"goalbabble-table1"`.
    pub format: String,
    /// The rows' keys.
    pub methods: Vec<String>,
    /// Repetitions per row.
    pub reps: u64,
    /// The `--set` overrides of every row.
    pub set: Vec<String>,
    /// `--epochs`, if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epochs: Option<usize>,
}

impl TableMark {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-table1";

    /// Reads `dir/table1.json`, if it is there and readable.
    pub fn read(dir: &std::path::Path) -> Option<Self> {
        let text = std::fs::read_to_string(dir.join("table1.json")).ok()?;
        serde_json::from_str::<Self>(&text)
            .ok()
            .filter(|m| m.format == Self::FORMAT)
    }

    /// As JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// `table1.csv` of these rows.
pub fn write(rows: &[Table1Row]) -> String {
    csv_of(rows)
}

/// Parses `table1.csv` text.
pub fn parse(text: &str, source: &str) -> Result<Vec<Table1Row>, FileError> {
    rows_of(text, source, "table1.csv")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_field_list() {
        let row = Table1Row {
            method: "random".into(),
            label: "Original GB, random".into(),
            reps: 2,
            val_rmse_mm: 5.0,
            test_rmse_mm: 4.0,
            std_mm: 1.5,
            median_mm: 5.0,
            std_epochs_mm: 0.7,
            converge_epoch: 2,
            missed_targets: 3.0,
            missed_test: 1.0,
            prototypes: 10.0,
            consistency: None,
            neurons: Some(66.0),
            wall_s: 3.0,
            paper_val_rmse_mm: 7.4,
            paper_test_rmse_mm: 3.6,
            paper_std_mm: 5.0,
            samples: Some(2000),
            eval_s: Some(0.5),
        };
        assert_eq!(super::super::serde_header(&row), Table1Row::HEADER);
        let text = write(std::slice::from_ref(&row));
        assert!(
            text.contains("\"Original GB, random\""),
            "a label with a comma is quoted"
        );
        assert_eq!(parse(&text, "t.csv").unwrap(), vec![row.clone()]);
        // Files from before the samples and eval_s columns read without them.
        let old = text.replace(",eval_s\n", "\n").replace(",0.5\n", "\n");
        let without = Table1Row { eval_s: None, ..row };
        assert_eq!(parse(&old, "t.csv").unwrap(), vec![without.clone()]);
        let older = old.replace(",samples\n", "\n").replace(",2000\n", "\n");
        assert_eq!(
            parse(&older, "t.csv").unwrap(),
            vec![Table1Row {
                samples: None,
                ..without
            }]
        );
    }
}
