//! The run layer, top to bottom (docs/design.md §1): a [`Run`] is a [`GoalBabbler`] made from a
//! prepared config plus what an experiment adds — the evaluation on the training targets after
//! every epoch (noise-free, and as observed for noisy bodies), the records, and the final
//! evaluation on the test targets and of the OARBF's feedback queries from every home. [`drive`]
//! owns the loop: it advances the run epoch by epoch and hands every record to an [`Observer`]
//! (progress, checkpoints, Ctrl-C); [`run`] and [`run_reps`] drive simulated bodies, in parallel
//! for repetitions. No I/O here but what an observer does.

use std::sync::Arc;
use std::time::Instant;

use goalbabble::body::{Body, JointLimits, Kinematics, SimBody};
use goalbabble::eval::{
    evaluate, evaluate_cached, evaluate_feedback, validate_cached, Branch, Evaluation, FeedbackEval,
};
use goalbabble::goal::Targets;
use goalbabble::learner::GatherCache;
use goalbabble::rng::{stream, Rng, Stream};
use goalbabble::{BodyError, BuildError, GoalBabbler, Model};
use rayon::prelude::*;
use thiserror::Error;

use crate::config::BranchRule;
use crate::files::checkpoint::RunState;
use crate::files::epochs::EpochRow;
use crate::files::robot::{RobotRecord, RobotRow};
use crate::files::FileError;
use crate::on_robot;
use crate::prepared::{PrepareError, Prepared};

/// How many times a run validates its OARBF by feedback queries, besides epoch 0 and the ends of
/// its phases (`Run::validates_oarbf`): its queries cost as much as learning, and the validation
/// only watches the learning. On `planar10-agb` a validation every epoch took two thirds of a run's
/// time; with 25, 19 % (docs/design.md §14).
pub const OARBF_VALIDATIONS: usize = 25;

/// Which targets [`Run::evaluate`] evaluates the LLM on.
#[derive(Debug, Clone, Copy)]
enum EvalSet {
    /// The training targets after an epoch: the errors alone.
    Epoch,
    /// The training targets at the end, with the postures and positions reached.
    Train,
    /// The test targets at the end.
    Test,
}

/// Why a run could not start, continue or be recorded.
#[derive(Debug, Error)]
pub enum RunError {
    /// The config's targets or babbler.
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    /// The babbler could not be built or restored.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// The body's dimensions differ from the config's model's.
    #[error("the body has m = {body_m}, n = {body_n} but the config's model has m = {m}, n = {n}")]
    Shape {
        /// The body's joints.
        body_m: usize,
        /// The body's task dimensions.
        body_n: usize,
        /// The model's joints.
        m: usize,
        /// The model's task dimensions.
        n: usize,
    },
    /// A checkpoint made with another config.
    #[error("the checkpoint does not fit this config: {0}")]
    Mismatch(String),
    /// A body that cannot be made.
    #[error(transparent)]
    Body(#[from] BodyError),
    /// Writing or reading a file.
    #[error(transparent)]
    File(#[from] FileError),
}

/// What [`Run::next_epoch`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Advance {
    /// An epoch ended (epoch 0: the evaluation before learning).
    Epoch(EpochRow),
    /// `stop` asked to stop before the next sample; the run can be saved and continued.
    Interrupted,
    /// Every epoch has run, or the run stopped early ([`Run::stopped`] says why).
    Done,
}

/// A run in progress (see the module docs).
pub struct Run<'p> {
    prepared: &'p Prepared,
    seed: u64,
    rep: u64,
    babbler: GoalBabbler,
    epochs: Vec<EpochRow>,
    interest: Vec<Vec<f64>>,
    eval_rng: Rng,
    stopped: Option<String>,
    weight_sum: f64,
    robot: Option<RobotRecord>,
    record: Option<Vec<(Vec<f64>, Vec<f64>)>>,
    /// Seconds this process has spent evaluating (not saved: a resumed run counts afresh).
    eval_s: f64,
    /// The LLM's gathers at the training targets, kept between epochs (not saved: a resumed run
    /// gathers afresh, with the same answers).
    train_cache: GatherCache,
}

/// A body whose every executed command and observed position is kept (`Run::record_samples`).
struct Tap<'a> {
    inner: &'a mut dyn Body,
    last: Option<(Vec<f64>, Vec<f64>)>,
}

