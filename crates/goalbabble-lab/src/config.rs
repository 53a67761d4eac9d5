//! Run configuration: TOML as plain data ([`RawConfig`]), merged over an embedded preset and
//! `--set` overrides, then checked once into a [`Config`] (linfa's `ParamGuard` pattern). Errors
//! name the field, the value and what was expected.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use goalbabble::body::{JointLimits, Kinematics, PlanarArm};
use goalbabble::explore::{ExploreParams, PathLength};
use goalbabble::goal::{ChoiceRule, CompetenceParams, InterestParams, Region, SelectorParams, TargetSpec};
use goalbabble::learner::{LlmParams, NeuronInit, OarbfParams};
use goalbabble::ParamError;

use crate::points;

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
    /// A `--set` override that is not `key=value`.
    #[error("--set {0:?} should be key=value, e.g. llm.eta=0.5")]
    Override(String),
    /// A parameter out of its range (the learning core's own check).
    #[error("config: {0}")]
    Param(#[from] ParamError),
    /// A file named in the config could not be read.
    #[error("config: {field}: {message}")]
    File {
        /// The field naming the file.
        field: String,
        /// What went wrong.
        message: String,
    },
}

fn invalid<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError::Invalid(msg.into()))
}

/// An embedded preset: a complete config.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Its name (`--preset NAME`).
    pub name: &'static str,
    /// One line on what it runs.
    pub description: &'static str,
    /// The whole TOML, with comments.
    pub toml: &'static str,
}

/// The embedded presets; the first is the default base of every config.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "planar10",
        description: "10R planar arm (10 links of 0.1 m), original goal babbling with random goals (the default)",
        toml: include_str!("../presets/planar10.toml"),
    },
    Preset {
        name: "planar10-random",
        description: "10R arm, Table I row \"Original GB\": random goals with pattern-search tuned parameters",
        toml: include_str!("../presets/planar10-random.toml"),
    },
    Preset {
        name: "planar10-interest-prog",
        description: "10R arm, Table I row \"RE, Prog\": interest-driven goal selection with γ = 1",
        toml: include_str!("../presets/planar10-interest-prog.toml"),
    },
    Preset {
        name: "planar10-interest-reg",
        description: "10R arm, Table I row \"RE, REg\": interest-driven goal selection with γ = 0",
        toml: include_str!("../presets/planar10-interest-reg.toml"),
    },
    Preset {
        name: "planar10-interest",
        description: "10R arm, Table I row \"RE, Prog, REg\": interest-driven goal selection with γ = 0.5",
        toml: include_str!("../presets/planar10-interest.toml"),
    },
    Preset {
        name: "planar10-competence",
        description: "10R arm, Table I row \"Competence\": competence progress mixed with random goals",
        toml: include_str!("../presets/planar10-competence.toml"),
    },
    Preset {
        name: "planar10-agb",
        description: "10R arm, Table I row \"AGB, random\": OARBF learned from two home postures, random goals",
        toml: include_str!("../presets/planar10-agb.toml"),
    },
    Preset {
        name: "planar10-agb-interest",
        description: "10R arm, Table I row \"AGB, interest\": OARBF from two home postures, interest-driven goals",
        toml: include_str!("../presets/planar10-agb-interest.toml"),
    },
    Preset {
        name: "baxter",
        description: "Baxter's left arm (simulated, ±5 mm), interest-driven GB with replay: the paper's Sec. IV-B.1",
        toml: include_str!("../presets/baxter.toml"),
    },
    Preset {
        name: "baxter-agb",
        description: "Baxter's left arm (simulated), AGB from the paper's two home postures: Sec. IV-B.2",
        toml: include_str!("../presets/baxter-agb.toml"),
    },
    Preset {
        name: "baxter-agb-tuned",
        description:
            "Baxter AGB (simulated): random selection, r = 0.04, β_x = 20, joint normalisation around the homes",
        toml: include_str!("../presets/baxter-agb-tuned.toml"),
    },
    Preset {
        name: "explauto50",
        description: "explauto's 50-joint planar arm (0.02 m links, limits ±π/12, noise 0.02), goals in the unit disc",
        toml: include_str!("../presets/explauto50.toml"),
    },
];

