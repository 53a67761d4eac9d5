//! `epochs.csv`: one [`EpochRow`] per epoch, epoch 0 before learning. A single run records its
//! own rows (spreads 0, `reps` 1); repetitions write their per-epoch means and spreads
//! ([`crate::stats::epoch_stats`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{csv_of, opt, read_text, rows_of, CsvRow, FileError};

/// One epoch: what a run records when it ends, and one row of `epochs.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochRow {
    /// Epoch number (0: before learning).
    pub epoch: usize,
    /// Executed samples so far.
    pub samples: u64,
    /// Refused commands so far.
    pub refused: u64,
    /// Goal trials finished so far.
    pub trials: u64,
    /// LLM prototypes.
    pub prototypes: usize,
    /// Validation RMSE on the training targets, noise-free (m): the run's model's, i.e. with an
    /// OARBF its feedback queries from every home (on at most `oarbf.epoch_targets` of the
    /// targets), else the LLM's.
    pub val_rmse_m: f64,
    /// Largest validation error (m).
    pub val_max_m: f64,
    /// Validation RMSE as observed, for noisy bodies (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_observed_rmse_m: Option<f64>,
    /// Mean sample weight `w` during the epoch.
    pub mean_weight: f64,
    /// OARBF neurons (0 without an OARBF).
    pub neurons: usize,
    /// Standard deviation of `val_rmse_m` across repetitions (m; 0 for one run).
    pub val_rmse_std_m: f64,
    /// Standard deviation of `prototypes` across repetitions.
    pub prototypes_std: f64,
    /// Repetitions that reached this epoch (1 for one run).
    pub reps: usize,
    /// With an OARBF, the LLM's own validation RMSE (m; for repetitions their mean), measured
    /// with the OARBF's on epoch `oarbf_epoch` and repeated until the next; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub llm_val_rmse_m: Option<f64>,
    /// Median of `val_rmse_m` across repetitions (m; a run's own value). Absent in files written
    /// before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_rmse_median_m: Option<f64>,
    /// First quartile of `val_rmse_m` across repetitions (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_rmse_q1_m: Option<f64>,
    /// Third quartile of `val_rmse_m` across repetitions (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_rmse_q3_m: Option<f64>,
    /// With an OARBF, the epoch whose network its figures (`val_rmse_m`, `val_max_m`,
    /// `val_observed_rmse_m`) were measured on: this one, or the last before it that was
    /// validated (docs/files.md, "epochs.csv"). Absent without an OARBF and in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf_epoch: Option<usize>,
}

/// The file's header (the field names, in order).
pub const HEADER: &str = "epoch,samples,refused,trials,prototypes,val_rmse_m,val_max_m,val_observed_rmse_m,mean_weight,neurons,val_rmse_std_m,prototypes_std,reps,llm_val_rmse_m,val_rmse_median_m,val_rmse_q1_m,val_rmse_q3_m,oarbf_epoch";

/// The header of files written before `oarbf_epoch` (still read; it reads as absent).
pub const HEADER_0_3: &str = "epoch,samples,refused,trials,prototypes,val_rmse_m,val_max_m,val_observed_rmse_m,mean_weight,neurons,val_rmse_std_m,prototypes_std,reps,llm_val_rmse_m,val_rmse_median_m,val_rmse_q1_m,val_rmse_q3_m";

/// The header of files written before the last four columns (still read; those read as absent).
pub const HEADER_0_2: &str = "epoch,samples,refused,trials,prototypes,val_rmse_m,val_max_m,val_observed_rmse_m,mean_weight,neurons,val_rmse_std_m,prototypes_std,reps";

impl CsvRow for EpochRow {
    const HEADER: &'static str = HEADER;
    fn fields(&self) -> Vec<String> {
        vec![
            self.epoch.to_string(),
            self.samples.to_string(),
            self.refused.to_string(),
            self.trials.to_string(),
            self.prototypes.to_string(),
            self.val_rmse_m.to_string(),
            self.val_max_m.to_string(),
            opt(self.val_observed_rmse_m),
            self.mean_weight.to_string(),
            self.neurons.to_string(),
            self.val_rmse_std_m.to_string(),
            self.prototypes_std.to_string(),
            self.reps.to_string(),
            opt(self.llm_val_rmse_m),
            opt(self.val_rmse_median_m),
            opt(self.val_rmse_q1_m),
            opt(self.val_rmse_q3_m),
            self.oarbf_epoch.map_or(String::new(), |e| e.to_string()),
        ]
    }
}

