//! `goalbabble._native`: the Python extension under `import goalbabble` (docs/python.md). A thin
//! layer: configs are checked by `goalbabble_lab::config` exactly as the CLI checks them, the
//! babbler is `goalbabble::GoalBabbler`, runs are `goalbabble_lab::run`, files are the lab's
//! typed schemas. The Python package (`python/goalbabble/__init__.py`) converts arrays and
//! documents the API; errors are raised as its exception classes with the CLI's messages.

use std::cell::Cell;
use std::path::PathBuf;
use std::time::Instant;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use goalbabble::body::Body as _;
use goalbabble::{GoalBabbler, GoalBabblerState, Observation, Outcome, StepKind};
use goalbabble_lab::files::model::ModelFile;
use goalbabble_lab::files::summary::SummaryFile;
use goalbabble_lab::run::{drive, sim_body, Ended, Observer, Run};
use goalbabble_lab::{config, results, Prepared, RunError, RunResult};

/// The Python exception class `goalbabble.<name>` raised with `message`.
fn error(py: Python<'_>, name: &str, message: impl Into<String>) -> PyErr {
    // Bounded as the command line bounds its messages: an input echoed whole cannot flood them.
    let message = goalbabble::echo::message(&message.into(), 2 * goalbabble::echo::MESSAGE_MAX);
    let class = py
        .import("goalbabble._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|c| c.call1((message.clone(),)));
    match class {
        Ok(value) => PyErr::from_value(value),
        Err(e) => e,
    }
}

fn config_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    error(py, "ConfigError", e.to_string())
}

fn input_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    error(py, "InputError", e.to_string())
}

fn file_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    error(py, "FileError", e.to_string())
}

fn run_error(py: Python<'_>, e: RunError) -> PyErr {
    run_error_text(py, e.to_string())
}

fn run_error_text(py: Python<'_>, e: impl Into<String>) -> PyErr {
    error(py, "RobotError", e)
}

/// A checked config from a preset, a TOML file and `--set` style overrides.
fn load_config(
    py: Python<'_>,
    preset: Option<&str>,
    config: Option<PathBuf>,
    overrides: &[String],
) -> PyResult<Prepared> {
    let cfg = config::load(config.as_deref(), preset, overrides).map_err(|e| config_error(py, e))?;
    Prepared::new(cfg).map_err(|e| config_error(py, e))
}

/// `f(row)` for every row of `x`, each answer `cols` values long, as an `(rows, cols)` array; an
/// error names its row.
fn map_rows<'py>(
    py: Python<'py>,
    x: &PyReadonlyArray2<'py, f64>,
    cols: usize,
    mut f: impl FnMut(&[f64], &mut [f64]) -> Result<(), String>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (rows, n) = (x.shape()[0], x.shape()[1]);
    let x = x.as_slice().map_err(|e| input_error(py, e))?;
    let mut out = vec![0.0; rows * cols];
    for r in 0..rows {
        f(&x[r * n..(r + 1) * n], &mut out[r * cols..(r + 1) * cols])
            .map_err(|e| input_error(py, format!("row {r}: {e}")))?;
    }
    PyArray1::from_vec(py, out).reshape([rows, cols])
}

fn observation<'py>(py: Python<'py>, o: &Observation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match o.step {
        StepKind::Goal { goal } => {
            d.set_item("step", "goal")?;
            d.set_item("goal", goal)?;
        }
        StepKind::Home => {
            d.set_item("step", "home")?;
            d.set_item("goal", py.None())?;
        }
    }
    d.set_item("learned", o.learned)?;
    d.set_item("weight", o.weight)?;
    d.set_item("grew", o.grew)?;
    match o.trial {
        Some(t) => {
            d.set_item("trial_goal", t.goal)?;
            d.set_item("trial_error", t.error)?;
        }
        None => {
            d.set_item("trial_goal", py.None())?;
            d.set_item("trial_error", py.None())?;
        }
    }
    d.set_item("epoch_ended", o.epoch_ended)?;
    Ok(d)
}

