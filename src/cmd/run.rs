//! `goalbabble run`: one run, or `--reps N` repetitions in parallel; `goalbabble resume`. A
//! single run learns on the config's simulated body or on a remote robot (`--robot`), writes a
//! checkpoint after epochs and on Ctrl-C, and can be continued from it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble::body::Body;
use goalbabble_lab::checkpoints::{results_complete, resume_point, Checkpointer};
use goalbabble_lab::files::checkpoint::CheckpointFile;
use goalbabble_lab::files::epochs::EpochRow;
use goalbabble_lab::files::robot::{RobotFigures, RobotRecord};
use goalbabble_lab::files::summary::RepsSummary;
use goalbabble_lab::results::{self, Rep};
use goalbabble_lab::run::{self, drive, Ended, Observer, Run, RunError, RunResult};
use goalbabble_lab::{config, folders, stats, Prepared};
use goalbabble_remote::{Endpoint, RemoteBody, RemoteOptions};

use super::{progress, ShowArgs};

/// Flags of `goalbabble run`.
#[derive(Args)]
pub struct RunArgs {
    /// A TOML config file; fields it leaves out come from its base preset.
    pub config: Option<PathBuf>,
    /// The config file, as a flag (the same as giving it as the argument).
    #[arg(long = "config", value_name = "CONFIG", conflicts_with = "config")]
    pub config_flag: Option<PathBuf>,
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
    /// Replace the results the output folder holds (they are refused otherwise).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub show: ShowArgs,
    #[command(flatten)]
    pub robot: RobotArgs,
}

impl RunArgs {
    /// `goalbabble run` with no flags (the main job): every default as clap gives it.
    pub fn defaults() -> Result<Self, clap::Error> {
        use clap::FromArgMatches;
        let cmd = Self::augment_args(clap::Command::new("run"));
        Self::from_arg_matches(&cmd.try_get_matches_from(["run"])?)
    }
}

/// How to reach a remote robot, and checkpointing.
#[derive(Args, Clone)]
pub struct RobotArgs {
    /// The robot to learn on: a remote one, tcp://HOST:PORT or 'exec:COMMAND ARGS' (a program
    /// speaking the protocol on stdin/stdout; the config's body stays the model for targets and
    /// evaluation, and its dimensions must match the robot's), or a model simulated in place of
    /// the config's body: baxter-left, urdf:PATH#END_LINK or a preset's name.
    #[arg(long)]
    pub robot: Option<String>,
    /// Seconds to wait for the robot's reply to one command (and for its hello).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub timeout_s: f64,
    /// Times a command without reply is sent again before it is skipped.
    #[arg(long, default_value_t = 2)]
    pub retries: usize,
    /// Attempts to re-establish a lost connection before the run stops.
    #[arg(long, default_value_t = 5)]
    pub reconnects: usize,
    /// Do not write checkpoint.json (single runs write one after every epoch by default).
    #[arg(long)]
    pub no_checkpoint: bool,
    /// Write the checkpoint after an epoch only if this many seconds have passed since the last
    /// one (0: after every epoch). It is always written on Ctrl-C, on an early stop and at the end.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub checkpoint_interval: f64,
    /// Stop after this many learning samples in this session, save the run and say how to
    /// continue it (`goalbabble resume DIR`): robot time in portions.
    #[arg(long, value_name = "N")]
    pub max_samples: Option<u64>,
    /// Stop after this many minutes of this session, before the next sample, save the run and say
    /// how to continue it.
    #[arg(long, value_name = "MINUTES", allow_negative_numbers = true)]
    pub max_minutes: Option<f64>,
}

