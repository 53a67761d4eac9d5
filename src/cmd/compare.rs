//! `goalbabble compare`: the experiments of docs/results.md ("Many solutions, small networks") —
//! each run for `--reps` repetitions on `--seed`, the paper's scheme beside goalbabble's, printed
//! as one Markdown table beside the paper's and explauto's figures.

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
    /// Repetitions per preset, seed, overrides of every preset, output file.
    #[command(flatten)]
    pub runs: super::RepsArgs,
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
    let reps = args.runs.indices();
    let mut rows = Vec::new();
    for e in chosen {
        for preset in e.presets {
            let cfg = config::load(None, Some(preset), &args.runs.set)?;
            let prepared = Prepared::new(cfg).with_context(|| format!("preset {preset}"))?;
            eprintln!(
                "compare: {preset}, {} repetitions on seed {}",
                args.runs.reps, args.runs.seed
            );
            let outcomes =
                run_reps(&prepared, args.runs.seed, &reps, &|_, _| {}).with_context(|| format!("preset {preset}"))?;
            rows.push(row(e, preset, &outcomes));
        }
    }
    let text = format!(
        "Final figures of each preset ({}): validation and test RMSE of the run's model (with an OARBF its feedback queries from every home), the mean Euclidean test error (explauto's measure), OARBF neurons, the share of queries in their start's branch.\n\n{}",
        args.runs.caption(),
        table(&rows)
    );
    args.runs.emit(&text)?;
    Ok(())
}
