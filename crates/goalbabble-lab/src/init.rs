//! `goalbabble init`: a commented config for a new arm that runs as it is — its body, a home
//! posture (given, solved for a hand position by numerical IK on the model, or one with good
//! manipulability near the middle of the joint ranges), training and test targets in a region
//! derived from the arm (a box around the home's hand position scaled to its reach, reachable
//! points only) or from a demonstration, and the parameters scaled to the arm's size.

use std::fmt::Write as _;
use std::path::Path;

use goalbabble::body::ik::{self, ReachSearch};
use goalbabble::body::{axis_name, Kinematics, Workspace};
use goalbabble::rng::{stream, Stream};
use rand::Rng as _;
use rayon::prelude::*;
use thiserror::Error;

use crate::config::{self, robot_body, ConfigError, RawBody, RawConfig, TaskAxis};
use crate::prepared::{PrepareError, Prepared};

/// What `init` is asked for.
#[derive(Debug, Clone, Default)]
pub struct InitOptions {
    /// The model: `baxter-left`, `urdf:PATH#END_LINK` or a preset's name.
    pub robot: String,
    /// The home posture (rad), if given.
    pub home_q: Option<Vec<f64>>,
    /// A hand position (m) to solve the home posture for, if given.
    pub home_x: Option<Vec<f64>>,
    /// Demonstrated postures (one per row) whose hand positions span the workspace, if given.
    pub demonstration: Option<Vec<Vec<f64>>>,
    /// Observation noise σ per coordinate (m); default: the model's (Baxter's ±5 mm, else 0).
    pub noise: Option<f64>,
    /// The config's name (default: from the robot).
    pub name: Option<String>,
    /// Associative goal babbling from two homes (docs/design.md §14): the home, then a second
    /// one on another solution branch (`second_home`, else found by [`other_branch`]'s search).
    pub agb: bool,
    /// The second home posture (rad), if given (implies `agb`).
    pub second_home: Option<Vec<f64>>,
}

/// A config written by `init`, and what to tell its user.
#[derive(Debug, Clone)]
pub struct Init {
    /// The config's name.
    pub name: String,
    /// The config file's text.
    pub toml: String,
    /// What was chosen, and what to edit first.
    pub summary: Vec<String>,
}

/// Why no config could be made.
#[derive(Debug, Error)]
pub enum InitError {
    /// The robot spec or a value.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The targets.
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    /// Something about the arm or the options.
    #[error("{0}")]
    Invalid(String),
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| format!("{}", round(*x)))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// Six significant decimals are plenty for a config a person edits.
fn round(v: f64) -> f64 {
    // `+ 0.0` writes −0 as 0.
    (v * 1e6).round() / 1e6 + 0.0
}

/// The body table as TOML lines.
fn body_toml(body: &RawBody) -> String {
    section_toml("body", body)
}

/// The share of the arm's size below which a coordinate the hand never leaves counts as
/// constant (0.1 mm on a 1 m arm: far below any repeatability, far above rounding).
const FLAT: f64 = 1e-4;

/// For a URDF body with every coordinate kept: the coordinates to keep when the hand stays
/// within `FLAT` of the arm's size along some of the root frame's axes, and a sentence saying
/// so (`None` when it moves along all of them). An error when its positions lie in a plane or
/// on a line that is tilted against the axes, which dropping coordinates cannot express.
fn flat_coordinates(
    raw: &RawBody,
    model: &dyn Kinematics,
    ws: &Workspace,
) -> Result<Option<(Vec<TaskAxis>, String)>, InitError> {
    let RawBody::Urdf { axes: None, .. } = raw else {
        return Ok(None);
    };
    let n = model.n();
    let size = ws.size();
    let extent = |i: usize| ws.hi[i] - ws.lo[i];
    let constant: Vec<usize> = (0..n).filter(|&i| extent(i) < FLAT * size).collect();
    if constant.len() == n {
        return Err(InitError::Invalid(format!(
            "the hand does not move: over random postures within the limits it stays within {}",
            ws.describe()
        )));
    }
    // The spread of the hand's positions in every direction: the covariance's eigenvalues.
    let mut rng = stream(0, 3, Stream::Targets);
    let (lo, hi) = (model.limits().min(), model.limits().max());
    let (mut q, mut x) = (vec![0.0; model.m()], vec![0.0; n]);
    let mut pts = Vec::new();
    for _ in 0..2000 {
        for (j, qj) in q.iter_mut().enumerate() {
            *qj = rng.random_range(lo[j]..=hi[j]);
        }
        model.fk_unchecked(&q, &mut x);
        if x.iter().all(|v| v.is_finite()) {
            pts.push(nalgebra::DVector::from_column_slice(&x));
        }
    }
    let count = pts.len().max(1) as f64;
    let mean = pts.iter().fold(nalgebra::DVector::zeros(n), |a, p| a + p) / count;
    let cov = pts.iter().fold(nalgebra::DMatrix::zeros(n, n), |a, p| {
        let d = p - &mean;
        a + &d * d.transpose()
    }) / count;
    let eig = nalgebra::SymmetricEigen::new(cov);
    let thin: Vec<usize> = (0..n)
        .filter(|&k| eig.eigenvalues[k].max(0.0).sqrt() < FLAT * size)
        .collect();
    if thin.len() > constant.len() {
        let k = *thin
            .iter()
            .find(|&&k| (0..n).all(|i| !constant.contains(&i) || eig.eigenvectors[(i, k)].abs() < 0.5))
            .unwrap_or(&thin[0]);
        let mut normal: Vec<f64> = (0..n).map(|i| eig.eigenvectors[(i, k)]).collect();
        // The sign that makes its largest component positive.
        let big = normal
            .iter()
            .fold(0.0_f64, |b, v| if v.abs() > b.abs() { *v } else { b });
        normal.iter_mut().for_each(|v| *v *= big.signum());
        return Err(InitError::Invalid(format!(
            "the hand moves in a plane or on a line tilted against the root frame's axes (its positions do not spread along the direction {}): goal babbling would learn a dimension without information; give the URDF a fixed root joint that turns that direction onto x, y or z, and init leaves that coordinate out (body.axes)",
            list(&normal)
        )));
    }
    if constant.is_empty() {
        return Ok(None);
    }
    let kept: Vec<TaskAxis> = (0..n)
        .filter(|i| !constant.contains(i))
        .filter_map(TaskAxis::from_index)
        .collect();
    let stays: Vec<String> = constant
        .iter()
        .map(|&i| format!("{} = {:.4}", axis_name(i), 0.5 * (ws.lo[i] + ws.hi[i])))
        .collect();
    let why = format!(
        "the hand stays at {} m whatever the joints (within {FLAT} of the arm's size), so the task space is {} (body.axes)",
        stays.join(", "),
        kept.iter().map(|a| axis_name(a.index())).collect::<Vec<_>>().join(", ")
    );
    Ok(Some((kept, why)))
}

