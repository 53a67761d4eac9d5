//! `goalbabble compare`: the experiments of docs/results.md ("Many solutions, small networks") —
//! each run for `--reps` repetitions on `--seed`, the paper's scheme beside goalbabble's, printed
//! as one Markdown table beside the paper's and explauto's figures.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble_lab::compare::{experiment, row, table, EXPERIMENTS};
use goalbabble_lab::{config, run_reps, Prepared};

/// Flags of `goalbabble compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The experiments, comma-separated (default: all of agb-random, agb-interest, baxter-agb,
    /// explauto50).
    #[arg(long, value_delimiter = ',')]
    pub rows: Vec<String>,
    /// Repetitions per preset.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub reps: u64,
    /// The learning seed; keep it apart from the seeds parameters were tuned on.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Override any config field of every preset (repeatable), e.g. --set schedule.epochs=100.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Write the table to this file too.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `goalbabble compare`.
pub fn compare(args: CompareArgs) -> Result<()> {
    let mut chosen = Vec::new();
    for key in &args.rows {
        match experiment(key) {
            Some(e) => chosen.push(e),
            None => bail!(
                "--rows: unknown experiment {key:?}; expected some of {}",
                EXPERIMENTS.iter().map(|e| e.key).collect::<Vec<_>>().join(", ")
            ),
        }
    }
    if chosen.is_empty() {
        chosen = EXPERIMENTS.iter().collect();
    }
    let reps: Vec<u64> = (0..args.reps).collect();
    let mut rows = Vec::new();
    for e in chosen {
        for preset in e.presets {
            let cfg = config::load(None, Some(preset), &args.set)?;
            let prepared = Prepared::new(cfg).with_context(|| format!("preset {preset}"))?;
            eprintln!("compare: {preset}, {} repetitions on seed {}", args.reps, args.seed);
            let outcomes =
                run_reps(&prepared, args.seed, &reps, &|_, _| {}).with_context(|| format!("preset {preset}"))?;
            rows.push(row(e, preset, &outcomes));
        }
    }
    let text = format!(
        "Final figures of each preset ({} repetitions, seed {}{}): validation and test RMSE of the run's model (with an OARBF its feedback queries from every home), the mean Euclidean test error (explauto's measure), OARBF neurons, the share of queries in their start's branch.\n\n{}",
        args.reps,
        args.seed,
        if args.set.is_empty() { String::new() } else { format!(", --set {}", args.set.join(" --set ")) },
        table(&rows)
    );
    print!("{text}");
    if let Some(out) = &args.out {
        goalbabble_lab::files::write_atomic(out, text.as_bytes())?;
    }
    Ok(())
}
