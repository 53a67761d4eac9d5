//! Serial kinematic chains (docs/design.md §2): each joint's transform is
//! `T(origin xyz) · R(rpy) · motion(axis, q)` with `R = Rz(yaw) · Ry(pitch) · Rx(roll)`; fixed
//! joints are folded into the next moving joint's origin (or into the tail), so forward kinematics
//! touches only the moving joints and never allocates. The position of the end link, plus an
//! optional tool offset in its frame, is expressed in the chain's root frame.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use super::perturb::{direction, unit, Perturbation};
use super::{BodyError, JointLimits, Kinematics};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about its axis by `q` radians (revolute or continuous).
    Revolute,
    /// Translation along its axis by `q` metres.
    Prismatic,
    /// No motion (folded away when the chain is built).
    Fixed,
}

/// A joint that follows another (URDF `<mimic>`): `q = multiplier · q_master + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The joint it follows (an independent moving joint of the same chain).
    pub joint: String,
    /// The factor on the master's value.
    pub multiplier: f64,
    /// The offset (rad, or m for prismatic joints).
    pub offset: f64,
}

/// The largest joint origin coordinate a chain takes (m): beyond it the description is not of an
/// arm (a wrong unit, a corrupt file).
pub const MAX_COORDINATE: f64 = 1e4;

/// One joint as described: origin (xyz, rpy), axis and kind.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// The joint's name.
    pub name: String,
    /// Origin translation (m).
    pub xyz: [f64; 3],
    /// Origin rotation (roll, pitch, yaw; rad).
    pub rpy: [f64; 3],
    /// Motion axis in the joint frame (normalised when built).
    pub axis: [f64; 3],
    /// How it moves.
    pub kind: JointKind,
    /// When it follows another joint instead of being commanded.
    pub mimic: Option<Mimic>,
}

#[derive(Debug, Clone, PartialEq)]
enum Axis {
    X,
    Y,
    Z,
    Any(Vector3<f64>),
}

/// Where a moving joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// Independent joint `k` of the command.
    Own(usize),
    /// `multiplier · q_master + offset` of independent joint `master`.
    Mimic {
        master: usize,
        multiplier: f64,
        offset: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct MovingJoint {
    rot: Matrix3<f64>,
    trans: Vector3<f64>,
    axis: Axis,
    unit: Vector3<f64>,
    kind: JointKind,
    source: Source,
}

impl MovingJoint {
    /// The joint's value in posture `q`: its own command, or its master's through the mimic.
    fn value(&self, q: &[f64]) -> f64 {
        match self.source {
            Source::Own(k) => q[k],
            Source::Mimic {
                master,
                multiplier,
                offset,
            } => multiplier * q[master] + offset,
        }
    }
}

/// The most joints a body may have (planar arms and chains alike).
pub const MAX_JOINTS: usize = 10_000;

/// A serial chain of moving joints with its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialChain {
    joints: Vec<MovingJoint>,
    names: Vec<String>,
    tail: Vector3<f64>,
    tail_rot: Matrix3<f64>,
    limits: JointLimits,
}

fn origin(xyz: &[f64; 3], rpy: &[f64; 3]) -> (Matrix3<f64>, Vector3<f64>) {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    (*r.matrix(), Vector3::new(xyz[0], xyz[1], xyz[2]))
}