impl Body for Tap<'_> {
    fn m(&self) -> usize {
        self.inner.m()
    }
    fn n(&self) -> usize {
        self.inner.n()
    }
    fn limits(&self) -> &JointLimits {
        self.inner.limits()
    }
    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
        self.inner.execute(q, x)?;
        let mut qc = q.to_vec();
        self.inner.limits().clip(&mut qc);
        self.last = Some((qc, x.to_vec()));
        Ok(())
    }
    fn kinematics(&self) -> Option<&dyn Kinematics> {
        self.inner.kinematics()
    }
    fn observation_noise(&self) -> f64 {
        self.inner.observation_noise()
    }
    fn noise_stream(&self) -> Option<&Rng> {
        self.inner.noise_stream()
    }
}

impl<'p> Run<'p> {
    /// A fresh run of repetition `rep` of `prepared` with `seed`, on a body whose commands are
    /// clipped to `limits`.
    pub fn new(prepared: &'p Prepared, seed: u64, rep: u64, limits: &JointLimits) -> Result<Self, RunError> {
        Ok(Self {
            prepared,
            seed,
            rep,
            babbler: prepared.babbler(seed, rep, limits)?,
            epochs: Vec::with_capacity(prepared.config.epochs + 1),
            interest: Vec::new(),
            eval_rng: stream(seed, rep, Stream::Evaluation),
            stopped: None,
            weight_sum: 0.0,
            robot: None,
            record: None,
            eval_s: 0.0,
            train_cache: GatherCache::new(),
        })
    }

    /// Keeps every learning sample `(q, x⁺)` from now on, for [`RunResult::observed`] (a
    /// calibration baseline fits them); evaluation movements are not kept.
    pub fn record_samples(&mut self) {
        self.record.get_or_insert_with(Vec::new);
    }

    /// Continues a run of `prepared` from its saved state, after checking that the state is one of
    /// this config (the babbler's parameters are what the config makes); on error nothing is lost.
    pub fn from_state(prepared: &'p Prepared, state: RunState, limits: &JointLimits) -> Result<Self, RunError> {
        let fresh = prepared.babbler(state.seed, state.rep, limits)?;
        if state.babbler.params() != fresh.params() {
            return Err(RunError::Mismatch(format!(
                "its learner was made with other parameters (dimensions n = {}, m = {} against n = {}, m = {}, or goals, phases, rates)",
                state.babbler.params().n(),
                state.babbler.params().m(),
                fresh.n(),
                fresh.m()
            )));
        }
        let babbler = GoalBabbler::from_state(state.babbler).map_err(|e| RunError::Mismatch(e.to_string()))?;
        let cfg = &prepared.config;
        if state.epochs.len() > cfg.epochs + 1
            || state.epochs.len() != babbler.epochs() + usize::from(!state.epochs.is_empty())
        {
            return Err(RunError::Mismatch(format!(
                "it has {} epoch records after {} epochs, the config has {} epochs",
                state.epochs.len(),
                babbler.epochs(),
                cfg.epochs
            )));
        }
        if !state.weight_sum.is_finite() || state.epochs.iter().any(|e| !e.val_rmse_m.is_finite()) {
            return Err(RunError::Mismatch("it holds non-finite figures".into()));
        }
        Ok(Self {
            prepared,
            seed: state.seed,
            rep: state.rep,
            babbler,
            epochs: state.epochs,
            interest: state.interest,
            eval_rng: state.eval_rng,
            stopped: state.stopped,
            weight_sum: state.weight_sum,
            robot: state.robot,
            record: None,
            eval_s: 0.0,
            train_cache: GatherCache::new(),
        })
    }

    /// The run as data.
    pub fn state(&self) -> RunState {
        RunState {
            seed: self.seed,
            rep: self.rep,
            babbler: self.babbler.state(),
            epochs: self.epochs.clone(),
            interest: self.interest.clone(),
            eval_rng: self.eval_rng.clone(),
            stopped: self.stopped.clone(),
            weight_sum: self.weight_sum,
            robot: self.robot.clone(),
        }
    }

