//! `goalbabble tune`: pattern search over named continuous config fields (the paper found its
//! parameters so), minimising an objective of the final validation RMSEs over several seeds (the
//! LLM's, or with an OARBF its feedback queries' from every phase's home): by default their mean
//! plus their standard deviation. The start and the best point are then run on reporting seeds
//! apart from the tuning seeds, and both are printed.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble_lab::files::{tune as tune_file, write_result};
use goalbabble_lab::tune::{tune as search, ConfigSource, Objective, PatternSearch, TuneParam};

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
    /// Seeds whose final validation RMSEs the objective is taken over.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1001,1002,1003,1004,1005,1006,1007,1008"
    )]
    pub seeds: Vec<u64>,
    /// Seeds apart from the tuning seeds on which the start and the best point are reported.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "2001,2002,2003,2004,2005,2006,2007,2008"
    )]
    pub report_seeds: Vec<u64>,
    /// What is minimised: mean, mean+std (the default), mean+Kstd (e.g. mean+2std), or worst.
    #[arg(long, default_value = "mean+std")]
    pub objective: String,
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
    let Some(objective) = Objective::parse(&args.objective) else {
        bail!(
            "--objective should be mean, mean+std, mean+Kstd (e.g. mean+2std) or worst, but is {:?}",
            args.objective
        );
    };
    if args.budget == 0 {
        bail!("--budget should be at least 1 evaluation, but is 0");
    }
    if !(args.step.is_finite() && args.step > 0.0 && args.step <= 1.0) {
        bail!(
            "--step should be a fraction of each range in (0, 1], but is {}",
            goalbabble::echo::number(args.step)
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
    let tuned = search(
        source,
        &params,
        &args.seeds,
        &args.report_seeds,
        objective,
        &settings,
        &mut |v| {
            bar.inc(1);
            bar.set_message(format!("{:.2} mm", v * 1e3));
        },
    )?;
    bar.finish_and_clear();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("tune-{}", tuned.name)));
    let keys: Vec<String> = params.iter().map(|p| p.key.clone()).collect();
    let rows: Vec<_> = tuned.trace.iter().map(|t| t.row()).collect();
    write_result(&out, "tune.csv", tune_file::write(&keys, &rows).as_bytes())?;
    if !args.quiet {
        let seeds = args.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",");
        let first = tuned.trace.first().map_or(f64::NAN, |t| t.value);
        println!(
            "{}: {} evaluations, {} of the validation RMSEs over the tuning seeds {seeds}: {:.2} mm at the start, {:.2} mm at the best",
            tuned.name,
            tuned.trace.len(),
            objective.name(),
            first * 1e3,
            tuned.value * 1e3
        );
        let h = &tuned.held_out;
        let mm = |v: &[f64]| {
            format!(
                "{} {:.2} mm (mean {:.2}, worst {:.2})",
                objective.name(),
                objective.of(v) * 1e3,
                Objective::Mean.of(v) * 1e3,
                Objective::Worst.of(v) * 1e3
            )
        };
        let report = h.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(",");
        println!("on the reporting seeds {report} (not tuned on):");
        println!("  start: {}", mm(&h.start));
        println!("  best:  {}", mm(&h.best));
        if objective.of(&h.best) >= objective.of(&h.start) {
            println!("  the best point is not better than the start on seeds it was not tuned on: keep the start");
        }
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
