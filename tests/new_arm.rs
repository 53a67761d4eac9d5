//! Setting up a new arm with the real binary: `init` on a URDF the tests ship, then `run` on the
//! config it wrote, unedited; the options of `init`; joint names in every CSV with joint columns;
//! `--robot` spelled the same for every command.

use std::path::Path;

use crate::common;
use common::{fails, ok, read};

/// Copies the URDF `tests/urdf/NAME` into `dir`.
fn fixture(dir: &Path, name: &str) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf").join(name);
    std::fs::copy(src, dir.join(name)).unwrap();
}

fn arm6(dir: &Path) {
    fixture(dir, "arm6.urdf");
}

const ARM6: &str = "urdf:arm6.urdf#arm6/tool0";

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir.join("summary.json"))).unwrap()
}

#[test]
fn init_then_run_learns_a_6_dof_urdf_arm_below_10_mm_in_20000_samples() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    arm6(p);
    let out = ok(p, &["init", "--robot", ARM6]);
    assert!(out.contains("wrote arm6.toml"), "{out}");
    assert!(out.contains("6 joints (arm6/shoulder_pan_joint,"), "{out}");
    assert!(
        out.contains("the hand there at ["),
        "the home's hand position is printed: {out}"
    );
    assert!(out.contains("edit first: [home] q"), "{out}");
    assert!(out.contains("then: goalbabble run arm6.toml"), "{out}");
    let cfg = read(p.join("arm6.toml"));
    assert!(
        cfg.contains("path = \"arm6.urdf\""),
        "the URDF relative to the config: {cfg}"
    );
    assert!(cfg.starts_with("# goalbabble config for arm6"), "a commented config");
    for table in [
        "[body]",
        "[home]",
        "[llm]",
        "[explore]",
        "[schedule]",
        "[selector]",
        "[oarbf]",
        "[replay]",
        "[train_targets]",
        "[test_targets]",
    ] {
        assert!(cfg.contains(table), "{table} in {cfg}");
    }
    // goalbabble's defaults cap w_eff (noise-dominated steps at a joint limit; docs/design.md §4).
    assert!(cfg.contains("\nw_eff_cap = 2\n"), "the w_eff cap in {cfg}");
    // Refuses to overwrite it.
    let e = fails(p, &["init", "--robot", ARM6]);
    assert!(e.contains("arm6.toml exists; use --force"), "{e}");
    // Runs as it is: 20 epochs of 1000 samples, below 10 mm on the held-out test targets.
    ok(p, &["run", "--config", "arm6.toml", "--out", "r", "-q", "--no-plots"]);
    let s = summary(&p.join("r"));
    assert_eq!(s["samples"].as_u64(), Some(20_000));
    let test = s["test"]["rmse_m"].as_f64().unwrap();
    assert!(test < 0.010, "test RMSE {test} m after 20 000 samples");
    assert!(s["test"]["targets"].as_u64().unwrap() >= 50);
    // Every CSV with joint columns names the URDF's joints.
    for f in ["r/train_targets.csv", "r/test_targets.csv"] {
        let head = read(p.join(f)).lines().next().unwrap().to_string();
        assert!(head.contains("target_x,target_y,target_z,reached_x,reached_y,reached_z,arm6/shoulder_pan_joint,arm6/shoulder_lift_joint"), "{f}: {head}");
    }
    // `reach` on the saved model writes the joint names too, and reproduces a test target's reach.
    std::fs::write(p.join("t.csv"), "x,y,z\n0.6,0.3,0.05\n").unwrap();
    let out = ok(
        p,
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            "t.csv",
            "--robot",
            ARM6,
        ],
    );
    assert!(out.starts_with("arm6/shoulder_pan_joint,"), "{out}");
    let row: Vec<f64> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(row[9] < 0.02, "the learned inverse reaches an inner target: {row:?}");
}

