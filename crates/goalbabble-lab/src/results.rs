//! A run's results as files, and repetitions read back from them: [`write_run`] writes a run's
//! folder (docs/files.md), [`Rep`] is one repetition's figures (from a finished run or from its
//! folder, so that shards run on different machines merge into the same figures), and
//! [`write_reps`] writes the means and spreads of repetitions.

use std::path::{Path, PathBuf};

use crate::config::RawConfig;
use crate::files::epochs::{self, EpochRow};
use crate::files::model::ModelFile;
use crate::files::queries::{self, QueryRow};
use crate::files::reps::{self, RepRow};
use crate::files::robot::{self, RobotFigures};
use crate::files::summary::{
    OarbfFigures, OarbfSpread, QueryFigures, RepsSummary, RmseSpread, RunSummary, SetFigures, Spread, SummaryFile,
};
use crate::files::targets::{self, TargetRow};
use crate::files::{interest, write_result, FileError};
use crate::prepared::Prepared;
use crate::run::{OarbfOutcome, RunResult};
use crate::stats::{converge_epoch, epoch_stats, mean, mean_std, median, samples_to};

use goalbabble::eval::Evaluation;
use goalbabble::goal::Targets;

/// Creates repetition `rep`'s folder in `dir`, recorded in `dir`'s manifest; returns its path.
pub fn rep_folder(dir: &Path, rep: u64) -> Result<PathBuf, FileError> {
    crate::files::manifest::record_folder(dir, &format!("rep-{rep:03}"))
}

fn set_figures(ev: &Evaluation) -> SetFigures {
    SetFigures {
        targets: ev.errors.len(),
        rmse_m: ev.rmse(),
        max_m: ev.max(),
        observed_rmse_m: ev.observed_rmse(),
        missed_1cm: ev.missed(0.01),
    }
}

fn oarbf_figures(o: &OarbfOutcome) -> OarbfFigures {
    OarbfFigures {
        neurons: o.neurons,
        train: QueryFigures {
            queries: o.train_queries(),
            rmse_m: o.train_rmse(),
            observed_rmse_m: o.train_observed_rmse(),
            missed_1cm: o.train_missed(0.01),
            missed_8mm: o.train_missed(0.008),
        },
        test: QueryFigures {
            queries: o.test_queries(),
            rmse_m: o.test_rmse(),
            observed_rmse_m: o.test_observed_rmse(),
            missed_1cm: o.test_missed(0.01),
            missed_8mm: o.test_missed(0.008),
        },
        consistency: o.consistency(),
        converged: o.converged(),
    }
}

/// The summary of a finished run.
pub fn summary(prepared: &Prepared, seed: u64, rep: u64, res: &RunResult, wall_s: f64) -> RunSummary {
    let cfg = &prepared.config;
    RunSummary {
        goalbabble_version: env!("CARGO_PKG_VERSION").into(),
        name: cfg.name.clone(),
        seed,
        repetition: rep,
        wall_s,
        eval_s: res.eval_s,
        samples: res.samples,
        refused: res.refused,
        trials: res.trials,
        prototypes: res.prototypes(),
        epochs: res.epochs.len().saturating_sub(1),
        validation: set_figures(&res.train),
        test: set_figures(&res.test),
        samples_to_1cm: samples_to(&res.epochs, 0.01),
        stopped: res.stopped.clone(),
        collapses: res.babbler.collapses(),
        recoveries: res.babbler.recoveries(),
        oarbf: res.oarbf.as_ref().map(oarbf_figures),
        robot: res.robot.as_ref().map(|r| Box::new(RobotFigures::of(r, res.samples))),
        base_dir: Some(cfg.base_dir.clone()),
        config: cfg.raw.clone(),
    }
}

fn target_rows(targets: &Targets, ev: &Evaluation) -> Vec<TargetRow> {
    targets
        .iter()
        .enumerate()
        .map(|(i, t)| TargetRow {
            target: t.to_vec(),
            reached: ev.reached[i].clone(),
            q: ev.postures[i].clone(),
            error_m: ev.errors[i],
            observed_error_m: ev.observed_errors.as_ref().map(|o| o[i]),
        })
        .collect()
}

