//! `summary.json`: the manifest of a run ([`RunSummary`]) or of repetitions ([`RepsSummary`]),
//! tagged by `kind`; every figure in metres, grouped by what it is of, and the whole config.
//! Optional figures are left out when they do not apply (no nulls).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{json, read_text, FileError};
use crate::config::RawConfig;

/// `summary.json`: a single run's or a set of repetitions'.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SummaryFile {
    /// One run (`run`, or one repetition's folder).
    Run(RunSummary),
    /// Repetitions (`run --reps`, a `table1` row).
    Repetitions(RepsSummary),
}

/// An evaluation of the LLM on a target set at the end of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetFigures {
    /// Targets in the set.
    pub targets: usize,
    /// Noise-free RMSE (m).
    pub rmse_m: f64,
    /// Largest noise-free error (m).
    pub max_m: f64,
    /// RMSE as observed through the body's noise (m), for noisy bodies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observed_rmse_m: Option<f64>,
    /// Targets missed by more than 1 cm.
    pub missed_1cm: usize,
}

/// The OARBF's output-feedback queries of one target set from every phase's home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QueryFigures {
    /// Queries (targets × homes).
    pub queries: usize,
    /// Noise-free RMSE (m).
    pub rmse_m: f64,
    /// RMSE as observed (m), for noisy bodies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observed_rmse_m: Option<f64>,
    /// Queries missed by more than 1 cm.
    pub missed_1cm: usize,
    /// Queries missed by more than 8 mm (the paper's Baxter AGB figure).
    pub missed_8mm: usize,
}

/// The OARBF at the end of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OarbfFigures {
    /// Hidden neurons.
    pub neurons: usize,
    /// Queries of the training targets.
    pub train: QueryFigures,
    /// Queries of the test targets.
    pub test: QueryFigures,
    /// Share of all queries that stayed in their start posture's branch.
    pub consistency: f64,
    /// Share of all queries that converged.
    pub converged: f64,
}

/// `summary.json` of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// goalbabble's version.
    pub goalbabble_version: String,
    /// Config name.
    pub name: String,
    /// Learning seed.
    pub seed: u64,
    /// Repetition index (0 for a single run).
    pub repetition: u64,
    /// Wall time of the run (s); with `eval_s` the only fields that differ between identical runs.
    pub wall_s: f64,
    /// Of `wall_s`, the time spent evaluating: each epoch's validations and the final evaluation
    /// (s). Absent (0) in files from before it was kept.
    #[serde(default)]
    pub eval_s: f64,
    /// Executed samples.
    pub samples: u64,
    /// Refused commands.
    pub refused: u64,
    /// Goal trials.
    pub trials: u64,
    /// LLM prototypes.
    pub prototypes: usize,
    /// Epochs run.
    pub epochs: usize,
    /// The LLM on the training targets (the validation set).
    pub validation: SetFigures,
    /// The LLM on the held-out test targets.
    pub test: SetFigures,
    /// Executed samples until the validation RMSE first fell below 1 cm (end of that epoch).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_to_1cm: Option<u64>,
    /// Why the run stopped early, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
    /// Collapses the guard detected (docs/design.md §13).
    #[serde(default)]
    pub collapses: u64,
    /// Recoveries from them (reverts to the last healthy estimate).
    #[serde(default)]
    pub recoveries: u64,
    /// The OARBF, when it learned alongside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf: Option<OarbfFigures>,
    /// What the run measured on its robot, when it learned on one that is not the model; every
    /// other figure of this file is computed on the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<Box<super::robot::RobotFigures>>,
    /// The folder the config's relative file names resolve from (the figures read a URDF arm
    /// from it); absent in files from before it was kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_dir: Option<std::path::PathBuf>,
    /// The whole config.
    pub config: RawConfig,
}

