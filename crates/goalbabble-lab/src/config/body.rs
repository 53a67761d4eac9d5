//! The `[body]` table ([`RawBody`]) and the checked body it builds ([`BodySpec`]); `--robot`
//! specs of the models goalbabble knows ([`body_spec`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use goalbabble::body::{
    axis_name, Deflected, JointLimits, Kinematics, Perturbation, PlanarArm, SensorFaults, TaskAxes,
};

use super::{check_nonneg, invalid, parse, ConfigError, PerJoint};

/// The `[body]` table: which robot, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawBody {
    /// A planar N-R arm.
    Planar {
        /// Number of joints `m` (1 to 10 000).
        joints: usize,
        /// Link lengths (m).
        link_length: PerJoint,
        /// Direction of the stretched arm from the x axis (rad; default 0).
        #[serde(default)]
        base_angle: f64,
        /// Lower joint limits (rad; default −π).
        #[serde(default = "minus_pi")]
        joint_min: PerJoint,
        /// Upper joint limits (rad; default π).
        #[serde(default = "plus_pi")]
        joint_max: PerJoint,
        /// Gaussian observation noise per coordinate (m; default 0).
        #[serde(default)]
        noise_sigma: f64,
    },
    /// A serial chain from a URDF file (relative to the config file's folder). Joint limits come
    /// from the file (continuous joints: ±π); every joint's transform is `T(xyz) · R(rpy) ·
    /// motion(axis, q)`, `R = Rz(yaw) Ry(pitch) Rx(roll)`. A `<mimic>` joint follows its master and
    /// is not commanded. xacro content is refused: expand it first. At most 10 000 joints and 64 MiB;
    /// joint origins within ±10 000 m, limits and mimic factors within ±10 000.
    Urdf {
        /// The URDF file (plain URDF; expand xacro first).
        path: PathBuf,
        /// The link whose position is the task space.
        end_link: String,
        /// A tool offset in the end link's frame (m).
        #[serde(default)]
        tool: [f64; 3],
        /// The hand's coordinates that make the task space, in order (default all three): a
        /// planar arm's plane, e.g. `["x", "y"]` (`goalbabble init` drops a constant one itself).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        axes: Option<Vec<TaskAxis>>,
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

/// One coordinate of the hand's position in the URDF's root frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum TaskAxis {
    /// The root frame's x.
    X,
    /// Its y.
    Y,
    /// Its z.
    Z,
}

impl TaskAxis {
    /// The coordinate's index in the hand's position.
    pub fn index(self) -> usize {
        match self {
            TaskAxis::X => 0,
            TaskAxis::Y => 1,
            TaskAxis::Z => 2,
        }
    }

    /// The axis of coordinate `i` (0–2).
    pub fn from_index(i: usize) -> Option<Self> {
        [TaskAxis::X, TaskAxis::Y, TaskAxis::Z].get(i).copied()
    }
}

fn default_baxter_noise() -> f64 {
    0.0025
}

/// A checked body: the noise-free model and the observation noise (and, for a simulated robot
/// that differs from its model, its sensor faults).
#[derive(Clone)]
pub struct BodySpec {
    /// The forward kinematics.
    pub model: Arc<dyn Kinematics>,
    /// Observation noise σ per coordinate (m).
    pub noise_sigma: f64,
    /// Sensor faults of a simulated robot (`[robot.perturb]`); `None` for a model.
    pub faults: Option<SensorFaults>,
}

/// The `[robot]` table: the simulated arm the samples come from when it is not the model
/// (`[body]`): another body, or the model with a seeded [`Perturbation`] (docs/design.md §2).
/// Evaluation then executes on it, as on a real robot.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    /// Another body (default: `[body]` itself).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<RawBody>,
    /// How the robot differs from that body (default: not at all).
    #[serde(default)]
    pub perturb: Perturbation,
}

