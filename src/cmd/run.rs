//! `goalbabble run`: one run, or `--reps N` repetitions in parallel.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use goalbabble::aggregate::{mean_std, RepRecord};
use goalbabble::config;
use goalbabble::experiment::{self, Prepared};
use goalbabble::output;

use super::progress;

/// Flags of `goalbabble run`.
#[derive(Args, Default)]
pub struct RunArgs {
    /// A TOML config file; fields it leaves out come from its base preset.
    pub config: Option<PathBuf>,
    /// The base preset (default: the file's `preset` key, else planar10).
    #[arg(long)]
    pub preset: Option<String>,
    /// The learning seed (overrides the config's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override any config field, e.g. --set llm.eta=0.5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Repetitions, run in parallel; repetition r uses the random streams of (seed, r).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub reps: u64,
    /// Output folder (default: results/NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The folder of repetition `rep` inside an output folder.
pub fn rep_dir(dir: &Path, rep: u64) -> PathBuf {
    dir.join(format!("rep-{rep:03}"))
}

/// `goalbabble run`.
pub fn run(args: RunArgs) -> Result<()> {
    let mut overrides = args.set.clone();
    if let Some(seed) = args.seed {
        overrides.push(format!("seed={seed}"));
    }
    let cfg = config::load(args.config.as_deref(), args.preset.as_deref(), &overrides)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&cfg.raw.name));
    let seed = cfg.raw.seed;
    let prepared = Prepared::new(cfg).context("building the target sets")?;
    let cfg = &prepared.config;
    let reps: Vec<u64> = (0..args.reps).collect();
    let bar = progress::bar(cfg.epochs as u64 * args.reps, &cfg.raw.name, args.quiet);
    bar.set_message("epochs");
    let start = Instant::now();
    let outcomes = experiment::run_reps(&prepared, seed, &reps, &|_, rec| {
        if rec.epoch > 0 {
            bar.inc(1);
        }
        if args.reps == 1 {
            bar.set_message(format!(
                "val {:.1} mm, {} prototypes",
                rec.val_rmse * 1e3,
                rec.prototypes
            ));
        }
    })?;
    let elapsed = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let writing = || format!("writing results to {}", out.display());
    if let [one] = outcomes.as_slice() {
        output::write_run(&out, &prepared, seed, 0, &one.result, one.wall_s).with_context(writing)?;
        if !args.quiet {
            print_one(&prepared, seed, &one.result, one.wall_s);
            println!("results in {}", out.display());
        }
        return Ok(());
    }
    let mut records = Vec::with_capacity(outcomes.len());
    for o in &outcomes {
        output::write_run(&rep_dir(&out, o.rep), &prepared, seed, o.rep, &o.result, o.wall_s).with_context(writing)?;
        records.push(RepRecord::from_result(o.rep, seed, &o.result, o.wall_s));
    }
    let config_json = serde_json::to_value(&cfg.raw).context("the config as JSON")?;
    output::write_reps(&out, &cfg.raw.name, &config_json, seed, &records).with_context(writing)?;
    if !args.quiet {
        let mm = |f: &dyn Fn(&RepRecord) -> f64| {
            let (m, s) = mean_std(&records.iter().map(f).collect::<Vec<_>>());
            format!("{:.1} ± {:.1} mm", m * 1e3, s * 1e3)
        };
        println!(
            "{} (seed {seed}, {} repetitions): {:.2} s wall, {:.2} s of runs",
            cfg.raw.name,
            records.len(),
            elapsed,
            records.iter().map(|r| r.wall_s).sum::<f64>()
        );
        println!(
            "  validation RMSE {} (mean ± std over repetitions)",
            mm(&|r| r.val_rmse)
        );
        println!("  test RMSE {}", mm(&|r| r.test_rmse));
        let to_1cm: Vec<f64> = records
            .iter()
            .filter_map(|r| goalbabble::aggregate::samples_to(&r.epochs, 0.01))
            .map(|s| s as f64)
            .collect();
        if !to_1cm.is_empty() {
            println!(
                "  below 1 cm in {} of {} repetitions, after {} samples (median)",
                to_1cm.len(),
                records.len(),
                goalbabble::table1::median(&to_1cm)
            );
        }
        println!(
            "results in {} (one folder per repetition, means in epochs.csv, reps.csv)",
            out.display()
        );
    }
    Ok(())
}

fn print_one(prepared: &Prepared, seed: u64, result: &experiment::RunResult, wall: f64) {
    let cfg = &prepared.config;
    let mm = |v: f64| v * 1e3;
    println!(
        "{} (seed {seed}): {} samples, {} prototypes, {:.2} s",
        cfg.raw.name,
        result.samples,
        result.llm.prototypes(),
        wall
    );
    let obs = |o: Option<f64>| o.map(|v| format!(", {:.1} mm as observed", mm(v))).unwrap_or_default();
    println!(
        "  validation RMSE {:.1} mm{} (max {:.1} mm, {} of {} training targets missed by > 1 cm)",
        mm(result.train.rmse()),
        obs(result.train.observed_rmse()),
        mm(result.train.max()),
        result.train.missed(0.01),
        prepared.train.len()
    );
    println!(
        "  test RMSE {:.1} mm{} on {} test targets",
        mm(result.test.rmse()),
        obs(result.test.observed_rmse()),
        prepared.test.len()
    );
    if let Some(s) = goalbabble::aggregate::samples_to(&result.epochs, 0.01) {
        println!("  validation RMSE below 1 cm after {s} samples");
    }
    if let Some(o) = &result.oarbf {
        println!(
            "  OARBF: {} neurons; feedback queries from {} home postures: training RMSE {:.1} mm, test RMSE {:.1} mm, {:.1} % consistent, {:.1} % converged; {} of {} test queries worse than 8 mm",
            o.net.neurons(),
            o.train.len(),
            mm(o.train_rmse()),
            mm(o.test_rmse()),
            100.0 * o.consistency(),
            100.0 * o.converged(),
            o.test_missed(0.008),
            o.test.iter().map(|e| e.errors.len()).sum::<usize>()
        );
    }
    if let Some(p) = &cfg.raw.paper {
        let f = |v: Option<f64>| {
            v.filter(|v| v.is_finite())
                .map_or("–".to_string(), |v| format!("{v} mm"))
        };
        println!(
            "  paper: validation {}, test {} ({})",
            f(p.validation_rmse_mm),
            f(p.test_rmse_mm),
            p.note
        );
    }
    if let Some(why) = &result.stopped {
        println!("  stopped early: {why}");
    }
}
