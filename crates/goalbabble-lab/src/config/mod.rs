//! Run configuration: TOML as plain data ([`RawConfig`]), merged over an embedded preset and
//! `--set` overrides (`layers`), then checked once into a [`Config`] (linfa's `ParamGuard`
//! pattern). Errors name the field, the value and what was expected, and where the user wrote it.
//! The reference is the repository's `docs/config.md`.

mod body;
mod layers;
mod presets;
mod targets;

pub use body::{
    body_preset, body_spec, robot_body, robot_spec, task_names, with_learned_axes, BodySpec, RawBody, RawRobot,
    TaskAxis, PERTURBATION_KEYS,
};
pub use layers::{apply_overrides, migrate_oarbf, parse, parse_file, preset_toml, Parsed};
pub use presets::{preset, Preset, PRESETS};
pub use targets::{Fill, RawTargets, TargetSource};

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use goalbabble::body::{JointLimits, Workspace};
use goalbabble::explore::{ExploreParams, PathLength};
use goalbabble::goal::{ChoiceRule, CompetenceParams, InterestParams, SelectorParams};
use goalbabble::learner::{LlmParams, MemoryParams, NeuronInit, OarbfParams};
use goalbabble::rng::{stream, Stream};
use goalbabble::{GuardParams, ParamError};

/// Errors of reading and checking a config.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// TOML syntax, an unknown key, or a value of the wrong type.
    #[error("config: {0}")]
    Parse(String),
    /// A value out of its range, or inconsistent with another.
    #[error("config: {0}")]
    Invalid(String),
    /// No preset of that name.
    #[error("unknown preset {name:?}; the presets are: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A `--robot` spec that names no robot or model.
    #[error("{0}")]
    Robot(String),
    /// A `--set` override that is not `key=value`.
    #[error("--set {0:?} should be key=value, e.g. llm.eta=0.5")]
    Override(String),
    /// A parameter out of its range (the learning core's own check).
    #[error("config: {0}")]
    Param(ParamError),
    /// A file named in the config could not be read.
    #[error("config: {field}: {message}")]
    File {
        /// The field naming the file.
        field: String,
        /// What went wrong.
        message: String,
    },
}

impl From<ParamError> for ConfigError {
    fn from(e: ParamError) -> Self {
        ConfigError::Param(e)
    }
}

pub(crate) fn invalid<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError::Invalid(msg.into()))
}

/// A number for every joint, or an array with one per joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, expecting = "a number, or an array with one number per joint")]
pub enum PerJoint {
    /// The same value for every joint.
    One(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `m` joints; `field` names it in the error.
    pub fn expand(&self, m: usize, field: &str) -> Result<Vec<f64>, ConfigError> {
        let v = match self {
            PerJoint::One(x) => vec![*x; m],
            PerJoint::Each(v) if v.len() == m => v.clone(),
            PerJoint::Each(v) => {
                return invalid(format!(
                    "{field} should have {m} values (one per joint), but has {}",
                    v.len()
                ))
            }
        };
        if let Some((j, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return invalid(format!("{field}[{j}] should be finite, but is {x}"));
        }
        Ok(v)
    }
}

/// The `[home]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHome {
    /// Home posture `q_home` (rad).
    pub q: PerJoint,
}

/// The `[explore]` table (docs/design.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawExplore {
    /// `σ` of the exploratory noise.
    pub sigma: f64,
    /// `σ_Δ` of its random walk.
    pub sigma_delta: f64,
    /// Intermediate targets per path `L`.
    pub path_steps: usize,
    /// When > 0: `L = ceil(distance / step_length)` instead of `path_steps`.
    pub step_length: f64,
    /// Probability of a home return after a goal trial.
    pub p_home: f64,
    /// Samples of a home return.
    pub home_steps: usize,
    /// Cap on `w_eff` (`inf`: none; written `"inf"` in JSON).
    #[serde(with = "goalbabble::nonfinite")]
    pub w_eff_cap: f64,
    /// Refused commands in a row after which the run stops.
    pub max_consecutive_refusals: usize,
    /// Perturb the last step of a path (at the goal) too; `false` makes the trial's error the
    /// estimate's own error at the goal.
    pub noise_at_goal: bool,
    /// Observed positions farther than this from the home's hand position (m) are refused like a
    /// non-finite reading; 0 (the default): 10 × the arm's reach.
    #[serde(default)]
    pub plausible_distance: f64,
    /// Probability of a noise-free probe trial, whose error is the goal's competence (0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub probe: f64,
    /// Competence-adaptive noise: a trial's noise is scaled by `clamp(ε_i / reference_error,
    /// 0.2, 1)` (in units of `scale`; 0: off; `ExploreParams::NOISE_FLOOR`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub reference_error: f64,
    /// No longer a setting (the floor is `ExploreParams::NOISE_FLOOR`): read only to accept
    /// configs that write that value.
    #[serde(default, skip_serializing)]
    pub noise_floor: Option<f64>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The `scale` key: the arm's size `S` in metres, or `"auto"` (half the largest side of its
/// workspace). Every length in `[llm]` and `[explore]` is in units of `S` (docs/config.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, expecting = "a size in metres, or \"auto\"")]
pub enum RawScale {
    /// A size in metres.
    Metres(f64),
    /// `"auto"`.
    Word(String),
}

impl Default for RawScale {
    fn default() -> Self {
        RawScale::Metres(1.0)
    }
}

fn is_metre(s: &RawScale) -> bool {
    *s == RawScale::Metres(1.0)
}

fn is_default_guard(g: &GuardParams) -> bool {
    *g == GuardParams::default()
}

/// The `[schedule]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSchedule {
    /// Number of epochs.
    pub epochs: usize,
    /// Executed samples per epoch `M`.
    pub samples_per_epoch: usize,
}

