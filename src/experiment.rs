//! One learning run from a checked config (DESIGN §8): build the targets, babble for
//! `epochs × samples_per_epoch` executed samples, validate on the training targets after every
//! epoch, test on the held-out targets at the end. No I/O: results come back as data and epoch
//! records go to a callback (the CLI draws its progress bar from them).

use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use thiserror::Error;

use crate::body::{Body, Kinematics, SimBody};
use crate::config::{Config, SelectorKind};
use crate::eval::{Evaluation, FeedbackEval};
use crate::goal::{CompetenceSelector, GoalSelector, InterestSelector, RandomSelector, TargetError, Targets};
use crate::learner::{Llm, Normaliser, Oarbf};
use crate::rng::{stream, Stream};
use crate::session::{Advance, Session};

/// Why a run could not start.
#[derive(Debug, Error)]
pub enum RunError {
    /// A target set could not be built.
    #[error("{field}: {source}")]
    Targets {
        /// `train_targets` or `test_targets`.
        field: &'static str,
        /// What went wrong.
        source: TargetError,
    },
    /// The body or the learner could not be set up.
    #[error("{0}")]
    Setup(String),
}

/// A config with its target sets built: everything a run needs, shared by its repetitions.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The checked config.
    pub config: Config,
    /// Training targets (the validation set).
    pub train: Targets,
    /// Held-out test targets.
    pub test: Targets,
    /// The goals babbling aims at: the training targets, plus `x_home` last when the selector's
    /// scheme makes home a goal.
    pub goals: Targets,
    /// `x_home = f(q_home)`.
    pub x_home: Vec<f64>,
}

impl Prepared {
    /// Builds the target sets from `target_seed` (the same for every run of this config).
    pub fn new(config: Config) -> Result<Self, RunError> {
        let model: &dyn Kinematics = config.body.model.as_ref();
        let n = model.n();
        let mut rng = stream(config.raw.target_seed, 0, Stream::Targets);
        let reach = |only: bool| if only { Some(model) } else { None };
        let targets = |field: &'static str| move |source| RunError::Targets { field, source };
        let train = Targets::generate(&config.train.spec, n, reach(config.train.reachable_only), &mut rng)
            .map_err(targets("train_targets"))?;
        let test = Targets::generate(&config.test.spec, n, reach(config.test.reachable_only), &mut rng)
            .map_err(targets("test_targets"))?;
        let mut x_home = vec![0.0; n];
        model.fk_unchecked(&config.q_home, &mut x_home);
        let mut goal_points: Vec<Vec<f64>> = train.iter().map(<[f64]>::to_vec).collect();
        if config.home_goal {
            goal_points.push(x_home.clone());
        }
        let goals = Targets::new(n, &goal_points).map_err(targets("train_targets"))?;
        Ok(Self {
            config,
            train,
            test,
            goals,
            x_home,
        })
    }
}

/// What one epoch ended with.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpochRecord {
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
    /// Validation RMSE on the training targets, noise-free (m).
    pub val_rmse: f64,
    /// Largest validation error (m).
    pub val_max: f64,
    /// Validation RMSE as observed, for noisy bodies (m).
    pub val_observed_rmse: Option<f64>,
    /// Mean sample weight `w` during the epoch.
    pub mean_weight: f64,
    /// OARBF neurons (0 without an OARBF).
    #[serde(default)]
    pub neurons: usize,
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One record per epoch, epoch 0 first.
    pub epochs: Vec<EpochRecord>,
    /// The learned inverse estimate.
    pub llm: Llm,
    /// Final evaluation on the training targets.
    pub train: Evaluation,
    /// Final evaluation on the test targets.
    pub test: Evaluation,
    /// Executed samples.
    pub samples: u64,
    /// Refused commands.
    pub refused: u64,
    /// Finished goal trials.
    pub trials: u64,
    /// Why the run stopped early, if it did (everything learned until then is kept).
    pub stopped: Option<String>,
    /// The interest of every goal after every epoch (epoch 0 first), for selectors that have one.
    pub interest: Vec<Vec<f64>>,
    /// The OARBF and its feedback evaluations, when it was enabled.
    pub oarbf: Option<OarbfOutcome>,
}