/// The target region around a home's hand position `x_home`: a box of ±30 % of the arm's size
/// (`ws`), within what the arm reaches; corners rounded as the config writes them.
fn target_box(x_home: &[f64], ws: &Workspace) -> (Vec<f64>, Vec<f64>) {
    let half = 0.3 * ws.size();
    let lo = (0..x_home.len())
        .map(|i| round((x_home[i] - half).max(ws.lo[i])))
        .collect();
    let hi = (0..x_home.len())
        .map(|i| round((x_home[i] + half).min(ws.hi[i])))
        .collect();
    (lo, hi)
}

/// A second home for associative goal babbling (`--agb`): the posture that puts the hand where
/// `q_home` puts it (`x_home`) on another solution branch — of the solutions damped least
/// squares finds from 300 random starts (each keeping 2 % of every joint's range from its limits
/// and a third of the home's manipulability), those at least half as far from `q_home` as the
/// farthest; of them the one of most manipulability, less where it comes within a quarter of a
/// joint's range of a limit. Far in joint space, each joint weighted by how much it moves the
/// hand at the home (so that turning a wrist about the hand's point counts for nothing). `None`
/// if none lies more than 0.5 rad (weighted) away.
fn other_branch(model: &dyn Kinematics, q_home: &[f64], x_home: &[f64]) -> Option<Vec<f64>> {
    other_branches(model, q_home, x_home).into_iter().next()
}

/// The least room to the limits (a share of each joint's range) a second home is chosen with, one
/// candidate each ([`other_branches`]): how near a limit a home learns well differs by arm (the
/// xArm 6's best second home keeps 15 % of every range, the iiwa's and the Panda's lie nearer a
/// limit), so [`trial_configs`] tries them.
const ROOMS: [f64; 4] = [0.02, 0.1, 0.15, 0.2];

