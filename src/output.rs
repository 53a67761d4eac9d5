//! Result files of a run (DESIGN §9): `epochs.csv`, `summary.json`, `model.json` and per-target
//! `train_targets.csv` / `test_targets.csv`. Every file is written to a temporary name and renamed,
//! so a crash never leaves half a file. Everything but `wall_s` in `summary.json` is a function of
//! the config and the seed: the same seed gives byte-identical files.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::aggregate::{self, mean_std, RepRecord};
use crate::config::{RawBody, RawConfig};
use crate::eval::Evaluation;
use crate::experiment::{EpochRecord, Prepared, RunResult};
use crate::goal::Targets;
use crate::learner::{Llm, LlmError, LlmModel, OarbfModel};

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// `epochs.csv` of one run (the spread columns are 0, `reps` is 1).
pub fn epochs_csv(epochs: &[EpochRecord]) -> String {
    let one = RepRecord {
        epochs: epochs.to_vec(),
        ..RepRecord::empty()
    };
    aggregate::epochs_csv(&aggregate::epoch_stats(&[one]))
}

/// `interest.csv`: the interest of every goal (columns) after every epoch (rows).
pub fn interest_csv(interest: &[Vec<f64>]) -> String {
    let goals = interest.first().map_or(0, Vec::len);
    let mut s = String::from("epoch");
    for g in 0..goals {
        s.push_str(&format!(",goal_{g}"));
    }
    s.push('\n');
    for (e, row) in interest.iter().enumerate() {
        s.push_str(&e.to_string());
        for v in row {
            s.push(',');
            s.push_str(&v.to_string());
        }
        s.push('\n');
    }
    s
}

/// Per-target results: the target, the posture the model gives, the position reached, the errors.
pub fn targets_csv(targets: &Targets, ev: &Evaluation) -> String {
    let n = targets.n();
    let m = ev.postures.first().map_or(0, Vec::len);
    let axes = ["x", "y", "z"];
    let axis = |i: usize| axes.get(i).map_or(format!("x{i}"), |a| a.to_string());
    let mut head: Vec<String> = (0..n).map(|i| format!("target_{}", axis(i))).collect();
    head.extend((0..n).map(|i| format!("reached_{}", axis(i))));
    head.extend((0..m).map(|j| format!("q{}", j + 1)));
    head.push("error_m".into());
    head.push("observed_error_m".into());
    let mut s = head.join(",");
    s.push('\n');
    for (i, t) in targets.iter().enumerate() {
        let mut row: Vec<String> = t.iter().map(f64::to_string).collect();
        row.extend(ev.reached[i].iter().map(f64::to_string));
        row.extend(ev.postures[i].iter().map(f64::to_string));
        row.push(ev.errors[i].to_string());
        row.push(opt(ev.observed_errors.as_ref().map(|o| o[i])));
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// `oarbf_queries.csv`: every feedback query of the OARBF (set, target, start posture, error,
/// consistency, convergence, iterations, posture).
pub fn oarbf_csv(prepared: &Prepared, o: &crate::experiment::OarbfOutcome) -> String {
    let m = prepared.config.q_home.len();
    let mut s = String::from(
        "set,target,start,error_m,consistent,converged,iterations,own_solution_rad,other_solution_rad,solutions_apart_rad",
    );
    for j in 1..=m {
        s.push_str(&format!(",q{j}"));
    }
    s.push('\n');
    for (set, evals) in [("train", &o.train), ("test", &o.test)] {
        for ev in evals {
            for i in 0..ev.errors.len() {
                s.push_str(&format!(
                    "{set},{i},{},{},{},{},{}",
                    ev.start, ev.errors[i], ev.consistent[i], ev.converged[i], ev.iterations[i]
                ));
                match ev.distances.get(i).copied().flatten() {
                    Some([a, b, c]) => s.push_str(&format!(",{a},{b},{c}")),
                    None => s.push_str(",,,"),
                }
                for v in &ev.postures[i] {
                    s.push_str(&format!(",{v}"));
                }
                s.push('\n');
            }
        }
    }
    s
}

/// Parses a versioned JSON file and checks its `format` and `version` tags.
fn checked_head(text: &str, format: &str, version: u32, what: &str) -> Result<serde_json::Value, String> {
    let head: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("not JSON (truncated or corrupt?): {e}"))?;
    match head.get("format").and_then(|f| f.as_str()) {
        Some(f) if f == format => {}
        other => {
            return Err(format!(
                "not a goalbabble {what} (format is {other:?}, expected {format:?})"
            ))
        }
    }
    match head.get("version").and_then(|v| v.as_u64()) {
        Some(v) if v == version as u64 => {}
        other => {
            return Err(format!(
                "{what} version {other:?} is not supported (this build reads version {version})"
            ))
        }
    }
    Ok(head)
}

/// `model.json`: the learned estimate and the body it was learned on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always `"goalbabble-model"`.
    pub format: String,
    /// Format version.
    pub version: u32,
    /// The body description from the config.
    pub body: RawBody,
    /// The home posture.
    pub q_home: Vec<f64>,
    /// The LLM.
    pub llm: LlmModel,
    /// The OARBF, when it learned alongside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf: Option<OarbfModel>,
}