impl RunResult {
    /// The final validation RMSE of the run's model (m): the OARBF's feedback queries of the
    /// training targets from every phase's home when an OARBF learned, else the LLM's.
    pub fn validation_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.train.rmse(), OarbfOutcome::train_rmse)
    }

    /// The test RMSE of the run's model (m), in the same sense.
    pub fn test_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.test.rmse(), OarbfOutcome::test_rmse)
    }

    /// The validation RMSE as observed (m), for noisy bodies, in the same sense.
    pub fn validation_observed_rmse(&self) -> Option<f64> {
        self.oarbf
            .as_ref()
            .map_or(self.train.observed_rmse(), OarbfOutcome::train_observed_rmse)
    }

    /// The test RMSE as observed (m), for noisy bodies, in the same sense.
    pub fn test_observed_rmse(&self) -> Option<f64> {
        self.oarbf
            .as_ref()
            .map_or(self.test.observed_rmse(), OarbfOutcome::test_observed_rmse)
    }
}

/// The OARBF learned alongside the LLM, queried from every phase's home posture.
#[derive(Debug, Clone)]
pub struct OarbfOutcome {
    /// The network.
    pub net: Oarbf,
    /// Queries of the training targets, one evaluation per start posture.
    pub train: Vec<FeedbackEval>,
    /// Queries of the test targets, one evaluation per start posture.
    pub test: Vec<FeedbackEval>,
}

impl OarbfOutcome {
    fn pooled(evals: &[FeedbackEval], f: impl Fn(&FeedbackEval) -> Vec<f64>) -> Vec<f64> {
        evals.iter().flat_map(f).collect()
    }

    /// RMSE over every training query from every start (m).
    pub fn train_rmse(&self) -> f64 {
        crate::eval::rmse(&Self::pooled(&self.train, |e| e.errors.clone()))
    }

    /// RMSE over every test query from every start (m).
    pub fn test_rmse(&self) -> f64 {
        crate::eval::rmse(&Self::pooled(&self.test, |e| e.errors.clone()))
    }

    /// RMSE of `evals`' errors as observed, when every one has them.
    fn observed_rmse(evals: &[FeedbackEval]) -> Option<f64> {
        let all: Option<Vec<Vec<f64>>> = evals.iter().map(|e| e.observed_errors.clone()).collect();
        all.map(|v| crate::eval::rmse(&v.concat()))
    }

    /// The test queries' RMSE as observed through the body's noise (m), for noisy bodies.
    pub fn test_observed_rmse(&self) -> Option<f64> {
        Self::observed_rmse(&self.test)
    }

    /// The training queries' RMSE as observed (m), for noisy bodies.
    pub fn train_observed_rmse(&self) -> Option<f64> {
        Self::observed_rmse(&self.train)
    }

    /// Share of all queries (training and test, every start) that stayed in their start's branch.
    pub fn consistency(&self) -> f64 {
        let all = Self::pooled(&self.train, |e| e.consistent.iter().map(|&c| c as u8 as f64).collect())
            .into_iter()
            .chain(Self::pooled(&self.test, |e| {
                e.consistent.iter().map(|&c| c as u8 as f64).collect()
            }))
            .collect::<Vec<_>>();
        all.iter().sum::<f64>() / all.len().max(1) as f64
    }

    /// Training queries (every start) missed by more than `threshold` metres.
    pub fn train_missed(&self, threshold: f64) -> usize {
        self.train
            .iter()
            .flat_map(|e| &e.errors)
            .filter(|e| **e > threshold)
            .count()
    }

    /// Test queries (every start) missed by more than `threshold` metres.
    pub fn test_missed(&self, threshold: f64) -> usize {
        self.test
            .iter()
            .flat_map(|e| &e.errors)
            .filter(|e| **e > threshold)
            .count()
    }

    /// Share of all queries that converged.
    pub fn converged(&self) -> f64 {
        let all: Vec<bool> = self
            .train
            .iter()
            .chain(&self.test)
            .flat_map(|e| e.converged.clone())
            .collect();
        all.iter().filter(|c| **c).count() as f64 / all.len().max(1) as f64
    }
}

