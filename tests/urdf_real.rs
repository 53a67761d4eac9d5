//! Real robot descriptions (`tests/urdf/real/`: Franka Panda, KUKA iiwa, xArm 6 with its gripper,
//! as pybullet ships them): read as they are, and `goalbabble fk` agrees with pybullet's forward
//! kinematics on 40 postures per chain, gripper fingers and mimic joints included; `init` then
//! `run` learns each arm unedited.

use std::path::Path;

use crate::common;
use common::{ok, read};

const REAL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/urdf/real");

const CHAINS: [(&str, &str); 5] = [
    ("panda", "panda_grasptarget"),
    ("panda", "panda_leftfinger"),
    ("kuka_iiwa", "lbr_iiwa_link_7"),
    ("xarm6_with_gripper", "link6"),
    ("xarm6_with_gripper", "left_finger"),
];

#[test]
fn fk_agrees_with_pybullet_on_real_arms() {
    let tmp = tempfile::tempdir().unwrap();
    for (file, end) in CHAINS {
        let reference = format!("{REAL}/{file}__{end}.csv");
        let spec = format!("urdf:{REAL}/{file}.urdf#{end}");
        // The reference file names the joints and has x, y, z beside them: fk reads the joints.
        let out = ok(tmp.path(), &["fk", "--robot", &spec, "--q", &reference]);
        let ours: Vec<Vec<f64>> = out
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let text = read(&reference);
        let theirs: Vec<Vec<f64>> = text
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
                v[v.len() - 3..].to_vec()
            })
            .collect();
        assert_eq!(ours.len(), 40, "{file} to {end}");
        assert_eq!(ours.len(), theirs.len());
        let worst = ours
            .iter()
            .zip(&theirs)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max);
        // pybullet computes in single precision: ~1e-7 m.
        assert!(worst < 1e-6, "{file} to {end}: worst difference {worst} m");
    }
}

#[test]
fn init_and_run_learn_the_real_arms_unedited() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // Single runs of seed 1 reach 9.4 mm (iiwa) and 5.1 mm (xArm 6); docs/results.md, "New arms from their URDF".
    for (file, end, limit_mm) in [
        ("kuka_iiwa", "lbr_iiwa_link_7", 12.0),
        ("xarm6_with_gripper", "link6", 8.0),
    ] {
        std::fs::copy(format!("{REAL}/{file}.urdf"), p.join(format!("{file}.urdf"))).unwrap();
        let spec = format!("urdf:{file}.urdf#{end}");
        ok(p, &["init", "--robot", &spec, "-q"]);
        ok(p, &["run", &format!("{file}.toml"), "--out", file, "-q", "--no-plots"]);
        let s: serde_json::Value = serde_json::from_str(&read(Path::new(p).join(file).join("summary.json"))).unwrap();
        let test_mm = 1e3 * s["test"]["rmse_m"].as_f64().unwrap();
        assert!(
            test_mm < limit_mm,
            "{file}: test RMSE {test_mm} mm after 20 000 samples"
        );
    }
}
