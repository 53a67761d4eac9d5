//! What is fixed about a [`GoalBabbler`]: its parameters as plain data ([`GoalBabblerParams`],
//! checked once by [`GoalBabblerParams::check`]) and the typed builder that makes one in code.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::{GoalBabbler, GuardParams};
use crate::body::JointLimits;
use crate::explore::ExploreParams;
use crate::goal::{SelectorParams, Targets};
use crate::learner::{
    Llm, LlmError, LlmParams, Memory, MemoryError, MemoryParams, Normaliser, OarbfError, OarbfParams,
};
use crate::params::ParamError;

/// A home posture `q` and the hand position `x` observed (or computed) there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Home {
    /// The posture (rad; m for prismatic joints).
    pub q: Vec<f64>,
    /// The hand position at `q` (m).
    pub x: Vec<f64>,
}

/// A phase of associative goal babbling (the paper's Sec. IV-A.2): from epoch `start_epoch` on
/// (counting finished epochs), the robot returns to `home` and babbles from there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Phase {
    /// The number of finished epochs at which the phase begins (0 for the first).
    pub start_epoch: usize,
    /// Its home posture and hand position.
    pub home: Home,
    /// Start a fresh LLM at the phase's home (`c_1 = x_home`, `o_1 = q_home`), so that its new
    /// prototypes, and with them the OARBF's neurons, cover the phase's solution branch.
    pub restart_llm: bool,
    /// With `restart_llm`, start a fresh goal selector too (its statistics were the old LLM's;
    /// docs/design.md §14).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub restart_selector: bool,
}

/// The OARBF learning alongside the LLM (eqs. 8–10) and the normalisation of its inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OarbfSetup {
    /// Which network, and its settings.
    #[serde(deserialize_with = "crate::learner::oarbf::params_or_rules")]
    pub params: OarbfParams,
    /// The normalisation of `z = [x; q]` ([`Normaliser::around`]).
    pub normaliser: Normaliser,
}

/// Which inverse estimate proposes every goal command and answers [`GoalBabbler::inverse`], with
/// its settings: three that exclude each other (docs/design.md §3, §6, §15).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EstimateParams {
    /// The LLM (the paper's Sec. II-B, eqs. 4–7).
    Llm(LlmParams),
    /// The LLM with an OARBF learning alongside it, sharing its clustering (associative goal
    /// babbling, Sec. II-C, eqs. 8–10).
    Associative {
        /// The LLM's hyperparameters.
        llm: LlmParams,
        /// The OARBF and its normalisation.
        oarbf: OarbfSetup,
    },
    /// The sample memory instead of the LLM: every sample kept, each command a local fit on the
    /// nearest sample's branch (docs/design.md §15).
    Memory(MemoryParams),
}

impl EstimateParams {
    /// The LLM's hyperparameters, unless the memory replaces the LLM.
    pub fn llm(&self) -> Option<&LlmParams> {
        match self {
            Self::Llm(llm) | Self::Associative { llm, .. } => Some(llm),
            Self::Memory(_) => None,
        }
    }

    /// The OARBF, in associative goal babbling.
    pub fn oarbf(&self) -> Option<&OarbfSetup> {
        match self {
            Self::Associative { oarbf, .. } => Some(oarbf),
            _ => None,
        }
    }

    /// The sample memory's parameters, when it replaces the LLM.
    pub fn memory(&self) -> Option<&MemoryParams> {
        match self {
            Self::Memory(m) => Some(m),
            _ => None,
        }
    }

    /// The parameters of the LLM the babbler holds: the estimate's, or with the memory the
    /// defaults (an LLM that stays at its start and answers nothing).
    pub(crate) fn held_llm(&self) -> LlmParams {
        self.llm().copied().unwrap_or_default()
    }
}