impl ModelFile {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-model";
    /// The version this build writes and reads.
    pub const VERSION: u32 = 1;

    /// Parses and checks a model file's text, rebuilding the LLM.
    pub fn parse(text: &str) -> Result<(ModelFile, Llm), String> {
        let head = checked_head(text, Self::FORMAT, Self::VERSION, "model")?;
        let file: ModelFile = serde_json::from_value(head).map_err(|e| format!("malformed model: {e}"))?;
        let llm = Llm::from_model(&file.llm).map_err(|e: LlmError| e.to_string())?;
        Ok((file, llm))
    }
}

/// `summary.json`: the manifest of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    /// goalbabble's version.
    pub goalbabble_version: &'static str,
    /// Config name.
    pub name: &'a str,
    /// Learning seed.
    pub seed: u64,
    /// Repetition index (0 for a single run).
    pub repetition: u64,
    /// Wall time of the run (s); the only field that differs between identical runs.
    pub wall_s: f64,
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
    /// Final validation RMSE on the training targets (m).
    pub validation_rmse_m: f64,
    /// Final largest validation error (m).
    pub validation_max_m: f64,
    /// Final validation RMSE as observed (m), for noisy bodies.
    pub validation_observed_rmse_m: Option<f64>,
    /// Test RMSE (m).
    pub test_rmse_m: f64,
    /// Largest test error (m).
    pub test_max_m: f64,
    /// Test RMSE as observed (m), for noisy bodies.
    pub test_observed_rmse_m: Option<f64>,
    /// Training targets missed by more than 1 cm.
    pub train_missed_1cm: usize,
    /// Test targets missed by more than 1 cm.
    pub test_missed_1cm: usize,
    /// Number of training and test targets.
    pub train_targets: usize,
    /// Number of test targets.
    pub test_targets: usize,
    /// Executed samples until the validation RMSE first fell below 1 cm (end of that epoch).
    pub samples_to_1cm: Option<u64>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<&'a str>,
    /// OARBF neurons, when the OARBF learned alongside.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub neurons: Option<usize>,
    /// RMSE of the OARBF's feedback queries of the training targets from every phase's home (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_train_rmse_m: Option<f64>,
    /// The same for the test targets (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_test_rmse_m: Option<f64>,
    /// The OARBF's training queries' RMSE as observed (m), for noisy bodies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_train_observed_rmse_m: Option<f64>,
    /// The OARBF's test queries' RMSE as observed (m), for noisy bodies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_test_observed_rmse_m: Option<f64>,
    /// Share of the OARBF's queries that stayed in their start posture's branch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub consistency: Option<f64>,
    /// Share of the OARBF's queries that converged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_converged: Option<f64>,
    /// OARBF queries of training targets (all homes) missed by more than 1 cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_train_missed_1cm: Option<usize>,
    /// OARBF queries of test targets (all homes) missed by more than 1 cm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_test_missed_1cm: Option<usize>,
    /// OARBF queries of test targets (all homes) missed by more than 8 mm (the paper's Baxter
    /// AGB figure).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oarbf_test_missed_8mm: Option<usize>,
    /// The whole config.
    pub config: &'a RawConfig,
}

