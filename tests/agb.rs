//! Associative goal babbling on the 10R arm (preset planar10-agb-paper) on fixed seeds: after babbling
//! from the curvature-up home and then from the mirrored curvature-down home, the OARBF, queried by
//! output feedback from each home, reaches the test targets in that home's solution branch.

use goalbabble::eval::curvature_sign;
use goalbabble_lab::results::Rep;
use goalbabble_lab::{config, run, run_reps, stats, Prepared};

#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn agb_reaches_the_test_targets_from_both_homes_consistently() {
    let cfg = config::load(None, Some("planar10-agb-paper"), &[]).unwrap();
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

/// Baxter AGB: what holds on 8 fixed repetitions, not the paper's figures. The tuned
/// preset's OARBF reaches the test targets from both homes to a median RMSE well under the paper
/// parameters', and keeps the two phases' solutions apart more often.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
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
    let (paper_rmse, paper_cons) = stats("baxter-agb-paper");
    let (tuned_rmse, tuned_cons) = stats("baxter-agb-tuned-paper");
    eprintln!(
        "baxter-agb-paper: {:.1} mm, {:.1} % consistent; tuned: {:.1} mm, {:.1} %",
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

/// goalbabble's associative network (preset planar10-agb: local linear outputs,
/// its own growth, centres that follow the samples, at most 100 neurons, Newton queries, one
/// replay pass, recycling at the full budget, a share of the network's error in the local fits,
/// under goalbabble's LLM and exploration) on the 10R arm, repetitions 0–7 of seed 1, against
/// the target: ≤ 10 mm mean validation RMSE, a spread ≤ 2.5 mm, ≤ 100 neurons, ≥ 99 %
/// consistent (measured 8.4 ± 1.7 mm, 7.0–12.2, 100 neurons each, 99.97 % consistent, lowest
/// 99.8 %; the paper's network on the same runs: 18 mm with about 500 neurons). The comparisons
/// below run repetitions 0–3 (measured 9.1 mm there). Under the paper's LLM and exploration
/// (planar10-agb-paper's) the same network is worse (measured 10.7 mm, 7.8–15.2). Also: such a run is
/// judged by its OARBF's queries.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn goalbabbles_network_is_accurate_with_a_hundred_neurons_and_judged_by_its_queries() {
    let summary_of = |set: &[&str], reps: &[u64]| {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let p = Prepared::new(config::load(None, Some("planar10-agb"), &set).unwrap()).unwrap();
        let out = run_reps(&p, 1, reps, &|_, _| {}).unwrap();
        let vals: Vec<f64> = out.iter().map(|o| o.result.validation_rmse()).collect();
        let neurons: Vec<usize> = out.iter().map(|o| o.result.oarbf.as_ref().unwrap().neurons).collect();
        (p, out, vals, neurons)
    };
    let summary = |set: &[&str]| summary_of(set, &[0, 1, 2, 3]);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (p, out, all_vals, neurons) = summary_of(&[], &(0..8).collect::<Vec<u64>>());
    let vals = all_vals[..4].to_vec();
    // The paper's LLM and exploration (planar10-agb-paper's) under the same network.
    let (_, _, paper_vals, _) = summary(&[
        "scale=1",
        "llm.radius=0.0675",
        "llm.cutoff=4",
        "llm.map_rate=1",
        "explore.sigma_delta=0.06",
        "explore.p_home=0.45",
        "explore.home_steps=10",
        "explore.probe=0",
        "explore.reference_error=0",
        "guard.recover=false",
    ]);
    eprintln!("planar10-agb: validation {all_vals:?}, neurons {neurons:?}; the paper's LLM {paper_vals:?}");
    // The target on repetitions 0–7.
    let m = mean(&all_vals);
    let std = (all_vals.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (all_vals.len() - 1) as f64).sqrt();
    assert!(m < 0.010, "mean validation RMSE {m} m: {all_vals:?}");
    assert!(std < 0.0025, "spread {std} m: {all_vals:?}");
    assert!(all_vals.iter().all(|v| *v < 0.02), "{all_vals:?}");
    let consistency: Vec<f64> = out
        .iter()
        .map(|o| o.result.oarbf.as_ref().unwrap().consistency())
        .collect();
    assert!(mean(&consistency) >= 0.99, "{consistency:?}");
    assert!(
        mean(&vals) + 0.001 < mean(&paper_vals),
        "goalbabble's LLM {vals:?} against the paper's {paper_vals:?}"
    );
    for o in &out {
        let net = o.result.oarbf.as_ref().unwrap();
        assert!(net.neurons <= 100, "{} neurons", net.neurons);
        assert!(net.consistency() >= 0.98, "{} consistent", net.consistency());
        // The validation is the OARBF's from both homes (every 20th epoch and at each phase's end),
        // and the LLM's beside it on the same epochs. At the second phase's start the LLM restarts
        // at the second home; 10 epochs later it is still far off, while the OARBF keeps the first
        // home's solutions (its queries from the second home have little to go on yet), and is
        // back under 5 cm 50 epochs later.
        let e = &o.result.epochs;
        assert!(e.iter().all(|r| r.llm_val_rmse_m.is_some()));
        let switch = &e[252];
        assert_eq!(switch.oarbf_epoch, Some(250), "the first phase's end is validated");
        assert_eq!(switch.llm_val_rmse_m, e[250].llm_val_rmse_m, "{switch:?}");
        let second = &e[260];
        assert_eq!(second.oarbf_epoch, Some(260));
        assert!(second.llm_val_rmse_m.unwrap() > 0.025, "{second:?}");
        assert!(second.val_rmse_m < 0.75 * second.llm_val_rmse_m.unwrap(), "{second:?}");
        assert!(e[300].val_rmse_m < 0.05, "{:?}", e[300]);
        // The last epoch's figure is the final network's queries of the epoch targets from both
        // homes, exactly.
        let mut b = o.result.babbler.clone();
        let o_cfg = p.config.oarbf.as_ref().unwrap();
        let targets = p.epoch_targets.as_ref().unwrap();
        assert_eq!(targets.len(), 16);
        let errors: Vec<f64> = p
            .homes
            .iter()
            .enumerate()
            .flat_map(|(k, h)| {
                goalbabble::eval::evaluate_feedback(
                    b.oarbf_mut().unwrap(),
                    p.config.body.model.as_ref(),
                    targets,
                    (k, &h.q),
                    &goalbabble::eval::Branch::Curvature,
                    o_cfg.params.tolerance(),
                    o_cfg.params.max_iterations(),
                )
                .errors
            })
            .collect();
        assert_eq!(e.last().unwrap().val_rmse_m, goalbabble::eval::rmse(&errors));
    }
}

