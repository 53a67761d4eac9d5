//! The planar N-R arm (docs/design.md §2): `x = Σ_i l_i (cos φ_i, sin φ_i)`, `φ_i = θ_0 + Σ_{j≤i} q_j`.

use super::perturb::{unit, Perturbation};
use super::{BodyError, JointLimits, Kinematics};

/// A planar serial arm of revolute joints with its base at the origin. `base_angle` (`θ_0`) is the
/// direction of the stretched arm (`q = 0`), measured from the x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarArm {
    links: Vec<f64>,
    base_angle: f64,
    limits: JointLimits,
}

impl PlanarArm {
    /// An arm with the given link lengths (each finite and > 0), one per joint.
    pub fn new(links: Vec<f64>, base_angle: f64, limits: JointLimits) -> Result<Self, BodyError> {
        if links.len() != limits.m() {
            return Err(BodyError::Invalid(format!(
                "{} link lengths but {} joint limits",
                links.len(),
                limits.m()
            )));
        }
        if let Some((i, l)) = links.iter().enumerate().find(|(_, l)| !(l.is_finite() && **l > 0.0)) {
            return Err(BodyError::Invalid(format!("link {i} length should be > 0, but is {l}")));
        }
        if !base_angle.is_finite() {
            return Err(BodyError::Invalid(format!(
                "base angle should be finite, but is {base_angle}"
            )));
        }
        Ok(Self {
            links,
            base_angle,
            limits,
        })
    }

    /// The link lengths `l_i`.
    pub fn links(&self) -> &[f64] {
        &self.links
    }

    /// The same arm with the errors of `p` a planar arm has: every link longer or shorter by
    /// `U(±length)` of itself. Origin offsets, tilts and a marker need a 3-D chain and are refused.
    pub fn perturbed(&self, p: &Perturbation) -> Result<PlanarArm, BodyError> {
        if p.origin > 0.0 || p.tilt > 0.0 || p.marker > 0.0 {
            return Err(BodyError::Invalid(
                "a planar arm's robot takes length, zero, sag and sensor faults; origin, tilt and marker need a 3-D chain (a URDF or Baxter)".into(),
            ));
        }
        let mut rng = p.geometry_rng();
        let links = self
            .links
            .iter()
            .map(|l| l * (1.0 + p.length * unit(&mut rng)))
            .collect();
        PlanarArm::new(links, self.base_angle, self.limits.clone())
    }

    /// The total length of the arm: its reach.
    pub fn reach(&self) -> f64 {
        self.links.iter().sum()
    }

    /// The joint positions (base, every joint, the hand) for drawing the arm: `m + 1` points.
    pub fn joint_positions(&self, q: &[f64]) -> Vec<[f64; 2]> {
        let mut pts = vec![[0.0, 0.0]];
        let (mut x, mut y, mut phi) = (0.0, 0.0, self.base_angle);
        for (l, qi) in self.links.iter().zip(q) {
            phi += qi;
            x += l * phi.cos();
            y += l * phi.sin();
            pts.push([x, y]);
        }
        pts
    }
}

impl Kinematics for PlanarArm {
    fn m(&self) -> usize {
        self.links.len()
    }
    fn n(&self) -> usize {
        2
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
    fn fk_unchecked(&self, q: &[f64], x: &mut [f64]) {
        let (mut px, mut py, mut phi) = (0.0, 0.0, self.base_angle);
        for (l, qi) in self.links.iter().zip(q) {
            phi += qi;
            let (s, c) = phi.sin_cos();
            px += l * c;
            py += l * s;
        }
        x[0] = px;
        x[1] = py;
    }
    /// `∂x/∂q_j = Σ_{i≥j} l_i (−sin φ_i, cos φ_i)`: each link's term, then suffix sums, in `O(m)`.
    fn jacobian_unchecked(&self, q: &[f64], _x: &[f64], jac: &mut nalgebra::DMatrix<f64>) {
        let mut phi = self.base_angle;
        for (i, (l, qi)) in self.links.iter().zip(q).enumerate() {
            phi += qi;
            let (s, c) = phi.sin_cos();
            jac[(0, i)] = -l * s;
            jac[(1, i)] = l * c;
        }
        for i in (0..self.links.len().saturating_sub(1)).rev() {
            jac[(0, i)] += jac[(0, i + 1)];
            jac[(1, i)] += jac[(1, i + 1)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn limits(m: usize) -> JointLimits {
        JointLimits::new(vec![-3.0; m], vec![3.0; m]).unwrap()
    }

    #[test]
    fn fk_matches_closed_form() {
        // 2R arm: x = l1 cos q1 + l2 cos(q1+q2), y = l1 sin q1 + l2 sin(q1+q2).
        let arm = PlanarArm::new(vec![0.3, 0.2], 0.0, limits(2)).unwrap();
        for &(q1, q2) in &[(0.0, 0.0), (0.4, -1.1), (-2.0, 2.5), (1.0, 1.0)] {
            let mut x = [0.0; 2];
            arm.fk(&[q1, q2], &mut x).unwrap();
            let ex = 0.3 * f64::cos(q1) + 0.2 * f64::cos(q1 + q2);
            let ey = 0.3 * f64::sin(q1) + 0.2 * f64::sin(q1 + q2);
            assert!((x[0] - ex).abs() < 1e-12 && (x[1] - ey).abs() < 1e-12);
        }
    }

    #[test]
    fn base_angle_rotates_the_arm() {
        let arm = PlanarArm::new(vec![0.1; 10], FRAC_PI_2, limits(10)).unwrap();
        let mut x = [0.0; 2];
        arm.fk(&[0.0; 10], &mut x).unwrap();
        assert!(x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12);
        // A right angle at joint 6 of 10: 0.5 up, then 0.5 to the left.
        let mut q = [0.0; 10];
        q[5] = FRAC_PI_2;
        arm.fk(&q, &mut x).unwrap();
        assert!((x[0] + 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12);
        let pts = arm.joint_positions(&q);
        assert_eq!(pts.len(), 11);
        assert!((pts[10][0] - x[0]).abs() < 1e-12);
    }

    #[test]
    fn the_closed_form_jacobian_is_the_finite_difference_one() {
        let arm = PlanarArm::new(vec![0.3, 0.2, 0.1, 0.25], 0.4, limits(4)).unwrap();
        for q in [[0.0; 4], [0.3, -1.2, 2.0, 0.7], [-2.5, 0.1, 1.3, -0.4]] {
            let mut x = [0.0; 2];
            arm.fk_unchecked(&q, &mut x);
            let (mut exact, mut fd) = (nalgebra::DMatrix::zeros(2, 4), nalgebra::DMatrix::zeros(2, 4));
            arm.jacobian_unchecked(&q, &x, &mut exact);
            crate::body::finite_difference_jacobian(&arm, &q, &x, &mut fd);
            assert!((&exact - &fd).amax() < 1e-5, "{exact} vs {fd}");
        }
    }

    #[test]
    fn rejects_bad_links() {
        assert!(PlanarArm::new(vec![0.1, -0.1], 0.0, limits(2)).is_err());
        assert!(PlanarArm::new(vec![0.1], 0.0, limits(2)).is_err());
    }
}
