//! Learning outcomes on fixed seeds: original goal babbling on the paper's 10R arm, with the
//! paper's scheme (preset planar10-paper; goalbabble's defaults are tests/efficient.rs').

use goalbabble_lab::files::epochs;
use goalbabble_lab::{config, run, run_reps, stats, Prepared};

fn prepared(overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some("planar10-paper"), &ov).unwrap()).unwrap()
}

/// docs/design.md §10 measured ≈ 7 mm after 500 epochs with these parameters; the paper's original GB
/// row is 7.4 mm. The bar here is 10 mm on every seed, and a clear gain over epoch 20.
#[test]
fn original_goal_babbling_on_the_10r_arm_reaches_below_10_mm() {
    let p = prepared(&[]);
    assert_eq!(p.train.len(), 120);
    assert_eq!(p.test.len(), 100);
    for seed in [1, 2, 3] {
        let res = run(&p, seed, 0, &mut |_| {}).unwrap();
        assert_eq!(res.samples, 50_000);
        assert_eq!(res.epochs.len(), 501);
        let at20 = res.epochs[20].val_rmse_m;
        let last = res.epochs[500].val_rmse_m;
        assert!(last < 0.010, "seed {seed}: validation RMSE {last} m after 500 epochs");
        assert!(last < 0.3 * at20, "seed {seed}: {at20} m at epoch 20, {last} m at 500");
        assert!(res.test.rmse() < 0.010, "seed {seed}: test RMSE {} m", res.test.rmse());
        assert!(
            (100..300).contains(&res.prototypes()),
            "{} prototypes",
            res.prototypes()
        );
        // The evaluation at the end and the last epoch record agree.
        assert_eq!(res.train.rmse(), last);
    }
}

#[test]
fn the_same_seed_gives_the_same_run_and_another_seed_a_different_one() {
    let p = prepared(&["schedule.epochs=30"]);
    let a = run(&p, 5, 0, &mut |_| {}).unwrap();
    let b = run(&p, 5, 0, &mut |_| {}).unwrap();
    let c = run(&p, 6, 0, &mut |_| {}).unwrap();
    assert_eq!(epochs::write(&a.epochs), epochs::write(&b.epochs));
    assert_eq!(a.model(), b.model());
    assert_ne!(epochs::write(&a.epochs), epochs::write(&c.epochs));
}

#[test]
fn home_returns_and_the_w_eff_cap_are_options_that_change_the_run() {
    let base = run(&prepared(&["schedule.epochs=20"]), 1, 0, &mut |_| {}).unwrap();
    let no_home = run(
        &prepared(&["schedule.epochs=20", "explore.p_home=0.0"]),
        1,
        0,
        &mut |_| {},
    )
    .unwrap();
    let capped = run(
        &prepared(&["schedule.epochs=20", "explore.w_eff_cap=0.05"]),
        1,
        0,
        &mut |_| {},
    )
    .unwrap();
    assert_ne!(base.epochs, no_home.epochs);
    assert_ne!(base.epochs, capped.epochs);
    // Every goal trial is a path of 10 steps; home returns add samples that are not trials.
    assert!(
        no_home.trials >= 199 && no_home.trials <= 200,
        "{} trials",
        no_home.trials
    );
    assert!(base.trials < no_home.trials);
}

#[test]
fn a_noisy_body_reports_observed_errors_too() {
    let p = prepared(&["schedule.epochs=10", "body.noise_sigma=0.005"]);
    let res = run(&p, 1, 0, &mut |_| {}).unwrap();
    let obs = res.test.observed_rmse().expect("observed errors for a noisy body");
    assert!(obs > 0.0 && (obs - res.test.rmse()).abs() < 0.02);
    assert!(res.epochs.iter().all(|e| e.val_observed_rmse_m.is_some()));
    let quiet = run(&prepared(&["schedule.epochs=10"]), 1, 0, &mut |_| {}).unwrap();
    assert!(quiet.test.observed_rmse().is_none());
}

/// The paper's Sec. IV-B.1 in simulation (preset baxter-paper: Baxter's left arm with ±5 mm noise,
/// interest-driven GB with replay and home returns, 5 epochs of 1000 samples). Over 20
/// repetitions the median validation RMSE after 5 epochs was 6.8 mm and the worst 10.5 mm (paper:
/// 6.7 mm after 4 on the real arm); the median of 8 here measured 7.6 mm, and every run < 15 mm.
#[test]
fn baxter_learns_its_workspace_in_five_epochs_of_replayed_goal_babbling() {
    let p = Prepared::new(config::load(None, Some("baxter-paper"), &[]).unwrap()).unwrap();
    assert!((40..=60).contains(&p.train.len()), "{} grid targets", p.train.len());
    assert_eq!(p.test.len(), 93);
    let reps: Vec<u64> = (0..8).collect();
    let out = run_reps(&p, 1, &reps, &|_, _| {}).unwrap();
    let vals: Vec<f64> = out.iter().map(|o| o.result.train.rmse()).collect();
    let median = stats::median(&vals);
    eprintln!(
        "baxter: median validation RMSE {:.1} mm over 8 repetitions",
        median * 1e3
    );
    assert!(median < 0.01, "median validation RMSE {median} m");
    assert!(vals.iter().all(|v| *v < 0.015), "a run stalled: {vals:?}");
    assert!(out.iter().all(|o| o.result.samples == 5000));
    assert!(
        out.iter().all(|o| o.result.train.observed_rmse().is_some()),
        "a noisy body is also scored as observed"
    );
}