/// A Python callable `q -> x` (or `None`: refused) as a [`goalbabble::body::Body`]; an exception
/// it raises is kept and raised again once the evaluation has stopped.
struct PyRobot<'py> {
    f: Bound<'py, PyAny>,
    limits: goalbabble::body::JointLimits,
    n: usize,
    error: Option<PyErr>,
}

impl goalbabble::body::Body for PyRobot<'_> {
    fn m(&self) -> usize {
        self.limits.m()
    }
    fn n(&self) -> usize {
        self.n
    }
    fn limits(&self) -> &goalbabble::body::JointLimits {
        &self.limits
    }
    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), goalbabble::BodyError> {
        let mut qc = q.to_vec();
        self.limits.clip(&mut qc);
        let py = self.f.py();
        let out = self.f.call1((PyArray1::from_vec(py, qc),)).and_then(|o| {
            if o.is_none() {
                Ok(None)
            } else {
                o.extract::<Vec<f64>>().map(Some)
            }
        });
        match out {
            Err(e) => {
                let message = e.to_string();
                self.error = Some(e);
                Err(goalbabble::BodyError::Lost(message))
            }
            Ok(None) => Err(goalbabble::BodyError::Refused("the robot returned None".into())),
            Ok(Some(v)) if v.len() != self.n => Err(goalbabble::BodyError::Failed(format!(
                "the robot returned {} values, but the task has {}",
                v.len(),
                self.n
            ))),
            Ok(Some(v)) => {
                x.copy_from_slice(&v);
                Ok(())
            }
        }
    }
    fn kinematics(&self) -> Option<&dyn goalbabble::body::Kinematics> {
        None
    }
    fn observation_noise(&self) -> f64 {
        0.0
    }
}

impl Babbler {
    /// The config the babbler was built from, or an error naming `what` needs one.
    fn prepared(&self, py: Python<'_>, what: &str) -> PyResult<&Prepared> {
        self.prepared.as_ref().ok_or_else(|| {
            input_error(
                py,
                format!("{what} needs a config (its body and target sets), but this babbler was built from arrays"),
            )
        })
    }

    fn target_set(&self, py: Python<'_>, which: &str) -> PyResult<&goalbabble::goal::Targets> {
        let prepared = self.prepared(py, "targets")?;
        match which {
            "train" => Ok(&prepared.train),
            "test" => Ok(&prepared.test),
            "goals" => Ok(&prepared.goals),
            _ => Err(input_error(
                py,
                format!("which should be train, test or goals, but is {which:?}"),
            )),
        }
    }
}

/// The native babbler: a `GoalBabbler`, with the checked config and target sets it was built
/// from (none when it was built from arrays, as the Rust builder builds one).
#[pyclass(module = "goalbabble._native")]
struct Babbler {
    prepared: Option<Prepared>,
    babbler: GoalBabbler,
    seed: u64,
    repetition: u64,
    /// The folder relative file names of the config are resolved from (kept for pickling).
    dir: PathBuf,
}