/// The preset called `name`.
pub fn preset(name: &str) -> Result<&'static Preset, ConfigError> {
    PRESETS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| ConfigError::UnknownPreset {
            name: name.into(),
            known: PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        })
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

/// The `[body]` table: which robot, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawBody {
    /// A planar N-R arm.
    Planar {
        /// Number of joints `m`.
        joints: usize,
        /// Link lengths (m).
        link_length: PerJoint,
        /// Direction of the stretched arm from the x axis (rad).
        base_angle: f64,
        /// Lower joint limits (rad).
        joint_min: PerJoint,
        /// Upper joint limits (rad).
        joint_max: PerJoint,
        /// Gaussian observation noise per coordinate (m).
        noise_sigma: f64,
    },
    /// A serial chain from a URDF file (relative to the config file's folder).
    Urdf {
        /// The URDF file (plain URDF; expand xacro first).
        path: PathBuf,
        /// The link whose position is the task space.
        end_link: String,
        /// A tool offset in the end link's frame (m).
        #[serde(default)]
        tool: [f64; 3],
        /// Gaussian observation noise per coordinate (m).
        #[serde(default)]
        noise_sigma: f64,
    },
    /// Baxter's left arm, built in (docs/design.md §2), end link `left_hand`.
    BaxterLeft {
        /// Gaussian observation noise per coordinate (m); the real arm repeats to about ±5 mm,
        /// modelled as σ = 2.5 mm per coordinate (±5 mm ≈ 2σ).
        #[serde(default = "default_baxter_noise")]
        noise_sigma: f64,
    },
}

fn default_baxter_noise() -> f64 {
    0.0025
}

/// A checked body: the noise-free model and the observation noise.
#[derive(Clone)]
pub struct BodySpec {
    /// The forward kinematics.
    pub model: Arc<dyn Kinematics>,
    /// Observation noise σ per coordinate (m).
    pub noise_sigma: f64,
}

impl std::fmt::Debug for BodySpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BodySpec {{ m: {}, n: {}, noise_sigma: {} }}",
            self.model.m(),
            self.model.n(),
            self.noise_sigma
        )
    }
}

