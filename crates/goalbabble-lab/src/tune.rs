//! Tuning: pattern search (compass search with step halving; the paper tuned its parameters by
//! pattern search, its \[35\]) over a box of continuous parameters — poll `x ± step·(hi − lo)` along
//! each coordinate, move to the first improvement, halve the step after a full poll without one;
//! stop at the evaluation budget or when the step falls below `min_step`; points are never
//! evaluated twice — and [`tune`], which searches config fields for the lowest [`Objective`] of the
//! final validation RMSEs over several seeds (the OARBF's queries' when one learns; by default
//! their mean plus their standard deviation, so that a point that works on most seeds and
//! collapses on one does not win), then reports the start and the best point on seeds apart from
//! the tuning seeds.

use std::path::Path;

use goalbabble::body::Body;

use rayon::prelude::*;
use thiserror::Error;

use crate::config::{self, ConfigError};
use crate::files::tune::TuneRow;
use crate::prepared::{PrepareError, Prepared};
use crate::run::{drive, sim_body, Run, RunError};

/// Why a search could not run.
#[derive(Debug, Error)]
pub enum TuneError {
    /// A `--param` that is not `KEY=LO..HI` with finite `LO < HI`.
    #[error("--param should be KEY=LO..HI with LO < HI, e.g. llm.eta=0.2..1.5, but is {0:?}")]
    Param(String),
    /// A key that names no number of the config.
    #[error("--param {key}: {why}")]
    Field {
        /// The key.
        key: String,
        /// What is wrong.
        why: String,
    },
    /// No seeds.
    #[error("--seeds needs at least one seed")]
    NoSeeds,
    /// Reporting seeds that are tuning seeds too, or none.
    #[error("--report-seeds should be at least one seed apart from the tuning seeds, but {0}")]
    ReportSeeds(String),
    /// A config that cannot be read or checked (at the start or at a searched point).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Its targets.
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    /// A run.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// A searched config field and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneParam {
    /// Its dotted key (`llm.eta`).
    pub key: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl TuneParam {
    /// Parses `KEY=LO..HI`.
    pub fn parse(s: &str) -> Result<Self, TuneError> {
        let bad = || TuneError::Param(s.into());
        let (key, range) = s.split_once('=').ok_or_else(bad)?;
        let (lo, hi) = range.split_once("..").ok_or_else(bad)?;
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        if key.trim().is_empty() || !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(bad());
        }
        Ok(Self {
            key: key.trim().to_string(),
            lo,
            hi,
        })
    }
}

/// The value of a dotted field in a config table, as a number.
fn field(table: &toml::Table, key: &str) -> Result<f64, TuneError> {
    let why = |why: String| TuneError::Field { key: key.into(), why };
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = table;
    for (i, part) in parts.iter().enumerate() {
        let next = t
            .get(*part)
            .ok_or_else(|| why(format!("the config has no field {key}")))?;
        if i + 1 < parts.len() {
            t = next.as_table().ok_or_else(|| why(format!("{part} is not a table")))?;
        } else {
            return match next {
                toml::Value::Float(f) => Ok(*f),
                toml::Value::Integer(i) => Ok(*i as f64),
                _ => Err(why(
                    "the field is not a number (tune only searches continuous fields)".into()
                )),
            };
        }
    }
    Err(why(format!("the config has no field {key}")))
}

impl TracePoint {
    /// Its row of `tune.csv`.
    pub fn row(&self) -> TuneRow {
        TuneRow {
            eval: self.eval,
            x: self.x.clone(),
            objective_m: self.value,
            step: self.step,
            improved: self.improved,
        }
    }
}

/// What `tune` minimises over the seeds' final validation RMSEs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// Their mean (the paper's).
    Mean,
    /// Their mean plus `k` sample standard deviations (`mean+std` is `k = 1`).
    MeanStd(f64),
    /// The worst seed's.
    Worst,
}

