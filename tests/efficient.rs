//! The learning outcomes of goalbabble's defaults on fixed seeds (none of them the tuning seed 7): goalbabble's
//! defaults (preset planar10) on the 10R arm, and its annealed step against the paper's constant
//! rate; the same arm scaled by 0.3 and 3 learns to the same
//! error relative to its size; URDF arms from `init` (arm6, the KUKA iiwa, a 1.6 m industrial
//! arm), and the 7-joint arms with their redundant joint's noise damped; a run whose sensor goes wrong for a while is
//! caught by the collapse guard and recovers. docs/results.md, "goalbabble's learner and the paper's scheme", has the figures.

use goalbabble_lab::stats::{mean_std, median};
use goalbabble_lab::{config, run_reps, Prepared};

fn prepared(preset: &str, overrides: &[String]) -> Prepared {
    Prepared::new(config::load(None, Some(preset), overrides).unwrap()).unwrap()
}

/// The mean over repetitions of the validation RMSE at each epoch.
fn mean_curve(p: &Prepared, seed: u64, reps: u64) -> (Vec<f64>, Vec<f64>) {
    let reps: Vec<u64> = (0..reps).collect();
    let out = run_reps(p, seed, &reps, &|_, _| {}).unwrap();
    let epochs = out[0].result.epochs.len();
    let curve = (0..epochs)
        .map(|e| mean_std(&out.iter().map(|o| o.result.epochs[e].val_rmse_m).collect::<Vec<_>>()).0)
        .collect();
    let finals = out.iter().map(|o| o.result.validation_rmse()).collect();
    (curve, finals)
}

/// 20 repetitions on seed 1 measured 6.9 / 3.6 / 1.7 ± 0.6 mm after 3 500 / 10 000 / 50 000
/// samples (the paper's scheme, planar10-paper: 35 / 18 / 7.9 mm). Here 8 repetitions on seed 11.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_defaults_learn_the_10r_arm_in_tens_of_epochs() {
    let p = prepared("planar10", &[]);
    let (curve, finals) = mean_curve(&p, 11, 8);
    let (at35, at100, at500) = (curve[35], curve[100], curve[500]);
    eprintln!(
        "planar10: {:.1} / {:.1} / {:.1} mm after 3 500 / 10 000 / 50 000 samples",
        at35 * 1e3,
        at100 * 1e3,
        at500 * 1e3
    );
    assert!(at35 < 0.012, "mean {at35} m after 3 500 samples");
    assert!(at100 < 0.0065, "mean {at100} m after 10 000 samples");
    assert!(at500 < 0.0035, "mean {at500} m after 50 000 samples");
    assert!(finals.iter().all(|v| v.is_finite() && *v < 0.008), "{finals:?}");
}

/// planar10's annealed gradient step against the paper's constant rate, 50 000 samples: 20
/// repetitions of seed 5001 measured 1.6 ± 0.5 against 3.4 ± 2.8 mm, with collapses in 6 runs
/// against 17 (docs/results.md, "How the maps are fitted"). Here 8 repetitions of seed 11,
/// measured 2.16 against 3.32 mm, collapses in 3 runs against 8.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_annealed_step_ends_more_accurate_and_collapses_in_fewer_runs_than_the_constant_rate() {
    let reps: Vec<u64> = (0..8).collect();
    let outcome = |fit: &str| {
        let p = prepared("planar10", &[format!("llm.fit=\"{fit}\"")]);
        let out = run_reps(&p, 11, &reps, &|_, _| {}).unwrap();
        let finals: Vec<f64> = out.iter().map(|o| o.result.validation_rmse()).collect();
        let collapsed = out.iter().filter(|o| o.result.babbler.collapses() > 0).count();
        (mean_std(&finals).0, collapsed)
    };
    let (annealed, annealed_collapsed) = outcome("annealed");
    let (constant, constant_collapsed) = outcome("gradient");
    eprintln!(
        "10R after 50 000 samples: annealed {:.2} mm ({annealed_collapsed} runs collapsed), constant rate {:.2} mm ({constant_collapsed})",
        annealed * 1e3,
        constant * 1e3
    );
    assert!(annealed < 0.0025, "annealed: mean {annealed} m");
    assert!(
        annealed < 0.8 * constant,
        "annealed {annealed} m, constant rate {constant} m"
    );
    assert!(
        annealed_collapsed < constant_collapsed,
        "runs with a collapse: annealed {annealed_collapsed}, constant rate {constant_collapsed}"
    );
}

