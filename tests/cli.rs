//! The real `goalbabble` binary, run in temporary folders.

use crate::common;
use common::{fails, ok, read};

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
    assert!(summary["validation"]["rmse_m"].as_f64().unwrap() < 0.010);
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
    assert_eq!(lines.next().unwrap(), goalbabble_lab::files::epochs::HEADER);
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
        "validation",
        "test",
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
    assert_eq!(summary["validation"]["rmse_m"].as_f64().unwrap().to_string(), last[5]);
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
    // A header that names one joint twice and leaves one out is refused, not read in order.
    let q: Vec<String> = (1..=10).map(|j| format!("q{}", if j == 2 { 1 } else { j })).collect();
    std::fs::write(
        tmp.path().join("dup.csv"),
        format!("{}\n{}\n", q.join(","), ["0"; 10].join(",")),
    )
    .unwrap();
    let e = fails(tmp.path(), &["fk", "--robot", "planar10", "--q", "dup.csv"]);
    assert!(e.contains("names the column \"q1\" twice"), "{e}");
    // A posture too large to compute with is refused, not printed as NaN.
    std::fs::write(tmp.path().join("huge.csv"), format!("{}\n", ["1e308"; 10].join(","))).unwrap();
    let e = fails(tmp.path(), &["fk", "--robot", "planar10", "--q", "huge.csv"]);
    assert!(e.contains("--q row 1: the posture gives no finite position"), "{e}");
    // Its warning writes the number as 1e308, not with 309 digits.
    assert!(e.contains("q1 = 1e308 is outside its limits"), "{e}");
    assert!(!e.contains("100000000000"), "{e}");
    let e = fails(tmp.path(), &["fk", "--robot", "baxter9", "--q", "short.csv"]);
    assert!(e.contains("unknown robot \"baxter9\""), "{e}");
    assert!(e.contains("urdf:PATH#END_LINK or a preset's name (planar10"), "{e}");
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

#[test]
fn repetitions_write_one_folder_each_and_their_means() {
    let tmp = tempfile::tempdir().unwrap();
    let stdout = ok(
        tmp.path(),
        &["run", "--reps", "3", "--set", "schedule.epochs=8", "--out", "reps"],
    );
    assert!(stdout.contains("3 repetitions"), "{stdout}");
    ok(
        tmp.path(),
        &["run", "--set", "schedule.epochs=8", "--out", "single", "-q"],
    );
    // Repetition 0 is the single run of the same seed; repetition 1 differs.
    let rep0 = read(tmp.path().join("reps/rep-000/epochs.csv"));
    assert_eq!(rep0, read(tmp.path().join("single/epochs.csv")));
    assert_ne!(rep0, read(tmp.path().join("reps/rep-001/epochs.csv")));
    let reps = read(tmp.path().join("reps/reps.csv"));
    assert_eq!(reps.lines().count(), 4);
    assert!(reps.starts_with("rep,seed,samples,prototypes,val_rmse_m,test_rmse_m"));
    // The mean in epochs.csv is the mean of the three repetitions' final validation RMSEs.
    let finals: Vec<f64> = reps
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().parse().unwrap())
        .collect();
    let mean = finals.iter().sum::<f64>() / 3.0;
    let last = read(tmp.path().join("reps/epochs.csv"))
        .lines()
        .last()
        .unwrap()
        .to_string();
    let cols: Vec<&str> = last.split(',').collect();
    assert!((cols[5].parse::<f64>().unwrap() - mean).abs() < 1e-12);
    assert_eq!(cols[12], "3");
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("reps/summary.json"))).unwrap();
    assert_eq!(summary["reps"], 3);
    assert_eq!(summary["kind"], "repetitions");
    assert!((summary["validation"]["mean_m"].as_f64().unwrap() - mean).abs() < 1e-12);
    let median = goalbabble_lab::stats::median(&finals);
    assert!((summary["validation"]["median_m"].as_f64().unwrap() - median).abs() < 1e-12);
    assert!(summary.get("oarbf").is_none(), "no OARBF here");
}

fn without_wall(csv: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let timed: Vec<usize> = ["wall_s", "eval_s"]
        .iter()
        .map(|t| header.iter().position(|c| c == t).unwrap())
        .collect();
    csv.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let kept: Vec<&str> = f
                .iter()
                .enumerate()
                .filter(|(i, _)| !timed.contains(i))
                .map(|(_, v)| *v)
                .collect();
            kept.join(",")
        })
        .collect()
}

