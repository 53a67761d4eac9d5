//! A robot that is not its model: the 6-DoF arm of `tests/urdf/arm6.urdf` as the model, and as
//! the robot the same arm with its joint origins off by up to 1 cm and 1°, and a 10 cm marker the
//! URDF does not have. The run learns on the robot (in process, and over the robot protocol from
//! `serve-sim`), evaluates on it, and its own report must match the truth: the learned inverse
//! executed on the robot without noise.

use std::path::{Path, PathBuf};

use crate::common;
use common::{fails, ok, read};

const ARM6: &str = "tests/urdf/arm6.urdf";
const PERTURB: &str = "origin=0.01&tilt=0.0175&marker=0.1&seed=4";

fn arm6() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(ARM6)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir.join("summary.json"))).unwrap()
}

fn init(dir: &Path) {
    ok(
        dir,
        &[
            "init",
            "--robot",
            &format!("urdf:{}#arm6/tool0", arm6().display()),
            "-q",
        ],
    );
}

fn mm(v: &serde_json::Value) -> f64 {
    1e3 * v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// `goalbabble run arm6.toml` for `epochs` epochs with 2.5 mm noise on `robot` into `out`, no
/// figures, then `extra`; its stdout.
fn run_arm6(p: &Path, epochs: usize, robot: &str, out: &str, extra: &[&str]) -> String {
    let epochs = format!("schedule.epochs={epochs}");
    let args = [
        "run",
        "arm6.toml",
        "--set",
        &epochs,
        "--set",
        "body.noise_sigma=0.0025",
        "--robot",
        robot,
        "--out",
        out,
        "--no-plots",
    ];
    ok(p, &[&args[..], extra].concat())
}

/// The test targets of a run's folder as a plain CSV of positions, for `reach --targets`.
fn targets(dir: &Path) -> String {
    let text = read(dir.join("test_targets.csv"));
    let rows: String = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let path = dir.join("t.csv");
    std::fs::write(&path, rows).unwrap();
    path.display().to_string()
}

/// The RMSE of the `error_m` column of `reach` output.
fn rmse_of_reach(out: &str) -> f64 {
    let mut lines = out.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = head.iter().position(|h| *h == "error_m").unwrap();
    let e: Vec<f64> = lines.map(|l| l.split(',').nth(col).unwrap().parse().unwrap()).collect();
    (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt()
}

#[test]
fn in_process_the_report_is_the_robot_s_truth_and_the_model_figures_say_where_they_were_measured() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    init(p);
    let stdout = run_arm6(p, 60, &format!("model?{PERTURB}"), "r", &[]);
    let s = summary(&p.join("r"));
    let robot = &s["robot"];
    let (report, truth) = (mm(&robot["test"]["rmse_m"]), mm(&robot["test"]["true_rmse_m"]));
    let observed = mm(&robot["test"]["observed_rmse_m"]);
    // 6 000 samples: the robot learned to a few mm; the model is 10 cm away.
    assert!(truth < 8.0, "{stdout}");
    eprintln!("in process: report {report:.2} mm, truth {truth:.2} mm, observed {observed:.2} mm");
    assert!(
        (report - truth).abs() <= 0.15 * truth,
        "report {report} mm, truth {truth} mm"
    );
    assert!(observed > report, "the noise makes the observed figure larger");
    assert!((mm(&robot["noise_sigma_m"]) - 2.5).abs() < 0.3, "{robot}");
    assert!(mm(&robot["home_offset_m"]) > 50.0, "{robot}");
    assert!(robot["eval_share"].as_f64().unwrap() <= 0.1 + 1e-9, "{robot}");
    assert!(mm(&s["test"]["rmse_m"]) > 50.0, "the model's figure is the model's");
    assert!(
        stdout.contains("on the model (the config's body, not the robot): test RMSE"),
        "{stdout}"
    );
    assert!(stdout.contains("on the robot: test RMSE"), "{stdout}");
    let rows = read(p.join("r/robot.csv"));
    assert!(rows.starts_with("epoch,samples,eval_movements,targets,observed_rmse_m,rmse_m,true_rmse_m\n"));
    assert!(rows.lines().count() > 3, "{rows}");
    // The same robot as a URDF file executes the learned inverse to the same truth.
    let reach = ok(
        p,
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            &targets(&p.join("r")),
            "--robot",
            &format!("urdf:{}#arm6/tool0?{PERTURB}", arm6().display()),
        ],
    );
    assert!((1e3 * rmse_of_reach(&reach) - truth).abs() < 0.01, "{truth}");
}