impl RawRobot {
    /// The simulated robot: `body` (or the config's `model` body), perturbed.
    pub fn build(&self, model: &RawBody, base_dir: &Path) -> Result<BodySpec, ConfigError> {
        self.body
            .as_ref()
            .unwrap_or(model)
            .build_perturbed(base_dir, &self.perturb)
    }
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
    /// The serial chain of a URDF body with all three coordinates, or of Baxter, for a
    /// calibration ([`crate::calibrate`]); `None` for other bodies or an unreadable file.
    pub fn chain(&self, base_dir: &Path) -> Option<goalbabble::body::chain::SerialChain> {
        match self {
            RawBody::Urdf { axes: None, .. } => self.urdf_chain(base_dir).map(|(c, _)| c),
            RawBody::BaxterLeft { .. } => Some(goalbabble::body::chain::baxter_left()),
            _ => None,
        }
    }

    /// A URDF body's serial chain and the indices of the root-frame coordinates its task space
    /// keeps (all three without `axes`), for a drawing of the arm; `None` for other bodies or an
    /// unreadable file.
    pub fn urdf_chain(&self, base_dir: &Path) -> Option<(goalbabble::body::chain::SerialChain, Vec<usize>)> {
        let RawBody::Urdf {
            path,
            end_link,
            tool,
            axes,
            ..
        } = self
        else {
            return None;
        };
        let full = if path.is_absolute() {
            path.clone()
        } else {
            base_dir.join(path)
        };
        let text = std::fs::read_to_string(&full).ok()?;
        let chain =
            goalbabble::body::urdf::chain_from_urdf(&text, &full.display().to_string(), end_link, *tool).ok()?;
        let kept = match axes {
            Some(a) => a.iter().map(|t| t.index()).collect(),
            None => vec![0, 1, 2],
        };
        Some((chain, kept))
    }

    /// Checks the description and builds the model; `base_dir` resolves a relative URDF path.
    pub fn build(&self, base_dir: &Path) -> Result<BodySpec, ConfigError> {
        self.build_perturbed(base_dir, &Perturbation::default())
    }

    /// [`RawBody::build`] of a robot that differs from this body by `p`: its geometric errors
    /// applied to the chain or arm, zero offsets and sag by [`Deflected`], sensor faults kept for
    /// the simulated body.
    pub fn build_perturbed(&self, base_dir: &Path, p: &Perturbation) -> Result<BodySpec, ConfigError> {
        p.check().map_err(|e| {
            ConfigError::Invalid(format!("robot.{}", e.to_string().trim_start_matches("perturbation ")))
        })?;
        let mut spec = self.build_geometry(base_dir, p)?;
        if p.has_deflection() {
            let zero = p.zero_offsets(spec.model.m());
            spec.model = Arc::new(
                Deflected::new(spec.model, zero, p.sag).map_err(|e| ConfigError::Invalid(format!("robot: {e}")))?,
            );
        }
        spec.faults = p.has_faults().then_some(SensorFaults {
            outliers: p.outliers,
            outlier_distance: p.outlier_distance,
            dropped: p.dropped,
        });
        Ok(spec)
    }