impl SerialChain {
    /// A chain from root to end: `joints` in order (fixed ones included), `limits` for the
    /// independent moving ones (not the mimic joints) in order, and a tool offset in the end
    /// link's frame. A mimic joint's master must be an independent moving joint of the chain.
    pub fn new(joints: &[JointSpec], limits: JointLimits, tool: [f64; 3]) -> Result<Self, BodyError> {
        if joints.len() > MAX_JOINTS {
            return Err(BodyError::Invalid(format!(
                "the chain has {} joints, at most {MAX_JOINTS} are supported",
                joints.len()
            )));
        }
        // The command's joints: the moving joints that follow no other.
        let own: Vec<&str> = joints
            .iter()
            .filter(|j| j.kind != JointKind::Fixed && j.mimic.is_none())
            .map(|j| j.name.as_str())
            .collect();
        // Accumulated fixed transform since the last moving joint: (R, p).
        let mut acc_r = Matrix3::identity();
        let mut acc_p = Vector3::zeros();
        let mut moving = Vec::new();
        let mut names = Vec::new();
        for j in joints {
            if j.xyz.iter().chain(&j.rpy).chain(&j.axis).any(|v| !v.is_finite()) {
                return Err(BodyError::Invalid(format!(
                    "joint {}: origin and axis should be finite",
                    j.name
                )));
            }
            if let Some(v) = j.xyz.iter().find(|v| v.abs() > MAX_COORDINATE) {
                return Err(BodyError::Invalid(format!(
                    "joint {}: its origin is {} m away along an axis; an arm's joint origins are within ±{MAX_COORDINATE} m (is it in metres?)",
                    j.name,
                    crate::echo::number(*v)
                )));
            }
            let (r, p) = origin(&j.xyz, &j.rpy);
            // Compose acc · T(origin).
            acc_p += acc_r * p;
            acc_r *= r;
            if j.kind == JointKind::Fixed {
                continue;
            }
            let a = Vector3::new(j.axis[0], j.axis[1], j.axis[2]);
            // Scaled first, so that an axis of huge values (1e308) normalises without overflow.
            let a = a / a.amax().max(f64::MIN_POSITIVE);
            let norm = a.norm();
            if norm == 0.0 {
                return Err(BodyError::Invalid(format!(
                    "joint {}: the axis should not be zero",
                    j.name
                )));
            }
            let unit = a / norm;
            let axis = if unit == Vector3::x() {
                Axis::X
            } else if unit == Vector3::y() {
                Axis::Y
            } else if unit == Vector3::z() {
                Axis::Z
            } else {
                Axis::Any(unit)
            };
            let source = match &j.mimic {
                None => {
                    names.push(j.name.clone());
                    Source::Own(names.len() - 1)
                }
                Some(mm) => {
                    let Some(master) = own.iter().position(|n| *n == mm.joint) else {
                        return Err(BodyError::Invalid(format!(
                            "joint {:?} mimics {:?}, which is not an independent moving joint of the chain to the end link; mimic joints must follow one of: {}",
                            j.name,
                            mm.joint,
                            own.join(", ")
                        )));
                    };
                    if !(mm.multiplier.is_finite() && mm.offset.is_finite()) {
                        return Err(BodyError::Invalid(format!(
                            "joint {:?}: the mimic multiplier and offset should be finite",
                            j.name
                        )));
                    }
                    Source::Mimic {
                        master,
                        multiplier: mm.multiplier,
                        offset: mm.offset,
                    }
                }
            };
            moving.push(MovingJoint {
                rot: acc_r,
                trans: acc_p,
                axis,
                unit,
                kind: j.kind,
                source,
            });
            acc_r = Matrix3::identity();
            acc_p = Vector3::zeros();
        }
        if moving.is_empty() {
            return Err(BodyError::Invalid("the chain has no moving joint".into()));
        }
        if names.len() != limits.m() {
            return Err(BodyError::Invalid(format!(
                "{} independent moving joints but {} joint limits",
                names.len(),
                limits.m()
            )));
        }
        if tool.iter().any(|v| !v.is_finite()) {
            return Err(BodyError::Invalid("the tool offset should be finite".into()));
        }
        let tail = acc_p + acc_r * Vector3::new(tool[0], tool[1], tool[2]);
        Ok(Self {
            joints: moving,
            names,
            tail,
            tail_rot: acc_r,
            limits,
        })
    }

    /// Names of the independent moving joints (the command's), root first.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Where the chain is in posture `q` (one value per command joint): the root, every moving
    /// joint's origin and the hand, in the root frame (m) — the points a drawing of the arm
    /// joins. `None` when `q` has the wrong length or a value that is not finite.
    pub fn joint_positions(&self, q: &[f64]) -> Option<Vec<[f64; 3]>> {
        if q.len() != self.names.len() || q.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let (mut r, mut p) = (Matrix3::<f64>::identity(), Vector3::<f64>::zeros());
        let mut out = vec![[0.0; 3]];
        for j in &self.joints {
            let qi = j.value(q);
            p += r * j.trans;
            r *= j.rot;
            out.push([p[0], p[1], p[2]]);
            match j.kind {
                JointKind::Prismatic => p += r * j.unit * qi,
                _ => r *= Rotation3::from_axis_angle(&Unit::new_unchecked(j.unit), qi).matrix(),
            }
        }
        let hand = p + r * self.tail;
        out.push([hand[0], hand[1], hand[2]]);
        Some(out)
    }