#[pymethods]
impl Babbler {
    #[new]
    #[pyo3(signature = (preset, config, overrides, seed, repetition))]
    fn new(
        py: Python<'_>,
        preset: Option<String>,
        config: Option<PathBuf>,
        overrides: Vec<String>,
        seed: Option<u64>,
        repetition: u64,
    ) -> PyResult<Self> {
        let dir = config
            .as_deref()
            .and_then(|p| p.parent())
            .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()))
            .unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")));
        let prepared = load_config(py, preset.as_deref(), config, &overrides)?;
        let seed = seed.unwrap_or(prepared.config.seed);
        let limits = prepared.config.body.model.limits().clone();
        let babbler = prepared
            .babbler(seed, repetition, &limits)
            .map_err(|e| config_error(py, e))?;
        Ok(Self {
            prepared: Some(prepared),
            babbler,
            seed,
            repetition,
            dir,
        })
    }

    /// A babbler without a config, as `GoalBabbler::builder` builds one: the joint limits, the
    /// home posture and its observed hand position, the goals (one row each); `size` (m) for
    /// goalbabble's recommended parameters (`None`: the paper's), the seed, the samples per epoch.
    #[staticmethod]
    #[pyo3(signature = (lo, hi, q_home, x_home, goals, seed, size, samples_per_epoch))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        lo: Vec<f64>,
        hi: Vec<f64>,
        q_home: Vec<f64>,
        x_home: Vec<f64>,
        goals: PyReadonlyArray2<'_, f64>,
        seed: u64,
        size: Option<f64>,
        samples_per_epoch: Option<usize>,
    ) -> PyResult<Self> {
        let limits = goalbabble::body::JointLimits::new(lo, hi).map_err(|e| input_error(py, e))?;
        let n = x_home.len();
        let g = goals.as_array();
        if g.ncols() != n {
            return Err(input_error(
                py,
                format!(
                    "goals should have {n} columns (the hand position's), but have {}",
                    g.ncols()
                ),
            ));
        }
        let rows: Vec<Vec<f64>> = g.rows().into_iter().map(|r| r.to_vec()).collect();
        let goals = goalbabble::goal::Targets::new(n, &rows).map_err(|e| input_error(py, e))?;
        let mut b = GoalBabbler::builder(limits, goalbabble::Home { q: q_home, x: x_home }, goals).seed(seed);
        if let Some(size) = size {
            b = b.recommended(size);
        }
        if let Some(m) = samples_per_epoch {
            b = b.samples_per_epoch(m);
        }
        let babbler = b.build().map_err(|e| input_error(py, e))?;
        Ok(Self {
            prepared: None,
            babbler,
            seed,
            repetition: 0,
            dir: PathBuf::from("."),
        })
    }

    /// A babbler restored from `state()`'s text ([`Pickled`]); a state that its config would
    /// not have made (another arm's, other parameters) is refused.
    #[staticmethod]
    fn restore(py: Python<'_>, text: &str) -> PyResult<Self> {
        let p: Pickled = serde_json::from_str(text).map_err(|e| {
            input_error(
                py,
                format!("not a pickled GoalBabbler: {}", goalbabble::echo::echo(&e.to_string())),
            )
        })?;
        let dir = PathBuf::from(&p.dir);
        // A babbler built from arrays has no config.
        let prepared = match &p.config {
            None => None,
            Some(toml) => {
                let cfg = config::check_source(Some((toml, "the pickled config")), &dir, None, &[])
                    .map_err(|e| config_error(py, e))?;
                Some(Prepared::new(cfg).map_err(|e| config_error(py, e))?)
            }
        };
        if let Some(prepared) = &prepared {
            let limits = prepared.config.body.model.limits().clone();
            let fresh = prepared
                .babbler(p.seed, p.repetition, &limits)
                .map_err(|e| config_error(py, e))?;
            if p.state.params() != fresh.params() {
                return Err(input_error(
                    py,
                    format!(
                        "a pickled GoalBabbler whose state does not belong to its config {:?}: the state has n = {}, m = {}, the config makes n = {}, m = {} (or other goals, phases, rates)",
                        prepared.config.name,
                        p.state.params().n(),
                        p.state.params().m(),
                        fresh.n(),
                        fresh.m()
                    ),
                ));
            }
        }
        let babbler = GoalBabbler::from_state(p.state).map_err(|e| input_error(py, e))?;
        Ok(Self {
            prepared,
            babbler,
            seed: p.seed,
            repetition: p.repetition,
            dir,
        })
    }

    /// The whole state as text (config, seed, the babbler's state), for pickling.
    fn state(&self, py: Python<'_>) -> PyResult<String> {
        let config = match &self.prepared {
            Some(p) => Some(toml::to_string(&p.config.raw).map_err(|e| input_error(py, e))?),
            None => None,
        };
        let p = Pickled {
            config,
            dir: self.dir.display().to_string(),
            seed: self.seed,
            repetition: self.repetition,
            state: self.babbler.state(),
        };
        serde_json::to_string(&p).map_err(|e| input_error(py, e))
    }

    fn next_command<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.babbler.next_command())
    }

    fn observe<'py>(&mut self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
        let x = x.as_slice().map_err(|e| input_error(py, e))?;
        let o = self
            .babbler
            .observe(Outcome::Observed(x))
            .map_err(|e| input_error(py, e))?;
        observation(py, &o)
    }

    fn skip<'py>(&mut self, py: Python<'py>, failed: bool, reason: &str) -> PyResult<Bound<'py, PyDict>> {
        let outcome = if failed {
            Outcome::Failed(reason)
        } else {
            Outcome::Refused(reason)
        };
        let o = self
            .babbler
            .observe(outcome)
            .map_err(|e| error(py, "RobotError", e.to_string()))?;
        observation(py, &o)
    }

    fn end_epoch(&mut self, py: Python<'_>) -> PyResult<()> {
        self.babbler
            .end_epoch()
            .map_err(|e| error(py, "RobotError", e.to_string()))
    }

    fn inverse<'py>(&self, py: Python<'py>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        map_rows(py, &x, self.babbler.m(), |t, q| {
            q.copy_from_slice(&self.babbler.inverse(t).map_err(|e| e.to_string())?);
            Ok(())
        })
    }

    fn inverse_from<'py>(
        &mut self,
        py: Python<'py>,
        x: PyReadonlyArray1<'py, f64>,
        q0: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool, usize, f64)> {
        let x = x.as_slice().map_err(|e| input_error(py, e))?;
        let q0 = q0.as_slice().map_err(|e| input_error(py, e))?;
        let fb = self.babbler.inverse_from(x, q0).map_err(|e| input_error(py, e))?;
        Ok((
            PyArray1::from_vec(py, fb.value),
            fb.converged,
            fb.iterations,
            fb.residual,
        ))
    }

    fn model_json(&self, py: Python<'_>) -> PyResult<String> {
        let body = self.prepared(py, "model.json")?.config.raw.body.clone();
        Ok(ModelFile::new(body, self.babbler.to_model()).to_json())
    }

    fn config_json(&self, py: Python<'_>) -> PyResult<String> {
        serde_json::to_string(&self.prepared(py, "config")?.config.raw).map_err(|e| input_error(py, e))
    }

    /// The inverse estimate executed on `robot` (a callable `q -> x`, or `None` to refuse) for the
    /// `which` targets, as a run evaluates on a robot (`goalbabble_lab::on_robot`): the home
    /// observed 10 times, then each target's posture 3 times; the RMSE as observed and with the
    /// noise removed.
    fn evaluate<'py>(&self, py: Python<'py>, robot: Bound<'py, PyAny>, which: &str) -> PyResult<Bound<'py, PyDict>> {
        let targets = self.target_set(py, which)?.clone();
        let prepared = self.prepared(py, "evaluate")?;
        let cfg = &prepared.config;
        let mut body = PyRobot {
            f: robot,
            limits: self.babbler.params().limits.clone(),
            n: self.babbler.n(),
            error: None,
        };
        let home = &prepared.homes[0];
        let result = goalbabble_lab::on_robot::start(&mut body, &home.q, &home.x, cfg.plausible_distance).and_then(
            |mut record| {
                let set = goalbabble_lab::on_robot::evaluate(
                    &mut record,
                    self.babbler.estimate(),
                    &targets,
                    &mut body,
                    cfg.plausible_distance,
                )?;
                Ok((record, set))
            },
        );
        if let Some(e) = body.error.take() {
            return Err(e);
        }
        let (record, set) = result.map_err(|e| error(py, "RobotError", e.to_string()))?;
        if set.targets == 0 {
            return Err(error(
                py,
                "RobotError",
                format!(
                    "none of the {} targets could be observed on the robot (every observation refused or lost)",
                    targets.len()
                ),
            ));
        }
        let d = PyDict::new(py);
        d.set_item("targets", set.targets)?;
        d.set_item("lost", set.lost)?;
        d.set_item("rmse_m", set.rmse_m)?;
        d.set_item("observed_rmse_m", set.observed_rmse_m)?;
        d.set_item("max_observed_m", set.max_observed_m)?;
        d.set_item("noise_sigma_m", record.noise_sigma())?;
        d.set_item("home_offset_m", record.home_offset())?;
        d.set_item("movements", record.movements)?;
        d.set_item("observations", record.observations)?;
        d.set_item("outliers", record.outliers)?;
        Ok(d)
    }

    fn targets<'py>(&self, py: Python<'py>, which: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let t = self.target_set(py, which)?;
        let flat: Vec<f64> = t.iter().flatten().copied().collect();
        PyArray1::from_vec(py, flat).reshape([t.len(), t.n()])
    }

    #[getter]
    fn n(&self) -> usize {
        self.babbler.n()
    }
    #[getter]
    fn m(&self) -> usize {
        self.babbler.m()
    }
    #[getter]
    fn samples(&self) -> u64 {
        self.babbler.samples()
    }
    #[getter]
    fn refusals(&self) -> u64 {
        self.babbler.refused()
    }
    #[getter]
    fn trials(&self) -> u64 {
        self.babbler.trials()
    }
    #[getter]
    fn epochs(&self) -> usize {
        self.babbler.epochs()
    }
    #[getter]
    fn samples_in_epoch(&self) -> usize {
        self.babbler.samples_in_epoch()
    }
    #[getter]
    fn phase(&self) -> usize {
        self.babbler.phase()
    }
    #[getter]
    fn prototypes(&self) -> usize {
        self.babbler.llm().prototypes()
    }
    #[getter]
    fn name(&self) -> String {
        self.prepared
            .as_ref()
            .map_or_else(|| "from arrays".to_string(), |p| p.config.name.clone())
    }
}