#[test]
fn table1_runs_and_sharded_runs_merge_into_the_same_table() {
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "table1",
        "--reps",
        "3",
        "--methods",
        "random,re-prog",
        "--set",
        "schedule.epochs=6",
        "-q",
    ];
    let with = |extra: &[&'static str]| base.iter().copied().chain(extra.iter().copied()).collect::<Vec<_>>();
    ok(tmp.path(), &with(&["--out", "whole"]));
    let whole = read(tmp.path().join("whole/table1.csv"));
    let header = whole.lines().next().unwrap();
    for col in [
        "method",
        "val_rmse_mm",
        "test_rmse_mm",
        "std_mm",
        "converge_epoch",
        "missed_targets",
        "wall_s",
    ] {
        assert!(header.split(',').any(|c| c == col), "table1.csv lacks {col}: {header}");
    }
    assert_eq!(whole.lines().count(), 3);
    assert!(read(tmp.path().join("whole/table1.md")).contains("| Original GB (random selection) | 3 |"));
    ok(tmp.path(), &with(&["--out", "s0", "--shard", "0/2"]));
    ok(tmp.path(), &with(&["--out", "s1", "--shard", "1/2"]));
    assert!(!tmp.path().join("s0/table1.csv").exists(), "a shard writes no table");
    assert!(tmp.path().join("s0/random/rep-000").is_dir() && tmp.path().join("s1/random/rep-001").is_dir());
    ok(tmp.path(), &["merge", "s0", "s1", "--out", "merged", "-q"]);
    assert_eq!(
        without_wall(&whole),
        without_wall(&read(tmp.path().join("merged/table1.csv")))
    );
    // The same shard twice, or nothing to merge: clear errors.
    let e = fails(tmp.path(), &["merge", "s0", "s0"]);
    assert!(e.contains("repetition 0 of row random is there twice"), "{e}");
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    let e = fails(tmp.path(), &["merge", "empty"]);
    assert!(e.contains("no repetitions found"), "{e}");
    let e = fails(tmp.path(), &["table1", "--shard", "2/2"]);
    assert!(e.contains("--shard should be I/N with 0 <= I < N"), "{e}");
    let e = fails(tmp.path(), &["table1", "--methods", "best"]);
    assert!(e.contains("unknown row \"best\""), "{e}");
}

#[test]
fn tune_searches_and_writes_its_trace() {
    let tmp = tempfile::tempdir().unwrap();
    let stdout = ok(
        tmp.path(),
        &[
            "tune",
            "--preset",
            "planar10",
            "--param",
            "llm.eta=0.5..2.5",
            "--param",
            "explore.sigma=0.05..0.2",
            "--seeds",
            "1,2",
            "--budget",
            "5",
            "--set",
            "schedule.epochs=10",
            "--out",
            "t",
        ],
    );
    assert!(stdout.contains("best: --set llm.eta="), "{stdout}");
    // The objective and the report on seeds it was not tuned on.
    assert!(
        stdout.contains("mean+std of the validation RMSEs over the tuning seeds 1,2"),
        "{stdout}"
    );
    assert!(
        stdout.contains("on the reporting seeds 2001,2002,2003,2004,2005,2006,2007,2008 (not tuned on):"),
        "{stdout}"
    );
    assert!(
        stdout.contains("  start: mean+std ") && stdout.contains("  best:  mean+std "),
        "{stdout}"
    );
    let trace = read(tmp.path().join("t/tune.csv"));
    assert_eq!(
        trace.lines().next().unwrap(),
        "eval,llm.eta,explore.sigma,objective_m,step,improved"
    );
    assert_eq!(trace.lines().count(), 6);
    // The first evaluation is the preset's own point.
    assert!(trace.lines().nth(1).unwrap().starts_with("1,0.9,0.1,"));
    let e = fails(
        tmp.path(),
        &[
            "tune",
            "--param",
            "llm.eta=0.5..1",
            "--seeds",
            "1,2",
            "--report-seeds",
            "2,3",
        ],
    );
    assert!(
        e.contains("--report-seeds should be at least one seed apart from the tuning seeds, but 2 is a tuning seed"),
        "{e}"
    );
    let e = fails(
        tmp.path(),
        &["tune", "--param", "llm.eta=0.5..1", "--objective", "median"],
    );
    assert!(e.contains("--objective should be mean, mean+std"), "{e}");
    let e = fails(tmp.path(), &["tune", "--param", "llm.eta=1..0.5"]);
    assert!(e.contains("--param should be KEY=LO..HI with LO < HI"), "{e}");
    let e = fails(tmp.path(), &["tune", "--param", "llm.nothing=0..1"]);
    assert!(e.contains("the config has no field llm.nothing"), "{e}");
    let e = fails(tmp.path(), &["tune", "--param", "selector.kind=0..1"]);
    assert!(e.contains("not a number"), "{e}");
}