/// The `[selector]` table: how goals are chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSelector {
    /// Uniform random goals, never the same twice in a row (original goal babbling).
    Random {},
    /// The paper's interest measure (Sec. II-A).
    Interest {
        /// Sliding window `n` of trials per goal (even).
        #[serde(default = "default_window")]
        window: usize,
        /// `λ`: weight of RE against the forgetting factor.
        #[serde(default = "default_half")]
        lambda: f64,
        /// `γ`: weight of Prog against REg in the forgetting factor.
        #[serde(default = "default_half")]
        gamma: f64,
        /// Random trials every goal gets before the interest decides.
        #[serde(default = "default_min_trials")]
        min_trials: usize,
        /// `"max"`: the most interesting goal; `"proportional"`: drawn in proportion to interest.
        #[serde(default = "default_rule")]
        rule: ChoiceRule,
        /// Probability of a uniformly random goal instead of the interest's choice (0: the
        /// paper's rule).
        #[serde(default, skip_serializing_if = "is_zero")]
        p_random: f64,
        /// Add `x_home` to the goals (the paper's scheme).
        #[serde(default = "default_true")]
        include_home: bool,
    },
    /// Competence progress mixed with random choice (the paper's \[12\]).
    Competence {
        /// Window `ζ` of competences per goal.
        #[serde(default = "default_window")]
        window: usize,
        /// Probability of a uniformly random goal.
        #[serde(default = "default_p_random")]
        p_random: f64,
        /// Random trials every goal gets before the competence progress decides.
        #[serde(default = "default_min_trials")]
        min_trials: usize,
        /// Add `x_home` to the goals.
        #[serde(default)]
        include_home: bool,
    },
}

fn default_window() -> usize {
    12
}
fn default_half() -> f64 {
    0.5
}
fn default_min_trials() -> usize {
    1
}
fn default_rule() -> ChoiceRule {
    ChoiceRule::Max
}
fn default_true() -> bool {
    true
}
fn default_p_random() -> f64 {
    0.3
}

/// A whole config as written in TOML. Every field is required after merging over the base preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    /// The base preset this config was merged over (absent: the default, `planar10`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Name of the run (used for the default output folder).
    pub name: String,
    /// One line on what it runs.
    pub description: String,
    /// Seed of the learning run.
    pub seed: u64,
    /// Seed of the target sets.
    pub target_seed: u64,
    /// The robot's model (and, without `[robot]`, the simulated robot itself).
    pub body: RawBody,
    /// The simulated robot the samples come from when it is not the model (docs/design.md §2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RawRobot>,
    /// Where the inverse estimate starts: `"home"` (the paper's: one prototype at the home) or
    /// `"model"` (prototypes at the goals from the model's IK and Jacobian; docs/design.md §3).
    #[serde(default, skip_serializing_if = "Start::is_home")]
    pub start: Start,
    /// The home posture.
    pub home: RawHome,
    /// The LLM's parameters.
    pub llm: LlmParams,
    /// Exploration.
    pub explore: RawExplore,
    /// Epochs and samples.
    pub schedule: RawSchedule,
    /// Goal selection.
    pub selector: RawSelector,
    /// Training targets (the goals; validation set).
    pub train_targets: RawTargets,
    /// Held-out test targets.
    pub test_targets: RawTargets,
    /// The goals babbling aims at, when they are not the training targets (e.g. thousands of
    /// points all over a region, as explauto draws them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_targets: Option<RawTargets>,
    /// The sample memory that replaces the LLM (off by default; docs/design.md §15).
    #[serde(default, skip_serializing_if = "RawMemory::is_default")]
    pub memory: RawMemory,
    /// The associative network learning alongside the LLM (`kind = "none"` by default).
    #[serde(default)]
    pub oarbf: RawOarbf,
    /// Phases of associative goal babbling, each from its own home posture (none: one phase from
    /// `home.q` for `schedule.epochs`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase: Vec<RawPhase>,
    /// Online episodic mental replay (off by default).
    #[serde(default)]
    pub replay: RawReplay,
    /// The arm's size: the unit of every length in `[llm]` and `[explore]` (default 1 m).
    #[serde(default, skip_serializing_if = "is_metre")]
    pub scale: RawScale,
    /// The collapse guard (default: count collapses, do not recover).
    #[serde(default, skip_serializing_if = "is_default_guard")]
    pub guard: GuardParams,
    /// The paper's figures for this experiment, printed beside ours (informative only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperFigures>,
}

/// Where the inverse estimate starts (the config's `start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// One prototype at the home posture (the paper's).
    #[default]
    Home,
    /// Prototypes at the goals, from the model's IK and Jacobian
    /// ([`goalbabble::learner::llm_from_model`]).
    Model,
}

impl Start {
    fn is_home(&self) -> bool {
        *self == Start::Home
    }
}

/// The `[paper]` table: what the paper reports for the experiment a config reproduces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFigures {
    /// The paper's validation (training-target) RMSE (mm); `nan` for "not given" (to override a
    /// base preset's figure).
    #[serde(default, deserialize_with = "nan_is_none", skip_serializing_if = "Option::is_none")]
    pub validation_rmse_mm: Option<f64>,
    /// The paper's test RMSE (mm).
    #[serde(default, deserialize_with = "nan_is_none", skip_serializing_if = "Option::is_none")]
    pub test_rmse_mm: Option<f64>,
    /// Where in the paper, and under which conditions.
    #[serde(default)]
    pub note: String,
}

/// A number where NaN (or ±∞) means "not given".
fn nan_is_none<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.filter(|v| v.is_finite()))
}