/// Builds the summary of a finished run.
pub fn summary<'a>(raw: &'a RawConfig, seed: u64, rep: u64, res: &'a RunResult, wall_s: f64) -> Summary<'a> {
    Summary {
        goalbabble_version: env!("CARGO_PKG_VERSION"),
        name: &raw.name,
        seed,
        repetition: rep,
        wall_s,
        samples: res.samples,
        refused: res.refused,
        trials: res.trials,
        prototypes: res.llm.prototypes(),
        epochs: res.epochs.len().saturating_sub(1),
        validation_rmse_m: res.train.rmse(),
        validation_max_m: res.train.max(),
        validation_observed_rmse_m: res.train.observed_rmse(),
        test_rmse_m: res.test.rmse(),
        test_max_m: res.test.max(),
        test_observed_rmse_m: res.test.observed_rmse(),
        train_missed_1cm: res.train.missed(0.01),
        test_missed_1cm: res.test.missed(0.01),
        train_targets: res.train.errors.len(),
        test_targets: res.test.errors.len(),
        samples_to_1cm: aggregate::samples_to(&res.epochs, 0.01),
        stopped: res.stopped.as_deref(),
        neurons: res.oarbf.as_ref().map(|o| o.net.neurons()),
        oarbf_train_rmse_m: res.oarbf.as_ref().map(|o| o.train_rmse()),
        oarbf_test_rmse_m: res.oarbf.as_ref().map(|o| o.test_rmse()),
        oarbf_train_observed_rmse_m: res.oarbf.as_ref().and_then(|o| o.train_observed_rmse()),
        oarbf_test_observed_rmse_m: res.oarbf.as_ref().and_then(|o| o.test_observed_rmse()),
        consistency: res.oarbf.as_ref().map(|o| o.consistency()),
        oarbf_converged: res.oarbf.as_ref().map(|o| o.converged()),
        oarbf_train_missed_1cm: res.oarbf.as_ref().map(|o| o.train_missed(0.01)),
        oarbf_test_missed_1cm: res.oarbf.as_ref().map(|o| o.test_missed(0.01)),
        oarbf_test_missed_8mm: res.oarbf.as_ref().map(|o| o.test_missed(0.008)),
        config: raw,
    }
}

/// Writes all result files of repetition `rep` of `prepared` into `dir`.
pub fn write_run(
    dir: &Path,
    prepared: &Prepared,
    seed: u64,
    rep: u64,
    res: &RunResult,
    wall_s: f64,
) -> std::io::Result<()> {
    let raw = &prepared.config.raw;
    std::fs::create_dir_all(dir)?;
    write_atomic(&dir.join("epochs.csv"), epochs_csv(&res.epochs).as_bytes())?;
    write_atomic(
        &dir.join("train_targets.csv"),
        targets_csv(&prepared.train, &res.train).as_bytes(),
    )?;
    write_atomic(
        &dir.join("test_targets.csv"),
        targets_csv(&prepared.test, &res.test).as_bytes(),
    )?;
    if let Some(o) = &res.oarbf {
        write_atomic(&dir.join("oarbf_queries.csv"), oarbf_csv(prepared, o).as_bytes())?;
    }
    if !res.interest.is_empty() {
        write_atomic(&dir.join("interest.csv"), interest_csv(&res.interest).as_bytes())?;
    }
    let model = ModelFile {
        format: ModelFile::FORMAT.into(),
        version: ModelFile::VERSION,
        body: raw.body.clone(),
        q_home: prepared.config.q_home.clone(),
        llm: res.llm.to_model(),
        oarbf: res.oarbf.as_ref().map(|o| o.net.to_model()),
    };
    let json = serde_json::to_string(&model).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("model.json"), json.as_bytes())?;
    let sum = serde_json::to_string_pretty(&summary(raw, seed, rep, res, wall_s)).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), (sum + "\n").as_bytes())
}

