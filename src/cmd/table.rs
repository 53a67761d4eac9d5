//! `goalbabble table1` and `goalbabble merge`: the paper's Table I (goal-selection rows) over
//! repetitions, optionally split into shards that are merged afterwards.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use rayon::prelude::*;

use goalbabble_lab::config::RawConfig;
use goalbabble_lab::files::table::TableMark;
use goalbabble_lab::files::{manifest, write_result};
use goalbabble_lab::results::{self, Rep};
use goalbabble_lab::table1::{self, Method, METHODS};
use goalbabble_lab::{config, folders, run, Prepared};

use super::{progress, ShowArgs};

/// Flags of `goalbabble table1`.
#[derive(Args)]
pub struct TableArgs {
    /// Repetitions per row.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub reps: u64,
    /// Output folder (default: results/table1).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only repetitions r with r % N == I ("I/N"); then `goalbabble merge` the shards' folders.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Override a config field of every row, e.g. --set schedule.epochs=100 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Only these rows (comma-separated keys: random, re-prog, re-reg, re-prog-reg, competence, agb-random, agb-interest).
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Epochs of every row (a quick look: --epochs 100); the AGB rows' phases are scaled alike.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=10_000_000))]
    pub epochs: Option<u64>,
    /// Replace the results the output folder holds (another table's, or a run's).
    #[arg(long)]
    pub force: bool,
    /// The learner of every row: `paper` (the rows' presets, the paper's scheme) or `goalbabble`
    /// (goalbabble's defaults, those of the preset planar10, under each row's goal selection; the
    /// AGB rows run goalbabble's presets of the same name without `-paper`, goalbabble's LLM and network).
    #[arg(long, default_value = "paper", value_parser = ["paper", "goalbabble"])]
    pub learner: String,
    #[command(flatten)]
    pub show: ShowArgs,
}

/// Flags of `goalbabble merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Folders written by `goalbabble table1` (whole or sharded runs).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the merged table (default: the first folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub show: ShowArgs,
}

fn parse_shard(s: &str) -> Result<(u64, u64)> {
    let parsed = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)));
    match parsed {
        Some((i, n)) if n >= 1 && i < n => Ok((i, n)),
        _ => bail!("--shard should be I/N with 0 <= I < N (e.g. 0/4), but is {s:?}"),
    }
}

fn methods(keys: &[String]) -> Result<Vec<&'static Method>> {
    if keys.is_empty() {
        return Ok(METHODS.iter().collect());
    }
    if let Some((i, k)) = keys.iter().enumerate().find(|(i, k)| keys[..*i].contains(k)) {
        bail!(
            "--methods: the row {k:?} is given twice (at {} and {})",
            keys.iter().position(|x| x == k).unwrap_or(0) + 1,
            i + 1
        );
    }
    keys.iter()
        .map(|k| {
            table1::method(k).with_context(|| {
                format!(
                    "--methods: unknown row {k:?}; the rows are: {}",
                    METHODS.iter().map(|m| m.key).collect::<Vec<_>>().join(", ")
                )
            })
        })
        .collect()
}

/// `goalbabble table1`.
pub fn table1(args: TableArgs) -> Result<()> {
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("results/table1"));
    let rows = methods(&args.methods)?;
    let learner = if args.learner == "goalbabble" {
        table1::Learner::Goalbabble
    } else {
        table1::Learner::Paper
    };
    let mut mark_set = args.set.clone();
    if learner == table1::Learner::Goalbabble {
        mark_set.insert(0, "--learner goalbabble".into());
    }
    let mark = TableMark {
        format: TableMark::FORMAT.into(),
        methods: rows.iter().map(|m| m.key.to_string()).collect(),
        reps: args.reps,
        set: mark_set,
        epochs: args.epochs.map(|e| e as usize),
    };
    let _lock = folders::lock(&out, &mut |note| {
        if !args.show.quiet {
            eprintln!("note: {note}");
        }
    })?;
    folders::clean_temp_files(&out);
    if TableMark::read(&out).as_ref() != Some(&mark) {
        folders::claim(&out, args.force)?;
    }
    write_result(&out, folders::TABLE_MARK, mark.to_json().as_bytes())?;
    let mut prepared: Vec<(&Method, Prepared)> = Vec::new();
    for m in &rows {
        let preset = m.preset_for(learner);
        let mut overrides = table1::learner_overrides(m, learner)?;
        overrides.extend(args.set.iter().cloned());
        if let Some(epochs) = args.epochs {
            overrides.extend(epoch_overrides(preset, &args.set, epochs as usize)?);
        }
        let cfg =
            config::load(None, Some(preset), &overrides).with_context(|| format!("row {} (preset {preset})", m.key))?;
        prepared.push((
            m,
            Prepared::new(cfg).with_context(|| format!("row {}: building the target sets", m.key))?,
        ));
    }
    let reps: Vec<u64> = (0..args.reps)
        .filter(|r| shard.is_none_or(|(i, n)| r % n == i))
        .collect();
    let jobs: Vec<(usize, u64)> = (0..prepared.len())
        .flat_map(|k| reps.iter().map(move |&r| (k, r)))
        .collect();
    let epochs: u64 = prepared.iter().map(|(_, p)| p.config.epochs as u64).max().unwrap_or(0);
    let bar = progress::bar(jobs.len() as u64 * epochs, "table1", args.show.quiet);
    bar.set_message("epochs");
    let start = Instant::now();
    jobs.par_iter().try_for_each(|&(k, rep)| -> Result<()> {
        let (m, p) = &prepared[k];
        let seed = p.config.seed;
        let t = Instant::now();
        let res = run::run(p, seed, rep, &mut |e| {
            if e.epoch > 0 {
                bar.inc(1);
            }
        })?;
        let row = manifest::record_folder(&out, m.key)?;
        let dir = results::rep_folder(&row, rep)?;
        results::write_run(&dir, p, seed, rep, &res, t.elapsed().as_secs_f64())
            .map(|_| ())
            .with_context(|| format!("writing {}", dir.display()))
    })?;
    bar.finish_and_clear();
    if let Some((i, n)) = shard {
        if !args.show.quiet {
            println!(
                "shard {i}/{n}: {} runs in {:.1} s into {}; combine the shards with `goalbabble merge DIR...`",
                jobs.len(),
                start.elapsed().as_secs_f64(),
                out.display()
            );
        }
        return Ok(());
    }
    merge_dirs(std::slice::from_ref(&out), &out, args.show.quiet)?;
    if !args.show.no_plots {
        super::plot::plot(&out, true)?;
    }
    if !args.show.quiet {
        println!(
            "{} runs in {:.1} s wall; table in {}",
            jobs.len(),
            start.elapsed().as_secs_f64(),
            out.join("table1.md").display()
        );
    }
    Ok(())
}