fn query_rows(o: &OarbfOutcome) -> Vec<QueryRow> {
    let mut rows = Vec::new();
    for (set, evals) in [("train", &o.train), ("test", &o.test)] {
        for ev in evals {
            for i in 0..ev.errors.len() {
                rows.push(QueryRow {
                    set: set.into(),
                    target: i,
                    start: ev.start,
                    error_m: ev.errors[i],
                    consistent: ev.consistent[i],
                    converged: ev.converged[i],
                    iterations: ev.iterations[i],
                    residual: ev.residuals.get(i).copied(),
                    distances: ev.distances.get(i).copied().flatten(),
                    q: ev.postures[i].clone(),
                });
            }
        }
    }
    rows
}

/// Writes every result file of repetition `rep` of `prepared` into `dir`; returns its summary.
pub fn write_run(
    dir: &Path,
    prepared: &Prepared,
    seed: u64,
    rep: u64,
    res: &RunResult,
    wall_s: f64,
) -> Result<RunSummary, FileError> {
    let joints = prepared.config.body.model.joint_names();
    let task = prepared.config.body.model.task_names();
    write_result(dir, "epochs.csv", epochs::write(&res.epochs).as_bytes())?;
    write_result(
        dir,
        "train_targets.csv",
        targets::write(&target_rows(&prepared.train, &res.train), &task, &joints).as_bytes(),
    )?;
    write_result(
        dir,
        "test_targets.csv",
        targets::write(&target_rows(&prepared.test, &res.test), &task, &joints).as_bytes(),
    )?;
    if let Some(o) = &res.oarbf {
        write_result(
            dir,
            "oarbf_queries.csv",
            queries::write(&query_rows(o), &joints).as_bytes(),
        )?;
    }
    if !res.interest.is_empty() {
        write_result(dir, "interest.csv", interest::write(&res.interest).as_bytes())?;
    }
    if let Some(r) = &res.robot {
        write_result(dir, "robot.csv", robot::write(&r.rows).as_bytes())?;
    }
    let model = ModelFile::new(prepared.config.raw.body.clone(), res.model());
    write_result(dir, "model.json", model.to_json().as_bytes())?;
    let sum = summary(prepared, seed, rep, res, wall_s);
    write_result(dir, "summary.json", SummaryFile::Run(sum.clone()).to_json().as_bytes())?;
    Ok(sum)
}

/// One repetition's figures: its summary and its epochs.
#[derive(Debug, Clone, PartialEq)]
pub struct Rep {
    /// Its `summary.json`.
    pub summary: RunSummary,
    /// Its `epochs.csv`.
    pub epochs: Vec<EpochRow>,
}

impl Rep {
    /// The figures of a finished run.
    pub fn of(prepared: &Prepared, seed: u64, rep: u64, res: &RunResult, wall_s: f64) -> Self {
        Self {
            summary: summary(prepared, seed, rep, res, wall_s),
            epochs: res.epochs.clone(),
        }
    }

    /// Reads a repetition's folder (its `summary.json` and `epochs.csv`).
    pub fn read(dir: &Path) -> Result<Self, FileError> {
        let summary = match SummaryFile::read(dir)? {
            SummaryFile::Run(s) => s,
            SummaryFile::Repetitions(_) => {
                return Err(FileError::Malformed {
                    path: dir.join("summary.json").display().to_string(),
                    what: "summary.json",
                    message: "it summarises repetitions, but a repetition's own summary was expected".into(),
                })
            }
        };
        Ok(Self {
            summary,
            epochs: epochs::read(dir)?,
        })
    }

    /// Its row of `reps.csv`.
    pub fn row(&self) -> RepRow {
        let s = &self.summary;
        RepRow {
            rep: s.repetition,
            seed: s.seed,
            samples: s.samples,
            prototypes: s.prototypes,
            val_rmse_m: s.validation_rmse(),
            test_rmse_m: s.test_rmse(),
            val_observed_rmse_m: s.validation_observed_rmse(),
            test_observed_rmse_m: s.test_observed_rmse(),
            train_missed_1cm: s.train_missed(),
            test_missed_1cm: s.test_missed(),
            collapses: s.collapses,
        }
    }
}

