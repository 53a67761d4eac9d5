//! `goalbabble run`: one run, or `--reps N` repetitions in parallel; `goalbabble resume`. A
//! single run learns on the config's simulated body or on a remote robot (`--robot`), writes a
//! checkpoint after every epoch and on Ctrl-C, and can be continued from it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble::aggregate::RepRecord;
use goalbabble::body::{Body, SimBody};
use goalbabble::config;
use goalbabble::experiment::{self, Prepared};
use goalbabble::output::{self, CheckpointFile, CHECKPOINT, CHECKPOINT_PREV};
use goalbabble::remote::{Endpoint, RemoteBody, RemoteOptions};
use goalbabble::rng::{stream, Stream};
use goalbabble::session::{Advance, Session};

use super::{progress, ShowArgs};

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
    #[command(flatten)]
    pub show: ShowArgs,
    #[command(flatten)]
    pub robot: RobotArgs,
}

/// How to reach a remote robot, and checkpointing.
#[derive(Args, Default, Clone)]
pub struct RobotArgs {
    /// Learn on a remote robot instead of the config's simulated body: tcp://HOST:PORT, or
    /// 'exec:COMMAND ARGS' for a program speaking the protocol on stdin/stdout. The config's body
    /// stays the model for targets and evaluation; its dimensions must match the robot's.
    #[arg(long)]
    pub robot: Option<String>,
    /// Seconds to wait for the robot's reply to one command (and for its hello).
    #[arg(long, default_value_t = 30.0)]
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
    #[arg(long, default_value_t = 1.0)]
    pub checkpoint_interval: f64,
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
    let base_dir = match args.config.as_deref().and_then(Path::parent) {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let base_dir = std::fs::canonicalize(&base_dir).unwrap_or(base_dir);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(&cfg.raw.name));
    let seed = cfg.raw.seed;
    if args.reps > 1 && args.robot.robot.is_some() {
        bail!(
            "--robot learns on one robot: it takes a single run, not --reps {}",
            args.reps
        );
    }
    let prepared = Prepared::new(cfg).context("building the target sets")?;
    if args.reps == 1 {
        let robot = args.robot.robot.clone();
        return single(&prepared, &out, &base_dir, robot, &args.robot, args.show, None);
    }
    let cfg = &prepared.config;
    let reps: Vec<u64> = (0..args.reps).collect();
    let bar = progress::bar(cfg.epochs as u64 * args.reps, &cfg.raw.name, args.show.quiet);
    bar.set_message("epochs");
    let start = Instant::now();
    let outcomes = experiment::run_reps(&prepared, seed, &reps, &|_, rec| {
        if rec.epoch > 0 {
            bar.inc(1);
        }
    })?;
    let elapsed = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let writing = || format!("writing results to {}", out.display());
    let mut records = Vec::with_capacity(outcomes.len());
    for o in &outcomes {
        output::write_run(&rep_dir(&out, o.rep), &prepared, seed, o.rep, &o.result, o.wall_s).with_context(writing)?;
        records.push(RepRecord::from_result(o.rep, seed, &o.result, o.wall_s));
    }
    let config_json = serde_json::to_value(&cfg.raw).context("the config as JSON")?;
    let summary = output::write_reps(&out, &cfg.raw.name, &config_json, seed, &records).with_context(writing)?;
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

/// The summary of repetitions on stdout.
fn print_reps(prepared: &Prepared, sum: &output::RepsSummary, elapsed: f64) {
    let mm = |v: f64| 1e3 * v;
    println!(
        "{} (seed {}, {} repetitions): {:.2} s wall, {:.2} s of runs",
        sum.name, sum.seed, sum.reps, elapsed, sum.wall_s
    );
    let observed = |o: Option<f64>| {
        o.map(|v| format!("; as observed {:.1} mm mean", mm(v)))
            .unwrap_or_default()
    };
    let (train, test) = if sum.neurons.is_some() {
        ("OARBF training queries: RMSE", "OARBF test queries: RMSE")
    } else {
        ("validation RMSE", "test RMSE")
    };
    println!(
        "  {train} {:.1} ± {:.1} mm (median {:.1} mm{}) (mean ± std over repetitions)",
        mm(sum.validation_rmse_m),
        mm(sum.validation_rmse_std_m),
        mm(sum.validation_rmse_median_m),
        observed(sum.validation_observed_rmse_m)
    );
    println!(
        "  {test} {:.1} ± {:.1} mm (median {:.1} mm{})",
        mm(sum.test_rmse_m),
        mm(sum.test_rmse_std_m),
        mm(sum.test_rmse_median_m),
        observed(sum.test_observed_rmse_m)
    );
    if let (Some(n), Some(c)) = (sum.neurons, sum.consistency) {
        println!(
            "  OARBF: {n:.0} neurons (mean); consistency {:.1} % mean, {:.1} % median, {:.1} % lowest",
            100.0 * c.mean,
            100.0 * c.median,
            100.0 * c.min
        );
    }
    if let Some(median) = sum.samples_to_1cm_median {
        println!(
            "  {}validation RMSE below 1 cm in {} of {} repetitions, after {median} samples (median)",
            if sum.neurons.is_some() { "LLM " } else { "" },
            sum.reached_1cm,
            sum.reps
        );
    }
    print_paper(prepared);
}

/// The paper's figures for the config, if it names them.
fn print_paper(prepared: &Prepared) {
    if let Some(p) = &prepared.config.raw.paper {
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
            "  OARBF: {} neurons; feedback queries from {} home postures: training RMSE {:.1} mm{}, test RMSE {:.1} mm{}, {:.1} % consistent, {:.1} % converged; {} of {} test queries worse than 8 mm",
            o.net.neurons(),
            o.train.len(),
            mm(o.train_rmse()),
            obs(o.train_observed_rmse()),
            mm(o.test_rmse()),
            obs(o.test_observed_rmse()),
            100.0 * o.consistency(),
            100.0 * o.converged(),
            o.test_missed(0.008),
            o.test.iter().map(|e| e.errors.len()).sum::<usize>()
        );
    }
    print_paper(prepared);
    if let Some(why) = &result.stopped {
        println!("  stopped early: {why}");
    }
}

