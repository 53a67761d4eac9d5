//! Evaluation on the robot (docs/design.md §8): when a run learns on a body that is not the
//! config's model — a remote robot, a Python body, a simulated `[robot]` — the model can say
//! nothing about the robot's accuracy, so the run executes the inverse estimate's postures on
//! the robot itself and scores what it observes, as the paper measured its Baxter. Each posture is
//! observed [`RobotRecord::REPEATS`] times: the spread of the repeats estimates the observation
//! noise, which is then removed from the error in quadrature; an observation far from its
//! posture's others (a sensor outlier) is rejected and counted. The cadence ([`RobotPlan`]) keeps
//! evaluation to about a tenth of the movements.

use goalbabble::body::{Body, BodyError};
use goalbabble::goal::Targets;
use goalbabble::learner::{EstimateScratch, InverseEstimate};

use crate::files::robot::{RobotRecord, RobotSet};

/// The share of all movements the default cadence leaves to evaluation.
pub const EVAL_SHARE: f64 = 0.1;
/// Training targets in the validation subset executed on the robot.
pub const VALIDATION_TARGETS: usize = 20;

/// When and on what a run evaluates on its robot.
#[derive(Debug, Clone)]
pub struct RobotPlan {
    /// The validation subset: at most [`VALIDATION_TARGETS`] training targets, evenly spaced.
    pub targets: Targets,
    /// Epochs between two validations on the robot (also before learning and after the last).
    pub every: usize,
}

impl RobotPlan {
    /// The plan for `epochs` epochs of `samples_per_epoch` with `test` test targets: the
    /// validation subset every `every` epochs, the shortest interval that keeps evaluation (the
    /// subset's rounds, the test set, the home) within [`EVAL_SHARE`] of the movements; always
    /// before learning and after the last epoch.
    pub fn new(train: &Targets, epochs: usize, samples_per_epoch: usize, test: usize) -> Self {
        let targets = train.evenly_spaced(VALIDATION_TARGETS);
        let k = targets.len();
        let budget = EVAL_SHARE * (epochs * samples_per_epoch) as f64 - (test + 1) as f64;
        let rounds = (budget / k as f64).floor().max(1.0) as usize;
        let every = epochs.div_ceil(rounds).clamp(1, epochs.max(1));
        Self { targets, every }
    }

    /// Whether epoch `epoch` of `epochs` validates on the robot.
    pub fn validates(&self, epoch: usize, epochs: usize) -> bool {
        epoch == 0 || epoch == epochs || epoch.is_multiple_of(self.every)
    }
}

/// Where a plausible observation lies: within `distance` of `home` (`explore.plausible_distance`
/// of the model's home hand, as for learning).
#[derive(Debug, Clone, Copy)]
pub struct Plausible<'a> {
    /// The model's hand at the first home.
    pub home: &'a [f64],
    /// The largest plausible distance from it (m).
    pub distance: f64,
}