#[test]
fn init_solves_a_home_for_a_hand_position_and_checks_its_options() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    arm6(p);
    let out = ok(
        p,
        &[
            "init",
            "--robot",
            ARM6,
            "--home-x",
            "0.5,0.2,0.3",
            "--name",
            "x-home",
            "--noise",
            "0.002",
        ],
    );
    assert!(
        out.contains("solved by numerical IK for the hand at [0.5, 0.2, 0.3]"),
        "{out}"
    );
    let cfg = read(p.join("x-home.toml"));
    assert!(cfg.contains("noise_sigma = 0.002"), "{cfg}");
    // The home posture written puts the hand where asked.
    let q_line = cfg.lines().find(|l| l.starts_with("q = [")).unwrap();
    let q = q_line.trim_start_matches("q = [").trim_end_matches(']');
    std::fs::write(p.join("home.csv"), format!("{q}\n")).unwrap();
    let fk = ok(p, &["fk", "--robot", ARM6, "--q", "home.csv"]);
    let x: Vec<f64> = fk
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let d = ((x[0] - 0.5).powi(2) + (x[1] - 0.2).powi(2) + (x[2] - 0.3).powi(2)).sqrt();
    assert!(d < 1e-3, "the hand at {x:?}");
    // A given home.
    let out = ok(
        p,
        &[
            "init",
            "--robot",
            ARM6,
            "--home-q",
            "0.2,-0.7,1.4,-0.8,1.1,-0.8",
            "--out",
            "given.toml",
            "-q",
        ],
    );
    assert!(out.is_empty());
    assert!(read(p.join("given.toml")).contains("q = [0.2, -0.7, 1.4, -0.8, 1.1, -0.8]"));
    // What can go wrong, each with its message.
    let cases: [(&[&str], &str); 6] = [
        (&["--home-x", "5,5,5"], "no posture within the joint limits reaches it"),
        (&["--home-x", "500,200,300"], "is it in metres"),
        (
            &["--home-q", "0,0,0"],
            "--home-q has 3 values, but the arm has 6 joints (arm6/shoulder_pan_joint",
        ),
        (&["--home-q", "20,0,0,0,0,0"], "in degrees?"),
        (
            &["--noise", "-1"],
            "--noise should be a standard deviation in metres >= 0, but is -1",
        ),
        (
            &["--home-q", "0,0,0,0,0,0", "--home-x", "0.5,0.2,0.3"],
            "cannot be used with",
        ),
    ];
    for (args, want) in cases {
        let mut all = vec!["init", "--robot", ARM6, "--out", "bad.toml"];
        all.extend_from_slice(args);
        let e = fails(p, &all);
        assert!(e.contains(want), "{args:?}: {e}");
    }
    assert!(!p.join("bad.toml").exists(), "nothing written on an error");
    let e = fails(p, &["init", "--robot", "tcp://127.0.0.1:9"]);
    assert!(e.contains("init needs a model"), "{e}");
    // Other arms: the built-in Baxter and a planar preset.
    let out = ok(p, &["init", "--robot", "baxter-left"]);
    assert!(out.contains("7 joints (left_s0,"), "{out}");
    ok(p, &["init", "--robot", "planar10", "--name", "flat"]);
    ok(
        p,
        &[
            "run",
            "flat.toml",
            "--set",
            "schedule.epochs=2",
            "--out",
            "flat",
            "-q",
            "--no-plots",
        ],
    );
}

