//! The `goalbabble` command line: a thin layer over the library. Raw flags are validated into a
//! checked config before anything runs; results go to files.

mod cmd;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use cmd::run::{ResumeArgs, RunArgs};
use cmd::serve::ServeArgs;
use cmd::table::{MergeArgs, TableArgs};
use cmd::tune::TuneArgs;
use goalbabble_lab::config::{self, PRESETS};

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
    /// Continue an interrupted run from its folder's checkpoint.
    Resume(ResumeArgs),
    /// Serve a simulated body over the robot line protocol (TCP or stdin/stdout).
    ServeSim(ServeArgs),
    /// Draw the figures (PNG and SVG) and index.html of a result folder of run or table1.
    Plot {
        /// The folder `run` or `table1` wrote.
        dir: PathBuf,
        /// Print nothing.
        #[arg(long, short)]
        quiet: bool,
    },
    /// The paper's Table I (goal-selection rows) over repetitions, beside the paper's figures.
    Table1(TableArgs),
    /// Combine the folders of sharded `table1` runs into one table.
    Merge(MergeArgs),
    /// Pattern search over config fields (mean + std of the final validation RMSEs over seeds),
    /// reported on seeds it was not tuned on.
    Tune(TuneArgs),
    /// The learning benchmark: RMSE after 1k–50k samples, samples to 10 / 5 mm, collapses.
    Bench(cmd::bench::BenchArgs),
    /// AGB and explauto's arm against the paper's and explauto's figures (the paper's scheme beside
    /// goalbabble's).
    Compare(cmd::compare::CompareArgs),
    /// Write a commented config for a new arm (from its URDF) that runs as it is.
    Init(cmd::init::InitArgs),
    /// Print a preset's whole commented TOML config, to copy and edit; with a config file or
    /// `--set`, the whole config they resolve to (checked, as `run` would use it).
    Config {
        /// A config file to resolve over its base preset.
        file: Option<PathBuf>,
        /// The preset (see `goalbabble presets`; default: the file's `preset` key, else planar10).
        #[arg(long)]
        preset: Option<String>,
        /// Override a config field (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Print the reference of every config field instead (the table in docs/config.md).
        #[arg(long, conflicts_with_all = ["file", "preset", "set"])]
        reference: bool,
    },
    /// List the embedded presets.
    Presets,
    /// Forward kinematics: the end-effector position for each row of joint values (CSV to stdout).
    Fk {
        /// The robot: a preset's name (planar10, explauto50, ...), baxter-left, or urdf:PATH#END_LINK.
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
        /// Also compute the position reached and the error on this robot (a --robot spec as for fk).
        #[arg(long)]
        robot: Option<String>,
        /// Query the model's OARBF by output feedback from these start postures: a CSV with one
        /// row per target, or a single row for all.
        #[arg(long)]
        start: Option<PathBuf>,
    },
}

/// A file size limit (`ulimit -f`) kills a process with SIGXFSZ by default, silently: ignored, a
/// write past the limit fails with "File too large" instead, and the run says where and stops
/// (what it saved before stays; `resume` continues).
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN at start-up, before any other thread
    // exists; no handler runs.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

fn main() {
    ignore_file_size_signal();
    let cli = Cli::parse();
    let result = match cli.command {
        None => RunArgs::defaults().map_err(Into::into).and_then(cmd::run::run),
        Some(Command::Run(args)) => cmd::run::run(args),
        Some(Command::Resume(args)) => cmd::run::resume(args),
        Some(Command::ServeSim(args)) => cmd::serve::serve_sim(args),
        Some(Command::Plot { dir, quiet }) => cmd::plot::plot(&dir, quiet),
        Some(Command::Table1(args)) => cmd::table::table1(args),
        Some(Command::Merge(args)) => cmd::table::merge(args),
        Some(Command::Tune(args)) => cmd::tune::tune(args),
        Some(Command::Bench(args)) => cmd::bench::bench(args),
        Some(Command::Compare(args)) => cmd::compare::compare(args),
        Some(Command::Init(args)) => cmd::init::init(args),
        Some(Command::Config { reference: true, .. }) => {
            print!("{}", config::reference());
            Ok(())
        }
        Some(Command::Config {
            file: None,
            preset,
            set,
            ..
        }) if set.is_empty() => {
            let name = preset.as_deref().unwrap_or("planar10");
            if let Some(note) = config::rename_note(name, false) {
                eprintln!("note: {note}");
            }
            config::preset_toml(name).map(|t| print!("{t}")).map_err(Into::into)
        }
        Some(Command::Config { file, preset, set, .. }) => config::load(file.as_deref(), preset.as_deref(), &set)
            .map_err(anyhow::Error::from)
            .and_then(|cfg| {
                for note in &cfg.notes {
                    eprintln!("note: {note}");
                }
                print!("{}", toml::to_string(&cfg.raw)?);
                Ok(())
            }),
        Some(Command::Presets) => {
            let width = PRESETS.iter().map(|p| p.name.len()).max().unwrap_or(0);
            for p in PRESETS {
                println!("{:<width$} {}", p.name, p.description());
            }
            Ok(())
        }
        Some(Command::Fk { robot, q }) => cmd::query::fk(&robot, &q),
        Some(Command::Reach {
            model,
            targets,
            robot,
            start,
        }) => cmd::query::reach(&model, &targets, robot.as_deref(), start.as_deref()),
    };
    if let Err(e) = result {
        // Output piped into a reader that stopped (`goalbabble fk … | head`): nothing went wrong.
        let closed = e.chain().any(|c| {
            c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        });
        if closed {
            std::process::exit(0);
        }
        // Each cause of the chain bounded: an input echoed whole (a 5 MB CSV field, a TOML
        // string, a --set value) cannot flood the terminal; the first words name what it was.
        let causes: Vec<String> = e
            .chain()
            .map(|c| goalbabble::echo::message(&c.to_string(), goalbabble::echo::MESSAGE_MAX))
            .collect();
        eprintln!("error: {}", causes.join(": "));
        std::process::exit(1);
    }
}
