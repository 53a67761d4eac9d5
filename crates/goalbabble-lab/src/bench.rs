//! The learning benchmark (`goalbabble bench`, docs/results.md "goalbabble's learner and the paper's scheme"): each case (a preset
//! or a config file) run for several repetitions on seeds apart from the tuning seeds, reduced to
//! one [`BenchRow`]: the mean validation RMSE after 1 000 / 3 500 / 10 000 / 20 000 / 50 000
//! samples, the samples until the mean falls below 10 and 5 mm, the test RMSE's median and worst
//! repetition, and the collapses the guard detected.

use goalbabble::body::{Body, Kinematics};
use rayon::prelude::*;

use crate::run::RepOutcome;
use crate::stats::{epoch_stats, median, samples_to};

/// The sample counts at which the benchmark reads the mean validation RMSE.
pub const MILESTONES: [u64; 5] = [1_000, 3_500, 10_000, 20_000, 50_000];

/// One case's figures over its repetitions (m).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    /// The case (preset or file name).
    pub name: String,
    /// Repetitions.
    pub reps: usize,
    /// The mean validation RMSE at each of [`MILESTONES`] (the epoch end nearest to it, within
    /// half an epoch; `None` beyond the run).
    pub at: [Option<f64>; 5],
    /// Samples until the mean validation RMSE first fell below 10 mm and 5 mm.
    pub to_10mm: Option<u64>,
    /// The same for 5 mm.
    pub to_5mm: Option<u64>,
    /// The final mean validation RMSE and its standard deviation over the repetitions.
    pub final_mean: f64,
    /// Standard deviation.
    pub final_std: f64,
    /// Median and worst test RMSE over the repetitions.
    pub test_median: f64,
    /// Worst.
    pub test_worst: f64,
    /// Collapses detected, summed, and the repetitions with any.
    pub collapses: u64,
    /// Repetitions with a collapse.
    pub collapsed_reps: usize,
    /// Executed samples (mean).
    pub samples: f64,
}

/// The figures of `outcomes` (at least one repetition).
pub fn row(name: &str, outcomes: &[RepOutcome]) -> BenchRow {
    let runs: Vec<&[_]> = outcomes.iter().map(|o| o.result.epochs.as_slice()).collect();
    let stats = epoch_stats(&runs);
    let half_epoch = stats
        .windows(2)
        .map(|w| w[1].samples.saturating_sub(w[0].samples))
        .max()
        .unwrap_or(0)
        / 2;
    let at = MILESTONES.map(|k| {
        stats
            .iter()
            .min_by_key(|e| e.samples.abs_diff(k))
            .filter(|e| e.samples.abs_diff(k) <= half_epoch.max(1))
            .map(|e| e.val_rmse_m)
    });
    let finals: Vec<f64> = outcomes.iter().map(|o| o.result.validation_rmse()).collect();
    let (final_mean, final_std) = crate::stats::mean_std(&finals);
    let tests: Vec<f64> = outcomes.iter().map(|o| o.result.test_rmse()).collect();
    BenchRow {
        name: name.into(),
        reps: outcomes.len(),
        at,
        to_10mm: samples_to(&stats, 0.010),
        to_5mm: samples_to(&stats, 0.005),
        final_mean,
        final_std,
        test_median: median(&tests),
        test_worst: tests.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        collapses: outcomes.iter().map(|o| o.result.babbler.collapses()).sum(),
        collapsed_reps: outcomes.iter().filter(|o| o.result.babbler.collapses() > 0).count(),
        samples: outcomes.iter().map(|o| o.result.samples as f64).sum::<f64>() / outcomes.len() as f64,
    }
}

/// The header of [`table`].
pub const HEADER: &str = "| case | reps | 1k | 3.5k | 10k | 20k | 50k | to 10 mm | to 5 mm | final ± std | test median | test worst | collapses (reps) |";

/// The rows as a Markdown table (mm).
pub fn table(rows: &[BenchRow]) -> String {
    let mm = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.1}", v * 1e3));
    let n = |v: Option<u64>| v.map_or("–".to_string(), |v| v.to_string());
    let mut s = format!("{HEADER}\n|{}\n", "---|".repeat(13));
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} ± {:.1} | {:.1} | {:.1} | {} ({}) |\n",
            r.name,
            r.reps,
            mm(r.at[0]),
            mm(r.at[1]),
            mm(r.at[2]),
            mm(r.at[3]),
            mm(r.at[4]),
            n(r.to_10mm),
            n(r.to_5mm),
            r.final_mean * 1e3,
            r.final_std * 1e3,
            r.test_median * 1e3,
            r.test_worst * 1e3,
            r.collapses,
            r.collapsed_reps
        );
    }
    s
}

