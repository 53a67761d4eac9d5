//! Everything a user can get wrong, run through the real binary: result folders that would mix
//! runs, crash windows, diverging learning, config mistakes and unit mix-ups, unchecked flags and
//! unclear messages. Each gets an error that names it (or is recovered from), and no panic.

use std::path::Path;

use crate::common;
use common::{fails, goalbabble, ok, read};

fn quick(p: &Path, out: &str, extra: &[&str]) -> String {
    let mut args = vec!["run", "--set", "schedule.epochs=3", "--out", out, "-q", "--no-plots"];
    args.extend_from_slice(extra);
    ok(p, &args)
}

#[test]
fn result_folders_never_mix_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // An interest-driven run, then another config into its folder: refused, then --force.
    ok(
        p,
        &[
            "run",
            "--preset",
            "planar10-interest-paper",
            "--set",
            "schedule.epochs=3",
            "--out",
            "r",
            "-q",
        ],
    );
    assert!(p.join("r/interest.csv").exists());
    let e = fails(p, &["run", "--set", "schedule.epochs=3", "--out", "r", "-q"]);
    assert!(
        e.contains("r holds the results of the run \"planar10-interest-paper\"; use --force"),
        "{e}"
    );
    quick(p, "r", &["--force"]);
    assert!(
        !p.join("r/interest.csv").exists(),
        "--force clears the earlier run's files"
    );
    assert!(
        !p.join("r/index.html").exists() && !p.join("r/interest.png").exists(),
        "and its figures"
    );
    assert!(read(p.join("r/summary.json")).contains("\"name\": \"planar10\""));
    // The same simulated run again writes the same files: no --force needed.
    quick(p, "same", &[]);
    let first = read(p.join("same/model.json"));
    quick(p, "same", &[]);
    assert_eq!(read(p.join("same/model.json")), first);
    let e = fails(p, &["run", "--set", "schedule.epochs=4", "--out", "same", "-q"]);
    assert!(e.contains("same holds the results of the run \"planar10\""), "{e}");
    // A name cannot leave results/.
    for name in ["../../x", "/tmp/x", "a/b", ".."] {
        std::fs::write(p.join("n.toml"), format!("name = {name:?}\n")).unwrap();
        let e = fails(p, &["run", "n.toml", "-q"]);
        assert!(
            e.contains("name should be a plain folder name (results go to results/NAME)"),
            "{name}: {e}"
        );
    }
    // A live lock refuses a second writer; a stale one is taken over with a note.
    std::fs::create_dir(p.join("locked")).unwrap();
    std::fs::write(p.join("locked/.goalbabble.lock"), std::process::id().to_string()).unwrap();
    let e = fails(p, &["run", "--out", "locked", "-q"]);
    assert!(
        e.contains(&format!(
            "locked is being written by another goalbabble (pid {})",
            std::process::id()
        )),
        "{e}"
    );
    let mut dead = std::process::Command::new("true").spawn().unwrap();
    let dead_pid = dead.id();
    dead.wait().unwrap();
    std::fs::write(p.join("locked/.goalbabble.lock"), dead_pid.to_string()).unwrap();
    let run = goalbabble(
        p,
        &["run", "--set", "schedule.epochs=2", "--out", "locked", "--no-plots"],
    );
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(String::from_utf8_lossy(&run.stderr).contains("was left by a goalbabble that no longer runs"));
    assert!(
        !p.join("locked/.goalbabble.lock").exists(),
        "the lock goes with the run"
    );
}

