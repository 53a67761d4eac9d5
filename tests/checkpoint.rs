//! Checkpoints: a run interrupted at any sample, saved to JSON, read back and continued ends with
//! exactly the model and records of an uninterrupted run on the same seed.

use std::cell::Cell;

use goalbabble::body::{Body, SimBody};
use goalbabble::rng::Rng;
use goalbabble_lab::files::checkpoint::RunState;
use goalbabble_lab::run::{sim_body, Advance, Run};
use goalbabble_lab::{config, run, Prepared, RunResult};

fn prepared(preset: &str, overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some(preset), &ov).unwrap()).unwrap()
}

fn body(p: &Prepared, seed: u64) -> SimBody {
    sim_body(p, seed, 0).unwrap()
}

/// Runs `p`, stopping after `stops[i]` further samples each time, going through a JSON checkpoint
/// (with the body's noise stream) at every stop.
fn interrupted(p: &Prepared, seed: u64, stops: &[u64]) -> RunResult {
    let mut b = body(p, seed);
    let mut session = Run::new(p, seed, 0, b.limits()).unwrap();
    for &after in stops {
        let count = Cell::new(0u64);
        let stop = || {
            count.set(count.get() + 1);
            count.get() > after
        };
        while let Advance::Epoch(_) = session.next_epoch(&mut b, &stop) {}
        let json = serde_json::to_string(&(session.state(), b.rng().clone())).unwrap();
        let (cp, rng): (RunState, Rng) = serde_json::from_str(&json).unwrap();
        session = Run::from_state(p, cp, b.limits()).unwrap();
        b = body(p, seed);
        b.set_rng(rng);
    }
    while let Advance::Epoch(_) = session.next_epoch(&mut b, &|| false) {}
    session.finish()
}

fn assert_same(p: &Prepared, seed: u64, stops: &[u64]) {
    let whole = run(p, seed, 0, &mut |_| {}).unwrap();
    let parts = interrupted(p, seed, stops);
    assert_eq!(whole.epochs, parts.epochs, "epoch records");
    assert_eq!(whole.model(), parts.model(), "LLM and OARBF");
    assert_eq!(whole.interest, parts.interest);
    assert_eq!(whole.train, parts.train);
    match (&whole.oarbf, &parts.oarbf) {
        (Some(a), Some(b)) => assert_eq!(a.test, b.test),
        (None, None) => {}
        _ => panic!("OARBF on one side only"),
    }
}

#[test]
fn interest_driven_run_with_replay_and_noise_resumes_exactly() {
    // Baxter: observation noise, interest selector, replay; stops mid-epoch and at epoch ends.
    let p = prepared("baxter-paper", &["schedule.epochs=3"]);
    assert_same(&p, 5, &[1, 999, 1000, 1, 1500]);
}

#[test]
fn associative_run_resumes_exactly_across_the_phase_change() {
    let p = prepared(
        "planar10-agb-paper",
        &["schedule.epochs=6", "phase.0.epochs=3", "phase.1.epochs=3"],
    );
    assert_same(&p, 2, &[250, 50, 1, 0, 0, 99]);
}

#[test]
fn a_checkpoint_for_another_config_is_refused() {
    let p = prepared("baxter-paper", &["schedule.epochs=2"]);
    let mut b = body(&p, 1);
    let mut s = Run::new(&p, 1, 0, b.limits()).unwrap();
    let _ = s.next_epoch(&mut b, &|| false);
    let cp = s.state();
    let other = prepared("planar10", &["schedule.epochs=2"]);
    let err = Run::from_state(&other, cp, other.config.body.model.limits())
        .err()
        .expect("refused");
    assert!(err.to_string().contains("does not fit"), "{err}");
}