    /// What the run measured on its robot, when it learns on one that is not the model.
    pub fn robot(&self) -> Option<&RobotRecord> {
        self.robot.as_ref()
    }

    /// The prepared config.
    pub fn prepared(&self) -> &'p Prepared {
        self.prepared
    }

    /// The learner.
    pub fn babbler(&self) -> &GoalBabbler {
        &self.babbler
    }

    /// Learning seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The records of the finished epochs.
    pub fn epochs(&self) -> &[EpochRow] {
        &self.epochs
    }

    /// Executed samples so far.
    pub fn samples(&self) -> u64 {
        self.babbler.samples()
    }

    /// Why the run stopped early, if it did.
    pub fn stopped(&self) -> Option<&str> {
        self.stopped.as_deref()
    }

    /// Forgets why the run stopped early, so that it goes on with the next epoch (after the cause,
    /// say an unreachable robot, is fixed). Returns the reason.
    pub fn clear_stop(&mut self) -> Option<String> {
        self.stopped.take()
    }

    /// Whether every epoch has run or the run has stopped.
    pub fn is_done(&self) -> bool {
        self.epochs.len() > self.prepared.config.epochs || self.stopped.is_some()
    }

    /// Runs the epoch in progress to its end on `body` and evaluates it, unless `stop()` says to
    /// stop before some sample. Errors of the body that are not skippable end the run (see
    /// [`Run::stopped`]) with the epoch left open, so that a resumed run learns the rest of it; a
    /// diverging learner ends the run with the partial epoch recorded. What was learned is kept.
    pub fn next_epoch(&mut self, body: &mut dyn Body, stop: &dyn Fn() -> bool) -> Advance {
        if self.is_done() {
            return Advance::Done;
        }
        let epoch = self.epochs.len();
        let mut done = 0;
        if epoch > 0 {
            loop {
                if stop() {
                    return Advance::Interrupted;
                }
                let step = match self.record.as_mut() {
                    None => self.babbler.step(body),
                    Some(kept) => {
                        let mut tap = Tap {
                            inner: &mut *body,
                            last: None,
                        };
                        let step = self.babbler.step(&mut tap);
                        if let (Ok(o), Some(sample)) = (&step, tap.last) {
                            if o.learned {
                                kept.push(sample);
                            }
                        }
                        step
                    }
                };
                match step {
                    Ok(o) => {
                        self.weight_sum += o.weight;
                        if o.epoch_ended {
                            done = self.prepared.config.samples_per_epoch;
                            break;
                        }
                    }
                    Err(e) => {
                        self.stopped = Some(format!("epoch {epoch}: {e}"));
                        let diverged = matches!(e, goalbabble::BabblerError::Diverged { .. });
                        if !diverged && self.babbler.epoch_started() {
                            // The robot is gone (or refuses everything) mid-epoch: the epoch
                            // stays open, and `resume` learns its remaining samples.
                            return Advance::Done;
                        }
                        if self.babbler.epoch_started() {
                            done = self.babbler.samples_in_epoch();
                            // The run has stopped already; a divergence in this replay changes nothing.
                            let _ = self.babbler.end_epoch();
                        } else {
                            // The error came with the epoch's last sample, which ended it.
                            done = self.prepared.config.samples_per_epoch;
                        }
                        break;
                    }
                }
            }
        }
        if epoch == 0 && self.robot.is_none() && !self.prepared.is_model(body) {
            let home = &self.prepared.homes[0];
            match on_robot::start(body, &home.q, &home.x, self.prepared.config.plausible_distance) {
                Ok(r) => self.robot = Some(r),
                Err(e) => self.stopped = Some(format!("measuring the home on the robot: {e}")),
            }
        }
        let evaluating = Instant::now();
        self.validate_on_robot(epoch, body);
        // With an OARBF the run is judged by it: its feedback queries from every home, on the
        // epochs `validates_oarbf` names, and the LLM it learns alongside validated with it; the
        // epochs between repeat the last figures.
        let last = self
            .epochs
            .last()
            .filter(|l| l.oarbf_epoch.is_some() && !self.validates_oarbf(epoch));
        let (val_rmse_m, val_max_m, val_observed_rmse_m, llm_val_rmse_m, oarbf_epoch) = match last {
            Some(l) => (
                l.val_rmse_m,
                l.val_max_m,
                l.val_observed_rmse_m,
                l.llm_val_rmse_m,
                l.oarbf_epoch,
            ),
            None => {
                let ev = self.evaluate(EvalSet::Epoch);
                match self.epoch_feedback() {
                    Some((rmse, max, observed)) => (rmse, max, observed, Some(ev.rmse()), Some(epoch)),
                    None => (ev.rmse(), ev.max(), ev.observed_rmse(), None, None),
                }
            }
        };
        let b = &self.babbler;
        let rec = EpochRow {
            epoch,
            samples: b.samples(),
            refused: b.refused(),
            trials: b.trials(),
            prototypes: b.llm().prototypes(),
            val_rmse_m,
            val_max_m,
            val_observed_rmse_m,
            mean_weight: self.weight_sum / done.max(1) as f64,
            neurons: b.oarbf().map_or(0, |o| o.neurons()),
            val_rmse_std_m: 0.0,
            prototypes_std: 0.0,
            reps: 1,
            llm_val_rmse_m,
            val_rmse_median_m: Some(val_rmse_m),
            val_rmse_q1_m: Some(val_rmse_m),
            val_rmse_q3_m: Some(val_rmse_m),
            oarbf_epoch,
        };
        self.epochs.push(rec.clone());
        self.interest.extend(self.babbler.interest());
        self.weight_sum = 0.0;
        if self.epochs.len() > self.prepared.config.epochs && self.stopped.is_none() {
            self.test_on_robot(body);
        }
        self.eval_s += evaluating.elapsed().as_secs_f64();
        Advance::Epoch(rec)
    }

    /// Whether epoch `epoch` validates the OARBF by its feedback queries: epoch 0, every
    /// `⌈epochs / OARBF_VALIDATIONS⌉`-th epoch, the last epoch of every phase and of the run.
    fn validates_oarbf(&self, epoch: usize) -> bool {
        let cfg = &self.prepared.config;
        let every = cfg.epochs.div_ceil(OARBF_VALIDATIONS).max(1);
        let mut end = 0;
        let phase_end = cfg.phases.iter().any(|p| {
            end += p.epochs;
            end == epoch
        });
        epoch.is_multiple_of(every) || epoch >= cfg.epochs || phase_end
    }

    /// After epoch `epoch`, the validation subset on the robot when the plan says so.
    fn validate_on_robot(&mut self, epoch: usize, body: &mut dyn Body) {
        let plan = &self.prepared.robot_plan;
        let Some(record) = self.robot.as_mut() else { return };
        if self.stopped.is_some() || !plan.validates(epoch, self.prepared.config.epochs) {
            return;
        }
        match on_robot::evaluate(
            record,
            self.babbler.estimate(),
            &plan.targets,
            body,
            self.prepared.config.plausible_distance,
        ) {
            Ok(set) => record.rows.push(RobotRow {
                epoch,
                samples: self.babbler.samples(),
                eval_movements: record.movements,
                targets: set.targets,
                observed_rmse_m: set.observed_rmse_m,
                rmse_m: set.rmse_m,
                true_rmse_m: set.true_rmse_m,
            }),
            Err(e) => self.stopped = Some(format!("epoch {epoch}, validating on the robot: {e}")),
        }
    }

    /// After the last epoch, every test target on the robot.
    fn test_on_robot(&mut self, body: &mut dyn Body) {
        let Some(record) = self.robot.as_mut() else { return };
        if record.test.is_some() {
            return;
        }
        match on_robot::evaluate(
            record,
            self.babbler.estimate(),
            &self.prepared.test,
            body,
            self.prepared.config.plausible_distance,
        ) {
            Ok(set) => record.test = Some(set),
            Err(e) => self.stopped = Some(format!("testing on the robot: {e}")),
        }
    }

    /// The OARBF's feedback queries from every home on the epoch's validation targets
    /// ([`Prepared::epoch_targets`]): their RMSE, largest error and, for noisy bodies, the RMSE as
    /// observed (m). `None` without an OARBF.
    fn epoch_feedback(&mut self) -> Option<(f64, f64, Option<f64>)> {
        let prepared = self.prepared;
        let cfg = &prepared.config;
        let (targets, o) = (prepared.epoch_targets.as_ref()?, cfg.oarbf.as_ref()?);
        let net = self.babbler.oarbf_mut()?;
        let model: &dyn Kinematics = cfg.body.model.as_ref();
        let sigma = cfg.body.noise_sigma;
        let (mut errors, mut observed) = (Vec::new(), Vec::new());
        for (k, home) in prepared.homes.iter().enumerate() {
            let mut ev = evaluate_feedback(
                net,
                model,
                targets,
                (k, &home.q),
                &Branch::Curvature,
                o.params.tolerance(),
                o.params.max_iterations(),
            );
            if sigma > 0.0 {
                ev.observe(model, targets, sigma, &mut self.eval_rng);
                observed.extend(ev.observed_errors.take().unwrap_or_default());
            }
            errors.extend(ev.errors);
        }
        let max = errors.iter().copied().fold(0.0, f64::max);
        let observed = (sigma > 0.0).then(|| goalbabble::eval::rmse(&observed));
        Some((goalbabble::eval::rmse(&errors), max, observed))
    }

    /// The LLM on the training targets (keeping their gathers between epochs in `train_cache`;
    /// after an epoch the errors alone) or the test targets, with the config's noise-free model,
    /// and as observed for noisy bodies.
    fn evaluate(&mut self, set: EvalSet) -> Evaluation {
        let cfg = &self.prepared.config;
        let sigma = cfg.body.noise_sigma;
        let (estimate, model) = (self.babbler.estimate(), cfg.body.model.as_ref());
        let observation = (sigma > 0.0).then_some((sigma, &mut self.eval_rng));
        let (train, cache) = (&self.prepared.train, &mut self.train_cache);
        match set {
            EvalSet::Epoch => validate_cached(estimate, model, train, observation, cache),
            EvalSet::Train => evaluate_cached(estimate, model, train, observation, cache),
            EvalSet::Test => evaluate(estimate, model, &self.prepared.test, observation),
        }
    }

    /// The final evaluations: the training and test targets, and the OARBF's feedback queries
    /// of both from every phase's home.
    pub fn finish(mut self) -> RunResult {
        let evaluating = Instant::now();
        let prepared = self.prepared;
        let cfg = &prepared.config;
        let model: &dyn Kinematics = cfg.body.model.as_ref();
        let train = self.evaluate(EvalSet::Train);
        let test = self.evaluate(EvalSet::Test);
        let mut babbler = self.babbler;
        let mut solutions: Vec<goalbabble::learner::Llm> = babbler.phase_llms().to_vec();
        solutions.push(babbler.llm().clone());
        let oarbf = match (babbler.oarbf_mut(), &cfg.oarbf) {
            (Some(net), Some(o)) => {
                let criterion = |targets: &Targets| match cfg.branch {
                    BranchRule::Curvature => Branch::Curvature,
                    BranchRule::PhaseSolutions => {
                        let per_phase: Vec<Vec<Vec<f64>>> = solutions
                            .iter()
                            .map(|l| evaluate(l, model, targets, None).postures)
                            .collect();
                        Branch::PhaseSolutions(
                            (0..targets.len())
                                .map(|t| per_phase.iter().map(|p| p[t].clone()).collect())
                                .collect(),
                        )
                    }
                };
                let queries = |targets: &Targets| -> Vec<FeedbackEval> {
                    let criterion = criterion(targets);
                    prepared
                        .homes
                        .iter()
                        .enumerate()
                        .map(|(k, home)| {
                            evaluate_feedback(
                                net,
                                model,
                                targets,
                                (k, &home.q),
                                &criterion,
                                o.params.tolerance(),
                                o.params.max_iterations(),
                            )
                        })
                        .collect()
                };
                let (mut train, mut test) = (queries(&prepared.train), queries(&prepared.test));
                let sigma = cfg.body.noise_sigma;
                if sigma > 0.0 {
                    for ev in &mut train {
                        ev.observe(model, &prepared.train, sigma, &mut self.eval_rng);
                    }
                    for ev in &mut test {
                        ev.observe(model, &prepared.test, sigma, &mut self.eval_rng);
                    }
                }
                Some(OarbfOutcome {
                    neurons: net.neurons(),
                    train,
                    test,
                })
            }
            _ => None,
        };
        RunResult {
            oarbf,
            samples: babbler.samples(),
            refused: babbler.refused(),
            trials: babbler.trials(),
            epochs: self.epochs,
            babbler,
            train,
            test,
            stopped: self.stopped,
            interest: self.interest,
            robot: self.robot,
            observed: self.record.unwrap_or_default(),
            eval_s: self.eval_s + evaluating.elapsed().as_secs_f64(),
        }
    }
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One record per epoch, epoch 0 first.
    pub epochs: Vec<EpochRow>,
    /// The learner as it ended (its LLM, OARBF, ...).
    pub babbler: GoalBabbler,
    /// Final evaluation of the LLM on the training targets.
    pub train: Evaluation,
    /// Final evaluation of the LLM on the test targets.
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
    /// The OARBF's feedback evaluations, when it learned.
    pub oarbf: Option<OarbfOutcome>,
    /// What the run measured on its robot, when it learned on one that is not the model.
    pub robot: Option<RobotRecord>,
    /// Every learning sample `(q, x⁺)`, when [`Run::record_samples`] asked for them.
    pub observed: Vec<(Vec<f64>, Vec<f64>)>,
    /// Seconds spent evaluating (each epoch's validations, on the robot too, and the final
    /// evaluation) in the process that finished the run.
    pub eval_s: f64,
}