/// `epochs.csv` of these rows.
pub fn write(rows: &[EpochRow]) -> String {
    csv_of(rows)
}

/// Parses `epochs.csv` text; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<Vec<EpochRow>, FileError> {
    match text.lines().next() {
        Some(h) if h == HEADER || h == HEADER_0_3 || h == HEADER_0_2 => rows_of(text, source, "epochs.csv"),
        other => Err(FileError::Malformed {
            path: source.into(),
            what: "epochs.csv",
            message: format!("the header is {other:?}, expected {HEADER:?}"),
        }),
    }
}

/// Reads `dir/epochs.csv`.
pub fn read(dir: &Path) -> Result<Vec<EpochRow>, FileError> {
    let path = dir.join("epochs.csv");
    parse(&read_text(&path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_the_header_is_the_field_list() {
        let rows = vec![
            EpochRow {
                epoch: 0,
                samples: 0,
                refused: 0,
                trials: 0,
                prototypes: 1,
                val_rmse_m: 0.5809670794165296,
                val_max_m: 1.0,
                val_observed_rmse_m: None,
                mean_weight: 0.0,
                neurons: 0,
                val_rmse_std_m: 0.0,
                prototypes_std: 0.0,
                reps: 1,
                llm_val_rmse_m: None,
                val_rmse_median_m: None,
                val_rmse_q1_m: None,
                val_rmse_q3_m: None,
                oarbf_epoch: None,
            },
            EpochRow {
                epoch: 1,
                samples: 100,
                val_observed_rmse_m: Some(1e-7),
                mean_weight: 0.25,
                llm_val_rmse_m: Some(0.5),
                val_rmse_median_m: Some(0.3),
                val_rmse_q1_m: Some(0.25),
                val_rmse_q3_m: Some(0.375),
                oarbf_epoch: Some(1),
                ..EpochRow {
                    epoch: 0,
                    samples: 0,
                    refused: 2,
                    trials: 10,
                    prototypes: 17,
                    val_rmse_m: 0.3190010793016097,
                    val_max_m: 0.8,
                    val_observed_rmse_m: None,
                    mean_weight: 0.0,
                    neurons: 3,
                    val_rmse_std_m: 0.125,
                    prototypes_std: 1.5,
                    reps: 2,
                    llm_val_rmse_m: None,
                    val_rmse_median_m: None,
                    val_rmse_q1_m: None,
                    val_rmse_q3_m: None,
                    oarbf_epoch: None,
                }
            },
        ];
        let text = write(&rows);
        assert_eq!(text.lines().next(), Some(HEADER));
        // (A row with every optional field present: None is left out of JSON checkpoints.)
        assert_eq!(super::super::serde_header(&rows[1]), HEADER);
        let json = serde_json::to_string(&rows).unwrap();
        assert_eq!(
            serde_json::from_str::<Vec<EpochRow>>(&json).unwrap(),
            rows,
            "numbers in JSON"
        );
        assert_eq!(
            text.lines().nth(1),
            Some("0,0,0,0,1,0.5809670794165296,1,,0,0,0,0,1,,,,,"),
            "numbers as Display writes them"
        );
        assert!(text.contains(",0.0000001,"), "{text}");
        assert_eq!(parse(&text, "e.csv").unwrap(), rows);
        assert!(parse("epoch,x\n", "e.csv")
            .unwrap_err()
            .to_string()
            .contains("the header is"));
        let cut = text.replace(",0.25,", ",x,");
        assert!(parse(&cut, "e.csv").unwrap_err().to_string().contains("line 3"));
    }

    #[test]
    fn files_from_before_the_quartiles_are_read() {
        let old = format!("{HEADER_0_2}\n0,0,0,0,1,0.5,1,,0,0,0,0,1\n");
        let rows = parse(&old, "e.csv").unwrap();
        assert_eq!(rows[0].val_rmse_m, 0.5);
        assert_eq!((rows[0].val_rmse_median_m, rows[0].llm_val_rmse_m), (None, None));
        let before = format!("{HEADER_0_3}\n0,0,0,0,1,0.5,1,,0,0,0,0,1,0.25,,,\n");
        let rows = parse(&before, "e.csv").unwrap();
        assert_eq!((rows[0].llm_val_rmse_m, rows[0].oarbf_epoch), (Some(0.25), None));
    }
}