/// A pickled `GoalBabbler`: its config (TOML; `None` for one built from arrays), the folder its
/// paths are relative to, its seed and repetition, and the babbler's whole state.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Pickled {
    config: Option<String>,
    dir: String,
    seed: u64,
    repetition: u64,
    state: GoalBabblerState,
}

/// A saved `model.json`, read back: its inverse estimate (the memory's if it has one, else the
/// LLM's).
#[pyclass(module = "goalbabble._native")]
struct Model {
    loaded: goalbabble_lab::files::model::LoadedModel,
    /// The learned arm's joint limits and names, or why its body cannot be built.
    arm: Result<(goalbabble::JointLimits, Vec<String>), String>,
}

#[pymethods]
impl Model {
    #[staticmethod]
    fn parse(py: Python<'_>, text: &str, source: &str) -> PyResult<Self> {
        let loaded = ModelFile::parse(text, source).map_err(|e| file_error(py, e))?;
        let arm = loaded
            .body(std::path::Path::new(source))
            .map(|b| (b.model.limits().clone(), b.model.joint_names()))
            .map_err(|e| {
                format!("Model.inverse answers within the joint limits of the arm {source} learned, but cannot build it: {e}")
            });
        Ok(Self { loaded, arm })
    }

    #[getter]
    fn joints(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.arm
            .as_ref()
            .map(|(_, names)| names.clone())
            .map_err(|e| file_error(py, e))
    }

