//! Run configuration: TOML as plain data ([`RawConfig`]), merged over an embedded preset and
//! `--set` overrides (`layers`), then checked once into a [`Config`] (linfa's `ParamGuard`
//! pattern). Errors name the field, the value and what was expected, and where the user wrote it.
//! The reference is the repository's `docs/config.md`.

mod body;
mod explore;
mod layers;
mod oarbf;
mod presets;
mod reference;
mod selector;
mod targets;
#[cfg(test)]
mod tests;

pub use body::{
    body_preset, body_spec, robot_body, robot_spec, task_names, with_learned_axes, BodySpec, RawBody, RawRobot,
    TaskAxis, PERTURBATION_KEYS,
};
pub use explore::RawExplore;
pub use layers::{apply_overrides, migrate_oarbf, parse, parse_file, preset_toml, Parsed};
pub use oarbf::{OarbfCommon, OarbfConfig, RawOarbf};
pub use presets::{preset, rename_note, Preset, PRESETS, RENAMED, REUSED};
pub use reference::reference;
pub use selector::RawSelector;
pub use targets::{Fill, RawTargets, TargetSource};

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use goalbabble::body::{JointLimits, Workspace};
use goalbabble::explore::ExploreParams;
use goalbabble::goal::SelectorParams;
use goalbabble::learner::{LlmParams, MemoryParams};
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
    /// The LLM's parameters (the core's check, as it reports it).
    #[error("config: {0}")]
    Llm(#[from] goalbabble::learner::LlmError),
    /// The sample memory's parameters (the core's check).
    #[error("config: {0}")]
    Memory(#[from] goalbabble::learner::MemoryError),
    /// The OARBF's parameters (the core's check).
    #[error("config: {0}")]
    Oarbf(#[from] goalbabble::learner::OarbfError),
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

/// The longest run name (characters): a folder name, shown in every summary.
pub const NAME_MAX: usize = 100;

pub(crate) fn invalid<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError::Invalid(msg.into()))
}

/// A number for every joint, or an array with one per joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawHome {
    /// Home posture `q_home` (rad).
    pub q: PerJoint,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The `scale` key: the arm's size `S` in metres, or `"auto"` (half the largest side of its
/// workspace). Every length in `[llm]` and `[explore]` is in units of `S` (docs/config.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSchedule {
    /// Number of epochs.
    pub epochs: usize,
    /// Executed samples per epoch `M`.
    pub samples_per_epoch: usize,
}

fn default_true() -> bool {
    true
}
/// A whole config as written in TOML. Every field is required after merging over the base preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    /// The base preset this config was merged over (absent: the default, `planar10`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Name of the run (used for the default output folder): a plain folder name of at most
    /// 100 characters.
    pub name: String,
    /// One line on what it runs.
    pub description: String,
    /// Seed of the learning run.
    pub seed: u64,
    /// Seed of the target sets.
    pub target_seed: u64,
    /// The robot's model (and, without `[robot]`, the simulated robot itself).
    pub body: RawBody,
    /// The simulated robot the samples come from when it is not the model: another body and how
    /// it differs from it (docs/robot.md; as a `--robot` spec `model?origin=0.01&…`). The run then
    /// evaluates on the robot; the robot's noise is its body's `noise_sigma`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RawRobot>,
    /// Where the inverse estimate starts: `"home"` (the paper's: one prototype at the home) or
    /// `"model"` (prototypes at the goals from the model's IK and Jacobian; docs/design.md §3).
    #[schemars(extend("default" = "home"))]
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
    /// The sample memory that replaces the LLM (off by default): every sample kept, each command
    /// and every evaluation answered by a local fit on the nearest sample's branch (docs/design.md
    /// §15). With it there is no `[oarbf]`, and `replay.enabled` and `guard.recover` are false.
    #[serde(default, skip_serializing_if = "RawMemory::is_default")]
    pub memory: RawMemory,
    /// The associative RBF network that learns alongside the LLM in associative goal babbling
    /// (`kind = "none"` by default; docs/design.md §6, §14).
    #[serde(default)]
    pub oarbf: RawOarbf,
    /// Phases of associative goal babbling, each from its own home posture for its epochs (none:
    /// one phase from `home.q` for `schedule.epochs`). Their epochs add up to `schedule.epochs`
    /// and the first `q_home` is `home.q`. The robot moves to a new home along a joint-space line;
    /// with `restart_llm` no learner learns that move (docs/design.md §6, §14).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase: Vec<RawPhase>,
    /// Online episodic mental replay (off by default).
    #[serde(default)]
    pub replay: RawReplay,
    /// The arm's size `S`: a number (m, between 0.001 and 1000; 1 is the paper's absolute units)
    /// or `"auto"` (half the largest side of its workspace). Every length in `[llm]` and
    /// `[explore]` is in units of `S` (docs/design.md §11).
    #[schemars(extend("default" = 1.0))]
    #[serde(default, skip_serializing_if = "is_metre")]
    pub scale: RawScale,
    /// The collapse guard (default: count collapses, do not recover).
    #[schemars(extend("default" = {"recover": false}))]
    #[serde(default, skip_serializing_if = "is_default_guard")]
    pub guard: GuardParams,
    /// The paper's figures for this experiment, printed beside ours (informative only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperFigures>,
}