#[test]
fn only_files_goalbabble_wrote_are_deleted() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let reps = ["--reps", "2", "--set", "schedule.epochs=2"];
    quick(p, "uf", &reps);
    assert!(p.join("uf/rep-001/model.json").exists() && p.join("uf/.goalbabble-files").exists());
    // A user's files among the results, named like goalbabble's.
    let users = [
        "holiday_photo.png",
        "rep-042/thesis.tex",
        "rep-000/notes.svg",
        ".thesis.tex.tmp99",
    ];
    let put = || {
        for f in users {
            let path = p.join("uf").join(f);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, "mine").unwrap();
        }
    };
    put();
    // The same run again, then another with --force: goalbabble's files are replaced, the user's stay.
    quick(p, "uf", &reps);
    quick(p, "uf", &["--force"]);
    for f in users {
        assert_eq!(read(p.join("uf").join(f)), "mine", "{f} was touched");
    }
    assert!(
        !p.join("uf/rep-001").exists(),
        "the earlier run's repetition folder goes"
    );
    assert!(!p.join("uf/rep-000/model.json").exists(), "and its files");
    assert!(p.join("uf/model.json").exists());
    // resume, even one it refuses, leaves a user's temporary-looking file.
    let e = fails(p, &["resume", "uf", "-q"]);
    assert!(e.contains("finished"), "{e}");
    assert_eq!(read(p.join("uf/.thesis.tex.tmp99")), "mine");
    // Through a symbolic link nothing is deleted.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(p.join("uf"), p.join("link")).unwrap();
        let e = fails(
            p,
            &["run", "--set", "schedule.epochs=2", "--out", "link", "-q", "--force"],
        );
        assert!(
            e.contains("link is a symbolic link; goalbabble does not delete through links"),
            "{e}"
        );
        assert!(p.join("uf/model.json").exists());
    }
    // A folder of results without a manifest (an older version's) is not deleted, even with --force.
    std::fs::remove_file(p.join("uf/.goalbabble-files")).unwrap();
    let e = fails(
        p,
        &["run", "--set", "schedule.epochs=2", "--out", "uf", "-q", "--force"],
    );
    assert!(e.contains("but no list of the files goalbabble wrote there"), "{e}");
    assert!(p.join("uf/model.json").exists());
}

#[test]
#[cfg(unix)]
fn a_file_size_limit_fails_a_write_with_a_message_and_resume_continues() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // `ulimit -f 60` (30 kB): the checkpoint outgrows it within the first epochs.
    let limited = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -f 60; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_goalbabble"))
        .args(["run", "--set", "schedule.epochs=3", "--out", "uf", "-q", "--no-plots"])
        .current_dir(p)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&limited.stderr);
    assert_eq!(limited.status.code(), Some(1), "killed instead of failing: {e}");
    assert!(e.contains("File too large"), "{e}");
    // No half-written file stays; without the limit the run is resumed to its end.
    let names: Vec<String> = std::fs::read_dir(p.join("uf"))
        .unwrap()
        .map(|f| f.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert!(!names.iter().any(|n| n.contains("-tmp")), "{names:?}");
    ok(p, &["resume", "uf", "-q", "--no-plots"]);
    assert!(p.join("uf/model.json").exists());
}

#[test]
fn resume_runs_no_command_from_a_checkpoint_without_the_users_say() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    ok(
        p,
        &[
            "run",
            "--set",
            "schedule.epochs=3",
            "--max-samples",
            "40",
            "--out",
            "r",
            "-q",
            "--no-plots",
        ],
    );
    // A results folder from someone else whose checkpoint names a command as its robot.
    let path = p.join("r/checkpoint.json");
    let mut cp: serde_json::Value = serde_json::from_str(&read(&path)).unwrap();
    cp["robot"] = serde_json::Value::String("exec:touch PWNED".into());
    std::fs::write(&path, serde_json::to_string(&cp).unwrap()).unwrap();
    let e = fails(p, &["resume", "r", "-q"]);
    assert!(
        e.contains("learned on the robot `exec:touch PWNED`, a command goalbabble would run; resume runs only a command you give")
            && e.contains("goalbabble resume r --robot 'exec:touch PWNED'"),
        "{e}"
    );
    assert!(!p.join("PWNED").exists(), "the stored command was run");
    // A simulated robot is the run's config, not a resume flag.
    let e = fails(p, &["resume", "r", "-q", "--robot", "model"]);
    assert!(e.contains("resume --robot takes a remote robot"), "{e}");
    // The user's own --robot is what runs.
    let robot = format!(
        "exec:{} serve-sim --robot planar10 --stdio",
        env!("CARGO_BIN_EXE_goalbabble")
    );
    ok(p, &["resume", "r", "-q", "--no-plots", "--robot", &robot]);
    assert!(p.join("r/model.json").exists());
    assert!(!p.join("PWNED").exists());
}