/// Everything fixed about a goal babbler (plain data; [`GoalBabblerParams::check`] validates it).
/// Written as [`ParamsFile`] (the estimate's parts as optional fields), as files always held it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "ParamsFile", into = "ParamsFile")]
pub struct GoalBabblerParams {
    /// The joint limits commands are clipped to (those of the robot that executes them).
    pub limits: JointLimits,
    /// The goals babbling aims at (the training targets, plus `x_home` where the scheme says so).
    pub goals: Targets,
    /// The phases, the first from epoch 0 at the home posture.
    pub phases: Vec<Phase>,
    /// The inverse estimate: the LLM, the LLM with an OARBF, or the sample memory.
    pub estimate: EstimateParams,
    /// Exploration.
    pub explore: ExploreParams,
    /// Goal selection.
    pub selector: SelectorParams,
    /// OEMR passes over each epoch's samples at its end (0: no replay).
    pub replay_passes: usize,
    /// Executed samples per epoch `M`.
    pub samples_per_epoch: usize,
    /// Observed positions farther than this from the first home's hand position (m) are refused
    /// as implausible, like a non-finite reading (`inf`: only those at a non-finite distance).
    pub plausible_distance: f64,
    /// The arm's size `S` (m): the exploratory noise's input is `x / S` (so `σ` of `A_t` is in rad
    /// per `S`), `w_eff` is measured in `S` per rad (so `η · w` and `w_eff_cap` do not change
    /// meaning with the arm's size), and the guard's floor and `explore.reference_error` are in
    /// units of `S` (docs/design.md §11). 1: metres, the paper.
    pub scale: f64,
    /// The collapse guard.
    pub guard: GuardParams,
    /// Each joint's factor on the exploratory noise, in `[0, 1]` (empty: 1 for every joint;
    /// docs/design.md §12): `goalbabble init` damps a joint that moves the hand as much as the
    /// main joints but is not needed to span the hand's space, whose noise mostly swivels the arm
    /// about its own hand.
    pub joint_noise: Vec<f64>,
}

/// [`GoalBabblerParams`] as files hold it: the estimate's parts as optional fields (`llm` always,
/// `oarbf` or `memory` when there is one). Files written when the memory came with LLM
/// parameters it did not use are read as the memory.
#[derive(Serialize, Deserialize)]
struct ParamsFile {
    limits: JointLimits,
    goals: Targets,
    phases: Vec<Phase>,
    llm: LlmParams,
    explore: ExploreParams,
    selector: SelectorParams,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    oarbf: Option<OarbfSetup>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    memory: Option<MemoryParams>,
    replay_passes: usize,
    samples_per_epoch: usize,
    #[serde(with = "crate::nonfinite")]
    plausible_distance: f64,
    #[serde(default = "one", skip_serializing_if = "is_one")]
    scale: f64,
    #[serde(default, skip_serializing_if = "is_default_guard")]
    guard: GuardParams,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    joint_noise: Vec<f64>,
}

impl From<ParamsFile> for GoalBabblerParams {
    fn from(f: ParamsFile) -> Self {
        let estimate = match (f.memory, f.oarbf) {
            (Some(memory), _) => EstimateParams::Memory(memory),
            (None, Some(oarbf)) => EstimateParams::Associative { llm: f.llm, oarbf },
            (None, None) => EstimateParams::Llm(f.llm),
        };
        Self {
            limits: f.limits,
            goals: f.goals,
            phases: f.phases,
            estimate,
            explore: f.explore,
            selector: f.selector,
            replay_passes: f.replay_passes,
            samples_per_epoch: f.samples_per_epoch,
            plausible_distance: f.plausible_distance,
            scale: f.scale,
            guard: f.guard,
            joint_noise: f.joint_noise,
        }
    }
}

