//! [`GoalBabbler`]: the whole per-sample algorithm of hierarchical interest-driven goal babbling
//! (docs/design.md §1), in one place. Per sample: a goal selector picks the next goal after each
//! trial, a straight path leads to it, the LLM `g` proposes `q̂ = g(x*_t)`, structured noise
//! perturbs it, `q⁺ = clip(q̂ + E_t(x*_t))` is executed, the observed `x⁺` is weighted by
//! `w = w_dir · w_eff` (eq. 6) and learned by the LLM (eq. 7) and by the OARBF with its shared
//! growth (eq. 8), and kept for replay. At each epoch's end the epoch's samples are replayed (OEMR);
//! at a phase's first epoch the robot moves to the phase's home (associative goal babbling).
//!
//! The core is pull-style, for any robot loop: [`GoalBabbler::next_command`] gives the joint
//! command to execute, [`GoalBabbler::observe`] takes where the hand went (or that the command was
//! refused). [`GoalBabbler::step`] does both on a [`Body`]. Training needs no forward model; the
//! evaluation in [`crate::eval`] takes one. No I/O here; the state is data
//! ([`GoalBabbler::state`], [`GoalBabbler::from_state`]).

mod answer;
mod build;
mod epoch;
mod error;
mod guard;
mod state;

pub use answer::Model;
pub use error::BabblerError;

use serde::{Deserialize, Serialize};

pub use build::{
    BuildError, EstimateParams, GoalBabblerBuilder, GoalBabblerParams, Home, OarbfSetup, Phase, MAX_REPLAY_PASSES,
    MAX_SAMPLES_PER_EPOCH,
};
pub use guard::{GuardParams, MIN_DAMPING};
pub use state::GoalBabblerState;

use guard::{Guard, HomeNoise, Verdict};

use crate::body::{Body, BodyError};
use crate::explore::path::interpolate;
use crate::explore::{weight, ExploratoryNoise};
use crate::goal::{GoalSelector, Selector};
use crate::learner::{
    Feedback, InverseEstimate, Llm, LlmModel, LlmScratch, Memory, MemoryModel, MemoryScratch, Oarbf, OarbfModel,
};
use crate::replay::Replay;
use crate::rng::{stream, Rng, Stream};

/// Which movement a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StepKind {
    /// A step on the path to goal `goal` (an index into the goals).
    Goal {
        /// Index of the goal.
        goal: usize,
    },
    /// A step of a return to the home posture (a straight line in joint space, no noise).
    Home,
}

/// What became of the command [`GoalBabbler::next_command`] gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome<'a> {
    /// The robot executed it; its hand is observed at this position (`n` finite values, m).
    Observed(&'a [f64]),
    /// The robot declined it (a collision guard, a planner failure; the reason is kept for the
    /// error after too many in a row). Not learned, not a sample; the movement goes on.
    Refused(&'a str),
    /// The command failed (an error reply, a timeout); treated like a refusal.
    Failed(&'a str),
}

/// A goal trial that ended with a sample: the goal and its error `E(g_i) = ‖x⁺ − g_i‖`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// Index of the goal.
    pub goal: usize,
    /// The error at the trial's last step (from the last observed position if it was refused).
    pub error: f64,
}

/// What one observed (or refused) command did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Goal path or home return.
    pub step: StepKind,
    /// Whether the sample was learned (false for a refused or failed command, and for the move to
    /// a fresh LLM's home at a phase change, which no learner learns: docs/design.md §14).
    pub learned: bool,
    /// The sample weight `w = w_dir · w_eff` (eq. 6; home returns: `w_eff`); 0 when not learned.
    pub weight: f64,
    /// Whether the LLM added a prototype (and the OARBF a neuron).
    pub grew: bool,
    /// The goal trial this command ended, if it did.
    pub trial: Option<Trial>,
    /// Whether this sample ended an epoch (its replay is done).
    pub epoch_ended: bool,
}

