//! A simulated robot that differs from its model (docs/design.md §2): a [`Perturbation`] is the
//! seeded description of how — joint origin offsets and tilts, link length errors, a tool or marker
//! the model does not have, joint zero offsets, gravity sag, and sensor faults. The geometric
//! errors are applied to a chain or planar arm when it is built ([`SerialChain::perturbed`],
//! [`PlanarArm::perturbed`]); zero offsets and sag to any model by [`Deflected`]; sensor faults to
//! a [`SimBody`](super::SimBody) by [`SimBody::with_faults`](super::SimBody::with_faults). The
//! learner never sees any of it: only the observed positions.

use std::cell::RefCell;
use std::sync::Arc;

use nalgebra::DMatrix;
use rand::Rng as _;
use serde::{Deserialize, Serialize};

use super::{BodyError, JointLimits, Kinematics};
use crate::rng::{stream, Rng, Stream};

/// How a simulated robot differs from its model. Every amplitude is the half-width of a uniform
/// draw per joint (or per coordinate) from the stream of `seed`; all zero is the model itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(default, deny_unknown_fields)]
pub struct Perturbation {
    /// Seed of the draws (the same seed gives the same robot).
    pub seed: u64,
    /// Every moving joint's origin (and the end link's) moved by up to this much per coordinate
    /// (m).
    pub origin: f64,
    /// Every moving joint's origin tilted by up to this much per roll, pitch and yaw (rad).
    pub tilt: f64,
    /// Every link (joint origin translation) longer or shorter by up to this share (e.g. 0.02).
    pub length: f64,
    /// A tool or marker the model does not have: the observed point sits this far (m) from the
    /// end link, in a random direction of its frame.
    pub marker: f64,
    /// Every joint's zero off by up to this much (rad; m for a prismatic joint).
    pub zero: f64,
    /// Gravity sag: under a unit load at the hand every joint gives by `sag` rad per metre of
    /// lever arm, `δq = sag · Jᵀ(q) · ĝ` with `ĝ` along the negative last task coordinate (z for a
    /// 3-D arm, y for a planar one).
    pub sag: f64,
    /// Share of observations that are outliers: off by `outlier_distance` in a random direction.
    pub outliers: f64,
    /// How far an outlier is off (m).
    pub outlier_distance: f64,
    /// Share of observations that are lost: the command is answered as failed.
    pub dropped: f64,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self {
            seed: 1,
            origin: 0.0,
            tilt: 0.0,
            length: 0.0,
            marker: 0.0,
            zero: 0.0,
            sag: 0.0,
            outliers: 0.0,
            outlier_distance: 0.1,
            dropped: 0.0,
        }
    }
}

impl Perturbation {
    /// Checks every amplitude: finite and ≥ 0; the shares within `[0, 1)`.
    pub fn check(&self) -> Result<(), BodyError> {
        let fields = [
            ("origin", self.origin),
            ("tilt", self.tilt),
            ("length", self.length),
            ("marker", self.marker),
            ("zero", self.zero),
            ("sag", self.sag),
            ("outlier_distance", self.outlier_distance),
        ];
        for (name, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(BodyError::Invalid(format!(
                    "perturbation {name} should be finite and >= 0, but is {}",
                    crate::echo::number(v)
                )));
            }
        }
        if self.length >= 1.0 {
            return Err(BodyError::Invalid(format!(
                "perturbation length is a share of each link and should be below 1, but is {}",
                self.length
            )));
        }
        for (name, v) in [("outliers", self.outliers), ("dropped", self.dropped)] {
            if !(0.0..1.0).contains(&v) {
                return Err(BodyError::Invalid(format!(
                    "perturbation {name} is a share of observations and should be in [0, 1), but is {}",
                    crate::echo::number(v)
                )));
            }
        }
        Ok(())
    }

    /// Whether the robot's geometry differs from the model's (origins, tilts, lengths, marker).
    pub fn has_geometry(&self) -> bool {
        self.origin > 0.0 || self.tilt > 0.0 || self.length > 0.0 || self.marker > 0.0
    }

    /// Whether the joints deflect (zero offsets, sag).
    pub fn has_deflection(&self) -> bool {
        self.zero > 0.0 || self.sag > 0.0
    }

    /// Whether observations fail (outliers, dropped).
    pub fn has_faults(&self) -> bool {
        self.outliers > 0.0 || self.dropped > 0.0
    }

    /// Whether it changes anything at all.
    pub fn is_none(&self) -> bool {
        !(self.has_geometry() || self.has_deflection() || self.has_faults())
    }

    /// The stream of the geometric draws.
    pub(crate) fn geometry_rng(&self) -> Rng {
        stream(self.seed, 0, Stream::Robot)
    }

    /// The joints' zero offsets, one per joint (drawn after the geometry, from their own stream).
    pub fn zero_offsets(&self, m: usize) -> Vec<f64> {
        let mut rng = stream(self.seed, 1, Stream::Robot);
        (0..m).map(|_| self.zero * unit(&mut rng)).collect()
    }
}