impl Objective {
    /// Parses `mean`, `mean+std`, `mean+Kstd` (e.g. `mean+2std`) or `worst`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "mean" => Some(Objective::Mean),
            "worst" => Some(Objective::Worst),
            "mean+std" => Some(Objective::MeanStd(1.0)),
            _ => {
                let k: f64 = s.strip_prefix("mean+")?.strip_suffix("std")?.parse().ok()?;
                (k.is_finite() && k >= 0.0).then_some(Objective::MeanStd(k))
            }
        }
    }

    /// The objective of `values` (at least one).
    pub fn of(&self, values: &[f64]) -> f64 {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        match *self {
            Objective::Mean => mean,
            Objective::Worst => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Objective::MeanStd(k) => {
                let var = if values.len() > 1 {
                    values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
                } else {
                    0.0
                };
                mean + k * var.sqrt()
            }
        }
    }

    /// How it is written on the command line.
    pub fn name(&self) -> String {
        match *self {
            Objective::Mean => "mean".into(),
            Objective::Worst => "worst".into(),
            Objective::MeanStd(1.0) => "mean+std".into(),
            Objective::MeanStd(k) => format!("mean+{k}std"),
        }
    }
}

/// The start and the best point on the reporting seeds (none of them a tuning seed).
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut {
    /// The reporting seeds.
    pub seeds: Vec<u64>,
    /// The start's final validation RMSEs (m), one per seed.
    pub start: Vec<f64>,
    /// The best point's.
    pub best: Vec<f64>,
}

/// What a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuned {
    /// The config's name.
    pub name: String,
    /// The best point.
    pub best: Vec<f64>,
    /// Its objective (m).
    pub value: f64,
    /// Every evaluation.
    pub trace: Vec<TracePoint>,
    /// The start and the best on the reporting seeds.
    pub held_out: HeldOut,
}

/// Where a tuned config comes from: a file's text (`None`: the preset alone) and the folder its
/// relative paths are resolved in, its base preset, and `--set` overrides.
#[derive(Debug, Clone, Copy)]
pub struct ConfigSource<'a> {
    /// The file's contents.
    pub text: Option<&'a str>,
    /// The file's folder.
    pub dir: &'a Path,
    /// The base preset.
    pub preset: Option<&'a str>,
    /// Overrides applied after the file.
    pub overrides: &'a [String],
}

/// Searches the fields `params` of the config from `source` for the lowest `objective` of the
/// final validation RMSEs over `seeds` (run in parallel), then runs the start and the best point
/// on `report_seeds` (none of them a tuning seed); `on_eval` hears every objective value.
pub fn tune(
    source: ConfigSource<'_>,
    params: &[TuneParam],
    seeds: &[u64],
    report_seeds: &[u64],
    objective: Objective,
    settings: &PatternSearch,
    on_eval: &mut dyn FnMut(f64),
) -> Result<Tuned, TuneError> {
    if seeds.is_empty() {
        return Err(TuneError::NoSeeds);
    }
    if report_seeds.is_empty() {
        return Err(TuneError::ReportSeeds("none is given".into()));
    }
    if let Some(s) = report_seeds.iter().find(|s| seeds.contains(s)) {
        return Err(TuneError::ReportSeeds(format!("{s} is a tuning seed")));
    }
    let base = config::parse(source.text, source.preset, source.overrides)?;
    let table = toml::Table::try_from(&base).map_err(|e| ConfigError::Parse(e.to_string()))?;
    let x0: Vec<f64> = params.iter().map(|p| field(&table, &p.key)).collect::<Result<_, _>>()?;
    let lo: Vec<f64> = params.iter().map(|p| p.lo).collect();
    let hi: Vec<f64> = params.iter().map(|p| p.hi).collect();
    let finals = |x: &[f64], seeds: &[u64]| -> Result<Vec<f64>, TuneError> {
        let mut ov = source.overrides.to_vec();
        ov.extend(params.iter().zip(x).map(|(p, v)| format!("{}={v}", p.key)));
        let cfg = config::parse(source.text, source.preset, &ov)?.check(source.dir)?;
        let prepared = Prepared::new(cfg)?;
        // Never stopped: `go` always says yes.
        Ok(final_rmses(&prepared, seeds, &|| true)?.unwrap_or_default())
    };
    let mut f = |x: &[f64]| -> Result<f64, TuneError> {
        let v = objective.of(&finals(x, seeds)?);
        on_eval(v);
        Ok(v)
    };
    let (best, value, trace) = pattern_search(&x0, &lo, &hi, settings, &mut f)?;
    let start = trace.first().map_or(x0.clone(), |t| t.x.clone());
    let held_out = HeldOut {
        seeds: report_seeds.to_vec(),
        start: finals(&start, report_seeds)?,
        best: finals(&best, report_seeds)?,
    };
    Ok(Tuned {
        name: base.name,
        best,
        value,
        trace,
        held_out,
    })
}

