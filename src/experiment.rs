//! One learning run from a checked config (DESIGN §8): build the targets, babble for
//! `epochs × samples_per_epoch` executed samples, validate on the training targets after every
//! epoch, test on the held-out targets at the end. No I/O: results come back as data and epoch
//! records go to a callback (the CLI draws its progress bar from them).

use std::sync::Arc;

use thiserror::Error;

use crate::body::{Body, Kinematics, SimBody};
use crate::config::{Config, SelectorKind};
use crate::eval::{evaluate, Evaluation};
use crate::explore::Babbler;
use crate::goal::{GoalSelector, RandomSelector, TargetError, Targets};
use crate::learner::Llm;
use crate::rng::{stream, Stream};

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
    /// Training targets (the goals; validation set).
    pub train: Targets,
    /// Held-out test targets.
    pub test: Targets,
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
        let train = Targets::generate(&config.train.spec, n, reach(config.train.reachable_only), &mut rng).map_err(
            |source| RunError::Targets {
                field: "train_targets",
                source,
            },
        )?;
        let test =
            Targets::generate(&config.test.spec, n, reach(config.test.reachable_only), &mut rng).map_err(|source| {
                RunError::Targets {
                    field: "test_targets",
                    source,
                }
            })?;
        let mut x_home = vec![0.0; n];
        model.fk_unchecked(&config.q_home, &mut x_home);
        Ok(Self {
            config,
            train,
            test,
            x_home,
        })
    }
}

/// What one epoch ended with.
#[derive(Debug, Clone, PartialEq)]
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
}

fn selector_for(kind: &SelectorKind, goals: usize) -> Box<dyn GoalSelector> {
    match kind {
        SelectorKind::Random => Box::new(RandomSelector::new(goals)),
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
    run_on(prepared, &mut body, model.as_ref(), seed, rep, on_epoch)
}

/// Runs on any body; `model` is the noise-free kinematics used for evaluation.
pub fn run_on(
    prepared: &Prepared,
    body: &mut dyn Body,
    model: &dyn Kinematics,
    seed: u64,
    rep: u64,
    on_epoch: &mut dyn FnMut(&EpochRecord),
) -> Result<RunResult, RunError> {
    let cfg = &prepared.config;
    if body.m() != model.m() || body.n() != model.n() {
        return Err(RunError::Setup(format!(
            "the body has m = {}, n = {} but its model has m = {}, n = {}",
            body.m(),
            body.n(),
            model.m(),
            model.n()
        )));
    }
    let mut llm = Llm::new(cfg.llm, &prepared.x_home, &cfg.q_home).map_err(|e| RunError::Setup(e.to_string()))?;
    let mut noise_rng = stream(seed, rep, Stream::Noise);
    let mut goal_rng = stream(seed, rep, Stream::Goals);
    let mut eval_rng = stream(seed, rep, Stream::Evaluation);
    let mut babbler = Babbler::new(cfg.babble, &prepared.x_home, &cfg.q_home, &mut noise_rng);
    let mut selector = selector_for(&cfg.selector, prepared.train.len());
    let sigma = body.observation_noise();
    let mut epochs = Vec::with_capacity(cfg.epochs + 1);
    let mut validate =
        |llm: &Llm, epoch: usize, babbler: &Babbler, mean_weight: f64, eval_rng: &mut crate::rng::Rng| {
            let ev = evaluate(llm, model, &prepared.train, (sigma > 0.0).then_some((sigma, eval_rng)));
            let rec = EpochRecord {
                epoch,
                samples: babbler.samples(),
                refused: babbler.refused(),
                trials: babbler.trials(),
                prototypes: llm.prototypes(),
                val_rmse: ev.rmse(),
                val_max: ev.max(),
                val_observed_rmse: ev.observed_rmse(),
                mean_weight,
            };
            on_epoch(&rec);
            rec
        };
    epochs.push(validate(&llm, 0, &babbler, 0.0, &mut eval_rng));
    let mut stopped = None;
    'epochs: for epoch in 1..=cfg.epochs {
        let mut wsum = 0.0;
        let mut done = 0usize;
        for _ in 0..cfg.samples_per_epoch {
            match babbler.step(
                body,
                &mut llm,
                selector.as_mut(),
                &prepared.train,
                &mut goal_rng,
                &mut noise_rng,
            ) {
                Ok(info) => {
                    wsum += info.weight;
                    done += 1;
                }
                Err(e) => {
                    stopped = Some(format!("epoch {epoch}: {e}"));
                    epochs.push(validate(
                        &llm,
                        epoch,
                        &babbler,
                        wsum / done.max(1) as f64,
                        &mut eval_rng,
                    ));
                    break 'epochs;
                }
            }
        }
        epochs.push(validate(
            &llm,
            epoch,
            &babbler,
            wsum / done.max(1) as f64,
            &mut eval_rng,
        ));
    }
    let train = evaluate(
        &llm,
        model,
        &prepared.train,
        (sigma > 0.0).then_some((sigma, &mut eval_rng)),
    );
    let test = evaluate(
        &llm,
        model,
        &prepared.test,
        (sigma > 0.0).then_some((sigma, &mut eval_rng)),
    );
    Ok(RunResult {
        epochs,
        llm,
        train,
        test,
        samples: babbler.samples(),
        refused: babbler.refused(),
        trials: babbler.trials(),
        stopped,
    })
}