    /// Moving joints that follow another (URDF `<mimic>`), not part of the command.
    pub fn mimic_joints(&self) -> usize {
        self.joints.len() - self.names.len()
    }

    /// The same chain with the geometric errors of `p` ([`Perturbation`]): every moving joint's
    /// origin (and the end link's) moved by `U(±origin)` per coordinate, then its translation
    /// scaled by `1 + U(±length)`, its rotation tilted by `U(±tilt)` per roll, pitch and yaw; and
    /// the observed point moved `marker` metres from the end link in a random direction of its
    /// frame. Zero offsets and sag are [`Deflected`](super::perturb::Deflected)'s.
    pub fn perturbed(&self, p: &Perturbation) -> SerialChain {
        let mut rng = p.geometry_rng();
        let mut out = self.clone();
        let shift = |trans: &mut Vector3<f64>, rng: &mut crate::rng::Rng| {
            let d = Vector3::new(unit(rng), unit(rng), unit(rng)) * p.origin;
            let scale = 1.0 + p.length * unit(rng);
            *trans = (*trans + d) * scale;
        };
        for j in &mut out.joints {
            shift(&mut j.trans, &mut rng);
            let tilt = Rotation3::from_euler_angles(
                p.tilt * unit(&mut rng),
                p.tilt * unit(&mut rng),
                p.tilt * unit(&mut rng),
            );
            j.rot *= tilt.matrix();
        }
        shift(&mut out.tail, &mut rng);
        let d = direction(&mut rng, 3);
        out.tail += out.tail_rot * Vector3::new(d[0], d[1], d[2]) * p.marker;
        out
    }

    /// Parameters of [`SerialChain::with_errors`]: six per moving joint, three for the tail.
    pub fn error_params(&self) -> usize {
        6 * self.joints.len() + 3
    }

    /// The chain with small geometric errors `p` ([`SerialChain::error_params`] values): per
    /// moving joint, its origin translation moved by `p[6j..6j+3]` and its rotation turned by
    /// `R(p[6j+3], p[6j+4], p[6j+5])` (roll, pitch, yaw); the tail (end link and tool) moved by
    /// the last three, in the last moving joint's frame. What a calibration fits; `p = 0` is the
    /// chain itself. `None` for the wrong number of values.
    pub fn with_errors(&self, p: &[f64]) -> Option<SerialChain> {
        if p.len() != self.error_params() {
            return None;
        }
        let mut out = self.clone();
        for (j, joint) in out.joints.iter_mut().enumerate() {
            let e = &p[6 * j..6 * j + 6];
            joint.trans += Vector3::new(e[0], e[1], e[2]);
            joint.rot *= Rotation3::from_euler_angles(e[3], e[4], e[5]).matrix();
        }
        let t = &p[p.len() - 3..];
        out.tail += Vector3::new(t[0], t[1], t[2]);
        Some(out)
    }

    /// Orientation of the end link relative to the last moving joint's frame (for tests and tools).
    pub fn tail_rotation(&self) -> &Matrix3<f64> {
        &self.tail_rot
    }
}

