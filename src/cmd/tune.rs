//! `goalbabble tune`: pattern search over named continuous config fields, minimising the mean
//! final validation RMSE over a few seeds (the paper found its parameters so): the LLM's, or with
//! an OARBF the RMSE of its feedback queries from every phase's home.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;
use rayon::prelude::*;

use goalbabble::config;
use goalbabble::experiment::{self, Prepared};
use goalbabble::output;
use goalbabble::tune::{pattern_search, PatternSearch};

use super::progress;

/// Flags of `goalbabble tune`.
#[derive(Args)]
pub struct TuneArgs {
    /// A TOML config file; fields it leaves out come from its base preset.
    pub config: Option<PathBuf>,
    /// The base preset (default: the file's `preset` key, else planar10).
    #[arg(long)]
    pub preset: Option<String>,
    /// A parameter and its bounds, e.g. --param llm.eta=0.2..1.5 (repeatable).
    #[arg(long = "param", value_name = "KEY=LO..HI", required = true)]
    pub params: Vec<String>,
    /// Seeds whose mean final validation RMSE is minimised (keep them apart from reporting seeds).
    #[arg(long, value_delimiter = ',', default_value = "1001,1002,1003")]
    pub seeds: Vec<u64>,
    /// Most evaluations of the objective.
    #[arg(long, default_value_t = 40)]
    pub budget: usize,
    /// First step as a fraction of each range.
    #[arg(long, default_value_t = 0.25)]
    pub step: f64,
    /// Override any other config field (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder for tune.csv (default: results/tune-NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress and no summary.
    #[arg(long, short)]
    pub quiet: bool,
}

struct Param {
    key: String,
    lo: f64,
    hi: f64,
}

fn parse_param(s: &str) -> Result<Param> {
    let bad = || format!("--param should be KEY=LO..HI with LO < HI, e.g. llm.eta=0.2..1.5, but is {s:?}");
    let (key, range) = s.split_once('=').with_context(bad)?;
    let (lo, hi) = range.split_once("..").with_context(bad)?;
    let (lo, hi): (f64, f64) = (
        lo.trim().parse().ok().with_context(bad)?,
        hi.trim().parse().ok().with_context(bad)?,
    );
    if key.trim().is_empty() || !(lo.is_finite() && hi.is_finite() && lo < hi) {
        bail!(bad());
    }
    Ok(Param {
        key: key.trim().to_string(),
        lo,
        hi,
    })
}

/// The value of a dotted field in a config, as a number.
fn field(table: &toml::Table, key: &str) -> Result<f64> {
    let mut v: Option<&toml::Value> = None;
    let mut t = table;
    for (i, part) in key.split('.').enumerate() {
        let next = t
            .get(part)
            .with_context(|| format!("--param {key}: the config has no field {key}"))?;
        if i + 1 < key.split('.').count() {
            t = next
                .as_table()
                .with_context(|| format!("--param {key}: {part} is not a table"))?;
        } else {
            v = Some(next);
        }
    }
    match v {
        Some(toml::Value::Float(f)) => Ok(*f),
        Some(toml::Value::Integer(i)) => Ok(*i as f64),
        _ => bail!("--param {key}: the field is not a number (tune only searches continuous fields)"),
    }
}

/// `goalbabble tune`.
pub fn tune(args: TuneArgs) -> Result<()> {
    let params: Vec<Param> = args.params.iter().map(|p| parse_param(p)).collect::<Result<_>>()?;
    if args.seeds.is_empty() {
        bail!("--seeds needs at least one seed");
    }
    let text = match &args.config {
        Some(p) => Some(std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?),
        None => None,
    };
    let dir = args
        .config
        .as_ref()
        .and_then(|p| p.parent().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("."));
    let base = config::parse(text.as_deref(), args.preset.as_deref(), &args.set)?;
    let table = toml::Table::try_from(&base).context("the config as TOML")?;
    let x0: Vec<f64> = params.iter().map(|p| field(&table, &p.key)).collect::<Result<_>>()?;
    let lo: Vec<f64> = params.iter().map(|p| p.lo).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.hi).collect();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("tune-{}", base.name)));
    let settings = PatternSearch {
        initial_step: args.step,
        min_step: 0.02,
        budget: args.budget,
    };
    let bar = progress::bar(args.budget as u64, &format!("tune {}", base.name), args.quiet);
    let mut objective = |x: &[f64]| -> Result<f64> {
        let mut ov = args.set.clone();
        ov.extend(params.iter().zip(x).map(|(p, v)| format!("{}={v}", p.key)));
        let cfg = config::parse(text.as_deref(), args.preset.as_deref(), &ov)?.check(&dir)?;
        let prepared = Prepared::new(cfg)?;
        let vals: Vec<f64> = args
            .seeds
            .par_iter()
            .map(|&s| experiment::run(&prepared, s, 0, &mut |_| {}).map(|r| r.validation_rmse()))
            .collect::<Result<_, _>>()?;
        let mean = vals.iter().sum::<f64>() / vals.len() as f64;
        bar.inc(1);
        bar.set_message(format!("{:.2} mm", mean * 1e3));
        Ok(mean)
    };
    let (best, value, trace) = pattern_search(&x0, &lo, &hi, &settings, &mut objective)?;
    bar.finish_and_clear();
    let mut csv = String::from("eval");
    for p in &params {
        csv.push(',');
        csv.push_str(&p.key);
    }
    csv.push_str(",objective_m,step,improved\n");
    for t in &trace {
        csv.push_str(&t.eval.to_string());
        for v in &t.x {
            csv.push_str(&format!(",{v}"));
        }
        csv.push_str(&format!(",{},{},{}\n", t.value, t.step, t.improved));
    }
    output::write_atomic(&out.join("tune.csv"), csv.as_bytes())
        .with_context(|| format!("writing {}", out.display()))?;
    if !args.quiet {
        let seeds = args.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",");
        println!(
            "{}: {} evaluations, mean validation RMSE over seeds {seeds}: {:.2} mm at the start, {:.2} mm at the best",
            base.name,
            trace.len(),
            trace[0].value * 1e3,
            value * 1e3
        );
        let flags: Vec<String> = params
            .iter()
            .zip(&best)
            .map(|(p, v)| format!("--set {}={v}", p.key))
            .collect();
        println!("best: {}", flags.join(" "));
        println!("trace in {}", out.join("tune.csv").display());
    }
    Ok(())
}