/// The final validation RMSEs (m) of `prepared` on `seeds` ([`RunResult::validation_rmse`],
/// repetition 0 of each seed), run in parallel: the figure `tune` and the Python package's
/// `objective` rate a config by. A run that ended in NaN counts as `f64::MAX`, the worst possible.
/// `go` is asked every 2 000 samples whether to go on (the Python package's Ctrl-C): once it says
/// no, the runs stop and the answer is `None`.
///
/// [`RunResult::validation_rmse`]: crate::run::RunResult::validation_rmse
pub fn final_rmses(
    prepared: &Prepared,
    seeds: &[u64],
    go: &(dyn Fn() -> bool + Sync),
) -> Result<Option<Vec<f64>>, RunError> {
    let stopped = std::sync::atomic::AtomicBool::new(false);
    let finals = seeds
        .par_iter()
        .map(|&s| {
            let mut ask = Ask {
                go,
                stopped: &stopped,
                count: std::cell::Cell::new(0),
            };
            let mut body = sim_body(prepared, s, 0)?;
            let mut run = Run::new(prepared, s, 0, body.limits())?;
            drive(&mut run, &mut body, &mut ask)?;
            let v = run.finish().validation_rmse();
            Ok(if v.is_finite() { v } else { f64::MAX })
        })
        .collect::<Result<Vec<f64>, RunError>>()?;
    Ok((!stopped.load(std::sync::atomic::Ordering::Relaxed)).then_some(finals))
}

/// The observer of [`final_rmses`]' runs: asks `go` every 2 000 samples; once one run is told to
/// stop, every run stops.
struct Ask<'a> {
    go: &'a (dyn Fn() -> bool + Sync),
    stopped: &'a std::sync::atomic::AtomicBool,
    count: std::cell::Cell<u64>,
}

impl crate::run::Observer for Ask<'_> {
    fn stop(&self) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        if self.stopped.load(Relaxed) {
            return true;
        }
        let c = self.count.get() + 1;
        self.count.set(c);
        if c.is_multiple_of(2000) && !(self.go)() {
            self.stopped.store(true, Relaxed);
        }
        self.stopped.load(Relaxed)
    }
}

/// Settings of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternSearch {
    /// First step, as a fraction of each parameter's range.
    pub initial_step: f64,
    /// Smallest step (fraction of the range) before stopping.
    pub min_step: f64,
    /// Most objective evaluations.
    pub budget: usize,
}

impl Default for PatternSearch {
    fn default() -> Self {
        Self {
            initial_step: 0.25,
            min_step: 0.02,
            budget: 40,
        }
    }
}

/// One evaluation of the objective.
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    /// Evaluation number, from 1.
    pub eval: usize,
    /// The point.
    pub x: Vec<f64>,
    /// Its objective value.
    pub value: f64,
    /// The step (fraction of the ranges) at which it was polled.
    pub step: f64,
    /// Whether it was the best point so far when evaluated.
    pub improved: bool,
}