/// The 10R arm with links of 0.03 m and of 0.3 m (and its targets scaled alike), with the same
/// defaults: the RMSE relative to the arm's size is the same within 20 %.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn an_arm_scaled_by_03_and_by_3_learns_to_the_same_relative_error() {
    // The arm, its grid and its target regions scaled by `k`, 10 000 samples, and `extra`.
    let scaled = |k: f64, extra: &[&str]| -> Vec<String> {
        let mut ov = vec![
            format!("body.link_length={}", 0.1 * k),
            format!("train_targets.spacing={}", 0.1 * k),
            format!("train_targets.region.r_min={}", 0.2999 * k),
            format!("train_targets.region.r_max={}", 0.9001 * k),
            format!("test_targets.region.r_min={}", 0.2999 * k),
            format!("test_targets.region.r_max={}", 0.9001 * k),
            "schedule.epochs=100".into(),
        ];
        ov.extend(extra.iter().map(|e| e.to_string()));
        ov
    };
    let relative = |k: f64| {
        let p = prepared("planar10", &scaled(k, &[]));
        let (_, finals) = mean_curve(&p, 3, 8);
        (mean_std(&finals).0 / k, p.train.len())
    };
    let (one, goals) = relative(1.0);
    for k in [0.3, 3.0] {
        let (r, g) = relative(k);
        assert_eq!(g, goals, "the same grid at scale {k}");
        eprintln!("scale {k}: {:.2} mm per metre of arm (1×: {:.2})", r * 1e3, one * 1e3);
        assert!((r / one - 1.0).abs() < 0.2, "scale {k}: {r} against {one}");
    }
    // The paper's absolute parameters do not carry over: at 0.3× its r = s = 0.1 m is a third of
    // the arm.
    let (_, small) = mean_curve(&prepared("planar10", &scaled(0.3, &["scale=1.0"])), 3, 4);
    assert!(
        mean_std(&small).0 / 0.3 > 1.2 * one,
        "absolute lengths should not serve a 0.3× arm as well"
    );
}

/// `init` on the 6-DoF URDF arm of tests/urdf, 2.5 mm observation noise, the config as written:
/// 20 repetitions on seed 1 measured a median test RMSE of 3.5 mm after 20 000 samples and
/// 5.2 mm after 5 000 (docs/results.md, "goalbabble's learner and the paper's scheme").
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn an_init_config_learns_a_urdf_arm_to_its_targets() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/urdf/arm6.urdf");
    std::fs::copy(urdf, dir.path().join("arm6.urdf")).unwrap();
    let opts = goalbabble_lab::init::InitOptions {
        robot: format!("urdf:{}#arm6/tool0", dir.path().join("arm6.urdf").display()),
        noise: Some(0.0025),
        ..Default::default()
    };
    let init = goalbabble_lab::init::init(&opts, dir.path()).unwrap();
    let path = dir.path().join("arm6.toml");
    std::fs::write(&path, &init.toml).unwrap();
    let reps: Vec<u64> = (0..6).collect();
    for (epochs, bar) in [(50, 0.010), (200, 0.005)] {
        let cfg = config::load(Some(&path), None, &[format!("schedule.epochs={epochs}")]).unwrap();
        let p = Prepared::new(cfg).unwrap();
        let out = run_reps(&p, 5, &reps, &|_, _| {}).unwrap();
        let tests: Vec<f64> = out.iter().map(|o| o.result.test_rmse()).collect();
        let med = median(&tests);
        eprintln!(
            "arm6 after {} samples: median test RMSE {:.2} mm",
            epochs * 100,
            med * 1e3
        );
        assert!(med < bar, "after {epochs} epochs: median {med} m, {tests:?}");
        assert!(
            tests.iter().all(|t| *t < 2.0 * med),
            "a repetition worse than twice the median: {tests:?}"
        );
    }
}

