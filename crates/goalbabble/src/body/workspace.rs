//! What an arm can reach, estimated from its model: the box of its hand positions over random
//! postures within the limits, and its reach (the farthest hand position from the root frame's
//! origin). Used to check that targets are in the arm's units and range, and to derive a target
//! region for a new arm; never by the learner.

use rand::Rng as _;

use super::Kinematics;
use crate::rng::Rng;

/// The estimated workspace of an arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Workspace {
    /// Lower corner of the box of the hand positions seen (m).
    pub lo: Vec<f64>,
    /// Upper corner.
    pub hi: Vec<f64>,
    /// The largest distance of a hand position from the origin of the root frame (m).
    pub reach: f64,
    /// The task coordinates' names ([`Kinematics::task_names`]).
    pub axes: Vec<String>,
}

impl Workspace {
    /// Samples `samples` uniform postures within the limits (and the middle of the ranges).
    pub fn estimate(kin: &dyn Kinematics, samples: usize, rng: &mut Rng) -> Self {
        let n = kin.n();
        let limits = kin.limits();
        let mut q = limits.mid();
        let mut x = vec![0.0; n];
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        let mut reach: f64 = 0.0;
        for k in 0..=samples {
            if k > 0 {
                for (qj, (lo, hi)) in q.iter_mut().zip(limits.min().iter().zip(limits.max())) {
                    *qj = rng.random_range(*lo..=*hi);
                }
            }
            kin.fk_unchecked(&q, &mut x);
            if x.iter().any(|v| !v.is_finite()) {
                continue;
            }
            for i in 0..n {
                lo[i] = lo[i].min(x[i]);
                hi[i] = hi[i].max(x[i]);
            }
            reach = reach.max(crate::distance(&x, &vec![0.0; n]));
        }
        Self {
            lo,
            hi,
            reach,
            axes: kin.task_names(),
        }
    }

    /// The arm's size: half the largest side of the workspace box (its mount's offset aside),
    /// at least 1 mm (docs/design.md §11).
    pub fn size(&self) -> f64 {
        (0..self.lo.len())
            .map(|i| self.hi[i] - self.lo[i])
            .fold(0.0, f64::max)
            .max(2e-3)
            / 2.0
    }

    /// The workspace box written out, `x ∈ [a, b], y ∈ [c, d] m`.
    pub fn describe(&self) -> String {
        let parts: Vec<String> = (0..self.lo.len())
            .map(|i| {
                format!(
                    "{} ∈ [{:.3}, {:.3}]",
                    self.axes.get(i).map_or("x?", String::as_str),
                    self.lo[i],
                    self.hi[i]
                )
            })
            .collect();
        format!("{} m (reach {:.3} m)", parts.join(", "), self.reach)
    }

    /// Whether the box `[lo, hi]` overlaps the workspace box widened by `margin` on every side.
    pub fn overlaps(&self, lo: &[f64], hi: &[f64], margin: f64) -> bool {
        (0..self.lo.len()).all(|i| lo[i] <= self.hi[i] + margin && hi[i] >= self.lo[i] - margin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, PlanarArm};
    use crate::rng::{stream, Stream};

    #[test]
    fn a_planar_arm_reaches_its_length() {
        let arm = PlanarArm::new(
            vec![0.3, 0.2],
            0.0,
            JointLimits::new(vec![-3.1; 2], vec![3.1; 2]).unwrap(),
        )
        .unwrap();
        let w = Workspace::estimate(&arm, 4000, &mut stream(1, 0, Stream::Targets));
        assert!(w.reach <= 0.5 + 1e-12 && w.reach > 0.49, "{w:?}");
        assert!(w.lo[0] < -0.45 && w.hi[1] > 0.45, "{w:?}");
        assert!(w.overlaps(&[0.4, 0.0], &[0.6, 0.1], 0.0));
        assert!(!w.overlaps(&[400.0, 0.0], &[600.0, 100.0], 0.05));
        assert!(
            w.describe().starts_with("x ∈ [-0.49") && w.describe().ends_with("(reach 0.500 m)"),
            "{}",
            w.describe()
        );
    }
}