impl From<GoalBabblerParams> for ParamsFile {
    fn from(p: GoalBabblerParams) -> Self {
        Self {
            llm: p.estimate.held_llm(),
            oarbf: p.estimate.oarbf().cloned(),
            memory: p.estimate.memory().copied(),
            limits: p.limits,
            goals: p.goals,
            phases: p.phases,
            explore: p.explore,
            selector: p.selector,
            replay_passes: p.replay_passes,
            samples_per_epoch: p.samples_per_epoch,
            plausible_distance: p.plausible_distance,
            scale: p.scale,
            guard: p.guard,
            joint_noise: p.joint_noise,
        }
    }
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

fn is_default_guard(g: &GuardParams) -> bool {
    *g == GuardParams::default()
}

const MEMORY_AND_OARBF: &str =
    "the memory replaces the LLM, whose growth an OARBF shares: learn one of a memory and an OARBF";
const MEMORY_AND_LLM: &str = "the memory replaces the LLM: LLM parameters given after it would not be used";

/// Most OEMR passes per epoch.
pub const MAX_REPLAY_PASSES: usize = 1000;
/// Most samples an epoch may have.
pub const MAX_SAMPLES_PER_EPOCH: usize = 1_000_000_000;

/// Why a goal babbler could not be built or restored.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BuildError {
    /// A parameter out of its range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The LLM's parameters or start.
    #[error(transparent)]
    Llm(#[from] LlmError),
    /// The OARBF's parameters or normalisation.
    #[error(transparent)]
    Oarbf(#[from] OarbfError),
    /// The memory's parameters or start.
    #[error(transparent)]
    Memory(#[from] MemoryError),
    /// Two parts that do not go together.
    #[error("{0}")]
    Incompatible(&'static str),
    /// A vector of the wrong length.
    #[error("{what} should have {expected} values, but has {got}")]
    Dimension {
        /// Which vector.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// A value that must be finite is not.
    #[error("{what} should be finite, but holds {value}")]
    NonFinite {
        /// Which vector.
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// A home posture outside the joint limits.
    #[error("the home posture of phase {phase}: joint {joint} should be within the joint limits [{min}, {max}], but is {}", crate::echo::number(*value))]
    OutsideLimits {
        /// The phase (0: the first home).
        phase: usize,
        /// The joint.
        joint: usize,
        /// Its lower limit.
        min: f64,
        /// Its upper limit.
        max: f64,
        /// The posture's value.
        value: f64,
    },
    /// Phases that do not follow each other.
    #[error("phase {phase} should start after epoch {after} (the previous phase's start), but starts at {start}")]
    PhaseOrder {
        /// The phase.
        phase: usize,
        /// Its start.
        start: usize,
        /// The previous phase's start (the first phase starts at 0).
        after: usize,
    },
    /// Malformed limits or goals.
    #[error("{0}")]
    Shape(&'static str),
    /// A saved state that does not fit its parameters.
    #[error("the saved goal babbler's {what} does not fit its parameters: {detail}")]
    State {
        /// Which part.
        what: &'static str,
        /// How.
        detail: String,
    },
}

fn check_vec(what: &'static str, v: &[f64], len: usize) -> Result<(), BuildError> {
    if v.len() != len {
        return Err(BuildError::Dimension {
            what,
            expected: len,
            got: v.len(),
        });
    }
    match v.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(BuildError::NonFinite { what, value }),
        None => Ok(()),
    }
}

impl GoalBabblerParams {
    /// Task dimensions `n`.
    pub fn n(&self) -> usize {
        self.goals.n()
    }

    /// Joints `m`.
    pub fn m(&self) -> usize {
        self.limits.m()
    }

    /// Checks every parameter and that all sizes agree.
    pub fn check(&self) -> Result<(), BuildError> {
        if !self.limits.is_valid() {
            return Err(BuildError::Shape(
                "the joint limits should be finite with min < max for every joint",
            ));
        }
        if !self.goals.is_valid() {
            return Err(BuildError::Shape("the goals should be at least one finite point"));
        }
        let (n, m) = (self.n(), self.m());
        if let Some(llm) = self.estimate.llm() {
            llm.check()?;
        }
        self.explore.check()?;
        self.selector.check()?;
        self.guard.check()?;
        crate::params::positive("scale", self.scale)?;
        crate::params::require(
            "schedule.samples_per_epoch",
            self.samples_per_epoch as f64,
            (1..=MAX_SAMPLES_PER_EPOCH).contains(&self.samples_per_epoch),
            "between 1 and 1000000000",
        )?;
        crate::params::require(
            "explore.plausible_distance",
            self.plausible_distance,
            self.plausible_distance > 0.0,
            "> 0 (inf for no limit)",
        )?;
        crate::params::require(
            "replay.passes",
            self.replay_passes as f64,
            self.replay_passes <= MAX_REPLAY_PASSES,
            "between 0 and 1000",
        )?;
        if !self.joint_noise.is_empty() {
            check_vec("explore.joint_noise", &self.joint_noise, m)?;
            for &v in &self.joint_noise {
                crate::params::unit("explore.joint_noise", v)?;
            }
        }
        if self.phases.is_empty() {
            return Err(BuildError::Shape("a goal babbler needs at least one phase (its home)"));
        }
        for (k, ph) in self.phases.iter().enumerate() {
            check_vec("a home posture", &ph.home.q, m)?;
            check_vec("a home position", &ph.home.x, n)?;
            let (lo, hi) = (self.limits.min(), self.limits.max());
            if let Some(j) = (0..m).find(|&j| !(lo[j]..=hi[j]).contains(&ph.home.q[j])) {
                return Err(BuildError::OutsideLimits {
                    phase: k,
                    joint: j,
                    min: lo[j],
                    max: hi[j],
                    value: ph.home.q[j],
                });
            }
            let after = if k == 0 { 0 } else { self.phases[k - 1].start_epoch };
            if (k == 0 && ph.start_epoch != 0) || (k > 0 && ph.start_epoch <= after) {
                return Err(BuildError::PhaseOrder {
                    phase: k,
                    start: ph.start_epoch,
                    after,
                });
            }
        }
        if let Some(mem) = self.estimate.memory() {
            mem.check()?;
            let conflict = if self.replay_passes > 0 {
                Some("the memory keeps every sample already: replay (OEMR) has nothing to add; disable replay")
            } else if self.guard.recover {
                Some("the collapse guard recovers an LLM, which the memory replaces: set guard.recover = false")
            } else {
                None
            };
            if let Some(why) = conflict {
                return Err(BuildError::Incompatible(why));
            }
        }
        if let Some(o) = self.estimate.oarbf() {
            o.params.check()?;
            if o.normaliser.len() != n + m {
                return Err(BuildError::Dimension {
                    what: "the OARBF's normaliser",
                    expected: n + m,
                    got: o.normaliser.len(),
                });
            }
        }
        Ok(())
    }
}

/// Builds a [`GoalBabbler`] in code: the robot's joint limits, its home and the goals first, then
/// any parameter that differs from its default ([`LlmParams::default`],
/// [`ExploreParams::default`]: docs/design.md §10's calibration for a ~1 m arm; random goal
/// selection; 100 samples per epoch; no OARBF, no replay, one phase). [`GoalBabblerBuilder::build`]
/// checks everything once.
#[derive(Debug, Clone)]
pub struct GoalBabblerBuilder {
    params: GoalBabblerParams,
    /// A call that mixed estimates (an OARBF or LLM parameters with the memory), for `build`.
    conflict: Option<&'static str>,
    start_llm: Option<Llm>,
    home_as_goal: bool,
    plausible_set: bool,
    seed: u64,
    repetition: u64,
}

impl GoalBabbler {
    /// A builder for a robot with `limits`, resting at `home`, babbling towards `goals`.
    pub fn builder(limits: JointLimits, home: Home, goals: Targets) -> GoalBabblerBuilder {
        GoalBabblerBuilder {
            params: GoalBabblerParams {
                limits,
                goals,
                phases: vec![Phase {
                    start_epoch: 0,
                    home,
                    restart_llm: false,
                    restart_selector: false,
                }],
                estimate: EstimateParams::Llm(LlmParams::default()),
                explore: ExploreParams::default(),
                selector: SelectorParams::Random,
                replay_passes: 0,
                samples_per_epoch: 100,
                plausible_distance: f64::INFINITY,
                scale: 1.0,
                guard: GuardParams::default(),
                joint_noise: Vec::new(),
            },
            conflict: None,
            start_llm: None,
            home_as_goal: false,
            plausible_set: false,
            seed: 1,
            repetition: 0,
        }
    }
}

impl GoalBabblerBuilder {
    /// The LLM's hyperparameters `η`, `r`, `s`, cutoff (not with [`GoalBabblerBuilder::memory`],
    /// which replaces the LLM).
    pub fn llm(mut self, params: LlmParams) -> Self {
        match &mut self.params.estimate {
            EstimateParams::Llm(llm) | EstimateParams::Associative { llm, .. } => *llm = params,
            EstimateParams::Memory(_) => self.conflict = Some(MEMORY_AND_LLM),
        }
        self
    }

    /// Exploration: noise, paths, home returns, weights.
    pub fn explore(mut self, params: ExploreParams) -> Self {
        self.params.explore = params;
        self
    }

    /// Each joint's factor on the exploratory noise, in `[0, 1]` (empty: 1 for every joint;
    /// docs/design.md §12).
    pub fn joint_noise(mut self, factors: Vec<f64>) -> Self {
        self.params.joint_noise = factors;
        self
    }

    /// Goal selection (random, interest, competence progress).
    pub fn selector(mut self, params: SelectorParams) -> Self {
        self.params.selector = params;
        self
    }

    /// Adds `x_home` to the goals (the paper's interest-driven scheme).
    pub fn home_as_goal(mut self, yes: bool) -> Self {
        self.home_as_goal = yes;
        self
    }

    /// Learns an OARBF alongside the LLM, sharing its clustering (not with
    /// [`GoalBabblerBuilder::memory`]).
    pub fn oarbf(mut self, setup: OarbfSetup) -> Self {
        self.params.estimate =
            match std::mem::replace(&mut self.params.estimate, EstimateParams::Llm(LlmParams::default())) {
                EstimateParams::Llm(llm) | EstimateParams::Associative { llm, .. } => {
                    EstimateParams::Associative { llm, oarbf: setup }
                }
                memory @ EstimateParams::Memory(_) => {
                    self.conflict = Some(MEMORY_AND_OARBF);
                    memory
                }
            };
        self
    }

    /// Learns a sample memory instead of the LLM: it proposes every goal command and answers
    /// [`GoalBabbler::inverse`] (docs/design.md §15; explauto's nearest-neighbour goal babbling
    /// with `neighbours = 1`). It replaces the LLM, whatever its parameters: no
    /// [`GoalBabblerBuilder::llm`] after it, no [`GoalBabblerBuilder::oarbf`] with it.
    pub fn memory(mut self, params: MemoryParams) -> Self {
        if self.params.estimate.oarbf().is_some() {
            self.conflict = Some(MEMORY_AND_OARBF);
        }
        self.params.estimate = EstimateParams::Memory(params);
        self
    }

    /// Replays each epoch's samples `passes` times at its end (OEMR; 0: off).
    pub fn replay(mut self, passes: usize) -> Self {
        self.params.replay_passes = passes;
        self
    }

    /// Executed samples per epoch `M` (replay, phases and the caller's evaluation count epochs).
    pub fn samples_per_epoch(mut self, samples: usize) -> Self {
        self.params.samples_per_epoch = samples;
        self
    }

    /// Adds a phase: after `start_epoch` finished epochs, babble from `home` (associative goal
    /// babbling), with a fresh LLM there if `restart_llm`.
    pub fn phase(mut self, start_epoch: usize, home: Home, restart_llm: bool) -> Self {
        self.params.phases.push(Phase {
            start_epoch,
            home,
            restart_llm,
            restart_selector: false,
        });
        self
    }

    /// A later phase given whole ([`GoalBabblerBuilder::phase`] with its own `restart_selector`).
    pub fn phase_with(mut self, phase: Phase) -> Self {
        self.params.phases.push(phase);
        self
    }

    /// Refuses observed positions farther than `distance` (m) from the home's hand position, as
    /// implausible readings (`inf`: only non-finite distances). Default: 1000 × the distance of
    /// the farthest goal from home, at least 1000 m; far beyond any arm's reach, near enough to
    /// catch a reading in wrong units or a garbage value.
    pub fn plausible_distance(mut self, distance: f64) -> Self {
        self.params.plausible_distance = distance;
        self.plausible_set = true;
        self
    }

    /// The arm's size `S` (m; default 1): see [`GoalBabblerParams::scale`]. The LLM's lengths and
    /// the path's step length stay in metres; [`LlmParams::scaled`] and [`ExploreParams::scaled`]
    /// convert values given in units of `S`.
    pub fn scale(mut self, size: f64) -> Self {
        self.params.scale = size;
        self
    }

    /// goalbabble's defaults for an arm of size `size` (m; e.g. half the largest side of its
    /// workspace, [`crate::body::Workspace::size`]): [`LlmParams::recommended`],
    /// [`ExploreParams::recommended`] and [`GuardParams::recommended`] converted to metres, three
    /// replay passes, `scale = size` — what the preset `planar10` and `goalbabble init` use
    /// (docs/design.md §11–§13). The builder's own defaults are the paper's scheme.
    pub fn recommended(self, size: f64) -> Self {
        self.scale(size)
            .llm(LlmParams::recommended().scaled(size))
            .explore(ExploreParams::recommended().scaled(size))
            .guard(GuardParams::recommended())
            .replay(3)
    }

    /// The collapse guard: how a collapse is detected and whether it is recovered from.
    pub fn guard(mut self, params: GuardParams) -> Self {
        self.params.guard = params;
        self
    }

    /// The LLM to start from instead of the home's one prototype: one made from a nominal model
    /// ([`crate::learner::llm_from_model`]); its parameters must be the builder's `llm` ones.
    pub fn start_from(mut self, llm: Llm) -> Self {
        self.start_llm = Some(llm);
        self
    }

    /// The seed of the babbler's random streams (exploratory noise; goal choices and home
    /// returns), default 1.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The repetition: with the seed, the key of the random streams (default 0).
    pub fn repetition(mut self, repetition: u64) -> Self {
        self.repetition = repetition;
        self
    }

    /// The parameters as they stand (goals without `x_home`).
    pub fn params(&self) -> &GoalBabblerParams {
        &self.params
    }

    /// Checks the parameters and makes the babbler, resting at its home.
    pub fn build(self) -> Result<GoalBabbler, BuildError> {
        if let Some(why) = self.conflict {
            return Err(BuildError::Incompatible(why));
        }
        let mut params = self.params;
        if self.home_as_goal {
            let x = &params.phases[0].home.x;
            check_vec("the home position", x, params.goals.n())?;
            let mut points: Vec<Vec<f64>> = params.goals.iter().map(<[f64]>::to_vec).collect();
            points.push(x.clone());
            params.goals = Targets::new(params.goals.n(), &points)
                .map_err(|_| BuildError::Shape("the goals should be at least one finite point"))?;
        }
        if !self.plausible_set {
            let home = &params.phases[0].home.x;
            let farthest = params
                .goals
                .iter()
                .filter(|g| g.len() == home.len())
                .map(|g| crate::distance(g, home))
                .fold(1.0, f64::max);
            params.plausible_distance = 1000.0 * farthest;
        }
        params.check()?;
        // Every phase's fresh LLM must start; checked here so that a phase change cannot fail.
        for ph in &params.phases {
            Llm::new(params.estimate.held_llm(), &ph.home.x, &ph.home.q)?;
            if let Some(mem) = params.estimate.memory() {
                Memory::new(*mem, &ph.home.x, &ph.home.q)?;
            }
        }
        if let Some(llm) = &self.start_llm {
            let Some(own) = params.estimate.llm() else {
                return Err(BuildError::Incompatible(
                    "a start LLM needs the LLM, not the sample memory",
                ));
            };
            if llm.params() != own || llm.n() != params.n() || llm.m() != params.m() {
                return Err(BuildError::Incompatible(
                    "the LLM to start from should have the builder's LLM parameters and dimensions",
                ));
            }
        }
        GoalBabbler::start(params, self.start_llm, self.seed, self.repetition)
    }
}