/// Flags of `goalbabble resume`.
#[derive(Args)]
pub struct ResumeArgs {
    /// The folder of the interrupted run (holding checkpoint.json).
    pub dir: PathBuf,
    /// Resume from this checkpoint file instead of DIR/checkpoint.json.
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    #[command(flatten)]
    pub show: ShowArgs,
    /// Remote robot and checkpointing (default: the robot the run used).
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// `goalbabble run`.
pub fn run(mut args: RunArgs) -> Result<()> {
    if let Some(c) = args.config_flag.take() {
        args.config = Some(c);
    }
    let mut overrides = args.set.clone();
    if let Some(seed) = args.seed {
        overrides.push(format!("seed={seed}"));
    }
    // `--robot` names a remote robot, or a robot to simulate: another body, or the config's
    // model (`model`) perturbed; the config's body stays the model either way.
    let mut remote = args.robot.robot.clone();
    if let Some(spec) = &args.robot.robot {
        if let Some(mut robot) = config::robot_spec(spec)? {
            // A URDF named without task axes keeps the config's (a planar arm's plane).
            if let (Some(body), Ok(cfg)) = (
                robot.body.take(),
                config::load(args.config.as_deref(), args.preset.as_deref(), &overrides),
            ) {
                robot.body = Some(config::with_learned_axes(body, &cfg.raw.body));
            }
            let table = toml::Value::try_from(&robot).context("the --robot robot as TOML")?;
            overrides.push(format!("robot={table}"));
            remote = None;
        }
    }
    let cfg = config::load(args.config.as_deref(), args.preset.as_deref(), &overrides)?;
    if !args.show.quiet {
        for note in &cfg.notes {
            eprintln!("note: {note}");
        }
    }
    let base_dir = match args.config.as_deref().and_then(Path::parent) {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let base_dir = std::fs::canonicalize(&base_dir).unwrap_or(base_dir);
    let out = args.out.clone().unwrap_or_else(|| Path::new("results").join(&cfg.name));
    if args.reps > 1 && remote.is_some() {
        bail!(
            "--robot learns on one robot: it takes a single run, not --reps {}",
            args.reps
        );
    }
    let lock = take_folder(&out, args.show.quiet)?;
    // The same simulated run again writes the same files: no --force needed to replace them.
    let same = remote.is_none() && folders::holds_same_run(&out, &cfg.raw, args.reps);
    folders::claim(&out, args.force || same)?;
    let spinner = progress::spinner(&cfg.name, args.show.quiet);
    spinner.set_message("building the target sets");
    let prepared = Prepared::new(cfg).context("building the target sets")?;
    spinner.finish_and_clear();
    if args.reps == 1 {
        return single(&prepared, &out, &base_dir, remote, &args.robot, args.show, None, lock);
    }
    let cfg = &prepared.config;
    let seed = cfg.seed;
    let reps: Vec<u64> = (0..args.reps).collect();
    let bar = progress::bar(cfg.epochs as u64 * args.reps, &cfg.name, args.show.quiet);
    bar.set_message("epochs");
    let start = Instant::now();
    let outcomes = run::run_reps(&prepared, seed, &reps, &|_, rec| {
        if rec.epoch > 0 {
            bar.inc(1);
        }
    })?;
    let elapsed = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let writing = || format!("writing results to {}", out.display());
    let mut records = Vec::with_capacity(outcomes.len());
    for o in &outcomes {
        let dir = results::rep_folder(&out, o.rep).with_context(writing)?;
        results::write_run(&dir, &prepared, seed, o.rep, &o.result, o.wall_s).with_context(writing)?;
        records.push(Rep::of(&prepared, seed, o.rep, &o.result, o.wall_s));
    }
    let summary = results::write_reps(&out, &cfg.name, &cfg.raw, seed, &records).with_context(writing)?;
    if !args.show.no_plots {
        super::plot::plot(&out, true)?;
    }
    if !args.show.quiet {
        print_reps(&prepared, &summary, elapsed);
        println!(
            "results in {} (one folder per repetition, means in epochs.csv, reps.csv)",
            out.display()
        );
    }
    Ok(())
}

fn mm(v: f64) -> f64 {
    1e3 * v
}

/// The summary of repetitions on stdout.
fn print_reps(prepared: &Prepared, sum: &RepsSummary, elapsed: f64) {
    println!(
        "{} (seed {}, {} repetitions): {:.2} s wall, {:.2} s of runs",
        sum.name, sum.seed, sum.reps, elapsed, sum.wall_s
    );
    let observed = |o: Option<f64>| {
        o.map(|v| format!("; as observed {:.1} mm mean", mm(v)))
            .unwrap_or_default()
    };
    let (train, test) = if sum.oarbf.is_some() {
        ("OARBF training queries: RMSE", "OARBF test queries: RMSE")
    } else {
        ("validation RMSE", "test RMSE")
    };
    for (what, s) in [(train, &sum.validation), (test, &sum.test)] {
        println!(
            "  {what} {:.1} ± {:.1} mm (median {:.1} mm{}) (mean ± std over repetitions)",
            mm(s.mean_m),
            mm(s.std_m),
            mm(s.median_m),
            observed(s.observed_mean_m)
        );
    }
    if let Some(o) = &sum.oarbf {
        println!(
            "  OARBF: {:.0} neurons (mean); consistency {:.1} % mean, {:.1} % median, {:.1} % lowest",
            o.neurons,
            100.0 * o.consistency.mean,
            100.0 * o.consistency.median,
            100.0 * o.consistency.min
        );
    }
    if let Some(median) = sum.samples_to_1cm_median {
        println!(
            "  {}validation RMSE below 1 cm in {} of {} repetitions, after {median} samples (median)",
            if sum.oarbf.is_some() { "LLM " } else { "" },
            sum.reached_1cm,
            sum.reps
        );
    }
    print_paper(prepared);
}

/// The paper's figures for the config, if it names them.
fn print_paper(prepared: &Prepared) {
    if let Some(p) = &prepared.config.paper {
        let f = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v} mm"));
        println!(
            "  paper: validation {}, test {} ({})",
            f(p.validation_rmse_mm),
            f(p.test_rmse_mm),
            p.note
        );
    }
}

fn print_one(prepared: &Prepared, result: &RunResult, wall: f64) {
    let cfg = &prepared.config;
    println!(
        "{} (seed {}): {} samples, {} prototypes, {:.2} s",
        cfg.name,
        cfg.seed,
        result.samples,
        result.prototypes(),
        wall
    );
    if let Some(r) = &result.robot {
        print_robot(r, result.samples);
    }
    let on_model = if result.robot.is_some() {
        "on the model (the config's body, not the robot): "
    } else {
        ""
    };
    let obs = |o: Option<f64>| o.map(|v| format!(", {:.1} mm as observed", mm(v))).unwrap_or_default();
    println!(
        "  {on_model}validation RMSE {:.1} mm{} (max {:.1} mm, {} of {} training targets missed by > 1 cm)",
        mm(result.train.rmse()),
        obs(result.train.observed_rmse()),
        mm(result.train.max()),
        result.train.missed(0.01),
        prepared.train.len()
    );
    println!(
        "  {on_model}test RMSE {:.1} mm{} on {} test targets",
        mm(result.test.rmse()),
        obs(result.test.observed_rmse()),
        prepared.test.len()
    );
    if let Some(s) = stats::samples_to(&result.epochs, 0.01) {
        println!("  {on_model}validation RMSE below 1 cm after {s} samples");
    }
    if let Some(o) = &result.oarbf {
        println!(
            "  OARBF: {} neurons; feedback queries from {} home postures: training RMSE {:.1} mm{}, test RMSE {:.1} mm{}, {:.1} % consistent, {:.1} % converged; {} of {} test queries worse than 8 mm",
            o.neurons,
            o.train.len(),
            mm(o.train_rmse()),
            obs(o.train_observed_rmse()),
            mm(o.test_rmse()),
            obs(o.test_observed_rmse()),
            100.0 * o.consistency(),
            100.0 * o.converged(),
            o.test_missed(0.008),
            o.test_queries()
        );
    }
    print_paper(prepared);
    if let Some(why) = &result.stopped {
        println!("  stopped early: {why}");
    }
}

/// What a run measured on its robot: the figures to read as its accuracy.
fn print_robot(r: &RobotRecord, samples: u64) {
    let f = RobotFigures::of(r, samples);
    let truth = |t: Option<f64>| {
        t.map(|v| format!("; the simulated robot's truth {:.1} mm", mm(v)))
            .unwrap_or_default()
    };
    let sigma = mm(f.noise_sigma_m);
    match &f.test {
        Some(t) if t.targets == 0 => println!(
            "  on the robot: none of the {} test targets could be observed (every observation refused or lost)",
            t.lost
        ),
        Some(t) => println!(
            "  on the robot: test RMSE {:.1} mm with the observation noise (σ ≈ {sigma:.1} mm) removed, {:.1} mm as observed, on {} test targets{}{}",
            mm(t.rmse_m),
            mm(t.observed_rmse_m),
            t.targets,
            match t.lost {
                0 => String::new(),
                k => format!(" ({k} not observed)"),
            },
            truth(t.true_rmse_m)
        ),
        None => println!("  on the robot: the test targets were not measured (the run stopped first)"),
    }
    if let Some(v) = &f.validation {
        println!(
            "  on the robot: validation RMSE {:.1} mm noise removed, {:.1} mm as observed, on {} training targets after epoch {}{}",
            mm(v.rmse_m),
            mm(v.observed_rmse_m),
            v.targets,
            v.epoch,
            truth(v.true_rmse_m)
        );
    }
    println!(
        "  evaluation on the robot: {} movements ({:.1} % of all movements), {} observations{}; {} learning samples",
        f.eval_movements,
        100.0 * f.eval_share,
        f.eval_observations,
        match f.eval_outliers {
            0 => String::new(),
            k => format!(" ({k} rejected as outliers)"),
        },
        f.learning_movements
    );
}

/// The home as the robot shows it, at the start of a run on a robot.
fn home_note(r: &RobotRecord) -> String {
    if r.received == 0 {
        return format!(
            "robot: its hand at home could not be observed ({} observations refused or lost); the figures on the robot come from the targets alone",
            RobotRecord::HOME_REPEATS
        );
    }
    let (offset, sigma) = (r.home_offset(), r.noise_sigma());
    let n = r.home_model.len() as f64;
    let mut note = format!(
        "robot: its hand at home is {:.1} mm from where the model puts it (observation noise σ ≈ {:.1} mm per coordinate, from {} observations)",
        mm(offset),
        mm(sigma),
        RobotRecord::HOME_REPEATS
    );
    if offset > 0.005 + 3.0 * sigma * n.sqrt() / (RobotRecord::HOME_REPEATS as f64).sqrt() {
        note.push_str(": learning the robot, not the model");
    }
    note
}

/// Locks a result folder for this process and removes a crash's temporary files from it.
fn take_folder(dir: &Path, quiet: bool) -> Result<folders::Lock> {
    let lock = folders::lock(dir, &mut |note| {
        if !quiet {
            eprintln!("note: {note}");
        }
    })?;
    folders::clean_temp_files(dir);
    Ok(lock)
}

/// `goalbabble resume DIR`.
pub fn resume(args: ResumeArgs) -> Result<()> {
    if !args.dir.is_dir() {
        bail!(
            "cannot read {}: there is no folder {}",
            args.dir.join("checkpoint.json").display(),
            args.dir.display()
        );
    }
    let lock = take_folder(&args.dir, args.show.quiet)?;
    let (mut cp, note) = resume_point(&args.dir, args.checkpoint.as_deref())?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    let base_dir = cp.base_dir.clone();
    let source = args.dir.join("checkpoint.json").display().to_string();
    let config = cp
        .raw_config(&source)?
        .check(&base_dir)
        .context("the checkpoint's config")?;
    // "finished" is believed only of a state that has finished: every epoch, or an early stop.
    let complete = cp.run.epochs.len() > config.epochs || cp.run.stopped.is_some();
    if cp.finished && !complete {
        eprintln!(
            "note: {source} says the run finished, but it holds {} of its {} epochs; continuing it",
            cp.run.epochs.len().saturating_sub(1),
            config.epochs
        );
        cp.finished = false;
    }
    if cp.finished && results_complete(&args.dir) {
        bail!(
            "the run in {} has finished and its results are written; nothing to resume",
            args.dir.display()
        );
    }
    if let Some(why) = cp.run.stopped.as_deref().filter(|w| w.contains("diverged")) {
        bail!(
            "the run in {} stopped early ({why}); resuming would diverge again at the same sample (its last finite model is in {})",
            args.dir.display(),
            args.dir.join("model.json").display()
        );
    }
    let prepared = Prepared::new(config).context("building the target sets")?;
    if cp.finished {
        // Finished, but the result files are missing or incomplete (a crash or a full disk
        // after the last checkpoint): write them from the finished state.
        let limits = cp.run.babbler.params().limits.clone();
        let run = Run::from_state(&prepared, cp.run, &limits)?;
        let result = run.finish();
        results::write_run(&args.dir, &prepared, prepared.config.seed, 0, &result, 0.0)
            .with_context(|| format!("writing results to {}", args.dir.display()))?;
        if !args.show.no_plots {
            super::plot::plot(&args.dir, true)?;
        }
        if !args.show.quiet {
            println!(
                "the run in {} had finished, but its result files were missing or incomplete: written again from the checkpoint",
                args.dir.display()
            );
            print_one(&prepared, &result, 0.0);
        }
        drop(lock);
        return Ok(());
    }
    if let Some(given) = &args.robot.robot {
        if config::robot_spec(given)?.is_some() {
            bail!(
                "resume --robot takes a remote robot (tcp://HOST:PORT or 'exec:COMMAND ARGS'), not {}: a simulated robot is part of the run's config, and the run resumes on the one it learned on",
                shown(given)
            );
        }
    }
    let robot = match (&args.robot.robot, &cp.robot) {
        (Some(given), _) => Some(given.clone()),
        (None, Some(stored)) if stored.starts_with("exec:") => bail!(
            "the run in {} learned on the robot `{}`, a command goalbabble would run; resume runs only a command you give: check it, then `goalbabble resume {} --robot '{}'`",
            args.dir.display(),
            shown(stored),
            args.dir.display(),
            shown(stored)
        ),
        (None, stored) => {
            if let (Some(s), false) = (stored, args.show.quiet) {
                eprintln!("robot: resuming on the run's robot {}", shown(s));
            }
            stored.clone()
        }
    };
    single(
        &prepared,
        &args.dir,
        &base_dir,
        robot,
        &args.robot,
        args.show,
        Some(cp),
        lock,
    )
}

/// A robot spec from a file, cut to a length a message can show.
fn shown(spec: &str) -> String {
    goalbabble::echo::echo(spec)
}

fn connect(spec: &str, prepared: &Prepared, flags: &RobotArgs) -> Result<RemoteBody> {
    let endpoint = Endpoint::parse(spec)?;
    if !(flags.timeout_s.is_finite() && flags.timeout_s > 0.0) {
        bail!(
            "--timeout-s should be > 0, but is {}",
            goalbabble::echo::number(flags.timeout_s)
        );
    }
    let opts = RemoteOptions {
        timeout: Duration::from_secs_f64(flags.timeout_s.min(86_400.0)),
        retries: flags.retries,
        reconnects: flags.reconnects,
        observation_noise: prepared.config.body.noise_sigma,
        ..RemoteOptions::default()
    };
    let body = RemoteBody::connect(endpoint, opts, Box::new(|msg: &str| eprintln!("robot: {msg}")))?;
    let model = prepared.config.body.model.as_ref();
    if body.m() != model.m() || body.n() != model.n() {
        bail!(
            "the robot {spec} has m = {} joints and n = {} task dimensions, but the config's body has m = {}, n = {}",
            body.m(),
            body.n(),
            model.m(),
            model.n()
        );
    }
    if body.limits() != model.limits() {
        eprintln!("robot: its joint limits differ from the config's body; commands are clipped to the robot's");
    }
    Ok(body)
}

/// What a single run shows and saves between epochs: the progress bar, checkpoints, Ctrl-C.
struct SingleRun<'a> {
    bar: indicatif::ProgressBar,
    quiet: bool,
    checkpoints: Checkpointer,
    stop: &'a AtomicBool,
    /// This session's bounds: learning samples, and the instant to stop at.
    max_samples: Option<u64>,
    deadline: Option<Instant>,
    /// Samples asked for in this session (`stop` is asked once before each).
    asked: std::cell::Cell<u64>,
    /// Which bound stopped the session, if one did.
    bounded: std::cell::Cell<Option<&'static str>>,
    started: Instant,
    movements_at_start: u64,
}