#[test]
fn reach_queries_an_oarbf_from_start_postures() {
    let tmp = tempfile::tempdir().unwrap();
    let up = "[-0.695,-0.695,0.378,0.378,0.378,0.378,0.378,0.378,0.378,0.378]";
    let down = "[0.695,0.695,-0.378,-0.378,-0.378,-0.378,-0.378,-0.378,-0.378,-0.378]";
    let phases = format!("phase=[{{q_home={up},epochs=60}},{{q_home={down},epochs=60}}]");
    let stdout = ok(
        tmp.path(),
        &[
            "run",
            "--preset",
            "planar10-agb-paper",
            "--set",
            "schedule.epochs=120",
            "--set",
            &phases,
            "--out",
            "agb",
        ],
    );
    assert!(stdout.contains("OARBF:") && stdout.contains("consistent"), "{stdout}");
    let summary: serde_json::Value = serde_json::from_str(&read(tmp.path().join("agb/summary.json"))).unwrap();
    for key in ["neurons", "train", "test", "consistency"] {
        assert!(summary["oarbf"].get(key).is_some(), "summary.json lacks oarbf.{key}");
    }
    assert!(read(tmp.path().join("agb/oarbf_queries.csv"))
        .starts_with("set,target,start,error_m,consistent,converged,iterations,residual,own_solution_rad,other_solution_rad,solutions_apart_rad,q1"));
    std::fs::write(tmp.path().join("t.csv"), "0,0.6\n0.3,0.5\n-0.3,0.5\n").unwrap();
    std::fs::write(
        tmp.path().join("up.csv"),
        up.trim_matches(['[', ']']).to_string() + "\n",
    )
    .unwrap();
    std::fs::write(
        tmp.path().join("down.csv"),
        down.trim_matches(['[', ']']).to_string() + "\n",
    )
    .unwrap();
    let query = |start: &str| {
        ok(
            tmp.path(),
            &[
                "reach",
                "--model",
                "agb/model.json",
                "--targets",
                "t.csv",
                "--robot",
                "planar10",
                "--start",
                start,
            ],
        )
    };
    let (a, b) = (query("up.csv"), query("down.csv"));
    assert!(a
        .lines()
        .next()
        .unwrap()
        .ends_with("error_m,converged,iterations,residual"));
    let curvature = |row: &str| {
        row.split(',')
            .skip(1)
            .take(9)
            .map(|v| v.parse::<f64>().unwrap())
            .sum::<f64>()
    };
    for (ra, rb) in a.lines().skip(1).zip(b.lines().skip(1)) {
        // Same target, two starts: the two solution branches.
        assert!(curvature(ra) > 0.0 && curvature(rb) < 0.0, "{ra}\n{rb}");
    }
    std::fs::write(
        tmp.path().join("two.csv"),
        format!("{}\n{}\n", up.trim_matches(['[', ']']), down.trim_matches(['[', ']'])),
    )
    .unwrap();
    let e = fails(
        tmp.path(),
        &[
            "reach",
            "--model",
            "agb/model.json",
            "--targets",
            "t.csv",
            "--start",
            "two.csv",
        ],
    );
    assert!(e.contains("has 2 rows, but there are 3 targets"), "{e}");
    ok(
        tmp.path(),
        &["run", "--set", "schedule.epochs=2", "--out", "plain", "-q"],
    );
    let e = fails(
        tmp.path(),
        &[
            "reach",
            "--model",
            "plain/model.json",
            "--targets",
            "t.csv",
            "--start",
            "up.csv",
        ],
    );
    assert!(e.contains("needs a model with an OARBF"), "{e}");
    let e = fails(
        tmp.path(),
        &["run", "--preset", "planar10-agb-paper", "--set", "schedule.epochs=100"],
    );
    assert!(
        e.contains("schedule.epochs should be the phases' total (500), but is 100"),
        "{e}"
    );
}

#[test]
fn fk_on_urdf_files_and_the_built_in_baxter() {
    let tmp = tempfile::tempdir().unwrap();
    let urdf = r#"<robot name="two"><link name="base"/><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#;
    std::fs::write(tmp.path().join("two.urdf"), urdf).unwrap();
    std::fs::write(tmp.path().join("q2.csv"), "q1,q2\n1.5707963267948966,0\n").unwrap();
    let out = ok(tmp.path(), &["fk", "--robot", "urdf:two.urdf#b", "--q", "q2.csv"]);
    let row: Vec<f64> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(out.lines().next(), Some("x,y,z"));
    assert!(
        row[0].abs() < 1e-12 && (row[1] - 0.5).abs() < 1e-12 && row[2].abs() < 1e-12,
        "{row:?}"
    );
    let e = fails(tmp.path(), &["fk", "--robot", "urdf:two.urdf#hand", "--q", "q2.csv"]);
    assert!(e.contains("no link named \"hand\"; the links are: base, a, b"), "{e}");
    let e = fails(tmp.path(), &["fk", "--robot", "urdf:two.urdf", "--q", "q2.csv"]);
    assert!(e.contains("should be urdf:PATH#END_LINK"), "{e}");
    std::fs::write(tmp.path().join("arm.urdf.xacro"), "<robot/>").unwrap();
    let e = fails(tmp.path(), &["fk", "--robot", "urdf:arm.urdf.xacro#b", "--q", "q2.csv"]);
    assert!(e.contains("expand it to plain URDF first"), "{e}");
    std::fs::write(tmp.path().join("q7.csv"), "0,0,0,0,0,0,0\n").unwrap();
    let out = ok(tmp.path(), &["fk", "--robot", "baxter-left", "--q", "q7.csv"]);
    let row: Vec<f64> = out
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(row[0] > 0.5 && row[1] > 0.5, "{row:?}");
}