impl RawBody {
    /// Checks the description and builds the model; `base_dir` resolves a relative URDF path.
    pub fn build(&self, base_dir: &Path) -> Result<BodySpec, ConfigError> {
        match self {
            RawBody::Urdf {
                path,
                end_link,
                tool,
                noise_sigma,
            } => {
                check_nonneg("body.noise_sigma", *noise_sigma)?;
                let full = if path.is_absolute() {
                    path.clone()
                } else {
                    base_dir.join(path)
                };
                let text = std::fs::read_to_string(&full).map_err(|e| ConfigError::File {
                    field: "body.path".into(),
                    message: format!("cannot read {}: {e}", full.display()),
                })?;
                let chain =
                    goalbabble::body::urdf::chain_from_urdf(&text, &full.display().to_string(), end_link, *tool)
                        .map_err(|e| ConfigError::Invalid(format!("body: {e}")))?;
                Ok(BodySpec {
                    model: Arc::new(chain),
                    noise_sigma: *noise_sigma,
                })
            }
            RawBody::BaxterLeft { noise_sigma } => {
                check_nonneg("body.noise_sigma", *noise_sigma)?;
                Ok(BodySpec {
                    model: Arc::new(goalbabble::body::chain::baxter_left()),
                    noise_sigma: *noise_sigma,
                })
            }
            RawBody::Planar {
                joints,
                link_length,
                base_angle,
                joint_min,
                joint_max,
                noise_sigma,
            } => {
                if !(1..=10_000).contains(joints) {
                    return invalid(format!("body.joints should be between 1 and 10000, but is {joints}"));
                }
                let m = *joints;
                let links = link_length.expand(m, "body.link_length")?;
                if let Some((j, l)) = links.iter().enumerate().find(|(_, l)| **l <= 0.0) {
                    return invalid(format!("body.link_length[{j}] should be > 0, but is {l}"));
                }
                let lo = joint_min.expand(m, "body.joint_min")?;
                let hi = joint_max.expand(m, "body.joint_max")?;
                if let Some(j) = (0..m).find(|&j| lo[j] >= hi[j]) {
                    return invalid(format!(
                        "body.joint_max[{j}] should be > body.joint_min[{j}] ({}), but is {}",
                        lo[j], hi[j]
                    ));
                }
                if !base_angle.is_finite() {
                    return invalid(format!("body.base_angle should be finite, but is {base_angle}"));
                }
                check_nonneg("body.noise_sigma", *noise_sigma)?;
                let limits = JointLimits::new(lo, hi).map_err(|e| ConfigError::Invalid(format!("body: {e}")))?;
                let arm = PlanarArm::new(links, *base_angle, limits)
                    .map_err(|e| ConfigError::Invalid(format!("body: {e}")))?;
                Ok(BodySpec {
                    model: Arc::new(arm),
                    noise_sigma: *noise_sigma,
                })
            }
        }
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
    Random,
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
        /// Add `x_home` to the goals (the paper's scheme).
        #[serde(default = "default_true")]
        include_home: bool,
    },
    /// Competence progress mixed with random choice (the paper's [12]).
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

/// A target set table (`[train_targets]`, `[test_targets]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawTargets {
    /// Explicit points.
    List {
        /// The points, each with `n` coordinates.
        points: Vec<Vec<f64>>,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Points from a CSV file (one row per point, `n` columns, optional header), relative to the
    /// config file's folder.
    Csv {
        /// The file.
        path: PathBuf,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Grid points of the given spacing inside a region.
    Grid {
        /// The region.
        region: Region,
        /// Grid spacing (m).
        spacing: f64,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Uniform random points in a region.
    Random {
        /// The region.
        region: Region,
        /// How many.
        count: usize,
        /// Drop points the body cannot reach (and draw until `count` reachable ones are found).
        reachable_only: bool,
    },
    /// The workspace an experimenter shows by moving the arm (the paper's Sec. IV-B): the box
    /// around the hand positions of the demonstrated `postures`, filled with a grid of `spacing`
    /// (`fill = "grid"`) or with `count` uniform random points (`fill = "random"`).
    Demonstration {
        /// Joint vectors the arm was moved through (rad).
        postures: Vec<Vec<f64>>,
        /// `"grid"` or `"random"`.
        fill: Fill,
        /// Grid spacing (m), for `fill = "grid"` (default 0.1).
        #[serde(default = "default_spacing")]
        spacing: f64,
        /// Number of random points, for `fill = "random"` (default 100).
        #[serde(default = "default_count")]
        count: usize,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
}

/// How a demonstrated workspace is filled with targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fill {
    /// A grid of `spacing`.
    Grid,
    /// `count` uniform random points.
    Random,
}

fn default_spacing() -> f64 {
    0.1
}
fn default_count() -> usize {
    100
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
    /// The robot.
    pub body: RawBody,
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
    /// The associative memory learning alongside the LLM (off by default).
    #[serde(default)]
    pub oarbf: RawOarbf,
    /// Phases of associative goal babbling, each from its own home posture (none: one phase from
    /// `home.q` for `schedule.epochs`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase: Vec<RawPhase>,
    /// Online episodic mental replay (off by default).
    #[serde(default)]
    pub replay: RawReplay,
    /// The paper's figures for this experiment, printed beside ours (informative only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperFigures>,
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

/// Most epochs a run may have.
pub const MAX_EPOCHS: usize = 10_000_000;
/// Most samples an epoch may have.
pub const MAX_SAMPLES_PER_EPOCH: usize = 1_000_000_000;

/// The `[oarbf]` table: the OARBF (docs/design.md §6), sharing the LLM's `η` and clustering. Missing
/// fields take their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawOarbf {
    /// Learn an OARBF alongside the LLM.
    pub enabled: bool,
    /// `β_x` of the activations (`β_q = (n/m) β_x`), in normalised units.
    pub beta_x: f64,
    /// `β_q` of the activations; when absent, `(n/m) β_x` (docs/design.md §6).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta_q: Option<f64>,
    /// Output weights of a new neuron: `"copy_nearest"` (the paper's rule) or `"sample"`.
    pub init: NeuronInit,
    /// A feedback query has converged when a step moves less than this (normalised units).
    pub tolerance: f64,
    /// Most iterations of a feedback query.
    pub max_iterations: usize,
    /// The task bounds for the normalisation: the box around all targets and home positions,
    /// widened by this much on every side (m).
    pub margin: f64,
    /// The joint bounds for the normalisation: absent, the joint limits (docs/design.md §6); a value,
    /// the box around every phase's home posture widened by this much (rad), within the limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_margin: Option<f64>,
}

impl Default for RawOarbf {
    fn default() -> Self {
        Self {
            enabled: false,
            beta_x: 5.0,
            beta_q: None,
            init: NeuronInit::CopyNearest,
            tolerance: 1e-6,
            max_iterations: 200,
            margin: 0.1,
            joint_margin: None,
        }
    }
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
}

/// The checked `[oarbf]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct OarbfConfig {
    /// Hyperparameters (`eta` is the LLM's).
    pub params: OarbfParams,
    /// Feedback tolerance.
    pub tolerance: f64,
    /// Feedback iteration cap.
    pub max_iterations: usize,
    /// Margin of the task bounds (m).
    pub margin: f64,
    /// Margin of the joint bounds around the home postures (rad); `None`: the joint limits.
    pub joint_margin: Option<f64>,
}

/// A target set as checked: how to make it, and whether to keep only reachable points.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSource {
    /// The points or the generator.
    pub spec: TargetSpec,
    /// Drop unreachable points.
    pub reachable_only: bool,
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
}

fn check_nonneg(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        invalid(format!("{field} should be finite and >= 0, but is {v}"))
    }
}