fn rmse_spread(values: &[f64], observed: Option<Vec<f64>>) -> RmseSpread {
    let (mean_m, std_m) = mean_std(values);
    RmseSpread {
        mean_m,
        std_m,
        median_m: median(values),
        observed_mean_m: observed.map(|v| mean(&v)),
    }
}

/// The summary of repetitions (at least one).
pub fn reps_summary(name: &str, config: &RawConfig, seed: u64, reps: &[Rep]) -> RepsSummary {
    let col = |f: &dyn Fn(&RunSummary) -> f64| reps.iter().map(|r| f(&r.summary)).collect::<Vec<f64>>();
    let all = |f: &dyn Fn(&RunSummary) -> Option<f64>| reps.iter().map(|r| f(&r.summary)).collect::<Option<Vec<f64>>>();
    let runs: Vec<&[EpochRow]> = reps.iter().map(|r| r.epochs.as_slice()).collect();
    let to_1cm: Vec<f64> = reps
        .iter()
        .filter_map(|r| samples_to(&r.epochs, 0.01))
        .map(|s| s as f64)
        .collect();
    let oarbf = all(&|s| s.oarbf.as_ref().map(|o| o.neurons as f64)).and_then(|neurons| {
        let c = all(&|s| s.oarbf.as_ref().map(|o| o.consistency))?;
        Some(OarbfSpread {
            neurons: mean(&neurons),
            consistency: Spread {
                mean: mean(&c),
                median: median(&c),
                min: c.iter().copied().fold(f64::INFINITY, f64::min),
            },
        })
    });
    RepsSummary {
        goalbabble_version: env!("CARGO_PKG_VERSION").into(),
        name: name.into(),
        seed,
        reps: reps.len(),
        wall_s: col(&|s| s.wall_s).iter().sum(),
        samples: mean(&col(&|s| s.samples as f64)),
        prototypes: mean(&col(&|s| s.prototypes as f64)),
        validation: rmse_spread(&col(&|s| s.validation_rmse()), all(&|s| s.validation_observed_rmse())),
        test: rmse_spread(&col(&|s| s.test_rmse()), all(&|s| s.test_observed_rmse())),
        train_missed_1cm: mean(&col(&|s| s.train_missed() as f64)),
        test_missed_1cm: mean(&col(&|s| s.test_missed() as f64)),
        converge_epoch: converge_epoch(&epoch_stats(&runs)),
        reached_1cm: to_1cm.len(),
        samples_to_1cm_median: (!to_1cm.is_empty()).then(|| median(&to_1cm)),
        collapses: reps.iter().map(|r| r.summary.collapses).sum(),
        collapsed_reps: reps.iter().filter(|r| r.summary.collapses > 0).count(),
        recoveries: reps.iter().map(|r| r.summary.recoveries).sum(),
        oarbf,
        config: config.clone(),
    }
}

/// Writes the aggregate files of repetitions into `dir`: `epochs.csv` (means and spreads),
/// `reps.csv` and `summary.json`; returns the summary it wrote.
pub fn write_reps(
    dir: &Path,
    name: &str,
    config: &RawConfig,
    seed: u64,
    reps: &[Rep],
) -> Result<RepsSummary, FileError> {
    let runs: Vec<&[EpochRow]> = reps.iter().map(|r| r.epochs.as_slice()).collect();
    write_result(dir, "epochs.csv", epochs::write(&epoch_stats(&runs)).as_bytes())?;
    let rows: Vec<RepRow> = reps.iter().map(Rep::row).collect();
    write_result(dir, "reps.csv", reps::write(&rows).as_bytes())?;
    let sum = reps_summary(name, config, seed, reps);
    let file = SummaryFile::Repetitions(sum.clone());
    write_result(dir, "summary.json", file.to_json().as_bytes())?;
    Ok(sum)
}
