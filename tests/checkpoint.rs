//! Checkpoints: a run interrupted at any sample, saved to JSON, read back and continued ends with
//! exactly the model and records of an uninterrupted run on the same seed.

use std::cell::Cell;

use goalbabble::body::SimBody;
use goalbabble::config;
use goalbabble::experiment::{run, Prepared};
use goalbabble::rng::{stream, Rng, Stream};
use goalbabble::session::{Advance, Checkpoint, Session};

fn prepared(preset: &str, overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some(preset), &ov).unwrap()).unwrap()
}

fn body(p: &Prepared, seed: u64) -> SimBody {
    SimBody::new(
        p.config.body.model.clone(),
        p.config.body.noise_sigma,
        stream(seed, 0, Stream::Body),
    )
    .unwrap()
}

/// Runs `p`, stopping after `stops[i]` further samples each time, going through a JSON checkpoint
/// (with the body's noise stream) at every stop.
fn interrupted(p: &Prepared, seed: u64, stops: &[u64]) -> goalbabble::RunResult {
    let mut b = body(p, seed);
    let mut session = Session::new(p, seed, 0).unwrap();
    for &after in stops {
        let count = Cell::new(0u64);
        let stop = || {
            count.set(count.get() + 1);
            count.get() > after
        };
        while let Advance::Epoch(_) = session.next_epoch(&mut b, &stop) {}
        let json = serde_json::to_string(&(session.checkpoint(), b.rng().clone())).unwrap();
        let (cp, rng): (Checkpoint, Rng) = serde_json::from_str(&json).unwrap();
        session = Session::resume(p, &cp).unwrap();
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
    assert_eq!(whole.llm.to_model(), parts.llm.to_model(), "LLM");
    assert_eq!(whole.interest, parts.interest);
    assert_eq!(whole.train, parts.train);
    match (&whole.oarbf, &parts.oarbf) {
        (Some(a), Some(b)) => {
            assert_eq!(a.net.to_model(), b.net.to_model(), "OARBF");
            assert_eq!(a.test, b.test);
        }
        (None, None) => {}
        _ => panic!("OARBF on one side only"),
    }
}

#[test]
fn interest_driven_run_with_replay_and_noise_resumes_exactly() {
    // Baxter: observation noise, interest selector, replay; stops mid-epoch and at epoch ends.
    let p = prepared("baxter", &["schedule.epochs=3"]);
    assert_same(&p, 5, &[1, 999, 1000, 1, 1500]);
}

#[test]
fn associative_run_resumes_exactly_across_the_phase_change() {
    let p = prepared(
        "planar10-agb",
        &["schedule.epochs=6", "phase.0.epochs=3", "phase.1.epochs=3"],
    );
    assert_same(&p, 2, &[250, 50, 1, 0, 0, 99]);
}

#[test]
fn a_checkpoint_for_another_config_is_refused() {
    let p = prepared("baxter", &["schedule.epochs=2"]);
    let mut b = body(&p, 1);
    let mut s = Session::new(&p, 1, 0).unwrap();
    let _ = s.next_epoch(&mut b, &|| false);
    let cp = s.checkpoint();
    let other = prepared("planar10", &["schedule.epochs=2"]);
    let err = Session::resume(&other, &cp).err().expect("refused");
    assert!(err.to_string().contains("does not fit"), "{err}");
}
