//! Bodies: what the learner acts on. A [`Body`] executes joint vectors and reports the observed
//! end-effector position (docs/design.md §2); a [`Kinematics`] is a noise-free forward model `f(q) = x`,
//! known for simulated bodies and used for evaluation.

pub mod axes;
pub mod chain;
pub mod ik;
pub mod perturb;
pub mod planar;
#[cfg(feature = "urdf")]
pub mod urdf;
pub mod workspace;

use std::sync::Arc;

use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::rng::Rng;
pub use axes::{axis_name, TaskAxes};
pub use chain::MAX_JOINTS;
pub use perturb::{Deflected, Perturbation};
pub use planar::PlanarArm;
pub use workspace::Workspace;

/// Errors a body reports. [`BodyError::Refused`] is the one a learner skips and survives; the
/// others mean the command or the body itself is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BodyError {
    /// The robot declined the command (a self-collision guard, a planner failure, ...).
    #[error("the robot refused the command: {0}")]
    Refused(String),
    /// The command has the wrong number of joint values.
    #[error("the command has {got} joint values, but the body has {expected} joints")]
    Dimension {
        /// Joints of the body.
        expected: usize,
        /// Values in the command.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {joint} of the command is {value}, but joint values must be finite")]
    NonFinite {
        /// Index of the joint (0-based).
        joint: usize,
        /// The offending value.
        value: f64,
    },
    /// The body description is inconsistent (limits, link lengths, ...).
    #[error("invalid body: {0}")]
    Invalid(String),
    /// This one command failed (the robot reported an error, gave an unusable reply, or did not
    /// answer in time); like a refusal, the learner skips it and goes on.
    #[error("the command failed: {0}")]
    Failed(String),
    /// The body can no longer be reached (a lost connection that could not be re-established);
    /// the run stops, keeping what it learned.
    #[error("the robot is unreachable: {0}")]
    Lost(String),
    /// The robot answers, but not in the protocol (a bad hello, other dimensions after a
    /// reconnection).
    #[error("the robot does not speak the protocol as expected: {0}")]
    Protocol(String),
}

impl BodyError {
    /// Whether the learner skips this error and goes on ([`BodyError::Refused`],
    /// [`BodyError::Failed`]).
    pub fn is_skippable(&self) -> bool {
        matches!(self, BodyError::Refused(_) | BodyError::Failed(_))
    }
}

/// Joint limits `[q_min, q_max]`, one interval per joint, each with `min < max`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    min: Vec<f64>,
    max: Vec<f64>,
}

impl JointLimits {
    /// Limits from per-joint minima and maxima; checks lengths, finiteness and `min < max`.
    pub fn new(min: Vec<f64>, max: Vec<f64>) -> Result<Self, BodyError> {
        if min.len() != max.len() {
            return Err(BodyError::Invalid(format!(
                "{} joint minima but {} joint maxima",
                min.len(),
                max.len()
            )));
        }
        if min.is_empty() {
            return Err(BodyError::Invalid("a body needs at least one joint".into()));
        }
        for (j, (lo, hi)) in min.iter().zip(&max).enumerate() {
            if !lo.is_finite() || !hi.is_finite() || lo >= hi {
                return Err(BodyError::Invalid(format!(
                    "joint {j} limits should be finite with min < max, but are [{lo}, {hi}]"
                )));
            }
        }
        Ok(Self { min, max })
    }

    /// Number of joints `m`.
    pub fn m(&self) -> usize {
        self.min.len()
    }

    /// Whether (saved) limits are well formed, as [`JointLimits::new`] requires.
    pub fn is_valid(&self) -> bool {
        Self::new(self.min.clone(), self.max.clone()).is_ok()
    }

    /// Lower limits `q_min`.
    pub fn min(&self) -> &[f64] {
        &self.min
    }

    /// Upper limits `q_max`.
    pub fn max(&self) -> &[f64] {
        &self.max
    }

    /// Clips `q` into the limits, joint by joint.
    pub fn clip(&self, q: &mut [f64]) {
        for ((v, lo), hi) in q.iter_mut().zip(&self.min).zip(&self.max) {
            *v = v.clamp(*lo, *hi);
        }
    }