impl Kinematics for SerialChain {
    fn m(&self) -> usize {
        self.names.len()
    }
    fn n(&self) -> usize {
        3
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
    fn joint_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// `x = t₁ + R₁ A₁(q₁) (t₂ + R₂ A₂(q₂) ( … (t_m + R_m A_m(q_m) tail)))`, evaluated from the
    /// tool back to the root: matrix–vector products only, no matrix–matrix ones.
    fn fk_unchecked(&self, q: &[f64], x: &mut [f64]) {
        let mut v = self.tail;
        for j in self.joints.iter().rev() {
            let qi = j.value(q);
            match j.kind {
                JointKind::Prismatic => v += j.unit * qi,
                _ => {
                    let (s, c) = qi.sin_cos();
                    v = match &j.axis {
                        Axis::X => Vector3::new(v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]),
                        Axis::Y => Vector3::new(c * v[0] + s * v[2], v[1], c * v[2] - s * v[0]),
                        Axis::Z => Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]),
                        Axis::Any(u) => Rotation3::from_axis_angle(&Unit::new_unchecked(*u), qi) * v,
                    };
                }
            }
            v = j.trans + j.rot * v;
        }
        x[0] = v[0];
        x[1] = v[1];
        x[2] = v[2];
    }
    /// The geometric Jacobian from root to tool in `O(m)`: joint `j` at `o_j` with axis `a_j`
    /// (both in the root frame) contributes `a_j × (x − o_j)` (revolute) or `a_j` (prismatic) to
    /// its column; a mimic joint adds `multiplier ·` its own to its master's.
    fn jacobian_unchecked(&self, q: &[f64], x: &[f64], jac: &mut nalgebra::DMatrix<f64>) {
        jac.fill(0.0);
        let xe = Vector3::new(x[0], x[1], x[2]);
        let (mut r, mut p) = (Matrix3::<f64>::identity(), Vector3::<f64>::zeros());
        for j in &self.joints {
            let (col, scale, qi) = match j.source {
                Source::Own(k) => (k, 1.0, q[k]),
                Source::Mimic {
                    master,
                    multiplier,
                    offset,
                } => (master, multiplier, multiplier * q[master] + offset),
            };
            p += r * j.trans;
            r *= j.rot;
            let a = r * j.unit;
            let d = match j.kind {
                JointKind::Prismatic => {
                    p += a * qi;
                    a
                }
                _ => {
                    let d = a.cross(&(xe - p));
                    r *= Rotation3::from_axis_angle(&Unit::new_unchecked(j.unit), qi).matrix();
                    d
                }
            };
            for i in 0..3 {
                jac[(i, col)] += scale * d[i];
            }
        }
    }
}

/// Baxter's left arm as built in (docs/design.md §2, from Rethink Robotics' `baxter_description`): root
/// frame `base`, the fixed mount `left_torso_arm_mount`, seven revolute joints about their local z
/// axes, and the fixed `left_hand`. The numbers are the URDF's own (it writes π/2 as
/// 1.57079632679 and the mount's yaw as 0.7854, not π/4).
#[allow(clippy::approx_constant)]
pub fn baxter_left_joints() -> (Vec<JointSpec>, JointLimits) {
    let h = 1.57079632679;
    let z = [0.0, 0.0, 1.0];
    let rev = |name: &str, xyz: [f64; 3], rpy: [f64; 3]| JointSpec {
        name: name.into(),
        xyz,
        rpy,
        axis: z,
        kind: JointKind::Revolute,
        mimic: None,
    };
    let fixed = |name: &str, xyz: [f64; 3], rpy: [f64; 3]| JointSpec {
        name: name.into(),
        xyz,
        rpy,
        axis: z,
        kind: JointKind::Fixed,
        mimic: None,
    };
    let joints = vec![
        fixed(
            "left_torso_arm_mount",
            [0.024645, 0.219645, 0.118588],
            [0.0, 0.0, 0.7854],
        ),
        rev("left_s0", [0.055695, 0.0, 0.011038], [0.0, 0.0, 0.0]),
        rev("left_s1", [0.069, 0.0, 0.27035], [-h, 0.0, 0.0]),
        rev("left_e0", [0.102, 0.0, 0.0], [h, 0.0, h]),
        rev("left_e1", [0.069, 0.0, 0.26242], [-h, -h, 0.0]),
        rev("left_w0", [0.10359, 0.0, 0.0], [h, 0.0, h]),
        rev("left_w1", [0.01, 0.0, 0.2707], [-h, -h, 0.0]),
        rev("left_w2", [0.115975, 0.0, 0.0], [h, 0.0, h]),
        fixed("left_hand", [0.0, 0.0, 0.11355], [0.0, 0.0, 0.0]),
    ];
    let lo = vec![
        -1.70167993878,
        -2.147,
        -3.05417993878,
        -0.05,
        -3.059,
        -1.57079632679,
        -3.059,
    ];
    let hi = vec![1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059];
    (joints, JointLimits::new(lo, hi).expect("Baxter's limits are valid"))
}

