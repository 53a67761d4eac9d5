//! `goalbabble fk` and `goalbabble reach`: forward kinematics of a robot model, and queries of a
//! saved model. Joint columns are named as the robot names its joints.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};

use goalbabble_lab::files::model::ModelFile;
use goalbabble_lab::{config, points};

/// Postures outside the limits reported one by one before the rest are only counted.
const SHOWN: usize = 5;

/// `goalbabble fk`.
pub fn fk(robot: &str, q_file: &Path) -> Result<()> {
    let body = config::body_spec(robot).with_context(|| format!("--robot {robot}"))?;
    let model = body.model;
    let names = model.joint_names();
    let rows = points::read_joints_file(q_file, &names).with_context(|| format!("--q {}", q_file.display()))?;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", model.task_names().join(","))?;
    let mut x = vec![0.0; model.n()];
    let mut q = vec![0.0; model.m()];
    let (lo, hi) = (model.limits().min(), model.limits().max());
    let mut outside = 0;
    for (i, row) in rows.iter().enumerate() {
        q.copy_from_slice(row);
        if let Some(j) = (0..q.len()).find(|&j| !(lo[j]..=hi[j]).contains(&q[j])) {
            outside += 1;
            if outside <= SHOWN {
                eprintln!(
                    "warning: --q row {}: {} = {} is outside its limits [{}, {}]; the position is computed anyway",
                    i + 1,
                    names[j],
                    q[j],
                    lo[j],
                    hi[j]
                );
            }
        }
        model.fk(&q, &mut x)?;
        if x.iter().any(|v| !v.is_finite()) {
            bail!(
                "--q row {}: the posture gives no finite position (a joint value too large to compute with, such as {:e}); \
                 joint values are radians (metres for a prismatic joint) within the joint limits",
                i + 1,
                q.iter().map(|v| v.abs()).fold(0.0, f64::max)
            );
        }
        writeln!(out, "{}", x.iter().map(f64::to_string).collect::<Vec<_>>().join(","))?;
    }
    if outside > SHOWN {
        eprintln!(
            "warning: {outside} of {} postures are outside the joint limits",
            rows.len()
        );
    }
    Ok(())
}

/// `goalbabble reach`: the LLM's (or the sample memory's, when the model has one) answer per
/// target, or with `start` the OARBF's fixed point from each start posture (with its convergence
/// and iterations).
pub fn reach(model_file: &Path, targets_file: &Path, robot: Option<&str>, start: Option<&Path>) -> Result<()> {
    let loaded = ModelFile::read(model_file).with_context(|| format!("--model {}", model_file.display()))?;
    let llm = loaded.llm;
    let (m, n) = (llm.m(), llm.n());
    let targets = points::read_file(targets_file, Some(n))
        .with_context(|| format!("--targets {} (the model has n = {n})", targets_file.display()))?;
    let body = match robot {
        Some(r) => {
            // A URDF named without task axes keeps those of the body the model learned on.
            let b = match config::robot_spec(r).with_context(|| format!("--robot {r}"))? {
                Some(config::RawRobot {
                    body: Some(raw @ config::RawBody::Urdf { .. }),
                    perturb,
                }) => config::with_learned_axes(raw, &loaded.file.body)
                    .build_perturbed(Path::new("."), &perturb)
                    .with_context(|| format!("--robot {r}"))?,
                _ => config::body_spec(r).with_context(|| format!("--robot {r}"))?,
            };
            if b.model.m() != m || b.model.n() != n {
                bail!(
                    "--robot {r} has m = {}, n = {}, but the model was learned for m = {m}, n = {n}",
                    b.model.m(),
                    b.model.n()
                );
            }
            Some(b.model)
        }
        None => None,
    };
    // The joints' names: the robot's, else the model's own body's where it can be built.
    let names: Vec<String> = match &body {
        Some(b) => b.joint_names(),
        None => loaded
            .file
            .body
            .build(model_file.parent().unwrap_or(Path::new(".")))
            .ok()
            .map(|b| b.model.joint_names())
            .filter(|names| names.len() == m)
            .unwrap_or_else(|| (1..=m).map(|j| format!("q{j}")).collect()),
    };
    let oarbf = match start {
        Some(path) => {
            let net = loaded.oarbf.with_context(|| {
                format!(
                    "--start needs a model with an OARBF, but {} has none (run with an [oarbf] table, e.g. oarbf.kind = \"goalbabble\")",
                    model_file.display()
                )
            })?;
            let starts = points::read_joints_file(path, &names)
                .with_context(|| format!("--start {} (the model has m = {m})", path.display()))?;
            if starts.len() != 1 && starts.len() != targets.len() {
                bail!(
                    "--start {} has {} rows, but there are {} targets: give one row per target or a single row for all",
                    path.display(),
                    starts.len(),
                    targets.len()
                );
            }
            Some((net, starts))
        }
        None => None,
    };
    let mut head: Vec<String> = names.clone();
    if let Some(b) = &body {
        head.extend(b.task_names());
        head.push("error_m".into());
    }
    if oarbf.is_some() {
        head.push("converged".into());
        head.push("iterations".into());
        head.push("residual".into());
    }
    // Every row first: a target that gives a non-finite result fails before anything is printed.
    let mut lines = vec![head.join(",")];
    let mut q = vec![0.0; m];
    let mut x = vec![0.0; n];
    let mut scratch = Default::default();
    let mut oarbf_scratch = goalbabble::learner::OarbfScratch::default();
    for (i, t) in targets.iter().enumerate() {
        let mut tail: Vec<String> = Vec::new();
        match oarbf.as_ref() {
            Some((net, starts)) => {
                // The network's own query settings (the paper's fixed point, or goalbabble's Newton).
                let (tol, iters) = (net.params().tolerance(), net.params().max_iterations());
                let start = &starts[if starts.len() == 1 { 0 } else { i }];
                let fb = net.inverse(t, start, tol, iters, &mut oarbf_scratch);
                q.copy_from_slice(&fb.value);
                tail.push(fb.converged.to_string());
                tail.push(fb.iterations.to_string());
                tail.push(if fb.residual.is_finite() {
                    fb.residual.to_string()
                } else {
                    String::new()
                });
            }
            None => match &loaded.memory {
                Some(mem) => q.copy_from_slice(&mem.query(t)?),
                None => llm.predict(t, &mut q, &mut scratch)?,
            },
        }
        let mut error = 0.0;
        if let Some(model) = &body {
            if q.iter().all(|v| v.is_finite()) {
                model.limits().clip(&mut q);
                model.fk(&q, &mut x)?;
                error = goalbabble::distance(&x, t);
            }
        }
        let bad = q
            .iter()
            .map(|v| ("a joint value", *v))
            .chain(x.iter().map(|v| ("a hand coordinate", *v)))
            .chain(std::iter::once(("the error", error)))
            .find(|(_, v)| !v.is_finite());
        if let Some((what, value)) = bad {
            bail!(
                "--targets {}, target {} ({}): the result is not finite ({what} is {value}); is the target within the arm's workspace and in metres?",
                targets_file.display(),
                i + 1,
                t.iter()
                    .map(|v| if v.abs() < 1e6 { v.to_string() } else { format!("{v:e}") })
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let mut row: Vec<String> = q.iter().map(f64::to_string).collect();
        if body.is_some() {
            row.extend(x.iter().map(f64::to_string));
            row.push(error.to_string());
        }
        row.extend(tail);
        lines.push(row.join(","));
    }
    let mut out = std::io::stdout().lock();
    for line in &lines {
        writeln!(out, "{line}")?;
    }
    Ok(())
}