#[test]
fn over_the_protocol_the_report_matches_the_served_robot_and_sensor_faults_are_survived() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    init(p);
    let robot = format!(
        "urdf:{}#arm6/tool0?{PERTURB}&outliers=0.01&dropped=0.02",
        arm6().display()
    );
    let exec = format!(
        "exec:{} serve-sim --stdio --robot {robot} --noise 0.0025 --seed 7",
        env!("CARGO_BIN_EXE_goalbabble")
    );
    let stdout = ok(
        p,
        &[
            "run",
            "arm6.toml",
            "--set",
            "schedule.epochs=60",
            "--robot",
            &exec,
            "--out",
            "r",
            "--no-plots",
        ],
    );
    assert!(
        stdout.contains("learning the robot, not the model")
            || read(p.join("r/summary.json")).contains("home_offset_m")
    );
    let s = summary(&p.join("r"));
    let report = mm(&s["robot"]["test"]["rmse_m"]);
    assert!(
        s["robot"]["test"].get("true_rmse_m").is_none(),
        "a remote robot has no truth to give"
    );
    assert!(
        s["refused"].as_u64().unwrap() > 50,
        "dropped observations are skipped: {}",
        s["refused"]
    );
    // The truth: the learned inverse executed on the same robot without noise or faults.
    let reach = ok(
        p,
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            &targets(&p.join("r")),
            "--robot",
            &format!("urdf:{}#arm6/tool0?{PERTURB}", arm6().display()),
        ],
    );
    let truth = 1e3 * rmse_of_reach(&reach);
    assert!(truth < 10.0, "{truth} mm\n{stdout}");
    eprintln!("over the protocol: report {report:.2} mm, truth {truth:.2} mm");
    // The noise removal in quadrature is itself uncertain: with 100 targets and σ = 2.5 mm by
    // about 0.3 mm (one standard deviation), whatever the truth; 15 % of it on top.
    assert!(
        (report - truth).abs() <= 0.15 * truth + 0.3,
        "report {report} mm, truth {truth} mm"
    );
}

#[test]
fn a_run_on_the_model_writes_what_it_always_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    ok(
        p,
        &["run", "--set", "schedule.epochs=3", "--out", "m", "--no-plots", "-q"],
    );
    assert!(!p.join("m/robot.csv").exists());
    assert!(summary(&p.join("m")).get("robot").is_none());
    // `--robot model` with no perturbation is the model, but a robot all the same: measured on it.
    ok(
        p,
        &[
            "run",
            "--set",
            "schedule.epochs=3",
            "--robot",
            "model",
            "--out",
            "r",
            "--no-plots",
            "-q",
        ],
    );
    let s = summary(&p.join("r"));
    assert!(mm(&s["robot"]["home_offset_m"]) < 1e-9);
    assert!((mm(&s["robot"]["test"]["rmse_m"]) - mm(&s["test"]["rmse_m"])).abs() < 1e-6);
}

#[test]
fn bad_robot_specs_say_what_was_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let e = fails(p, &["run", "--robot", "model?bogus=1", "-q"]);
    assert!(e.contains("bogus") && e.contains("origin, tilt"), "{e}");
    let e = fails(p, &["run", "--robot", "model?origin=abc", "-q"]);
    assert!(e.contains("origin should be a number, but is \"abc\""), "{e}");
    let e = fails(p, &["run", "--robot", "model?origin=-0.1", "-q"]);
    assert!(e.contains("origin should be finite and >= 0, but is -0.1"), "{e}");
    let e = fails(p, &["run", "--robot", "model?marker=0.1", "-q"]);
    assert!(e.contains("marker need a 3-D chain"), "{e}");
    let e = fails(p, &["fk", "--robot", "model?origin=0.01", "--q", "q.csv"]);
    assert!(e.contains("`model` names the config's own body"), "{e}");
    let e = fails(p, &["run", "--robot", "baxter-left?origin=0.01", "-q"]);
    assert!(e.contains("robot.body has m = 7") && e.contains("m = 10"), "{e}");
}