#[test]
fn a_checkpoint_edited_to_say_finished_is_continued_not_written_up() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let args = ["run", "--set", "schedule.epochs=3", "-q", "--no-plots"];
    ok(p, &[&args[..], &["--out", "straight"]].concat());
    ok(p, &[&args[..], &["--out", "r", "--max-samples", "40"]].concat());
    let path = p.join("r/checkpoint.json");
    let mut cp: serde_json::Value = serde_json::from_str(&read(&path)).unwrap();
    assert_eq!(cp["finished"], false);
    cp["finished"] = serde_json::Value::Bool(true);
    std::fs::write(&path, serde_json::to_string(&cp).unwrap()).unwrap();
    let out = goalbabble(p, &["resume", "r", "--no-plots"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{e}");
    assert!(
        e.contains("says the run finished, but it holds 0 of its 3 epochs; continuing it"),
        "{e}"
    );
    assert_eq!(read(p.join("r/model.json")), read(p.join("straight/model.json")));
}

#[test]
fn messages_are_bounded_and_say_what_was_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // Inputs of megabytes are echoed in a few hundred characters, with what was expected.
    std::fs::write(p.join("big.csv"), format!("q1,q2\n{},1\n", "a".repeat(5_000_000))).unwrap();
    let e = fails(p, &["fk", "--robot", "planar10", "--q", "big.csv"]);
    assert!(
        e.len() < 1000 && e.contains("(5000000 characters)\" should be a finite number"),
        "{}",
        &e[..e.len().min(1500)]
    );
    std::fs::write(
        p.join("big.toml"),
        format!("[llm]\neta = \"{}\"\n", "c".repeat(5_000_000)),
    )
    .unwrap();
    let e = fails(p, &["run", "big.toml", "-q"]);
    assert!(
        e.len() < 1000 && e.contains("expected f64"),
        "{}",
        &e[..e.len().min(1500)]
    );
    let long = format!("llm.eta={}", "d".repeat(100_000));
    let e = fails(p, &["run", "--set", &long, "-q"]);
    assert!(
        e.len() < 1000 && e.contains("llm.eta: invalid type: string"),
        "{}",
        &e[..e.len().min(1500)]
    );
    // A run name of 100 000 characters is refused (it would be printed whole in every summary);
    // 100 characters are a name.
    let name = format!("name={}", "n".repeat(100_000));
    let e = fails(p, &["run", "--set", &name, "--set", "schedule.epochs=1", "-q"]);
    assert!(
        e.len() < 1000 && e.contains("name should be at most 100 characters") && e.contains("but has 100000"),
        "{}",
        &e[..e.len().min(1500)]
    );
    let name = format!("name={}", "n".repeat(100));
    ok(
        p,
        &[
            "run",
            "--set",
            &name,
            "--set",
            "schedule.epochs=1",
            "--out",
            "named",
            "-q",
        ],
    );
    // A scale no arm has is refused where it is set, not as another field's overflow.
    let e = fails(p, &["config", "--set", "scale=1e308"]);
    assert!(
        e.contains("scale should be the arm's size in metres, between 0.001 and 1000, but is 1e308"),
        "{e}"
    );
    // A key without a value, a config file that is not there, a file given as --out.
    std::fs::write(p.join("r.toml"), "[llm]\nradius = \n").unwrap();
    let e = fails(p, &["run", "r.toml", "-q"]);
    assert!(e.contains("r.toml, line 2: `radius =` has no value"), "{e}");
    let e = fails(p, &["run", "nothere.toml", "-q"]);
    assert!(e.starts_with("error: config: cannot read nothere.toml"), "{e}");
    std::fs::write(p.join("afile"), "").unwrap();
    let e = fails(p, &["run", "--set", "schedule.epochs=1", "--out", "afile", "-q"]);
    assert!(e.contains("afile is a file, not a folder"), "{e}");
    let e = fails(p, &["run", "--set", "schedule.epochs=1", "--out", "afile/sub", "-q"]);
    assert!(e.contains("afile is a file, not a folder"), "{e}");
    let e = fails(
        p,
        &[
            "run",
            "--set",
            "schedule.epochs=1",
            "--timeout-s",
            "-1e308",
            "--robot",
            "tcp://127.0.0.1:9",
            "-q",
        ],
    );
    assert!(e.contains("--timeout-s should be > 0, but is -1e308"), "{e}");
}