/// `init`'s config, as written with 2.5 mm observation noise, for the URDF `urdf` (under tests/urdf)
/// and its end link, with `overrides`: 6 repetitions of seed 11, and the config as `init` wrote it.
fn init_arm_runs(urdf: &str, end: &str, overrides: &[String]) -> (Vec<goalbabble_lab::run::RepOutcome>, String) {
    let dir = tempfile::tempdir().unwrap();
    let opts = goalbabble_lab::init::InitOptions {
        robot: format!("urdf:{}/tests/urdf/{urdf}#{end}", env!("CARGO_MANIFEST_DIR")),
        noise: Some(0.0025),
        ..Default::default()
    };
    let init = goalbabble_lab::init::init(&opts, dir.path()).unwrap();
    let path = dir.path().join("arm.toml");
    std::fs::write(&path, &init.toml).unwrap();
    let p = Prepared::new(config::load(Some(&path), None, overrides).unwrap()).unwrap();
    let reps: Vec<u64> = (0..6).collect();
    (run_reps(&p, 11, &reps, &|_, _| {}).unwrap(), init.toml)
}

/// [`init_arm_runs`]' median test RMSE (m) and every repetition's.
fn init_arm_median(urdf: &str, end: &str, overrides: &[String]) -> (f64, Vec<f64>) {
    let (out, _) = init_arm_runs(urdf, end, overrides);
    let tests: Vec<f64> = out.iter().map(|o| o.result.test_rmse()).collect();
    (median(&tests), tests)
}

/// The 7-DoF KUKA iiwa and the 1.6 m industrial arm with `init`'s config and its RLS fit (20
/// repetitions of seed 8001 measured a median test RMSE of 3.7 mm for the iiwa after 5 000
/// samples; 2.3 and 3.3 mm for the iiwa and the industrial arm after 20 000, 3.6 mm for the iiwa
/// with the gradient step; docs/results.md, "Fewer movements" and "How the maps are fitted").
/// Here 6 repetitions of seed 11, measured 3.7 mm (5.3 with the gradient step), 2.4 and 3.3 mm.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_rls_fit_learns_a_7_dof_arm_and_an_industrial_arm_in_fewer_movements() {
    let iiwa = ("real/kuka_iiwa.urdf", "lbr_iiwa_link_7");
    let short = ["schedule.epochs=50".to_string()];
    let (rls, tests) = init_arm_median(iiwa.0, iiwa.1, &short);
    let gradient_fit = [short[0].clone(), "llm.fit=\"gradient\"".to_string()];
    let (gradient, _) = init_arm_median(iiwa.0, iiwa.1, &gradient_fit);
    eprintln!(
        "iiwa after 5 000 samples: {:.2} mm (gradient step {:.2} mm)",
        rls * 1e3,
        gradient * 1e3
    );
    assert!(rls < 0.0075, "iiwa after 5 000: median {rls} m, {tests:?}");
    assert!(rls < 0.9 * gradient, "RLS {rls} m, gradient step {gradient} m");
    for (arm, bar) in [(iiwa, 0.003), (("ind16.urdf", "flange"), 0.0045)] {
        let (med, tests) = init_arm_median(arm.0, arm.1, &[]);
        eprintln!("{} after 20 000 samples: {:.2} mm", arm.0, med * 1e3);
        assert!(med < bar, "{} after 20 000: median {med} m, {tests:?}", arm.0);
    }
}

/// With the RLS fit `init` replays each epoch 8 times (`init::RLS_REPLAY_PASSES`, docs/design.md
/// §3): the iiwa learns better than with planar10's 3 passes after 5 000 samples (20 repetitions
/// of seed 8001 measured a median test RMSE of 3.7 against 4.3 mm; docs/results.md, "Fewer
/// movements"), and the 3-joint `wall3`, whose home prototype's covariance the many replays drove
/// to lose its positive definiteness before the RLS step restarted it, learns 20 000 samples
/// without a collapse. Here 6 repetitions of seed 11, measured 3.68 against 4.28 mm and 1.34 mm.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn init_s_replay_passes_learn_in_fewer_movements_and_stay_stable() {
    let iiwa = ("real/kuka_iiwa.urdf", "lbr_iiwa_link_7");
    let short = "schedule.epochs=50".to_string();
    let (eight, _) = init_arm_median(iiwa.0, iiwa.1, std::slice::from_ref(&short));
    let (three, _) = init_arm_median(iiwa.0, iiwa.1, &[short.clone(), "replay.passes=3".to_string()]);
    eprintln!(
        "iiwa after 5 000 samples: {:.2} mm, with 3 passes {:.2} mm",
        eight * 1e3,
        three * 1e3
    );
    assert!(eight < 0.93 * three, "8 passes {eight} m, 3 passes {three} m");
    let (out, toml) = init_arm_runs("wall3.urdf", "tool", &[]);
    assert!(toml.contains("passes = 8"));
    let tests: Vec<f64> = out.iter().map(|o| o.result.test_rmse()).collect();
    let collapses: u64 = out.iter().map(|o| o.result.babbler.collapses()).sum();
    eprintln!(
        "wall3 after 20 000 samples: {:.2} mm, {collapses} collapses",
        median(&tests) * 1e3
    );
    assert_eq!(collapses, 0, "{tests:?}");
    assert!(median(&tests) < 0.0025, "{tests:?}");
}

