//! `robot.csv` and the `robot` section of `summary.json`: what a run measured on the robot it
//! learned on, when that robot is not the config's model (a remote robot, a Python body, a
//! simulated `[robot]`). One [`RobotRow`] per validation on the robot; the run's whole record
//! ([`RobotRecord`]) is kept in the checkpoint, so a resumed run goes on with it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{csv_of, opt, read_text, rows_of, CsvRow, FileError};

/// One evaluation of a target set on the robot: each target's posture executed, observed
/// [`RobotRecord::REPEATS`] times, scored at the mean observed position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotSet {
    /// Targets scored (those with at least one observation).
    pub targets: usize,
    /// Targets with no observation (every repeat refused or lost).
    pub lost: usize,
    /// RMSE on the robot, as observed (m).
    pub observed_rmse_m: f64,
    /// The same with the observation noise removed in quadrature, `sqrt(max(0, mean(e²) −
    /// n σ̂² / k))` (m): the figure to read as the robot's accuracy.
    pub rmse_m: f64,
    /// Largest observed error (m).
    pub max_observed_m: f64,
    /// Noise-free RMSE on the robot, known only when the robot is simulated (m): the truth the
    /// report is checked against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_rmse_m: Option<f64>,
}

/// One row of `robot.csv`: a validation on the robot after an epoch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotRow {
    /// Epoch (0: before learning).
    pub epoch: usize,
    /// Learning samples so far.
    pub samples: u64,
    /// Evaluation movements so far (this one included).
    pub eval_movements: u64,
    /// Validation targets scored.
    pub targets: usize,
    /// RMSE on the robot as observed (m).
    pub observed_rmse_m: f64,
    /// The same with the noise removed (m).
    pub rmse_m: f64,
    /// The noise-free truth, for a simulated robot (m).
    pub true_rmse_m: Option<f64>,
}

/// The header of `robot.csv`.
pub const HEADER: &str = "epoch,samples,eval_movements,targets,observed_rmse_m,rmse_m,true_rmse_m";

impl CsvRow for RobotRow {
    const HEADER: &'static str = HEADER;
    fn fields(&self) -> Vec<String> {
        vec![
            self.epoch.to_string(),
            self.samples.to_string(),
            self.eval_movements.to_string(),
            self.targets.to_string(),
            self.observed_rmse_m.to_string(),
            self.rmse_m.to_string(),
            opt(self.true_rmse_m),
        ]
    }
}

/// Everything a run measured on its robot so far (kept in `checkpoint.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotRecord {
    /// The hand at the first home, as observed on the robot (mean of the repeats).
    pub home_observed: Vec<f64>,
    /// The same posture's hand on the config's model.
    pub home_model: Vec<f64>,
    /// Sum of squared deviations of repeated observations from their posture's mean (m²).
    pub noise_ss: f64,
    /// Its degrees of freedom (per coordinate, pooled over every repeated posture).
    pub noise_dof: u64,
    /// Postures visited for evaluation (home included).
    pub movements: u64,
    /// Commands sent for evaluation (a posture's repeats are commands, not movements).
    pub observations: u64,
    /// Positions received for evaluation (finite, before outliers are rejected).
    #[serde(default)]
    pub received: u64,
    /// Observations rejected as outliers: farther than [`RobotRecord::outlier_threshold`] from
    /// their posture's median observation.
    #[serde(default)]
    pub outliers: u64,
    /// A robust σ per coordinate from the home's observations (1.4826 × their median absolute
    /// deviation, m): the scale of the outlier threshold.
    #[serde(default)]
    pub home_sigma: f64,
    /// The validation subset's evaluations, one per validation.
    pub rows: Vec<RobotRow>,
    /// The test targets' evaluation, at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test: Option<RobotSet>,
}

impl RobotRecord {
    /// Observations of every evaluated posture: they estimate the noise and divide its share of
    /// the squared error by 3. Five instead brought the worst repetition's report error on three
    /// mismatched arms from 13 / 12 / 12 % to 7 / 12 / 10 % of the truth (CHANGELOG.md, "Measurements up to 0.2.0: A
    /// robot that is not its model"), for two more commands per posture: the rest is the sampling
    /// of 100 targets.
    pub const REPEATS: usize = 3;
    /// Observations at home before learning, for the noise estimate and the home's offset.
    pub const HOME_REPEATS: usize = 10;