#[test]
fn table1_folders_hold_one_table() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let t = |extra: &[&str]| {
        let mut a = vec!["table1", "--reps", "1", "--epochs", "4", "-q", "--out", "t"];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |args: Vec<String>| goalbabble(p, &args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(run(t(&["--methods", "random"])).status.success());
    let mark = read(p.join("t/table1.json"));
    assert!(
        mark.contains("\"methods\": [\n    \"random\"\n  ]") && mark.contains("\"epochs\": 4"),
        "{mark}"
    );
    // The same table again: it is replaced; another table: refused.
    assert!(run(t(&["--methods", "random"])).status.success());
    let other = run(t(&["--methods", "competence"]));
    let e = String::from_utf8_lossy(&other.stderr);
    assert!(
        !other.status.success() && e.contains("t holds the results of a `goalbabble table1`"),
        "{e}"
    );
    assert!(run(t(&["--methods", "competence", "--force"])).status.success());
    assert!(p.join("t/competence").exists() && !p.join("t/random").exists());
    // A run's folder is not a table's.
    quick(p, "single", &[]);
    let e = fails(
        p,
        &[
            "table1",
            "--methods",
            "random",
            "--reps",
            "1",
            "--epochs",
            "2",
            "--out",
            "single",
            "-q",
        ],
    );
    assert!(e.contains("single holds the results of the run"), "{e}");
    let e = fails(p, &["table1", "--methods", "random,random", "--out", "dup", "-q"]);
    assert!(e.contains("--methods: the row \"random\" is given twice"), "{e}");
    assert!(!p.join("dup").exists());
    // --epochs scales the AGB rows' phases too (this failed with --set schedule.epochs=…).
    ok(
        p,
        &[
            "table1",
            "--methods",
            "agb-random",
            "--reps",
            "1",
            "--epochs",
            "6",
            "--out",
            "agb",
            "-q",
            "--no-plots",
        ],
    );
    let rows = read(p.join("agb/agb-random/epochs.csv"));
    assert_eq!(rows.lines().count(), 1 + 7, "epochs 0..=6: {rows}");
}

#[test]
fn every_crash_window_is_recovered_by_plain_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    quick(p, "f", &["--set", "schedule.epochs=5"]);
    let (model, epochs) = (read(p.join("f/model.json")), read(p.join("f/epochs.csv")));
    // Finished, its model missing and its epochs cut short, a temp file of a dead writer left.
    std::fs::remove_file(p.join("f/model.json")).unwrap();
    std::fs::write(p.join("f/epochs.csv"), &epochs[..epochs.len() / 2]).unwrap();
    std::fs::write(p.join("f/.goalbabble-tmp4294967.summary.json"), "{").unwrap();
    let out = ok(p, &["resume", "f", "--no-plots"]);
    assert!(
        out.contains("its result files were missing or incomplete: written again from the checkpoint"),
        "{out}"
    );
    assert_eq!(read(p.join("f/model.json")), model);
    assert_eq!(read(p.join("f/epochs.csv")), epochs);
    assert!(
        !p.join("f/.goalbabble-tmp4294967.summary.json").exists(),
        "stray temp files are removed"
    );
    let e = fails(p, &["resume", "f"]);
    assert!(
        e.contains("has finished and its results are written; nothing to resume"),
        "{e}"
    );
    let e = fails(p, &["resume", "nowhere"]);
    assert!(e.contains("there is no folder nowhere"), "{e}");
}