/// The `[replay]` table: online episodic mental replay (docs/design.md §7). Missing fields take their
/// defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawReplay {
    /// Replay each epoch's samples at its end.
    pub enabled: bool,
    /// How many times each sample is replayed.
    pub passes: usize,
}

impl Default for RawReplay {
    fn default() -> Self {
        Self {
            enabled: false,
            passes: 1,
        }
    }
}

/// The `[memory]` table: the sample memory that replaces the LLM as the inverse estimate
/// (docs/design.md §15). Missing fields take their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawMemory {
    /// Learn a sample memory instead of the LLM.
    pub enabled: bool,
    /// Neighbours `k` of a query (1: explauto's nearest neighbour).
    pub neighbours: usize,
    /// Width `ρ` of the joint-space weights around the nearest sample's posture (rad).
    pub joint_width: f64,
    /// Ridge `λ` of the local fit (m; about the observation noise).
    pub ridge: f64,
    /// Gaussian exploration noise on every joint of a goal command (rad).
    pub sigma: f64,
    /// Edge of the neighbour search's grid cells (m; speed only).
    pub cell: f64,
}

impl Default for RawMemory {
    fn default() -> Self {
        let p = MemoryParams::default();
        Self {
            enabled: false,
            neighbours: p.neighbours,
            joint_width: p.joint_width,
            ridge: p.ridge,
            sigma: p.sigma,
            cell: p.cell,
        }
    }
}

impl RawMemory {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// Most epochs a run may have.
pub const MAX_EPOCHS: usize = 10_000_000;
/// Most samples an epoch may have (the learning core's limit).
pub use goalbabble::babbler::MAX_SAMPLES_PER_EPOCH;

/// The `[oarbf]` table: which OARBF learns alongside the LLM (docs/design.md §6, §14), by its
/// `kind`; without the table (or with `kind = "none"`), none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawOarbf {
    /// No OARBF.
    None {},
    /// The paper's network (eqs. 8–10): a neuron with every LLM prototype, the LLM's `η`.
    Paper {
        /// `β_x` of the activations in normalised units (`β_q = (n/m) β_x`).
        #[serde(default = "default_beta_x")]
        beta_x: f64,
        /// Output weights of a new neuron: `"copy_nearest"` (the paper's rule) or `"sample"`.
        #[serde(default = "default_init")]
        init: NeuronInit,
        /// How its inputs are normalised and its epochs validated.
        #[serde(flatten)]
        common: OarbfCommon,
    },
    /// goalbabble's network: own growth, local linear outputs, moving centres, Newton queries.
    Goalbabble {
        /// The size budget (absent: no limit).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_neurons: Option<usize>,
        /// How its inputs are normalised and its epochs validated.
        #[serde(flatten)]
        common: OarbfCommon,
    },
}

impl Default for RawOarbf {
    fn default() -> Self {
        RawOarbf::None {}
    }
}

impl RawOarbf {
    fn is_none(&self) -> bool {
        *self == RawOarbf::None {}
    }
}

fn default_beta_x() -> f64 {
    5.0
}

fn default_init() -> NeuronInit {
    NeuronInit::CopyNearest
}

/// The `[oarbf]` settings both networks have: the normalisation of their inputs and the cost of
/// validating them every epoch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OarbfCommon {
    /// The task bounds for the normalisation: the box around all targets and home positions,
    /// widened by this much on every side (m).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// The joint bounds for the normalisation: absent, the joint limits (docs/design.md §6); a
    /// value, the box around every phase's home posture widened by this much (rad), within the
    /// limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_margin: Option<f64>,
    /// The validation of every epoch queries the OARBF from every home on at most this many
    /// training targets, evenly spaced (the final evaluation queries them all).
    #[serde(default = "default_epoch_targets")]
    pub epoch_targets: usize,
}

fn default_margin() -> f64 {
    0.1
}

fn default_epoch_targets() -> usize {
    16
}

/// A `[[phase]]` of associative goal babbling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPhase {
    /// The home posture of this phase (rad).
    pub q_home: PerJoint,
    /// Epochs of this phase.
    pub epochs: usize,
    /// Start a fresh LLM at this phase's home (so that its new prototypes, and with them the
    /// OARBF's neurons, cover the new solution branch); ignored for the first phase.
    #[serde(default = "default_true")]
    pub restart_llm: bool,
    /// With `restart_llm`, start a fresh goal selector too (docs/design.md §14); default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub restart_selector: bool,
}

/// A checked phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// Home posture.
    pub q_home: Vec<f64>,
    /// Epochs.
    pub epochs: usize,
    /// Fresh LLM at the phase's start.
    pub restart_llm: bool,
    /// Fresh goal selector with the fresh LLM.
    pub restart_selector: bool,
}

/// The checked `[oarbf]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct OarbfConfig {
    /// Which network (the paper's `η` is the LLM's).
    pub params: OarbfParams,
    /// Margin of the task bounds (m).
    pub margin: f64,
    /// Margin of the joint bounds around the home postures (rad); `None`: the joint limits.
    pub joint_margin: Option<f64>,
    /// Most training targets of each epoch's feedback validation.
    pub epoch_targets: usize,
}

/// How the consistency of associative goal babbling's solutions is judged (docs/design.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchRule {
    /// Planar arms: the sign of the curvature.
    Curvature,
    /// Other arms: the nearer of the phases' own LLM solutions.
    PhaseSolutions,
}