/// Where the robot is and what it is doing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Movement {
    /// Between movements; `after_goal`: the last one was a goal trial (a home return may follow).
    Idle { after_goal: bool },
    /// Step `i` of `steps` on the path from `start_x` to the goal; a probe trial has no noise.
    ToGoal {
        goal: usize,
        steps: usize,
        i: usize,
        #[serde(default)]
        probe: bool,
    },
    /// Step `i` of `steps` on the joint-space line from `start_q` to the home posture;
    /// `transfer`: the move to a fresh LLM's home at a phase change, which no learner learns.
    Home {
        steps: usize,
        i: usize,
        #[serde(default)]
        transfer: bool,
    },
}

/// The robot's motion: the movement in progress, its start, and the last executed sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Motion {
    movement: Movement,
    start_x: Vec<f64>,
    start_q: Vec<f64>,
    /// `x*_{t−1}`, `x⁺_{t−1}`, `q⁺_{t−1}`: the last executed sample.
    prev_target: Vec<f64>,
    prev_x: Vec<f64>,
    prev_q: Vec<f64>,
    /// `x*_t` and the command `q⁺_t` of the step in progress.
    target: Vec<f64>,
    q: Vec<f64>,
}

/// Counters and where the run is in its epochs and phases.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Progress {
    samples: u64,
    refused: u64,
    trials: u64,
    /// Finished epochs.
    epochs: usize,
    /// Samples of the epoch in progress.
    in_epoch: usize,
    /// Whether the epoch in progress has begun (its phase change is done).
    started: bool,
    /// The phase in progress.
    phase: usize,
    consecutive_refusals: usize,
    /// The collapse guard.
    #[serde(default)]
    guard: Guard,
}

/// A command handed out and not yet observed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Pending {
    kind: StepKind,
    /// Whether it is the last step of its movement.
    last: bool,
    /// Whether the step was executed without exploratory noise (its error is the estimate's own).
    #[serde(default)]
    clean: bool,
    /// Whether it is a step of the move to a fresh LLM's home ([`Movement::Home`]'s `transfer`).
    #[serde(default)]
    transfer: bool,
}

/// The learners as they were at the end of the last healthy epoch (the collapse guard's).
#[derive(Debug, Clone)]
struct Healthy {
    llm: Llm,
    oarbf: Option<Oarbf>,
}

/// The noise factor of a trial towards a goal of competence `eps` (m; negative: unknown):
/// `clamp(ε / (reference_error · S), NOISE_FLOOR, 1)`, 1 when off or unknown (docs/design.md §12).
fn noise_factor(e: &crate::explore::ExploreParams, scale: f64, eps: f64) -> f64 {
    if e.reference_error > 0.0 && eps >= 0.0 {
        (eps / (e.reference_error * scale)).clamp(crate::explore::ExploreParams::NOISE_FLOOR, 1.0)
    } else {
        1.0
    }
}

/// The goal-babbling learner (see the module docs). Build one with [`GoalBabbler::builder`].
#[derive(Debug, Clone)]
pub struct GoalBabbler {
    params: GoalBabblerParams,
    llm: Llm,
    oarbf: Option<Oarbf>,
    /// The sample memory, when it replaces the LLM (docs/design.md §15).
    memory: Option<Memory>,
    memory_scratch: MemoryScratch,
    /// The LLMs of finished phases (kept when an OARBF learns: they define its consistency).
    phase_llms: Vec<Llm>,
    selector: Selector,
    noise: ExploratoryNoise,
    replay: Replay,
    noise_rng: Rng,
    goal_rng: Rng,
    motion: Motion,
    progress: Progress,
    pending: Option<Pending>,
    scratch: LlmScratch,
    /// The observed position of the command in progress.
    x_obs: Vec<f64>,
    /// Each goal's competence `ε_i`: the error of its last noise-free trial (m; −1: none yet).
    competence: Vec<f64>,
    /// Each goal's best noise-free error (m; −1: none yet), for the guard's fold detection.
    best: Vec<f64>,
    /// The last healthy epoch's learners (kept when the guard recovers).
    healthy: Option<Box<Healthy>>,
    /// The observation noise seen at the home posture (the guard's floor).
    home_noise: HomeNoise,
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    crate::distance(a, b)
}