fn check_pos(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        invalid(format!("{field} should be finite and > 0, but is {v}"))
    }
}

impl RawTargets {
    fn check(&self, field: &str, model: &dyn Kinematics, base_dir: &Path) -> Result<TargetSource, ConfigError> {
        let n = model.n();
        let region_err = |e: goalbabble::goal::TargetError| ConfigError::Invalid(e.to_string());
        let (spec, reachable_only) = match self {
            RawTargets::Demonstration {
                postures,
                fill,
                spacing,
                count,
                reachable_only,
            } => {
                if postures.is_empty() {
                    return invalid(format!(
                        "{field}.postures is empty, but a demonstration needs at least one posture"
                    ));
                }
                let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
                let mut x = vec![0.0; n];
                for (i, q) in postures.iter().enumerate() {
                    model
                        .fk(q, &mut x)
                        .map_err(|e| ConfigError::Invalid(format!("{field}.postures[{i}]: {e}")))?;
                    for k in 0..n {
                        lo[k] = lo[k].min(x[k]);
                        hi[k] = hi[k].max(x[k]);
                    }
                }
                if let Some(k) = (0..n).find(|&k| hi[k] - lo[k] < 1e-6) {
                    return invalid(format!(
                        "{field}.postures span no volume: every hand position has coordinate {k} = {}",
                        lo[k]
                    ));
                }
                let region = Region::Box { min: lo, max: hi };
                match fill {
                    Fill::Grid => {
                        check_pos(&format!("{field}.spacing"), *spacing)?;
                        (
                            TargetSpec::Grid {
                                region,
                                spacing: *spacing,
                            },
                            *reachable_only,
                        )
                    }
                    Fill::Random if (1..=1_000_000).contains(count) => {
                        (TargetSpec::Random { region, count: *count }, *reachable_only)
                    }
                    Fill::Random => {
                        return invalid(format!("{field}.count should be between 1 and 1000000, but is {count}"))
                    }
                }
            }
            RawTargets::List { points, reachable_only } => {
                check_points(field, points, n)?;
                (TargetSpec::List(points.clone()), *reachable_only)
            }
            RawTargets::Csv { path, reachable_only } => {
                let full = if path.is_absolute() {
                    path.clone()
                } else {
                    base_dir.join(path)
                };
                let pts = points::read_file(&full, Some(n)).map_err(|e| ConfigError::File {
                    field: format!("{field}.path"),
                    message: e.to_string(),
                })?;
                check_points(field, &pts, n)?;
                (TargetSpec::List(pts), *reachable_only)
            }
            RawTargets::Grid {
                region,
                spacing,
                reachable_only,
            } => {
                region.check(&format!("{field}.region"), n).map_err(region_err)?;
                check_pos(&format!("{field}.spacing"), *spacing)?;
                (
                    TargetSpec::Grid {
                        region: region.clone(),
                        spacing: *spacing,
                    },
                    *reachable_only,
                )
            }
            RawTargets::Random {
                region,
                count,
                reachable_only,
            } => {
                region.check(&format!("{field}.region"), n).map_err(region_err)?;
                if *count == 0 || *count > 1_000_000 {
                    return invalid(format!("{field}.count should be between 1 and 1000000, but is {count}"));
                }
                (
                    TargetSpec::Random {
                        region: region.clone(),
                        count: *count,
                    },
                    *reachable_only,
                )
            }
        };
        Ok(TargetSource { spec, reachable_only })
    }
}

