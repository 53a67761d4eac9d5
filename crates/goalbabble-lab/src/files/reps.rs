//! `reps.csv`: one [`RepRow`] per repetition of `run --reps` (and of each `table1` row).

use serde::{Deserialize, Serialize};

use super::{csv_of, opt, rows_of, CsvRow, FileError};

/// One repetition's final figures (for an OARBF run: its queries').
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepRow {
    /// Repetition index.
    pub rep: u64,
    /// Learning seed.
    pub seed: u64,
    /// Executed samples.
    pub samples: u64,
    /// LLM prototypes.
    pub prototypes: usize,
    /// Final validation RMSE (m).
    pub val_rmse_m: f64,
    /// Test RMSE (m).
    pub test_rmse_m: f64,
    /// Final validation RMSE as observed (m), for noisy bodies.
    pub val_observed_rmse_m: Option<f64>,
    /// Test RMSE as observed (m), for noisy bodies.
    pub test_observed_rmse_m: Option<f64>,
    /// Training targets (OARBF: queries) missed by more than 1 cm.
    pub train_missed_1cm: usize,
    /// Test targets (OARBF: queries) missed by more than 1 cm.
    pub test_missed_1cm: usize,
    /// Collapses the guard detected (absent in older files: 0).
    #[serde(default)]
    pub collapses: u64,
}

impl CsvRow for RepRow {
    const HEADER: &'static str = "rep,seed,samples,prototypes,val_rmse_m,test_rmse_m,val_observed_rmse_m,test_observed_rmse_m,train_missed_1cm,test_missed_1cm,collapses";
    fn fields(&self) -> Vec<String> {
        vec![
            self.rep.to_string(),
            self.seed.to_string(),
            self.samples.to_string(),
            self.prototypes.to_string(),
            self.val_rmse_m.to_string(),
            self.test_rmse_m.to_string(),
            opt(self.val_observed_rmse_m),
            opt(self.test_observed_rmse_m),
            self.train_missed_1cm.to_string(),
            self.test_missed_1cm.to_string(),
            self.collapses.to_string(),
        ]
    }
}

/// `reps.csv` of these rows.
pub fn write(rows: &[RepRow]) -> String {
    csv_of(rows)
}

/// Parses `reps.csv` text.
pub fn parse(text: &str, source: &str) -> Result<Vec<RepRow>, FileError> {
    rows_of(text, source, "reps.csv")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_the_header_is_the_field_list() {
        let rows = vec![RepRow {
            rep: 2,
            seed: 1,
            samples: 5000,
            prototypes: 40,
            val_rmse_m: 0.0071,
            test_rmse_m: 0.0052,
            val_observed_rmse_m: Some(0.0093),
            test_observed_rmse_m: None,
            train_missed_1cm: 3,
            test_missed_1cm: 0,
            collapses: 1,
        }];
        assert_eq!(super::super::serde_header(&rows[0]), RepRow::HEADER);
        let text = write(&rows);
        assert!(text.ends_with("\n2,1,5000,40,0.0071,0.0052,0.0093,,3,0,1\n"), "{text}");
        assert_eq!(parse(&text, "reps.csv").unwrap(), rows);
    }
}