/// Baxter AGB from the paper's two homes with its budget (5 epochs of 1 000 samples per
/// phase, replay), goalbabble's network and goal choice exactly as the 10R interest row's
/// (baxter-agb: planar10-agb-interest's `[oarbf]` and selector, without the size
/// budget), 8 repetitions on seed 11: every query of every repetition in its home's branch (20
/// repetitions each of seeds 1, 11, 42, 2001, 3001, 5555 and 7777: all of them) and a mean test
/// RMSE over both homes of about 3 mm (measured 3.3, 2.8–4.5 mm; the paper's network: about
/// 20–35 mm, 50 %). With a budget the network never grows beyond it, not even by the second
/// home's neuron.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn baxter_agb_default_reaches_the_papers_accuracy_from_both_homes() {
    let p = Prepared::new(config::load(None, Some("baxter-agb"), &[]).unwrap()).unwrap();
    let out = run_reps(&p, 11, &(0..8).collect::<Vec<_>>(), &|_, _| {}).unwrap();
    let tests: Vec<f64> = out.iter().map(|o| o.result.test_rmse()).collect();
    let mean = tests.iter().sum::<f64>() / tests.len() as f64;
    let lowest = out
        .iter()
        .map(|o| o.result.oarbf.as_ref().unwrap().consistency())
        .fold(1.0, f64::min);
    eprintln!("baxter-agb: test {tests:?}, lowest consistency {lowest}");
    assert!(
        mean < 0.0086,
        "mean test RMSE {mean} m (the paper's worst targets: 8.6 mm)"
    );
    assert_eq!(lowest, 1.0, "lowest consistency {lowest}: an inconsistent query");

    let set = ["oarbf.max_neurons=60".to_string()];
    let p = Prepared::new(config::load(None, Some("baxter-agb"), &set).unwrap()).unwrap();
    for o in run_reps(&p, 11, &[0, 1], &|_, _| {}).unwrap() {
        let neurons = o.result.oarbf.as_ref().unwrap().neurons;
        assert_eq!(neurons, 60, "a budget of 60, full after the first home's phase");
    }
}