/// `summary.json` of a set of repetitions: means and spreads of the final figures.
#[derive(Debug, Clone, Serialize)]
pub struct RepsSummary<'a> {
    /// goalbabble's version.
    pub goalbabble_version: &'static str,
    /// Config name.
    pub name: &'a str,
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
    /// Mean final validation RMSE (m).
    pub validation_rmse_m: f64,
    /// Its standard deviation across repetitions (m).
    pub validation_rmse_std_m: f64,
    /// Mean test RMSE (m).
    pub test_rmse_m: f64,
    /// Its standard deviation across repetitions (m).
    pub test_rmse_std_m: f64,
    /// Median final validation RMSE (m).
    pub validation_rmse_median_m: f64,
    /// Median test RMSE (m).
    pub test_rmse_median_m: f64,
    /// Mean final validation RMSE as observed (m), for noisy bodies.
    pub validation_observed_rmse_m: Option<f64>,
    /// Mean test RMSE as observed (m), for noisy bodies.
    pub test_observed_rmse_m: Option<f64>,
    /// Mean OARBF neurons, when an OARBF learned (then the RMSEs above are its queries').
    pub neurons: Option<f64>,
    /// The OARBF's consistency over the repetitions: mean, median and lowest share.
    pub consistency: Option<Spread>,
    /// Mean training targets missed by > 1 cm.
    pub train_missed_1cm: f64,
    /// Mean test targets missed by > 1 cm.
    pub test_missed_1cm: f64,
    /// First epoch from which the mean validation RMSE stays within 10 % of its final value.
    pub converge_epoch: usize,
    /// Repetitions whose validation RMSE fell below 1 cm.
    pub reached_1cm: usize,
    /// Median over those repetitions of the executed samples until then.
    pub samples_to_1cm_median: Option<f64>,
    /// The whole config (as in the repetitions' `summary.json`).
    pub config: &'a serde_json::Value,
}

/// Mean, median and lowest of a figure over repetitions.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Lowest value.
    pub min: f64,
}

impl Spread {
    /// The spread of `v`, `None` when it is empty.
    pub fn of(v: &[f64]) -> Option<Self> {
        (!v.is_empty()).then(|| Self {
            mean: mean_std(v).0,
            median: crate::table1::median(v),
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
        })
    }
}

