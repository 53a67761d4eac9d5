//! Repetitions: per-repetition records and their per-epoch mean and standard deviation
//! (DESIGN §8). A [`RepRecord`] comes either from a finished run or from its result files, so that
//! shards run on different machines merge into the same figures.

use std::path::Path;

use serde::Deserialize;

use crate::experiment::{EpochRecord, RunResult};

/// The figures of one repetition, as kept in its `summary.json` and `epochs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RepRecord {
    /// Repetition index (the RNG streams' key beside the seed).
    pub rep: u64,
    /// Learning seed.
    pub seed: u64,
    /// Wall time (s).
    pub wall_s: f64,
    /// Executed samples.
    pub samples: u64,
    /// LLM prototypes at the end.
    pub prototypes: usize,
    /// Final validation RMSE (m).
    pub val_rmse: f64,
    /// Test RMSE (m).
    pub test_rmse: f64,
    /// Final validation RMSE as observed (m), for noisy bodies (for an OARBF: its queries').
    pub val_observed_rmse: Option<f64>,
    /// Test RMSE as observed (m), for noisy bodies (for an OARBF: its queries').
    pub test_observed_rmse: Option<f64>,
    /// Training targets missed by more than 1 cm at the end (for an OARBF: its queries from every
    /// home, so up to homes × targets).
    pub train_missed: usize,
    /// Test targets missed by more than 1 cm.
    pub test_missed: usize,
    /// Number of training and of test targets.
    pub targets: (usize, usize),
    /// OARBF neurons, when an OARBF learned (then `val_rmse` and `test_rmse` are its queries').
    pub neurons: Option<usize>,
    /// Share of the OARBF's queries that stayed in their start's branch.
    pub consistency: Option<f64>,
    /// Every epoch's record.
    pub epochs: Vec<EpochRecord>,
}

impl RepRecord {
    /// A record with no figures (a base for struct updates).
    pub fn empty() -> Self {
        Self {
            rep: 0,
            seed: 0,
            wall_s: 0.0,
            samples: 0,
            prototypes: 0,
            val_rmse: 0.0,
            test_rmse: 0.0,
            val_observed_rmse: None,
            test_observed_rmse: None,
            train_missed: 0,
            test_missed: 0,
            targets: (0, 0),
            neurons: None,
            consistency: None,
            epochs: Vec::new(),
        }
    }

    /// The record of a finished run.
    pub fn from_result(rep: u64, seed: u64, res: &RunResult, wall_s: f64) -> Self {
        Self {
            rep,
            seed,
            wall_s,
            samples: res.samples,
            prototypes: res.llm.prototypes(),
            val_rmse: res.validation_rmse(),
            test_rmse: res.test_rmse(),
            val_observed_rmse: res.validation_observed_rmse(),
            test_observed_rmse: res.test_observed_rmse(),
            train_missed: res
                .oarbf
                .as_ref()
                .map_or(res.train.missed(0.01), |o| o.train_missed(0.01)),
            test_missed: res
                .oarbf
                .as_ref()
                .map_or(res.test.missed(0.01), |o| o.test_missed(0.01)),
            targets: (res.train.errors.len(), res.test.errors.len()),
            neurons: res.oarbf.as_ref().map(|o| o.net.neurons()),
            consistency: res.oarbf.as_ref().map(|o| o.consistency()),
            epochs: res.epochs.clone(),
        }
    }

