//! The `goalbabble` command line: a thin layer over the library. Raw flags are validated into a
//! checked config before anything runs; results go to files.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use goalbabble::config::{self, PRESETS};
use goalbabble::experiment::{self, Prepared};
use goalbabble::output::{self, ModelFile};
use goalbabble::points;

/// Robots learning their own inverse kinematics online by goal babbling.
///
/// With no subcommand, runs the main job: the default `planar10` preset (the paper's 10R arm),
/// results in results/planar10.
#[derive(Parser)]
#[command(name = "goalbabble", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Learn a body's inverse kinematics by goal babbling and write the results.
    Run(RunArgs),
    /// Print a preset's whole TOML config, to copy and edit.
    Config {
        /// The preset (see `goalbabble presets`).
        #[arg(long, default_value = "planar10")]
        preset: String,
    },
    /// List the embedded presets.
    Presets,
    /// Forward kinematics: the end-effector position for each row of joint values (CSV to stdout).
    Fk {
        /// The robot: a preset name (planar10, explauto50).
        #[arg(long)]
        robot: String,
        /// CSV file with one joint vector per row (rad).
        #[arg(long)]
        q: PathBuf,
    },
    /// Query a learned model: the joint vector for each target row (CSV to stdout).
    Reach {
        /// A model.json written by `goalbabble run`.
        #[arg(long)]
        model: PathBuf,
        /// CSV file with one target per row (m).
        #[arg(long)]
        targets: PathBuf,
        /// Also compute the position reached and the error on this robot (a preset name).
        #[arg(long)]
        robot: Option<String>,
    },
}

#[derive(Args, Default)]
struct RunArgs {
    /// A TOML config file; fields it leaves out come from its base preset.
    config: Option<PathBuf>,
    /// The base preset (default: the file's `preset` key, else planar10).
    #[arg(long)]
    preset: Option<String>,
    /// The learning seed (overrides the config's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Override any config field, e.g. --set llm.eta=0.5 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder (default: results/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run(RunArgs::default()),
        Some(Command::Run(args)) => run(args),
        Some(Command::Config { preset }) => config::preset(&preset)
            .map(|p| print!("{}", p.toml))
            .map_err(Into::into),
        Some(Command::Presets) => {
            for p in PRESETS {
                println!("{:<12} {}", p.name, p.description);
            }
            Ok(())
        }
        Some(Command::Fk { robot, q }) => fk(&robot, &q),
        Some(Command::Reach { model, targets, robot }) => reach(&model, &targets, robot.as_deref()),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(args: RunArgs) -> Result<()> {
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
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(cfg.epochs as u64), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {prefix} [{bar:30}] epoch {pos}/{len} {msg} ({elapsed}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(cfg.raw.name.clone());
    let start = Instant::now();
    let result = experiment::run(&prepared, seed, 0, &mut |rec| {
        bar.set_position(rec.epoch as u64);
        bar.set_message(format!(
            "val {:.1} mm, {} prototypes",
            rec.val_rmse * 1e3,
            rec.prototypes
        ));
    })?;
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    output::write_run(&out, &prepared, seed, &result, wall)
        .with_context(|| format!("writing results to {}", out.display()))?;
    if !args.quiet {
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
        if let Some(why) = &result.stopped {
            println!("  stopped early: {why}");
        }
        println!("results in {}", out.display());
    }
    Ok(())
}

fn fk(robot: &str, q_file: &Path) -> Result<()> {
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

fn reach(model_file: &Path, targets_file: &Path, robot: Option<&str>) -> Result<()> {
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