/// A checked config: every value in range, every size consistent with the body. Everything a run
/// reads is here; [`Config::raw`] is kept only to write it into the result files.
#[derive(Debug, Clone)]
pub struct Config {
    /// The config as written (after merging): the manifest in `summary.json` and the checkpoint.
    pub raw: RawConfig,
    /// Run name (the default output folder).
    pub name: String,
    /// Learning seed.
    pub seed: u64,
    /// Seed of the target sets.
    pub target_seed: u64,
    /// The body.
    pub body: BodySpec,
    /// The simulated robot when it is not the model (`[robot]`); its dimensions are the model's.
    pub robot: Option<BodySpec>,
    /// Where the inverse estimate starts.
    pub start: Start,
    /// `q_home`.
    pub q_home: Vec<f64>,
    /// LLM hyperparameters.
    pub llm: LlmParams,
    /// Exploration parameters.
    pub explore: ExploreParams,
    /// Number of epochs.
    pub epochs: usize,
    /// Samples per epoch.
    pub samples_per_epoch: usize,
    /// Goal selection.
    pub selector: SelectorParams,
    /// Whether `x_home` is one of the goals (besides the training targets).
    pub home_goal: bool,
    /// Training targets.
    pub train: TargetSource,
    /// Test targets.
    pub test: TargetSource,
    /// The goals, when they are not the training targets.
    pub goals: Option<TargetSource>,
    /// The sample memory, when it replaces the LLM.
    pub memory: Option<MemoryParams>,
    /// The OARBF, when enabled.
    pub oarbf: Option<OarbfConfig>,
    /// How the OARBF's solutions are judged consistent.
    pub branch: BranchRule,
    /// The phases (at least one; the first starts from `q_home`).
    pub phases: Vec<Phase>,
    /// Replay passes at the end of every epoch (0: no replay).
    pub replay_passes: usize,
    /// The paper's figures for this experiment, printed beside ours.
    pub paper: Option<PaperFigures>,
    /// What the layering of the config did that its author should know (see [`Parsed::notes`]).
    pub notes: Vec<String>,
    /// Observed positions farther than this from home are refused (m).
    pub plausible_distance: f64,
    /// The arm's workspace, estimated from its model.
    pub workspace: Workspace,
    /// The arm's size `S` (m): the unit of the lengths of `[llm]` and `[explore]`.
    pub scale: f64,
    /// The collapse guard.
    pub guard: GuardParams,
}

/// Checks a posture against the joint limits, with a hint when it looks like degrees; notes
/// values of more than half a turn that are within wide limits.
pub(crate) fn check_posture(
    field: &str,
    q: &[f64],
    limits: &JointLimits,
    notes: &mut Vec<String>,
) -> Result<(), ConfigError> {
    let (lo, hi) = (limits.min(), limits.max());
    if let Some(j) = (0..q.len()).find(|&j| !(lo[j]..=hi[j]).contains(&q[j])) {
        let radians: Vec<f64> = q.iter().map(|v| v.to_radians()).collect();
        let hint = if limits.contains(&radians) {
            format!(
                "; in degrees? ({}° = {:.4} rad; goalbabble takes radians)",
                q[j],
                q[j].to_radians()
            )
        } else {
            String::new()
        };
        return invalid(format!(
            "{field}[{j}] should be within the joint limits [{}, {}], but is {}{hint}",
            lo[j], hi[j], q[j]
        ));
    }
    if let Some(j) = (0..q.len()).find(|&j| q[j].abs() > std::f64::consts::PI) {
        notes.push(format!(
            "{field}[{j}] = {} rad is more than half a turn: if it is in degrees, write {:.4} (radians)",
            q[j],
            q[j].to_radians()
        ));
    }
    Ok(())
}

/// `text` for an error message: debug-quoted, cut to 200 characters.
pub(crate) fn shorten(text: &str) -> String {
    const MAX: usize = 200;
    if text.chars().count() <= MAX {
        return format!("{text:?}");
    }
    let cut: String = text.chars().take(MAX).collect();
    format!("{cut:?}… ({} characters)", text.chars().count())
}

pub(crate) fn check_nonneg(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        invalid(format!("{field} should be finite and >= 0, but is {v}"))
    }
}

pub(crate) fn check_pos(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        invalid(format!("{field} should be finite and > 0, but is {v}"))
    }
}