/// With the RLS fit `init` writes a kernel width of 0.09 (`init::RLS_WIDTH`), narrower than
/// planar10's 0.1, and refines its prototypes, for this 2.9 m arm after 700 samples instead of
/// the 2 000 of an arm up to 1 m (`init::refine_after`, docs/design.md §3): the industrial arm
/// learns better after 20 000 samples with each (docs/results.md, "Fewer movements", seed 8001).
/// Here 6 repetitions of seed 11, measured 8.25 mm after 5 000 samples (10.00 mm refined after
/// 2 000), and after 20 000 5.27 mm (5.56 mm refined after 2 000), 7.20 mm without the refinement
/// and 7.97 mm with neither.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_large_arm_learns_better_with_narrower_kernels_and_refined_prototypes() {
    let never = "llm.refine_after=1000000000".to_string();
    let (refined, tests) = init_arm_median("big6.urdf", "flange", &[]);
    let later = "llm.refine_after=2000".to_string();
    let short = "schedule.epochs=50".to_string();
    let (early_5k, _) = init_arm_median("big6.urdf", "flange", std::slice::from_ref(&short));
    let (later_5k, _) = init_arm_median("big6.urdf", "flange", &[short, later.clone()]);
    let (later, _) = init_arm_median("big6.urdf", "flange", &[later]);
    let (narrow, _) = init_arm_median("big6.urdf", "flange", std::slice::from_ref(&never));
    let (wide, _) = init_arm_median("big6.urdf", "flange", &[never, "llm.width=0.1".to_string()]);
    eprintln!(
        "big6 after 5 000 samples: {:.2} mm, refined after 2 000 samples {:.2} mm",
        early_5k * 1e3,
        later_5k * 1e3
    );
    eprintln!(
        "big6 after 20 000 samples: {:.2} mm, refined after 2 000 samples {:.2} mm, without the refinement {:.2} mm, with planar10's width as well {:.2} mm",
        refined * 1e3,
        later * 1e3,
        narrow * 1e3,
        wide * 1e3
    );
    assert!(refined < 0.006, "big6 after 20 000: median {refined} m, {tests:?}");
    assert!(
        early_5k < 0.9 * later_5k,
        "after 5 000, refined after 700: {early_5k} m, after 2 000: {later_5k} m"
    );
    assert!(
        refined < later,
        "refined after 700: {refined} m, after 2 000: {later} m"
    );
    assert!(later < 0.85 * narrow, "refined after 2 000: {later} m, not: {narrow} m");
    assert!(narrow < 0.96 * wide, "width 0.09: {narrow} m, 0.1: {wide} m");
}

/// `init` damps the noise of the upper-arm roll of the 7-joint arms (`explore.joint_noise`,
/// docs/design.md §12), and nothing on a 6-joint arm; after 5 000 samples the iiwa and the Panda
/// learn in fewer movements than with every joint explored fully (20 repetitions of seed 8001
/// measured 5.8 → 4.1 and 6.3 → 4.5 mm mean validation; docs/results.md, "Fewer movements"). Here
/// 6 repetitions of seed 11, measured 5.2 → 3.7 and 6.4 → 4.4 mm median test RMSE.
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn the_7_joint_arms_learn_in_fewer_movements_with_the_redundant_joint_s_noise_damped() {
    let init_toml = |urdf: &str, end: &str| {
        let opts = goalbabble_lab::init::InitOptions {
            robot: format!("urdf:{}/tests/urdf/{urdf}#{end}", env!("CARGO_MANIFEST_DIR")),
            ..Default::default()
        };
        let dir = tempfile::tempdir().unwrap();
        goalbabble_lab::init::init(&opts, dir.path()).unwrap().toml
    };
    assert!(init_toml("real/kuka_iiwa.urdf", "lbr_iiwa_link_7").contains("joint_noise = [1, 1, 0.1, 1, 1, 1, 1]"));
    assert!(init_toml("real/panda.urdf", "panda_grasptarget").contains("joint_noise = [1, 1, 0.1, 1, 1, 1, 1]"));
    assert!(!init_toml("arm6.urdf", "arm6/tool0").contains("joint_noise"));
    let short = "schedule.epochs=50".to_string();
    for ((urdf, end), bar) in [
        (("real/kuka_iiwa.urdf", "lbr_iiwa_link_7"), 0.0055),
        (("real/panda.urdf", "panda_grasptarget"), 0.0065),
    ] {
        let (damped, tests) = init_arm_median(urdf, end, std::slice::from_ref(&short));
        let (full, _) = init_arm_median(urdf, end, &[short.clone(), "explore.joint_noise=[]".to_string()]);
        eprintln!(
            "{urdf} after 5 000 samples: {:.2} mm, every joint explored fully {:.2} mm",
            damped * 1e3,
            full * 1e3
        );
        assert!(damped < bar, "{urdf} after 5 000: median {damped} m, {tests:?}");
        assert!(damped < 0.9 * full, "{urdf}: damped {damped} m, full {full} m");
    }
}