    /// Whether every joint of `q` is within its limits.
    pub fn contains(&self, q: &[f64]) -> bool {
        q.len() == self.m()
            && q.iter()
                .zip(&self.min)
                .zip(&self.max)
                .all(|((v, lo), hi)| *v >= *lo && *v <= *hi)
    }

    /// The middle of every joint's range.
    pub fn mid(&self) -> Vec<f64> {
        self.min.iter().zip(&self.max).map(|(a, b)| 0.5 * (a + b)).collect()
    }
}

/// Checks that a command has `m` finite joint values.
pub fn check_command(m: usize, q: &[f64]) -> Result<(), BodyError> {
    if q.len() != m {
        return Err(BodyError::Dimension {
            expected: m,
            got: q.len(),
        });
    }
    if let Some((joint, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(BodyError::NonFinite { joint, value });
    }
    Ok(())
}

/// A noise-free forward kinematics model `f(q) = x` (docs/design.md §2).
pub trait Kinematics: Send + Sync {
    /// Number of joints `m`.
    fn m(&self) -> usize;
    /// Number of task dimensions `n`.
    fn n(&self) -> usize;
    /// The joint limits.
    fn limits(&self) -> &JointLimits;
    /// The joints' names, in command order (URDF joint names; `q1`, `q2`, … where the model has
    /// none).
    fn joint_names(&self) -> Vec<String> {
        (1..=self.m()).map(|j| format!("q{j}")).collect()
    }
    /// The task coordinates' names, in order (`x`, `y`, `z` where the model says nothing else;
    /// [`TaskAxes`] names the coordinates it keeps). Result files name their columns by them.
    fn task_names(&self) -> Vec<String> {
        (0..self.n()).map(axis_name).collect()
    }
    /// `x = f(q)` without checks: `q.len() == m`, `x.len() == n` are the caller's promise.
    /// Allocation-free.
    fn fk_unchecked(&self, q: &[f64], x: &mut [f64]);
    /// The Jacobian `J = ∂f/∂q` (`n × m`) at `q`, given `x = f(q)`, without checks (the lengths
    /// and `jac`'s shape are the caller's promise). The default is [`finite_difference_jacobian`]
    /// (`m` evaluations of `f`); the built-in models give their closed forms in `O(m)`. Used by
    /// the numerical IK of [`ik`], never by the learner.
    fn jacobian_unchecked(&self, q: &[f64], x: &[f64], jac: &mut nalgebra::DMatrix<f64>) {
        finite_difference_jacobian(self, q, x, jac);
    }
    /// `x = f(q)`, checking the lengths and that `q` is finite.
    fn fk(&self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
        check_command(self.m(), q)?;
        if x.len() != self.n() {
            return Err(BodyError::Invalid(format!(
                "the output has {} coordinates, but the body has {} task dimensions",
                x.len(),
                self.n()
            )));
        }
        self.fk_unchecked(q, x);
        Ok(())
    }
}

/// Forward differences `J[i][j] = (f_i(q + h e_j) − x_i) / h` with `h = 1e-6`, given `x = f(q)`:
/// the Jacobian of any [`Kinematics`], at `m` evaluations of `f`.
pub fn finite_difference_jacobian<K: Kinematics + ?Sized>(
    kin: &K,
    q: &[f64],
    x: &[f64],
    jac: &mut nalgebra::DMatrix<f64>,
) {
    let h = 1e-6;
    let mut qh = q.to_vec();
    let mut xp = vec![0.0; x.len()];
    for j in 0..q.len() {
        qh[j] = q[j] + h;
        kin.fk_unchecked(&qh, &mut xp);
        qh[j] = q[j];
        for i in 0..x.len() {
            jac[(i, j)] = (xp[i] - x[i]) / h;
        }
    }
}

/// A robot the learner acts on: simulated or real. It executes a joint vector (clipped to its
/// limits) and reports the observed end-effector position, or refuses.
pub trait Body {
    /// Number of joints `m`.
    fn m(&self) -> usize;
    /// Number of task dimensions `n`.
    fn n(&self) -> usize;
    /// The joint limits.
    fn limits(&self) -> &JointLimits;
    /// Moves to `q` (clipped to the limits) and writes the observed position into `x`.
    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError>;
    /// The noise-free forward model, where it is known (simulated bodies); used for evaluation.
    fn kinematics(&self) -> Option<&dyn Kinematics>;
    /// Standard deviation of the Gaussian observation noise per coordinate (0 when exact).
    fn observation_noise(&self) -> f64;
    /// The body's own random stream (a simulated body's observation noise), for checkpoints;
    /// `None` for a real robot.
    fn noise_stream(&self) -> Option<&Rng> {
        None
    }
}

/// A simulated body: a [`Kinematics`] model plus optional Gaussian observation noise with
/// standard deviation `sigma` per coordinate, drawn from the body's own seeded stream.
pub struct SimBody {
    model: Arc<dyn Kinematics>,
    noise: Option<Normal<f64>>,
    sigma: f64,
    rng: Rng,
    q_buf: Vec<f64>,
    faults: Option<SensorFaults>,
}

/// Sensor faults of a simulated body ([`Perturbation`]'s `outliers`, `outlier_distance`,
/// `dropped`): shares of observations that are off by a distance in a random direction, or lost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorFaults {
    /// Share of observations that are outliers.
    pub outliers: f64,
    /// How far an outlier is off (m).
    pub outlier_distance: f64,
    /// Share of observations that are lost (the command fails).
    pub dropped: f64,
}