impl RawConfig {
    /// Checks every field into a [`Config`]. `base_dir` resolves relative file names (the config
    /// file's folder). Reads CSV target files; nothing else.
    pub fn check(self, base_dir: &Path) -> Result<Config, ConfigError> {
        let name = &self.name;
        let plain = Path::new(name).components().count() == 1
            && matches!(
                Path::new(name).components().next(),
                Some(std::path::Component::Normal(_))
            )
            && !name.contains(['/', '\\', '\0']);
        if !plain {
            return invalid(format!(
                "name should be a plain folder name (results go to results/NAME), but is {name:?}"
            ));
        }
        let body = self.body.build(base_dir)?;
        let robot = match &self.robot {
            Some(r) => {
                let robot = r.build(&self.body, base_dir)?;
                let (m, n) = (body.model.m(), body.model.n());
                if robot.model.m() != m || robot.model.n() != n {
                    return invalid(format!(
                        "robot.body has m = {} joints and n = {} task dimensions, but the model ([body]) has m = {m}, n = {n}",
                        robot.model.m(),
                        robot.model.n()
                    ));
                }
                Some(robot)
            }
            None => None,
        };
        let m = body.model.m();
        let mut notes = Vec::new();
        let q_home = self.home.q.expand(m, "home.q")?;
        check_posture("home.q", &q_home, body.model.limits(), &mut notes)?;
        let workspace = Workspace::estimate(
            body.model.as_ref(),
            2000,
            &mut stream(self.target_seed, 1, Stream::Targets),
        );
        let scale = match &self.scale {
            RawScale::Metres(s) => {
                check_pos("scale", *s)?;
                *s
            }
            RawScale::Word(w) if w == "auto" => workspace.size(),
            RawScale::Word(w) => return invalid(format!("scale should be a size in metres or \"auto\", but is {w:?}")),
        };
        self.llm.check().map_err(|e| ConfigError::Invalid(e.to_string()))?;
        self.guard.check()?;
        let e = &self.explore;
        if e.path_steps == 0 {
            return invalid("explore.path_steps should be >= 1, but is 0");
        }
        check_nonneg("explore.step_length", e.step_length)?;
        if e.w_eff_cap.is_nan() || e.w_eff_cap <= 0.0 {
            return invalid(format!(
                "explore.w_eff_cap should be > 0 (inf for no cap), but is {}",
                e.w_eff_cap
            ));
        }
        let explore = ExploreParams {
            sigma: e.sigma,
            sigma_delta: e.sigma_delta,
            path: if e.step_length > 0.0 {
                PathLength::StepLength(e.step_length)
            } else {
                PathLength::Fixed(e.path_steps)
            },
            p_home: e.p_home,
            home_steps: e.home_steps,
            w_eff_cap: if e.w_eff_cap.is_finite() {
                Some(e.w_eff_cap)
            } else {
                None
            },
            max_consecutive_refusals: e.max_consecutive_refusals,
            noise_at_goal: e.noise_at_goal,
            probe: e.probe,
            reference_error: e.reference_error,
        };
        if let Some(f) = e.noise_floor.filter(|f| *f != ExploreParams::NOISE_FLOOR) {
            return invalid(format!(
                "explore.noise_floor = {f} is no longer a setting: competence-adaptive noise never goes below {} of the full noise (docs/design.md §12); remove the line",
                ExploreParams::NOISE_FLOOR
            ));
        }
        explore.check()?;
        let explore = explore.scaled(scale);
        check_nonneg("explore.plausible_distance", e.plausible_distance)?;
        let plausible_distance = if e.plausible_distance > 0.0 {
            e.plausible_distance
        } else {
            10.0 * workspace.reach.max(0.1)
        };
        if !(1..=MAX_EPOCHS).contains(&self.schedule.epochs) {
            return invalid(format!(
                "schedule.epochs should be between 1 and {MAX_EPOCHS}, but is {}",
                self.schedule.epochs
            ));
        }
        if !(1..=MAX_SAMPLES_PER_EPOCH).contains(&self.schedule.samples_per_epoch) {
            return invalid(format!(
                "schedule.samples_per_epoch should be between 1 and {MAX_SAMPLES_PER_EPOCH}, but is {}",
                self.schedule.samples_per_epoch
            ));
        }
        let (selector, home_goal) = match self.selector {
            RawSelector::Random {} => (SelectorParams::Random, false),
            RawSelector::Interest {
                window,
                lambda,
                gamma,
                min_trials,
                rule,
                p_random,
                include_home,
            } => (
                SelectorParams::Interest(InterestParams {
                    window,
                    lambda,
                    gamma,
                    min_trials,
                    rule,
                    p_random,
                }),
                include_home,
            ),
            RawSelector::Competence {
                window,
                p_random,
                min_trials,
                include_home,
            } => (
                SelectorParams::Competence(CompetenceParams {
                    window,
                    p_random,
                    min_trials,
                }),
                include_home,
            ),
        };
        selector.check()?;
        let train = self
            .train_targets
            .check("train_targets", body.model.as_ref(), &workspace, base_dir)?;
        let test = self
            .test_targets
            .check("test_targets", body.model.as_ref(), &workspace, base_dir)?;
        let goals = match &self.goal_targets {
            Some(g) => Some(g.check("goal_targets", body.model.as_ref(), &workspace, base_dir)?),
            None => None,
        };
        let mm = &self.memory;
        let memory = if mm.enabled {
            let params = MemoryParams {
                neighbours: mm.neighbours,
                joint_width: mm.joint_width,
                ridge: mm.ridge,
                sigma: mm.sigma,
                cell: mm.cell,
            };
            params.check().map_err(|e| ConfigError::Invalid(e.to_string()))?;
            if !self.oarbf.is_none() || self.replay.enabled || self.guard.recover {
                return invalid(
                    "memory.enabled: the memory replaces the LLM and keeps every sample; \
                     [oarbf], replay.enabled and guard.recover should be off with it",
                );
            }
            Some(params)
        } else {
            None
        };
        let oarbf = match &self.oarbf {
            RawOarbf::None {} => None,
            RawOarbf::Paper { beta_x, init, common } => {
                Some((OarbfParams::paper(self.llm.eta, *beta_x, *init), common))
            }
            RawOarbf::Goalbabble { max_neurons, common } => Some((OarbfParams::goalbabble(*max_neurons), common)),
        };
        let oarbf = match oarbf {
            None => None,
            Some((params, c)) => {
                params.check().map_err(|e| ConfigError::Invalid(e.to_string()))?;
                if c.epoch_targets == 0 {
                    return invalid("oarbf.epoch_targets should be at least 1, but is 0");
                }
                check_nonneg("oarbf.margin", c.margin)?;
                if let Some(jm) = c.joint_margin {
                    check_pos("oarbf.joint_margin", jm)?;
                }
                Some(OarbfConfig {
                    params,
                    margin: c.margin,
                    joint_margin: c.joint_margin,
                    epoch_targets: c.epoch_targets,
                })
            }
        };
        let phases = if self.phase.is_empty() {
            vec![Phase {
                q_home: q_home.clone(),
                epochs: self.schedule.epochs,
                restart_llm: false,
                restart_selector: false,
            }]
        } else {
            let mut phases = Vec::new();
            for (k, ph) in self.phase.iter().enumerate() {
                let field = format!("phase[{k}].q_home");
                let q = ph.q_home.expand(m, &field)?;
                if k > 0 {
                    check_posture(&field, &q, body.model.limits(), &mut notes)?;
                }
                if !(1..=MAX_EPOCHS).contains(&ph.epochs) {
                    return invalid(format!(
                        "phase[{k}].epochs should be between 1 and {MAX_EPOCHS}, but is {}",
                        ph.epochs
                    ));
                }
                phases.push(Phase {
                    q_home: q,
                    epochs: ph.epochs,
                    restart_llm: k > 0 && ph.restart_llm,
                    restart_selector: k > 0 && ph.restart_llm && ph.restart_selector,
                });
            }
            let total: usize = phases.iter().map(|p| p.epochs).fold(0, usize::saturating_add);
            if total != self.schedule.epochs {
                return invalid(format!(
                    "schedule.epochs should be the phases' total ({total}), but is {}",
                    self.schedule.epochs
                ));
            }
            if phases[0].q_home != q_home {
                return invalid("phase[0].q_home should equal home.q (the run starts at home)");
            }
            phases
        };
        if self.replay.enabled && (self.replay.passes == 0 || self.replay.passes > 1000) {
            return invalid(format!(
                "replay.passes should be between 1 and 1000, but is {}",
                self.replay.passes
            ));
        }
        let replay_passes = if self.replay.enabled { self.replay.passes } else { 0 };
        let branch = match self.body {
            RawBody::Planar { .. } => BranchRule::Curvature,
            _ => BranchRule::PhaseSolutions,
        };
        Ok(Config {
            name: self.name.clone(),
            seed: self.seed,
            target_seed: self.target_seed,
            paper: self.paper.clone(),
            notes,
            plausible_distance,
            workspace,
            replay_passes,
            oarbf,
            branch,
            phases,
            body,
            robot,
            start: self.start,
            q_home,
            llm: self.llm.scaled(scale),
            explore,
            scale,
            guard: self.guard,
            epochs: self.schedule.epochs,
            samples_per_epoch: self.schedule.samples_per_epoch,
            selector,
            home_goal,
            train,
            test,
            goals,
            memory,
            raw: self,
        })
    }
}