/// The bounds of the OARBF's normalisation: the box around the targets and every phase's home
/// position, widened by `margin`; then the joint limits, or with `joint_margin` the box around
/// every phase's home posture widened by it, within the limits.
pub(crate) fn oarbf_normaliser(
    prepared: &Prepared,
    homes: &[Vec<f64>],
    margin: f64,
    joint_margin: Option<f64>,
) -> Result<Normaliser, RunError> {
    let n = prepared.train.n();
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    for p in prepared
        .train
        .iter()
        .chain(prepared.test.iter())
        .chain(homes.iter().map(Vec::as_slice))
    {
        for i in 0..n {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let limits = prepared.config.body.model.limits();
    let (mut qlo, mut qhi) = (limits.min().to_vec(), limits.max().to_vec());
    if let Some(jm) = joint_margin {
        for j in 0..qlo.len() {
            let (a, b) = prepared
                .config
                .phases
                .iter()
                .map(|p| p.q_home[j])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            qlo[j] = (a - jm).max(limits.min()[j]);
            qhi[j] = (b + jm).min(limits.max()[j]);
        }
    }
    let lo: Vec<f64> = lo.iter().map(|v| v - margin.max(1e-3)).chain(qlo).collect();
    let hi: Vec<f64> = hi.iter().map(|v| v + margin.max(1e-3)).chain(qhi).collect();
    Normaliser::new(lo, hi).map_err(|e| RunError::Setup(e.to_string()))
}

pub(crate) fn selector_for(kind: &SelectorKind, goals: usize) -> Box<dyn GoalSelector> {
    match kind {
        SelectorKind::Random => Box::new(RandomSelector::new(goals)),
        SelectorKind::Interest(p) => Box::new(InterestSelector::new(goals, *p)),
        SelectorKind::Competence(p) => Box::new(CompetenceSelector::new(goals, *p)),
    }
}

/// Runs repetition `rep` of `prepared` with `seed` on its simulated body, calling `on_epoch`
/// after every epoch (and once for epoch 0).
pub fn run(
    prepared: &Prepared,
    seed: u64,
    rep: u64,
    on_epoch: &mut dyn FnMut(&EpochRecord),
) -> Result<RunResult, RunError> {
    let cfg = &prepared.config;
    let model: Arc<dyn Kinematics> = cfg.body.model.clone();
    let mut body = SimBody::new(model.clone(), cfg.body.noise_sigma, stream(seed, rep, Stream::Body))
        .map_err(|e| RunError::Setup(e.to_string()))?;
    run_on(prepared, &mut body, seed, rep, on_epoch)
}

/// Runs on any body with the dimensions of the config's; the config's model (noise-free) is what
/// evaluation uses.
pub fn run_on(
    prepared: &Prepared,
    body: &mut dyn Body,
    seed: u64,
    rep: u64,
    on_epoch: &mut dyn FnMut(&EpochRecord),
) -> Result<RunResult, RunError> {
    let model = prepared.config.body.model.as_ref();
    if body.m() != model.m() || body.n() != model.n() {
        return Err(RunError::Setup(format!(
            "the body has m = {}, n = {} but its model has m = {}, n = {}",
            body.m(),
            body.n(),
            model.m(),
            model.n()
        )));
    }
    let mut session = Session::new(prepared, seed, rep)?;
    while let Advance::Epoch(rec) = session.next_epoch(body, &|| false) {
        on_epoch(&rec);
    }
    Ok(session.finish())
}

/// One finished repetition.
#[derive(Debug, Clone)]
pub struct RepOutcome {
    /// Repetition index.
    pub rep: u64,
    /// Its result.
    pub result: RunResult,
    /// Its wall time (s).
    pub wall_s: f64,
}

/// Runs the repetitions `reps` of `prepared` with `seed` in parallel (rayon), calling
/// `on_epoch(rep, record)` from whichever thread runs a repetition. Results come back in the order
/// of `reps`; each repetition is as `run(prepared, seed, rep, ..)` alone would make it.
pub fn run_reps(
    prepared: &Prepared,
    seed: u64,
    reps: &[u64],
    on_epoch: &(dyn Fn(u64, &EpochRecord) + Sync),
) -> Result<Vec<RepOutcome>, RunError> {
    reps.par_iter()
        .map(|&rep| {
            let start = Instant::now();
            let result = run(prepared, seed, rep, &mut |e| on_epoch(rep, e))?;
            Ok(RepOutcome {
                rep,
                result,
                wall_s: start.elapsed().as_secs_f64(),
            })
        })
        .collect()
}
