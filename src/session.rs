//! The state of one run between two samples, advanced epoch by epoch: the learners, the babbling
//! robot, the goal selector, the random streams, the replay buffer and the records so far. A
//! [`Session`] can be saved as a [`Checkpoint`] at any sample boundary and continued from it; a
//! continued run is identical to an uninterrupted one (same draws, same model). No I/O here: the
//! caller writes checkpoints where it likes.

use serde::{Deserialize, Serialize};

use crate::body::{Body, Kinematics};
use crate::config::RawBody;
use crate::eval::{evaluate, evaluate_feedback, Branch, FeedbackEval};
use crate::experiment::{oarbf_normaliser, selector_for, EpochRecord, OarbfOutcome, Prepared, RunError, RunResult};
use crate::explore::Babbler;
use crate::goal::{GoalSelector, Targets};
use crate::learner::{Llm, LlmModel, Oarbf, OarbfModel};
use crate::replay::Replay;
use crate::rng::{stream, Rng, Stream};

/// What [`Session::next_epoch`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Advance {
    /// An epoch ended (epoch 0: the evaluation before learning).
    Epoch(EpochRecord),
    /// `stop` asked to stop before the next sample; the session can be saved and continued.
    Interrupted,
    /// Every epoch has run, or the run stopped early ([`Session::stopped`] says why).
    Done,
}

/// A run in progress (see the module docs).
pub struct Session<'p> {
    prepared: &'p Prepared,
    seed: u64,
    rep: u64,
    homes: Vec<Vec<f64>>,
    phase_starts: Vec<usize>,
    llm: Llm,
    oarbf: Option<Oarbf>,
    phase_llms: Vec<Llm>,
    noise_rng: Rng,
    goal_rng: Rng,
    eval_rng: Rng,
    babbler: Babbler,
    selector: Box<dyn GoalSelector>,
    replay: Replay,
    epochs: Vec<EpochRecord>,
    interest: Vec<Vec<f64>>,
    stopped: Option<String>,
    /// The epoch in progress (the next to end).
    epoch: usize,
    /// Whether the epoch in progress has begun (its phase change is done).
    started: bool,
    /// Samples executed in the epoch in progress, and the sum of their weights.
    done: usize,
    wsum: f64,
}

/// Everything a [`Session`] holds, as data: written after every epoch and on interruption, read
/// to continue. The config and the target sets are not in it; they are rebuilt from the config.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Learning seed.
    pub seed: u64,
    /// Repetition.
    pub rep: u64,
    /// The epoch in progress.
    pub epoch: usize,
    /// Whether it has begun.
    pub started: bool,
    /// Samples executed in it.
    pub done: usize,
    /// Sum of their weights.
    pub wsum: f64,
    /// The LLM.
    pub llm: LlmModel,
    /// The OARBF.
    pub oarbf: Option<OarbfModel>,
    /// The LLMs of finished phases.
    pub phase_llms: Vec<LlmModel>,
    /// Exploratory-noise stream.
    pub noise_rng: Rng,
    /// Goal-selection stream.
    pub goal_rng: Rng,
    /// Evaluation-noise stream.
    pub eval_rng: Rng,
    /// The babbling robot (noise `A_t`, `b_t`, movement, counters).
    pub babbler: Babbler,
    /// The goal selector's statistics.
    pub selector: serde_json::Value,
    /// The replay buffer of the epoch in progress.
    pub replay: Replay,
    /// Records of the finished epochs.
    pub epochs: Vec<EpochRecord>,
    /// Interest per finished epoch.
    pub interest: Vec<Vec<f64>>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

impl<'p> Session<'p> {
    /// A fresh run of repetition `rep` of `prepared` with `seed`.
    pub fn new(prepared: &'p Prepared, seed: u64, rep: u64) -> Result<Self, RunError> {
        let cfg = &prepared.config;
        let model = cfg.body.model.as_ref();
        let setup = |e: &dyn std::fmt::Display| RunError::Setup(e.to_string());
        let llm = Llm::new(cfg.llm, &prepared.x_home, &cfg.q_home).map_err(|e| setup(&e))?;
        let homes: Vec<Vec<f64>> = cfg
            .phases
            .iter()
            .map(|p| {
                let mut x = vec![0.0; model.n()];
                model.fk_unchecked(&p.q_home, &mut x);
                x
            })
            .collect();
        let phase_starts: Vec<usize> = cfg
            .phases
            .iter()
            .scan(0, |e, p| {
                let start = *e;
                *e += p.epochs;
                Some(start)
            })
            .collect();
        let oarbf = match &cfg.oarbf {
            Some(o) => Some(
                Oarbf::new(
                    o.params,
                    oarbf_normaliser(prepared, &homes, o.margin, o.joint_margin)?,
                    &prepared.x_home,
                    &cfg.q_home,
                )
                .map_err(|e| setup(&e))?,
            ),
            None => None,
        };
        let mut noise_rng = stream(seed, rep, Stream::Noise);
        let babbler = Babbler::new(cfg.babble, &prepared.x_home, &cfg.q_home, &mut noise_rng);
        Ok(Self {
            prepared,
            seed,
            rep,
            homes,
            phase_starts,
            llm,
            oarbf,
            phase_llms: Vec::with_capacity(cfg.phases.len()),
            noise_rng,
            goal_rng: stream(seed, rep, Stream::Goals),
            eval_rng: stream(seed, rep, Stream::Evaluation),
            babbler,
            selector: selector_for(&cfg.selector, prepared.goals.len()),
            replay: Replay::new(model.n(), model.m()),
            epochs: Vec::with_capacity(cfg.epochs + 1),
            interest: Vec::new(),
            stopped: None,
            epoch: 0,
            started: false,
            done: 0,
            wsum: 0.0,
        })
    }