#[test]
fn bad_robot_flags_say_what_is_expected() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let e = fails(p, &["run", "--robot", "baxter9", "-q"]);
    assert!(e.contains("should be tcp://HOST:PORT or exec:COMMAND ARGS"), "{e}");
    let e = fails(p, &["run", "--robot", "tcp://127.0.0.1:1", "--reps", "2", "-q"]);
    assert!(e.contains("takes a single run"), "{e}");
    let e = fails(p, &["run", "--checkpoint-interval=-1", "-q"]);
    assert!(
        e.contains("--checkpoint-interval should be a number of seconds >= 0, but is -1"),
        "{e}"
    );
    let e = fails(p, &["run", "--robot", "tcp://127.0.0.1:1", "--timeout-s", "0.2", "-q"]);
    assert!(e.contains("unreachable") && e.contains("127.0.0.1:1"), "{e}");
    let e = fails(p, &["serve-sim", "--robot", "planar10", "--refuse-rate", "2"]);
    assert!(e.contains("--refuse-rate should be in [0, 1], but is 2"), "{e}");
    let e = fails(p, &["resume", "nowhere"]);
    assert!(e.contains("nowhere/checkpoint.json"), "{e}");
}

#[test]
fn bench_prints_the_learning_table_for_presets_and_files() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("mine.toml"),
        "preset = \"planar10-paper\"\nname = \"mine\"\n",
    )
    .unwrap();
    let out = ok(
        tmp.path(),
        &[
            "bench",
            "planar10",
            "mine.toml",
            "--reps",
            "2",
            "--set",
            "schedule.epochs=40",
            "--out",
            "b.md",
        ],
    );
    assert!(
        out.contains("| case | reps | 1k | 3.5k | 10k | 20k | 50k | to 10 mm |"),
        "{out}"
    );
    let row = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("| {name} |")))
            .unwrap_or_else(|| panic!("no row {name}: {out}"))
            .to_string()
    };
    // 4 000 samples: the 1k and 3.5k columns are filled, 10k and beyond are not.
    let cells: Vec<String> = row("planar10").split('|').map(|c| c.trim().to_string()).collect();
    assert_eq!(cells[2], "2");
    assert!(
        cells[3].parse::<f64>().is_ok() && cells[4].parse::<f64>().is_ok(),
        "{cells:?}"
    );
    assert_eq!(cells[5], "–");
    // goalbabble's defaults beat the paper's scheme after 3 500 samples.
    let paper: Vec<String> = row("mine").split('|').map(|c| c.trim().to_string()).collect();
    assert!(
        cells[4].parse::<f64>().unwrap() < paper[4].parse::<f64>().unwrap(),
        "{out}"
    );
    assert_eq!(read(tmp.path().join("b.md")), out);
    let e = fails(tmp.path(), &["bench", "nothing-like-this"]);
    assert!(
        e.contains("\"nothing-like-this\" is neither a preset nor a config file"),
        "{e}"
    );
}

#[test]
fn compare_prints_each_preset_beside_the_reference_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = ok(
        tmp.path(),
        &[
            "compare",
            "--rows",
            "explauto50,baxter-agb",
            "--reps",
            "2",
            "--out",
            "c.md",
        ],
    );
    assert!(out.contains(goalbabble_lab::compare::HEADER), "{out}");
    for preset in [
        "| explauto50-paper | 2 |",
        "| baxter-agb-paper | 2 |",
        "| baxter-agb | 2 |",
    ] {
        assert!(out.contains(preset), "{preset} in {out}");
    }
    assert!(out.contains("explauto 1.4 (nearest neighbour"), "{out}");
    assert!(!out.contains("NaN") && !out.contains("inf"), "{out}");
    assert_eq!(read(tmp.path().join("c.md")), out);
    let err = fails(tmp.path(), &["compare", "--rows", "agb-random,nope"]);
    assert!(
        err.contains("unknown experiment \"nope\"") && err.contains("agb-random, agb-interest"),
        "{err}"
    );
}
