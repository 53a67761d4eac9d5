//! Tests of the LLM: fitting, insertion, the Jacobian, the gradient step, model files, bad input.

use super::*;
use rand::Rng as _;

fn params(eta: f64, r: f64) -> LlmParams {
    LlmParams {
        eta,
        radius: r,
        width: r,
        cutoff: 4.0,
        ..LlmParams::default()
    }
}

fn rng() -> crate::rng::Rng {
    crate::rng::stream(42, 0, crate::rng::Stream::Targets)
}

#[test]
fn starts_at_the_home_posture() {
    let llm = Llm::new(params(0.5, 0.1), &[0.2, 0.3], &[1.0, -1.0, 0.5]).unwrap();
    assert_eq!(llm.prototypes(), 1);
    for x in [[0.2, 0.3], [5.0, -3.0], [0.0, 0.0]] {
        assert_eq!(llm.query(&x).unwrap(), vec![1.0, -1.0, 0.5]);
    }
}

/// The linear map `q = A x + b` (A 3×2) of the fitting tests.
fn linear(x: &[f64]) -> Vec<f64> {
    vec![0.5 * x[0] - 0.2 * x[1] + 0.1, 1.5 * x[1] - 0.3, -x[0] + 0.7 * x[1]]
}

/// `samples` samples of [`linear`] uniform in [−1, 1]² learned, each joint value with Gaussian
/// noise of std `noise` (none drawn at 0), then the RMSE against the noise-free map over 400
/// points in [−0.9, 0.9]², all drawn from `r`.
fn learn_linear_then_rmse(llm: &mut Llm, samples: usize, noise: f64, r: &mut crate::rng::Rng) -> f64 {
    use rand_distr::{Distribution, Normal};
    let normal = Normal::new(0.0, noise.max(f64::MIN_POSITIVE)).unwrap();
    for _ in 0..samples {
        let x = [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)];
        let mut q = linear(&x);
        if noise > 0.0 {
            q.iter_mut().for_each(|v| *v += normal.sample(r));
        }
        llm.learn(&x, &q, 1.0, true).unwrap();
    }
    let mut se = 0.0;
    for _ in 0..400 {
        let x = [r.random_range(-0.9..0.9), r.random_range(-0.9..0.9)];
        let g = llm.query(&x).unwrap();
        se += g.iter().zip(linear(&x)).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    (se / 400.0).sqrt()
}

/// The curved map `(sin x₀, x₀ x₁)` of the save-and-restore tests.
fn curve(x: &[f64]) -> Vec<f64> {
    vec![x[0].sin(), x[1] * x[0]]
}

/// An LLM with `fit` (η = 0.5, r = 0.2) that has learned `samples` samples of weight 0.7 of
/// [`curve`], uniform in [−1, 1]², for the save-and-restore tests.
fn learned_curve(fit: LlmFit, samples: usize) -> Llm {
    let p = LlmParams {
        fit,
        ..params(0.5, 0.2)
    };
    let mut llm = Llm::new(p, &[0.0, 0.0], &curve(&[0.0, 0.0])).unwrap();
    let mut r = rng();
    for _ in 0..samples {
        let x = [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)];
        llm.learn(&x, &curve(&x), 0.7, true).unwrap();
    }
    llm
}

#[test]
fn fits_a_linear_map() {
    // Every local model can represent the linear map exactly, so the error must shrink towards
    // zero (slowly: overlapping kernels make the problem ill-conditioned).
    let mut llm = Llm::new(params(0.5, 0.25), &[0.0, 0.0], &linear(&[0.0, 0.0])).unwrap();
    let mut r = rng();
    let early = learn_linear_then_rmse(&mut llm, 5_000, 0.0, &mut r);
    let late = learn_linear_then_rmse(&mut llm, 45_000, 0.0, &mut r);
    // The outputs span about ±2; g ≡ q_home would be off by ~1.
    assert!(late < 1e-2, "rmse {late}");
    assert!(late < 0.5 * early, "rmse {early} → {late}");
    assert!(llm.prototypes() > 10);
}