    /// The rows of `x` outside the region the model learned, with their distances.
    fn outside(&self, py: Python<'_>, x: PyReadonlyArray2<'_, f64>) -> PyResult<Vec<(usize, f64)>> {
        let n = x.shape()[1];
        let x = x.as_slice().map_err(|e| input_error(py, e))?;
        Ok(x.chunks(n.max(1))
            .enumerate()
            .filter_map(|(r, t)| self.loaded.outside(t).map(|d| (r, d)))
            .collect())
    }

    #[getter]
    fn n(&self) -> usize {
        self.loaded.llm.n()
    }
    #[getter]
    fn m(&self) -> usize {
        self.loaded.llm.m()
    }

    fn inverse<'py>(&self, py: Python<'py>, x: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (limits, _) = self.arm.as_ref().map_err(|e| file_error(py, e))?;
        map_rows(py, &x, self.m(), |t, q| {
            q.copy_from_slice(&self.loaded.inverse(t, limits)?);
            Ok(())
        })
    }

    fn json(&self) -> String {
        self.loaded.file.to_json()
    }
}

/// Checks Ctrl-C every `every` samples with the GIL taken for a moment; remembers that it came.
struct Interrupt {
    every: u64,
    count: Cell<u64>,
    interrupted: Cell<bool>,
}

