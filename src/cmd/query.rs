//! `goalbabble fk` and `goalbabble reach`: forward kinematics of a robot model, and queries of a
//! saved model. Joint columns are named as the robot names its joints.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};

use goalbabble::echo::number;
use goalbabble_lab::files::csv_line;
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
    write!(out, "{}", csv_line(&model.task_names()))?;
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
                    number(q[j]),
                    number(lo[j]),
                    number(hi[j])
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
    let (m, n) = (loaded.llm.m(), loaded.llm.n());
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
    // The joints' names and limits: the robot's, else those of the body the model learned on.
    let arm = match &body {
        Some(b) => b.clone(),
        None => loaded.body(model_file).map(|b| b.model).with_context(|| {
            format!(
                "reach answers within the joint limits of the arm {} learned, but cannot build it; name the arm with --robot SPEC (e.g. urdf:PATH#END_LINK)",
                model_file.display()
            )
        })?,
    };
    let names: Vec<String> = arm.joint_names();
    let limits = arm.limits().clone();
    let oarbf = match start {
        Some(path) => {
            let net = loaded.oarbf.clone().with_context(|| {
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
    let mut lines = vec![csv_line(&head)];
    let mut q = vec![0.0; m];
    let mut x = vec![0.0; n];
    let mut oarbf_scratch = goalbabble::learner::OarbfScratch::default();
    let mut outside = 0;
    for (i, t) in targets.iter().enumerate() {
        if let Some(d) = loaded.outside(t) {
            outside += 1;
            if outside <= SHOWN {
                let far = if d < 1e6 {
                    format!("{d:.3} m")
                } else {
                    "farther than 1000 km".into()
                };
                eprintln!(
                    "warning: --targets row {}: the target is {far} from every position the model learned (beyond twice its prototype radius, {:.3} m); its joints are an extrapolation, clipped to the limits",
                    i + 1,
                    loaded.llm.params().radius
                );
            }
        }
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
            None => q.copy_from_slice(&loaded.inverse(t, &limits).map_err(anyhow::Error::msg)?),
        }
        if q.iter().all(|v| v.is_finite()) {
            limits.clip(&mut q);
        }
        let mut error = 0.0;
        if let Some(model) = &body {
            if q.iter().all(|v| v.is_finite()) {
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
        lines.push(csv_line(&row));
    }
    if outside > SHOWN {
        eprintln!(
            "warning: {outside} of {} targets are outside the region the model learned",
            targets.len()
        );
    }
    let mut out = std::io::stdout().lock();
    for line in &lines {
        write!(out, "{line}")?;
    }
    Ok(())
}
