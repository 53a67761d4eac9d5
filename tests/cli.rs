//! The real `goalbabble` binary, run in temporary folders.

use std::path::Path;
use std::process::{Command, Output};

fn goalbabble(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_goalbabble"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = goalbabble(dir, args);
    assert!(
        out.status.success(),
        "goalbabble {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn fails(dir: &Path, args: &[&str]) -> String {
    let out = goalbabble(dir, args);
    assert!(!out.status.success(), "goalbabble {args:?} should have failed");
    String::from_utf8(out.stderr).unwrap()
}

fn read(p: impl AsRef<Path>) -> String {
    std::fs::read_to_string(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

#[test]
fn no_subcommand_runs_the_default_job() {
    let tmp = tempfile::tempdir().unwrap();
    let stdout = ok(tmp.path(), &[]);
    assert!(stdout.contains("planar10 (seed 1): 50000 samples"), "{stdout}");
    let dir = tmp.path().join("results/planar10");
    for f in [
        "epochs.csv",
        "summary.json",
        "model.json",
        "train_targets.csv",
        "test_targets.csv",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let summary: serde_json::Value = serde_json::from_str(&read(dir.join("summary.json"))).unwrap();
    assert_eq!(summary["samples"], 50_000);
    assert!(summary["validation_rmse_m"].as_f64().unwrap() < 0.010);
}

#[test]
fn run_writes_every_result_file_and_the_same_seed_gives_the_same_files() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &'static str, seed: &'static str| {
        [
            "run",
            "--preset",
            "planar10",
            "--seed",
            seed,
            "--set",
            "schedule.epochs=25",
            "--out",
            out,
        ]
    };
    let stdout = ok(tmp.path(), &args("a", "4"));
    assert!(stdout.contains("2500 samples"), "{stdout}");
    assert!(stdout.contains("validation RMSE"), "{stdout}");
    ok(tmp.path(), &args("b", "4"));
    ok(tmp.path(), &args("c", "5"));
    let epochs = read(tmp.path().join("a/epochs.csv"));
    let mut lines = epochs.lines();
    assert_eq!(
        lines.next().unwrap(),
        "epoch,samples,refused,trials,prototypes,val_rmse_m,val_max_m,val_observed_rmse_m,mean_weight,val_rmse_std_m,prototypes_std,reps"
    );
    assert_eq!(lines.count(), 26);
    for f in ["epochs.csv", "model.json", "train_targets.csv", "test_targets.csv"] {
        assert_eq!(
            read(tmp.path().join("a").join(f)),
            read(tmp.path().join("b").join(f)),
            "{f} differs between identical runs"
        );
    }
    assert_ne!(epochs, read(tmp.path().join("c/epochs.csv")));
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("a/summary.json"))).unwrap();
    for key in [
        "samples",
        "prototypes",
        "validation_rmse_m",
        "test_rmse_m",
        "seed",
        "wall_s",
        "goalbabble_version",
        "config",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["seed"], 4);
    assert_eq!(summary["config"]["schedule"]["epochs"], 25);
    // The summary's figures are those of the epoch file's last row.
    let last: Vec<&str> = epochs.lines().last().unwrap().split(',').collect();
    assert_eq!(summary["prototypes"].to_string(), last[4]);
    assert_eq!(summary["validation_rmse_m"].as_f64().unwrap().to_string(), last[5]);
}

#[test]
fn config_presets_print_and_rerun_from_a_file() {
    let tmp = tempfile::tempdir().unwrap();
    let list = ok(tmp.path(), &["presets"]);
    assert!(list.contains("planar10") && list.contains("explauto50"), "{list}");
    let toml = ok(tmp.path(), &["config", "--preset", "planar10"]);
    assert!(toml.contains("[llm]") && toml.contains("eta = 0.9"));
    // A copied, edited config runs: fewer epochs and another name.
    let edited = toml
        .replace("epochs = 500", "epochs = 3")
        .replace("name = \"planar10\"", "name = \"mine\"");
    std::fs::write(tmp.path().join("mine.toml"), edited).unwrap();
    let stdout = ok(tmp.path(), &["run", "mine.toml", "-q"]);
    assert!(stdout.is_empty());
    assert_eq!(read(tmp.path().join("results/mine/epochs.csv")).lines().count(), 5);
    // A partial file: the rest comes from the preset; targets from a CSV beside it.
    std::fs::write(tmp.path().join("goals.csv"), "x,y\n0.0,0.6\n0.3,0.5\n-0.3,0.5\n").unwrap();
    std::fs::write(
        tmp.path().join("partial.toml"),
        "name = \"partial\"\n[schedule]\nepochs = 4\n[train_targets]\nkind = \"csv\"\npath = \"goals.csv\"\nreachable_only = true\n",
    )
    .unwrap();
    ok(tmp.path(), &["run", "partial.toml", "--out", "p"]);
    assert_eq!(read(tmp.path().join("p/train_targets.csv")).lines().count(), 4);
}

#[test]
fn bad_input_gets_an_error_that_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    let e = fails(tmp.path(), &["run", "--set", "llm.radius=-0.1"]);
    assert!(e.contains("llm.radius should be finite and > 0, but is -0.1"), "{e}");
    let e = fails(tmp.path(), &["run", "--set", "llm.speed=2"]);
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = fails(tmp.path(), &["run", "--preset", "nope"]);
    assert!(e.contains("unknown preset \"nope\"") && e.contains("planar10"), "{e}");
    let e = fails(tmp.path(), &["run", "missing.toml"]);
    assert!(e.contains("cannot read missing.toml"), "{e}");
    let e = fails(tmp.path(), &["run", "--set", "home.q=[0.0]"]);
    assert!(e.contains("home.q should have 10 values"), "{e}");
    std::fs::write(tmp.path().join("nan.toml"), "[explore]\nsigma = nan\n").unwrap();
    let e = fails(tmp.path(), &["run", "nan.toml"]);
    assert!(e.contains("explore.sigma should be finite and >= 0, but is NaN"), "{e}");
    std::fs::write(
        tmp.path().join("empty.toml"),
        "[train_targets]\nkind = \"list\"\npoints = []\nreachable_only = false\n",
    )
    .unwrap();
    let e = fails(tmp.path(), &["run", "empty.toml"]);
    assert!(e.contains("train_targets is empty"), "{e}");
    assert!(
        !tmp.path().join("results").exists(),
        "nothing is written for a rejected config"
    );
}