#[test]
fn fk_matches_a_csv_header_to_the_joint_names_and_warns_outside_the_limits() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    arm6(p);
    let names = [
        "arm6/shoulder_pan_joint",
        "arm6/shoulder_lift_joint",
        "arm6/elbow_joint",
        "arm6/wrist_1_joint",
        "arm6/wrist_2_joint",
        "arm6/wrist_3_joint",
    ];
    std::fs::write(p.join("plain.csv"), "0.1,0.2,0.3,0.4,0.5,0.6\n").unwrap();
    // The same posture, columns in another order, named.
    let mut order: Vec<usize> = (0..6).rev().collect();
    order.swap(0, 3);
    let head: Vec<&str> = order.iter().map(|&i| names[i]).collect();
    let vals: Vec<String> = order.iter().map(|&i| format!("0.{}", i + 1)).collect();
    std::fs::write(p.join("named.csv"), format!("{}\n{}\n", head.join(","), vals.join(","))).unwrap();
    let a = ok(p, &["fk", "--robot", ARM6, "--q", "plain.csv"]);
    let b = ok(p, &["fk", "--robot", ARM6, "--q", "named.csv"]);
    assert_eq!(a, b, "named columns are matched by name");
    // A header that does not name the joints.
    let mut wrong = head.clone();
    wrong[2] = "arm6/elbow";
    std::fs::write(
        p.join("wrong.csv"),
        format!("{}\n{}\n", wrong.join(","), vals.join(",")),
    )
    .unwrap();
    let e = fails(p, &["fk", "--robot", ARM6, "--q", "wrong.csv"]);
    assert!(
        e.contains("the header's columns arm6/elbow are not the robot's joints"),
        "{e}"
    );
    // Outside the limits: computed, with a warning.
    std::fs::write(p.join("out.csv"), "4,0,0,0,0,0\n0,0,0,0,0,0\n").unwrap();
    let run = common::goalbabble(p, &["fk", "--robot", ARM6, "--q", "out.csv"]);
    assert!(run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("--q row 1: arm6/shoulder_pan_joint = 4 is outside its limits [-3.14159265, 3.14159265]"),
        "{err}"
    );
    assert_eq!(String::from_utf8_lossy(&run.stdout).lines().count(), 3);
    // Semicolons.
    std::fs::write(p.join("semi.csv"), "0;0;0;0;0;0\n").unwrap();
    let e = fails(p, &["fk", "--robot", ARM6, "--q", "semi.csv"]);
    assert!(
        e.contains("separated by ';', but goalbabble reads comma-separated values"),
        "{e}"
    );
}

#[test]
fn one_robot_spelling_for_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    arm6(p);
    // `run --robot MODEL` simulates that model in place of the config's body.
    ok(p, &["init", "--robot", ARM6, "-q"]);
    ok(
        p,
        &[
            "run",
            "arm6.toml",
            "--robot",
            ARM6,
            "--set",
            "schedule.epochs=1",
            "--out",
            "a",
            "-q",
            "--no-plots",
        ],
    );
    ok(
        p,
        &[
            "run",
            "--preset",
            "baxter-paper",
            "--robot",
            "baxter-left",
            "--set",
            "schedule.epochs=1",
            "--out",
            "b",
            "-q",
            "--no-plots",
        ],
    );
    ok(
        p,
        &[
            "run",
            "--robot",
            "planar10",
            "--set",
            "schedule.epochs=1",
            "--out",
            "c",
            "-q",
            "--no-plots",
        ],
    );
    let e = fails(p, &["run", "--robot", "urdf:arm6.urdf", "-q"]);
    assert!(e.contains("should be urdf:PATH#END_LINK"), "{e}");
    // fk, reach, serve-sim and init take the same models; remote robots only where they make sense.
    std::fs::write(p.join("q.csv"), "0,0,0,0,0,0,0\n").unwrap();
    ok(p, &["fk", "--robot", "baxter-left", "--q", "q.csv"]);
    ok(p, &["fk", "--robot", "baxter", "--q", "q.csv"]);
    let e = fails(p, &["fk", "--robot", "tcp://127.0.0.1:9", "--q", "q.csv"]);
    assert!(e.contains("is a remote robot; this command needs a model"), "{e}");
    let e = fails(p, &["serve-sim", "--robot", "exec:cat", "--stdio"]);
    assert!(e.contains("is a remote robot"), "{e}");
}