fn check_points(field: &str, points: &[Vec<f64>], n: usize) -> Result<(), ConfigError> {
    if points.is_empty() {
        return invalid(format!("{field} is empty, but a target set needs at least one point"));
    }
    for (i, p) in points.iter().enumerate() {
        if p.len() != n {
            return invalid(format!(
                "{field} point {i} should have {n} coordinates (the body's task space), but has {}",
                p.len()
            ));
        }
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return invalid(format!("{field} point {i} should be finite, but has {v}"));
        }
    }
    Ok(())
}

impl RawConfig {
    /// Checks every field into a [`Config`]. `base_dir` resolves relative file names (the config
    /// file's folder). Reads CSV target files; nothing else.
    pub fn check(self, base_dir: &Path) -> Result<Config, ConfigError> {
        let body = self.body.build(base_dir)?;
        let m = body.model.m();
        let q_home = self.home.q.expand(m, "home.q")?;
        if !body.model.limits().contains(&q_home) {
            let l = body.model.limits();
            let j = (0..m)
                .find(|&j| q_home[j] < l.min()[j] || q_home[j] > l.max()[j])
                .unwrap_or(0);
            return invalid(format!(
                "home.q[{j}] should be within the joint limits [{}, {}], but is {}",
                l.min()[j],
                l.max()[j],
                q_home[j]
            ));
        }
        self.llm.check().map_err(|e| ConfigError::Invalid(e.to_string()))?;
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
        };
        explore.check()?;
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
            RawSelector::Random => (SelectorParams::Random, false),
            RawSelector::Interest {
                window,
                lambda,
                gamma,
                min_trials,
                rule,
                include_home,
            } => (
                SelectorParams::Interest(InterestParams {
                    window,
                    lambda,
                    gamma,
                    min_trials,
                    rule,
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
            .check("train_targets", body.model.as_ref(), base_dir)?;
        let test = self.test_targets.check("test_targets", body.model.as_ref(), base_dir)?;
        let o = &self.oarbf;
        let oarbf = if o.enabled {
            check_pos("oarbf.beta_x", o.beta_x)?;
            if let Some(b) = o.beta_q {
                check_pos("oarbf.beta_q", b)?;
            }
            check_pos("oarbf.tolerance", o.tolerance)?;
            check_nonneg("oarbf.margin", o.margin)?;
            if let Some(jm) = o.joint_margin {
                check_pos("oarbf.joint_margin", jm)?;
            }
            if !(1..=1_000_000).contains(&o.max_iterations) {
                return invalid(format!(
                    "oarbf.max_iterations should be between 1 and 1000000, but is {}",
                    o.max_iterations
                ));
            }
            Some(OarbfConfig {
                params: OarbfParams {
                    eta: self.llm.eta,
                    beta_x: o.beta_x,
                    beta_q: o.beta_q,
                    init: o.init,
                },
                tolerance: o.tolerance,
                max_iterations: o.max_iterations,
                margin: o.margin,
                joint_margin: o.joint_margin,
            })
        } else {
            None
        };
        let phases = if self.phase.is_empty() {
            vec![Phase {
                q_home: q_home.clone(),
                epochs: self.schedule.epochs,
                restart_llm: false,
            }]
        } else {
            let mut phases = Vec::new();
            for (k, ph) in self.phase.iter().enumerate() {
                let field = format!("phase[{k}].q_home");
                let q = ph.q_home.expand(m, &field)?;
                let l = body.model.limits();
                if let Some(j) = (0..m).find(|&j| q[j] < l.min()[j] || q[j] > l.max()[j]) {
                    return invalid(format!(
                        "{field}[{j}] should be within the joint limits [{}, {}], but is {}",
                        l.min()[j],
                        l.max()[j],
                        q[j]
                    ));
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
            replay_passes,
            oarbf,
            branch,
            phases,
            body,
            q_home,
            llm: self.llm,
            explore,
            epochs: self.schedule.epochs,
            samples_per_epoch: self.schedule.samples_per_epoch,
            selector,
            home_goal,
            train,
            test,
            raw: self,
        })
    }
}

/// Merges `over` into `base`: tables merge key by key; a table whose `kind` or `shape` differs
/// from the base's replaces it whole (a different variant has different fields).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                let differs = ["kind", "shape"]
                    .iter()
                    .any(|tag| o.get(*tag).is_some_and(|t| b.get(*tag) != Some(t)));
                if differs {
                    *b = o;
                } else {
                    merge(b, o);
                }
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn parse_table(text: &str, what: &str) -> Result<toml::Table, ConfigError> {
    text.parse::<toml::Table>()
        .map_err(|e| ConfigError::Parse(format!("{what}: {e}")))
}

/// Parses a `--set` value as TOML (`0.5`, `true`, `[1, 2]`, `"text"`), or else as a bare string.
fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

/// Applies `key.path=value` overrides to a table.
pub fn apply_overrides(table: &mut toml::Table, overrides: &[String]) -> Result<(), ConfigError> {
    'next: for ov in overrides {
        let Some((key, value)) = ov.split_once('=') else {
            return Err(ConfigError::Override(ov.clone()));
        };
        let key = key.trim();
        let parts: Vec<&str> = key.split('.').collect();
        if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
            return Err(ConfigError::Override(ov.clone()));
        }
        let mut t = &mut *table;
        for p in &parts[..parts.len() - 1] {
            let entry = t
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = match entry {
                toml::Value::Table(inner) => inner,
                // `phase.1.epochs`: an element of an array of tables, by index.
                toml::Value::Array(items) => {
                    set_in_array(items, &parts, p, value.trim(), key)?;
                    continue 'next;
                }
                _ => return Err(ConfigError::Parse(format!("--set {key}: {p} is a value, not a table"))),
            };
        }
        t.insert(parts[parts.len() - 1].to_string(), parse_value(value.trim()));
    }
    Ok(())
}

/// `--set a.K.rest=value` where `a` is an array of tables: sets `rest` in element `K`.
fn set_in_array(
    items: &mut [toml::Value],
    parts: &[&str],
    array: &str,
    value: &str,
    key: &str,
) -> Result<(), ConfigError> {
    let at = parts.iter().position(|p| p == &array).unwrap_or(0);
    let bad = |why: String| Err(ConfigError::Parse(format!("--set {key}: {why}")));
    let Some(index) = parts.get(at + 1) else {
        return bad(format!("{array} is an array; name an element, e.g. {array}.0.<field>"));
    };
    let Ok(k) = index.parse::<usize>() else {
        return bad(format!(
            "{array} is an array; {index} should be an index 0..{}",
            items.len()
        ));
    };
    let len = items.len();
    let Some(toml::Value::Table(t)) = items.get_mut(k) else {
        return bad(format!("{array} has {len} elements, so index {k} is out of range"));
    };
    let rest = &parts[at + 2..];
    if rest.is_empty() {
        return bad(format!("name a field of {array}.{k}"));
    }
    let rest_key = rest.join(".");
    let mut sub = t.clone();
    apply_overrides(&mut sub, &[format!("{rest_key}={value}")])?;
    *t = sub;
    Ok(())
}

/// The whole table of a preset: its TOML merged over its own base preset, if it names one.
fn preset_table(name: &str, depth: usize) -> Result<toml::Table, ConfigError> {
    let p = preset(name)?;
    let table = parse_table(p.toml, "preset")?;
    match table.get("preset") {
        Some(toml::Value::String(base)) if depth < 8 => {
            let mut full = preset_table(base, depth + 1)?;
            merge(&mut full, table);
            Ok(full)
        }
        Some(_) => Err(ConfigError::Parse(format!(
            "preset {name}: bad or circular `preset` key"
        ))),
        None => Ok(table),
    }
}

/// Reads a config: `text` (a file's contents; `None` for just the preset) merged over its base
/// preset (its `preset` key, else `base_preset`, else `planar10`), then `overrides`, then
/// deserialised strictly (unknown keys and wrong types are errors).
pub fn parse(text: Option<&str>, base_preset: Option<&str>, overrides: &[String]) -> Result<RawConfig, ConfigError> {
    let user = match text {
        Some(t) => parse_table(t, "the config file")?,
        None => toml::Table::new(),
    };
    let base_name = match user.get("preset") {
        Some(toml::Value::String(s)) => s.clone(),
        Some(other) => {
            return Err(ConfigError::Parse(format!(
                "preset should be a preset name, but is {other}"
            )))
        }
        None => base_preset.unwrap_or(PRESETS[0].name).to_string(),
    };
    let mut table = preset_table(&base_name, 0)?;
    merge(&mut table, user);
    apply_overrides(&mut table, overrides)?;
    table.insert("preset".into(), toml::Value::String(base_name));
    // Round trip through text so that errors point at the offending line.
    let merged = toml::to_string(&table).map_err(|e| ConfigError::Parse(e.to_string()))?;
    toml::from_str::<RawConfig>(&merged).map_err(|e| ConfigError::Parse(e.to_string()))
}

/// A preset's whole config as TOML: a complete preset file as it is (with its comments); a
/// partial one as its comments followed by the merged config, every field written out.
pub fn preset_toml(name: &str) -> Result<String, ConfigError> {
    let p = preset(name)?;
    let table = parse_table(p.toml, "preset")?;
    if !table.contains_key("preset") {
        return Ok(p.toml.to_string());
    }
    let mut raw = parse(None, Some(name), &[])?;
    raw.preset = None;
    let comments: String = p
        .toml
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let body = toml::to_string(&raw).map_err(|e| ConfigError::Parse(e.to_string()))?;
    Ok(format!("{comments}# Every field, merged over its base preset:\n{body}"))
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
    parse(text.as_deref(), base_preset, overrides)?.check(&dir)
}

/// The body of a preset, by name (for `goalbabble fk --robot NAME`).
pub fn body_preset(name: &str) -> Result<BodySpec, ConfigError> {
    parse(None, Some(name), &[])?.body.build(Path::new("."))
}

/// A body from a `--robot` spec: `baxter-left`, `urdf:PATH#END_LINK`, or a preset's name (its body).
pub fn body_spec(spec: &str) -> Result<BodySpec, ConfigError> {
    if spec == "baxter-left" {
        return RawBody::BaxterLeft { noise_sigma: 0.0 }.build(Path::new("."));
    }
    if let Some(rest) = spec.strip_prefix("urdf:") {
        let Some((path, end_link)) = rest.rsplit_once('#') else {
            return Err(ConfigError::Invalid(format!(
                "--robot {spec:?} should be urdf:PATH#END_LINK, e.g. urdf:arm.urdf#tool0"
            )));
        };
        return RawBody::Urdf {
            path: path.into(),
            end_link: end_link.into(),
            tool: [0.0; 3],
            noise_sigma: 0.0,
        }
        .build(Path::new("."));
    }
    body_preset(spec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        match parse(Some(text), None, &[]).and_then(|r| r.check(Path::new("."))) {
            Ok(_) => panic!("config should have been rejected:\n{text}"),
            Err(e) => e.to_string(),
        }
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
        assert!(err("[oarbf]\nenabled = true\nbeta_x = -1.0\n")
            .contains("oarbf.beta_x should be finite and > 0, but is -1"));
        assert!(err("[oarbf]\nenabled = true\njoint_margin = 0.0\n")
            .contains("oarbf.joint_margin should be finite and > 0, but is 0"));
        assert!(err("[oarbf]\nenabled = true\nbeta_q = nan\n").contains("oarbf.beta_q should be finite and > 0"));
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