/// Baxter's left arm, end link `left_hand`.
pub fn baxter_left() -> SerialChain {
    let (joints, limits) = baxter_left_joints();
    SerialChain::new(&joints, limits, [0.0; 3]).expect("the built-in Baxter chain is valid")
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn joint(name: &str, xyz: [f64; 3], rpy: [f64; 3], axis: [f64; 3], kind: JointKind) -> JointSpec {
        JointSpec {
            name: name.into(),
            xyz,
            rpy,
            axis,
            kind,
            mimic: None,
        }
    }

    #[test]
    fn hand_computed_positions() {
        // Base → fixed offset up 0.1 → revolute about z at (0,0,0.1) → link 0.5 along x →
        // prismatic along x → fixed tool 0.1 along x.
        let joints = vec![
            joint(
                "mount",
                [0.0, 0.0, 0.1],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                JointKind::Fixed,
            ),
            joint(
                "yaw",
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                JointKind::Revolute,
            ),
            joint(
                "slide",
                [0.5, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                JointKind::Prismatic,
            ),
        ];
        let chain = SerialChain::new(
            &joints,
            JointLimits::new(vec![-3.0, 0.0], vec![3.0, 0.5]).unwrap(),
            [0.1, 0.0, 0.0],
        )
        .unwrap();
        let mut x = [0.0; 3];
        chain.fk(&[0.0, 0.0], &mut x).unwrap();
        assert!((x[0] - 0.6).abs() < 1e-12 && x[1].abs() < 1e-12 && (x[2] - 0.1).abs() < 1e-12);
        chain.fk(&[FRAC_PI_2, 0.2], &mut x).unwrap();
        assert!(
            x[0].abs() < 1e-12 && (x[1] - 0.8).abs() < 1e-12 && (x[2] - 0.1).abs() < 1e-12,
            "{x:?}"
        );
        // A general axis: rotation about (1,1,0)/√2 by π of the point (1,0,0) gives (0,1,0).
        let j = vec![
            joint("a", [0.0; 3], [0.0; 3], [1.0, 1.0, 0.0], JointKind::Revolute),
            joint("tip", [1.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], JointKind::Fixed),
        ];
        let c = SerialChain::new(&j, JointLimits::new(vec![-4.0], vec![4.0]).unwrap(), [0.0; 3]).unwrap();
        c.fk(&[std::f64::consts::PI], &mut x).unwrap();
        assert!(
            x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12 && x[2].abs() < 1e-12,
            "{x:?}"
        );
        // rpy: yaw of π/2 on the origin turns the following x offset into y.
        let j = vec![
            joint(
                "r",
                [0.0; 3],
                [0.0, 0.0, FRAC_PI_2],
                [1.0, 0.0, 0.0],
                JointKind::Revolute,
            ),
            joint("tip", [1.0, 0.0, 0.0], [0.0; 3], [0.0, 0.0, 1.0], JointKind::Fixed),
        ];
        let c = SerialChain::new(&j, JointLimits::new(vec![-4.0], vec![4.0]).unwrap(), [0.0; 3]).unwrap();
        c.fk(&[0.3], &mut x).unwrap();
        assert!(
            x[0].abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12 && x[2].abs() < 1e-12,
            "{x:?}"
        );
    }

    #[test]
    fn principal_axes_agree_with_the_general_rotation() {
        for axis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            // Off the principal axis by 1e-17 rad: the general rotation's path.
            let tilted = [
                axis[0] + 1e-17 * axis[1],
                axis[1] + 1e-17 * axis[2],
                axis[2] + 1e-17 * axis[0],
            ];
            let make = |a: [f64; 3]| {
                let j = vec![
                    joint("j", [0.1, 0.2, 0.3], [0.3, -0.2, 0.5], a, JointKind::Revolute),
                    joint("tip", [0.4, -0.1, 0.2], [0.0; 3], [0.0, 0.0, 1.0], JointKind::Fixed),
                ];
                SerialChain::new(&j, JointLimits::new(vec![-4.0], vec![4.0]).unwrap(), [0.0; 3]).unwrap()
            };
            let (a, b) = (make(axis), make(tilted));
            let (mut xa, mut xb) = ([0.0; 3], [0.0; 3]);
            a.fk(&[0.7], &mut xa).unwrap();
            b.fk(&[0.7], &mut xb).unwrap();
            for i in 0..3 {
                assert!((xa[i] - xb[i]).abs() < 1e-12, "{axis:?}: {xa:?} vs {xb:?}");
            }
        }
    }

    #[test]
    fn the_geometric_jacobian_is_the_finite_difference_one() {
        // Revolute about z, a fixed joint mid-chain, prismatic along a tilted axis, revolute about
        // a general axis, a mimic of the first joint, and Baxter.
        let mut joints = vec![
            joint(
                "a",
                [0.0, 0.0, 0.2],
                [0.1, 0.0, 0.3],
                [0.0, 0.0, 1.0],
                JointKind::Revolute,
            ),
            joint(
                "fix",
                [0.3, 0.0, 0.0],
                [0.0, 0.4, 0.0],
                [0.0, 0.0, 1.0],
                JointKind::Fixed,
            ),
            joint(
                "s",
                [0.1, 0.1, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 1.0],
                JointKind::Prismatic,
            ),
            joint(
                "g",
                [0.0, 0.2, 0.1],
                [0.2, -0.3, 0.1],
                [0.3, 1.0, -0.5],
                JointKind::Revolute,
            ),
            joint(
                "f",
                [0.2, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                JointKind::Revolute,
            ),
        ];
        joints[4].mimic = Some(Mimic {
            joint: "a".into(),
            multiplier: -0.7,
            offset: 0.2,
        });
        let c = SerialChain::new(
            &joints,
            JointLimits::new(vec![-3.0, 0.0, -3.0], vec![3.0, 0.5, 3.0]).unwrap(),
            [0.05, 0.02, 0.1],
        )
        .unwrap();
        let bax = baxter_left();
        for (kin, q) in [
            (&c as &dyn Kinematics, vec![0.4, 0.2, -1.1]),
            (&c, vec![-2.0, 0.45, 2.5]),
            (&bax, vec![0.1, -0.5, 0.3, 1.2, -0.4, 0.9, 0.2]),
        ] {
            let (n, m) = (kin.n(), kin.m());
            let mut x = vec![0.0; n];
            kin.fk_unchecked(&q, &mut x);
            let (mut exact, mut fd) = (nalgebra::DMatrix::zeros(n, m), nalgebra::DMatrix::zeros(n, m));
            kin.jacobian_unchecked(&q, &x, &mut exact);
            crate::body::finite_difference_jacobian(kin, &q, &x, &mut fd);
            assert!((&exact - &fd).amax() < 1e-5, "{exact} vs {fd}");
        }
        // The drawing's points: the root, one per moving joint (the mimic too), the hand at fk.
        for (chain, q) in [
            (&c, vec![0.4, 0.2, -1.1]),
            (&bax, vec![0.1, -0.5, 0.3, 1.2, -0.4, 0.9, 0.2]),
        ] {
            let pts = chain.joint_positions(&q).unwrap();
            assert_eq!(pts.len(), chain.joints.len() + 2);
            assert_eq!(pts[0], [0.0; 3]);
            let mut x = [0.0; 3];
            chain.fk_unchecked(&q, &mut x);
            let hand = pts[pts.len() - 1];
            assert!((0..3).all(|i| (hand[i] - x[i]).abs() < 1e-12), "{hand:?} vs {x:?}");
        }
        // The first joint sits at its origin, whatever the posture; a joint's own angle moves
        // only what follows it.
        assert_eq!(c.joint_positions(&[1.0, 0.0, 0.0]).unwrap()[1], [0.0, 0.0, 0.2]);
        assert!(c.joint_positions(&[0.0, 0.0]).is_none() && c.joint_positions(&[f64::NAN, 0.0, 0.0]).is_none());
    }

    #[test]
    fn baxter_is_built_in() {
        let b = baxter_left();
        assert_eq!(b.m(), 7);
        assert_eq!(b.joint_names()[0], "left_s0");
        let mut x = [0.0; 3];
        b.fk(&[0.0; 7], &mut x).unwrap();
        // At q = 0 the arm stretches out in front-left of the torso, about 1.2 m from the mount.
        let d = ((x[0] - 0.024645).powi(2) + (x[1] - 0.219645).powi(2)).sqrt();
        assert!(d > 1.0 && d < 1.3 && x[0] > 0.0 && x[1] > 0.0, "{x:?}");
    }
}
