//! Numerical inverse kinematics on a known [`Kinematics`] model: damped least squares with the
//! model's Jacobian ([`Kinematics::jacobian_unchecked`]), from several starts. Used only to decide whether a generated target
//! is reachable (docs/design.md §8: "keeping only reachable ones"), never by the learner.

use nalgebra::{DMatrix, DVector};
use rand::Rng as _;

use super::Kinematics;
use crate::distance;
use crate::rng::Rng;

/// Settings of the reachability search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachSearch {
    /// A target counts as reached when the hand is closer than this (m).
    pub tolerance: f64,
    /// Number of starts: the middle of the joint ranges, then uniform random postures.
    pub starts: usize,
    /// Damped-least-squares iterations per start.
    pub iterations: usize,
}

impl Default for ReachSearch {
    fn default() -> Self {
        Self {
            tolerance: 1e-4,
            starts: 12,
            iterations: 150,
        }
    }
}

/// A posture within the limits that reaches `target` to `search.tolerance`, if one is found.
pub fn solve(kin: &dyn Kinematics, target: &[f64], search: &ReachSearch, rng: &mut Rng) -> Option<Vec<f64>> {
    let limits = kin.limits();
    for start in 0..search.starts {
        let q: Vec<f64> = if start == 0 {
            limits.mid()
        } else {
            (0..kin.m())
                .map(|j| rng.random_range(limits.min()[j]..limits.max()[j]))
                .collect()
        };
        if let Some(q) = solve_from(kin, target, q, search) {
            return Some(q);
        }
    }
    None
}

/// Damped least squares from the posture `q` alone (`search.starts` unused): the solution it
/// converges to, within the limits, if it reaches `target` to `search.tolerance`. Different
/// starts find different solutions of a redundant arm (`goalbabble init --agb`'s second home).
pub fn solve_from(kin: &dyn Kinematics, target: &[f64], mut q: Vec<f64>, search: &ReachSearch) -> Option<Vec<f64>> {
    let (m, n) = (kin.m(), kin.n());
    let limits = kin.limits();
    let mut x = vec![0.0; n];
    let mut xp = vec![0.0; n];
    let mut jac = DMatrix::<f64>::zeros(n, m);
    limits.clip(&mut q);
    let mut lambda = 0.05;
    kin.fk_unchecked(&q, &mut x);
    let mut err = distance(&x, target);
    for _ in 0..search.iterations {
        if err < search.tolerance {
            return Some(q);
        }
        kin.jacobian_unchecked(&q, &x, &mut jac);
        let e = DVector::from_iterator(n, target.iter().zip(&x).map(|(t, v)| t - v));
        let jjt = &jac * jac.transpose() + DMatrix::identity(n, n) * (lambda * lambda);
        let Some(y) = jjt.lu().solve(&e) else { break };
        let dq = jac.transpose() * y;
        let mut trial = q.clone();
        for (t, d) in trial.iter_mut().zip(dq.iter()) {
            *t += d;
        }
        limits.clip(&mut trial);
        kin.fk_unchecked(&trial, &mut xp);
        let trial_err = distance(&xp, target);
        if trial_err < err {
            q = trial;
            x.copy_from_slice(&xp);
            err = trial_err;
            lambda = (lambda * 0.5).max(1e-4);
        } else {
            lambda *= 4.0;
            if lambda > 10.0 {
                break;
            }
        }
    }
    (err < search.tolerance).then_some(q)
}

/// The manipulability `sqrt(det(J Jᵀ))` of the arm at `q` (the model's Jacobian): 0 at a
/// singular posture, larger where small joint motions move the hand in every direction.
pub fn manipulability(kin: &dyn Kinematics, q: &[f64]) -> f64 {
    let jac = jacobian(kin, q);
    (&jac * jac.transpose()).determinant().max(0.0).sqrt()
}

/// The model's Jacobian `∂x/∂q` (`n × m`) at `q`, without checks (`q.len() == m`).
pub fn jacobian(kin: &dyn Kinematics, q: &[f64]) -> DMatrix<f64> {
    let mut x = vec![0.0; kin.n()];
    let mut jac = DMatrix::<f64>::zeros(kin.n(), kin.m());
    kin.fk_unchecked(q, &mut x);
    kin.jacobian_unchecked(q, &x, &mut jac);
    jac
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, PlanarArm};
    use crate::rng::{stream, Stream};

    #[test]
    fn finds_reachable_and_rejects_unreachable_targets() {
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-3.0; 2], vec![3.0; 2]).unwrap(),
        )
        .unwrap();
        let mut rng = stream(0, 0, Stream::Targets);
        let s = ReachSearch::default();
        let q = solve(&arm, &[0.3, 0.6], &s, &mut rng).expect("reachable");
        let mut x = [0.0; 2];
        arm.fk_unchecked(&q, &mut x);
        assert!(distance(&x, &[0.3, 0.6]) < 1e-4);
        assert!(solve(&arm, &[1.2, 0.0], &s, &mut rng).is_none());
    }
}