/// A planar arm described in a URDF (`tests/urdf/wall3.urdf`: three joints about y) moves its hand
/// in the root frame's x–z plane: `init` leaves the constant y out of the task space
/// (`body.axes`), the run learns in 2D and names its columns x, z, and every command that takes
/// `--robot urdf:…` keeps the plane. A plane tilted against the axes is refused with the reason.
/// Measured: 1.75 mm test RMSE (seed 1; 8 repetitions of seed 2001: mean 1.75, worst 1.90).
#[test]
fn init_leaves_a_planar_urdf_arms_constant_coordinate_out() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    fixture(p, "wall3.urdf");
    let urdf = read(p.join("wall3.urdf"));
    let out = ok(p, &["init", "--robot", "urdf:wall3.urdf#tool"]);
    assert!(out.contains("hand in 2 dimensions"), "{out}");
    assert!(
        out.contains("the hand stays at y = 0.0500 m whatever the joints"),
        "{out}"
    );
    let cfg = read(p.join("wall3.toml"));
    assert!(cfg.contains("axes = [\"x\", \"z\"]"), "{cfg}");
    assert!(cfg.contains("# The hand stays at y = 0.0500 m"), "{cfg}");
    ok(p, &["run", "wall3.toml", "--out", "r", "-q", "--no-plots"]);
    let s = summary(&p.join("r"));
    let test = s["test"]["rmse_m"].as_f64().unwrap();
    assert!(test < 0.004, "test RMSE {test} m");
    let head = read(p.join("r/test_targets.csv")).lines().next().unwrap().to_string();
    assert!(
        head.starts_with("target_x,target_z,reached_x,reached_z,shoulder,elbow,wrist,"),
        "{head}"
    );
    // The same URDF as --robot keeps the learned plane (reach, run), or names it (`@xz`, fk).
    std::fs::write(p.join("t.csv"), "x,z\n0.5,0.6\n").unwrap();
    let out = ok(
        p,
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            "t.csv",
            "--robot",
            "urdf:wall3.urdf#tool",
        ],
    );
    assert!(out.starts_with("shoulder,elbow,wrist,x,z,error_m\n"), "{out}");
    let err: f64 = out.lines().nth(1).unwrap().rsplit(',').next().unwrap().parse().unwrap();
    assert!(err < 0.01, "reach misses an inner target by {err} m: {out}");
    let out = ok(
        p,
        &["fk", "--robot", "urdf:wall3.urdf#tool@xz", "--q", "r/test_targets.csv"],
    );
    assert!(out.starts_with("x,z\n"), "{out}");
    let e = fails(
        p,
        &["fk", "--robot", "urdf:wall3.urdf#tool@xq", "--q", "r/test_targets.csv"],
    );
    assert!(
        e.contains("should be letters x, y, z (e.g. @xy), but include 'q'"),
        "{e}"
    );
    ok(
        p,
        &[
            "run",
            "wall3.toml",
            "--robot",
            "urdf:wall3.urdf#tool",
            "--set",
            "schedule.epochs=1",
            "--out",
            "s",
            "-q",
            "--no-plots",
        ],
    );
    // Bad axes in a config name what is wrong.
    let e = fails(p, &["run", "wall3.toml", "--set", "body.axes=[\"x\",\"x\"]", "-q"]);
    assert!(e.contains("body.axes") && e.contains("name x twice"), "{e}");
    // Tilted: every joint about (0, 0.6, 0.8).
    std::fs::write(
        p.join("tilted.urdf"),
        urdf.replace("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0.6 0.8\"/>"),
    )
    .unwrap();
    let e = fails(p, &["init", "--robot", "urdf:tilted.urdf#tool"]);
    assert!(
        e.contains("tilted against the root frame's axes") && e.contains("[0, 0.6, 0.8]"),
        "{e}"
    );
    // One joint: the hand draws a circle in the x–z plane, which no target grid samples; at the
    // joint itself the hand does not move at all.
    let one = r#"<robot name="one"><link name="base"/>
        <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        <link name="l1"/>
        <joint name="tip" type="fixed"><parent link="l1"/><child link="tool"/><origin xyz="0.5 0 0"/></joint>
        <link name="tool"/></robot>"#;
    std::fs::write(p.join("one.urdf"), one).unwrap();
    let e = fails(p, &["init", "--robot", "urdf:one.urdf#tool"]);
    assert!(
        e.contains("the arm has 1 joint (j1) but its hand moves in 2 dimensions (x, z)"),
        "{e}"
    );
    let e = fails(p, &["init", "--robot", "urdf:one.urdf#l1"]);
    assert!(e.contains("the hand does not move"), "{e}");
}

