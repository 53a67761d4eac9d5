//! Figures and reports from result files (never during learning): [`load`] reads what `run`,
//! `run --reps` or `table1` wrote into a folder, [`figures`] draws the paper's kinds of figure as
//! PNG and SVG, [`html`] writes an `index.html` showing the summary and every figure. [`plot`]
//! does all three.

pub mod figures;
pub mod html;

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::config::RawBody;

/// Why a folder could not be plotted.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A result file is missing or malformed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The folder holds no result files.
    #[error("{0} holds no results of goalbabble run or table1 (expected summary.json and epochs.csv, or table1.csv)")]
    NoResults(String),
    /// Drawing failed.
    #[error("drawing {file}: {message}")]
    Draw {
        /// The figure.
        file: String,
        /// What failed.
        message: String,
    },
}

fn file_err(path: &Path, message: impl std::fmt::Display) -> ReportError {
    ReportError::File {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// One epoch of a series: means and spreads over its repetitions.
#[derive(Debug, Clone, PartialEq)]
pub struct EpochPoint {
    /// Epoch.
    pub epoch: usize,
    /// Executed samples (mean).
    pub samples: f64,
    /// Validation RMSE (m, mean).
    pub val_rmse: f64,
    /// Its standard deviation across repetitions (m).
    pub val_std: f64,
    /// LLM prototypes (mean).
    pub prototypes: f64,
    /// OARBF neurons (mean; 0 without an OARBF).
    pub neurons: f64,
}

/// One target of a run: where it is, where the model's posture put the hand, the posture.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetPoint {
    /// The target.
    pub target: Vec<f64>,
    /// The position reached.
    pub reached: Vec<f64>,
    /// The posture.
    pub q: Vec<f64>,
    /// Noise-free error (m).
    pub error: f64,
}

/// One OARBF feedback query of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Query {
    /// `train` or `test`.
    pub set: String,
    /// Target index within its set.
    pub target: usize,
    /// The start posture's phase.
    pub start: usize,
    /// Error (m).
    pub error: f64,
    /// Whether it stayed in its start's branch.
    pub consistent: bool,
    /// The posture reached.
    pub q: Vec<f64>,
}

/// The files of one run (a single run's folder, or the first repetition of a set).
#[derive(Debug, Clone)]
pub struct RunFiles {
    /// The folder.
    pub dir: PathBuf,
    /// Task dimensions.
    pub n: usize,
    /// Training targets and how they were reached.
    pub train: Vec<TargetPoint>,
    /// Test targets and how they were reached.
    pub test: Vec<TargetPoint>,
    /// Interest of every goal after every epoch (rows: epochs), if the selector has one.
    pub interest: Option<Vec<Vec<f64>>>,
    /// The OARBF's queries, if it learned.
    pub queries: Vec<Query>,
    /// The body from the config.
    pub body: Option<RawBody>,
    /// The home postures of the phases (the config's `q_home` first).
    pub homes: Vec<Vec<f64>>,
}

/// A line of the figures: one method (a table row) or one run.
#[derive(Debug, Clone)]
pub struct Series {
    /// Short key (file names): the table row's key, or the run's name.
    pub key: String,
    /// Legend label.
    pub label: String,
    /// Per-epoch means and spreads.
    pub epochs: Vec<EpochPoint>,
    /// Repetitions behind the means.
    pub reps: usize,
    /// One run's files, for the figures of single runs.
    pub run: Option<RunFiles>,
}

/// What a result folder holds.
#[derive(Debug, Clone)]
pub struct Report {
    /// The folder.
    pub dir: PathBuf,
    /// Title (the config's name, or "Table I").
    pub title: String,
    /// The series to draw.
    pub series: Vec<Series>,
    /// The summary as rows of (label, value) cells, header first.
    pub table: Vec<Vec<String>>,
}

fn read(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|e| file_err(path, format!("cannot read: {e}")))
}

fn csv_rows(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), ReportError> {
    let text = read(path)?;
    let mut r = csv::ReaderBuilder::new().flexible(false).from_reader(text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| file_err(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| file_err(path, e))?;
        rows.push(rec.iter().map(str::to_string).collect());
    }
    Ok((header, rows))
}

fn col(path: &Path, header: &[String], name: &str) -> Result<usize, ReportError> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| file_err(path, format!("no column {name:?}")))
}

fn num(path: &Path, line: usize, s: &str) -> Result<f64, ReportError> {
    if s.is_empty() {
        return Ok(f64::NAN);
    }
    s.parse::<f64>()
        .map_err(|_| file_err(path, format!("line {}: {s:?} is not a number", line + 2)))
}

