//! `goalbabble tune`: pattern search over named continuous config fields, minimising the mean
//! final validation RMSE over a few seeds (the paper found its parameters so): the LLM's, or with
//! an OARBF the RMSE of its feedback queries from every phase's home.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble_lab::files::{tune as tune_file, write_atomic};
use goalbabble_lab::tune::{tune as search, ConfigSource, PatternSearch, TuneParam};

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
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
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

/// `goalbabble tune`.
pub fn tune(args: TuneArgs) -> Result<()> {
    let params: Vec<TuneParam> = args
        .params
        .iter()
        .map(|p| TuneParam::parse(p))
        .collect::<Result<_, _>>()?;
    if let Some(p) = params
        .iter()
        .enumerate()
        .find(|(i, p)| params[..*i].iter().any(|q| q.key == p.key))
    {
        bail!("--param {} is given twice", p.1.key);
    }
    if args.budget == 0 {
        bail!("--budget should be at least 1 evaluation, but is 0");
    }
    if !(args.step.is_finite() && args.step > 0.0 && args.step <= 1.0) {
        bail!(
            "--step should be a fraction of each range in (0, 1], but is {}",
            args.step
        );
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
    let settings = PatternSearch {
        initial_step: args.step,
        min_step: 0.02,
        budget: args.budget,
    };
    let bar = progress::bar(args.budget as u64, "tune", args.quiet);
    let source = ConfigSource {
        text: text.as_deref(),
        dir: &dir,
        preset: args.preset.as_deref(),
        overrides: &args.set,
    };
    let tuned = search(source, &params, &args.seeds, &settings, &mut |mean| {
        bar.inc(1);
        bar.set_message(format!("{:.2} mm", mean * 1e3));
    })?;
    bar.finish_and_clear();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("tune-{}", tuned.name)));
    let keys: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
    let rows: Vec<_> = tuned.trace.iter().map(|t| t.row()).collect();
    write_atomic(&out.join("tune.csv"), tune_file::write(&keys, &rows).as_bytes())?;
    if !args.quiet {
        let seeds = args.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",");
        let first = tuned.trace.first().map_or(f64::NAN, |t| t.value);
        println!(
            "{}: {} evaluations, mean validation RMSE over seeds {seeds}: {:.2} mm at the start, {:.2} mm at the best",
            tuned.name,
            tuned.trace.len(),
            first * 1e3,
            tuned.value * 1e3
        );
        let flags: Vec<String> = params
            .iter()
            .zip(&tuned.best)
            .map(|(p, v)| format!("--set {}={v}", p.key))
            .collect();
        println!("best: {}", flags.join(" "));
        println!("trace in {}", out.join("tune.csv").display());
    }
    Ok(())
}