/// Interest-driven AGB (planar10-agb-interest) no longer stalls at the second
/// home, with or without the uniformly random goals it mixes in (`selector.p_random = 0.5`; 0 is
/// the paper's pure interest). Repetitions 0–6 of seed 11. While the fresh LLM there still learned
/// the move from the first phase's branch (until 2026-12-19), the pure interest's second LLM
/// stalled in two of them (107 and 40 mm validation RMSE) and the mixed one's stayed under 25 mm;
/// now both stay under 12 mm (measured with goalbabble's LLM and exploration: mixed 6.4–8.1, mean
/// 7.0 mm; pure 6.4–8.6, mean 7.4 mm; with the paper's, until 2026-12-21: mixed 8.0–11.4, mean
/// 9.2 mm; pure 7.6–9.9, mean 9.0 mm).
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn interest_driven_agb_does_not_stall_at_the_second_home() {
    let rmses = |set: &[String]| {
        let p = Prepared::new(config::load(None, Some("planar10-agb-interest"), set).unwrap()).unwrap();
        let out = run_reps(&p, 11, &(0..7).collect::<Vec<_>>(), &|_, _| {}).unwrap();
        out.iter().map(|o| o.result.validation_rmse()).collect::<Vec<f64>>()
    };
    let mixed = rmses(&[]);
    let pure = rmses(&["selector.p_random=0".to_string()]);
    eprintln!("p_random 0.5: {mixed:?}; 0: {pure:?}");
    for (name, v) in [("p_random 0.5", &mixed), ("p_random 0", &pure)] {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let std = (v.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
        assert!(v.iter().all(|e| *e < 0.012), "{name}: a repetition stalled: {v:?}");
        // The target: ≤ 10 mm, a spread ≤ 2.5 mm (measured 0.5 / 0.7 mm).
        assert!(mean < 0.009, "{name}: mean {mean} m");
        assert!(std < 0.0025, "{name}: spread {std} m: {v:?}");
    }
}

/// The same network on two more arms, each from two homes a shoulder flip apart
/// (`init`'s config with the paper's Baxter setup and baxter-agb's `[oarbf]` and goal
/// choice, w_eff capped at 2 as on Baxter): the KUKA iiwa (tests/urdf/real/kuka_iiwa-agb.toml) and
/// the Franka Panda (panda-agb.toml), 4 repetitions of seed 7 each: every query in its home's
/// branch, test RMSE well under the paper's 8.6 mm (measured: iiwa 2.4–3.2 mm, mean 2.8; Panda
/// 2.0–2.1 mm; 20 repetitions each of seeds 1, 7, 42, 2001 on the iiwa: 3.6–3.9 mm, of seeds 1,
/// 42, 2001 on the Panda: 2.1–2.2 mm, all consistent).
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_same_network_learns_two_more_arms_from_two_homes() {
    let baxter = config::load(None, Some("baxter-agb"), &[]).unwrap().oarbf.unwrap();
    for file in ["kuka_iiwa-agb.toml", "panda-agb.toml"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/urdf/real")
            .join(file);
        let cfg = config::load(Some(&path), None, &[]).unwrap();
        assert_eq!(cfg.oarbf, Some(baxter.clone()), "{file} carries baxter-agb's network");
        let p = Prepared::new(cfg).unwrap();
        let out = run_reps(&p, 7, &(0..4).collect::<Vec<_>>(), &|_, _| {}).unwrap();
        let tests: Vec<f64> = out.iter().map(|o| o.result.test_rmse()).collect();
        let cons: Vec<f64> = out
            .iter()
            .map(|o| o.result.oarbf.as_ref().unwrap().consistency())
            .collect();
        eprintln!("{file}: test {tests:?}, consistency {cons:?}");
        let mean = tests.iter().sum::<f64>() / tests.len() as f64;
        assert!(mean < 0.006, "{file}: mean test RMSE {mean} m");
        assert!(
            cons.iter().all(|c| *c == 1.0),
            "{file}: an inconsistent query: {cons:?}"
        );
    }
}

/// The OARBF is validated at epoch 0, every ⌈epochs / 25⌉-th epoch and at each phase's end, and the
/// LLM's own figure with it; the rows between repeat the last figures and say which epoch they
/// are from. The learning does not depend on it (the model is the same with any schedule, as the
/// seeds' streams are apart).
#[test]
fn the_oarbf_is_validated_on_a_schedule_and_each_row_names_its_epoch() {
    let text = r#"
preset = "planar10-agb"
[schedule]
samples_per_epoch = 20
epochs = 83

[[phase]]
q_home = [-0.695, -0.695, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378]
epochs = 53

[[phase]]
q_home = [0.695, 0.695, -0.378, -0.378, -0.378, -0.378, -0.378, -0.378, -0.378, -0.378]
epochs = 30
"#;
    let cfg = config::parse(Some(text), None, &[])
        .unwrap()
        .check(std::path::Path::new("."))
        .unwrap();
    let p = Prepared::new(cfg).unwrap();
    let res = run(&p, 3, 0, &mut |_| {}).unwrap();
    assert_eq!(res.epochs.len(), 84);
    // ⌈83 / 25⌉ = 4: epochs 0, 4, 8, …, the first phase's end 53 and the last, 83.
    let validated = |e: usize| e.is_multiple_of(4) || e == 53 || e == 83;
    let mut llm_changes = 0;
    for (e, row) in res.epochs.iter().enumerate() {
        let measured = row.oarbf_epoch.expect("an OARBF run names the epoch of its figures");
        if validated(e) {
            assert_eq!(measured, e, "epoch {e} is validated");
        } else {
            let prev = &res.epochs[e - 1];
            assert_eq!(measured, prev.oarbf_epoch.unwrap(), "epoch {e} repeats the last");
            assert_eq!((row.val_rmse_m, row.val_max_m), (prev.val_rmse_m, prev.val_max_m));
            assert_eq!(row.llm_val_rmse_m, prev.llm_val_rmse_m, "epoch {e} repeats the LLM's");
        }
        assert!(row.llm_val_rmse_m.is_some_and(|v| v.is_finite() && v > 0.0));
        if e > 0 && row.llm_val_rmse_m != res.epochs[e - 1].llm_val_rmse_m {
            llm_changes += 1;
        }
    }
    // 22 validations after epoch 0 (4, 8, …, 80, 53 and 83), each of an LLM that has learned.
    assert!(
        (20..=22).contains(&llm_changes),
        "the LLM is validated with the OARBF ({llm_changes} changes)"
    );
    // The last row's figure is the final network's on the same subset, measured at the last epoch.
    assert_eq!(res.epochs[83].oarbf_epoch, Some(83));
    assert!(res.eval_s > 0.0 && res.eval_s.is_finite());
    // Without an OARBF no row names an epoch.
    let llm = Prepared::new(config::load(None, Some("planar10"), &["schedule.epochs=3".into()]).unwrap()).unwrap();
    let plain = run(&llm, 3, 0, &mut |_| {}).unwrap();
    assert!(plain.epochs.iter().all(|r| r.oarbf_epoch.is_none()));
}