/// `schedule.epochs=N`, and the phases scaled to add up to `N` (at least one epoch each).
fn epoch_overrides(preset: &str, set: &[String], epochs: usize) -> Result<Vec<String>> {
    let raw = config::parse(None, Some(preset), set)?;
    let mut out = vec![format!("schedule.epochs={epochs}")];
    let total: usize = raw.phase.iter().map(|p| p.epochs).sum();
    let k = raw.phase.len();
    if k > epochs {
        bail!("--epochs {epochs}: the preset {preset} has {k} phases, which need at least one epoch each");
    }
    let mut given = 0;
    for (i, p) in raw.phase.iter().enumerate() {
        let e = if i + 1 == k {
            epochs - given
        } else {
            ((epochs * p.epochs) as f64 / total.max(1) as f64).round().max(1.0) as usize
        };
        let e = e.min(epochs - given - (k - i - 1)).max(1);
        given += e;
        out.push(format!("phase.{i}.epochs={e}"));
    }
    Ok(out)
}

/// `goalbabble merge`.
pub fn merge(args: MergeArgs) -> Result<()> {
    let out = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    merge_dirs(&args.dirs, &out, args.show.quiet)?;
    if !args.show.no_plots {
        super::plot::plot(&out, true)?;
    }
    Ok(())
}

/// Every repetition folder (`rep-*`) of a row under `dir`.
fn rep_folders(dir: &Path) -> Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        if path.is_dir()
            && path
                .file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("rep-"))
        {
            found.push(path);
        }
    }
    found.sort();
    Ok(found)
}

fn merge_dirs(dirs: &[PathBuf], out: &Path, quiet: bool) -> Result<()> {
    let mut rows = Vec::new();
    let mut targets = (0, 0);
    for m in METHODS {
        let mut recs: Vec<(Rep, PathBuf)> = Vec::new();
        for d in dirs {
            for path in rep_folders(&d.join(m.key))? {
                recs.push((Rep::read(&path)?, path));
            }
        }
        if recs.is_empty() {
            continue;
        }
        recs.sort_by_key(|(r, _)| r.summary.repetition);
        for w in recs.windows(2) {
            if w[0].0.summary.repetition == w[1].0.summary.repetition {
                bail!(
                    "repetition {} of row {} is there twice: {} and {}",
                    w[0].0.summary.repetition,
                    m.key,
                    w[0].1.display(),
                    w[1].1.display()
                );
            }
        }
        let (first, path0) = &recs[0];
        let same = |r: &Rep| r.summary.config == first.summary.config && r.summary.seed == first.summary.seed;
        if let Some((_, other)) = recs.iter().find(|(r, _)| !same(r)) {
            bail!(
                "row {}: {} and {} were run with different configs; merge only shards of the same table1 command",
                m.key,
                path0.display(),
                other.display()
            );
        }
        targets = (first.summary.validation.targets, first.summary.test.targets);
        let (name, seed, config): (String, u64, RawConfig) = (
            first.summary.name.clone(),
            first.summary.seed,
            first.summary.config.clone(),
        );
        let records: Vec<Rep> = recs.into_iter().map(|(r, _)| r).collect();
        let dir = manifest::record_folder(out, m.key)?;
        results::write_reps(&dir, &name, &config, seed, &records)
            .with_context(|| format!("writing {}", dir.display()))?;
        rows.push(table1::row(m, &records));
    }
    if rows.is_empty() {
        bail!(
            "no repetitions found in {}: expected DIR/<row>/rep-NNN/ folders written by `goalbabble table1`",
            dirs.iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let md = table1::markdown(&rows, targets);
    write_result(out, "table1.md", md.as_bytes())?;
    write_result(out, "table1.csv", table1::csv(&rows).as_bytes())?;
    if !quiet {
        print!("{md}");
    }
    Ok(())
}