/// Minimises `f` over the box `[lo, hi]` from `x0` (clamped into the box). Returns the best point,
/// its value and the trace of every evaluation. `f` may return an error, which stops the search.
pub fn pattern_search<E>(
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    settings: &PatternSearch,
    f: &mut dyn FnMut(&[f64]) -> Result<f64, E>,
) -> Result<(Vec<f64>, f64, Vec<TracePoint>), E> {
    let d = x0.len();
    let clamp = |v: f64, k: usize| v.clamp(lo[k], hi[k]);
    let mut x: Vec<f64> = (0..d).map(|k| clamp(x0[k], k)).collect();
    let mut trace: Vec<TracePoint> = Vec::new();
    let mut step = settings.initial_step;
    let mut eval = |p: &[f64], step: f64, best: f64, trace: &mut Vec<TracePoint>| -> Result<Option<f64>, E> {
        if trace.len() >= settings.budget {
            return Ok(None);
        }
        if let Some(t) = trace.iter().find(|t| t.x == p) {
            return Ok(Some(t.value));
        }
        let v = f(p)?;
        trace.push(TracePoint {
            eval: trace.len() + 1,
            x: p.to_vec(),
            value: v,
            step,
            improved: v < best,
        });
        Ok(Some(v))
    };
    let Some(mut fx) = eval(&x, step, f64::INFINITY, &mut trace)? else {
        return Ok((x, f64::INFINITY, trace));
    };
    'search: while step >= settings.min_step {
        let mut improved = false;
        for k in 0..d {
            for sign in [1.0, -1.0] {
                let mut y = x.clone();
                y[k] = clamp(x[k] + sign * step * (hi[k] - lo[k]), k);
                if y[k] == x[k] {
                    continue;
                }
                match eval(&y, step, fx, &mut trace)? {
                    None => break 'search,
                    Some(v) if v < fx => {
                        x = y;
                        fx = v;
                        improved = true;
                        break;
                    }
                    Some(_) => {}
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok((x, fx, trace))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_quadratic_within_bounds() {
        let mut calls = 0;
        let mut f = |x: &[f64]| -> Result<f64, ()> {
            calls += 1;
            Ok((x[0] - 0.3).powi(2) + 10.0 * (x[1] + 0.2).powi(2))
        };
        let s = PatternSearch {
            initial_step: 0.25,
            min_step: 1e-3,
            budget: 200,
        };
        let (x, v, trace) = pattern_search(&[0.9, 0.9], &[0.0, -1.0], &[1.0, 1.0], &s, &mut f).unwrap();
        assert!((x[0] - 0.3).abs() < 0.01 && (x[1] + 0.2).abs() < 0.01, "{x:?}");
        assert!(v < 1e-3);
        assert_eq!(trace.len(), calls);
        assert!(trace.windows(2).all(|w| w[0].eval + 1 == w[1].eval));
        // A constrained minimum lands on the bound.
        let mut g = |x: &[f64]| -> Result<f64, ()> { Ok((x[0] - 5.0).powi(2)) };
        let (x, _, _) = pattern_search(&[0.5], &[0.0], &[1.0], &s, &mut g).unwrap();
        assert_eq!(x, vec![1.0]);
    }

    #[test]
    fn objectives_weigh_the_spread_and_the_worst_seed() {
        let v = [1.0, 2.0, 3.0];
        assert_eq!(Objective::Mean.of(&v), 2.0);
        assert_eq!(Objective::Worst.of(&v), 3.0);
        assert!((Objective::MeanStd(1.0).of(&v) - 3.0).abs() < 1e-12);
        assert!((Objective::MeanStd(2.0).of(&v) - 4.0).abs() < 1e-12);
        assert_eq!(Objective::MeanStd(1.0).of(&[5.0]), 5.0);
        // A point good on two seeds and bad on one loses to a steady one under mean+std.
        let (spiky, steady) = ([1.0, 1.0, 7.0], [3.2, 3.0, 3.1]);
        assert!(Objective::Mean.of(&spiky) < Objective::Mean.of(&steady));
        assert!(Objective::MeanStd(1.0).of(&spiky) > Objective::MeanStd(1.0).of(&steady));
        for s in ["mean", "worst", "mean+std", "mean+2std", "mean+0.5std"] {
            assert_eq!(Objective::parse(s).map(|o| o.name()), Some(s.to_string()));
        }
        for s in ["median", "mean+", "mean+-1std", "mean+xstd"] {
            assert_eq!(Objective::parse(s), None, "{s}");
        }
    }

    #[test]
    fn respects_the_budget_and_stops_on_errors() {
        let mut f = |x: &[f64]| -> Result<f64, String> { Ok(x.iter().map(|v| v * v).sum()) };
        let s = PatternSearch {
            initial_step: 0.25,
            min_step: 1e-9,
            budget: 7,
        };
        let (_, _, trace) = pattern_search(&[0.7, 0.7, 0.7], &[-1.0; 3], &[1.0; 3], &s, &mut f).unwrap();
        assert_eq!(trace.len(), 7);
        let mut n = 0;
        let mut bad = |_: &[f64]| -> Result<f64, String> {
            n += 1;
            if n > 2 {
                Err("boom".into())
            } else {
                Ok(1.0)
            }
        };
        assert_eq!(
            pattern_search(&[0.0], &[-1.0], &[1.0], &s, &mut bad).unwrap_err(),
            "boom"
        );
    }
}