/// A uniform draw in `[-1, 1]` (always drawn, so that one amplitude never shifts another's draws).
pub(crate) fn unit(rng: &mut Rng) -> f64 {
    rng.random_range(-1.0..=1.0)
}

/// A direction uniform on the sphere of `dim` dimensions.
pub(crate) fn direction(rng: &mut Rng, dim: usize) -> Vec<f64> {
    loop {
        let v: Vec<f64> = (0..dim).map(|_| unit(rng)).collect();
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-3 && norm <= 1.0 {
            return v.into_iter().map(|a| a / norm).collect();
        }
    }
}

thread_local! {
    static SCRATCH: RefCell<(Vec<f64>, DMatrix<f64>)> = RefCell::new((Vec::new(), DMatrix::zeros(0, 0)));
}

/// A model whose joints give: `f_robot(q) = f(q + δ₀ + sag · Jᵀ(q + δ₀) · ĝ)`, with zero offsets
/// `δ₀` and gravity sag ([`Perturbation::sag`]). Allocation-free after its thread's first call.
pub struct Deflected {
    inner: Arc<dyn Kinematics>,
    zero: Vec<f64>,
    sag: f64,
}

impl Deflected {
    /// `inner` with `zero` offsets (one per joint) and `sag` (rad per metre of lever arm).
    pub fn new(inner: Arc<dyn Kinematics>, zero: Vec<f64>, sag: f64) -> Result<Self, BodyError> {
        if zero.len() != inner.m() || zero.iter().any(|z| !z.is_finite()) || !(sag.is_finite() && sag >= 0.0) {
            return Err(BodyError::Invalid(format!(
                "a deflected model needs {} finite zero offsets and a sag >= 0",
                inner.m()
            )));
        }
        Ok(Self { inner, zero, sag })
    }
}