    /// Continues a run of `prepared` from a checkpoint. Checks that the checkpoint fits this config
    /// (dimensions, goals, OARBF on or off); on error nothing is lost (the checkpoint is the
    /// caller's).
    pub fn resume(prepared: &'p Prepared, cp: &Checkpoint) -> Result<Self, RunError> {
        let bad = |what: String| RunError::Setup(format!("the checkpoint does not fit this config: {what}"));
        let mut s = Self::new(prepared, cp.seed, cp.rep)?;
        let cfg = &prepared.config;
        let (n, m) = (prepared.x_home.len(), cfg.q_home.len());
        let llm = Llm::from_model(&cp.llm).map_err(|e| bad(e.to_string()))?;
        if llm.n() != n || llm.m() != m {
            return Err(bad(format!(
                "its LLM maps {} to {} dimensions, the body has n = {n}, m = {m}",
                llm.n(),
                llm.m()
            )));
        }
        let phase_llms = cp
            .phase_llms
            .iter()
            .map(|l| Llm::from_model(l).map_err(|e| bad(e.to_string())))
            .collect::<Result<Vec<_>, _>>()?;
        let oarbf = match (&cp.oarbf, cfg.oarbf.is_some()) {
            (Some(o), true) => Some(Oarbf::from_model(o).map_err(|e| bad(e.to_string()))?),
            (None, false) => None,
            (Some(_), false) => return Err(bad("it has an OARBF, the config does not".into())),
            (None, true) => return Err(bad("the config has an OARBF, the checkpoint does not".into())),
        };
        if cp.epoch > cfg.epochs + 1 || cp.epochs.len() > cfg.epochs + 1 {
            return Err(bad(format!(
                "it is at epoch {}, the config has {} epochs",
                cp.epoch, cfg.epochs
            )));
        }
        if cp.replay.len() > cfg.samples_per_epoch {
            return Err(bad("its replay buffer holds more than an epoch".into()));
        }
        s.babbler.restore(&cp.babbler, prepared.goals.len()).map_err(bad)?;
        s.selector.restore(cp.selector.clone()).map_err(bad)?;
        s.llm = llm;
        s.oarbf = oarbf;
        s.phase_llms = phase_llms;
        s.noise_rng = cp.noise_rng.clone();
        s.goal_rng = cp.goal_rng.clone();
        s.eval_rng = cp.eval_rng.clone();
        s.replay = cp.replay.clone();
        s.epochs = cp.epochs.clone();
        s.interest = cp.interest.clone();
        s.stopped = cp.stopped.clone();
        s.epoch = cp.epoch;
        s.started = cp.started;
        s.done = cp.done;
        s.wsum = cp.wsum;
        Ok(s)
    }