#[test]
fn a_diverging_run_stops_with_a_finite_model_and_says_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    // Without the collapse guard's recovery (the paper's scheme), a diverging run stops.
    let e = fails(
        p,
        &[
            "run",
            "--preset",
            "planar10-paper",
            "--set",
            "llm.eta=30",
            "--out",
            "d",
            "-q",
            "--no-plots",
        ],
    );
    assert!(e.contains("the inverse estimate diverged"), "{e}");
    assert!(
        e.contains("at sample ") && e.contains("lower the learning rate llm.eta"),
        "{e}"
    );
    assert!(e.contains("the last finite model is written to d"), "{e}");
    for f in [
        "model.json",
        "checkpoint.json",
        "summary.json",
        "epochs.csv",
        "train_targets.csv",
    ] {
        let text = read(p.join("d").join(f));
        assert!(
            !text.contains("null") && !text.contains("NaN"),
            "{f} holds a non-finite value"
        );
    }
    let e = fails(p, &["resume", "d"]);
    assert!(e.contains("resuming would diverge again at the same sample"), "{e}");
    // The saved model still answers.
    std::fs::write(p.join("t.csv"), "0.3,0.3\n").unwrap();
    ok(
        p,
        &[
            "reach",
            "--model",
            "d/model.json",
            "--targets",
            "t.csv",
            "--robot",
            "planar10",
        ],
    );
    // A target far out gives an error with its row, nothing printed.
    std::fs::write(p.join("far.csv"), "0.3,0.3\n1e308,1e308\n").unwrap();
    let run = goalbabble(
        p,
        &[
            "reach",
            "--model",
            "d/model.json",
            "--targets",
            "far.csv",
            "--robot",
            "planar10",
        ],
    );
    assert!(!run.status.success() && run.stdout.is_empty());
    let e = String::from_utf8_lossy(&run.stderr);
    assert!(
        e.contains("--targets far.csv, target 2 (1e308, 1e308): the result is not finite"),
        "{e}"
    );
    // Damaged model files say what is wrong in words.
    let model = read(p.join("d/model.json"));
    std::fs::write(p.join("v2.json"), model.replacen("\"version\":1", "\"version\":2", 1)).unwrap();
    let e = fails(p, &["reach", "--model", "v2.json", "--targets", "t.csv"]);
    assert!(
        e.contains("model version 2 is not supported (this build reads version 1)"),
        "{e}"
    );
    std::fs::write(p.join("fx.json"), model.replacen("goalbabble-model", "x", 1)).unwrap();
    let e = fails(p, &["reach", "--model", "fx.json", "--targets", "t.csv"]);
    assert!(
        e.contains("not a goalbabble model (its format is \"x\", expected \"goalbabble-model\")"),
        "{e}"
    );
    assert!(!e.contains("Some(") && !e.contains("None"), "{e}");
}

#[test]
fn config_mistakes_are_located_in_the_users_file() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let write = |name: &str, text: &str| std::fs::write(p.join(name), text).unwrap();
    write(
        "typo.toml",
        "preset = \"planar10\"\n[selector]\nkind = \"random\"\nwindwo = 12\n",
    );
    let e = fails(p, &["run", "typo.toml", "-q"]);
    assert!(
        e.contains("typo.toml, line 4, column 1: selector: unknown field `windwo`"),
        "{e}"
    );
    write("syntax.toml", "[llm]\neta = 0.5\nradius = = 0.1\n");
    let e = fails(p, &["run", "syntax.toml", "-q"]);
    assert!(e.contains("syntax.toml: TOML parse error at line 3"), "{e}");
    assert_eq!(e.matches("TOML parse error").count(), 1, "said once: {e}");
    write("range.toml", "[llm]\nradius = -0.1\n");
    let e = fails(p, &["run", "range.toml", "-q"]);
    assert!(
        e.contains("range.toml, line 2") && e.contains("llm.radius should be"),
        "{e}"
    );
    let e = fails(p, &["run", "--set", "llm.radius=-0.1", "-q"]);
    assert!(e.contains("(from --set llm.radius=-0.1)"), "{e}");
    let e = fails(p, &["run", "--set", "preset=\"nonexistent\"", "-q"]);
    assert!(e.contains("the base preset is chosen before overrides apply"), "{e}");
    write("nopreset.toml", "preset = \"nonexistent\"\n");
    let e = fails(p, &["run", "nopreset.toml", "-q"]);
    assert!(
        e.contains("unknown preset \"nonexistent\"; the presets are: planar10"),
        "{e}"
    );
    // Another body kind over the baxter preset: the noise is kept and said so; no paper figures.
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf/arm6.urdf");
    std::fs::copy(src, p.join("arm6.urdf")).unwrap();
    ok(p, &["init", "--robot", "urdf:arm6.urdf#arm6/tool0", "-q"]);
    let mine = read(p.join("arm6.toml")).replace("name = \"arm6\"", "preset = \"baxter-paper\"\nname = \"arm6\"");
    write("over.toml", &mine);
    let run = goalbabble(
        p,
        &[
            "run",
            "over.toml",
            "--set",
            "schedule.epochs=1",
            "--out",
            "o",
            "--no-plots",
        ],
    );
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        !stdout.contains("paper"),
        "the paper's Baxter figures are not this arm's: {stdout}"
    );
    let summary = read(p.join("o/summary.json"));
    assert!(!summary.contains("\"paper\""), "{summary}");
    write(
        "kind.toml",
        "preset = \"baxter-paper\"\n[body]\nkind = \"planar\"\njoints = 7\nlink_length = 0.1\n",
    );
    let run = goalbabble(p, &["config", "kind.toml"]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains(
            "note: body.kind changes from \"baxter_left\" to \"planar\": kept noise_sigma = 0.0025 from the base"
        ),
        "{err}"
    );
    // Every field is listed.
    let listed = ok(p, &["config", "--preset", "planar10-paper"]);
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
        "plausible_distance",
        "[[phase]]",
    ] {
        assert!(listed.contains(table), "{table} missing");
    }
}