    /// Reads a repetition's `summary.json` and `epochs.csv` from `dir`.
    pub fn read(dir: &Path) -> Result<(Self, serde_json::Value), String> {
        #[derive(Deserialize)]
        struct S {
            seed: u64,
            repetition: u64,
            wall_s: f64,
            samples: u64,
            prototypes: usize,
            validation_rmse_m: f64,
            test_rmse_m: f64,
            validation_observed_rmse_m: Option<f64>,
            test_observed_rmse_m: Option<f64>,
            train_missed_1cm: usize,
            test_missed_1cm: usize,
            train_targets: usize,
            test_targets: usize,
            neurons: Option<usize>,
            oarbf_train_rmse_m: Option<f64>,
            oarbf_test_rmse_m: Option<f64>,
            oarbf_train_observed_rmse_m: Option<f64>,
            oarbf_test_observed_rmse_m: Option<f64>,
            consistency: Option<f64>,
            oarbf_train_missed_1cm: Option<usize>,
            oarbf_test_missed_1cm: Option<usize>,
            config: serde_json::Value,
        }
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let s: S = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let path = dir.join("epochs.csv");
        let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let epochs = parse_epochs_csv(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok((
            Self {
                rep: s.repetition,
                seed: s.seed,
                wall_s: s.wall_s,
                samples: s.samples,
                prototypes: s.prototypes,
                val_rmse: s.oarbf_train_rmse_m.unwrap_or(s.validation_rmse_m),
                test_rmse: s.oarbf_test_rmse_m.unwrap_or(s.test_rmse_m),
                val_observed_rmse: s.oarbf_train_observed_rmse_m.or(s.validation_observed_rmse_m),
                test_observed_rmse: s.oarbf_test_observed_rmse_m.or(s.test_observed_rmse_m),
                train_missed: s.oarbf_train_missed_1cm.unwrap_or(s.train_missed_1cm),
                test_missed: s.oarbf_test_missed_1cm.unwrap_or(s.test_missed_1cm),
                targets: (s.train_targets, s.test_targets),
                neurons: s.neurons,
                consistency: s.consistency,
                epochs,
            },
            s.config,
        ))
    }
}

/// The header of `epochs.csv`: means over the repetitions, then spreads.
pub const EPOCHS_HEADER: &str =
    "epoch,samples,refused,trials,prototypes,val_rmse_m,val_max_m,val_observed_rmse_m,mean_weight,neurons,val_rmse_std_m,prototypes_std,reps";

/// Parses the first ten columns of an `epochs.csv` back into records (one repetition's file).
pub fn parse_epochs_csv(text: &str) -> Result<Vec<EpochRecord>, String> {
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h == EPOCHS_HEADER => {}
        other => return Err(format!("unexpected header {other:?}, expected {EPOCHS_HEADER:?}")),
    }
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 13 {
            return Err(format!("line {}: {} fields, expected 13", i + 2, f.len()));
        }
        let num = |k: usize| {
            f[k].parse::<f64>()
                .map_err(|_| format!("line {}, column {}: {:?} is not a number", i + 2, k + 1, f[k]))
        };
        out.push(EpochRecord {
            epoch: num(0)? as usize,
            samples: num(1)? as u64,
            refused: num(2)? as u64,
            trials: num(3)? as u64,
            prototypes: num(4)? as usize,
            val_rmse: num(5)?,
            val_max: num(6)?,
            val_observed_rmse: if f[7].is_empty() { None } else { Some(num(7)?) },
            mean_weight: num(8)?,
            neurons: num(9)? as usize,
        });
    }
    Ok(out)
}

/// Mean and sample standard deviation (0 for fewer than two values).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let k = values.len();
    if k == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / k as f64;
    if k < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (k - 1) as f64;
    (mean, var.sqrt())
}

/// One epoch across repetitions.
#[derive(Debug, Clone, PartialEq)]
pub struct EpochStats {
    /// The means of every field (the validation RMSE's mean in `mean.val_rmse`).
    pub mean: EpochRecord,
    /// Standard deviation of the validation RMSE across repetitions (m).
    pub val_rmse_std: f64,
    /// Standard deviation of the prototype count.
    pub prototypes_std: f64,
    /// Repetitions that reached this epoch.
    pub reps: usize,
}

/// Per-epoch statistics over repetitions (an epoch counts the repetitions that reached it).
pub fn epoch_stats(reps: &[RepRecord]) -> Vec<EpochStats> {
    let longest = reps.iter().map(|r| r.epochs.len()).max().unwrap_or(0);
    (0..longest)
        .map(|e| {
            let rows: Vec<&EpochRecord> = reps.iter().filter_map(|r| r.epochs.get(e)).collect();
            let col = |f: &dyn Fn(&EpochRecord) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let m = |f: &dyn Fn(&EpochRecord) -> f64| mean_std(&col(f)).0;
            let obs: Vec<f64> = rows.iter().filter_map(|r| r.val_observed_rmse).collect();
            let (val, val_sd) = mean_std(&col(&|r| r.val_rmse));
            let (protos, protos_sd) = mean_std(&col(&|r| r.prototypes as f64));
            EpochStats {
                mean: EpochRecord {
                    epoch: rows[0].epoch,
                    samples: m(&|r| r.samples as f64).round() as u64,
                    refused: m(&|r| r.refused as f64).round() as u64,
                    trials: m(&|r| r.trials as f64).round() as u64,
                    prototypes: protos.round() as usize,
                    val_rmse: val,
                    val_max: m(&|r| r.val_max),
                    val_observed_rmse: if obs.is_empty() { None } else { Some(mean_std(&obs).0) },
                    mean_weight: m(&|r| r.mean_weight),
                    neurons: m(&|r| r.neurons as f64).round() as usize,
                },
                val_rmse_std: val_sd,
                prototypes_std: protos_sd,
                reps: rows.len(),
            }
        })
        .collect()
}