/// One case learned on a simulated robot that differs from its model (`bench --robot`): the
/// truth on the robot beside what the runs reported, and what the model's own inverse gives there.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotBenchRow {
    /// The case.
    pub name: String,
    /// Repetitions.
    pub reps: usize,
    /// Median and worst noise-free test RMSE on the robot over the repetitions (m).
    pub truth_median: f64,
    /// Worst.
    pub truth_worst: f64,
    /// Median of the runs' own test figure on the robot (noise removed, m).
    pub report_median: f64,
    /// Largest `|report − truth| / truth` of any repetition.
    pub report_error_worst: f64,
    /// The model's own inverse executed on the robot: the test RMSE of the model's numerical IK
    /// from the home posture (m), and the targets it solved on the model.
    pub model_ik: f64,
    /// Targets the model's IK solved.
    pub model_ik_solved: usize,
    /// The calibration baseline: the nominal chain fitted to each repetition's learning samples,
    /// its IK from the home executed on the robot; the median test RMSE over the repetitions (m).
    /// `None` for a body that is no 3-D chain.
    pub calibrated_ik: Option<f64>,
    /// Mean share of evaluation movements.
    pub eval_share: f64,
}

/// The figures of `outcomes` on the `[robot]` of `prepared` (`None` without one, or when a
/// repetition has no test on the robot).
pub fn robot_row(
    name: &str,
    prepared: &crate::Prepared,
    outcomes: &[RepOutcome],
    chain: Option<&goalbabble::body::chain::SerialChain>,
) -> Option<RobotBenchRow> {
    let robot = prepared.config.robot.as_ref()?;
    let mut truths = Vec::new();
    let mut reports = Vec::new();
    let mut shares = Vec::new();
    for o in outcomes {
        let r = o.result.robot.as_ref()?;
        let t = r.test.as_ref()?;
        truths.push(t.true_rmse_m?);
        reports.push(t.rmse_m);
        shares.push(crate::files::robot::RobotFigures::of(r, o.result.samples).eval_share);
    }
    let model = prepared.config.body.model.as_ref();
    let errors = ik_on_robot(prepared, model, robot.model.as_ref());
    let calibrated_ik = chain.map(|c| {
        let per_rep: Vec<f64> = outcomes
            .par_iter()
            .map(|o| match crate::calibrate::calibrate(c, &o.result.observed) {
                Some(cal) => goalbabble::eval::rmse(&ik_on_robot(prepared, &cal.chain, robot.model.as_ref())),
                None => goalbabble::eval::rmse(&errors),
            })
            .collect();
        median(&per_rep)
    });
    Some(RobotBenchRow {
        name: name.into(),
        reps: outcomes.len(),
        truth_median: median(&truths),
        truth_worst: truths.iter().copied().fold(0.0, f64::max),
        report_median: median(&reports),
        report_error_worst: truths
            .iter()
            .zip(&reports)
            .map(|(t, r)| (r - t).abs() / t.max(1e-12))
            .fold(0.0, f64::max),
        model_ik: goalbabble::eval::rmse(&errors),
        model_ik_solved: errors.len(),
        calibrated_ik,
        eval_share: shares.iter().sum::<f64>() / shares.len().max(1) as f64,
    })
}

/// The errors on the robot of `model`'s numerical IK from the home, one per test target it
/// solves on `model` (m).
fn ik_on_robot(prepared: &crate::Prepared, model: &dyn Kinematics, robot: &dyn Kinematics) -> Vec<f64> {
    let search = goalbabble::body::ik::ReachSearch::default();
    let mut x = vec![0.0; model.n()];
    prepared
        .test
        .iter()
        .filter_map(|t| {
            let q = goalbabble::body::ik::solve_from(model, t, prepared.homes[0].q.clone(), &search)?;
            robot.fk_unchecked(&q, &mut x);
            Some(goalbabble::distance(&x, t))
        })
        .collect()
}

/// Repetitions as [`crate::run_reps`] runs them, each keeping its learning samples
/// ([`crate::Run::record_samples`]) for the calibration baseline.
pub fn recorded_reps(prepared: &crate::Prepared, seed: u64, reps: &[u64]) -> Result<Vec<RepOutcome>, crate::RunError> {
    reps.par_iter()
        .map(|&rep| {
            let start = std::time::Instant::now();
            let mut body = crate::run::sim_body(prepared, seed, rep)?;
            let mut run = crate::Run::new(prepared, seed, rep, body.limits())?;
            run.record_samples();
            crate::drive(&mut run, &mut body, &mut crate::run::OnEpoch(|_| {}))?;
            Ok(RepOutcome {
                rep,
                result: run.finish(),
                wall_s: start.elapsed().as_secs_f64(),
            })
        })
        .collect()
}

/// The header of [`robot_table`].
pub const ROBOT_HEADER: &str = "| case | reps | on the robot: truth median | worst | reported median | worst report error | the model's own IK on the robot | calibrated IK on the robot | evaluation share |";

/// A Markdown table of [`RobotBenchRow`]s, figures in mm.
pub fn robot_table(rows: &[RobotBenchRow]) -> String {
    let mut out = format!("{ROBOT_HEADER}\n|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.0} % | {:.1} ({} targets) | {} | {:.1} % |\n",
            r.name,
            r.reps,
            1e3 * r.truth_median,
            1e3 * r.truth_worst,
            1e3 * r.report_median,
            100.0 * r.report_error_worst,
            1e3 * r.model_ik,
            r.model_ik_solved,
            r.calibrated_ik.map_or("–".to_string(), |v| format!("{:.1}", 1e3 * v)),
            100.0 * r.eval_share
        ));
    }
    out
}