impl Observer for SingleRun<'_> {
    fn stop(&self) -> bool {
        if self.stop.load(Ordering::SeqCst) {
            return true;
        }
        let asked = self.asked.get();
        let bound = if self.max_samples.is_some_and(|max| asked >= max) {
            Some("--max-samples")
        } else if self.deadline.is_some_and(|d| Instant::now() >= d) {
            Some("--max-minutes")
        } else {
            None
        };
        if bound.is_some() {
            self.bounded.set(bound);
            return true;
        }
        self.asked.set(asked + 1);
        false
    }

    fn epoch(&mut self, run: &Run<'_>, body: &dyn Body, rec: &EpochRow) -> Result<(), RunError> {
        if rec.epoch > 0 {
            self.bar.inc(1);
        }
        if let (0, Some(r), false) = (rec.epoch, run.robot(), self.quiet) {
            self.bar.suspend(|| eprintln!("{}", home_note(r)));
        }
        let val = match run.robot().and_then(|r| r.rows.last()) {
            Some(row) => format!("robot val {:.1} mm", mm(row.rmse_m)),
            None => format!("val {:.1} mm", mm(rec.val_rmse_m)),
        };
        let movements = run.samples() + run.robot().map_or(0, |r| r.movements);
        let rate =
            movements.saturating_sub(self.movements_at_start) as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar
            .set_message(format!("{val}, {} prototypes, {rate:.1} movements/s", rec.prototypes));
        Ok(self.checkpoints.after_epoch(run, body)?)
    }

    fn interrupted(&mut self, run: &Run<'_>, body: &dyn Body) -> Result<(), RunError> {
        self.bar.finish_and_clear();
        Ok(self.checkpoints.write(run, body, false)?)
    }

    fn ended(&mut self, run: &Run<'_>, body: &dyn Body) -> Result<(), RunError> {
        self.bar.finish_and_clear();
        Ok(self.checkpoints.write(run, body, run.stopped().is_none())?)
    }
}