#[test]
fn fk_prints_positions_of_the_preset_arm() {
    let tmp = tempfile::tempdir().unwrap();
    // planar10 points straight up at q = 0; a right angle at joint 6 puts the hand at (-0.5, 0.5).
    std::fs::write(
        tmp.path().join("q.csv"),
        "0,0,0,0,0,0,0,0,0,0\n0,0,0,0,0,1.5707963267948966,0,0,0,0\n",
    )
    .unwrap();
    let out = ok(tmp.path(), &["fk", "--robot", "planar10", "--q", "q.csv"]);
    let rows: Vec<Vec<f64>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(out.lines().next(), Some("x,y"));
    assert!(rows[0][0].abs() < 1e-12 && (rows[0][1] - 1.0).abs() < 1e-12);
    assert!((rows[1][0] + 0.5).abs() < 1e-12 && (rows[1][1] - 0.5).abs() < 1e-12);
    let e = fails(tmp.path(), &["fk", "--robot", "planar10", "--q", "nope.csv"]);
    assert!(e.contains("nope.csv"), "{e}");
    std::fs::write(tmp.path().join("short.csv"), "0,0\n").unwrap();
    let e = fails(tmp.path(), &["fk", "--robot", "planar10", "--q", "short.csv"]);
    assert!(e.contains("line 1 has 2 values, but 10 were expected"), "{e}");
    let e = fails(tmp.path(), &["fk", "--robot", "baxter9", "--q", "short.csv"]);
    assert!(e.contains("unknown preset"), "{e}");
}

#[test]
fn reach_queries_a_saved_model() {
    let tmp = tempfile::tempdir().unwrap();
    ok(tmp.path(), &["run", "--set", "schedule.epochs=200", "--out", "r", "-q"]);
    // The saved model reproduces the run's own evaluation of its training targets.
    let train = read(tmp.path().join("r/train_targets.csv"));
    let targets: String = train
        .lines()
        .skip(1)
        .map(|l| l.split(',').take(2).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    std::fs::write(tmp.path().join("t.csv"), &targets).unwrap();
    let out = ok(
        tmp.path(),
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            "t.csv",
            "--robot",
            "planar10",
        ],
    );
    let mut lines = out.lines();
    assert_eq!(lines.next().unwrap(), "q1,q2,q3,q4,q5,q6,q7,q8,q9,q10,x,y,error_m");
    for (row, want) in lines.zip(train.lines().skip(1)) {
        let got: Vec<&str> = row.split(',').collect();
        let want: Vec<&str> = want.split(',').collect();
        assert_eq!(got[12], want[14], "error column");
        assert_eq!(got[0], want[4], "q1");
    }
    let qs = ok(tmp.path(), &["reach", "--model", "r/model.json", "--targets", "t.csv"]);
    assert!(qs.lines().next().unwrap().ends_with("q10"));
    std::fs::write(tmp.path().join("t3.csv"), "0.1,0.2,0.3\n").unwrap();
    let e = fails(tmp.path(), &["reach", "--model", "r/model.json", "--targets", "t3.csv"]);
    assert!(e.contains("line 1 has 3 values, but 2 were expected"), "{e}");
    std::fs::write(tmp.path().join("bad.json"), "{\"format\": \"something-else\"}").unwrap();
    let e = fails(tmp.path(), &["reach", "--model", "bad.json", "--targets", "t.csv"]);
    assert!(e.contains("not a goalbabble model"), "{e}");
    let model = read(tmp.path().join("r/model.json"));
    std::fs::write(tmp.path().join("cut.json"), &model[..model.len() / 2]).unwrap();
    let e = fails(tmp.path(), &["reach", "--model", "cut.json", "--targets", "t.csv"]);
    assert!(e.contains("not JSON"), "{e}");
    let e = fails(
        tmp.path(),
        &[
            "reach",
            "--model",
            "r/model.json",
            "--targets",
            "t.csv",
            "--robot",
            "explauto50",
        ],
    );
    assert!(e.contains("m = 50") && e.contains("m = 10"), "{e}");
}
