//! Evaluation of an inverse estimate (docs/design.md §8): the reaching error `‖f(g(x*)) − x*‖` at each
//! target with the noise-free model `f`, and optionally as observed through Gaussian observation
//! noise; RMSE `sqrt(mean ‖·‖²)` in metres.

use rand_distr::{Distribution, Normal};

use crate::body::Kinematics;
use crate::distance;
use crate::goal::Targets;
use crate::learner::{EstimateScratch, GatherCache, InverseEstimate, Oarbf, OarbfScratch};
use crate::rng::Rng;

/// Per-target results of one evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// `‖f(q) − x*‖` per target, noise-free (m).
    pub errors: Vec<f64>,
    /// The same with observation noise added to `f(q)`, when the body is noisy.
    pub observed_errors: Option<Vec<f64>>,
    /// The postures `q = clip(g(x*))` the model gives, one per target.
    pub postures: Vec<Vec<f64>>,
    /// The noise-free positions `f(q)` reached, one per target.
    pub reached: Vec<Vec<f64>>,
}

/// `sqrt(mean e²)`; 0 for no errors.
pub fn rmse(errors: &[f64]) -> f64 {
    if errors.is_empty() {
        return 0.0;
    }
    (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()
}

impl Evaluation {
    /// Noise-free RMSE (m).
    pub fn rmse(&self) -> f64 {
        rmse(&self.errors)
    }

    /// RMSE as observed (m), when the body is noisy.
    pub fn observed_rmse(&self) -> Option<f64> {
        self.observed_errors.as_deref().map(rmse)
    }

    /// Largest noise-free error (m).
    pub fn max(&self) -> f64 {
        self.errors.iter().copied().fold(0.0, f64::max)
    }

    /// Targets missed by more than `threshold` metres (noise-free).
    pub fn missed(&self, threshold: f64) -> usize {
        self.errors.iter().filter(|e| **e > threshold).count()
    }
}

/// Evaluates an inverse estimate (the LLM, the memory) on every target with the noise-free model
/// `kin`; with `observation = Some((σ, rng))` also as observed through `N(0, σ²)` noise per
/// coordinate.
pub fn evaluate(
    estimate: &dyn InverseEstimate,
    kin: &dyn Kinematics,
    targets: &Targets,
    observation: Option<(f64, &mut Rng)>,
) -> Evaluation {
    evaluate_with(estimate, kin, targets, observation, None, true)
}

/// [`evaluate`] of the same `targets` again and again (a learning curve): the answers the
/// estimate can tell are unchanged since the last call come from `cache`
/// ([`InverseEstimate::predict_cached`]). The result is identical to [`evaluate`]'s.
pub fn evaluate_cached(
    estimate: &dyn InverseEstimate,
    kin: &dyn Kinematics,
    targets: &Targets,
    observation: Option<(f64, &mut Rng)>,
    cache: &mut GatherCache,
) -> Evaluation {
    evaluate_with(estimate, kin, targets, observation, Some(cache), true)
}

/// [`evaluate_cached`]'s errors alone, for a learning curve's validation after every epoch:
/// `postures` and `reached` stay empty, which spares two allocations per target. The errors are
/// identical to [`evaluate`]'s.
pub fn validate_cached(
    estimate: &dyn InverseEstimate,
    kin: &dyn Kinematics,
    targets: &Targets,
    observation: Option<(f64, &mut Rng)>,
    cache: &mut GatherCache,
) -> Evaluation {
    evaluate_with(estimate, kin, targets, observation, Some(cache), false)
}

fn evaluate_with(
    estimate: &dyn InverseEstimate,
    kin: &dyn Kinematics,
    targets: &Targets,
    observation: Option<(f64, &mut Rng)>,
    mut cache: Option<&mut GatherCache>,
    keep: bool,
) -> Evaluation {
    let (m, n) = (estimate.m(), estimate.n());
    let mut q = vec![0.0; m];
    let mut x = vec![0.0; n];
    let mut scratch = EstimateScratch::default();
    let mut errors = Vec::with_capacity(targets.len());
    let kept = if keep { targets.len() } else { 0 };
    let mut postures = Vec::with_capacity(kept);
    let mut reached = Vec::with_capacity(kept);
    let mut observed = observation.map(|(sigma, rng)| {
        (
            Normal::new(0.0, sigma.max(0.0)).ok(),
            rng,
            Vec::with_capacity(targets.len()),
        )
    });
    for (i, t) in targets.iter().enumerate() {
        match cache.as_deref_mut() {
            Some(c) => estimate.predict_cached(i, t, &mut q, &mut scratch, c),
            None => estimate.predict_into(t, &mut q, &mut scratch),
        }
        kin.limits().clip(&mut q);
        kin.fk_unchecked(&q, &mut x);
        let e = distance(&x, t);
        errors.push(e);
        if let Some((normal, rng, obs)) = observed.as_mut() {
            let d2: f64 = x
                .iter()
                .zip(t)
                .map(|(a, b)| {
                    let noisy = a + normal.as_ref().map_or(0.0, |nd| nd.sample(&mut **rng));
                    (noisy - b) * (noisy - b)
                })
                .sum();
            obs.push(d2.sqrt());
        }
        if keep {
            postures.push(q.clone());
            reached.push(x.clone());
        }
    }
    Evaluation {
        errors,
        observed_errors: observed.map(|(_, _, o)| o),
        postures,
        reached,
    }
}

/// The solution branch of a planar arm's posture: the sign of its curvature `Σ_{j≥2} q_j`
/// (docs/design.md §6: curvature up or down). Used as the consistency criterion of associative goal
/// babbling.
pub fn curvature_sign(q: &[f64]) -> f64 {
    q.iter().skip(1).sum::<f64>().signum()
}

/// How the solution branch of a posture is told, for the consistency of associative goal babbling.
#[derive(Debug, Clone, PartialEq)]
pub enum Branch {
    /// Planar arms: the sign of the curvature ([`curvature_sign`]); a query's branch is its start
    /// posture's.
    Curvature,
    /// Any arm: `solutions[t][k]` is the posture phase `k`'s own inverse estimate gave for target
    /// `t` at the end of that phase; a query started from phase `k`'s home is in its branch when
    /// its posture is nearer (joint space) to `solutions[t][k]` than to every other phase's.
    PhaseSolutions(Vec<Vec<Vec<f64>>>),
}

impl Branch {
    /// The branch of a query's start: phase `start`, posture `q_start`.
    pub fn of_start(&self, start: usize, q_start: &[f64]) -> i64 {
        match self {
            Branch::Curvature => curvature_sign(q_start) as i64,
            Branch::PhaseSolutions(_) => start as i64,
        }
    }

    /// For [`Branch::PhaseSolutions`]: the joint-space distances of `q` to phase `start`'s own
    /// solution for `target` and to the nearest other phase's, and how far apart those two
    /// solutions are. `None` for curvature.
    pub fn distances(&self, target: usize, start: usize, q: &[f64]) -> Option<[f64; 3]> {
        let Branch::PhaseSolutions(sol) = self else { return None };
        let s = sol.get(target)?;
        let own = s.get(start)?;
        let (mut other, mut apart) = (f64::INFINITY, f64::INFINITY);
        for (k, p) in s.iter().enumerate() {
            if k != start {
                other = other.min(distance(p, q));
                apart = apart.min(distance(p, own));
            }
        }
        Some([distance(own, q), other, apart])
    }

    /// The branch of posture `q` reached for target `target`, comparable with
    /// [`Branch::of_start`].
    pub fn of(&self, target: usize, q: &[f64]) -> i64 {
        match self {
            Branch::Curvature => curvature_sign(q) as i64,
            Branch::PhaseSolutions(sol) => {
                sol.get(target)
                    .into_iter()
                    .flatten()
                    .enumerate()
                    .map(|(k, s)| (k, distance(s, q)))
                    .fold(
                        (usize::MAX, f64::INFINITY),
                        |best, cur| if cur.1 < best.1 { cur } else { best },
                    )
                    .0 as i64
            }
        }
    }
}

/// Output-feedback queries of an OARBF from one start posture over a target set.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackEval {
    /// Index of the start posture (the phase whose home it is).
    pub start: usize,
    /// `‖f(q) − x*‖` per target (m), `q` the fixed point reached (clipped to the limits).
    pub errors: Vec<f64>,
    /// Whether `q` lies in the start posture's branch ([`Branch`]).
    pub consistent: Vec<bool>,
    /// Whether the query converged within its iteration cap.
    pub converged: Vec<bool>,
    /// Iterations per query.
    pub iterations: Vec<usize>,
    /// The network's residual at each answer ([`crate::learner::Feedback::residual`]).
    pub residuals: Vec<f64>,
    /// The postures reached.
    pub postures: Vec<Vec<f64>>,
    /// The errors as observed through Gaussian observation noise, for noisy bodies
    /// ([`FeedbackEval::observe`]).
    pub observed_errors: Option<Vec<f64>>,
    /// Per query, [`Branch::distances`]: to the own phase's solution, to the other's, and
    /// between the two (rad), where the criterion has them.
    pub distances: Vec<Option<[f64; 3]>>,
}