/// `goalbabble resume DIR`.
pub fn resume(args: ResumeArgs) -> Result<()> {
    let path = args.checkpoint.clone().unwrap_or_else(|| args.dir.join(CHECKPOINT));
    let prev = args.dir.join(CHECKPOINT_PREV);
    let read = |p: &Path| -> Result<CheckpointFile> {
        let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        CheckpointFile::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))
    };
    let cp = match read(&path) {
        Ok(cp) => cp,
        Err(e) if args.checkpoint.is_none() && prev.exists() => {
            let hint = match read(&prev) {
                Ok(_) => format!(
                    "the previous checkpoint {} is intact: continue from it with `goalbabble resume {} --checkpoint {}`",
                    prev.display(),
                    args.dir.display(),
                    prev.display()
                ),
                Err(e2) => format!("the previous checkpoint is not usable either: {e2:#}"),
            };
            if path.exists() {
                bail!("{e:#}\n{hint}");
            }
            // Killed between the two renames of a checkpoint write: the previous one is the latest.
            eprintln!("{} is missing; continuing from {}", path.display(), prev.display());
            read(&prev)?
        }
        Err(e) => return Err(e),
    };
    if cp.finished {
        bail!(
            "the run in {} has finished (its results are written); nothing to resume",
            args.dir.display()
        );
    }
    let base_dir = cp.base_dir.clone();
    let config = cp
        .raw_config()
        .map_err(anyhow::Error::msg)?
        .check(&base_dir)
        .context("the checkpoint's config")?;
    let prepared = Prepared::new(config).context("building the target sets")?;
    let robot = args.robot.robot.clone().or(cp.robot.clone());
    single(&prepared, &args.dir, &base_dir, robot, &args.robot, args.show, Some(cp))
}

/// The body of a single run: the config's simulated one, or a remote robot.
enum RunBody {
    Sim(Box<SimBody>),
    Remote(Box<RemoteBody>),
}

impl RunBody {
    fn as_body(&mut self) -> &mut dyn Body {
        match self {
            RunBody::Sim(b) => b.as_mut(),
            RunBody::Remote(b) => b.as_mut(),
        }
    }
}