impl RunResult {
    /// The learned model.
    pub fn model(&self) -> Model {
        self.babbler.to_model()
    }

    /// LLM prototypes at the end.
    pub fn prototypes(&self) -> usize {
        self.babbler.llm().prototypes()
    }

    /// The final validation RMSE of the run's model (m): the OARBF's feedback queries of the
    /// training targets from every phase's home when an OARBF learned, else the LLM's.
    pub fn validation_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.train.rmse(), OarbfOutcome::train_rmse)
    }

    /// The test RMSE of the run's model (m), in the same sense.
    pub fn test_rmse(&self) -> f64 {
        self.oarbf.as_ref().map_or(self.test.rmse(), OarbfOutcome::test_rmse)
    }
}

/// The OARBF's feedback queries from every phase's home posture at the end of a run.
#[derive(Debug, Clone)]
pub struct OarbfOutcome {
    /// Its neurons.
    pub neurons: usize,
    /// Queries of the training targets, one evaluation per start posture.
    pub train: Vec<FeedbackEval>,
    /// Queries of the test targets, one evaluation per start posture.
    pub test: Vec<FeedbackEval>,
}

impl OarbfOutcome {
    fn errors(evals: &[FeedbackEval]) -> Vec<f64> {
        evals.iter().flat_map(|e| e.errors.iter().copied()).collect()
    }