/// Observes `q` on the robot up to `repeats` times, into `obs` (one position per observation
/// made); refused and lost observations, and implausible positions, are skipped; anything else
/// ends the evaluation.
fn observe(
    body: &mut dyn Body,
    q: &[f64],
    repeats: usize,
    plausible: Plausible<'_>,
    obs: &mut Vec<Vec<f64>>,
) -> Result<(), BodyError> {
    obs.clear();
    let mut x = vec![0.0; body.n()];
    for _ in 0..repeats {
        match body.execute(q, &mut x) {
            Ok(())
                if x.iter().all(|v| v.is_finite())
                    && goalbabble::distance(&x, plausible.home) <= plausible.distance =>
            {
                obs.push(x.clone())
            }
            Ok(()) => {}
            Err(e) if e.is_skippable() => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// The coordinate-wise median of `obs`.
fn median(obs: &[Vec<f64>]) -> Vec<f64> {
    (0..obs[0].len())
        .map(|i| {
            let mut v: Vec<f64> = obs.iter().map(|o| o[i]).collect();
            v.sort_by(f64::total_cmp);
            let k = v.len();
            if k % 2 == 1 {
                v[k / 2]
            } else {
                0.5 * (v[k / 2 - 1] + v[k / 2])
            }
        })
        .collect()
}

/// Drops the observations farther than the record's outlier threshold from their median (none
/// when fewer than three), counting them.
fn reject_outliers(record: &mut RobotRecord, obs: &mut Vec<Vec<f64>>) {
    if obs.len() < 3 {
        return;
    }
    let (mid, limit) = (median(obs), record.outlier_threshold());
    let before = obs.len();
    obs.retain(|o| goalbabble::distance(o, &mid) <= limit);
    record.outliers += (before - obs.len()) as u64;
}

/// The mean of `obs`, and the sum of squared deviations from it, added to the record's noise.
fn pool(record: &mut RobotRecord, obs: &[Vec<f64>]) -> Vec<f64> {
    let n = obs[0].len();
    let k = obs.len() as f64;
    let mean: Vec<f64> = (0..n).map(|i| obs.iter().map(|o| o[i]).sum::<f64>() / k).collect();
    let ss: f64 = obs
        .iter()
        .map(|o| o.iter().zip(&mean).map(|(a, b)| (a - b) * (a - b)).sum::<f64>())
        .sum();
    record.noise_ss += ss;
    record.noise_dof += ((obs.len() - 1) * n) as u64;
    mean
}

/// The record of a run that starts on a robot: the first home observed
/// [`RobotRecord::HOME_REPEATS`] times, against `home_model`, the model's hand there.
pub fn start(
    body: &mut dyn Body,
    q_home: &[f64],
    home_model: &[f64],
    plausible_distance: f64,
) -> Result<RobotRecord, BodyError> {
    let mut record = RobotRecord {
        home_observed: home_model.to_vec(),
        home_model: home_model.to_vec(),
        noise_ss: 0.0,
        noise_dof: 0,
        movements: 1,
        observations: RobotRecord::HOME_REPEATS as u64,
        received: 0,
        outliers: 0,
        home_sigma: 0.0,
        rows: Vec::new(),
        test: None,
    };
    let mut q = q_home.to_vec();
    body.limits().clip(&mut q);
    let mut obs = Vec::new();
    let plausible = Plausible {
        home: home_model,
        distance: plausible_distance,
    };
    observe(body, &q, RobotRecord::HOME_REPEATS, plausible, &mut obs)?;
    record.received += obs.len() as u64;
    if !obs.is_empty() {
        let mid = median(&obs);
        let mut dev: Vec<f64> = obs
            .iter()
            .flat_map(|o| o.iter().zip(&mid).map(|(a, b)| (a - b).abs()))
            .collect();
        dev.sort_by(f64::total_cmp);
        record.home_sigma = 1.4826 * dev[dev.len() / 2];
        reject_outliers(&mut record, &mut obs);
        record.home_observed = pool(&mut record, &obs);
    }
    Ok(record)
}

/// Executes `estimate`'s posture for every target on the robot, [`RobotRecord::REPEATS`] times,
/// and scores the mean observed position: the RMSE as observed, with the noise estimated so far
/// removed in quadrature, and the noise-free truth where the robot is simulated
/// ([`Body::kinematics`]).
pub fn evaluate(
    record: &mut RobotRecord,
    estimate: &dyn InverseEstimate,
    targets: &Targets,
    body: &mut dyn Body,
    plausible_distance: f64,
) -> Result<RobotSet, BodyError> {
    let home = record.home_model.clone();
    let plausible = Plausible {
        home: &home,
        distance: plausible_distance,
    };
    let (m, n) = (estimate.m(), estimate.n());
    let mut q = vec![0.0; m];
    let mut scratch = EstimateScratch::default();
    let mut obs = Vec::new();
    let mut truth = body.kinematics().map(|_| Vec::with_capacity(targets.len()));
    let mut x_true = vec![0.0; n];
    // (squared observed error, repeats) per scored target
    let mut scored: Vec<(f64, usize)> = Vec::with_capacity(targets.len());
    let mut max_observed: f64 = 0.0;
    let mut lost = 0;
    for t in targets.iter() {
        estimate.predict_into(t, &mut q, &mut scratch);
        if q.iter().any(|v| !v.is_finite()) {
            lost += 1;
            continue;
        }
        body.limits().clip(&mut q);
        observe(body, &q, RobotRecord::REPEATS, plausible, &mut obs)?;
        record.movements += 1;
        record.observations += RobotRecord::REPEATS as u64;
        record.received += obs.len() as u64;
        reject_outliers(record, &mut obs);
        if obs.is_empty() {
            lost += 1;
            continue;
        }
        let mean = pool(record, &obs);
        let e = goalbabble::distance(&mean, t);
        max_observed = max_observed.max(e);
        scored.push((e * e, obs.len()));
        if let (Some(kin), Some(tr)) = (body.kinematics(), truth.as_mut()) {
            kin.fk_unchecked(&q, &mut x_true);
            tr.push(goalbabble::distance(&x_true, t));
        }
    }
    let noise_var = n as f64 * record.noise_sigma().powi(2);
    let count = scored.len().max(1) as f64;
    let observed = (scored.iter().map(|(e2, _)| e2).sum::<f64>() / count).sqrt();
    let removed = (scored.iter().map(|(e2, k)| e2 - noise_var / *k as f64).sum::<f64>() / count)
        .max(0.0)
        .sqrt();
    Ok(RobotSet {
        targets: scored.len(),
        lost,
        observed_rmse_m: observed,
        rmse_m: removed,
        max_observed_m: max_observed,
        true_rmse_m: truth.map(|t| goalbabble::eval::rmse(&t)),
    })
}