impl FeedbackEval {
    /// RMSE of the errors (m).
    pub fn rmse(&self) -> f64 {
        rmse(&self.errors)
    }

    /// Adds the errors as observed: `‖f(q) + N(0, σ²) − x*‖` per query, the noise from `rng`.
    pub fn observe(&mut self, kin: &dyn Kinematics, targets: &Targets, sigma: f64, rng: &mut Rng) {
        let Ok(noise) = Normal::new(0.0, sigma.max(0.0)) else {
            return;
        };
        let mut x = vec![0.0; kin.n()];
        let observed = self
            .postures
            .iter()
            .zip(targets.iter())
            .map(|(q, t)| {
                kin.fk_unchecked(q, &mut x);
                for v in x.iter_mut() {
                    *v += noise.sample(rng);
                }
                distance(&x, t)
            })
            .collect();
        self.observed_errors = Some(observed);
    }
}

/// Queries `net` for every target from start posture `start = (index, q_start)` (inverse
/// feedback, `tol`, `max_iter`), scores the postures with the noise-free model and judges their
/// branch by `criterion`.
pub fn evaluate_feedback(
    net: &Oarbf,
    kin: &dyn Kinematics,
    targets: &Targets,
    (start, q_start): (usize, &[f64]),
    criterion: &Branch,
    tol: f64,
    max_iter: usize,
) -> FeedbackEval {
    let branch = criterion.of_start(start, q_start);
    let mut x = vec![0.0; kin.n()];
    let mut ev = FeedbackEval {
        start,
        errors: vec![],
        consistent: vec![],
        converged: vec![],
        iterations: vec![],
        residuals: vec![],
        postures: vec![],
        observed_errors: None,
        distances: vec![],
    };
    let mut scratch = OarbfScratch::default();
    for (i, t) in targets.iter().enumerate() {
        let fb = net.inverse(t, q_start, tol, max_iter, &mut scratch);
        let mut q = fb.value;
        kin.limits().clip(&mut q);
        kin.fk_unchecked(&q, &mut x);
        ev.errors.push(distance(&x, t));
        ev.consistent.push(criterion.of(i, &q) == branch);
        ev.distances.push(criterion.distances(i, start, &q));
        ev.converged.push(fb.converged);
        ev.iterations.push(fb.iterations);
        ev.residuals.push(fb.residual);
        ev.postures.push(q);
    }
    ev
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, PlanarArm};
    use crate::learner::{Llm, LlmParams};

    #[test]
    fn errors_of_a_constant_model() {
        // g ≡ (0, 0) on a stretched 2R arm reaches (1, 0) for every target.
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-1.0; 2], vec![1.0; 2]).unwrap(),
        )
        .unwrap();
        let llm = Llm::new(
            LlmParams {
                eta: 0.1,
                radius: 0.1,
                width: 0.1,
                cutoff: 4.0,
                ..LlmParams::default()
            },
            &[1.0, 0.0],
            &[0.0, 0.0],
        )
        .unwrap();
        let targets = Targets::new(2, &[vec![1.0, 0.0], vec![0.0, 1.0], vec![0.7, 0.4]]).unwrap();
        let ev = evaluate(&llm, &arm, &targets, None);
        assert!(ev.errors[0] < 1e-15);
        assert!((ev.errors[1] - 2f64.sqrt()).abs() < 1e-12);
        assert!((ev.errors[2] - 0.5).abs() < 1e-12);
        let want = ((2.0 + 0.25) / 3.0f64).sqrt();
        assert!((ev.rmse() - want).abs() < 1e-12);
        assert_eq!(ev.missed(0.01), 2);
        assert!(ev.observed_rmse().is_none());
        let mut rng = crate::rng::stream(0, 0, crate::rng::Stream::Evaluation);
        let noisy = evaluate(&llm, &arm, &targets, Some((0.01, &mut rng)));
        assert!(noisy.observed_errors.as_ref().unwrap()[0] > 0.0);
        assert_eq!(noisy.errors, ev.errors);
    }

    #[test]
    fn a_cached_evaluation_is_the_fresh_one_epoch_after_epoch() {
        use rand::Rng as _;
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-2.0; 2], vec![2.0; 2]).unwrap(),
        )
        .unwrap();
        let params = LlmParams {
            eta: 0.3,
            radius: 0.15,
            width: 0.15,
            cutoff: 4.0,
            ..LlmParams::default()
        };
        let mut llm = Llm::new(params, &[0.5, 0.5], &[0.5, 1.0]).unwrap();
        let mut r = crate::rng::stream(3, 0, crate::rng::Stream::Targets);
        let targets: Vec<Vec<f64>> = (0..30)
            .map(|_| vec![r.random_range(0.2..0.8), r.random_range(0.2..0.8)])
            .collect();
        let targets = Targets::new(2, &targets).unwrap();
        let mut cache = GatherCache::new();
        let (mut a, mut b) = (
            crate::rng::stream(1, 0, crate::rng::Stream::Evaluation),
            crate::rng::stream(1, 0, crate::rng::Stream::Evaluation),
        );
        let mut x = vec![0.0; 2];
        for _ in 0..20 {
            for _ in 0..50 {
                let q = [r.random_range(0.0..1.5), r.random_range(0.0..1.5)];
                arm.fk_unchecked(&q, &mut x);
                llm.learn(&x, &q, 1.0, true).unwrap();
            }
            let fresh = evaluate(&llm, &arm, &targets, Some((0.01, &mut a)));
            let cached = evaluate_cached(&llm, &arm, &targets, Some((0.01, &mut b)), &mut cache);
            assert_eq!(cached, fresh);
        }
        let (reused, gathered) = cache.counts();
        assert!(reused > 0 && gathered >= 30, "{reused} / {gathered}");
    }

    #[test]
    fn phase_solutions_judge_by_the_nearer_phase_posture() {
        // Target 0: phase 0 gave (0, 0), phase 1 gave (1, 1).
        let b = Branch::PhaseSolutions(vec![vec![vec![0.0, 0.0], vec![1.0, 1.0]]]);
        assert_eq!(b.of_start(1, &[5.0, 5.0]), 1);
        assert_eq!(b.of(0, &[0.2, 0.1]), 0);
        assert_eq!(b.of(0, &[0.8, 0.7]), 1);
        // A posture midway but nearer phase 1's.
        assert_eq!(b.of(0, &[0.55, 0.5]), 1);
        let c = Branch::Curvature;
        assert_eq!(c.of_start(3, &[0.0, 0.5, -0.1]), 1);
        assert_eq!(c.of(0, &[0.0, -0.5, 0.1]), -1);
    }
}