/// A SCARA (`tests/urdf/scara4.urdf`: continuous base and wrist joints, a prismatic quill between
/// revolute ones) from `init`, unedited, learns all three coordinates. Measured: 2.0 mm test
/// RMSE (seed 1; 8 repetitions of seeds 1 / 2001 / 3001: mean 2.0, worst 2.2).
#[test]
fn reach_names_the_urdf_joints_clips_to_their_limits_and_warns_outside_the_learned_region() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    fixture(p, "scara4.urdf");
    ok(p, &["init", "--robot", "urdf:scara4.urdf#tool"]);
    ok(
        p,
        &[
            "run",
            "scara4.toml",
            "--set",
            "schedule.epochs=3",
            "--out",
            "r",
            "-q",
            "--no-plots",
        ],
    );
    // The hand at home (learned from the first sample on), and a target far outside.
    let cfg = read(p.join("scara4.toml"));
    let home = cfg
        .lines()
        .find_map(|l| l.strip_prefix("q = ["))
        .unwrap()
        .trim_end_matches(']');
    std::fs::write(p.join("q.csv"), format!("j1,j2,j3,j4\n{home}\n")).unwrap();
    let x_home = ok(p, &["fk", "--robot", "urdf:scara4.urdf#tool", "--q", "q.csv"]);
    let x_home = x_home.lines().nth(1).unwrap();
    std::fs::write(p.join("t.csv"), format!("{x_home}\n1e300,0,0\n")).unwrap();
    // The model's URDF is found from the model's folder and above it, wherever reach runs.
    std::fs::create_dir(p.join("elsewhere")).unwrap();
    for (dir, model, targets) in [
        (p.to_path_buf(), "r/model.json", "t.csv"),
        (p.join("elsewhere"), "../r/model.json", "../t.csv"),
    ] {
        let run = common::goalbabble(&dir, &["reach", "--model", model, "--targets", targets]);
        let (out, e) = (
            String::from_utf8_lossy(&run.stdout),
            String::from_utf8_lossy(&run.stderr),
        );
        assert!(run.status.success(), "{e}");
        let mut lines = out.lines();
        assert_eq!(lines.next(), Some("j1,j2,j3,j4"), "{out}");
        lines.next().unwrap();
        let far: Vec<f64> = lines.next().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
        let (lo, hi) = ([-3.2, -2.5, 0.0, -3.2], [3.2, 2.5, 0.2, 3.2]);
        for j in 0..4 {
            assert!(
                (lo[j]..=hi[j]).contains(&far[j]),
                "joint {j} = {} is not clipped",
                far[j]
            );
        }
        assert!(
            e.contains("--targets row 2: the target is farther than 1000 km from every position the model learned")
                && !e.contains("row 1:"),
            "{e}"
        );
    }
    // Without its URDF the limits are unknown: an error that says how to name the arm.
    std::fs::rename(p.join("scara4.urdf"), p.join("moved.urdf")).unwrap();
    let e = fails(p, &["reach", "--model", "r/model.json", "--targets", "t.csv"]);
    assert!(e.contains("name the arm with --robot SPEC"), "{e}");
    std::fs::write(p.join("home.csv"), format!("{x_home}\n")).unwrap();
    let out = ok(
        p,
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            "home.csv",
            "--robot",
            "urdf:moved.urdf#tool",
        ],
    );
    assert!(out.starts_with("j1,j2,j3,j4,x,y,z,error_m\n"), "{out}");
}

#[test]
fn a_joint_named_as_a_spreadsheet_formula_is_written_as_text() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/urdf/formula.urdf");
    std::fs::copy(src, p.join("formula.urdf")).unwrap();
    ok(p, &["init", "--robot", "urdf:formula.urdf#tool"]);
    ok(
        p,
        &[
            "run",
            "formula.toml",
            "--set",
            "schedule.epochs=2",
            "--out",
            "r",
            "-q",
            "--no-plots",
        ],
    );
    let head = read(p.join("r/test_targets.csv"));
    let head = head.lines().next().unwrap();
    assert!(head.contains(",'=cmd|' /C calc'!A0,elbow,wrist,"), "{head}");
    std::fs::write(p.join("t.csv"), "0.3,0.3\n").unwrap();
    let out = ok(p, &["reach", "--model", "r/model.json", "--targets", "t.csv"]);
    assert!(out.starts_with("'=cmd|' /C calc'!A0,elbow,wrist\n"), "{out}");
    // And a CSV goalbabble wrote is read back by name.
    std::fs::write(
        p.join("q.csv"),
        format!("{}\n0.1,0.2,0.3\n", out.lines().next().unwrap()),
    )
    .unwrap();
    ok(p, &["fk", "--robot", "urdf:formula.urdf#tool", "--q", "q.csv"]);
}

