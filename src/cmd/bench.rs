//! `goalbabble bench`: the learning benchmark of docs/results.md ("goalbabble's learner and the paper's scheme"). Runs each case —
//! the default presets, or the presets and config files given — for `--reps` repetitions on
//! `--seed` (keep it apart from tuning seeds) and prints one Markdown row per case.

use std::path::Path;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble_lab::bench::{recorded_reps, robot_row, robot_table, row, table};
use goalbabble_lab::config;
use goalbabble_lab::{run_reps, Prepared};

/// The cases `bench` runs when none is given.
pub const DEFAULT_CASES: &[&str] = &["planar10", "planar10-paper", "baxter", "baxter-paper"];

/// Flags of `goalbabble bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Presets or config files (default: planar10, planar10-paper, baxter, baxter-paper).
    pub cases: Vec<String>,
    /// Learn every case on a simulated robot that differs from its model, `model?KEY=VALUE&…`
    /// or another body (as `run --robot`), and print the truth on it beside what the runs report.
    #[arg(long, value_name = "SPEC")]
    pub robot: Option<String>,
    /// Repetitions, seed, overrides of every case, output file.
    #[command(flatten)]
    pub runs: super::RepsArgs,
}

/// `goalbabble bench`.
pub fn bench(args: BenchArgs) -> Result<()> {
    let cases: Vec<String> = if args.cases.is_empty() {
        DEFAULT_CASES.iter().map(|s| s.to_string()).collect()
    } else {
        args.cases.clone()
    };
    let reps = args.runs.indices();
    let mut set = args.runs.set.clone();
    if let Some(spec) = &args.robot {
        let Some(robot) = config::robot_spec(spec)? else {
            bail!(
                "bench --robot simulates a robot: a model perturbed (model?KEY=VALUE&…) or another body, not {spec:?}"
            );
        };
        set.push(format!("robot={}", toml::Value::try_from(&robot)?));
    }
    let mut rows = Vec::new();
    let mut robot_rows = Vec::new();
    for case in &cases {
        let is_preset = config::preset(case).is_ok();
        let cfg = if is_preset {
            config::load(None, Some(case), &set)?
        } else {
            let path = Path::new(case);
            if !path.is_file() {
                bail!("{case:?} is neither a preset nor a config file");
            }
            config::load(Some(path), None, &set)?
        };
        let prepared = Prepared::new(cfg).with_context(|| format!("case {case}"))?;
        eprintln!(
            "bench: {case}, {} repetitions on seed {}",
            args.runs.reps, args.runs.seed
        );
        let base_dir = if is_preset {
            Path::new(".")
        } else {
            Path::new(case).parent().unwrap_or(Path::new("."))
        };
        let chain = prepared
            .config
            .robot
            .as_ref()
            .and(prepared.config.raw.body.chain(base_dir));
        let outcomes = if chain.is_some() {
            recorded_reps(&prepared, args.runs.seed, &reps)
        } else {
            run_reps(&prepared, args.runs.seed, &reps, &|_, _| {})
        }
        .with_context(|| format!("case {case}"))?;
        let name = if is_preset {
            case.clone()
        } else {
            Path::new(case)
                .file_stem()
                .map_or(case.clone(), |s| s.to_string_lossy().into_owned())
        };
        robot_rows.extend(robot_row(&name, &prepared, &outcomes, chain.as_ref()));
        rows.push(row(&name, &outcomes));
    }
    let text = format!(
        "Mean validation RMSE (mm) after 1k / 3.5k / 10k / 20k / 50k samples, samples until the mean is below 10 / 5 mm, final validation, test RMSE median and worst repetition, collapses; {}.\n\n{}",
        args.runs.caption(),
        table(&rows)
    );
    let text = if robot_rows.is_empty() {
        text
    } else {
        format!(
            "{text}\nOn the robot ({}): test RMSE (mm) of the learned inverse executed on it without noise (the truth), and as the runs reported it (noise removed); the model's own numerical IK from the home executed on the robot; the calibration baseline (the nominal chain's joint origins and tail fitted to each repetition's learning samples by least squares, its IK executed on the robot; median); evaluation movements as a share of all. The table above is on the model.\n\n{}",
            args.robot.as_deref().unwrap_or_default(),
            robot_table(&robot_rows)
        )
    };
    args.runs.emit(&text)?;
    Ok(())
}
