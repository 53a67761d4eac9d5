//! `goalbabble fk` and `goalbabble reach`: forward kinematics of a preset body, and queries of a
//! saved model.

use std::io::Write;
use std::path::Path;

use anyhow::{bail, Context, Result};

use goalbabble::config;
use goalbabble::output::ModelFile;
use goalbabble::points;

/// `goalbabble fk`.
pub fn fk(robot: &str, q_file: &Path) -> Result<()> {
    let body = config::body_preset(robot).with_context(|| format!("--robot {robot}"))?;
    let model = body.model;
    let rows = points::read_file(q_file, Some(model.m())).with_context(|| format!("--q {}", q_file.display()))?;
    let mut out = std::io::stdout().lock();
    let axes = ["x", "y", "z"];
    writeln!(out, "{}", axes[..model.n().min(3)].join(","))?;
    let mut x = vec![0.0; model.n()];
    for q in rows {
        model.fk(&q, &mut x)?;
        writeln!(out, "{}", x.iter().map(f64::to_string).collect::<Vec<_>>().join(","))?;
    }
    Ok(())
}

/// `goalbabble reach`.
pub fn reach(model_file: &Path, targets_file: &Path, robot: Option<&str>) -> Result<()> {
    let text =
        std::fs::read_to_string(model_file).with_context(|| format!("cannot read --model {}", model_file.display()))?;
    let (_, llm) = ModelFile::parse(&text)
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("--model {}", model_file.display()))?;
    let targets = points::read_file(targets_file, Some(llm.n()))
        .with_context(|| format!("--targets {} (the model has n = {})", targets_file.display(), llm.n()))?;
    let body = match robot {
        Some(r) => {
            let b = config::body_preset(r).with_context(|| format!("--robot {r}"))?;
            if b.model.m() != llm.m() || b.model.n() != llm.n() {
                bail!(
                    "--robot {r} has m = {}, n = {}, but the model was learned for m = {}, n = {}",
                    b.model.m(),
                    b.model.n(),
                    llm.m(),
                    llm.n()
                );
            }
            Some(b.model)
        }
        None => None,
    };
    let mut out = std::io::stdout().lock();
    let axes = ["x", "y", "z"];
    let mut head: Vec<String> = (1..=llm.m()).map(|j| format!("q{j}")).collect();
    if body.is_some() {
        head.extend(axes[..llm.n().min(3)].iter().map(|a| a.to_string()));
        head.push("error_m".into());
    }
    writeln!(out, "{}", head.join(","))?;
    let mut q = vec![0.0; llm.m()];
    let mut x = vec![0.0; llm.n()];
    let mut scratch = Default::default();
    for t in targets {
        llm.predict(&t, &mut q, &mut scratch)?;
        let mut row: Vec<String> = Vec::new();
        if let Some(model) = &body {
            model.limits().clip(&mut q);
            model.fk(&q, &mut x)?;
        }
        row.extend(q.iter().map(f64::to_string));
        if body.is_some() {
            row.extend(x.iter().map(f64::to_string));
            let e = x.iter().zip(&t).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            row.push(e.to_string());
        }
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}