impl SimBody {
    /// A simulated body; `sigma` must be finite and ≥ 0.
    pub fn new(model: Arc<dyn Kinematics>, sigma: f64, rng: Rng) -> Result<Self, BodyError> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(BodyError::Invalid(format!(
                "observation noise should be finite and >= 0, but is {sigma}"
            )));
        }
        let noise = if sigma > 0.0 {
            Some(Normal::new(0.0, sigma).map_err(|e| BodyError::Invalid(e.to_string()))?)
        } else {
            None
        };
        let m = model.m();
        Ok(Self {
            model,
            noise,
            sigma,
            rng,
            q_buf: vec![0.0; m],
            faults: None,
        })
    }

    /// The same body with sensor faults, drawn from its own stream after the noise (a body
    /// without faults draws nothing for them). Shares in `[0, 1)`, the distance finite and ≥ 0.
    pub fn with_faults(mut self, faults: SensorFaults) -> Result<Self, BodyError> {
        let p = Perturbation {
            outliers: faults.outliers,
            outlier_distance: faults.outlier_distance,
            dropped: faults.dropped,
            ..Perturbation::default()
        };
        p.check()?;
        self.faults = p.has_faults().then_some(faults);
        Ok(self)
    }

    /// The noise-free model behind this body.
    pub fn model(&self) -> &Arc<dyn Kinematics> {
        &self.model
    }

    /// The state of the observation-noise stream (for checkpoints).
    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// Continues the observation noise from a saved stream state.
    pub fn set_rng(&mut self, rng: Rng) {
        self.rng = rng;
    }
}