/// One run (fresh, or continued from `resume`), with checkpoints, on a simulated or remote body;
/// `lock` holds its folder.
#[allow(clippy::too_many_arguments)]
fn single(
    prepared: &Prepared,
    out: &Path,
    base_dir: &Path,
    robot: Option<String>,
    flags: &RobotArgs,
    shown: ShowArgs,
    resume: Option<CheckpointFile>,
    lock: folders::Lock,
) -> Result<()> {
    let cfg = &prepared.config;
    if !(flags.checkpoint_interval.is_finite() && flags.checkpoint_interval >= 0.0) {
        bail!(
            "--checkpoint-interval should be a number of seconds >= 0, but is {}",
            goalbabble::echo::number(flags.checkpoint_interval)
        );
    }
    let mut remote = None;
    let mut sim = None;
    let body: &mut dyn Body = match &robot {
        Some(spec) => remote.insert(connect(spec, prepared, flags)?),
        None => {
            let seed = resume.as_ref().map_or(cfg.seed, |c| c.run.seed);
            let b = sim.insert(run::sim_body(prepared, seed, 0)?);
            if let Some(rng) = resume.as_ref().and_then(|c| c.body_rng.clone()) {
                b.set_rng(rng);
            }
            b
        }
    };
    let mut run = match resume {
        Some(cp) => Run::from_state(prepared, cp.run, body.limits())?,
        None => Run::new(prepared, cfg.seed, 0, body.limits())?,
    };
    if let Some(why) = run.clear_stop() {
        eprintln!("continuing a run that had stopped early ({why})");
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Only one handler per process; a second `single` in one process keeps the first.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let bar = progress::bar(cfg.epochs as u64, &cfg.name, shown.quiet);
    bar.set_position(run.epochs().len().saturating_sub(1).min(cfg.epochs) as u64);
    if let Some(m) = flags.max_minutes.filter(|m| !(m.is_finite() && *m > 0.0)) {
        bail!("--max-minutes should be a number of minutes > 0, but is {m}");
    }
    if (flags.max_samples.is_some() || flags.max_minutes.is_some()) && flags.no_checkpoint {
        bail!("--max-samples and --max-minutes stop a run to be resumed, and --no-checkpoint leaves nothing to resume from");
    }
    if flags.max_samples == Some(0) {
        bail!("--max-samples should be at least 1, but is 0");
    }
    let started = Instant::now();
    let mut observer = SingleRun {
        max_samples: flags.max_samples,
        deadline: flags
            .max_minutes
            .map(|m| started + Duration::from_secs_f64((60.0 * m).min(1e9))),
        asked: std::cell::Cell::new(0),
        bounded: std::cell::Cell::new(None),
        started,
        movements_at_start: run.samples() + run.robot().map_or(0, |r| r.movements),
        bar,
        quiet: shown.quiet,
        checkpoints: Checkpointer::new(
            out,
            prepared,
            base_dir,
            robot.clone(),
            flags.checkpoint_interval,
            !flags.no_checkpoint,
        ),
        stop: &stop,
    };
    let start = Instant::now();
    let samples_at_start = run.samples();
    let robot_at_start = run.robot().map_or((0, 0), |r| (r.observations, r.received));
    let ended = drive(&mut run, body, &mut observer)?;
    if let (Ended::Interrupted, Some(bound)) = (ended, observer.bounded.get()) {
        eprintln!(
            "stopped by {bound} after {} samples in this session ({} in all, of {}); the run's state is in {}; continue with `goalbabble resume {}`",
            run.samples() - samples_at_start,
            run.samples(),
            cfg.epochs * cfg.samples_per_epoch,
            observer.checkpoints.path().display(),
            out.display()
        );
        return Ok(());
    }
    if ended == Ended::Interrupted {
        eprintln!(
            "interrupted after {} samples; the run's state is in {}; continue with `goalbabble resume {}`",
            run.samples(),
            observer.checkpoints.path().display(),
            out.display()
        );
        drop(lock);
        std::process::exit(130);
    }
    let stopped = run.stopped().map(str::to_string);
    let wall = start.elapsed().as_secs_f64();
    let result = run.finish();
    results::write_run(out, prepared, cfg.seed, 0, &result, wall)
        .with_context(|| format!("writing results to {}", out.display()))?;
    if !shown.no_plots {
        super::plot::plot(out, true)?;
    }
    if !shown.quiet {
        print_one(prepared, &result, wall);
        if let Some(b) = &remote {
            let st = b.stats();
            let learned = result.samples - samples_at_start;
            let (eval_sent, eval_received) = result.robot.as_ref().map_or((0, 0), |r| {
                (r.observations - robot_at_start.0, r.received - robot_at_start.1)
            });
            // Positions neither learned nor evaluated were rejected; before the home was
            // measured on the robot (a run that stopped there) none are learned or evaluated.
            let rejected = match st.observed.saturating_sub(learned + eval_received) {
                k if k > 0 && result.robot.is_some() => {
                    format!(" ({k} rejected: not finite, or beyond the plausible distance)")
                }
                _ => String::new(),
            };
            println!(
                "  robot: {} commands sent ({eval_sent} of them to evaluate), {} positions{rejected}, {} refused, {} failed, {} timeouts, {} reconnections; {:.1} samples/s",
                st.sent,
                st.observed,
                st.refused,
                st.failed,
                st.timeouts,
                st.reconnects,
                learned as f64 / wall.max(1e-9)
            );
        }
        println!("results in {}", out.display());
    }
    if let Some(why) = stopped {
        if why.contains("diverged") {
            bail!(
                "the run stopped early ({why}); the last finite model is written to {dir}",
                dir = out.display()
            );
        }
        bail!(
            "the run stopped early ({why}); what it learned is written to {dir}; once the cause is fixed, continue with `goalbabble resume {dir}`",
            dir = out.display()
        );
    }
    Ok(())
}
