//! Learning on a remote robot for real, over loopback: the `goalbabble serve-sim` robot server
//! and the Python example robot, driven by the `goalbabble` binary; faults, SIGKILL, Ctrl-C and
//! damaged checkpoints.

#![cfg(unix)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_goalbabble");

/// A `serve-sim` process, killed when dropped.
struct Server {
    child: Child,
    addr: String,
}

impl Server {
    fn start(args: &[&str]) -> Self {
        let mut child = Command::new(BIN)
            .arg("serve-sim")
            .args(["--listen", "127.0.0.1:0"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("serve-sim starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let addr = line.trim().strip_prefix("listening on ").expect(&line).to_string();
        Self { child, addr }
    }

    fn url(&self) -> String {
        format!("tcp://{}", self.addr)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn goalbabble(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = goalbabble(args);
    assert!(
        out.status.success(),
        "goalbabble {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn read(p: impl AsRef<Path>) -> String {
    std::fs::read_to_string(p.as_ref()).unwrap_or_else(|e| panic!("{}: {e}", p.as_ref().display()))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir.join("summary.json"))).unwrap()
}

#[test]
fn a_run_against_serve_sim_learns_what_the_in_process_body_learns() {
    let tmp = tempfile::tempdir().unwrap();
    let (remote, local) = (tmp.path().join("remote"), tmp.path().join("local"));
    // Baxter with its observation noise: the server draws it from the stream the run would.
    let server = Server::start(&["--robot", "baxter", "--seed", "1"]);
    let stdout = ok(&[
        "run",
        "--preset",
        "baxter-paper",
        "--robot",
        &server.url(),
        "--out",
        remote.to_str().unwrap(),
    ]);
    // 5000 learning samples; the home observed 10 times, 20 validation targets 3 times at each
    // of 6 validations (before learning and after every epoch), 93 test targets 3 times.
    assert!(
        stdout.contains("commands sent (649 of them to evaluate), 5649 positions, 0 refused"),
        "{stdout}"
    );
    // In process, the same robot evaluated the same way draws the same noise.
    ok(&[
        "run",
        "--preset",
        "baxter-paper",
        "--robot",
        "model",
        "--out",
        local.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(read(remote.join("model.json")), read(local.join("model.json")));
    assert_eq!(read(remote.join("epochs.csv")), read(local.join("epochs.csv")));
    // ... and measures the same on it; in process the simulated robot also knows its truth.
    let strip = |text: String| -> Vec<String> {
        text.lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect()
    };
    assert_eq!(
        strip(read(remote.join("robot.csv"))),
        strip(read(local.join("robot.csv")))
    );
}

#[test]
fn refusals_and_a_dropped_connection_do_not_stop_learning() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("faulty");
    let server = Server::start(&["--robot", "baxter", "--refuse-rate", "0.1", "--drop-after", "2500"]);
    let run = goalbabble(&[
        "run",
        "--preset",
        "baxter-paper",
        "--robot",
        &server.url(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("refused: simulated refusal"), "refusals are logged");
    assert!(stderr.contains("reconnected"), "{stderr}");
    assert!(stdout.contains("2 reconnections"), "{stdout}");
    let s = summary(&out);
    assert_eq!(s["samples"], 5000, "refused commands are not samples");
    let refused = s["refused"].as_u64().unwrap();
    assert!((350..=700).contains(&refused), "about 10 % refused: {refused}");
    // Measured 5.8 mm (the fault-free run: 6.2 mm; the paper's 6.7 mm).
    let rmse = s["validation"]["rmse_m"].as_f64().unwrap();
    assert!(rmse < 0.02, "validation RMSE {rmse}");
}

#[test]
fn an_unreachable_robot_stops_the_run_cleanly_with_everything_saved() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("lost");
    // Every connection is dropped at its 300th command and no robot comes back.
    let mut server = Server::start(&["--robot", "planar10", "--drop-after", "300", "--once"]);
    let run = goalbabble(&[
        "run",
        "--robot",
        &server.url(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "schedule.epochs=10",
        "--reconnects",
        "2",
    ]);
    let _ = server.child.wait();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("stopped early") && stderr.contains("unreachable"),
        "{stderr}"
    );
    assert!(stderr.contains("goalbabble resume"), "{stderr}");
    let s = summary(&out);
    let evaluated = s["robot"]["eval_observations"].as_u64().unwrap();
    assert_eq!(evaluated, 70, "the home 10 times, 20 validation targets 3 times");
    assert_eq!(s["samples"], 230, "everything before the loss is learned and saved");
    assert!(out.join("model.json").exists() && out.join("checkpoint.json").exists());
    // Resumed on a robot that stays: the epoch the loss cut short is learned to its end, so the
    // run learns all of its 10 × 100 samples.
    let server = Server::start(&["--robot", "planar10"]);
    ok(&[
        "resume",
        out.to_str().unwrap(),
        "--robot",
        &server.url(),
        "-q",
        "--no-plots",
    ]);
    let s = summary(&out);
    assert_eq!(s["samples"], 1000, "{s}");
    let epochs = read(out.join("epochs.csv"));
    assert_eq!(
        epochs.lines().count(),
        1 + 11,
        "epochs 0..=10, none cut short: {epochs}"
    );
}

/// Waits until `dir/checkpoint.json` holds at least `epochs` finished epochs.
fn wait_for_checkpoint(dir: &Path, epochs: u64) {
    let start = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(dir.join("checkpoint.json")) {
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            if v["run"]["epochs"].as_array().unwrap().len() as u64 >= epochs {
                return;
            }
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn slow_run(server: &Server, out: &Path) -> Child {
    Command::new(BIN)
        .args(["run", "--robot", &server.url(), "--out", out.to_str().unwrap(), "-q"])
        .args(["--set", "schedule.epochs=30", "--checkpoint-interval", "0"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_run_killed_mid_epoch_resumes_to_the_uninterrupted_model() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, whole) = (tmp.path().join("killed"), tmp.path().join("whole"));
    let server = Server::start(&["--robot", "planar10", "--delay-ms", "1"]);
    let mut run = slow_run(&server, &out);
    wait_for_checkpoint(&out, 4);
    std::thread::sleep(Duration::from_millis(50));
    run.kill().unwrap(); // SIGKILL
    run.wait().unwrap();
    let cp: serde_json::Value = serde_json::from_str(&read(out.join("checkpoint.json"))).unwrap();
    assert!(!cp["finished"].as_bool().unwrap());
    let at = cp["run"]["epochs"].as_array().unwrap().len() as u64;
    assert!((4..30).contains(&at), "killed at epoch {at}");
    ok(&["resume", out.to_str().unwrap(), "-q"]);
    ok(&[
        "run",
        "--out",
        whole.to_str().unwrap(),
        "--set",
        "schedule.epochs=30",
        "-q",
    ]);
    assert_eq!(read(out.join("model.json")), read(whole.join("model.json")));
    assert_eq!(read(out.join("epochs.csv")), read(whole.join("epochs.csv")));
    let again = goalbabble(&["resume", out.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("has finished"));
}

#[test]
fn ctrl_c_saves_the_state_mid_epoch_and_resume_continues_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, whole) = (tmp.path().join("interrupted"), tmp.path().join("whole"));
    let server = Server::start(&["--robot", "planar10", "--delay-ms", "1"]);
    let run = slow_run(&server, &out);
    wait_for_checkpoint(&out, 3);
    let pid = run.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let res = run.wait_with_output().unwrap();
    assert_eq!(res.status.code(), Some(130));
    assert!(String::from_utf8_lossy(&res.stderr).contains("goalbabble resume"));
    ok(&["resume", out.to_str().unwrap(), "-q"]);
    ok(&[
        "run",
        "--out",
        whole.to_str().unwrap(),
        "--set",
        "schedule.epochs=30",
        "-q",
    ]);
    assert_eq!(read(out.join("model.json")), read(whole.join("model.json")));
}

#[test]
fn a_damaged_checkpoint_falls_back_to_the_previous_one_by_itself() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let dir = out.to_str().unwrap();
    // Stopped after 2 epochs by a lost robot: the checkpoint is not finished.
    let mut server = Server::start(&["--robot", "planar10", "--drop-after", "250", "--once"]);
    let _ = goalbabble(&[
        "run",
        "--robot",
        &server.url(),
        "--out",
        dir,
        "--reconnects",
        "0",
        "--checkpoint-interval",
        "0",
    ]);
    let _ = server.child.wait();
    let good = read(out.join("checkpoint.json"));
    let prev = read(out.join("checkpoint.prev.json"));
    let cases = [
        (good[..good.len() / 2].to_string(), "truncated or corrupt"),
        (
            "{\"format\":\"goalbabble-model\",\"version\":1}".to_string(),
            "not a goalbabble checkpoint",
        ),
        (
            good.replacen("\"version\":2", "\"version\":99", 1),
            "checkpoint version 99 is not supported",
        ),
        ("\u{0}\u{1}garbage".to_string(), "not JSON"),
    ];
    for (text, want) in cases {
        std::fs::write(out.join("checkpoint.json"), &text).unwrap();
        // The robot is gone, so the resumed run stops again, but after it chose its checkpoint.
        let res = goalbabble(&["resume", dir]);
        let err = String::from_utf8_lossy(&res.stderr);
        assert!(err.contains(want), "{want}: {err}");
        assert!(err.contains("continuing from the previous checkpoint"), "{err}");
        assert!(err.contains("the robot is unreachable"), "{err}");
        assert_eq!(
            read(out.join("checkpoint.json.damaged")),
            text,
            "the damaged checkpoint is kept aside"
        );
        assert_eq!(
            read(out.join("checkpoint.prev.json")),
            prev,
            "the intact one is untouched"
        );
        assert!(!out.join("checkpoint.json").exists());
    }
    // Both damaged: an error naming both, nothing moved.
    std::fs::write(out.join("checkpoint.json"), "{").unwrap();
    std::fs::write(out.join("checkpoint.prev.json"), "[").unwrap();
    let res = goalbabble(&["resume", dir]);
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(!res.status.success());
    assert!(err.contains("checkpoint.json: not JSON"), "{err}");
    assert!(err.contains("the previous checkpoint is not usable either"), "{err}");
    assert_eq!(read(out.join("checkpoint.json")), "{");
}

#[test]
fn the_python_example_robot_drives_goalbabble() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("WARNING: python3 not found: the Python client test is SKIPPED");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let (py, local) = (tmp.path().join("py"), tmp.path().join("local"));
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/robot.py");
    let robot = format!("exec:python3 {script}");
    let stdout = ok(&[
        "run",
        "--robot",
        &robot,
        "--out",
        py.to_str().unwrap(),
        "--set",
        "schedule.epochs=100",
    ]);
    // 10 000 learning samples, and 2 410 observations to evaluate (the home 10 times, 35
    // validations of 20 targets and the 100 test targets, 3 times each).
    assert!(
        stdout.contains("(2410 of them to evaluate), 12410 positions"),
        "{stdout}"
    );
    ok(&[
        "run",
        "--out",
        local.to_str().unwrap(),
        "--set",
        "schedule.epochs=100",
        "-q",
    ]);
    // Python's float FK is the same IEEE arithmetic as ours: the same model.
    assert_eq!(read(py.join("model.json")), read(local.join("model.json")));
    let rmse = summary(&py)["validation"]["rmse_m"].as_f64().unwrap();
    assert!(rmse < 0.03, "validation RMSE after 100 epochs {rmse}");
}

#[test]
fn a_robot_that_answers_ahead_of_its_commands_stops_the_run_with_everything_saved() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("WARNING: python3 not found: the premature-reply robot test is SKIPPED");
        return;
    }
    // The example robot, changed to answer every command and at once send a reply for the next
    // one, which has not been sent.
    let tmp = tempfile::tempdir().unwrap();
    let example = read(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/robot.py"));
    let honest = r#"            send({"type": "observed", "id": cid, "x": x})"#;
    assert!(example.contains(honest), "the example robot's reply line moved");
    let ahead = format!("{honest}; send({{\"type\": \"observed\", \"id\": cid + 1, \"x\": [0.9, 0.9]}})");
    let script = tmp.path().join("ahead.py");
    std::fs::write(&script, example.replace(honest, &ahead)).unwrap();
    let out = tmp.path().join("r");
    let run = goalbabble(&[
        "run",
        "--robot",
        &format!("exec:python3 {}", script.display()),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "schedule.epochs=20",
    ]);
    assert!(
        !run.status.success(),
        "a run on a robot that answers ahead must not end as a success"
    );
    let err = String::from_utf8_lossy(&run.stderr);
    // Found at command 2, or, when the early reply slipped in just as command 2 went out and
    // was taken for it, as a second reply to command 2 one command later.
    assert!(
        err.contains("the robot answered command 2 before it was sent") || err.contains("answered command 2 twice"),
        "{err}"
    );
    assert!(
        err.contains("does not speak the protocol") && err.contains("goalbabble resume"),
        "{err}"
    );
    assert!(out.join("checkpoint.json").exists() && out.join("model.json").exists());
    // Nothing the robot sent ahead was learned.
    assert_eq!(
        summary(&out)["samples"].as_u64(),
        Some(0),
        "{}",
        read(out.join("summary.json"))
    );
}

#[test]
fn implausible_readings_and_hostile_reasons_from_a_robot_are_rejected_and_summarised() {
    if Command::new("python3").arg("--version").output().is_err() {
        eprintln!("WARNING: python3 not found: the hostile-robot test is SKIPPED");
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    // The example robot, every 50th reading 1e300 and every 61st command failing with a reason
    // full of terminal escapes and a newline.
    let script = tmp.path().join("bad_robot.py");
    std::fs::write(
        &script,
        format!(
            r#"import sys
sys.path.insert(0, {examples:?})
import robot
orig = robot.move_and_observe
count = [0]
def bad(q):
    count[0] += 1
    if count[0] % 50 == 0:
        return [1e300, -1e300]
    if count[0] % 61 == 0:
        raise RuntimeError("\x1b[31mred\x1b[0m\nsecond line")
    return orig(q)
robot.move_and_observe = bad
robot.main()
"#,
            examples = concat!(env!("CARGO_MANIFEST_DIR"), "/examples")
        ),
    )
    .unwrap();
    let out = tmp.path().join("run");
    let run = goalbabble(&[
        "run",
        "--robot",
        &format!("exec:python3 {}", script.display()),
        "--set",
        "schedule.epochs=20",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert!(run.status.success(), "{stderr}");
    assert!(stdout.contains("2000 samples"), "{stdout}");
    assert!(
        // Every 50th of 2 685 commands (2 000 samples, 610 to evaluate, 44 failed and skipped;
        // those to evaluate rejected there too, never scored).
        stdout.contains("(53 rejected: not finite, or beyond the plausible distance)"),
        "{stdout}"
    );
    assert!(stdout.contains("44 failed"), "{stdout}");
    let model = read(out.join("model.json"));
    assert!(
        !model.contains("null") && !model.contains("e300"),
        "nothing of the bad readings learned"
    );
    // Reasons are printed escaped, on one line each, three of them, then a count.
    assert!(!stderr.contains('\u{1b}'), "raw escapes printed: {stderr:?}");
    assert!(
        stderr.contains(r"failed on the robot: \u{1b}[31mred\u{1b}[0m\nsecond line"),
        "{stderr}"
    );
    assert_eq!(stderr.matches("failed on the robot").count(), 3, "{stderr}");
    assert!(stderr.contains("further failures are counted, not printed"), "{stderr}");
}