    fn build_geometry(&self, base_dir: &Path, p: &Perturbation) -> Result<BodySpec, ConfigError> {
        let robot = |e: goalbabble::BodyError| ConfigError::Invalid(format!("robot: {e}"));
        match self {
            RawBody::Urdf {
                path,
                end_link,
                tool,
                axes,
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
                let mut chain =
                    goalbabble::body::urdf::chain_from_urdf(&text, &full.display().to_string(), end_link, *tool)
                        .map_err(|e| ConfigError::Invalid(format!("body: {e}")))?;
                if p.has_geometry() {
                    chain = chain.perturbed(p);
                }
                let model: Arc<dyn Kinematics> = match axes {
                    None => Arc::new(chain),
                    Some(axes) => {
                        let idx: Vec<usize> = axes.iter().map(|a| a.index()).collect();
                        Arc::new(
                            TaskAxes::new(chain, &idx).map_err(|e| ConfigError::Invalid(format!("body.axes: {e}")))?,
                        )
                    }
                };
                Ok(BodySpec {
                    model,
                    noise_sigma: *noise_sigma,
                    faults: None,
                })
            }
            RawBody::BaxterLeft { noise_sigma } => {
                check_nonneg("body.noise_sigma", *noise_sigma)?;
                let mut chain = goalbabble::body::chain::baxter_left();
                if p.has_geometry() {
                    chain = chain.perturbed(p);
                }
                Ok(BodySpec {
                    model: Arc::new(chain),
                    noise_sigma: *noise_sigma,
                    faults: None,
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
                if !(1..=goalbabble::body::MAX_JOINTS).contains(joints) {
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
                let mut arm = PlanarArm::new(links, *base_angle, limits)
                    .map_err(|e| ConfigError::Invalid(format!("body: {e}")))?;
                if p.has_geometry() {
                    arm = arm.perturbed(p).map_err(robot)?;
                }
                Ok(BodySpec {
                    model: Arc::new(arm),
                    noise_sigma: *noise_sigma,
                    faults: None,
                })
            }
        }
    }
}

/// The names of the task's `n` coordinates as the model `body` builds names them
/// (`Kinematics::task_names`), without building it: a URDF body's `axes`, else `x`, `y`, `z`.
pub fn task_names(body: Option<&RawBody>, n: usize) -> Vec<String> {
    match body {
        Some(RawBody::Urdf { axes: Some(axes), .. }) if axes.len() == n => {
            axes.iter().map(|a| axis_name(a.index())).collect()
        }
        _ => (0..n).map(axis_name).collect(),
    }
}

/// A `--robot` URDF model named without task axes takes those of the body a config or a model
/// learned on (`learned`), so that a planar arm's `urdf:arm.urdf#tool` stays in its plane; any
/// other `robot` is returned as it is.
pub fn with_learned_axes(mut robot: RawBody, learned: &RawBody) -> RawBody {
    if let (RawBody::Urdf { axes: a @ None, .. }, RawBody::Urdf { axes: Some(ax), .. }) = (&mut robot, learned) {
        *a = Some(ax.clone());
    }
    robot
}

/// The body of a preset, by name (for `goalbabble fk --robot NAME`).
pub fn body_preset(name: &str) -> Result<BodySpec, ConfigError> {
    parse(None, Some(name), &[])?.body.build(Path::new("."))
}

/// The model a `--robot` spec names, as a `[body]` table: `baxter-left`, `urdf:PATH#END_LINK`
/// (a relative path is taken from the working folder; `#END_LINK@xz` keeps the task axes x, z,
/// `body.axes`) or a preset's name (its body, with its
/// observation noise). `None` for a remote robot (`tcp://…`, `exec:…`), which has no model.
pub fn robot_body(spec: &str) -> Result<Option<RawBody>, ConfigError> {
    if spec.starts_with("tcp://") || spec.starts_with("exec:") {
        return Ok(None);
    }
    if spec == "baxter-left" {
        return Ok(Some(RawBody::BaxterLeft {
            noise_sigma: default_baxter_noise(),
        }));
    }
    if let Some(rest) = spec.strip_prefix("urdf:") {
        let Some((path, end_link)) = rest.rsplit_once('#') else {
            return Err(ConfigError::Robot(format!(
                "{spec:?} should be urdf:PATH#END_LINK, e.g. urdf:arm.urdf#tool0"
            )));
        };
        // `#END_LINK@xz`: the task axes (body.axes), e.g. a planar arm's plane.
        let (end_link, axes) = match end_link.rsplit_once('@') {
            None => (end_link, None),
            Some((link, letters)) => {
                let axes = letters
                    .chars()
                    .map(|c| match c {
                        'x' => Ok(TaskAxis::X),
                        'y' => Ok(TaskAxis::Y),
                        'z' => Ok(TaskAxis::Z),
                        _ => Err(ConfigError::Robot(format!(
                            "{spec:?}: the task axes after '@' should be letters x, y, z (e.g. @xy), but include {c:?}"
                        ))),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (link, Some(axes))
            }
        };
        let path = PathBuf::from(path);
        let path = if path.is_absolute() {
            path
        } else {
            std::env::current_dir().map(|d| d.join(&path)).unwrap_or(path)
        };
        return Ok(Some(RawBody::Urdf {
            path,
            end_link: end_link.into(),
            tool: [0.0; 3],
            axes,
            noise_sigma: 0.0,
        }));
    }
    if super::preset(spec).is_err() {
        return Err(ConfigError::Robot(format!(
            "unknown robot {spec:?}: it should be tcp://HOST:PORT or exec:COMMAND ARGS (a robot speaking the goalbabble-robot protocol), or a model: baxter-left, urdf:PATH#END_LINK or a preset's name ({})",
            super::PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
        )));
    }
    Ok(Some(parse(None, Some(spec), &[])?.body))
}

fn minus_pi() -> PerJoint {
    PerJoint::One(-std::f64::consts::PI)
}

fn plus_pi() -> PerJoint {
    PerJoint::One(std::f64::consts::PI)
}

/// A body from a `--robot` spec (for `fk`, `reach`, `serve-sim`, `init`): as [`robot_body`],
/// with the noise of a preset kept and that of the bare `baxter-left` model set to 0, and a
/// perturbation after `?` applied ([`robot_spec`]); remote robots are refused.
pub fn body_spec(spec: &str) -> Result<BodySpec, ConfigError> {
    let remote = || {
        ConfigError::Invalid(format!(
            "--robot {spec:?} is a remote robot; this command needs a model: baxter-left, urdf:PATH#END_LINK or a preset's name"
        ))
    };
    let robot = robot_spec(spec)?.ok_or_else(remote)?;
    let base = spec.split_once('?').map_or(spec, |(b, _)| b);
    match robot.body {
        None => Err(ConfigError::Robot(format!(
            "--robot {spec:?}: `model` names the config's own body, and this command has no config; name a body (baxter-left, urdf:PATH#END_LINK or a preset's name)"
        ))),
        Some(RawBody::BaxterLeft { .. }) if base == "baxter-left" => {
            RawBody::BaxterLeft { noise_sigma: 0.0 }.build_perturbed(Path::new("."), &robot.perturb)
        }
        Some(raw) => raw.build_perturbed(Path::new("."), &robot.perturb),
    }
}

/// The perturbation keys a `--robot` spec takes after `?` (the fields of [`Perturbation`]).
pub const PERTURBATION_KEYS: &str =
    "seed, origin, tilt, length, marker, zero, sag, outliers, outlier_distance, dropped";

/// A `--robot` spec as a simulated robot: `SPEC` or `SPEC?KEY=VALUE&KEY=VALUE…`, where `SPEC` is a
/// model ([`robot_body`]) or `model` (the config's own body), and the keys after `?` are a
/// [`Perturbation`]'s (`model?origin=0.01&tilt=0.0175&marker=0.1&seed=3`). `None` for a remote
/// robot (`tcp://…`, `exec:…`), which is what it is.
pub fn robot_spec(spec: &str) -> Result<Option<RawRobot>, ConfigError> {
    if spec.starts_with("tcp://") || spec.starts_with("exec:") {
        return Ok(None);
    }
    let (base, query) = match spec.split_once('?') {
        Some((b, q)) => (b, Some(q)),
        None => (spec, None),
    };
    let perturb = match query {
        None => Perturbation::default(),
        Some(q) => parse_perturbation(q, spec)?,
    };
    if base == "model" {
        return Ok(Some(RawRobot { body: None, perturb }));
    }
    let body = robot_body(base)?;
    Ok(Some(RawRobot { body, perturb }))
}

fn parse_perturbation(query: &str, spec: &str) -> Result<Perturbation, ConfigError> {
    let shown = super::shorten(spec);
    let mut table = toml::Table::new();
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let Some((key, value)) = pair.split_once('=') else {
            return Err(ConfigError::Robot(format!(
                "--robot {shown}: after '?' come KEY=VALUE pairs joined by '&' (keys: {PERTURBATION_KEYS}), but {} has no '='",
                super::shorten(pair)
            )));
        };
        let bad = || {
            ConfigError::Robot(format!(
                "--robot {shown}: {key} should be a number, but is {}",
                super::shorten(value)
            ))
        };
        let v = if key == "seed" {
            toml::Value::Integer(value.parse::<i64>().ok().filter(|v| *v >= 0).ok_or_else(bad)?)
        } else {
            toml::Value::Float(value.parse::<f64>().map_err(|_| bad())?)
        };
        if table.insert(key.to_string(), v).is_some() {
            return Err(ConfigError::Robot(format!("--robot {shown}: {key} is given twice")));
        }
    }
    let p: Perturbation = toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| {
        ConfigError::Robot(format!(
            "--robot {shown}: {} (the keys are: {PERTURBATION_KEYS})",
            e.message()
        ))
    })?;
    p.check()
        .map_err(|e| ConfigError::Robot(format!("--robot {shown}: {e}")))?;
    Ok(p)
}