#[test]
fn fits_a_smooth_nonlinear_map() {
    let f = |x: &[f64]| vec![(2.0 * x[0]).sin() * x[1], (x[0] * x[0] + x[1]).cos()];
    let mut llm = Llm::new(params(0.7, 0.15), &[0.0, 0.0], &f(&[0.0, 0.0])).unwrap();
    let mut r = rng();
    for _ in 0..60_000 {
        let x = [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)];
        llm.learn(&x, &f(&x), 1.0, true).unwrap();
    }
    let mut se = 0.0;
    let k = 400;
    for _ in 0..k {
        let x = [r.random_range(-0.9..0.9), r.random_range(-0.9..0.9)];
        let g = llm.query(&x).unwrap();
        se += g.iter().zip(f(&x)).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
    }
    let rmse = (se / k as f64).sqrt();
    // The output range is about ±1; a constant fit would be off by ~0.6.
    assert!(rmse < 0.02, "rmse {rmse}");
}

/// A model with a few random prototypes and maps, for the exactness tests.
fn random_llm() -> Llm {
    let mut llm = Llm::new(params(0.3, 0.2), &[0.0, 0.0], &[0.1, 0.2, 0.3]).unwrap();
    let mut r = rng();
    for _ in 0..3000 {
        let x: [f64; 2] = [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)];
        let q = [
            x[0].sin() + r.random_range(-0.1..0.1),
            x[1] * x[0],
            r.random_range(-1.0..1.0),
        ];
        llm.learn(&x, &q, r.random_range(0.0..1.0), true).unwrap();
    }
    llm
}