fn read_epochs(dir: &Path) -> Result<(Vec<EpochPoint>, usize), ReportError> {
    let path = dir.join("epochs.csv");
    let (h, rows) = csv_rows(&path)?;
    let c: Vec<usize> = [
        "epoch",
        "samples",
        "val_rmse_m",
        "val_rmse_std_m",
        "prototypes",
        "neurons",
        "reps",
    ]
    .iter()
    .map(|n| col(&path, &h, n))
    .collect::<Result<_, _>>()?;
    let mut out = Vec::with_capacity(rows.len());
    let mut reps = 1;
    for (i, r) in rows.iter().enumerate() {
        let v = |k: usize| num(&path, i, &r[c[k]]);
        out.push(EpochPoint {
            epoch: v(0)? as usize,
            samples: v(1)?,
            val_rmse: v(2)?,
            val_std: v(3)?,
            prototypes: v(4)?,
            neurons: v(5)?,
        });
        reps = reps.max(v(6)? as usize);
    }
    Ok((out, reps))
}

fn read_targets(path: &Path, n: usize) -> Result<Vec<TargetPoint>, ReportError> {
    let (h, rows) = csv_rows(path)?;
    let names = ["x", "y", "z"];
    let tc: Vec<usize> = names[..n]
        .iter()
        .map(|a| col(path, &h, &format!("target_{a}")))
        .collect::<Result<_, _>>()?;
    let rc: Vec<usize> = names[..n]
        .iter()
        .map(|a| col(path, &h, &format!("reached_{a}")))
        .collect::<Result<_, _>>()?;
    let qc: Vec<usize> = (0..h.len()).filter(|&k| is_q(&h[k])).collect();
    let ec = col(path, &h, "error_m")?;
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let get = |cs: &[usize]| cs.iter().map(|&k| num(path, i, &r[k])).collect::<Result<Vec<f64>, _>>();
            Ok(TargetPoint {
                target: get(&tc)?,
                reached: get(&rc)?,
                q: get(&qc)?,
                error: num(path, i, &r[ec])?,
            })
        })
        .collect()
}

fn is_q(h: &str) -> bool {
    h.strip_prefix('q')
        .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()))
}

fn read_run(dir: &Path) -> Result<RunFiles, ReportError> {
    let spath = dir.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(&read(&spath)?).map_err(|e| file_err(&spath, e))?;
    let config = &summary["config"];
    let body: Option<RawBody> = serde_json::from_value(config["body"].clone()).ok();
    let mut homes = Vec::new();
    if let Some(q) = config["home"]["q"].as_array() {
        homes.push(q.iter().filter_map(serde_json::Value::as_f64).collect::<Vec<f64>>());
    }
    if let Some(phases) = config["phase"].as_array() {
        let ph: Vec<Vec<f64>> = phases
            .iter()
            .filter_map(|p| p["q_home"].as_array())
            .map(|q| q.iter().filter_map(serde_json::Value::as_f64).collect())
            .collect();
        if !ph.is_empty() {
            homes = ph;
        }
    }
    let tpath = dir.join("train_targets.csv");
    let head = read(&tpath)?;
    let n = head
        .lines()
        .next()
        .map_or(0, |h| h.split(',').filter(|c| c.starts_with("target_")).count());
    if !(1..=3).contains(&n) {
        return Err(file_err(&tpath, format!("{n} target columns; expected 1 to 3")));
    }
    let train = read_targets(&tpath, n)?;
    let test = read_targets(&dir.join("test_targets.csv"), n)?;
    let ipath = dir.join("interest.csv");
    let interest = if ipath.exists() {
        let (_, rows) = csv_rows(&ipath)?;
        Some(
            rows.iter()
                .enumerate()
                .map(|(i, r)| {
                    r[1..]
                        .iter()
                        .map(|s| num(&ipath, i, s))
                        .collect::<Result<Vec<f64>, _>>()
                })
                .collect::<Result<Vec<_>, _>>()?,
        )
    } else {
        None
    };
    let qpath = dir.join("oarbf_queries.csv");
    let mut queries = Vec::new();
    if qpath.exists() {
        let (h, rows) = csv_rows(&qpath)?;
        let c: Vec<usize> = ["set", "target", "start", "error_m", "consistent"]
            .iter()
            .map(|n| col(&qpath, &h, n))
            .collect::<Result<_, _>>()?;
        let qc: Vec<usize> = (0..h.len()).filter(|&k| is_q(&h[k])).collect();
        for (i, r) in rows.iter().enumerate() {
            queries.push(Query {
                set: r[c[0]].clone(),
                target: num(&qpath, i, &r[c[1]])? as usize,
                start: num(&qpath, i, &r[c[2]])? as usize,
                error: num(&qpath, i, &r[c[3]])?,
                consistent: r[c[4]] == "true",
                q: qc.iter().map(|&k| num(&qpath, i, &r[k])).collect::<Result<_, _>>()?,
            });
        }
    }
    Ok(RunFiles {
        dir: dir.to_path_buf(),
        n,
        train,
        test,
        interest,
        queries,
        body,
        homes,
    })
}