/// `epochs.csv` from per-epoch statistics (for one repetition the spreads are 0).
pub fn epochs_csv(stats: &[EpochStats]) -> String {
    let mut s = String::from(EPOCHS_HEADER);
    s.push('\n');
    for st in stats {
        let e = &st.mean;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            e.epoch,
            e.samples,
            e.refused,
            e.trials,
            e.prototypes,
            e.val_rmse,
            e.val_max,
            e.val_observed_rmse.map(|v| v.to_string()).unwrap_or_default(),
            e.mean_weight,
            e.neurons,
            st.val_rmse_std,
            st.prototypes_std,
            st.reps
        ));
    }
    s
}

/// `reps.csv`: one row per repetition.
pub fn reps_csv(reps: &[RepRecord]) -> String {
    let mut s = String::from("rep,seed,samples,prototypes,val_rmse_m,test_rmse_m,val_observed_rmse_m,test_observed_rmse_m,train_missed_1cm,test_missed_1cm\n");
    let o = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    for r in reps {
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            r.rep,
            r.seed,
            r.samples,
            r.prototypes,
            r.val_rmse,
            r.test_rmse,
            o(r.val_observed_rmse),
            o(r.test_observed_rmse),
            r.train_missed,
            r.test_missed
        ));
    }
    s
}

/// Executed samples at the end of the first epoch whose validation RMSE is below `threshold` (m);
/// `None` if no epoch got there. The replay ablation's "samples to 1 cm" (issue 5).
pub fn samples_to(epochs: &[EpochRecord], threshold: f64) -> Option<u64> {
    epochs.iter().find(|e| e.val_rmse < threshold).map(|e| e.samples)
}

/// [`samples_to`] for every repetition that got below `threshold`.
pub fn samples_to_each(reps: &[RepRecord], threshold: f64) -> Vec<f64> {
    reps.iter()
        .filter_map(|r| samples_to(&r.epochs, threshold))
        .map(|s| s as f64)
        .collect()
}

/// The first epoch from which the mean validation RMSE stays within 10 % of its final value.
pub fn converge_epoch(stats: &[EpochStats]) -> usize {
    let Some(last) = stats.last() else { return 0 };
    let bound = 1.1 * last.mean.val_rmse;
    let mut epoch = last.mean.epoch;
    for st in stats.iter().rev() {
        if st.mean.val_rmse <= bound {
            epoch = st.mean.epoch;
        } else {
            break;
        }
    }
    epoch
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(epoch: usize, val: f64, protos: usize) -> EpochRecord {
        EpochRecord {
            epoch,
            samples: epoch as u64 * 100,
            refused: 0,
            trials: 0,
            prototypes: protos,
            val_rmse: val,
            val_max: val,
            val_observed_rmse: None,
            mean_weight: 0.5,
            neurons: 0,
        }
    }

    fn rep(vals: &[f64]) -> RepRecord {
        RepRecord {
            seed: 1,
            val_rmse: *vals.last().unwrap(),
            epochs: vals.iter().enumerate().map(|(e, v)| rec(e, *v, 10 + e)).collect(),
            ..RepRecord::empty()
        }
    }

    #[test]
    fn mean_and_sample_std() {
        assert_eq!(mean_std(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
        assert_eq!(mean_std(&[4.0]), (4.0, 0.0));
    }

    #[test]
    fn epoch_stats_and_convergence() {
        let reps = vec![rep(&[1.0, 0.5, 0.30, 0.22, 0.20]), rep(&[1.0, 0.7, 0.30, 0.22, 0.20])];
        let st = epoch_stats(&reps);
        assert_eq!(st.len(), 5);
        assert!((st[1].mean.val_rmse - 0.6).abs() < 1e-15);
        assert!((st[1].val_rmse_std - (0.02f64).sqrt()).abs() < 1e-12);
        // Final 0.20: within 10 % (≤ 0.22) from epoch 3 on.
        assert_eq!(converge_epoch(&st), 3);
        let recs = [rec(0, 0.5, 1), rec(1, 0.009, 2), rec(2, 0.002, 3)];
        assert_eq!(samples_to(&recs, 0.01), Some(recs[1].samples));
        assert_eq!(samples_to(&recs, 0.001), None);
        let csv = epochs_csv(&st);
        assert!(csv.starts_with(EPOCHS_HEADER));
        let back = parse_epochs_csv(&csv).unwrap();
        assert_eq!(back.len(), 5);
        assert_eq!(back[2].val_rmse, 0.3);
        assert_eq!(back[4].prototypes, 14);
        assert!(parse_epochs_csv("epoch,x\n").is_err());
    }

    #[test]
    fn a_repetition_that_stopped_early_counts_where_it_ran() {
        let st = epoch_stats(&[rep(&[1.0, 0.5, 0.4]), rep(&[1.0, 0.7])]);
        assert_eq!(st[1].reps, 2);
        assert_eq!(st[2].reps, 1);
        assert_eq!(st[2].mean.val_rmse, 0.4);
    }
}