impl Observer for Interrupt {
    fn stop(&self) -> bool {
        if self.interrupted.get() {
            return true;
        }
        let c = self.count.get() + 1;
        self.count.set(c);
        if !c.is_multiple_of(self.every) {
            return false;
        }
        // The KeyboardInterrupt is raised again by the caller, once the run is saved.
        let hit = Python::attach(|py| py.check_signals().is_err());
        self.interrupted.set(hit);
        hit
    }
}

/// One repetition on the config's simulated body (call it with the GIL released): its result,
/// wall time and whether Ctrl-C stopped it (what was learned until then is in the result).
fn one_run(prepared: &Prepared, seed: u64, rep: u64) -> Result<(RunResult, f64, bool), RunError> {
    let start = Instant::now();
    let mut observer = Interrupt {
        every: 2000,
        count: Cell::new(0),
        interrupted: Cell::new(false),
    };
    let mut body = sim_body(prepared, seed, rep)?;
    let mut run = Run::new(prepared, seed, rep, body.limits())?;
    let ended = drive(&mut run, &mut body, &mut observer)?;
    Ok((run.finish(), start.elapsed().as_secs_f64(), ended == Ended::Interrupted))
}

/// `run`: repetitions of a config on its simulated body, the GIL released; with `out`, every
/// result file written as `goalbabble run` writes them (repetitions in `rep-NNN` folders and
/// their aggregate files; a folder holding another run is refused unless `force`). Returns
/// `[(summary_json, epochs_json)]`; Ctrl-C raises `KeyboardInterrupt` after saving what was
/// learned.
#[pyfunction]
#[pyo3(signature = (preset, config, overrides, reps, seed, out, force))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    preset: Option<String>,
    config: Option<PathBuf>,
    overrides: Vec<String>,
    reps: u64,
    seed: Option<u64>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Vec<(String, String)>> {
    let prepared = load_config(py, preset.as_deref(), config, &overrides)?;
    let seed = seed.unwrap_or(prepared.config.seed);
    if let Some(d) = &out {
        goalbabble_lab::folders::claim(d, force).map_err(|e| file_error(py, e))?;
    }
    let mut outcomes = Vec::new();
    let mut records = Vec::new();
    for rep in 0..reps {
        let (res, wall, interrupted) = py
            .detach(|| one_run(&prepared, seed, rep))
            .map_err(|e| run_error(py, e))?;
        let dir = match &out {
            Some(d) if reps > 1 => Some(results::rep_folder(d, rep).map_err(|e| file_error(py, e))?),
            other => other.clone(),
        };
        let summary = match &dir {
            Some(d) => results::write_run(d, &prepared, seed, rep, &res, wall).map_err(|e| file_error(py, e))?,
            None => results::summary(&prepared, seed, rep, &res, wall),
        };
        let epochs = serde_json::to_string(&res.epochs).map_err(|e| input_error(py, e))?;
        records.push(results::Rep {
            summary: summary.clone(),
            epochs: res.epochs.clone(),
        });
        outcomes.push((SummaryFile::Run(summary).to_json(), epochs));
        if interrupted {
            let kept = dir.map(|d| format!(" in {}", d.display())).unwrap_or_default();
            return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(format!(
                "interrupted in repetition {rep} after {} samples; what was learned is kept{kept}",
                res.samples
            )));
        }
    }
    if let (Some(d), true) = (&out, reps > 1) {
        let cfg = &prepared.config;
        results::write_reps(d, &cfg.name, &cfg.raw, seed, &records).map_err(|e| file_error(py, e))?;
    }
    Ok(outcomes)
}