impl GoalBabbler {
    /// A babbler with checked `params`, resting at its home, streams from `(seed, repetition)`.
    fn start(params: GoalBabblerParams, llm: Option<Llm>, seed: u64, repetition: u64) -> Result<Self, BuildError> {
        let (n, m) = (params.n(), params.m());
        let home = params.phases[0].home.clone();
        let llm = match llm {
            Some(l) => l,
            None => Llm::new(params.estimate.held_llm(), &home.x, &home.q)?,
        };
        let oarbf = match params.estimate.oarbf() {
            Some(o) => Some(Oarbf::new(o.params, o.normaliser.clone(), &home.x, &home.q)?),
            None => None,
        };
        let memory = match params.estimate.memory() {
            Some(p) => Some(Memory::new(*p, &home.x, &home.q)?),
            None => None,
        };
        // With recovery on, the start is the first healthy estimate: a learning rate too large
        // from the first sample on is damped from there.
        let healthy = params.guard.recover.then(|| {
            Box::new(Healthy {
                llm: llm.clone(),
                oarbf: oarbf.clone(),
            })
        });
        let mut noise_rng = stream(seed, repetition, Stream::Noise);
        let e = &params.explore;
        let noise = ExploratoryNoise::new(m, n, e.sigma, e.sigma_delta, &mut noise_rng);
        Ok(Self {
            selector: Selector::new(&params.selector, params.goals.len()),
            llm,
            oarbf,
            memory,
            memory_scratch: MemoryScratch::default(),
            phase_llms: Vec::with_capacity(params.phases.len()),
            noise,
            replay: Replay::new(n, m),
            noise_rng,
            goal_rng: stream(seed, repetition, Stream::Goals),
            motion: Motion {
                movement: Movement::Idle { after_goal: false },
                start_x: home.x.clone(),
                start_q: home.q.clone(),
                prev_target: home.x.clone(),
                prev_x: home.x.clone(),
                prev_q: home.q.clone(),
                target: vec![0.0; n],
                q: vec![0.0; m],
            },
            progress: Progress {
                samples: 0,
                refused: 0,
                trials: 0,
                epochs: 0,
                in_epoch: 0,
                started: false,
                phase: 0,
                consecutive_refusals: 0,
                guard: Guard::default(),
            },
            pending: None,
            scratch: LlmScratch::default(),
            x_obs: vec![0.0; n],
            competence: vec![-1.0; params.goals.len()],
            best: vec![-1.0; params.goals.len()],
            healthy,
            home_noise: HomeNoise::default(),
            params,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &GoalBabblerParams {
        &self.params
    }

    /// Task dimensions `n`.
    pub fn n(&self) -> usize {
        self.params.n()
    }

    /// Joints `m`.
    pub fn m(&self) -> usize {
        self.params.m()
    }

    /// The LLM inverse estimate `g` (of the phase in progress).
    pub fn llm(&self) -> &Llm {
        &self.llm
    }

    /// The OARBF, when it learns alongside.
    pub fn oarbf(&self) -> Option<&Oarbf> {
        self.oarbf.as_ref()
    }

    /// The OARBF, mutably (its feedback queries use internal buffers).
    pub fn oarbf_mut(&mut self) -> Option<&mut Oarbf> {
        self.oarbf.as_mut()
    }

    /// The sample memory, when it replaces the LLM.
    pub fn memory(&self) -> Option<&Memory> {
        self.memory.as_ref()
    }

    /// The inverse estimate the babbler answers with: the memory if it has one, else the LLM.
    pub fn estimate(&self) -> &dyn InverseEstimate {
        match &self.memory {
            Some(mem) => mem,
            None => &self.llm,
        }
    }

    /// The LLMs of the finished phases, in order (kept when an OARBF learns).
    pub fn phase_llms(&self) -> &[Llm] {
        &self.phase_llms
    }

    /// Executed samples so far (home returns included; refused commands are not samples).
    pub fn samples(&self) -> u64 {
        self.progress.samples
    }

    /// Refused or failed commands so far.
    pub fn refused(&self) -> u64 {
        self.progress.refused
    }

    /// Finished goal trials so far.
    pub fn trials(&self) -> u64 {
        self.progress.trials
    }

    /// Finished epochs.
    pub fn epochs(&self) -> usize {
        self.progress.epochs
    }

    /// Executed samples of the epoch in progress.
    pub fn samples_in_epoch(&self) -> usize {
        self.progress.in_epoch
    }

    /// Whether the epoch in progress has begun (a command of it was given); false between epochs.
    pub fn epoch_started(&self) -> bool {
        self.progress.started
    }

    /// The phase in progress (an index into the parameters' phases).
    pub fn phase(&self) -> usize {
        self.progress.phase
    }

    /// The home of the phase in progress.
    pub fn home(&self) -> &Home {
        &self.params.phases[self.progress.phase].home
    }

    /// The last executed posture `q⁺` and observed position `x⁺` (the home before the first).
    pub fn current(&self) -> (&[f64], &[f64]) {
        (&self.motion.prev_q, &self.motion.prev_x)
    }

    /// Collapses the guard detected so far (onsets; docs/design.md §13).
    pub fn collapses(&self) -> u64 {
        self.progress.guard.collapses
    }

    /// Recoveries from collapses so far (reverts to the last healthy estimate).
    pub fn recoveries(&self) -> u64 {
        self.progress.guard.recoveries
    }

    /// The factor on the learning rate: 1, halved by each recovery from a diverging update (down
    /// to [`MIN_DAMPING`]); a recovery at an epoch's end keeps it (docs/design.md §13).
    pub fn damping(&self) -> f64 {
        self.progress.guard.damping
    }

    /// Each goal's competence: the error of its last noise-free trial (m), `None` before one.
    pub fn competence(&self) -> impl Iterator<Item = Option<f64>> + '_ {
        self.competence.iter().map(|&e| (e >= 0.0).then_some(e))
    }

    /// The goal selector's interest in every goal, for selectors that have one.
    pub fn interest(&mut self) -> Option<Vec<f64>> {
        self.selector.interest()
    }

    /// The name of the goal selector ("random", "interest", "competence").
    pub fn selector_name(&self) -> &'static str {
        self.selector.name()
    }

    /// The joint command to execute next: `q⁺ = clip(g(x*_t) + E_t(x*_t))` on a goal path, or the
    /// next posture of a home return. Asking again before [`GoalBabbler::observe`] gives the same
    /// command. Allocation-free.
    pub fn next_command(&mut self) -> &[f64] {
        if !self.progress.started {
            self.begin_epoch();
        }
        if self.pending.is_none() {
            self.prepare();
        }
        &self.motion.q
    }

    /// Plans and computes the next command (the step before execution).
    fn prepare(&mut self) -> Pending {
        if let Movement::Idle { after_goal } = self.motion.movement {
            self.plan(after_goal);
        }
        let m = &mut self.motion;
        let scale = self.params.scale;
        let mut transfer = false;
        let (kind, last, clean) = match &mut m.movement {
            Movement::ToGoal { goal, steps, i, probe } => {
                *i += 1;
                interpolate(&m.start_x, self.params.goals.get(*goal), *i, *steps, &mut m.target);
                let at_goal = *i == *steps;
                let e = &self.params.explore;
                let noisy = !*probe && (!at_goal || e.noise_at_goal);
                match &self.memory {
                    Some(mem) => {
                        mem.predict_unchecked(&m.target, &mut m.q, &mut self.memory_scratch);
                        let sigma = mem.params().sigma;
                        if noisy && sigma > 0.0 {
                            use rand_distr::{Distribution, StandardNormal};
                            for v in m.q.iter_mut() {
                                let z: f64 = StandardNormal.sample(&mut self.noise_rng);
                                *v += sigma * z;
                            }
                        }
                    }
                    None => {
                        self.llm.predict_unchecked(&m.target, &mut m.q, &mut self.scratch);
                        if noisy {
                            let f = noise_factor(e, scale, self.competence[*goal]);
                            self.noise
                                .apply_scaled(&m.target, 1.0 / scale, f, &self.params.joint_noise, &mut m.q);
                        }
                    }
                }
                (StepKind::Goal { goal: *goal }, at_goal, !noisy)
            }
            Movement::Home { steps, i, transfer: t } => {
                *i += 1;
                transfer = *t;
                let home = &self.params.phases[self.progress.phase].home;
                interpolate(&m.start_q, &home.q, *i, *steps, &mut m.q);
                m.target.copy_from_slice(&home.x);
                (StepKind::Home, *i == *steps, true)
            }
            // `plan` never leaves the robot idle.
            Movement::Idle { .. } => (StepKind::Home, true, true),
        };
        self.params.limits.clip(&mut m.q);
        if self.memory.is_none() {
            self.noise.advance(&mut self.noise_rng);
        }
        if last {
            m.movement = Movement::Idle {
                after_goal: matches!(kind, StepKind::Goal { .. }),
            };
        }
        let p = Pending {
            kind,
            last,
            clean,
            transfer,
        };
        self.pending = Some(p);
        p
    }

    /// Starts the epoch in progress: at a phase's first epoch, moves to its home (docs/design.md §6,
    /// associative goal babbling) and, if the phase says so, starts a fresh LLM there, whose first
    /// prototype the OARBF shares as a neuron (and, if it says so, a fresh goal selector).
    fn begin_epoch(&mut self) {
        self.progress.started = true;
        let epoch = self.progress.epochs;
        let Some(k) = (1..self.params.phases.len()).find(|&k| self.params.phases[k].start_epoch == epoch) else {
            return;
        };
        if self.oarbf.is_some() {
            self.phase_llms.push(self.llm.clone());
        }
        self.progress.phase = k;
        self.motion.start_q.copy_from_slice(&self.motion.prev_q);
        self.motion.movement = Movement::Home {
            steps: self.params.explore.home_steps.max(1),
            i: 0,
            transfer: self.params.phases[k].restart_llm,
        };
        self.progress.guard.new_phase();
        self.home_noise.clear();
        self.healthy = None;
        let ph = &self.params.phases[k];
        if ph.restart_llm {
            if ph.restart_selector {
                self.selector = Selector::new(&self.params.selector, self.params.goals.len());
            }
            self.competence.iter_mut().for_each(|e| *e = -1.0);
            self.best.iter_mut().for_each(|e| *e = -1.0);
            // Cannot fail: `build` started an LLM at every phase's home with these parameters.
            if let Ok(llm) = Llm::new(self.params.estimate.held_llm(), &ph.home.x, &ph.home.q) {
                self.llm = llm;
            }
            if let Some(net) = self.oarbf.as_mut() {
                net.add_home(&ph.home.x, &ph.home.q);
            }
        }
        // As at the start: with recovery on, the phase's first estimate is healthy, so that a
        // learner diverging in the phase's first epoch (a fresh LLM at a home near a joint limit)
        // is reverted and damped instead of stopping the run.
        if self.params.guard.recover {
            self.healthy = Some(self.snapshot());
        }
    }

    /// Plans the next movement after the previous one ended: a home return with probability
    /// `p_home` after a goal trial, else a path to the goal the selector picks.
    fn plan(&mut self, after_goal: bool) {
        use rand::Rng as _;
        let e = &self.params.explore;
        let m = &mut self.motion;
        if after_goal && e.p_home > 0.0 && self.goal_rng.random::<f64>() < e.p_home {
            m.start_q.copy_from_slice(&m.prev_q);
            m.movement = Movement::Home {
                steps: e.home_steps.max(1),
                i: 0,
                transfer: false,
            };
        } else {
            let goal = self.selector.select(&mut self.goal_rng);
            let steps = e.path.steps(&m.prev_target, self.params.goals.get(goal));
            // Drawn only when probes are on, so that the paper's runs keep their goal draws.
            let probe = e.probe > 0.0 && self.goal_rng.random::<f64>() < e.probe;
            m.start_x.copy_from_slice(&m.prev_target);
            m.movement = Movement::ToGoal {
                goal,
                steps,
                i: 0,
                probe,
            };
        }
    }

    /// Learns from what became of the command [`GoalBabbler::next_command`] gave. An observed
    /// position of the wrong size or with non-finite values is an error and changes nothing (the
    /// command stays pending); refusals are counted, not learned, and after
    /// [`crate::explore::ExploreParams::MAX_CONSECUTIVE_REFUSALS`] in a row give [`BabblerError::TooManyRefusals`].
    pub fn observe(&mut self, outcome: Outcome<'_>) -> Result<Observation, BabblerError> {
        let Some(p) = self.pending else {
            return Err(BabblerError::NoCommand);
        };
        match outcome {
            Outcome::Observed(x) => {
                let n = self.n();
                if x.len() != n {
                    return Err(BabblerError::ObservedDimension {
                        expected: n,
                        got: x.len(),
                    });
                }
                if let Some((coordinate, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(BabblerError::ObservedNonFinite { coordinate, value });
                }
                self.plausible(x)?;
                self.x_obs.copy_from_slice(x);
                self.learn(p)
            }
            Outcome::Refused(reason) | Outcome::Failed(reason) => self.skip(p, reason),
        }
    }

    /// Executes commands on `body` until one is executed, and learns it: [`GoalBabbler::next_command`]
    /// and [`GoalBabbler::observe`] in one. Refusals and failures the body reports as skippable
    /// are skipped as `observe` skips them.
    pub fn step(&mut self, body: &mut dyn Body) -> Result<Observation, BabblerError> {
        let (m, n) = (self.m(), self.n());
        if body.m() != m || body.n() != n {
            return Err(BabblerError::BodyShape {
                body_m: body.m(),
                body_n: body.n(),
                m,
                n,
            });
        }
        if !self.progress.started {
            self.begin_epoch();
        }
        loop {
            let p = match self.pending {
                Some(p) => p,
                None => self.prepare(),
            };
            match body.execute(&self.motion.q, &mut self.x_obs) {
                Ok(()) => {
                    // A reading that is not finite or not plausible fails the command.
                    let bad = match self.x_obs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                        Some((coordinate, &value)) => Some(BabblerError::ObservedNonFinite { coordinate, value }),
                        None => self.plausible(&self.x_obs).err(),
                    };
                    match bad {
                        Some(e) => {
                            self.skip(p, &e.to_string())?;
                        }
                        None => return self.learn(p),
                    }
                }
                Err(e) if e.is_skippable() => {
                    let reason = match e {
                        BodyError::Refused(r) => r,
                        other => other.to_string(),
                    };
                    self.skip(p, &reason)?;
                }
                Err(e) => return Err(BabblerError::Body(e)),
            }
        }
    }

    /// Refuses a position farther from home than `plausible_distance`.
    fn plausible(&self, x: &[f64]) -> Result<(), BabblerError> {
        let distance = dist(x, &self.params.phases[0].home.x);
        let limit = self.params.plausible_distance;
        if !distance.is_finite() || distance > limit {
            return Err(BabblerError::ObservedImplausible { distance, limit });
        }
        Ok(())
    }

    /// Learns the pending command's sample `(x⁺ = x_obs, q⁺, w)`. An LLM that has diverged learns
    /// nothing and leaves everything as it was (the command stays pending).
    fn learn(&mut self, p: Pending) -> Result<Observation, BabblerError> {
        let cap = self.params.explore.w_eff_cap;
        let m = &mut self.motion;
        let x = &self.x_obs;
        // `w_eff` in units of the arm's size per rad (eq. 6; docs/design.md §11).
        let w_eff = weight::efficiency(&m.prev_x, x, &m.prev_q, &m.q, None) / self.params.scale;
        let w_eff = cap.map_or(w_eff, |c| w_eff.min(c));
        let w = match p.kind {
            StepKind::Goal { .. } => weight::direction(&m.prev_target, &m.target, &m.prev_x, x) * w_eff,
            StepKind::Home => w_eff,
        };
        let sample = self.progress.samples + 1;
        let grew = if let Some(mem) = self.memory.as_mut() {
            // The memory replaces the LLM: it keeps the sample, the LLM stays at its start.
            mem.learn_unchecked(x, &m.q);
            false
        } else if p.transfer {
            // The move to a fresh LLM's home runs from the last phase's branch: not this LLM's.
            false
        } else {
            match self.llm.learn_unchecked(x, &m.q, w * self.progress.guard.damping, true) {
                Ok(grew) => grew,
                Err(e) if self.params.guard.recover && self.healthy.is_some() => {
                    // A diverging update is a collapse: revert, damp, and learn the sample again.
                    self.progress.guard.collapses += 1;
                    self.recover(0.5);
                    let m = &mut self.motion;
                    let x = &self.x_obs;
                    self.llm
                        .learn_unchecked(x, &m.q, w * self.progress.guard.damping, true)
                        .map_err(|_| BabblerError::diverged(sample, "LLM", e.to_string()))?
                }
                Err(e) => return Err(BabblerError::diverged(sample, "LLM", e.to_string())),
            }
        };
        let m = &mut self.motion;
        let x = &self.x_obs;
        let w_learn = w * self.progress.guard.damping;
        self.pending = None;
        self.progress.consecutive_refusals = 0;
        m.prev_target.copy_from_slice(&m.target);
        m.prev_x.copy_from_slice(x);
        m.prev_q.copy_from_slice(&m.q);
        if self.params.replay_passes > 0 && !p.transfer {
            self.replay.push(x, &m.q, w_learn);
        }
        let mut failure = None;
        // Nor does the OARBF learn it: its postures bridge two branches (docs/design.md §6).
        if let Some(net) = self.oarbf.as_mut().filter(|_| !p.transfer) {
            // Parameter sharing (a neuron exactly when the LLM adds a prototype) or its own growth.
            net.grow(x, &m.q, grew);
            if let Err(e) = net.learn(x, &m.q, w_learn) {
                failure = Some(BabblerError::diverged(sample, "OARBF", e.to_string()));
            }
        }
        self.progress.samples += 1;
        if p.kind == StepKind::Home && p.last {
            self.home_noise.seen(&self.x_obs);
        }
        let trial = self.finish_trial(p);
        self.progress.in_epoch += 1;
        let epoch_ended = self.progress.in_epoch >= self.params.samples_per_epoch;
        if epoch_ended {
            if let Err(e) = self.end_epoch() {
                failure.get_or_insert(e);
            }
        }
        let learned = !p.transfer || self.memory.is_some();
        match failure {
            Some(e) => Err(e),
            None => Ok(Observation {
                step: p.kind,
                learned,
                weight: if learned { w } else { 0.0 },
                grew,
                trial,
                epoch_ended,
            }),
        }
    }

    /// Skips the pending command (refused or failed): not learned, the movement goes on.
    fn skip(&mut self, p: Pending, reason: &str) -> Result<Observation, BabblerError> {
        self.pending = None;
        self.progress.refused += 1;
        self.progress.consecutive_refusals += 1;
        // The trial still ends, scored from the last observed position.
        let trial = self.finish_trial(p);
        let count = self.progress.consecutive_refusals;
        if count >= crate::explore::ExploreParams::MAX_CONSECUTIVE_REFUSALS {
            self.progress.consecutive_refusals = 0;
            return Err(BabblerError::TooManyRefusals {
                count,
                reason: reason.to_string(),
            });
        }
        Ok(Observation {
            step: p.kind,
            learned: false,
            weight: 0.0,
            grew: false,
            trial,
            epoch_ended: false,
        })
    }

    /// Records the error of a goal trial that just ended, from the last observed position.
    fn finish_trial(&mut self, p: Pending) -> Option<Trial> {
        match p.kind {
            StepKind::Goal { goal } if p.last => {
                let error = dist(&self.motion.prev_x, self.params.goals.get(goal));
                self.selector.record(goal, error);
                self.progress.guard.record(error);
                if p.clean {
                    self.competence[goal] = error;
                    self.best[goal] = self.progress.guard.probe(
                        Guard::floor(self.params.scale, self.home_noise.noise()),
                        self.best[goal],
                        error,
                    );
                }
                self.progress.trials += 1;
                Some(Trial { goal, error })
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests;