impl Kinematics for Deflected {
    fn m(&self) -> usize {
        self.inner.m()
    }
    fn n(&self) -> usize {
        self.inner.n()
    }
    fn limits(&self) -> &JointLimits {
        self.inner.limits()
    }
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }
    fn task_names(&self) -> Vec<String> {
        self.inner.task_names()
    }
    fn fk_unchecked(&self, q: &[f64], x: &mut [f64]) {
        let (m, n) = (self.m(), self.n());
        SCRATCH.with(|s| {
            let (qd, jac) = &mut *s.borrow_mut();
            qd.clear();
            qd.extend(q.iter().zip(&self.zero).map(|(a, z)| a + z));
            if self.sag > 0.0 {
                self.inner.fk_unchecked(qd, x);
                if jac.shape() != (n, m) {
                    *jac = DMatrix::zeros(n, m);
                }
                self.inner.jacobian_unchecked(qd, x, jac);
                for (j, v) in qd.iter_mut().enumerate() {
                    *v -= self.sag * jac[(n - 1, j)];
                }
            }
            self.inner.fk_unchecked(qd, x);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::chain::baxter_left;
    use crate::body::PlanarArm;
    use crate::distance;

    fn planar() -> PlanarArm {
        PlanarArm::new(
            vec![0.3, 0.3, 0.2],
            0.0,
            JointLimits::new(vec![-2.0; 3], vec![2.0; 3]).unwrap(),
        )
        .unwrap()
    }

    fn offsets(a: &dyn Kinematics, b: &dyn Kinematics, q: &[f64]) -> f64 {
        let (mut xa, mut xb) = (vec![0.0; a.n()], vec![0.0; b.n()]);
        a.fk_unchecked(q, &mut xa);
        b.fk_unchecked(q, &mut xb);
        distance(&xa, &xb)
    }

    #[test]
    fn no_perturbation_is_the_model() {
        let base = baxter_left();
        let p = Perturbation::default();
        assert!(p.is_none());
        let same = base.perturbed(&p);
        let q = [0.3, -0.5, 0.2, 1.0, -0.3, 0.8, 0.1];
        assert_eq!(offsets(&base, &same, &q), 0.0);
    }

    #[test]
    fn geometric_errors_move_the_hand_by_about_their_size_and_repeat_with_the_seed() {
        let base = baxter_left();
        let p = Perturbation {
            origin: 0.01,
            tilt: 0.0175,
            ..Perturbation::default()
        };
        let a = base.perturbed(&p);
        let b = base.perturbed(&p);
        let c = base.perturbed(&Perturbation { seed: 2, ..p });
        let q = [0.3, -0.5, 0.2, 1.0, -0.3, 0.8, 0.1];
        let d = offsets(&base, &a, &q);
        assert!(d > 0.005 && d < 0.15, "{d}");
        assert_eq!(offsets(&a, &b, &q), 0.0);
        assert!(offsets(&a, &c, &q) > 1e-4);
        // A marker of 10 cm puts the observed point 10 cm from the end link.
        let marked = base.perturbed(&Perturbation {
            marker: 0.1,
            ..Perturbation::default()
        });
        assert!((offsets(&base, &marked, &q) - 0.1).abs() < 1e-9);
    }

    #[test]
    fn sag_pulls_the_hand_down_and_zero_offsets_turn_the_joints() {
        let base: Arc<dyn Kinematics> = Arc::new(baxter_left());
        let q = [0.0, 0.0, 0.0, 0.3, 0.0, 0.3, 0.0];
        let sagging = Deflected::new(base.clone(), vec![0.0; 7], 0.02).unwrap();
        let (mut x0, mut x1) = ([0.0; 3], [0.0; 3]);
        base.fk_unchecked(&q, &mut x0);
        sagging.fk_unchecked(&q, &mut x1);
        assert!(x1[2] < x0[2] - 1e-4, "{x0:?} {x1:?}");
        let zero = Perturbation {
            zero: 0.01,
            ..Perturbation::default()
        }
        .zero_offsets(7);
        assert!(zero.iter().all(|z| z.abs() <= 0.01) && zero.iter().any(|z| *z != 0.0));
        let turned = Deflected::new(base.clone(), zero.clone(), 0.0).unwrap();
        let shifted: Vec<f64> = q.iter().zip(&zero).map(|(a, b)| a + b).collect();
        let (mut xt, mut xs) = ([0.0; 3], [0.0; 3]);
        turned.fk_unchecked(&q, &mut xt);
        base.fk_unchecked(&shifted, &mut xs);
        assert_eq!(xt, xs);
        assert!(Deflected::new(base, vec![0.0; 2], 0.0).is_err());
    }

    #[test]
    fn a_planar_arm_takes_length_errors_and_refuses_what_it_has_no_frame_for() {
        let arm = planar();
        let longer = arm
            .perturbed(&Perturbation {
                length: 0.05,
                ..Perturbation::default()
            })
            .unwrap();
        let d = offsets(&arm, &longer, &[0.0; 3]);
        assert!(d > 0.0 && d < 0.05 * 0.8 + 1e-12, "{d}");
        let e = arm
            .perturbed(&Perturbation {
                marker: 0.1,
                ..Perturbation::default()
            })
            .unwrap_err();
        assert!(e.to_string().contains("marker"), "{e}");
    }

    #[test]
    fn bad_amplitudes_are_refused_by_name() {
        let e = Perturbation {
            origin: -1.0,
            ..Perturbation::default()
        }
        .check()
        .unwrap_err();
        assert!(
            e.to_string().contains("origin should be finite and >= 0, but is -1"),
            "{e}"
        );
        let e = Perturbation {
            dropped: 1.0,
            ..Perturbation::default()
        }
        .check()
        .unwrap_err();
        assert!(e.to_string().contains("dropped"), "{e}");
    }
}