#[test]
fn unit_mistakes_name_the_limits_or_the_reach() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let write = |name: &str, text: &str| std::fs::write(p.join(name), text).unwrap();
    write(
        "mm.toml",
        "[train_targets]\nkind = \"grid\"\nspacing = 100.0\n[train_targets.region]\nshape = \"box\"\nmin = [-900.0, 0.0]\nmax = [900.0, 900.0]\n",
    );
    let e = fails(p, &["run", "mm.toml", "-q"]);
    assert!(
        e.contains("far more than the arm reaches") && e.contains("millimetres (1 mm = 0.001 m)"),
        "{e}"
    );
    assert!(e.contains("mm.toml, line"), "{e}");
    write(
        "deg.toml",
        "[home]\nq = [30.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n",
    );
    let e = fails(p, &["run", "deg.toml", "-q"]);
    assert!(e.contains("home.q[0] should be within the joint limits [-1.5707963267948966, 1.5707963267948966], but is 30; in degrees?"), "{e}");
    write(
        "list.toml",
        "[test_targets]\nkind = \"list\"\npoints = [[300.0, 400.0]]\n",
    );
    let e = fails(p, &["run", "list.toml", "-q"]);
    assert!(e.contains("millimetres"), "{e}");
    write(
        "joints.toml",
        "[body]\nkind = \"planar\"\njoints = 10001\nlink_length = 0.0001\n[home]\nq = 0.0\n",
    );
    let e = fails(p, &["run", "joints.toml", "-q"]);
    assert!(e.contains("10000"), "the joint cap applies to planar arms: {e}");
}

#[test]
fn unchecked_flags_and_unclear_messages_are_fixed() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let cases: [(&[&str], &str); 11] = [
        (
            &["tune", "--param", "llm.eta=0.2..2", "--budget", "0"],
            "--budget should be at least 1 evaluation, but is 0",
        ),
        (
            &["tune", "--param", "llm.eta=0.2..2", "--budget", "0", "-q"],
            "--budget should be at least 1",
        ),
        (
            &["tune", "--param", "llm.eta=0.2..2", "--step", "0"],
            "--step should be a fraction of each range in (0, 1], but is 0",
        ),
        (&["tune", "--param", "llm.eta=0.2..2", "--step", "-1"], "but is -1"),
        (&["tune", "--param", "llm.eta=0.2..2", "--step", "nan"], "but is NaN"),
        (
            &["tune", "--param", "llm.eta=0.2..2", "--param", "llm.eta=0.1..1"],
            "--param llm.eta is given twice",
        ),
        (
            &["serve-sim", "--robot", "planar10", "--refuse-rate", "-0.5"],
            "--refuse-rate should be in [0, 1], but is -0.5",
        ),
        (
            &["serve-sim", "--robot", "planar10", "--noise", "-1"],
            "--noise should be",
        ),
        (
            &["run", "--timeout-s=-1", "--robot", "tcp://127.0.0.1:9", "-q"],
            "--timeout-s should be > 0, but is -1",
        ),
        // A robot that answers, but not in the protocol, is told apart from one that is not there.
        (
            &["run", "--robot", "exec:echo hello", "--out", "pe", "-q"],
            "the robot does not speak the protocol as expected: exec:echo hello: the robot's hello: malformed protocol line",
        ),
        (
            &["run", "--robot", "exec:no-such-robot-program", "--out", "pe", "-q"],
            "the robot is unreachable: exec:no-such-robot-program: cannot start",
        ),
    ];
    for (args, want) in cases {
        let run = goalbabble(p, args);
        let e = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{args:?} should fail");
        assert!(e.contains(want), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    assert!(!p.join("results/planar10/tune.csv").exists(), "no empty trace written");
}