#[test]
fn inserting_a_prototype_leaves_g_unchanged_there() {
    let mut llm = random_llm();
    let mut r = rng();
    let mut checked = 0;
    for _ in 0..50 {
        let x = [r.random_range(-1.5..1.5), r.random_range(-1.5..1.5)];
        let before = llm.query(&x).unwrap();
        let k = llm.prototypes();
        // Weight 0: growth only, no gradient step.
        if llm.learn(&x, &[0.0; 3], 0.0, true).unwrap() {
            assert_eq!(llm.prototypes(), k + 1);
            let after = llm.query(&x).unwrap();
            for (a, b) in before.iter().zip(&after) {
                assert!((a - b).abs() < 1e-9, "{before:?} vs {after:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 5, "only {checked} insertions exercised");
}

#[test]
fn jacobian_matches_finite_differences() {
    let llm = random_llm();
    let mut r = rng();
    let h = 1e-6;
    for _ in 0..20 {
        let x = [r.random_range(-0.8..0.8), r.random_range(-0.8..0.8)];
        let jac = llm.jacobian(&x).unwrap();
        for c in 0..2 {
            let mut xp = x;
            let mut xm = x;
            xp[c] += h;
            xm[c] -= h;
            let (gp, gm) = (llm.query(&xp).unwrap(), llm.query(&xm).unwrap());
            for row in 0..3 {
                let fd = (gp[row] - gm[row]) / (2.0 * h);
                let an = jac[c * 3 + row];
                assert!(
                    (fd - an).abs() < 1e-5 * (1.0 + an.abs()),
                    "J[{row},{c}] fd {fd} vs {an}"
                );
            }
        }
    }
}

#[test]
fn gradient_step_matches_the_formula() {
    // Two prototypes far apart in width units: check o_k and W_k after one step by hand.
    let p = LlmParams {
        eta: 0.5,
        radius: 1.0,
        width: 1.0,
        cutoff: 4.0,
        ..LlmParams::default()
    };
    let mut llm = Llm::new(p, &[0.0], &[1.0]).unwrap();
    // Second prototype at x = 2 (farther than r): o = g(2) = 1, W = J_g(2) = 0.
    assert!(llm.learn(&[2.0], &[1.0], 0.0, true).unwrap());
    let x = 0.5;
    let b0 = (-(x * x) / 2.0f64).exp();
    let b1 = (-((x - 2.0) * (x - 2.0)) / 2.0f64).exp();
    let (p0, p1) = (b0 / (b0 + b1), b1 / (b0 + b1));
    let w = 0.8;
    llm.learn(&[x], &[3.0], w, false).unwrap();
    let e = 3.0 - 1.0;
    assert!((llm.offset(0)[0] - (1.0 + 0.5 * w * p0 * e)).abs() < 1e-12);
    assert!((llm.offset(1)[0] - (1.0 + 0.5 * w * p1 * e)).abs() < 1e-12);
    assert!((llm.map(0)[0] - 0.5 * w * p0 * e * x).abs() < 1e-12);
    assert!((llm.map(1)[0] - 0.5 * w * p1 * e * (x - 2.0)).abs() < 1e-12);
}

#[test]
fn model_round_trips_and_rejects_bad_files() {
    let llm = random_llm();
    let model = llm.to_model();
    let json = serde_json::to_string(&model).unwrap();
    let back = Llm::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
    for x in [[0.1, 0.2], [-0.7, 0.4]] {
        assert_eq!(llm.query(&x).unwrap(), back.query(&x).unwrap());
    }
    let mut bad = model.clone();
    bad.version = 99;
    assert!(Llm::from_model(&bad).unwrap_err().to_string().contains("version 99"));
    let mut bad = model.clone();
    bad.maps[3].pop();
    assert!(Llm::from_model(&bad)
        .unwrap_err()
        .to_string()
        .contains("model map should have 6 values, but has 5"));
}

#[test]
fn rejects_bad_input_without_changing_the_model() {
    let mut llm = random_llm();
    let before = llm.to_model();
    assert!(llm.learn(&[f64::NAN, 0.0], &[0.0; 3], 1.0, true).is_err());
    assert!(llm.learn(&[0.0], &[0.0; 3], 1.0, true).is_err());
    assert!(llm.learn(&[0.0, 0.0], &[0.0; 3], f64::INFINITY, true).is_err());
    assert_eq!(before, llm.to_model());
    assert!(LlmParams {
        eta: 0.1,
        radius: -0.1,
        width: 0.1,
        cutoff: 4.0,
        ..LlmParams::default()
    }
    .check()
    .unwrap_err()
    .to_string()
    .contains("llm.radius should be finite and > 0, but is -0.1"));
}

#[test]
fn the_rls_fit_learns_a_linear_map_with_less_error_than_the_gradient_step() {
    // The linear map of `fits_a_linear_map`: on the same samples the RLS fit is about twice as
    // close as the gradient step (η = 0.5), early and late.
    let rmse = |fit: LlmFit, samples: usize| {
        let p = LlmParams {
            fit,
            ..params(0.5, 0.25)
        };
        let mut llm = Llm::new(p, &[0.0, 0.0], &linear(&[0.0, 0.0])).unwrap();
        learn_linear_then_rmse(&mut llm, samples, 0.0, &mut rng())
    };
    // Measured: 0.052 against 0.106 after 300 samples, 0.015 against 0.025 after 3 000.
    for (samples, most) in [(300, 0.08), (3000, 0.02)] {
        let (rls, gradient) = (rmse(LlmFit::Rls, samples), rmse(LlmFit::Gradient, samples));
        assert!(
            rls < most && rls < 0.7 * gradient,
            "{samples}: rls {rls}, gradient {gradient}"
        );
    }
}

#[test]
fn the_rls_state_is_saved_and_restored_and_bad_state_refused() {
    let mut llm = learned_curve(LlmFit::Rls, 200);
    let f = curve;
    let (cov, seen) = llm.fit_state(0).unwrap();
    assert!(seen > 1.0 && cov[0] < RLS_PRIOR, "seen {seen}, P00 {}", cov[0]);
    let model = llm.to_model();
    assert_eq!(model.covs.len(), llm.prototypes());
    let json = serde_json::to_string(&model).unwrap();
    let mut back = Llm::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
    // The restored LLM learns the next sample exactly as the original.
    let x = [0.3, -0.4];
    llm.learn(&x, &f(&x), 1.0, true).unwrap();
    back.learn(&x, &f(&x), 1.0, true).unwrap();
    assert_eq!(llm.to_model(), back.to_model());
    // The gradient step keeps no RLS state and saves none.
    let plain = Llm::new(params(0.5, 0.2), &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    assert!(plain.fit_state(0).is_none());
    assert!(!serde_json::to_string(&plain.to_model()).unwrap().contains("covs"));
    // Covariances for the wrong number of prototypes, non-finite ones, or for the gradient step.
    let mut bad = model.clone();
    bad.covs.pop();
    assert!(Llm::from_model(&bad).unwrap_err().to_string().contains("covariances"));
    let mut bad = model.clone();
    bad.covs[0][1] = f64::NAN;
    assert!(matches!(Llm::from_model(&bad), Err(LlmError::NonFinite { .. })));
    let mut bad = model.clone();
    bad.seen[0] = -1.0;
    assert!(matches!(Llm::from_model(&bad), Err(LlmError::NonFinite { .. })));
    let mut bad = model;
    bad.params.fit = LlmFit::Gradient;
    assert!(Llm::from_model(&bad)
        .unwrap_err()
        .to_string()
        .contains("only kept with fit"));
}

/// `g` at each target through the cache, and as a fresh query gives it.
fn cached_and_fresh(llm: &Llm, targets: &[[f64; 2]], cache: &mut GatherCache) -> (Vec<f64>, Vec<f64>) {
    let (mut cached, mut fresh) = (Vec::new(), Vec::new());
    let mut s = LlmScratch::default();
    let mut q = vec![0.0; llm.m()];
    for (t, x) in targets.iter().enumerate() {
        llm.predict_cached(t, x, &mut q, cache);
        cached.extend_from_slice(&q);
        llm.predict_unchecked(x, &mut q, &mut s);
        fresh.extend_from_slice(&q);
    }
    (cached, fresh)
}

#[test]
fn cached_gathers_give_the_fresh_answers_while_learning_grows_and_after_a_restore() {
    for fit in [LlmFit::Gradient, LlmFit::Rls, LlmFit::Annealed] {
        let mut llm = Llm::new(
            LlmParams {
                fit,
                ..params(0.3, 0.2)
            },
            &[0.0, 0.0],
            &[0.1, 0.2, 0.3],
        )
        .unwrap();
        let mut r = rng();
        // Targets inside the learned region and one far outside it (answered by the nearest
        // prototype alone, never kept).
        let mut targets: Vec<[f64; 2]> = (0..40)
            .map(|_| [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)])
            .collect();
        targets.push([9.0, 9.0]);
        let mut cache = GatherCache::new();
        let mut snapshot = None;
        for epoch in 0..30 {
            // Learning concentrated in one corner for a while, then everywhere: gathers elsewhere
            // stay valid, and new prototypes near a target must renew its gather.
            let span = if epoch < 10 { 0.3 } else { 1.0 };
            for _ in 0..100 {
                let x: [f64; 2] = [r.random_range(-1.0..-1.0 + span), r.random_range(-1.0..-1.0 + span)];
                let q = [x[0].sin(), x[1] * x[0], x[0] - x[1]];
                llm.learn(&x, &q, r.random_range(0.0..1.0), true).unwrap();
            }
            let (cached, fresh) = cached_and_fresh(&llm, &targets, &mut cache);
            assert_eq!(cached, fresh, "{fit:?}, epoch {epoch}");
            if epoch == 15 {
                snapshot = Some(llm.clone());
            }
        }
        let (reused, gathered) = cache.counts();
        assert!(
            reused > gathered && gathered > targets.len() as u64,
            "{fit:?}: {reused} / {gathered}"
        );
        // A restored earlier value of the model that has grown on elsewhere, to as many prototypes,
        // is not answered from the gathers of the model it was copied from.
        let mut restored = snapshot.unwrap();
        while restored.prototypes() < llm.prototypes() {
            let x: [f64; 2] = [r.random_range(0.0..1.0), r.random_range(-1.0..1.0)];
            restored.learn(&x, &[x[1], x[0], 0.0], 1.0, true).unwrap();
        }
        let (cached, fresh) = cached_and_fresh(&restored, &targets, &mut cache);
        assert_eq!(cached, fresh, "{fit:?}, restored");
    }
}

#[test]
fn the_annealed_step_slows_as_a_prototype_learns_and_settles_on_noisy_samples() {
    let with = |fit: LlmFit| LlmParams {
        fit,
        ..params(0.5, 0.25)
    };
    // A fresh prototype's first step is the gradient step's times A₀ / (A₀ + w ψ); here one
    // prototype, ψ = 1, w = 1. The sample is at the centre, so the map does not move.
    let p = |fit: LlmFit| LlmParams { eta: 0.5, ..with(fit) };
    let (mut g, mut a) = (
        Llm::new(p(LlmFit::Gradient), &[0.0, 0.0], &[0.0; 3]).unwrap(),
        Llm::new(p(LlmFit::Annealed), &[0.0, 0.0], &[0.0; 3]).unwrap(),
    );
    let q = [0.4, -0.2, 0.1];
    g.learn(&[0.0, 0.0], &q, 1.0, true).unwrap();
    a.learn(&[0.0, 0.0], &q, 1.0, true).unwrap();
    let f = ANNEAL_FADE / (ANNEAL_FADE + 1.0);
    for (og, oa) in g.to_model().offsets[0].iter().zip(&a.to_model().offsets[0]) {
        assert!((oa - f * og).abs() < 1e-15, "{oa} against {f} × {og}");
    }
    assert_eq!(a.to_model().seen, vec![1.0], "the sample's weight is counted");
    // A seasoned prototype steps at the floor's rate.
    for _ in 0..10_000 {
        a.learn(&[0.0, 0.0], &q, 1.0, true).unwrap();
    }
    assert_eq!(anneal(a.to_model().seen[0]), ANNEAL_FLOOR);
    // On noisy samples the gradient step keeps following the noise; the annealed one averages it.
    let rmse = |fit: LlmFit, samples: usize| {
        let mut llm = Llm::new(with(fit), &[0.0, 0.0], &linear(&[0.0, 0.0])).unwrap();
        learn_linear_then_rmse(&mut llm, samples, 0.1, &mut rng())
    };
    let (annealed, gradient) = (rmse(LlmFit::Annealed, 20_000), rmse(LlmFit::Gradient, 20_000));
    // Measured: 0.021 against 0.047.
    assert!(annealed < 0.7 * gradient, "annealed {annealed}, gradient {gradient}");
}

#[test]
fn the_annealed_step_s_seen_weights_are_saved_and_restored_and_bad_ones_refused() {
    let mut llm = learned_curve(LlmFit::Annealed, 300);
    let f = curve;
    let model = llm.to_model();
    assert_eq!(model.seen.len(), llm.prototypes());
    assert!(model.covs.is_empty() && model.seen.iter().all(|&a| a >= 0.0));
    // The normalised weights ψ_k of a sample sum to 1: the seen weights add up to the samples'.
    let total: f64 = model.seen.iter().sum();
    assert!((total - 300.0 * 0.7).abs() < 1e-9, "{total}");
    let json = serde_json::to_string(&model).unwrap();
    let mut back = Llm::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
    let x = [0.3, -0.4];
    llm.learn(&x, &f(&x), 1.0, true).unwrap();
    back.learn(&x, &f(&x), 1.0, true).unwrap();
    assert_eq!(llm.to_model(), back.to_model(), "restored, it learns as the original");
    let mut bad = model.clone();
    bad.seen.pop();
    assert!(Llm::from_model(&bad).unwrap_err().to_string().contains("seen weights"));
    let mut bad = model.clone();
    bad.seen[0] = f64::INFINITY;
    assert!(matches!(Llm::from_model(&bad), Err(LlmError::NonFinite { .. })));
    let mut bad = model.clone();
    bad.covs = vec![vec![1.0; 9]; bad.seen.len()];
    assert!(Llm::from_model(&bad).unwrap_err().to_string().contains("no covariance"));
    let mut bad = model;
    bad.params.fit = LlmFit::Gradient;
    assert!(Llm::from_model(&bad)
        .unwrap_err()
        .to_string()
        .contains("only kept with fit"));
}

#[test]
fn a_model_saved_without_its_fit_state_starts_it_afresh_and_saves_it_whole() {
    for fit in [LlmFit::Annealed, LlmFit::Rls] {
        let llm = learned_curve(fit, 200);
        let mut model = llm.to_model();
        model.covs.clear();
        model.seen.clear();
        let back = Llm::from_model(&model).unwrap();
        let saved = back.to_model();
        assert_eq!(
            saved.seen,
            vec![0.0; llm.prototypes()],
            "{fit:?}: every prototype starts unseen"
        );
        let covs = if fit == LlmFit::Rls { llm.prototypes() } else { 0 };
        assert_eq!(saved.covs.len(), covs, "{fit:?}");
        let again = Llm::from_model(&saved).expect("the saved model reads back");
        assert_eq!(again.to_model(), saved, "{fit:?}");
    }
}

/// A prototype whose RLS covariance has lost its positive definiteness (`uᵀ P u ≤ 0`: many
/// replays of one posture's samples with the forgetting held off) restarts it from its prior and
/// learns on, instead of stepping away from the sample.
#[test]
fn an_rls_prototype_whose_covariance_is_no_longer_positive_definite_restarts_it() {
    let p = LlmParams {
        fit: LlmFit::Rls,
        ..params(0.5, 0.2)
    };
    let x0 = [0.3, -0.2];
    let mut llm = Llm::new(p, &x0, &[0.0, 0.0]).unwrap();
    let prior: Vec<f64> = llm.fit_state(0).unwrap().0.to_vec();
    llm.covs.iter_mut().for_each(|v| *v = -*v);
    let want = curve(&x0);
    llm.learn(&x0, &want, 1.0, false).unwrap();
    let (cov, _) = llm.fit_state(0).unwrap();
    assert!(
        (0..3).all(|i| cov[i * 3 + i] > 0.0 && cov[i * 3 + i] <= prior[i * 3 + i]),
        "{cov:?}"
    );
    let g = llm.query(&x0).unwrap();
    // From the prior, one sample of weight 1 moves the offset 3/4 of the way (p₀ = 3).
    for (gi, wi) in g.iter().zip(&want) {
        assert!((gi - 0.75 * wi).abs() < 1e-9, "{g:?} against {want:?}");
    }
}

/// `refine_after = t₀`: `r` and `s` stay until `t₀` samples learned with growth, then shrink as
/// `(t₀ / t)^0.2`; replays (no growth) do not count; prototypes then fill in between the first
/// ones; a saved model keeps the count, so it answers as before and refines on from there.
#[test]
fn refinement_shrinks_the_radius_after_its_samples_and_survives_a_saved_model() {
    let p = LlmParams {
        fit: LlmFit::Rls,
        refine_after: Some(100),
        ..params(0.5, 0.2)
    };
    assert_eq!(p.resolution(100), 1.0);
    assert!((p.resolution(3200) - 0.5).abs() < 1e-12, "(1/32)^0.2 = 1/2");
    let e = LlmParams {
        refine_after: Some(0),
        ..p
    }
    .check()
    .unwrap_err()
    .to_string();
    assert_eq!(e, "llm.refine_after should be > 0 samples, but is 0");

    let mut r = rng();
    let sample = |r: &mut crate::rng::Rng| {
        let x = [r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)];
        (x, curve(&x))
    };
    let mut fixed = Llm::new(
        LlmParams {
            refine_after: None,
            ..p
        },
        &[0.0, 0.0],
        &[0.0, 0.0],
    )
    .unwrap();
    let mut llm = Llm::new(p, &[0.0, 0.0], &[0.0, 0.0]).unwrap();
    for _ in 0..100 {
        let (x, q) = sample(&mut r);
        fixed.learn(&x, &q, 1.0, true).unwrap();
        llm.learn(&x, &q, 1.0, true).unwrap();
        llm.learn(&x, &q, 1.0, false).unwrap();
    }
    assert_eq!(llm.learned(), 100);
    assert_eq!((llm.radius(), llm.width()), (0.2, 0.2));
    assert_eq!(llm.to_model().maps.len(), fixed.to_model().maps.len());
    for _ in 0..3100 {
        let (x, q) = sample(&mut r);
        fixed.learn(&x, &q, 1.0, true).unwrap();
        llm.learn(&x, &q, 1.0, true).unwrap();
    }
    assert!((llm.radius() - 0.1).abs() < 1e-12 && (llm.width() - 0.1).abs() < 1e-12);
    // Twice as fine in 2-D: about four times the prototypes, and a better fit.
    assert!(
        llm.prototypes() > 3 * fixed.prototypes(),
        "{} against {}",
        llm.prototypes(),
        fixed.prototypes()
    );
    let rmse = |l: &Llm| {
        let mut r = crate::rng::stream(7, 0, crate::rng::Stream::Targets);
        let e: f64 = (0..200)
            .map(|_| {
                let (x, q) = sample(&mut r);
                crate::distance(&l.query(&x).unwrap(), &q).powi(2)
            })
            .sum();
        (e / 200.0).sqrt()
    };
    assert!(
        rmse(&llm) < 0.8 * rmse(&fixed),
        "{} against {}",
        rmse(&llm),
        rmse(&fixed)
    );
    let saved = llm.to_model();
    assert_eq!(saved.learned, 3200);
    let mut again = Llm::from_model(&saved).unwrap();
    assert_eq!(again.to_model(), saved);
    for x in [[0.3, -0.4], [-0.7, 0.1]] {
        assert_eq!(again.query(&x).unwrap(), llm.query(&x).unwrap());
    }
    let (x, q) = sample(&mut r);
    again.learn(&x, &q, 1.0, true).unwrap();
    llm.learn(&x, &q, 1.0, true).unwrap();
    assert_eq!(again.to_model(), llm.to_model());
}