/// Reads the config file at `path` (or the preset alone), applies overrides and checks it.
/// The one function that does I/O for configs.
pub fn load(path: Option<&Path>, base_preset: Option<&str>, overrides: &[String]) -> Result<Config, ConfigError> {
    let (text, dir) = match path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| ConfigError::File {
                field: "config".into(),
                message: format!("cannot read {}: {e}", p.display()),
            })?;
            (Some(text), p.parent().map(Path::to_path_buf).unwrap_or_default())
        }
        None => (None, PathBuf::from(".")),
    };
    let name = path.map(|p| p.display().to_string()).unwrap_or_default();
    check_source(
        text.as_deref().map(|t| (t, name.as_str())),
        &dir,
        base_preset,
        overrides,
    )
}

/// Parses and checks a config from a file's `(text, name)` (or the preset alone): the errors of
/// the check name where the offending field was written, as the parser's do.
pub fn check_source(
    file: Option<(&str, &str)>,
    dir: &Path,
    base_preset: Option<&str>,
    overrides: &[String],
) -> Result<Config, ConfigError> {
    let parsed = parse_file(file, base_preset, overrides)?;
    let preset = parsed.raw.preset.clone().unwrap_or_default();
    let notes = parsed.notes;
    let mut cfg = parsed.raw.check(dir).map_err(|e| locate(e, file, overrides, &preset))?;
    cfg.notes.splice(0..0, notes);
    Ok(cfg)
}

/// A check error with where its field was written, when its message starts with the field.
fn locate(e: ConfigError, file: Option<(&str, &str)>, overrides: &[String], preset: &str) -> ConfigError {
    let message = match &e {
        ConfigError::Invalid(m) => m.clone(),
        ConfigError::Param(p) => p.to_string(),
        _ => return e,
    };
    let field: String = message
        .split([' ', ':'])
        .next()
        .unwrap_or("")
        .chars()
        .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'))
        .collect();
    if field.is_empty() || !field.contains('.') {
        return e;
    }
    let at = layers::Origin::find(file, overrides, preset, &field, "");
    ConfigError::Invalid(at.describe("", &message))
}

#[cfg(test)]
mod tests {
    use super::*;
    use goalbabble::goal::Region;