/// A run destabilised on purpose: for 300 samples the camera reports the hand mirrored (x → −x, a
/// frame set up wrong), and the learner takes it in. The guard sees the goals' errors jump, goes
/// back to the estimate of the last healthy epoch and goes on at the same learning rate; without
/// recovery the same fault leaves the estimate folded for thousands of samples.
#[test]
fn a_destabilised_run_is_detected_and_recovers() {
    use goalbabble::eval::evaluate;
    use goalbabble::Outcome;
    let run_with = |recover: bool| {
        let p = prepared("planar10", &[format!("guard.recover={recover}")]);
        let model = p.config.body.model.clone();
        let mut b = p.babbler(1, 0, model.limits()).unwrap();
        let mut x = vec![0.0; 2];
        let mut after_fault = 0.0;
        while b.samples() < 8_000 {
            let q = b.next_command().to_vec();
            model.fk(&q, &mut x).unwrap();
            if (3_000..3_300).contains(&b.samples()) {
                x[0] = -x[0];
            }
            b.observe(Outcome::Observed(&x)).unwrap();
            if b.samples() == 4_000 {
                after_fault = evaluate(b.llm(), model.as_ref(), &p.train, None).rmse();
            }
        }
        let end = evaluate(b.llm(), model.as_ref(), &p.train, None).rmse();
        assert!(b.to_model().llm.offsets.iter().flatten().all(|v| v.is_finite()));
        (after_fault, end, b.collapses(), b.recoveries(), b.damping())
    };
    let (after, end, collapses, recoveries, rate) = run_with(true);
    let (after_plain, end_plain, seen, none, _) = run_with(false);
    eprintln!(
        "sensor fault: {:.1} / {:.1} mm after 4 000 / 8 000 samples with recovery ({collapses} collapses, {recoveries} recoveries), {:.1} / {:.1} mm without ({seen} detected)",
        after * 1e3,
        end * 1e3,
        after_plain * 1e3,
        end_plain * 1e3
    );
    assert!(collapses >= 1 && recoveries >= 1, "the fault went unseen");
    assert_eq!(rate, 1.0, "a recovery at an epoch's end keeps the learning rate");
    assert!(seen >= 1, "detected without recovery too");
    assert_eq!(none, 0);
    assert!(
        after < 0.1 * after_plain,
        "{after} m against {after_plain} m after the fault"
    );
    // Measured 5.6 mm against 26 mm at 8 000 samples (undisturbed: ~4 mm).
    assert!(
        end < 0.009 && end < 0.5 * end_plain,
        "{end} m against {end_plain} m at the end"
    );
}

/// A Rust robot loop gets the same defaults from the builder as the preset planar10 (and
/// `goalbabble init`) from the config: `GoalBabblerBuilder::recommended(size)`.
#[test]
fn the_builders_recommended_parameters_are_the_presets() {
    use goalbabble::GoalBabbler;
    let p = prepared("planar10", &[]);
    let cfg = &p.config;
    let limits = cfg.body.model.limits().clone();
    let from_config = p.babbler(1, 0, &limits).unwrap();
    let from_builder = GoalBabbler::builder(limits, p.homes[0].clone(), p.train.clone())
        .recommended(cfg.workspace.size())
        .plausible_distance(cfg.plausible_distance)
        .build()
        .unwrap();
    assert_eq!(cfg.scale, cfg.workspace.size());
    assert_eq!(from_builder.params(), from_config.params());
}
