//! Associative goal babbling on the 10R arm (preset planar10-agb) on fixed seeds: after babbling
//! from the curvature-up home and then from the mirrored curvature-down home, the OARBF, queried by
//! output feedback from each home, reaches the test targets in that home's solution branch.

use goalbabble::eval::curvature_sign;
use goalbabble_lab::results::Rep;
use goalbabble_lab::{config, run, run_reps, stats, Prepared};

#[test]
fn agb_reaches_the_test_targets_from_both_homes_consistently() {
    let cfg = config::load(None, Some("planar10-agb"), &[]).unwrap();
    let p = Prepared::new(cfg).unwrap();
    let homes: Vec<Vec<f64>> = p.config.phases.iter().map(|ph| ph.q_home.clone()).collect();
    assert_eq!(curvature_sign(&homes[0]), 1.0);
    assert_eq!(curvature_sign(&homes[1]), -1.0);
    for seed in [1, 2] {
        let res = run(&p, seed, 0, &mut |_| {}).unwrap();
        let o = res.oarbf.as_ref().expect("the preset learns an OARBF");
        assert_eq!(o.test.len(), 2, "one evaluation per home");
        for ev in &o.test {
            let consistent = ev.consistent.iter().filter(|c| **c).count() as f64 / ev.consistent.len() as f64;
            eprintln!(
                "seed {seed}, home {}: test RMSE {:.1} mm, {:.1} % consistent",
                ev.start,
                ev.rmse() * 1e3,
                100.0 * consistent
            );
            assert!(
                consistent >= 0.95,
                "seed {seed}, home {}: {consistent} consistent",
                ev.start
            );
            assert!(
                ev.rmse() < RMSE_BOUND,
                "seed {seed}, home {}: test RMSE {} m",
                ev.start,
                ev.rmse()
            );
        }
        // The two homes give different postures for the same target: two solutions are held.
        let differ = o.test[0]
            .postures
            .iter()
            .zip(&o.test[1].postures)
            .filter(|(a, b)| curvature_sign(a) != curvature_sign(b))
            .count();
        assert!(
            differ as f64 >= 0.95 * o.test[0].postures.len() as f64,
            "{differ} targets with two branches"
        );
        // Parameter sharing: one neuron per LLM prototype of either phase, plus the two homes.
        assert!(o.neurons > res.prototypes());
    }
}

/// Measured 13–22 mm on these seeds (the paper: 9 mm).
const RMSE_BOUND: f64 = 0.03;

/// Baxter AGB (issue 5): what holds on 8 fixed repetitions, not the paper's figures. The tuned
/// preset's OARBF reaches the test targets from both homes to a median RMSE well under the paper
/// parameters', and keeps the two phases' solutions apart more often.
#[test]
fn baxter_agb_tuned_beats_the_paper_parameters() {
    let stats = |preset: &str| {
        let p = Prepared::new(config::load(None, Some(preset), &[]).unwrap()).unwrap();
        let out = run_reps(&p, 1, &(0..8).collect::<Vec<_>>(), &|_, _| {}).unwrap();
        let rmse: Vec<f64> = out
            .iter()
            .map(|o| o.result.oarbf.as_ref().unwrap().test_rmse())
            .collect();
        let consistency = out
            .iter()
            .map(|o| o.result.oarbf.as_ref().unwrap().consistency())
            .sum::<f64>()
            / out.len() as f64;
        // The repetition records report the OARBF's queries, noise-free and as observed alike.
        for o in &out {
            let rec = Rep::of(&p, 1, o.rep, &o.result, o.wall_s).summary;
            let net = o.result.oarbf.as_ref().unwrap();
            assert_eq!(rec.validation_rmse(), net.train_rmse());
            assert_eq!(rec.validation_observed_rmse(), net.train_observed_rmse());
            assert_eq!(rec.test_observed_rmse(), net.test_observed_rmse());
            assert_ne!(rec.test_observed_rmse(), o.result.test.observed_rmse());
        }
        (stats::median(&rmse), consistency)
    };
    let (paper_rmse, paper_cons) = stats("baxter-agb");
    let (tuned_rmse, tuned_cons) = stats("baxter-agb-tuned");
    eprintln!(
        "baxter-agb: {:.1} mm, {:.1} % consistent; tuned: {:.1} mm, {:.1} %",
        paper_rmse * 1e3,
        paper_cons * 100.0,
        tuned_rmse * 1e3,
        tuned_cons * 100.0
    );
    assert!(
        tuned_rmse < 0.015,
        "tuned median test RMSE {tuned_rmse} (measured 9.7 mm)"
    );
    assert!(tuned_cons > 0.9, "tuned consistency {tuned_cons} (measured 98.5 %)");
    assert!(tuned_rmse < 0.7 * paper_rmse, "measured 9.7 vs 22.7 mm");
    assert!(tuned_cons > paper_cons + 0.1, "{tuned_cons} vs {paper_cons}");
}