/// Where the inverse estimate starts (the config's `start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// No longer a setting (`Memory::CELL`; the grid's cells change the speed, never an
    /// answer): read and left unused.
    #[schemars(skip)]
    #[serde(skip_serializing)]
    pub cell: Option<f64>,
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
            cell: None,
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

/// A `[[phase]]` of associative goal babbling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    #[schemars(extend("default" = false))]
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
    /// The folder the config's relative file names (a URDF, a CSV of targets) resolve from.
    pub base_dir: std::path::PathBuf,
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
    /// Each joint's factor on the exploratory noise (empty: 1 for every joint).
    pub joint_noise: Vec<f64>,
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

/// `text` for an error message: quoted, bounded (`goalbabble::echo`).
pub(crate) fn shorten(text: &str) -> String {
    format!("\"{}\"", goalbabble::echo::echo(text))
}

pub(crate) fn check_nonneg(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        invalid(format!(
            "{field} should be finite and >= 0, but is {}",
            goalbabble::echo::number(v)
        ))
    }
}

pub(crate) fn check_pos(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        invalid(format!(
            "{field} should be finite and > 0, but is {}",
            goalbabble::echo::number(v)
        ))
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
                "name should be a plain folder name (results go to results/NAME), but is {}",
                goalbabble::echo::echo(&format!("{name:?}"))
            ));
        }
        let chars = name.chars().count();
        if chars > NAME_MAX {
            return invalid(format!(
                "name should be at most {NAME_MAX} characters (it names the results folder and every summary), but has {chars}: {}",
                goalbabble::echo::echo(name)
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
                // Every length of the learner is in units of it: a size no arm has (1e308 m)
                // makes them overflow or vanish in the learner's own checks.
                if !(1e-3..=1e3).contains(s) {
                    return invalid(format!(
                        "scale should be the arm's size in metres, between 0.001 and 1000, but is {} (\"auto\" measures it: {} m for this arm)",
                        goalbabble::echo::number(*s),
                        goalbabble::echo::number((workspace.size() * 1000.0).round() / 1000.0)
                    ));
                }
                *s
            }
            RawScale::Word(w) if w == "auto" => workspace.size(),
            RawScale::Word(w) => return invalid(format!("scale should be a size in metres or \"auto\", but is {w:?}")),
        };
        self.llm.check()?;
        self.guard.check()?;
        let (explore, plausible_distance) = self.explore.check(scale, workspace.reach, m)?;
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
        let (selector, home_goal) = self.selector.check()?;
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
            };
            params.check()?;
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
        let oarbf = self.oarbf.check(self.llm.eta)?;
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
            base_dir: std::path::absolute(base_dir).unwrap_or_else(|_| base_dir.to_path_buf()),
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
            joint_noise: self.explore.joint_noise.clone(),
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
            let text = std::fs::read_to_string(p)
                .map_err(|e| ConfigError::Parse(format!("cannot read {}: {e}", p.display())))?;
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
        ConfigError::Llm(p) => p.to_string(),
        ConfigError::Memory(p) => p.to_string(),
        ConfigError::Oarbf(p) => p.to_string(),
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