    /// The observation noise estimated on the robot: σ̂ per coordinate (m), from repeated
    /// observations of the same posture; 0 before any.
    pub fn noise_sigma(&self) -> f64 {
        if self.noise_dof == 0 {
            0.0
        } else {
            (self.noise_ss / self.noise_dof as f64).sqrt()
        }
    }

    /// How far an observation may be from its posture's median observation before it is
    /// rejected as an outlier (m): 6 robust σ per coordinate's worth, at least 1 mm.
    pub fn outlier_threshold(&self) -> f64 {
        (6.0 * self.home_sigma * (self.home_model.len() as f64).sqrt()).max(1e-3)
    }

    /// How far the robot's hand at home is from where the model puts it (m).
    pub fn home_offset(&self) -> f64 {
        goalbabble::distance(&self.home_observed, &self.home_model)
    }
}

/// The `robot` section of a run's `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotFigures {
    /// How far the robot's hand at home is from the model's (m).
    pub home_offset_m: f64,
    /// Observation noise estimated on the robot, σ̂ per coordinate (m).
    pub noise_sigma_m: f64,
    /// Learning samples (movements learned from).
    pub learning_movements: u64,
    /// Evaluation movements (postures visited to measure).
    pub eval_movements: u64,
    /// Evaluation commands (with the repeats).
    pub eval_observations: u64,
    /// Evaluation observations rejected as outliers.
    pub eval_outliers: u64,
    /// Evaluation movements as a share of all movements.
    pub eval_share: f64,
    /// The last validation on the robot (its subset of the training targets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<RobotRow>,
    /// The test targets on the robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test: Option<RobotSet>,
}

impl RobotFigures {
    /// The figures of a record after `samples` learning samples.
    pub fn of(record: &RobotRecord, samples: u64) -> Self {
        let total = samples + record.movements;
        Self {
            home_offset_m: record.home_offset(),
            noise_sigma_m: record.noise_sigma(),
            learning_movements: samples,
            eval_movements: record.movements,
            eval_observations: record.observations,
            eval_outliers: record.outliers,
            eval_share: record.movements as f64 / total.max(1) as f64,
            validation: record.rows.last().cloned(),
            test: record.test.clone(),
        }
    }
}

/// `robot.csv` of these rows.
pub fn write(rows: &[RobotRow]) -> String {
    csv_of(rows)
}

/// Parses `robot.csv` text; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<Vec<RobotRow>, FileError> {
    match text.lines().next() {
        Some(h) if h == HEADER => rows_of(text, source, "robot.csv"),
        other => Err(FileError::Malformed {
            path: source.into(),
            what: "robot.csv",
            message: format!("the header is {other:?}, expected {HEADER:?}"),
        }),
    }
}

/// Reads `dir/robot.csv`.
pub fn read(dir: &Path) -> Result<Vec<RobotRow>, FileError> {
    let path = dir.join("robot.csv");
    parse(&read_text(&path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_the_noise_is_pooled() {
        let rows = vec![
            RobotRow {
                epoch: 0,
                samples: 0,
                eval_movements: 31,
                targets: 20,
                observed_rmse_m: 0.25,
                rmse_m: 0.2484,
                true_rmse_m: Some(0.2481),
            },
            RobotRow {
                epoch: 1,
                samples: 1000,
                eval_movements: 51,
                targets: 20,
                observed_rmse_m: 0.006,
                rmse_m: 0.004,
                true_rmse_m: None,
            },
        ];
        let text = write(&rows);
        assert_eq!(text.lines().next(), Some(HEADER));
        assert_eq!(super::super::serde_header(&rows[0]), HEADER);
        assert_eq!(parse(&text, "robot.csv").unwrap(), rows);
        assert!(parse("epoch\n", "r.csv")
            .unwrap_err()
            .to_string()
            .contains("the header is"));
        let rec = RobotRecord {
            home_observed: vec![0.0, 0.03, 0.04],
            home_model: vec![0.0; 3],
            noise_ss: 0.0004 * 100.0,
            noise_dof: 100,
            movements: 10,
            observations: 30,
            received: 30,
            outliers: 0,
            home_sigma: 0.0,
            rows,
            test: None,
        };
        assert!((rec.noise_sigma() - 0.02).abs() < 1e-12);
        assert!((rec.home_offset() - 0.05).abs() < 1e-12);
        let f = RobotFigures::of(&rec, 90);
        assert!((f.eval_share - 0.1).abs() < 1e-12);
        assert_eq!(f.validation.unwrap().epoch, 1);
    }
}