/// The folder of a series' example run: the folder itself, or its first repetition.
fn example_run(dir: &Path) -> Option<PathBuf> {
    if dir.join("train_targets.csv").exists() {
        return Some(dir.to_path_buf());
    }
    let mut reps: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("rep-"))
                && p.join("train_targets.csv").exists()
        })
        .collect();
    reps.sort();
    reps.into_iter().next()
}

fn series(dir: &Path, key: &str, label: &str) -> Result<Series, ReportError> {
    let (epochs, reps) = read_epochs(dir)?;
    let run = match example_run(dir) {
        Some(d) => Some(read_run(&d)?),
        None => None,
    };
    Ok(Series {
        key: key.to_string(),
        label: label.to_string(),
        epochs,
        reps,
        run,
    })
}

fn mm(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map_or("–".into(), |v| format!("{:.1}", v * 1e3))
}

/// Reads a result folder: a `table1` folder (its `table1.csv` and row folders), or the folder of
/// `run` (single or `--reps`).
pub fn load(dir: &Path) -> Result<Report, ReportError> {
    let table = dir.join("table1.csv");
    if table.exists() {
        let (h, rows) = csv_rows(&table)?;
        let (k, l) = (col(&table, &h, "method")?, col(&table, &h, "label")?);
        let mut all = Vec::new();
        for r in &rows {
            all.push(series(&dir.join(&r[k]), &r[k], &r[l])?);
        }
        let mut cells = vec![h.clone()];
        cells.extend(rows);
        return Ok(Report {
            dir: dir.to_path_buf(),
            title: "Table I".into(),
            series: all,
            table: cells,
        });
    }
    let spath = dir.join("summary.json");
    if !spath.exists() || !dir.join("epochs.csv").exists() {
        return Err(ReportError::NoResults(dir.display().to_string()));
    }
    let s: serde_json::Value = serde_json::from_str(&read(&spath)?).map_err(|e| file_err(&spath, e))?;
    let name = s["name"].as_str().unwrap_or("run").to_string();
    let f = |k: &str| s[k].as_f64();
    let mut cells = vec![vec!["figure".to_string(), "value".to_string()]];
    let mut add = |label: &str, value: String| cells.push(vec![label.to_string(), value]);
    add("config", name.clone());
    add("seed", s["seed"].to_string());
    if let Some(r) = s["reps"].as_u64() {
        add("repetitions", r.to_string());
    }
    add("executed samples", s["samples"].to_string());
    let std = |k: &str| f(k).map(|v| format!(" ± {:.1}", v * 1e3)).unwrap_or_default();
    add(
        "validation RMSE [mm]",
        format!("{}{}", mm(f("validation_rmse_m")), std("validation_rmse_std_m")),
    );
    add(
        "test RMSE [mm]",
        format!("{}{}", mm(f("test_rmse_m")), std("test_rmse_std_m")),
    );
    if f("validation_observed_rmse_m").is_some() {
        add(
            "validation / test RMSE as observed [mm]",
            format!(
                "{} / {}",
                mm(f("validation_observed_rmse_m")),
                mm(f("test_observed_rmse_m"))
            ),
        );
    }
    add("LLM prototypes", s["prototypes"].to_string());
    if s["neurons"].is_number() {
        add("OARBF neurons", s["neurons"].to_string());
        add(
            "OARBF training / test RMSE [mm]",
            format!("{} / {}", mm(f("oarbf_train_rmse_m")), mm(f("oarbf_test_rmse_m"))),
        );
        add(
            "consistency",
            f("consistency").map_or("–".into(), |c| format!("{:.1} %", 100.0 * c)),
        );
    }
    if let Some(p) = s["config"]["paper"].as_object() {
        let g = |k: &str| p.get(k).and_then(serde_json::Value::as_f64).filter(|v| v.is_finite());
        let show = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v}"));
        add(
            "paper: validation / test RMSE [mm]",
            format!("{} / {}", show(g("validation_rmse_mm")), show(g("test_rmse_mm"))),
        );
        if let Some(note) = p.get("note").and_then(|n| n.as_str()) {
            add("paper", note.to_string());
        }
    }
    let one = series(dir, &name, &name)?;
    Ok(Report {
        dir: dir.to_path_buf(),
        title: name,
        series: vec![one],
        table: cells,
    })
}

/// What [`plot`] wrote.
#[derive(Debug, Clone, Default)]
pub struct Written {
    /// Every figure, as (title, PNG file name, SVG file name), in the order of the page.
    pub figures: Vec<(String, String, String)>,
    /// The page.
    pub index: PathBuf,
}

/// Draws every figure of the folder's results into it (PNG and SVG) and writes `index.html`.
pub fn plot(dir: &Path) -> Result<Written, ReportError> {
    let report = load(dir)?;
    let figures = figures::draw_all(&report, dir)?;
    let index = html::write(&report, &figures, dir)?;
    Ok(Written { figures, index })
}