/// Writes the aggregate files of repetitions into `dir`: `epochs.csv` (means and spreads),
/// `reps.csv` and `summary.json`; returns the summary it wrote.
pub fn write_reps<'a>(
    dir: &Path,
    name: &'a str,
    config: &'a serde_json::Value,
    seed: u64,
    reps: &[RepRecord],
) -> std::io::Result<RepsSummary<'a>> {
    std::fs::create_dir_all(dir)?;
    let stats = aggregate::epoch_stats(reps);
    write_atomic(&dir.join("epochs.csv"), aggregate::epochs_csv(&stats).as_bytes())?;
    write_atomic(&dir.join("reps.csv"), aggregate::reps_csv(reps).as_bytes())?;
    let col = |f: &dyn Fn(&RepRecord) -> f64| reps.iter().map(f).collect::<Vec<f64>>();
    let (vals, tests) = (col(&|r| r.val_rmse), col(&|r| r.test_rmse));
    let (val, val_sd) = mean_std(&vals);
    let (test, test_sd) = mean_std(&tests);
    let to_1cm = aggregate::samples_to_each(reps, 0.01);
    let all = |f: &dyn Fn(&RepRecord) -> Option<f64>| reps.iter().map(f).collect::<Option<Vec<f64>>>();
    let sum = RepsSummary {
        goalbabble_version: env!("CARGO_PKG_VERSION"),
        name,
        seed,
        reps: reps.len(),
        wall_s: col(&|r| r.wall_s).iter().sum(),
        samples: mean_std(&col(&|r| r.samples as f64)).0,
        prototypes: mean_std(&col(&|r| r.prototypes as f64)).0,
        validation_rmse_m: val,
        validation_rmse_std_m: val_sd,
        test_rmse_m: test,
        test_rmse_std_m: test_sd,
        validation_rmse_median_m: crate::table1::median(&vals),
        test_rmse_median_m: crate::table1::median(&tests),
        validation_observed_rmse_m: all(&|r| r.val_observed_rmse).map(|v| mean_std(&v).0),
        test_observed_rmse_m: all(&|r| r.test_observed_rmse).map(|v| mean_std(&v).0),
        neurons: all(&|r| r.neurons.map(|n| n as f64)).map(|v| mean_std(&v).0),
        consistency: all(&|r| r.consistency).and_then(|v| Spread::of(&v)),
        train_missed_1cm: mean_std(&col(&|r| r.train_missed as f64)).0,
        test_missed_1cm: mean_std(&col(&|r| r.test_missed as f64)).0,
        converge_epoch: aggregate::converge_epoch(&stats),
        reached_1cm: to_1cm.len(),
        samples_to_1cm_median: (!to_1cm.is_empty()).then(|| crate::table1::median(&to_1cm)),
        config,
    };
    let json = serde_json::to_string_pretty(&sum).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("summary.json"), (json + "\n").as_bytes())?;
    Ok(sum)
}

/// `checkpoint.json`: the whole state of a single run, written after every epoch and on
/// interruption; `goalbabble resume DIR` continues from it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointFile {
    /// Always `"goalbabble-checkpoint"`.
    pub format: String,
    /// Format version.
    pub version: u32,
    /// The goalbabble that wrote it.
    pub goalbabble_version: String,
    /// The whole merged config, as TOML (which, unlike JSON, has `inf` and `nan`).
    pub config: String,
    /// The folder relative paths in the config are resolved against.
    pub base_dir: std::path::PathBuf,
    /// The remote robot (`--robot`), if the run learned on one.
    pub robot: Option<String>,
    /// The simulated body's observation-noise stream, for a simulated body.
    pub body_rng: Option<crate::rng::Rng>,
    /// Whether the run had finished (its results are written).
    pub finished: bool,
    /// The run's state.
    pub session: crate::session::Checkpoint,
}

impl CheckpointFile {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-checkpoint";
    /// The version this build writes and reads.
    pub const VERSION: u32 = 1;

    /// The config of the run.
    pub fn raw_config(&self) -> Result<RawConfig, String> {
        toml::from_str(&self.config).map_err(|e| format!("the checkpoint's config: {e}"))
    }

    /// Parses and checks a checkpoint's text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let head = checked_head(text, Self::FORMAT, Self::VERSION, "checkpoint")?;
        serde_json::from_value(head).map_err(|e| format!("malformed checkpoint: {e}"))
    }

    /// Writes the checkpoint to `dir/checkpoint.json`: to a temporary file first (synced), then
    /// the one it replaces becomes `dir/checkpoint.prev.json` and the new one takes its name. At
    /// every moment one complete checkpoint exists under one of the two names.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let json = serde_json::to_string(self).map_err(std::io::Error::other)?;
        std::fs::create_dir_all(dir)?;
        let tmp = dir.join(format!(".{CHECKPOINT}.tmp{}", std::process::id()));
        {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(json.as_bytes())?;
            f.sync_all()?;
        }
        let path = dir.join(CHECKPOINT);
        if path.exists() {
            std::fs::rename(&path, dir.join(CHECKPOINT_PREV))?;
        }
        std::fs::rename(&tmp, &path)
    }
}

/// The checkpoint's file name in a run's folder.
pub const CHECKPOINT: &str = "checkpoint.json";
/// The checkpoint before it.
pub const CHECKPOINT_PREV: &str = "checkpoint.prev.json";