/// `score`: the final validation RMSEs (m) of a config on `seeds` (run in parallel, the GIL
/// released; `goalbabble_lab::tune::final_rmses`, the figure `goalbabble tune` searches on) and
/// their robust figure by `robust` (`mean`, `mean+std`, `mean+Kstd`, `worst`; the same
/// `Objective` as `tune --objective`). Ctrl-C stops the runs within a moment and raises
/// `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (preset, config, overrides, seeds, robust))]
fn score(
    py: Python<'_>,
    preset: Option<String>,
    config: Option<PathBuf>,
    overrides: Vec<String>,
    seeds: Vec<u64>,
    robust: &str,
) -> PyResult<(f64, Vec<f64>)> {
    use std::sync::atomic::{AtomicBool, Ordering::Relaxed};
    let objective = goalbabble_lab::tune::Objective::parse(robust).ok_or_else(|| {
        input_error(
            py,
            format!(
                "robust should be \"mean\", \"mean+std\", \"mean+Kstd\" (e.g. \"mean+2std\") or \"worst\", but is {}",
                goalbabble::echo::echo(&format!("{robust:?}"))
            ),
        )
    })?;
    if seeds.is_empty() {
        return Err(input_error(py, "seeds should name at least one seed, but is empty"));
    }
    let prepared = load_config(py, preset.as_deref(), config, &overrides)?;
    let stop = AtomicBool::new(false);
    // The runs in a thread of their own; this one waits for them and looks for Ctrl-C (only
    // the main thread hears it).
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let runs = scope.spawn(|| goalbabble_lab::tune::final_rmses(&prepared, &seeds, &|| !stop.load(Relaxed)));
            while !runs.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(50));
                if !stop.load(Relaxed) && Python::attach(|py| py.check_signals().is_err()) {
                    stop.store(true, Relaxed);
                }
            }
            runs.join()
        })
    });
    match outcome {
        Err(_) => Err(run_error_text(
            py,
            "a run stopped unexpectedly (a bug: please report it)",
        )),
        Ok(Err(e)) => Err(run_error(py, e)),
        Ok(Ok(None)) => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            "interrupted: the runs of the score stopped",
        )),
        Ok(Ok(Some(finals))) => Ok((objective.of(&finals), finals)),
    }
}