    fn err(text: &str) -> String {
        match parse(Some(text), None, &[]).and_then(|r| r.check(Path::new("."))) {
            Ok(_) => panic!("config should have been rejected:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    /// Every dotted key path of a table (array elements by index).
    fn paths(t: &toml::Table, prefix: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let p = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(sub) => paths(sub, &p, out),
                toml::Value::Array(items) if items.iter().all(|i| i.is_table()) && !items.is_empty() => {
                    for (j, item) in items.iter().enumerate() {
                        if let toml::Value::Table(sub) = item {
                            paths(sub, &format!("{p}.{j}"), out);
                        }
                    }
                }
                _ => out.push(p),
            }
        }
    }

    #[test]
    fn config_preset_prints_every_field() {
        for p in PRESETS {
            let printed: toml::Table = preset_toml(p.name).unwrap().parse().unwrap();
            let full = toml::Table::try_from(parse(None, Some(p.name), &[]).unwrap()).unwrap();
            let (mut want, mut got) = (Vec::new(), Vec::new());
            paths(&full, "", &mut want);
            paths(&printed, "", &mut got);
            for w in want.iter().filter(|w| *w != "preset") {
                assert!(got.contains(w), "`config --preset {}` leaves out {w}", p.name);
            }
            // And it reads back as the same config.
            let again = parse(Some(&preset_toml(p.name).unwrap()), None, &[]).unwrap();
            let mut want_raw = parse(None, Some(p.name), &[]).unwrap();
            want_raw.preset = again.preset.clone();
            assert_eq!(again, want_raw, "{}", p.name);
        }
    }

    #[test]
    fn layering_keeps_what_the_new_variant_has_and_says_so() {
        // A URDF body over Baxter's keeps its observation noise, and says so.
        let file = "preset = \"baxter\"\n[body]\nkind = \"urdf\"\npath = \"arm.urdf\"\nend_link = \"tool0\"\n";
        let parsed = parse_file(Some((file, "mine.toml")), None, &[]).unwrap();
        match &parsed.raw.body {
            RawBody::Urdf { noise_sigma, .. } => assert_eq!(*noise_sigma, 0.0025),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            parsed.notes,
            vec!["body.kind changes from \"baxter_left\" to \"urdf\": kept noise_sigma = 0.0025 from the base"]
        );
        // The paper's figures belong to the preset, not to a user's arm.
        assert!(parsed.raw.paper.is_none());
        assert!(parse(None, Some("baxter"), &[]).unwrap().paper.is_some());
        assert!(parse(
            Some("preset = \"baxter\"\n[paper]\nvalidation_rmse_mm = 1.0\n"),
            None,
            &[]
        )
        .unwrap()
        .paper
        .is_some());
        // --set of another kind drops the fields the new variant does not have.
        let p = parse_file(None, Some("planar10-interest"), &["selector.kind=\"random\"".into()]).unwrap();
        assert_eq!(p.raw.selector, RawSelector::Random {});
        // Unknown keys are errors in every table, and name the line of the user's file.
        let e = parse_file(
            Some(("[selector]\nkind = \"random\"\nwindwo = 12\n", "a.toml")),
            None,
            &[],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("a.toml, line 3, column 1: selector: unknown field `windwo`"),
            "{e}"
        );
        let e = parse_file(Some(("name = \"x\"\n\n[llm]\neta = \"fast\"\n", "b.toml")), None, &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("b.toml, line 4, column 1: llm.eta: invalid type: string \"fast\""),
            "{e}"
        );
        let e = check_source(
            Some(("[explore]\n\np_home = 1.5\n", "c.toml")),
            Path::new("."),
            None,
            &[],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("c.toml, line 3, column 1: explore.p_home should be in [0, 1], but is 1.5"),
            "{e}"
        );
        let e = check_source(None, Path::new("."), None, &["llm.eta=-1".into()])
            .unwrap_err()
            .to_string();
        assert!(e.ends_with("(from --set llm.eta=-1)"), "{e}");
        let e = parse(None, None, &["preset=\"nonexistent\"".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("use --preset NAME"), "{e}");
        assert!(parse(Some("preset = \"nonexistent\"\n"), None, &[]).is_err());
        // Lengths without a scale over planar10 (whose scale is "auto"): a note says in what unit.
        let notes = |text: &str, ov: &[String]| parse_file(Some((text, "old.toml")), None, ov).unwrap().notes;
        let n = notes("[llm]\nradius = 0.05\n", &[]);
        assert!(
            n.iter()
                .any(|m| m.starts_with("scale = \"auto\" comes from the preset planar10")),
            "{n:?}"
        );
        assert!(notes("scale = 1.0\n[llm]\nradius = 0.05\n", &[]).is_empty());
        assert!(notes("[llm]\nradius = 0.05\n", &["scale=1.0".into()]).is_empty());
        assert!(notes("preset = \"planar10-paper\"\n[llm]\nradius = 0.05\n", &[]).is_empty());
        assert!(notes("[llm]\neta = 0.5\n", &[]).is_empty());
    }

    #[test]
    fn presets_parse_and_check() {
        for p in PRESETS {
            let raw = parse(None, Some(p.name), &[]).unwrap();
            assert_eq!(raw.name, p.name);
            raw.check(Path::new(".")).unwrap();
        }
        assert!(matches!(preset("nope"), Err(ConfigError::UnknownPreset { .. })));
    }

    #[test]
    fn a_partial_file_takes_the_rest_from_the_preset() {
        let raw = parse(Some("[llm]\neta = 0.5\n"), None, &[]).unwrap();
        assert_eq!(raw.llm.eta, 0.5);
        assert_eq!(raw.llm.radius, 0.1);
        assert_eq!(raw.name, "planar10");
        let raw = parse(Some("preset = \"explauto50\"\nseed = 3\n"), None, &[]).unwrap();
        assert_eq!(raw.seed, 3);
        assert!(matches!(raw.body, RawBody::Planar { joints: 50, .. }));
    }

    #[test]
    fn overrides_reach_into_arrays_of_tables() {
        let ov = vec![
            "phase.1.epochs=3".to_string(),
            "phase.0.epochs=4".into(),
            "schedule.epochs=7".into(),
        ];
        let raw = parse(None, Some("planar10-agb"), &ov).unwrap();
        assert_eq!((raw.phase[0].epochs, raw.phase[1].epochs), (4, 3));
        let bad = |k: &str| {
            parse(None, Some("planar10-agb"), &[k.to_string()])
                .unwrap_err()
                .to_string()
        };
        assert!(bad("phase.2.epochs=1").contains("phase has 2 elements, so index 2 is out of range"));
        assert!(bad("phase.x.epochs=1").contains("should be an index"));
    }

    #[test]
    fn overrides_set_any_field() {
        let ov = vec![
            "llm.eta=0.25".to_string(),
            "schedule.epochs=7".into(),
            "test_targets.region.r_max=0.8".into(),
            "name=quick".into(),
        ];
        let raw = parse(None, None, &ov).unwrap();
        assert_eq!(raw.llm.eta, 0.25);
        assert_eq!(raw.schedule.epochs, 7);
        assert_eq!(raw.name, "quick");
        match raw.test_targets {
            RawTargets::Random {
                region: Region::Annulus { r_max, .. },
                ..
            } => assert_eq!(r_max, 0.8),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            parse(None, None, &["llm.eta".into()]),
            Err(ConfigError::Override(_))
        ));
        assert!(parse(None, None, &["llm.bogus=1".into()])
            .unwrap_err()
            .to_string()
            .contains("unknown field `bogus`"));
    }

    #[test]
    fn a_changed_variant_replaces_the_table() {
        let raw = parse(
            Some("[train_targets]\nkind = \"list\"\npoints = [[0.0, 0.6]]\nreachable_only = false\n"),
            None,
            &[],
        )
        .unwrap();
        assert_eq!(
            raw.train_targets,
            RawTargets::List {
                points: vec![vec![0.0, 0.6]],
                reachable_only: false
            }
        );
    }

    #[test]
    fn errors_name_the_field_the_value_and_the_expectation() {
        assert!(err("[llm]\nradius = -0.1\n").contains("llm.radius should be finite and > 0, but is -0.1"));
        assert!(err("[llm]\neta = nan\n").contains("llm.eta should be finite and > 0, but is NaN"));
        assert!(err("[llm]\nspeed = 1\n").contains("unknown field `speed`"));
        assert!(err("[oarbf]\nkind = \"paper\"\nbeta_x = -1.0\n")
            .contains("oarbf.beta_x should be finite and > 0, but is -1"));
        assert!(err("[selector]\nkind = \"interest\"\np_random = 1.5\n")
            .contains("selector.p_random should be in [0, 1], but is 1.5"));
        assert!(err("[oarbf]\nkind = \"paper\"\njoint_margin = 0.0\n")
            .contains("oarbf.joint_margin should be finite and > 0, but is 0"));
        assert!(err("[oarbf]\nkind = \"goalbabble\"\nmax_neurons = 0\n")
            .contains("oarbf.max_neurons should be at least 1, but is 0"));
        assert!(err("[oarbf]\nkind = \"goalbabble\"\nepoch_targets = 0\n")
            .contains("oarbf.epoch_targets should be at least 1, but is 0"));
        // A setting of the other network, or one that is not a setting, is named.
        assert!(err("[oarbf]\nkind = \"goalbabble\"\nbeta_x = 5.0\n").contains("unknown field `beta_x`"));
        assert!(err("[oarbf]\nkind = \"paper\"\nmax_neurons = 5\n").contains("unknown field `max_neurons`"));
        assert!(err("[oarbf]\nkind = \"rls\"\n").contains("unknown variant `rls`"));
        assert!(err("[replay]\nenabled = true\npasses = 0\n")
            .contains("replay.passes should be between 1 and 1000, but is 0"));
        assert!(err("[[phase]]\nq_home = 0.0\nepochs = 500\n").contains("phase[0].q_home should equal home.q"));
        assert!(err("[replay]\nspeed = 1\n").contains("unknown field `speed`"));
        let demo = |extra: &str| format!("[train_targets]\nkind = \"demonstration\"\nreachable_only = true\n{extra}\n");
        let one = "postures = [[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]]";
        let two = "postures = [[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0], [0.5,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]]";
        assert!(err(&demo(&format!("fill = \"grid\"\n{one}"))).contains("span no volume"));
        assert!(err(&demo(&format!("fill = \"random\"\ncount = 0\n{two}")))
            .contains("train_targets.count should be between 1 and 1000000, but is 0"));
        assert!(err(&demo(&format!("fill = \"grid\"\nspacing = -1.0\n{two}")))
            .contains("train_targets.spacing should be finite and > 0"));
        assert!(err(&demo("fill = \"random\"\npostures = [[0.0]]"))
            .contains("train_targets.postures[0]: the command has 1 joint values, but the body has 10 joints"));
        assert!(
            err("[body]\nkind = \"urdf\"\npath = \"nope.urdf\"\nend_link = \"tip\"\n")
                .contains("body.path: cannot read")
        );
        assert!(err("[explore]\np_home = 1.5\n").contains("explore.p_home should be in [0, 1], but is 1.5"));
        assert!(err("[home]\nq = [0.0, 0.0]\n").contains("home.q should have 10 values (one per joint), but has 2"));
        assert!(err("[home]\nq = 2.0\n").contains("home.q[0] should be within the joint limits"));
        assert!(err("[schedule]\nepochs = 0\n").contains("schedule.epochs should be between 1 and 10000000, but is 0"));
        assert!(
            err("[train_targets]\nkind = \"list\"\npoints = [[0.1, 0.2, 0.3]]\nreachable_only = true\n")
                .contains("train_targets point 0 should have 2 coordinates (the body's task space), but has 3")
        );
        assert!(
            err("[train_targets]\nkind = \"list\"\npoints = []\nreachable_only = true\n")
                .contains("train_targets is empty")
        );
        assert!(err("[train_targets]\nkind = \"sphere\"\n").contains("unknown variant `sphere`"));
        assert!(err("[body]\njoint_min = [0.0]\n").contains("body.joint_min should have 10 values"));
        assert!(err("[body]\nlink_length = -1.0\n").contains("body.link_length[0] should be > 0, but is -1"));
        assert!(err("[test_targets.region]\nr_min = 0.95\n")
            .contains("test_targets.region.r_max should be > r_min (0.95), but is 0.9"));
        assert!(err("[llm\n").contains("config file"));
        assert!(
            err("[train_targets]\nkind = \"csv\"\npath = \"does/not/exist.csv\"\nreachable_only = true\n")
                .contains("train_targets.path")
        );
    }
}