/// [`other_branch`]'s choice for each least room of [`ROOMS`] (at least 2 % first), `None` where no
/// posture keeps it.
fn branch_picks(model: &dyn Kinematics, q_home: &[f64], x_home: &[f64]) -> [Option<Vec<f64>>; ROOMS.len()] {
    let limits = model.limits();
    let (lo, hi) = (limits.min(), limits.max());
    let search = ReachSearch {
        tolerance: 1e-5,
        starts: 1,
        iterations: 300,
    };
    let floor = ik::manipulability(model, q_home) / 3.0;
    // Each joint's share of the hand's motion at the home (its Jacobian column's norm over the
    // largest): a wrist that only turns the hand about its own point makes no other branch.
    let mut jac = nalgebra::DMatrix::zeros(model.n(), model.m());
    model.jacobian_unchecked(q_home, x_home, &mut jac);
    let norms: Vec<f64> = (0..model.m()).map(|j| jac.column(j).norm()).collect();
    let top = norms.iter().cloned().fold(0.0, f64::max).max(1e-12);
    let weight: Vec<f64> = norms.iter().map(|v| v / top).collect();
    let apart = |q: &[f64]| {
        q.iter()
            .zip(q_home)
            .zip(&weight)
            .map(|((a, b), w)| (w * (a - b)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut rng = stream(0, 4, Stream::Targets);
    // Every solution found: (the posture, how far from the home, its manipulability, its
    // smallest distance to a limit as a share of that joint's range).
    let mut found: Vec<(Vec<f64>, f64, f64, f64)> = Vec::new();
    for _ in 0..300 {
        let start: Vec<f64> = (0..model.m()).map(|j| rng.random_range(lo[j]..=hi[j])).collect();
        let Some(q) = ik::solve_from(model, x_home, start, &search) else {
            continue;
        };
        let room = (0..q.len())
            .map(|j| (q[j] - lo[j]).min(hi[j] - q[j]) / (hi[j] - lo[j]))
            .fold(f64::INFINITY, f64::min);
        let w = ik::manipulability(model, &q);
        if room >= 0.02 && w >= floor {
            let d = apart(&q);
            found.push((q, d, w, room));
        }
    }
    // Another branch: at least half as far from the home as the farthest solution (and 0.5
    // rad); of those, the one that moves the hand most freely, less where it comes nearer to a
    // limit than a quarter of that joint's range (the middle half, as the first home).
    ROOMS.map(|least| {
        let room_ok: Vec<&(Vec<f64>, f64, f64, f64)> = found.iter().filter(|f| f.3 >= least).collect();
        let far = room_ok.iter().map(|f| f.1).fold(0.0, f64::max);
        room_ok
            .into_iter()
            .filter(|f| f.1 > 0.5 && f.1 >= 0.5 * far)
            .map(|(q, _, w, room)| (w * (room / 0.25).min(1.0), q))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, q)| q.iter().map(|v| round(*v)).collect::<Vec<f64>>())
    })
}

/// [`branch_picks`] each once, best by [`other_branch`]'s measure first: the candidates for the
/// second home.
fn other_branches(model: &dyn Kinematics, q_home: &[f64], x_home: &[f64]) -> Vec<Vec<f64>> {
    let mut picks: Vec<Vec<f64>> = Vec::new();
    for q in branch_picks(model, q_home, x_home).into_iter().flatten() {
        if !picks.contains(&q) {
            picks.push(q);
        }
    }
    picks
}

/// Epochs of a config `init` writes (of its 100 samples each; with `--agb` half at each home).
const EPOCHS: usize = 200;
/// Epochs of each [`trial_configs`] run: 20 at each home.
const TRIAL_EPOCHS: usize = 40;
/// Repetitions of each [`trial_configs`] run.
const TRIAL_REPS: u64 = 2;

/// For choosing a pair of homes for `--agb` among candidates: each of the configs `texts` (one
/// per pair, [`TRIAL_EPOCHS`] epochs) runs [`TRIAL_REPS`] repetitions on the noise-free model; returns each
/// one's mean final RMSE (m) of the network's feedback queries from both homes. How near a limit a
/// home still learns well differs by arm, and a short run shows it (docs/design.md §14).
fn trial_configs(texts: &[String], dir: &Path) -> Result<Vec<f64>, InitError> {
    let mut rmse = Vec::with_capacity(texts.len());
    for text in texts {
        // Noise-free: the trial compares the homes' geometry (what each reaches within the limits),
        // and the robot's noise would only blur the ranking.
        let noise_free = ["body.noise_sigma=0.0".to_string()];
        let cfg = config::check_source(Some((text, "a trial config")), dir, None, &noise_free)?;
        let prepared = Prepared::new(cfg)?;
        let runs: Vec<f64> = (0..TRIAL_REPS)
            .into_par_iter()
            .map(|rep| {
                crate::run::run(&prepared, 1, rep, &mut |_| {})
                    .map(|r| r.oarbf.as_ref().map_or(r.train.rmse(), |o| o.train_rmse()))
                    .map_err(|e| InitError::Invalid(format!("a trial run of a candidate pair of homes: {e}")))
            })
            .collect::<Result<_, _>>()?;
        rmse.push(runs.iter().sum::<f64>() / runs.len() as f64);
    }
    Ok(rmse)
}

/// `text` as `#` comment lines of at most 100 columns.
fn comment(w: &mut String, text: &str) {
    let mut line = String::from("#");
    for word in text.split(' ') {
        if line.len() + 1 + word.len() > 100 && line.len() > 1 {
            let _ = writeln!(w, "{line}");
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    let _ = writeln!(w, "{line}");
}

/// One table of a config, `[name]`, as TOML.
fn section_toml<T: serde::Serialize>(name: &str, value: &T) -> String {
    let mut t = toml::Table::new();
    t.insert(
        name.into(),
        toml::Value::try_from(value).unwrap_or(toml::Value::Table(Default::default())),
    );
    toml::to_string(&t).unwrap_or_default()
}

/// A home posture with good manipulability near the middle of the joint ranges: the best of
/// [`home_candidates`].
fn comfortable_home(model: &dyn Kinematics) -> Vec<f64> {
    home_candidates(model).swap_remove(0).1
}

/// The middle of the joint ranges and 400 postures drawn within the middle half of every range,
/// by manipulability, best first.
fn home_candidates(model: &dyn Kinematics) -> Vec<(f64, Vec<f64>)> {
    let limits = model.limits();
    let mid = limits.mid();
    let mut rng = stream(0, 0, Stream::Targets);
    // A manipulability that is not a number ranks last.
    let score = |q: &[f64]| {
        Some(ik::manipulability(model, q))
            .filter(|w| !w.is_nan())
            .unwrap_or(f64::NEG_INFINITY)
    };
    let mut all = vec![(score(&mid), mid.clone())];
    for _ in 0..400 {
        let q: Vec<f64> = (0..model.m())
            .map(|j| {
                let half = 0.25 * (limits.max()[j] - limits.min()[j]);
                (mid[j] + rng.random_range(-half..=half)).clamp(limits.min()[j], limits.max()[j])
            })
            .collect();
        all.push((score(&q), q));
    }
    // Stable: of equal manipulability the earlier drawn first.
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    all
}

/// With `--agb` and no home given, when the comfortable home's hand position has one solution
/// branch within the limits (an industrial arm's elbow-down branch is often outside them): for
/// each least room of [`ROOMS`], the best of [`home_candidates`] whose hand position has a second
/// branch that keeps that room, each once, best first.
fn two_branch_homes(model: &dyn Kinematics) -> Vec<Vec<f64>> {
    let mut x = vec![0.0; model.n()];
    let mut found: [Option<Vec<f64>>; ROOMS.len()] = Default::default();
    for (_, q) in home_candidates(model) {
        model.fk_unchecked(&q, &mut x);
        for (slot, pick) in found.iter_mut().zip(branch_picks(model, &q, &x)) {
            if slot.is_none() && pick.is_some() {
                *slot = Some(q.clone());
            }
        }
        if found.iter().all(Option::is_some) {
            break;
        }
    }
    let mut homes: Vec<Vec<f64>> = Vec::new();
    for q in found.into_iter().flatten() {
        if !homes.contains(&q) {
            homes.push(q);
        }
    }
    homes
}

/// Makes the config (see the module docs); `dir` is where it will be written (for the check).
pub fn init(opts: &InitOptions, dir: &Path) -> Result<Init, InitError> {
    let bad = |m: String| InitError::Invalid(m);
    let mut raw = robot_body(&opts.robot)?.ok_or_else(|| {
        bad(format!(
            "--robot {}: init needs a model (baxter-left, urdf:PATH#END_LINK or a preset's name), not a remote robot",
            opts.robot
        ))
    })?;
    if let Some(sigma) = opts.noise {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(bad(format!(
                "--noise should be a standard deviation in metres >= 0, but is {sigma}"
            )));
        }
        match &mut raw {
            RawBody::Planar { noise_sigma, .. }
            | RawBody::Urdf { noise_sigma, .. }
            | RawBody::BaxterLeft { noise_sigma } => *noise_sigma = sigma,
        }
    }
    let mut spec = raw.build(Path::new("."))?;
    let mut ws = Workspace::estimate(spec.model.as_ref(), 4000, &mut stream(0, 1, Stream::Targets));
    // A hand that moves in a plane (or on a line) of the root frame: the constant coordinates
    // are left out of the task space (`body.axes`), where they would be a dimension without
    // information; a plane tilted against the frame's axes is refused.
    let flat = flat_coordinates(&raw, spec.model.as_ref(), &ws)?;
    if let (Some((kept, _)), RawBody::Urdf { axes, .. }) = (&flat, &mut raw) {
        *axes = Some(kept.clone());
        spec = raw.build(Path::new("."))?;
        ws = Workspace::estimate(spec.model.as_ref(), 4000, &mut stream(0, 1, Stream::Targets));
    }
    // The URDF's path relative to the config's folder when the file is in it, so that the two
    // can move together.
    if let RawBody::Urdf { path, .. } = &mut raw {
        if let Some(rel) = std::path::absolute(dir).ok().and_then(|d| path.strip_prefix(d).ok()) {
            *path = rel.to_path_buf();
        }
    }
    let model = spec.model.as_ref();
    let (m, n) = (model.m(), model.n());
    let names = model.joint_names();
    if m < n {
        return Err(bad(format!(
            "the arm has {m} joint{} ({}) but its hand moves in {n} dimensions ({}): what it reaches is a curve or a surface, which a grid of targets cannot sample; goal babbling needs at least as many joints as task coordinates",
            if m == 1 { "" } else { "s" },
            names.join(", "),
            model.task_names().join(", ")
        )));
    }
    // The arm's size: half the largest side of its workspace (its mount's offset aside).
    let size = |w: &Workspace| w.size();
    // The home posture: given, solved for, or init's own choice; with `--agb`, when init's choice
    // has one solution branch at its hand position, the candidates that have two.
    let (firsts, how) = match (&opts.home_q, &opts.home_x) {
        (Some(q), _) => {
            if q.len() != m {
                return Err(bad(format!(
                    "--home-q has {} values, but the arm has {m} joints ({})",
                    q.len(),
                    names.join(", ")
                )));
            }
            config::check_posture("--home-q", q, model.limits(), &mut Vec::new())?;
            (vec![q.clone()], "as given".to_string())
        }
        (None, Some(x)) => {
            if x.len() != n {
                return Err(bad(format!(
                    "--home-x has {} values, but the arm's hand has {n} coordinates",
                    x.len()
                )));
            }
            let search = ReachSearch {
                tolerance: 1e-4,
                starts: 60,
                iterations: 300,
            };
            let q = ik::solve(model, x, &search, &mut stream(0, 2, Stream::Targets)).ok_or_else(|| {
                bad(format!(
                    "--home-x {}: no posture within the joint limits reaches it (the hand stays within {}); is it in metres, in the root frame?",
                    list(x),
                    ws.describe()
                ))
            })?;
            (vec![q], format!("solved by numerical IK for the hand at {}", list(x)))
        }
        (None, None) => {
            let q = comfortable_home(model);
            let mut x = vec![0.0; n];
            model.fk_unchecked(&q, &mut x);
            let one_branch = || other_branch(model, &q, &x).is_none();
            let two = if opts.agb && opts.second_home.is_none() && one_branch() {
                two_branch_homes(model)
            } else {
                Vec::new()
            };
            if two.is_empty() {
                (
                    vec![q],
                    "the posture of best manipulability near the middle of the joint ranges".to_string(),
                )
            } else {
                (
                    two,
                    "the posture of best manipulability near the middle of the joint ranges whose hand position the arm also reaches on another solution branch (the best one's has a single branch within the limits)".to_string(),
                )
            }
        }
    };
    let name = opts.name.clone().unwrap_or_else(|| match &raw {
        RawBody::Urdf { path, .. } => path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "arm".into()),
        RawBody::BaxterLeft { .. } => "baxter-left".into(),
        RawBody::Planar { .. } => opts.robot.clone(),
    });
    let name: String = name
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    // The parameters: goalbabble's defaults (those of the preset planar10), in units of the arm's
    // size (`scale = "auto"`), so nothing is scaled by hand (docs/design.md §11).
    let defaults = config::parse(None, Some("planar10"), &[])?;
    let demo = opts.demonstration.as_ref();
    if let Some(postures) = demo {
        for (i, p) in postures.iter().enumerate() {
            if p.len() != m {
                return Err(bad(format!(
                    "--demonstration row {}: {} values, but the arm has {m} joints",
                    i + 1,
                    p.len()
                )));
            }
        }
    }
    // The grid's spacing from the box of the demonstrated hand positions, if there are some.
    let demo_spacing = demo.map(|postures| {
        let mut x = vec![0.0; n];
        let (mut dlo, mut dhi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
        for p in postures {
            model.fk_unchecked(p, &mut x);
            for i in 0..n {
                dlo[i] = dlo[i].min(x[i]);
                dhi[i] = dhi[i].max(x[i]);
            }
        }
        let dside = (0..n).map(|i| dhi[i] - dlo[i]).fold(0.0, f64::max);
        round(dside / if n == 3 { 6.5 } else { 10.0 }).max(1e-3)
    });
    // The target region of a home: a box around its hand position, ±30 % of the arm's size,
    // within what the arm reaches; goals ~0.15 of the box's side apart in 3D (0.1 in 2D): with
    // one-step trials the samples gather at the goals, and a finer grid than 1/4 of the side
    // lowered the test error by 10–40 % on four arms (docs/results.md, "goalbabble's learner and
    // the paper's scheme").
    let region = |q: &[f64]| {
        let mut x = vec![0.0; n];
        model.fk_unchecked(q, &mut x);
        let (lo, hi) = target_box(&x, &ws);
        let side = (0..n).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        let spacing = demo_spacing.unwrap_or_else(|| round(side / if n == 3 { 6.5 } else { 10.0 }));
        (x, lo, hi, spacing)
    };
    // Associative goal babbling: pairs of homes (the first, one on another solution branch for the
    // same hand position), and the network and goal choice of the preset baxter-agb (the same as
    // planar10-agb-interest's).
    let agb_preset = (opts.agb || opts.second_home.is_some())
        .then(|| config::parse(None, Some("baxter-agb"), &[]))
        .transpose()?;
    let mut pairs: Vec<(usize, Vec<f64>)> = Vec::new();
    if agb_preset.is_some() {
        for (i, first) in firsts.iter().enumerate() {
            let seconds = match &opts.second_home {
                Some(q) => {
                    if q.len() != m {
                        return Err(bad(format!(
                            "--second-home has {} values, but the arm has {m} joints ({})",
                            q.len(),
                            names.join(", ")
                        )));
                    }
                    config::check_posture("--second-home", q, model.limits(), &mut Vec::new())?;
                    vec![q.clone()]
                }
                None => other_branches(model, first, &region(first).0),
            };
            pairs.extend(seconds.into_iter().map(|q2| (i, q2)));
        }
        if pairs.is_empty() {
            return Err(bad(format!(
                "--agb: no second posture for the home's hand position {} lies on another solution branch (more than 0.5 rad from the home, 2 % of every range from the limits); give one with --second-home",
                list(&region(&firsts[0]).0)
            )));
        }
    }
    let config_text = |first: &[f64], agb: Option<(&[f64], &str, &RawConfig)>, epochs: usize, spacing: f64| {
        let (x_home, lo, hi, _) = region(first);
        // Not measured with two homes: an AGB config explores every joint fully.
        let joint_noise = if agb.is_none() {
            joint_noise(model, first)
        } else {
            Vec::new()
        };
        compose(&Compose {
            name: &name,
            robot: &opts.robot,
            body: &raw,
            names: &names,
            q_home: first,
            how: &how,
            x_home: &x_home,
            ws: &ws,
            n,
            defaults: &defaults,
            lo: &lo,
            hi: &hi,
            spacing,
            demo,
            flat: flat.as_ref().map(|f| f.1.as_str()),
            agb,
            epochs,
            joint_noise: &joint_noise,
        })
    };
    // The pair: the only one, or the one whose short AGB run on the noise-free model learns best.
    let (chosen, trial) = match (&agb_preset, pairs.len()) {
        (Some(preset), k) if k > 1 => {
            let texts: Vec<String> = pairs
                .iter()
                .map(|(i, q2)| {
                    let first = &firsts[*i];
                    config_text(first, Some((q2, "a candidate", preset)), TRIAL_EPOCHS, region(first).3)
                })
                .collect();
            let rmse = trial_configs(&texts, dir)?;
            let best = (0..k).min_by(|&a, &b| rmse[a].total_cmp(&rmse[b])).unwrap_or(0);
            let figures: Vec<String> = rmse.iter().map(|e| format!("{:.1}", 1000.0 * e)).collect();
            (best, Some(figures.join(" / ")))
        }
        _ => (0, None),
    };
    let q_home = pairs
        .get(chosen)
        .map_or_else(|| firsts[0].clone(), |(i, _)| firsts[*i].clone());
    let (x_home, lo, hi, mut spacing) = region(&q_home);
    let agb = match (agb_preset, pairs.get(chosen)) {
        (Some(preset), Some((_, q2))) => {
            let q2 = q2.clone();
            let d = goalbabble::distance(&q2, &q_home);
            let mut how2 = match (&opts.second_home, trial) {
                (Some(_), _) => "as given".to_string(),
                (None, None) => format!("the hand where the first home puts it, on another solution branch {d:.2} rad away (found by damped least squares from 300 starts: far from the first, free to move, clear of the limits)"),
                (None, Some(figures)) => format!(
                    "the hand where the first home puts it, on another solution branch {d:.2} rad away (found by damped least squares from 300 starts: far from the first, free to move, clear of the limits; of {} such pairs of homes, kept 2–20 % of every range from the limits, the one whose associative goal babbling learned best in a trial on the model, {TRIAL_EPOCHS} epochs: {figures} mm)",
                    pairs.len()
                ),
            };
            // A second home near a limit clips the exploration around it.
            let (lo_q, hi_q) = (model.limits().min(), model.limits().max());
            let near: Vec<String> = (0..m)
                .filter_map(|j| {
                    let d = (q2[j] - lo_q[j]).min(hi_q[j] - q2[j]);
                    (d < 0.15 * (hi_q[j] - lo_q[j])).then(|| format!("{} ({d:.2} rad)", names[j]))
                })
                .collect();
            if !near.is_empty() {
                how2 = format!(
                    "{how2}; it lies near the limits of {}, where exploration is clipped and the second phase may learn less",
                    near.join(", ")
                );
            }
            Some((q2, how2, preset))
        }
        _ => None,
    };
    for _ in 0..4 {
        let text = config_text(
            &q_home,
            agb.as_ref().map(|(q, how, cfg)| (q.as_slice(), how.as_str(), cfg)),
            EPOCHS,
            spacing,
        );
        let cfg = config::check_source(Some((&text, "the generated config")), dir, None, &[])?;
        let prepared = Prepared::new(cfg)?;
        let targets = prepared.train.len();
        if targets >= if n == 3 { 30 } else { 40 } {
            let mut summary = vec![
                format!(
                    "{name}: {m} joints ({}), hand in {} dimensions; the hand stays within {}",
                    names.join(", "),
                    n,
                    ws.describe()
                ),
                format!("home posture {} ({how}), the hand there at {} m", list(&q_home), list(&x_home)),
                match demo {
                    Some(p) => format!(
                        "{targets} training targets on a grid in the box of {} demonstrated postures; {} test targets in it",
                        p.len(),
                        prepared.test.len()
                    ),
                    None => format!(
                        "{targets} training targets on a {spacing} m grid in the box {} – {} m around the home's hand, reachable only; {} test targets there",
                        list(&lo),
                        list(&hi),
                        prepared.test.len()
                    ),
                },
                format!(
                    "goalbabble's default parameters, lengths in units of the arm's size (scale = \"auto\": {:.3} m, half its workspace's largest side)",
                    size(&ws)
                ),
                "edit first: [home] q (a posture the arm can rest in safely), the target region, and body.noise_sigma (the robot's repeatability)".into(),
            ];
            if let Some((_, why)) = &flat {
                summary.insert(1, why.clone());
            }
            if let Some((q2, how2, _)) = &agb {
                let at = summary.len() - 2;
                summary.insert(
                    at,
                    format!(
                        "associative goal babbling from two homes, {} epochs each; the second {} ({how2})",
                        EPOCHS / 2,
                        list(q2)
                    ),
                );
            }
            return Ok(Init {
                name,
                toml: text,
                summary,
            });
        }
        spacing = round(spacing * 0.6);
    }
    Err(bad(format!(
        "too few of the targets around the home's hand position {} are reachable; give --home-q, --home-x or --demonstration",
        list(&x_home)
    )))
}

/// The kernel width `s` (in units of the arm's size) of a config with the RLS fit, narrower than
/// planar10's 0.1 (docs/design.md §3). On ten arms that are their URDF (20 repetitions of seeds
/// 2001 and 5001, 2.5 mm noise) 0.09 learned 1–7 % better than 0.1 after 5 000 samples and 5–14 %
/// after 20 000; 0.08 better still after 20 000, but on a robot that is not its model (seed 6001)
/// 10–28 % worse after 2 000 samples and up to 11 % after 20 000, where 0.09 stayed within 5 % of
/// 0.1. planar10's annealed step, with 10 joints for a 2-D hand, was worse at 0.08.
pub const RLS_WIDTH: f64 = 0.09;

/// The replay passes per epoch of a config with the RLS fit, more than planar10's 3 (docs/design.md
/// §3; no robot time): on ten arms that are their URDF (20 repetitions of seed 5001, 2.5 mm
/// noise) 8 passes learned 6–17 % better after 5 000 samples and 6–12 % after 20 000, and on a
/// robot that is not its model (seed 6001) 11–17 % after 2 000 and 10–19 % after 20 000; 12 and
/// 16 passes added little. More passes need the RLS fit's restart of a covariance that is no
/// longer positive definite (`Llm`'s RLS step), which they would otherwise reach on `wall3`.
pub const RLS_REPLAY_PASSES: usize = 8;

/// The samples after which a config with the RLS fit refines the prototypes of an arm of at most
/// [`RLS_REFINE_SIZE`] (`llm.refine_after`, docs/design.md §3): `r` and `s` then shrink as
/// `(t₀ / t)^0.2`. After 20 000 samples (20 repetitions, 2.5 mm noise, seeds 2001 and 5001) it
/// learned the iiwa, the Panda, arm6, xArm 6, `wall3`, `scara4`, Baxter and the large `ind16` and
/// `big6` 10–35 % better; the 0.4 m `desk5`, learned below the sensor's noise, 13 % worse. 500 and
/// 1 000 were better after 5 000 samples on those arms, but on a robot that is not its model
/// (seed 6001) 4–10 % worse after 2 000; from 2 000 the first 2 000 samples are the same as without.
pub const RLS_REFINE_AFTER: u64 = 2000;

/// The arm's size `S` (m, `scale = "auto"`) above which refinement starts earlier, after
/// `RLS_REFINE_AFTER · RLS_REFINE_SIZE / S` samples ([`refine_after`]): the sensor's noise is a
/// smaller share of a larger arm, whose prototypes can be finer for the same noise. On four arms
/// of 1.6–4.2 m reach (`ind16`, `big6`, arm6 scaled to 2.6 m, xArm 6 scaled to 4.2 m; 20
/// repetitions, 2.5 mm noise, seeds 2001 and 5001) the test error fell 3–12 % after 20 000
/// samples and 5–17 % after 5 000, against 2 000 samples on every arm (2–9 % on two more test
/// sets of seed 2001); `big6` had one collapse the guard undid in 20 runs on each seed, none
/// before. For arms below 1 m the later start an inverse rule would give measured mixed (`desk5`
/// 3 % better, `wall3` and xArm 6 1–4 % worse), so they keep 2 000.
pub const RLS_REFINE_SIZE: f64 = 1.0;

/// The fewest samples before refinement, whatever the arm's size: on `big6` refining after 500 or
/// 600 samples had 1–3 collapses in 20 runs the guard had to undo, where 2 000 had none.
pub const RLS_REFINE_MIN: u64 = 500;

/// `llm.refine_after` for an arm of size `size` (m): [`RLS_REFINE_AFTER`] up to
/// [`RLS_REFINE_SIZE`], then in inverse proportion to the size, in hundreds of samples, at least
/// [`RLS_REFINE_MIN`].
pub fn refine_after(size: f64) -> u64 {
    let t = RLS_REFINE_AFTER as f64 * (RLS_REFINE_SIZE / size).min(1.0);
    if !t.is_finite() {
        return RLS_REFINE_AFTER;
    }
    (((t / 100.0).round() as u64) * 100).max(RLS_REFINE_MIN)
}

/// The exploratory noise's factor on a redundant joint (docs/design.md §12): on the KUKA iiwa and
/// the Franka Panda (20 repetitions, 2.5 mm noise) 0.1 and 0 on the upper-arm roll learned as
/// well, 0.3 less well; 0.1 keeps the joint free to help where the others cannot.
pub const REDUNDANT_NOISE: f64 = 0.1;
/// A joint outside the main ones is redundant when its Jacobian column at the home is at least this
/// share of the smallest main joint's: the upper-arm roll of a 7-joint arm (0.9–1.1 on the iiwa
/// and the Panda); a wrist joint moves the hand far less (at most 0.4 on the arms of `tests/urdf`),
/// and damping the wrists of 6-joint arms made them worse.
pub const REDUNDANT_LEVER: f64 = 0.5;

/// Each joint's factor on the exploratory noise for an arm resting at `q_home` (docs/design.md
/// §12), from the model's Jacobian `J` there: the main joints are the `n` whose columns span the
/// most volume (chosen greedily, each the largest column left after projecting out those before);
/// a joint outside them whose column is at least [`REDUNDANT_LEVER`] of the smallest main column
/// moves the hand as much as they do but is not needed to span its space, so its noise mostly
/// swivels the arm about its own hand: it gets [`REDUNDANT_NOISE`], every other joint 1. Empty when
/// no joint is redundant.
pub fn joint_noise(model: &dyn Kinematics, q_home: &[f64]) -> Vec<f64> {
    let (m, n) = (model.m(), model.n());
    let jac = ik::jacobian(model, q_home);
    if m <= n || !jac.iter().all(|v| v.is_finite()) {
        return Vec::new();
    }
    let mut rest = jac.clone();
    let mut main = Vec::new();
    for _ in 0..n {
        let Some((j, norm)) = (0..m)
            .filter(|j| !main.contains(j))
            .map(|j| (j, rest.column(j).norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
        else {
            break;
        };
        if norm < 1e-9 {
            break;
        }
        main.push(j);
        let u = rest.column(j) / norm;
        for k in 0..m {
            let along = rest.column(k).dot(&u);
            let mut col = rest.column_mut(k);
            col.axpy(-along, &u, 1.0);
        }
    }
    if main.len() < n {
        return Vec::new();
    }
    let smallest = main.iter().map(|&j| jac.column(j).norm()).fold(f64::INFINITY, f64::min);
    let factors: Vec<f64> = (0..m)
        .map(|j| {
            if !main.contains(&j) && jac.column(j).norm() >= REDUNDANT_LEVER * smallest {
                REDUNDANT_NOISE
            } else {
                1.0
            }
        })
        .collect();
    if factors.iter().all(|&f| f == 1.0) {
        Vec::new()
    } else {
        factors
    }
}

struct Compose<'a> {
    name: &'a str,
    robot: &'a str,
    body: &'a RawBody,
    names: &'a [String],
    q_home: &'a [f64],
    how: &'a str,
    x_home: &'a [f64],
    ws: &'a Workspace,
    n: usize,
    defaults: &'a RawConfig,
    lo: &'a [f64],
    hi: &'a [f64],
    spacing: f64,
    demo: Option<&'a Vec<Vec<f64>>>,
    /// Why `body.axes` leaves coordinates out, if it does.
    flat: Option<&'a str>,
    /// With `--agb`: the second home, how it was chosen, and the preset whose network and goal
    /// choice the config takes.
    agb: Option<(&'a [f64], &'a str, &'a RawConfig)>,
    /// Epochs of the run (with `agb`, half at each home).
    epochs: usize,
    /// Each joint's factor on the exploratory noise ([`joint_noise`]; empty: none written).
    joint_noise: &'a [f64],
}

/// The config's text, every field written out and commented.
fn compose(c: &Compose) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "# goalbabble config for {}, written by `goalbabble init --robot {}`.",
        c.name, c.robot
    );
    let _ = writeln!(
        w,
        "# It runs as it is: `goalbabble run {}.toml`. Edit first: [home] q (a posture the arm can",
        c.name
    );
    let _ = writeln!(
        w,
        "# rest in safely), the target region ([train_targets], [test_targets]) and body.noise_sigma"
    );
    let _ = writeln!(
        w,
        "# (the robot's repeatability). Every field is listed; docs/config.md says what each means."
    );
    let _ = writeln!(w, "# The arm's hand stays within {}.", c.ws.describe());
    let _ = writeln!(w, "name = {:?}", c.name);
    let _ = writeln!(
        w,
        "description = \"{} learning its inverse kinematics by goal babbling\"",
        c.name
    );
    let _ = writeln!(w, "seed = 1");
    let _ = writeln!(w, "target_seed = 7");
    let _ = writeln!(
        w,
        "# The arm's size, the unit of the lengths in [llm] and [explore]: \"auto\" is half the"
    );
    let _ = writeln!(w, "# largest side of its workspace.");
    let _ = writeln!(w, "scale = \"auto\"\n");
    if let Some(why) = c.flat {
        let mut chars = why.chars();
        let first: String = chars.next().map(|f| f.to_uppercase().collect()).unwrap_or_default();
        comment(w, &format!("{first}{}.", chars.as_str()));
    }
    let _ = writeln!(w, "{}", body_toml(c.body).trim_end());
    let _ = writeln!(w, "\n[home]");
    let _ = writeln!(w, "# The home posture (rad; joints {}), {}:", c.names.join(", "), c.how);
    let _ = writeln!(w, "# the hand is there at {} m.", list(c.x_home));
    let _ = writeln!(w, "q = {}\n", list(c.q_home));
    let d = c.defaults;
    let (l, e) = (&d.llm, &d.explore);
    let _ = writeln!(w, "[llm]");
    let _ = writeln!(
        w,
        "# goalbabble's defaults (docs/config.md); lengths in units of the arm's size (scale, above)."
    );
    let _ = writeln!(
        w,
        "# How the local maps are fitted (\"rls\"; \"gradient\": the paper's step, with η and the maps' rate"
    );
    let _ = writeln!(w, "# per size²), insertion radius r, kernel width s, cutoff (in s).");
    // The RLS fit, with its own width and replay passes, learns arms in 3-D in fewer movements
    // (docs/results.md, "Fewer movements"); an AGB config keeps planar10's gradient step, width
    // and passes, which measured as good as RLS at 20 000 samples and better before.
    let rls = c.agb.is_none();
    let (fit, width) = if rls {
        let _ = writeln!(
            w,
            "# With the RLS fit s = {RLS_WIDTH}, narrower than planar10's {}, learned arms in 3-D better (docs/design.md §3).",
            l.width
        );
        ("\"rls\"", RLS_WIDTH)
    } else {
        ("\"gradient\"", l.width)
    };
    let _ = writeln!(
        w,
        "fit = {fit}\neta = {}\nradius = {}\nwidth = {width}\ncutoff = {}\nmap_rate = {:?}",
        l.eta, l.radius, l.cutoff, l.map_rate
    );
    if rls {
        let size = c.ws.size();
        let t0 = refine_after(size);
        let _ = writeln!(
            w,
            "# After {t0} samples r and s shrink as (t₀ / t)^0.2: new prototypes fill in (docs/design.md §3).{}\nrefine_after = {t0}",
            if t0 < RLS_REFINE_AFTER {
                format!("\n# {RLS_REFINE_AFTER} for arms up to {RLS_REFINE_SIZE} m; this arm's size is {size:.2} m, so earlier.")
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(w);
    let _ = writeln!(w, "[explore]");
    let _ = writeln!(
        w,
        "# Exploratory noise σ (rad per size) and the σ_Δ of its drift; one-step trials."
    );
    let _ = writeln!(w, "sigma = {}\nsigma_delta = {}", e.sigma, e.sigma_delta);
    let _ = writeln!(w, "path_steps = {}\nstep_length = {:?}", e.path_steps, e.step_length);
    let _ = writeln!(w, "# Home returns anchor the solution the arm learns.");
    let _ = writeln!(w, "p_home = {}\nhome_steps = {}", e.p_home, e.home_steps);
    let _ = writeln!(w, "# A cap on w_eff = |Δx|/|Δq| (size per rad; inf: none).");
    let _ = writeln!(w, "w_eff_cap = {}", e.w_eff_cap);
    let _ = writeln!(w, "noise_at_goal = {}", e.noise_at_goal);
    let _ = writeln!(
        w,
        "# Noise-free probe trials measure each goal's competence; the noise shrinks with it."
    );
    let _ = writeln!(w, "probe = {}\nreference_error = {}", e.probe, e.reference_error);
    if !c.joint_noise.is_empty() {
        let damped: Vec<&str> = c
            .names
            .iter()
            .zip(c.joint_noise)
            .filter(|(_, &f)| f < 1.0)
            .map(|(name, _)| name.as_str())
            .collect();
        let _ = writeln!(
            w,
            "# Each joint's factor on the noise: {} moves the hand as much as the main joints but is not\n# needed to span its space; its noise mostly swivels the arm about the hand (docs/design.md §12).",
            damped.join(", ")
        );
        let _ = writeln!(w, "joint_noise = {}", list(c.joint_noise));
    }
    let _ = writeln!(
        w,
        "# Readings farther than this from home (m) are refused; 0: 10 × the arm's reach."
    );
    let _ = writeln!(w, "plausible_distance = 0.0\n");
    let _ = writeln!(
        w,
        "[schedule]\n# {1} epochs of {0} executed samples.\nepochs = {1}\nsamples_per_epoch = {0}\n",
        d.schedule.samples_per_epoch, c.epochs
    );
    if let Some((_, _, agb)) = c.agb {
        let _ = writeln!(
            w,
            "# Associative goal babbling (docs/design.md §14): the network and goal choice of the preset\n# baxter-agb, which the 10R arm's planar10-agb-interest shares."
        );
        let _ = writeln!(w, "{}", section_toml("selector", &agb.selector).trim_end());
        let _ = writeln!(w);
        let _ = writeln!(w, "{}", section_toml("oarbf", &agb.oarbf).trim_end());
        let _ = writeln!(w);
    } else {
        let _ = writeln!(w, "[selector]");
        let _ = writeln!(
            w,
            "# Random goals measured as well as the paper's interest-driven selection on new arms"
        );
        let _ = writeln!(
            w,
            "# (docs/results.md, \"New arms from their URDF\"); for that, write kind = \"interest\" with"
        );
        let _ = writeln!(w, "# lambda = 0.5, gamma = 0.5, rule = \"max\", include_home = true.");
        let _ = writeln!(w, "kind = \"random\"\n");
        let _ = writeln!(
            w,
            "# No [oarbf] table: no associative network learns alongside (`--agb` adds goalbabble's).\n"
        );
    }
    let _ = writeln!(
        w,
        "[replay]\n# Each epoch's samples replayed at its end (online episodic mental replay; no robot time)."
    );
    let passes = if rls {
        let _ = writeln!(
            w,
            "# With the RLS fit {RLS_REPLAY_PASSES} passes, planar10's {} with its gradient step (docs/design.md §3).",
            d.replay.passes
        );
        RLS_REPLAY_PASSES
    } else {
        d.replay.passes
    };
    let _ = writeln!(w, "enabled = {}\npasses = {passes}\n", d.replay.enabled);
    let g = &d.guard;
    let _ = writeln!(
        w,
        "[guard]\n# A collapse (an epoch's or a goal's error 3 × its best, above 1 % of the size) is\n# recovered from: back to the last healthy estimate and home, at the same learning rate."
    );
    let _ = writeln!(w, "recover = {}\n", g.recover);

    match c.demo {
        Some(postures) => {
            let rows: Vec<String> = postures.iter().map(|p| format!("  {},", list(p))).collect();
            let _ = writeln!(
                w,
                "[train_targets]\n# A grid in the box around the hand positions of the demonstrated postures."
            );
            let _ = writeln!(
                w,
                "kind = \"demonstration\"\nfill = \"grid\"\nspacing = {}\nreachable_only = true",
                c.spacing
            );
            let _ = writeln!(w, "postures = [\n{}\n]\n", rows.join("\n"));
            let _ = writeln!(w, "[test_targets]\n# Random points in the same box, held out.");
            let _ = writeln!(
                w,
                "kind = \"demonstration\"\nfill = \"random\"\ncount = 100\nreachable_only = true"
            );
            let _ = writeln!(w, "postures = [\n{}\n]", rows.join("\n"));
        }
        None => {
            let _ = writeln!(w, "[train_targets]\n# A grid in a box around the home's hand position (±30 % of the reach), reachable only.");
            let _ = writeln!(w, "kind = \"grid\"\nspacing = {}\nreachable_only = true\n", c.spacing);
            let _ = writeln!(
                w,
                "[train_targets.region]\nshape = \"box\"\nmin = {}\nmax = {}\n",
                list(c.lo),
                list(c.hi)
            );
            let _ = writeln!(w, "[test_targets]\n# Random points of the same box, held out.");
            let _ = writeln!(w, "kind = \"random\"\ncount = 100\nreachable_only = true\n");
            let _ = writeln!(
                w,
                "[test_targets.region]\nshape = \"box\"\nmin = {}\nmax = {}",
                list(c.lo),
                list(c.hi)
            );
        }
    }
    if let Some((q2, how2, _)) = c.agb {
        let half = c.epochs / 2;
        let _ = writeln!(
            w,
            "\n# Two phases of {half} epochs: the first home, then a fresh LLM and goal selector at the second."
        );
        let _ = writeln!(
            w,
            "[[phase]]\nq_home = {}\nepochs = {half}\nrestart_llm = true\n",
            list(c.q_home)
        );
        comment(w, &format!("The second home, {how2}."));
        let _ = writeln!(
            w,
            "[[phase]]\nq_home = {}\nepochs = {half}\nrestart_llm = true\nrestart_selector = true",
            list(q2)
        );
    }
    let _ = c.n;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refinement_starts_earlier_in_proportion_to_a_large_arm_s_size_and_not_below_its_floor() {
        assert_eq!(refine_after(0.3), RLS_REFINE_AFTER);
        assert_eq!(refine_after(RLS_REFINE_SIZE), RLS_REFINE_AFTER);
        assert_eq!(refine_after(1.57), 1300);
        assert_eq!(refine_after(2.85), 700);
        assert_eq!(refine_after(40.0), RLS_REFINE_MIN);
        assert_eq!(refine_after(f64::NAN), RLS_REFINE_AFTER);
        assert_eq!(refine_after(0.0), RLS_REFINE_AFTER);
    }
}