fn connect(spec: &str, prepared: &Prepared, flags: &RobotArgs) -> Result<RemoteBody> {
    let endpoint = Endpoint::parse(spec).map_err(anyhow::Error::msg)?;
    if !(flags.timeout_s.is_finite() && flags.timeout_s > 0.0) {
        bail!("--timeout-s should be > 0, but is {}", flags.timeout_s);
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

/// One run (fresh, or continued from `resume`), with checkpoints, on a simulated or remote body.
fn single(
    prepared: &Prepared,
    out: &Path,
    base_dir: &Path,
    robot: Option<String>,
    flags: &RobotArgs,
    shown: ShowArgs,
    resume: Option<CheckpointFile>,
) -> Result<()> {
    let quiet = shown.quiet;
    let cfg = &prepared.config;
    if !(flags.checkpoint_interval.is_finite() && flags.checkpoint_interval >= 0.0) {
        bail!(
            "--checkpoint-interval should be a number of seconds >= 0, but is {}",
            flags.checkpoint_interval
        );
    }
    let mut body = match &robot {
        Some(spec) => RunBody::Remote(Box::new(connect(spec, prepared, flags)?)),
        None => {
            let seed = resume.as_ref().map_or(cfg.raw.seed, |c| c.session.seed);
            let mut b = SimBody::new(
                cfg.body.model.clone(),
                cfg.body.noise_sigma,
                stream(seed, 0, Stream::Body),
            )?;
            if let Some(rng) = resume.as_ref().and_then(|c| c.body_rng.clone()) {
                b.set_rng(rng);
            }
            RunBody::Sim(Box::new(b))
        }
    };
    let mut session = match &resume {
        Some(cp) => Session::resume(prepared, &cp.session)?,
        None => Session::new(prepared, cfg.raw.seed, 0)?,
    };
    if let Some(why) = session.clear_stop() {
        eprintln!("continuing a run that had stopped early ({why})");
    }
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Only one handler per process; a second `single` in one process keeps the first.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let config_toml = toml::to_string(&cfg.raw).context("the config as TOML")?;
    let checkpoint = |session: &Session, body: &RunBody, finished: bool| -> Result<()> {
        if flags.no_checkpoint {
            return Ok(());
        }
        let file = CheckpointFile {
            format: CheckpointFile::FORMAT.into(),
            version: CheckpointFile::VERSION,
            goalbabble_version: env!("CARGO_PKG_VERSION").into(),
            config: config_toml.clone(),
            base_dir: base_dir.to_path_buf(),
            robot: robot.clone(),
            body_rng: match body {
                RunBody::Sim(b) => Some(b.rng().clone()),
                RunBody::Remote(_) => None,
            },
            finished,
            session: session.checkpoint(),
        };
        file.write(out)
            .with_context(|| format!("writing the checkpoint to {}", out.display()))
    };
    let done_epochs = session.epochs().len().saturating_sub(1) as u64;
    let bar = progress::bar(cfg.epochs as u64, &cfg.raw.name, quiet);
    bar.set_position(done_epochs.min(cfg.epochs as u64));
    let start = Instant::now();
    let samples_at_start = session.samples();
    let mut last_checkpoint: Option<Instant> = None;
    loop {
        match session.next_epoch(body.as_body(), &|| stop.load(Ordering::SeqCst)) {
            Advance::Epoch(rec) => {
                if rec.epoch > 0 {
                    bar.inc(1);
                }
                bar.set_message(format!(
                    "val {:.1} mm, {} prototypes",
                    rec.val_rmse * 1e3,
                    rec.prototypes
                ));
                if last_checkpoint.is_none_or(|t| t.elapsed().as_secs_f64() >= flags.checkpoint_interval) {
                    checkpoint(&session, &body, false)?;
                    last_checkpoint = Some(Instant::now());
                }
            }
            Advance::Interrupted => {
                bar.finish_and_clear();
                checkpoint(&session, &body, false)?;
                eprintln!(
                    "interrupted after {} samples; the run's state is in {}; continue with `goalbabble resume {}`",
                    session.samples(),
                    out.join(CHECKPOINT).display(),
                    out.display()
                );
                std::process::exit(130);
            }
            Advance::Done => break,
        }
    }
    bar.finish_and_clear();
    let stopped = session.stopped().map(str::to_string);
    checkpoint(&session, &body, stopped.is_none())?;
    let wall = start.elapsed().as_secs_f64();
    let result = session.finish();
    output::write_run(out, prepared, cfg.raw.seed, 0, &result, wall)
        .with_context(|| format!("writing results to {}", out.display()))?;
    if !shown.no_plots {
        super::plot::plot(out, true)?;
    }
    if !quiet {
        print_one(prepared, cfg.raw.seed, &result, wall);
        if let RunBody::Remote(b) = &body {
            let st = b.stats();
            println!(
                "  robot: {} commands sent, {} positions, {} refused, {} failed, {} timeouts, {} reconnections; {:.1} samples/s",
                st.sent,
                st.observed,
                st.refused,
                st.failed,
                st.timeouts,
                st.reconnects,
                (result.samples - samples_at_start) as f64 / wall.max(1e-9)
            );
        }
        println!("results in {}", out.display());
    }
    if let Some(why) = stopped {
        bail!(
            "the run stopped early ({why}); what it learned is written to {dir}; once the cause is fixed, continue with `goalbabble resume {dir}`",
            dir = out.display()
        );
    }
    Ok(())
}