    /// The session as data.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            seed: self.seed,
            rep: self.rep,
            epoch: self.epoch,
            started: self.started,
            done: self.done,
            wsum: self.wsum,
            llm: self.llm.to_model(),
            oarbf: self.oarbf.as_ref().map(Oarbf::to_model),
            phase_llms: self.phase_llms.iter().map(Llm::to_model).collect(),
            noise_rng: self.noise_rng.clone(),
            goal_rng: self.goal_rng.clone(),
            eval_rng: self.eval_rng.clone(),
            babbler: self.babbler.clone(),
            selector: self.selector.save(),
            replay: self.replay.clone(),
            epochs: self.epochs.clone(),
            interest: self.interest.clone(),
            stopped: self.stopped.clone(),
        }
    }

    /// The records of the finished epochs.
    pub fn epochs(&self) -> &[EpochRecord] {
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
        self.epoch > self.prepared.config.epochs || self.stopped.is_some()
    }

    /// Runs the epoch in progress to its end on `body` and evaluates it, unless `stop()` says to
    /// stop before some sample. The body's errors that are not skippable end the run (see
    /// [`Session::stopped`]); what was learned is kept.
    pub fn next_epoch(&mut self, body: &mut dyn Body, stop: &dyn Fn() -> bool) -> Advance {
        if self.is_done() {
            return Advance::Done;
        }
        let cfg = &self.prepared.config;
        let epoch = self.epoch;
        if !self.started {
            self.started = true;
            if let Some(k) = (1..cfg.phases.len()).find(|&k| epoch > 0 && self.phase_starts[k] == epoch - 1) {
                // A new phase: a new home posture, and (by default) a fresh LLM there, whose first
                // prototype the OARBF shares as a neuron.
                let ph = &cfg.phases[k];
                if self.oarbf.is_some() {
                    self.phase_llms.push(self.llm.clone());
                }
                self.babbler.set_home(&self.homes[k], &ph.q_home);
                if ph.restart_llm {
                    match Llm::new(cfg.llm, &self.homes[k], &ph.q_home) {
                        Ok(l) => self.llm = l,
                        Err(e) => {
                            self.stopped = Some(format!("epoch {epoch}: {e}"));
                            return Advance::Done;
                        }
                    }
                    if let Some(net) = self.oarbf.as_mut() {
                        net.add_neuron(&self.homes[k], &ph.q_home);
                    }
                }
            }
        }
        if epoch > 0 {
            while self.done < cfg.samples_per_epoch {
                if stop() {
                    return Advance::Interrupted;
                }
                match self.babbler.step(
                    body,
                    &mut self.llm,
                    self.selector.as_mut(),
                    &self.prepared.goals,
                    &mut self.goal_rng,
                    &mut self.noise_rng,
                ) {
                    Ok(info) => {
                        self.wsum += info.weight;
                        self.done += 1;
                        let (q, x) = self.babbler.current();
                        if cfg.replay_passes > 0 {
                            self.replay.push(x, q, info.weight);
                        }
                        if let Some(net) = self.oarbf.as_mut() {
                            // Parameter sharing: a neuron exactly when the LLM adds a prototype.
                            if info.grew {
                                net.add_neuron(x, q);
                            }
                            net.learn(x, q, info.weight);
                        }
                    }
                    Err(e) => {
                        self.stopped = Some(format!("epoch {epoch}: {e}"));
                        break;
                    }
                }
            }
        }
        if cfg.replay_passes > 0 {
            self.replay
                .replay(&mut self.llm, self.oarbf.as_mut(), cfg.replay_passes);
        }
        let ev = self.evaluate(&self.prepared.train);
        let rec = EpochRecord {
            epoch,
            samples: self.babbler.samples(),
            refused: self.babbler.refused(),
            trials: self.babbler.trials(),
            prototypes: self.llm.prototypes(),
            val_rmse: ev.rmse(),
            val_max: ev.max(),
            val_observed_rmse: ev.observed_rmse(),
            mean_weight: self.wsum / self.done.max(1) as f64,
            neurons: self.oarbf.as_ref().map_or(0, Oarbf::neurons),
        };
        self.epochs.push(rec.clone());
        self.interest.extend(self.selector.interest());
        self.epoch += 1;
        self.started = false;
        self.done = 0;
        self.wsum = 0.0;
        // An epoch that failed is recorded as far as it got; `stopped` ends the run.
        Advance::Epoch(rec)
    }

    fn evaluate(&mut self, targets: &Targets) -> crate::eval::Evaluation {
        let cfg = &self.prepared.config;
        let sigma = cfg.body.noise_sigma;
        let model: &dyn Kinematics = cfg.body.model.as_ref();
        evaluate(
            &self.llm,
            model,
            targets,
            (sigma > 0.0).then_some((sigma, &mut self.eval_rng)),
        )
    }

    /// The final evaluations (test targets, the OARBF's feedback queries from every home).
    pub fn finish(mut self) -> RunResult {
        let prepared = self.prepared;
        let cfg = &prepared.config;
        let model: &dyn Kinematics = cfg.body.model.as_ref();
        let train = self.evaluate(&prepared.train);
        let test = self.evaluate(&prepared.test);
        let oarbf = match (self.oarbf.take(), &cfg.oarbf) {
            (Some(mut net), Some(o)) => {
                self.phase_llms.push(self.llm.clone());
                let phase_llms = &self.phase_llms;
                let criterion = |targets: &Targets| match cfg.raw.body {
                    RawBody::Planar { .. } => Branch::Curvature,
                    _ => {
                        let per_phase: Vec<Vec<Vec<f64>>> = phase_llms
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
                let mut queries = |targets: &Targets| -> Vec<FeedbackEval> {
                    let criterion = criterion(targets);
                    cfg.phases
                        .iter()
                        .enumerate()
                        .map(|(k, ph)| {
                            evaluate_feedback(
                                &mut net,
                                model,
                                targets,
                                (k, &ph.q_home),
                                &criterion,
                                o.tolerance,
                                o.max_iterations,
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
                Some(OarbfOutcome { net, train, test })
            }
            _ => None,
        };
        RunResult {
            oarbf,
            samples: self.babbler.samples(),
            refused: self.babbler.refused(),
            trials: self.babbler.trials(),
            epochs: self.epochs,
            llm: self.llm,
            train,
            test,
            stopped: self.stopped,
            interest: self.interest,
        }
    }
}