#[test]
fn a_run_bounded_by_samples_stops_saved_and_resumes_to_the_same_model() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let set = ["--set", "schedule.epochs=50", "--no-plots", "-q"];
    ok(p, &[&["run", "--out", "whole"][..], &set].concat());
    let out = common::goalbabble(
        p,
        &[&["run", "--out", "part", "--max-samples", "1500"][..], &set].concat(),
    );
    assert!(out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("stopped by --max-samples after 1500 samples in this session (1500 in all, of 5000)"),
        "{e}"
    );
    assert!(!p.join("part/model.json").exists() && p.join("part/checkpoint.json").exists());
    ok(p, &["resume", "part", "--max-samples", "2000", "-q", "--no-plots"]);
    assert!(!p.join("part/model.json").exists());
    ok(p, &["resume", "part", "-q", "--no-plots"]);
    assert_eq!(read(p.join("part/model.json")), read(p.join("whole/model.json")));
    assert_eq!(read(p.join("part/epochs.csv")), read(p.join("whole/epochs.csv")));
    let e = fails(p, &["run", "--out", "x", "--max-minutes", "0", "-q"]);
    assert!(
        e.contains("--max-minutes should be a number of minutes > 0, but is 0"),
        "{e}"
    );
}

#[test]
fn a_start_from_the_model_reaches_the_robot_sooner_than_a_start_from_the_home() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    init(p);
    // With the gradient step and planar10's width that goes with it (the RLS fit learns from the
    // home so fast that both starts are at 10.5 / 10.8 mm after 500 samples: docs/results.md,
    // "Starting from the model").
    let truth = |start: &str, out: &str| {
        let start = format!("start=\"{start}\"");
        let fit = [
            "--set",
            "llm.fit=\"gradient\"",
            "--set",
            "llm.width=0.1",
            "--set",
            &start,
            "-q",
        ];
        run_arm6(p, 5, &format!("model?{PERTURB}"), out, &fit);
        mm(&summary(&p.join(out))["robot"]["test"]["true_rmse_m"])
    };
    // 500 samples on the robot 10 cm and 1 cm / 1° off its model: measured 11.8 mm from the
    // model against 26.8 mm from the home.
    let (model, home) = (truth("model", "m"), truth("home", "h"));
    assert!(
        model < 13.0 && model < 0.6 * home,
        "from the model {model} mm, from the home {home} mm"
    );
    let e = fails(p, &["run", "--preset", "explauto50", "--set", "start=\"model\"", "-q"]);
    assert!(e.contains("a start LLM needs the LLM, not the sample memory"), "{e}");
    let e = fails(p, &["run", "--set", "start=\"urdf\"", "-q"]);
    assert!(e.contains("start") && e.contains("home") && e.contains("model"), "{e}");
}

#[test]
fn bench_on_a_robot_prints_the_truth_the_report_and_the_baselines() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    init(p);
    let out = ok(
        p,
        &[
            "bench",
            "arm6.toml",
            "--reps",
            "2",
            "--set",
            "schedule.epochs=40",
            "--set",
            "body.noise_sigma=0.0025",
            "--robot",
            &format!("model?{PERTURB}"),
        ],
    );
    let row = out.lines().filter(|l| l.starts_with("| arm6 |")).nth(1).expect(&out);
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    let (truth, report) = (cells[3].parse::<f64>().unwrap(), cells[5].parse::<f64>().unwrap());
    assert!(truth < 10.0 && (report - truth).abs() < 0.2 * truth, "{row}");
    assert!(
        cells[7].starts_with("92.3"),
        "the URDF's IK misses by the marker: {row}"
    );
    // A rigid robot's errors are geometric: the calibration baseline nails them.
    assert!(cells[8].parse::<f64>().unwrap() < 1.0, "{row}");
}

#[test]
fn a_run_on_a_faulty_robot_cut_short_and_resumed_writes_the_same_files() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    init(p);
    let robot = format!("model?{PERTURB}&outliers=0.01&dropped=0.02");
    let run = |out: &str, extra: &[&str]| run_arm6(p, 30, &robot, out, &[&["-q"][..], extra].concat());
    run("whole", &[]);
    run("part", &["--max-samples", "1234"]);
    assert!(!p.join("part/robot.csv").exists());
    ok(p, &["resume", "part", "-q", "--no-plots"]);
    for f in ["model.json", "epochs.csv", "robot.csv", "test_targets.csv"] {
        assert_eq!(read(p.join("part").join(f)), read(p.join("whole").join(f)), "{f}");
    }
}