impl Body for SimBody {
    fn m(&self) -> usize {
        self.model.m()
    }
    fn n(&self) -> usize {
        self.model.n()
    }
    fn limits(&self) -> &JointLimits {
        self.model.limits()
    }
    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
        check_command(self.model.m(), q)?;
        if x.len() != self.model.n() {
            return Err(BodyError::Dimension {
                expected: self.model.n(),
                got: x.len(),
            });
        }
        self.q_buf.copy_from_slice(q);
        self.model.limits().clip(&mut self.q_buf);
        self.model.fk_unchecked(&self.q_buf, x);
        if let Some(noise) = &self.noise {
            for v in x.iter_mut() {
                *v += noise.sample(&mut self.rng);
            }
        }
        if let Some(f) = self.faults {
            use rand::Rng as _;
            if self.rng.random::<f64>() < f.dropped {
                return Err(BodyError::Failed(
                    "the observation was lost (a simulated sensor fault)".into(),
                ));
            }
            if self.rng.random::<f64>() < f.outliers {
                let d = perturb::direction(&mut self.rng, x.len());
                for (v, di) in x.iter_mut().zip(d) {
                    *v += f.outlier_distance * di;
                }
            }
        }
        Ok(())
    }
    fn kinematics(&self) -> Option<&dyn Kinematics> {
        Some(self.model.as_ref())
    }
    fn observation_noise(&self) -> f64 {
        self.sigma
    }
    fn noise_stream(&self) -> Option<&Rng> {
        Some(&self.rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    fn arm() -> Arc<dyn Kinematics> {
        Arc::new(
            PlanarArm::new(
                vec![0.5, 0.5],
                0.0,
                JointLimits::new(vec![-1.0; 2], vec![1.0; 2]).unwrap(),
            )
            .unwrap(),
        )
    }

    #[test]
    fn limits_reject_bad_intervals() {
        assert!(JointLimits::new(vec![0.0], vec![0.0]).is_err());
        assert!(JointLimits::new(vec![0.0, 1.0], vec![1.0]).is_err());
        assert!(JointLimits::new(vec![f64::NAN], vec![1.0]).is_err());
        let l = JointLimits::new(vec![-1.0, -2.0], vec![1.0, 2.0]).unwrap();
        let mut q = [3.0, -3.0];
        l.clip(&mut q);
        assert_eq!(q, [1.0, -2.0]);
        assert!(l.contains(&q));
    }

    #[test]
    fn sim_body_clips_and_checks() {
        let mut body = SimBody::new(arm(), 0.0, stream(0, 0, Stream::Body)).unwrap();
        let mut x = [0.0; 2];
        body.execute(&[5.0, 0.0], &mut x).unwrap();
        let mut expect = [0.0; 2];
        body.model().fk_unchecked(&[1.0, 0.0], &mut expect);
        assert_eq!(x, expect);
        assert_eq!(
            body.execute(&[0.0], &mut x),
            Err(BodyError::Dimension { expected: 2, got: 1 })
        );
        assert!(matches!(
            body.execute(&[f64::NAN, 0.0], &mut x),
            Err(BodyError::NonFinite { joint: 0, .. })
        ));
    }

    #[test]
    fn sensor_faults_lose_and_displace_their_share_of_observations() {
        let faults = SensorFaults {
            outliers: 0.1,
            outlier_distance: 0.2,
            dropped: 0.05,
        };
        let mut body = SimBody::new(arm(), 0.0, stream(0, 0, Stream::Body))
            .unwrap()
            .with_faults(faults)
            .unwrap();
        let mut exact = [0.0; 2];
        body.model().fk_unchecked(&[0.2, 0.1], &mut exact);
        let (mut lost, mut off) = (0, 0);
        let mut x = [0.0; 2];
        for _ in 0..10_000 {
            match body.execute(&[0.2, 0.1], &mut x) {
                Err(BodyError::Failed(_)) => lost += 1,
                Ok(()) if (crate::distance(&x, &exact) - 0.2).abs() < 1e-9 => off += 1,
                Ok(()) => assert_eq!(x, exact),
                Err(e) => panic!("{e}"),
            }
        }
        assert!((400..600).contains(&lost), "{lost}");
        assert!((800..1100).contains(&off), "{off}");
        let bad = SimBody::new(arm(), 0.0, stream(0, 0, Stream::Body))
            .unwrap()
            .with_faults(SensorFaults { dropped: 1.5, ..faults });
        assert!(bad.is_err());
    }

    #[test]
    fn sim_body_noise_has_the_configured_spread() {
        let mut body = SimBody::new(arm(), 0.01, stream(0, 0, Stream::Body)).unwrap();
        let mut x = [0.0; 2];
        let (mut s, mut s2) = (0.0, 0.0);
        let k = 20_000;
        for _ in 0..k {
            body.execute(&[0.0, 0.0], &mut x).unwrap();
            let d = x[0] - 1.0;
            s += d;
            s2 += d * d;
        }
        let mean = s / k as f64;
        let sd = (s2 / k as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 3e-4, "mean {mean}");
        assert!((sd - 0.01).abs() < 5e-4, "sd {sd}");
    }
}