impl RunSummary {
    /// The run's model's validation RMSE (m): the OARBF's training queries' when it learned, else
    /// the LLM's.
    pub fn validation_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.validation.rmse_m, |o| o.train.rmse_m)
    }

    /// The run's model's test RMSE (m), in the same sense.
    pub fn test_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.test.rmse_m, |o| o.test.rmse_m)
    }

    /// The validation RMSE as observed (m), for noisy bodies, in the same sense.
    pub fn validation_observed_rmse(&self) -> Option<f64> {
        self.oarbf
            .as_ref()
            .map_or(self.validation.observed_rmse_m, |o| o.train.observed_rmse_m)
    }

    /// The test RMSE as observed (m), for noisy bodies, in the same sense.
    pub fn test_observed_rmse(&self) -> Option<f64> {
        self.oarbf
            .as_ref()
            .map_or(self.test.observed_rmse_m, |o| o.test.observed_rmse_m)
    }

    /// Training targets (OARBF: queries from every home) missed by more than 1 cm.
    pub fn train_missed(&self) -> usize {
        self.oarbf
            .as_ref()
            .map_or(self.validation.missed_1cm, |o| o.train.missed_1cm)
    }

    /// Test targets (OARBF: queries) missed by more than 1 cm.
    pub fn test_missed(&self) -> usize {
        self.oarbf.as_ref().map_or(self.test.missed_1cm, |o| o.test.missed_1cm)
    }
}

/// Mean, spread and median of a figure over repetitions (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RmseSpread {
    /// Mean.
    pub mean_m: f64,
    /// Sample standard deviation.
    pub std_m: f64,
    /// Median.
    pub median_m: f64,
    /// Mean as observed, for noisy bodies.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observed_mean_m: Option<f64>,
}

/// Mean, median and lowest of a share over repetitions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Lowest value.
    pub min: f64,
}

/// The OARBF over repetitions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OarbfSpread {
    /// Mean neurons.
    pub neurons: f64,
    /// Consistency.
    pub consistency: Spread,
}

/// `summary.json` of repetitions: means and spreads of the final figures. With an OARBF the
/// RMSEs and missed counts are its feedback queries' from every home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RepsSummary {
    /// goalbabble's version.
    pub goalbabble_version: String,
    /// Config name.
    pub name: String,
    /// Learning seed (repetition `r` uses the streams of `(seed, r)`).
    pub seed: u64,
    /// Number of repetitions.
    pub reps: usize,
    /// Sum of the repetitions' wall times (s).
    pub wall_s: f64,
    /// Mean executed samples.
    pub samples: f64,
    /// Mean prototypes.
    pub prototypes: f64,
    /// Final validation RMSE.
    pub validation: RmseSpread,
    /// Test RMSE.
    pub test: RmseSpread,
    /// Mean training targets (or queries) missed by > 1 cm.
    pub train_missed_1cm: f64,
    /// Mean test targets (or queries) missed by > 1 cm.
    pub test_missed_1cm: f64,
    /// First epoch from which the mean validation RMSE stays within 10 % of its final value.
    pub converge_epoch: usize,
    /// Repetitions whose LLM validation RMSE fell below 1 cm.
    pub reached_1cm: usize,
    /// Median over those repetitions of the executed samples until then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_to_1cm_median: Option<f64>,
    /// Collapses detected, summed over the repetitions.
    #[serde(default)]
    pub collapses: u64,
    /// Repetitions with at least one collapse.
    #[serde(default)]
    pub collapsed_reps: usize,
    /// Recoveries, summed over the repetitions.
    #[serde(default)]
    pub recoveries: u64,
    /// The OARBF, when it learned.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf: Option<OarbfSpread>,
    /// The whole config (as in the repetitions' summaries).
    pub config: RawConfig,
}

impl SummaryFile {
    /// The file as pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// Parses `summary.json` text.
    pub fn parse(text: &str, source: &str) -> Result<Self, FileError> {
        json(text, source, "summary.json")
    }

    /// Reads `dir/summary.json`.
    pub fn read(dir: &Path) -> Result<Self, FileError> {
        let path = dir.join("summary.json");
        Self::parse(&read_text(&path)?, &path.display().to_string())
    }

    /// The config name.
    pub fn name(&self) -> &str {
        match self {
            SummaryFile::Run(s) => &s.name,
            SummaryFile::Repetitions(s) => &s.name,
        }
    }

    /// The config.
    pub fn config(&self) -> &RawConfig {
        match self {
            SummaryFile::Run(s) => &s.config,
            SummaryFile::Repetitions(s) => &s.config,
        }
    }
}