#[test]
fn init_then_run_learns_a_scara_with_continuous_and_prismatic_joints() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    fixture(p, "scara4.urdf");
    let out = ok(p, &["init", "--robot", "urdf:scara4.urdf#tool"]);
    assert!(out.contains("4 joints (j1, j2, j3, j4), hand in 3 dimensions"), "{out}");
    ok(p, &["run", "scara4.toml", "--out", "r", "-q", "--no-plots"]);
    let s = summary(&p.join("r"));
    let test = s["test"]["rmse_m"].as_f64().unwrap();
    assert!(test < 0.004, "test RMSE {test} m");
}

/// `init` refines the prototypes of an arm up to 1 m after 2 000 samples and those of a larger
/// arm earlier, in proportion to its size (`init::refine_after`, docs/design.md §3), and says so.
#[test]
fn init_refines_a_large_arm_s_prototypes_earlier() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    arm6(p);
    fixture(p, "big6.urdf");
    ok(p, &["init", "--robot", ARM6]);
    let small = read(p.join("arm6.toml"));
    assert!(small.contains("\nrefine_after = 2000\n"), "{small}");
    assert!(!small.contains("so earlier"), "{small}");
    ok(p, &["init", "--robot", "urdf:big6.urdf#flange"]);
    let big = read(p.join("big6.toml"));
    assert!(big.contains("\nrefine_after = 700\n"), "{big}");
    assert!(
        big.contains("# 2000 for arms up to 1 m; this arm's size is 2.85 m, so earlier."),
        "{big}"
    );
}