    /// RMSE of `evals`' errors as observed, when every one has them.
    fn observed(evals: &[FeedbackEval]) -> Option<f64> {
        let all: Option<Vec<Vec<f64>>> = evals.iter().map(|e| e.observed_errors.clone()).collect();
        all.map(|v| goalbabble::eval::rmse(&v.concat()))
    }

    /// Queries of the training targets (every start).
    pub fn train_queries(&self) -> usize {
        Self::errors(&self.train).len()
    }

    /// Queries of the test targets (every start).
    pub fn test_queries(&self) -> usize {
        Self::errors(&self.test).len()
    }

    /// RMSE over every training query from every start (m).
    pub fn train_rmse(&self) -> f64 {
        goalbabble::eval::rmse(&Self::errors(&self.train))
    }

    /// RMSE over every test query from every start (m).
    pub fn test_rmse(&self) -> f64 {
        goalbabble::eval::rmse(&Self::errors(&self.test))
    }

    /// The training queries' RMSE as observed (m), for noisy bodies.
    pub fn train_observed_rmse(&self) -> Option<f64> {
        Self::observed(&self.train)
    }

    /// The test queries' RMSE as observed through the body's noise (m), for noisy bodies.
    pub fn test_observed_rmse(&self) -> Option<f64> {
        Self::observed(&self.test)
    }

