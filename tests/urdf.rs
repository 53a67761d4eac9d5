//! Real-URDF cases on the files in `tests/urdf/`: the namespace xacro leaves in its output, fixed
//! joints mid-chain, link names with `/`, a side branch, a prismatic joint, a `<limit>` without
//! `velocity`, mimic joints; the xacro refusals and the size caps. Forward kinematics is checked
//! against a plain 4×4 composition of every joint on the path, written out here independently.
//! (The numbers are the file's own, π/2 written as 1.57079632679 as URDF files do.)
#![allow(clippy::approx_constant)]

use std::path::Path;

use goalbabble::body::urdf::{chain_from_urdf, MAX_URDF_BYTES};
use goalbabble::body::{Kinematics, MAX_JOINTS};
use nalgebra::{Matrix4, Rotation3, Unit, Vector3};

fn file(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf").join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)` as a 4×4 matrix.
fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Matrix4<f64> {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    let mut t = r.to_homogeneous();
    t[(0, 3)] = xyz[0];
    t[(1, 3)] = xyz[1];
    t[(2, 3)] = xyz[2];
    t
}

/// The motion of a joint: rotation about `axis` by `q`, or translation along it.
fn motion(axis: [f64; 3], q: f64, prismatic: bool) -> Matrix4<f64> {
    let a = Vector3::new(axis[0], axis[1], axis[2]).normalize();
    if prismatic {
        let mut t = Matrix4::identity();
        t[(0, 3)] = a[0] * q;
        t[(1, 3)] = a[1] * q;
        t[(2, 3)] = a[2] * q;
        t
    } else {
        Rotation3::from_axis_angle(&Unit::new_normalize(a), q).to_homogeneous()
    }
}

/// A joint on the path: origin, axis, kind (`None` for fixed, `Some(prismatic)` for moving).
type PathJoint = ([f64; 3], [f64; 3], [f64; 3], Option<bool>);

/// The hand position of `path` at `q` (one value per moving joint), by plain composition.
fn compose(path: &[PathJoint], q: &[f64]) -> [f64; 3] {
    let mut t = Matrix4::identity();
    let mut k = 0;
    for (xyz, rpy, axis, kind) in path {
        t *= origin(*xyz, *rpy);
        if let Some(prismatic) = kind {
            t *= motion(*axis, q[k], *prismatic);
            k += 1;
        }
    }
    [t[(0, 3)], t[(1, 3)], t[(2, 3)]]
}

const H: f64 = 1.57079632679;
const Z: [f64; 3] = [0.0, 0.0, 1.0];
const Y: [f64; 3] = [0.0, 1.0, 0.0];

/// arm6's path from `world` to `arm6/tool0`, copied from the file by hand.
const ARM6_TOOL0: [PathJoint; 10] = [
    ([0.0; 3], [0.0; 3], Z, None),
    ([0.0, 0.0, 0.089], [0.0; 3], Z, Some(false)),
    ([0.0, 0.136, 0.0], [0.0, H, 0.0], Y, Some(false)),
    ([0.0, -0.12, 0.42], [0.0; 3], Y, Some(false)),
    ([0.0, 0.0, 0.2], [0.0; 3], Z, None),
    ([0.0, 0.0, 0.19], [0.0, H, 0.0], Y, Some(false)),
    ([0.0, 0.093, 0.0], [0.0; 3], Z, Some(false)),
    ([0.0, 0.0, 0.095], [0.0; 3], Y, Some(false)),
    ([0.0, 0.082, 0.0], [0.0, 0.0, H], Z, None),
    ([0.0; 3], [-H, 0.0, 0.0], Z, None),
];

fn postures(m: usize, k: usize) -> Vec<Vec<f64>> {
    // Deterministic spread of postures within ±3 rad (±0.04 for the finger's slide).
    (0..k)
        .map(|i| {
            (0..m)
                .map(|j| (((i * 7 + j * 13) % 17) as f64 / 8.0 - 1.0) * 2.9)
                .collect()
        })
        .collect()
}

#[test]
fn a_xacro_generated_arm_with_namespace_branches_and_fixed_joints_is_read() {
    let text = file("arm6.urdf");
    assert!(
        text.contains("xmlns:xacro"),
        "the test file keeps xacro's namespace declaration"
    );
    let arm = chain_from_urdf(&text, "arm6.urdf", "arm6/tool0", [0.0; 3]).unwrap();
    assert_eq!(
        arm.joint_names(),
        [
            "arm6/shoulder_pan_joint",
            "arm6/shoulder_lift_joint",
            "arm6/elbow_joint",
            "arm6/wrist_1_joint",
            "arm6/wrist_2_joint",
            "arm6/wrist_3_joint"
        ]
    );
    // The elbow's <limit> has no velocity: read all the same, with its limits.
    assert!(text.contains("<limit lower=\"-3.14159265\" upper=\"3.14159265\" effort=\"150.0\"/>"));
    assert_eq!(arm.limits().min(), &[-3.14159265; 6]);
    assert_eq!(arm.limits().max(), &[3.14159265; 6]);
    let mut x = [0.0; 3];
    for q in postures(6, 40) {
        arm.fk(&q, &mut x).unwrap();
        let want = compose(&ARM6_TOOL0, &q);
        for i in 0..3 {
            assert!((x[i] - want[i]).abs() < 1e-12, "{q:?}: {x:?} vs {want:?}");
        }
    }
    // The side branch (a camera on the shoulder) is its own chain of one moving joint.
    let cam = chain_from_urdf(&text, "arm6.urdf", "arm6/camera_link", [0.0; 3]).unwrap();
    assert_eq!(cam.joint_names(), ["arm6/shoulder_pan_joint"]);
}

#[test]
fn prismatic_and_mimic_joints_move_as_the_file_says() {
    let text = file("arm6.urdf");
    // To the left finger: the six arm joints and its prismatic slide.
    let finger = chain_from_urdf(&text, "arm6.urdf", "arm6/finger_left", [0.0; 3]).unwrap();
    assert_eq!(finger.m(), 7);
    assert_eq!(finger.limits().max()[6], 0.04);
    let mut q = vec![0.3, -0.4, 0.8, 0.1, -0.6, 0.2, 0.0];
    let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
    finger.fk(&q, &mut a).unwrap();
    q[6] = 0.04;
    finger.fk(&q, &mut b).unwrap();
    let moved: f64 = (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt();
    assert!(
        (moved - 0.04).abs() < 1e-12,
        "the slide moves the finger by its value: {moved}"
    );
    // The right finger mimics the left one, which is not on its chain: refused by name.
    let e = chain_from_urdf(&text, "arm6.urdf", "arm6/finger_right", [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint \"arm6/finger_right_joint\" mimics \"arm6/finger_left_joint\", which is not an independent moving joint of the chain"),
        "{e}"
    );
    // A linkage in the plane: j3 = 0.5 j2 + 0.1 follows j2; the learner commands j1, j2, slide.
    let link = chain_from_urdf(&file("mimic.urdf"), "mimic.urdf", "tip", [0.0; 3]).unwrap();
    assert_eq!(link.joint_names(), ["j1", "j2", "slide"]);
    assert_eq!(link.mimic_joints(), 1);
    let mut x = [0.0; 3];
    for (t1, t2, s) in [(0.0, 0.0, 0.0), (0.4, -1.1, 0.05), (-1.5, 1.9, 0.1)] {
        link.fk(&[t1, t2, s], &mut x).unwrap();
        let t3: f64 = 0.5 * t2 + 0.1;
        let ex = 0.4 * t1.cos() + 0.3 * (t1 + t2).cos() + (0.2 + s) * (t1 + t2 + t3).cos();
        let ey = 0.4 * t1.sin() + 0.3 * (t1 + t2).sin() + (0.2 + s) * (t1 + t2 + t3).sin();
        assert!((x[0] - ex).abs() < 1e-12 && (x[1] - ey).abs() < 1e-12 && x[2].abs() < 1e-12);
    }
}

#[test]
fn only_real_xacro_content_is_refused() {
    let plain = file("mimic.urdf");
    let with_ns = plain.replace(
        "<robot name=\"linkage\">",
        "<robot name=\"linkage\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\" xmlns:foo=\"urn:x\">",
    );
    assert!(chain_from_urdf(&with_ns, "a.urdf", "tip", [0.0; 3]).is_ok());
    let cases = [
        (
            with_ns.replace("<link name=\"base\"/>", "<xacro:property name=\"l\" value=\"0.4\"/><link name=\"base\"/>"),
            "it has a <xacro:property> element",
        ),
        (
            plain.replace("xyz=\"0.4 0 0\"", "xyz=\"${l} 0 0\""),
            "is a xacro substitution",
        ),
        (
            plain.replace("<link name=\"base\"/>", "<link name=\"base\"><visual><geometry><mesh filename=\"$(find arm)/base.stl\"/></geometry></visual></link>"),
            "is a xacro substitution",
        ),
    ];
    for (text, want) in cases {
        let e = chain_from_urdf(&text, "a.urdf", "tip", [0.0; 3])
            .unwrap_err()
            .to_string();
        assert!(e.contains(want) && e.contains("expand it to plain URDF first"), "{e}");
    }
}

#[test]
fn the_size_caps_apply_to_urdf_bodies() {
    let mut s = String::from("<robot name=\"long\"><link name=\"l0\"/>");
    for i in 0..=MAX_JOINTS {
        s.push_str(&format!(
            "<link name=\"l{}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{i}\"/><child link=\"l{}\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\"/></joint>",
            i + 1,
            i + 1
        ));
    }
    s.push_str("</robot>");
    let e = chain_from_urdf(&s, "long.urdf", "l5", [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(e.contains("10001 joints, at most 10000 are supported"), "{e}");
    let huge = " ".repeat(MAX_URDF_BYTES + 1);
    let e = chain_from_urdf(&huge, "huge.urdf", "a", [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(e.contains("at most 67108864 are read"), "{e}");
    // Within the cap, a long chain is read and its FK is the composition of its joints.
    let mut short = String::from("<robot name=\"long\"><link name=\"l0\"/>");
    for i in 0..2000 {
        short.push_str(&format!(
            "<link name=\"l{}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{i}\"/><child link=\"l{}\"/><origin xyz=\"0.001 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\"/></joint>",
            i + 1,
            i + 1
        ));
    }
    short.push_str("</robot>");
    let c = chain_from_urdf(&short, "short.urdf", "l2000", [0.0; 3]).unwrap();
    assert_eq!(c.m(), 2000);
    let mut x = [0.0; 3];
    c.fk(&vec![0.0; 2000], &mut x).unwrap();
    // 2000 joint origins 1 mm apart: the end link 2 m along x.
    assert!((x[0] - 2.0).abs() < 1e-9 && x[1].abs() < 1e-12, "{x:?}");
}