/// `init --agb`: associative goal babbling on the user's own arm. The second home is found by
/// IK on another solution branch for the first home's hand position (on the wall arm: the elbow
/// flipped), and the config takes `baxter-agb`'s network and goal choice; the run answers
/// from both homes, each on its own branch. Measured: seed 1, 2.2 mm test RMSE over both homes,
/// 99.75 % consistent (8 repetitions of seeds 1 / 2001: CHANGELOG.md, "Measurements up to 0.2.0").
#[test]
fn init_agb_finds_a_second_home_on_another_branch_and_learns_both() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    fixture(p, "wall3.urdf");
    fixture(p, "big6.urdf");
    let out = ok(p, &["init", "--robot", "urdf:wall3.urdf#tool", "--agb"]);
    assert!(out.contains("associative goal babbling from two homes"), "{out}");
    let cfg = read(p.join("wall3.toml"));
    let homes: Vec<Vec<f64>> = cfg
        .lines()
        .filter_map(|l| l.strip_prefix("q_home = ["))
        .map(|l| {
            l.trim_end_matches(']')
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(homes.len(), 2, "{cfg}");
    assert!(homes[0][1] * homes[1][1] < 0.0, "the elbow flipped: {homes:?}");
    for line in ["restart_selector = true", "kind = \"goalbabble\"", "p_random = 0.5"] {
        assert!(cfg.contains(line), "{line} in {cfg}");
    }
    ok(p, &["run", "wall3.toml", "--out", "r", "-q", "--no-plots"]);
    let s = summary(&p.join("r"));
    let test = s["oarbf"]["test"]["rmse_m"].as_f64().unwrap();
    let consistency = s["oarbf"]["consistency"].as_f64().unwrap();
    assert!(test < 0.005, "the network's test RMSE {test} m");
    assert!(consistency >= 0.98, "consistency {consistency}");
    // A second home given by hand is checked; an arm without another branch says what to do.
    let e = fails(
        p,
        &[
            "init",
            "--robot",
            "urdf:wall3.urdf#tool",
            "--second-home",
            "0.1,0.2",
            "--force",
        ],
    );
    assert!(
        e.contains("--second-home has 2 values, but the arm has 3 joints"),
        "{e}"
    );
    // An industrial arm whose most comfortable home has one branch within the limits (its
    // elbow-down branch is outside them): `--agb` picks a home that has two, and both homes put
    // the hand at one position. A home given as the config writes it (`1.1, 0.7, …`) is kept.
    ok(p, &["init", "--robot", "urdf:big6.urdf#flange", "--name", "one", "-q"]);
    let one = read(p.join("one.toml"));
    let comfortable = one
        .lines()
        .find_map(|l| l.strip_prefix("q = ["))
        .unwrap()
        .trim_end_matches(']')
        .to_string();
    let e = fails(
        p,
        &[
            "init",
            "--robot",
            "urdf:big6.urdf#flange",
            "--agb",
            "--home-q",
            &comfortable,
            "--force",
        ],
    );
    assert!(
        e.contains("--agb: no second posture") && e.contains("give one with --second-home"),
        "{e}"
    );
    ok(
        p,
        &[
            "init",
            "--robot",
            "urdf:big6.urdf#flange",
            "--agb",
            "--name",
            "two",
            "-q",
        ],
    );
    let two = read(p.join("two.toml"));
    assert!(two.contains("also reaches on another solution branch"), "{two}");
    let homes: Vec<&str> = two
        .lines()
        .filter_map(|l| l.strip_prefix("q_home = ["))
        .map(|l| l.trim_end_matches(']'))
        .collect();
    assert_eq!(homes.len(), 2, "{two}");
    std::fs::write(p.join("homes.csv"), format!("{}\n{}\n", homes[0], homes[1])).unwrap();
    let x = ok(p, &["fk", "--robot", "urdf:big6.urdf#flange", "--q", "homes.csv"]);
    let hands: Vec<Vec<f64>> = x
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let apart: f64 = hands[0]
        .iter()
        .zip(&hands[1])
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    assert!(apart < 1e-3, "the two homes' hands are {apart} m apart: {hands:?}");
    let q: Vec<Vec<f64>> = homes
        .iter()
        .map(|h| h.split(',').map(|v| v.trim().parse().unwrap()).collect())
        .collect();
    let moved = q[0].iter().zip(&q[1]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(moved > 0.5, "the homes are {moved} rad apart at most");
}

/// `init --agb` on the xArm 6: of its candidate second homes (on another branch, kept 2–20 % of
/// every joint range from the limits), the one whose associative goal babbling learns best in a
/// short trial on the model. The posture of most manipulability lies near joint3's limit and
/// learned the network to 13–15 mm (seeds 1, 3 and 7); the trial's choice learns it to 2.4 mm on
/// seed 1 (3.2 mm median of 10 repetitions of seed 21, 2.5 mm noise: docs/results.md).
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn init_agb_chooses_the_xarm6_second_home_by_a_trial_and_learns_from_both_homes() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf/real/xarm6_with_gripper.urdf");
    std::fs::copy(urdf, p.join("xarm6.urdf")).unwrap();
    let out = ok(
        p,
        &["init", "--robot", "urdf:xarm6.urdf#link6", "--agb", "--noise", "0.0025"],
    );
    assert!(
        out.contains("the one whose associative goal babbling learned best in a trial on the model"),
        "{out}"
    );
    ok(
        p,
        &["run", "xarm6.toml", "--seed", "1", "--out", "r", "-q", "--no-plots"],
    );
    let s = summary(&p.join("r"));
    let test = s["oarbf"]["test"]["rmse_m"].as_f64().unwrap();
    let consistency = s["oarbf"]["consistency"].as_f64().unwrap();
    assert!(test < 0.007, "the network's test RMSE from both homes {test} m");
    assert!(consistency >= 0.98, "consistency {consistency}");
}

/// `init --agb` on the 2.9 m industrial arm, whose comfortable home has a single branch: of the
/// candidate pairs of homes, the trial takes one whose first home keeps 15 % of every range from
/// the limits. Measured on seed 1 with 2.5 mm noise: 5.9 mm test RMSE from both homes, against
/// 27.6 mm with the most manipulable pair (5.1 / 14.0 mm mean final validation over 10
/// repetitions of seed 21: CHANGELOG.md).
#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn init_agb_chooses_the_industrial_arm_s_pair_of_homes_by_a_trial() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    fixture(p, "big6.urdf");
    let out = ok(
        p,
        &["init", "--robot", "urdf:big6.urdf#flange", "--agb", "--noise", "0.0025"],
    );
    assert!(out.contains("such pairs of homes"), "{out}");
    ok(
        p,
        &["run", "big6.toml", "--seed", "1", "--out", "r", "-q", "--no-plots"],
    );
    let s = summary(&p.join("r"));
    let test = s["oarbf"]["test"]["rmse_m"].as_f64().unwrap();
    assert!(test < 0.008, "the network's test RMSE from both homes {test} m");
}