    /// Share of all queries (training and test, every start) that stayed in their start's branch.
    pub fn consistency(&self) -> f64 {
        let all: Vec<bool> = self
            .train
            .iter()
            .chain(&self.test)
            .flat_map(|e| e.consistent.clone())
            .collect();
        all.iter().filter(|c| **c).count() as f64 / all.len().max(1) as f64
    }

    /// Training queries (every start) missed by more than `threshold` metres.
    pub fn train_missed(&self, threshold: f64) -> usize {
        Self::errors(&self.train).iter().filter(|e| **e > threshold).count()
    }

    /// Test queries (every start) missed by more than `threshold` metres.
    pub fn test_missed(&self, threshold: f64) -> usize {
        Self::errors(&self.test).iter().filter(|e| **e > threshold).count()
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

/// What a driven run reports to its caller: progress, checkpoints, Ctrl-C.
pub trait Observer {
    /// Whether to stop before the next sample (say, after Ctrl-C).
    fn stop(&self) -> bool {
        false
    }
    /// After every epoch (epoch 0 included). An error ends the drive.
    fn epoch(&mut self, _run: &Run<'_>, _body: &dyn Body, _record: &EpochRow) -> Result<(), RunError> {
        Ok(())
    }
    /// When [`Observer::stop`] stopped the run between two samples (save it here).
    fn interrupted(&mut self, _run: &Run<'_>, _body: &dyn Body) -> Result<(), RunError> {
        Ok(())
    }
    /// After the last epoch, or after the run stopped early, before [`Run::finish`].
    fn ended(&mut self, _run: &Run<'_>, _body: &dyn Body) -> Result<(), RunError> {
        Ok(())
    }
}

/// An observer that only counts epochs into a callback.
pub struct OnEpoch<F: FnMut(&EpochRow)>(pub F);

impl<F: FnMut(&EpochRow)> Observer for OnEpoch<F> {
    fn epoch(&mut self, _run: &Run<'_>, _body: &dyn Body, record: &EpochRow) -> Result<(), RunError> {
        (self.0)(record);
        Ok(())
    }
}

/// How a drive ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// Every epoch ran, or the run stopped early ([`Run::stopped`]).
    Done,
    /// The observer asked to stop; the run can be saved and continued.
    Interrupted,
}

/// Drives `run` on `body` to its end (or until `observer` stops it), reporting every epoch.
pub fn drive(run: &mut Run<'_>, body: &mut dyn Body, observer: &mut dyn Observer) -> Result<Ended, RunError> {
    let model = run.prepared.config.body.model.as_ref();
    if body.m() != model.m() || body.n() != model.n() {
        return Err(RunError::Shape {
            body_m: body.m(),
            body_n: body.n(),
            m: model.m(),
            n: model.n(),
        });
    }
    loop {
        match run.next_epoch(body, &|| observer.stop()) {
            Advance::Epoch(rec) => observer.epoch(run, body, &rec)?,
            Advance::Interrupted => {
                observer.interrupted(run, body)?;
                return Ok(Ended::Interrupted);
            }
            Advance::Done => break,
        }
    }
    observer.ended(run, body)?;
    Ok(Ended::Done)
}

/// The config's simulated body for repetition `rep` with `seed`: the `[robot]` when the config
/// has one (evaluated on it), else the model itself; with its observation noise and faults.
pub fn sim_body(prepared: &Prepared, seed: u64, rep: u64) -> Result<SimBody, RunError> {
    let cfg = &prepared.config;
    let spec = cfg.robot.as_ref().unwrap_or(&cfg.body);
    let model: Arc<dyn Kinematics> = spec.model.clone();
    let body = SimBody::new(model, spec.noise_sigma, stream(seed, rep, Stream::Body))?;
    Ok(match spec.faults {
        Some(f) => body.with_faults(f)?,
        None => body,
    })
}

/// Runs repetition `rep` of `prepared` with `seed` on its simulated body, calling `on_epoch`
/// after every epoch (and once for epoch 0).
pub fn run(
    prepared: &Prepared,
    seed: u64,
    rep: u64,
    on_epoch: &mut dyn FnMut(&EpochRow),
) -> Result<RunResult, RunError> {
    let mut body = sim_body(prepared, seed, rep)?;
    let mut run = Run::new(prepared, seed, rep, body.limits())?;
    drive(&mut run, &mut body, &mut OnEpoch(on_epoch))?;
    Ok(run.finish())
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
    on_epoch: &(dyn Fn(u64, &EpochRow) + Sync),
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
