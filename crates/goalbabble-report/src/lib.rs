//! # goalbabble-report
//!
//! Figures and reports from result files (never during learning): [`load`] reads what `run`,
//! `run --reps` or `table1` wrote into a folder, through the typed file schemas of
//! [`goalbabble_lab::files`]; [`figures`] draws the paper's kinds of figure as PNG and SVG;
//! [`html`] writes an `index.html` showing the summary and every figure. [`plot`] does all three.
//! The figures are described in the repository's `docs/figures.md`.
#![warn(missing_docs)]

pub mod figures;
pub mod html;

use std::path::{Path, PathBuf};

use goalbabble::body::chain::SerialChain;
use goalbabble_lab::config::PerJoint;
use goalbabble_lab::config::RawBody;
use goalbabble_lab::files::epochs::{self, EpochRow};
use goalbabble_lab::files::queries::{self, QueryRow};
use goalbabble_lab::files::summary::SummaryFile;
use goalbabble_lab::files::table;
use goalbabble_lab::files::targets::{self, TargetRow};
use goalbabble_lab::files::{interest, read_text, FileError};
use goalbabble_lab::table1;
use thiserror::Error;

/// Why a folder could not be plotted.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A result file is missing or malformed.
    #[error(transparent)]
    File(#[from] FileError),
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

/// The files of one run (a single run's folder, or the first repetition of a set).
#[derive(Debug, Clone)]
pub struct RunFiles {
    /// The folder.
    pub dir: PathBuf,
    /// Task dimensions.
    pub n: usize,
    /// Training targets and how they were reached.
    pub train: Vec<TargetRow>,
    /// Test targets and how they were reached.
    pub test: Vec<TargetRow>,
    /// Interest of every goal after every epoch (rows: epochs), if the selector has one.
    pub interest: Option<Vec<Vec<f64>>>,
    /// The OARBF's queries, if it learned.
    pub queries: Vec<QueryRow>,
    /// The body from the config.
    pub body: Option<RawBody>,
    /// The home postures of the phases (the config's `q_home` first).
    pub homes: Vec<Vec<f64>>,
    /// A URDF arm's chain and the two root-frame coordinates of its plane, when its task space
    /// is planar and its file is found: the arm figure draws it.
    pub planar_chain: Option<(SerialChain, [usize; 2])>,
}

impl RunFiles {
    /// The task coordinates' names (`x`, `y`, `z`, or the axes a URDF body keeps).
    pub fn axes(&self) -> Vec<String> {
        goalbabble_lab::config::task_names(self.body.as_ref(), self.n)
    }
}

/// A line of the figures: one method (a table row) or one run.
#[derive(Debug, Clone)]
pub struct Series {
    /// Short key (file names): the table row's key, or the run's name.
    pub key: String,
    /// Legend label.
    pub label: String,
    /// Per-epoch means and spreads.
    pub epochs: Vec<EpochRow>,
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
    /// The summary as rows of cells, header first: ours beside the paper's where it has a figure.
    pub table: Vec<Vec<String>>,
    /// A sentence under the table (what the figures are), if any.
    pub note: Option<String>,
}

/// The postures a per-joint value stands for, for `m` joints.
fn per_joint(v: &PerJoint, m: usize) -> Vec<f64> {
    match v {
        PerJoint::One(x) => vec![*x; m],
        PerJoint::Each(v) => v.clone(),
    }
}

fn read_run(dir: &Path) -> Result<RunFiles, ReportError> {
    let summary = SummaryFile::read(dir)?;
    let config = summary.config();
    let train = targets::read(&dir.join("train_targets.csv"))?;
    let test = targets::read(&dir.join("test_targets.csv"))?;
    let n = train.first().map_or(0, |t| t.target.len());
    let m = train.first().map_or(0, |t| t.q.len());
    let mut homes = vec![per_joint(&config.home.q, m)];
    if !config.phase.is_empty() {
        homes = config.phase.iter().map(|p| per_joint(&p.q_home, m)).collect();
    }
    let base_dir = match &summary {
        SummaryFile::Run(s) => s.base_dir.clone(),
        SummaryFile::Repetitions(_) => None,
    };
    let planar_chain = base_dir
        .and_then(|b| config.body.urdf_chain(&b))
        .and_then(|(c, kept)| match kept[..] {
            [a, b] if n == 2 => Some((c, [a, b])),
            _ => None,
        });
    let ipath = dir.join("interest.csv");
    let interest = if ipath.exists() {
        Some(interest::parse(&read_text(&ipath)?, &ipath.display().to_string())?)
    } else {
        None
    };
    let queries = if dir.join("oarbf_queries.csv").exists() {
        queries::read(dir)?
    } else {
        Vec::new()
    };
    Ok(RunFiles {
        dir: dir.to_path_buf(),
        n,
        train,
        test,
        interest,
        queries,
        body: Some(config.body.clone()),
        homes,
        planar_chain,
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
    let epochs = epochs::read(dir)?;
    let reps = epochs.iter().map(|e| e.reps).max().unwrap_or(1);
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

fn mm(v: f64) -> String {
    if v.is_finite() {
        format!("{:.1}", v * 1e3)
    } else {
        "–".into()
    }
}

/// Reads a result folder: a `table1` folder (its `table1.csv` and row folders), or the folder of
/// `run` (single or `--reps`).
pub fn load(dir: &Path) -> Result<Report, ReportError> {
    let tpath = dir.join("table1.csv");
    if tpath.exists() {
        let text = read_text(&tpath)?;
        let rows = table::parse(&text, &tpath.display().to_string())?;
        let mut all = Vec::new();
        for r in &rows {
            all.push(series(&dir.join(&r.method), &r.method, &r.label)?);
        }
        let mut cells: Vec<Vec<String>> = vec![table1::DISPLAY_HEADER.iter().map(|h| h.to_string()).collect()];
        cells.extend(rows.iter().map(table1::display_row));
        let targets = all
            .iter()
            .find_map(|s| s.run.as_ref())
            .map(|r| (r.train.len(), r.test.len()));
        return Ok(Report {
            dir: dir.to_path_buf(),
            title: "Table I".into(),
            series: all,
            table: cells,
            note: targets.map(|t| table1::display_note(t, &rows)),
        });
    }
    if !dir.join("summary.json").exists() || !dir.join("epochs.csv").exists() {
        return Err(ReportError::NoResults(dir.display().to_string()));
    }
    let summary = SummaryFile::read(dir)?;
    let name = summary.name().to_string();
    let paper = summary.config().paper.clone();
    let show = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v}"));
    let (paper_val, paper_test) = match &paper {
        Some(p) => (show(p.validation_rmse_mm), show(p.test_rmse_mm)),
        None => (String::new(), String::new()),
    };
    let mut cells = vec![vec!["figure".to_string(), "this run".to_string()]];
    if paper.is_some() {
        cells[0].push("paper".into());
    }
    let mut add = |label: &str, value: String, theirs: &str| {
        let mut row = vec![label.to_string(), value];
        if paper.is_some() {
            row.push(theirs.to_string());
        }
        cells.push(row);
    };
    add("config", name.clone(), "");
    let note;
    match &summary {
        SummaryFile::Run(s) => {
            note = None;
            add("seed", s.seed.to_string(), "");
            add("executed samples", s.samples.to_string(), "");
            if let Some(r) = &s.robot {
                if let Some(t) = &r.test {
                    add("on the robot: test RMSE, noise removed [mm]", mm(t.rmse_m), &paper_test);
                    add("on the robot: test RMSE as observed [mm]", mm(t.observed_rmse_m), "");
                    if let Some(truth) = t.true_rmse_m {
                        add("the simulated robot's true test RMSE [mm]", mm(truth), "");
                    }
                }
                if let Some(v) = &r.validation {
                    add(
                        "on the robot: validation RMSE, noise removed [mm]",
                        mm(v.rmse_m),
                        &paper_val,
                    );
                }
                add("on the robot: observation noise σ [mm]", mm(r.noise_sigma_m), "");
                add(
                    "on the robot: hand at home from the model's [mm]",
                    mm(r.home_offset_m),
                    "",
                );
                add(
                    "evaluation movements (share of all)",
                    format!("{} ({:.1} %)", r.eval_movements, 100.0 * r.eval_share),
                    "",
                );
            }
            let what = match (s.robot.is_some(), s.oarbf.is_some()) {
                (true, true) => "on the model: LLM ",
                (true, false) => "on the model: ",
                (false, true) => "LLM ",
                (false, false) => "",
            };
            let (paper_val, paper_test) = if s.robot.is_some() {
                (String::new(), String::new())
            } else {
                (paper_val.clone(), paper_test.clone())
            };
            add(
                &format!("{what}validation RMSE [mm]"),
                mm(s.validation.rmse_m),
                &paper_val,
            );
            add(&format!("{what}test RMSE [mm]"), mm(s.test.rmse_m), &paper_test);
            if let (Some(v), Some(t)) = (s.validation.observed_rmse_m, s.test.observed_rmse_m) {
                add(
                    &format!("{what}validation / test RMSE as observed [mm]"),
                    format!("{} / {}", mm(v), mm(t)),
                    "",
                );
            }
            add("LLM prototypes", s.prototypes.to_string(), "");
            if let Some(o) = &s.oarbf {
                add("OARBF neurons", o.neurons.to_string(), "");
                add(
                    "OARBF training / test RMSE [mm]",
                    format!("{} / {}", mm(o.train.rmse_m), mm(o.test.rmse_m)),
                    "",
                );
                add("consistent [%]", format!("{:.1}", 100.0 * o.consistency), "");
            }
        }
        SummaryFile::Repetitions(s) => {
            note = Some(format!("Mean ± std over {} repetitions.", s.reps));
            add("seed", s.seed.to_string(), "");
            add("repetitions", s.reps.to_string(), "");
            add("executed samples", format!("{}", s.samples), "");
            let what = if s.oarbf.is_some() { "OARBF " } else { "" };
            add(
                &format!("{what}validation RMSE [mm]"),
                format!("{} ± {}", mm(s.validation.mean_m), mm(s.validation.std_m)),
                &paper_val,
            );
            add(
                &format!("{what}test RMSE [mm]"),
                format!("{} ± {}", mm(s.test.mean_m), mm(s.test.std_m)),
                &paper_test,
            );
            if let (Some(v), Some(t)) = (s.validation.observed_mean_m, s.test.observed_mean_m) {
                add(
                    "validation / test RMSE as observed [mm]",
                    format!("{} / {}", mm(v), mm(t)),
                    "",
                );
            }
            add("LLM prototypes", format!("{}", s.prototypes), "");
            if let Some(o) = &s.oarbf {
                add("OARBF neurons", format!("{:.0}", o.neurons), "");
                add("consistent [%]", format!("{:.1}", 100.0 * o.consistency.mean), "");
            }
        }
    }
    let note = match (&paper, note) {
        (Some(p), n) if !p.note.is_empty() => {
            Some(format!("{}Paper: {}", n.map_or(String::new(), |n| n + " "), p.note))
        }
        (_, n) => n,
    };
    let one = series(dir, &name, &name)?;
    Ok(Report {
        dir: dir.to_path_buf(),
        title: name,
        series: vec![one],
        table: cells,
        note,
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