/// `table1`: Table I's rows (`methods`, default all) over `reps` repetitions of `seed` on each
/// row's preset, the paper's learner or goalbabble's (`learner = "goalbabble"`), the GIL
/// released; returns the rows as JSON (`table1.csv`'s columns). Ctrl-C raises
/// `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (methods, reps, seed, learner, overrides))]
fn table1(
    py: Python<'_>,
    methods: Option<Vec<String>>,
    reps: u64,
    seed: u64,
    learner: &str,
    overrides: Vec<String>,
) -> PyResult<String> {
    use goalbabble_lab::table1::{self as t1, Learner, METHODS};
    let learner = match learner {
        "paper" => Learner::Paper,
        "goalbabble" => Learner::Goalbabble,
        other => {
            return Err(config_error(
                py,
                format!("learner should be \"paper\" or \"goalbabble\", but is {other:?}"),
            ))
        }
    };
    let chosen: Vec<&t1::Method> = match &methods {
        None => METHODS.iter().collect(),
        Some(keys) => keys
            .iter()
            .map(|k| {
                t1::method(k).ok_or_else(|| {
                    let all: Vec<&str> = METHODS.iter().map(|m| m.key).collect();
                    config_error(
                        py,
                        format!("methods: {k:?} is not a Table I row; the rows are {}", all.join(", ")),
                    )
                })
            })
            .collect::<PyResult<_>>()?,
    };
    let mut rows = Vec::new();
    for m in chosen {
        let mut ov = t1::learner_overrides(m, learner).map_err(|e| config_error(py, e))?;
        ov.extend(overrides.iter().cloned());
        let prepared = load_config(py, Some(m.preset_for(learner)), None, &ov)?;
        let mut records = Vec::new();
        for rep in 0..reps {
            let (res, wall, interrupted) = py
                .detach(|| one_run(&prepared, seed, rep))
                .map_err(|e| run_error(py, e))?;
            if interrupted {
                return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(format!(
                    "interrupted in row {} repetition {rep}",
                    m.key
                )));
            }
            records.push(results::Rep::of(&prepared, seed, rep, &res, wall));
        }
        rows.push(t1::row(m, &records));
    }
    serde_json::to_string(&rows).map_err(|e| input_error(py, e))
}

/// `fk`: hand positions of postures `q` (rows) of a robot spec (a preset's name, `baxter-left`,
/// `urdf:PATH#END_LINK`).
#[pyfunction]
fn fk<'py>(py: Python<'py>, robot: &str, q: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let body = config::body_spec(robot).map_err(|e| config_error(py, e))?;
    let model = body.model;
    let m = q.shape()[1];
    if m != model.m() {
        return Err(input_error(
            py,
            format!("q should have {} columns (the robot's joints), but has {m}", model.m()),
        ));
    }
    map_rows(py, &q, model.n(), |qr, x| {
        model.fk(qr, x).map_err(|e| e.to_string())?;
        if x.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "the posture gives no finite position (a joint value too large to compute with, such as {}); joint values are radians (metres for a prismatic joint) within the joint limits",
                goalbabble::echo::number(qr.iter().map(|v| v.abs()).fold(0.0, f64::max))
            ));
        }
        Ok(())
    })
}

/// `goalbabble init`: a commented config for a robot spec that runs as it is (its TOML text),
/// optionally with a home posture and observation noise, and with `agb` (or a `second_home`)
/// associative goal babbling from two homes (`goalbabble init --agb`).
#[pyfunction]
#[pyo3(signature = (robot, home_q, noise, name, dir, agb=false, second_home=None))]
#[allow(clippy::too_many_arguments)]
fn init_config(
    py: Python<'_>,
    robot: String,
    home_q: Option<Vec<f64>>,
    noise: Option<f64>,
    name: Option<String>,
    dir: PathBuf,
    agb: bool,
    second_home: Option<Vec<f64>>,
) -> PyResult<String> {
    let opts = goalbabble_lab::init::InitOptions {
        robot,
        home_q,
        noise,
        name,
        agb,
        second_home,
        ..Default::default()
    };
    let made = goalbabble_lab::init::init(&opts, &dir).map_err(|e| config_error(py, e))?;
    Ok(made.toml)
}

/// A preset's whole TOML, or the list of presets with `name = None`.
#[pyfunction]
#[pyo3(signature = (name=None))]
fn preset_toml(py: Python<'_>, name: Option<&str>) -> PyResult<String> {
    match name {
        Some(n) => config::preset_toml(n).map_err(|e| config_error(py, e)),
        None => Ok(config::PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join("\n")),
    }
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Babbler>()?;
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(fk, m)?)?;
    m.add_function(wrap_pyfunction!(table1, m)?)?;
    m.add_function(wrap_pyfunction!(score, m)?)?;
    m.add_function(wrap_pyfunction!(init_config, m)?)?;
    m.add_function(wrap_pyfunction!(preset_toml, m)?)?;
    Ok(())
}
