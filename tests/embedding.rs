//! The learner embedded in someone's own robot loop: `examples/pull_loop.rs` drives the
//! 10R arm through the pull API; the same run through `GoalBabbler::step` on a simulated body and
//! through the CLI's `run --preset planar10-paper` (the paper's scheme) writes the same model.json, byte for byte; a babbler
//! saved at random samples and restored continues identically.

#[path = "../examples/pull_loop.rs"]
#[allow(dead_code)]
mod pull_loop;

use crate::common;

use std::sync::Arc;

use goalbabble::body::{Body, SimBody};
use goalbabble::eval::evaluate;
use goalbabble::rng::{stream, Stream};
use goalbabble::{GoalBabbler, GoalBabblerState, Outcome};
use goalbabble_lab::config;
use goalbabble_lab::files::model::ModelFile;
use rand::{Rng as _, SeedableRng};

#[test]
fn the_pull_loop_example_learns_the_10r_arm_and_writes_the_clis_model() {
    let arm = pull_loop::arm();
    let goals = pull_loop::targets(&arm);
    assert_eq!(goals.len(), 120);
    let mut pulled = pull_loop::babbler(&arm, goals.clone());
    let mut epochs = 0;
    pull_loop::learn(&arm, &mut pulled, 50_000, &mut |_| epochs += 1);
    assert_eq!(epochs, 500);
    let rmse = evaluate(pulled.llm(), &arm, &goals, None).rmse();
    eprintln!("pull loop: validation RMSE {:.2} mm", rmse * 1e3);
    // Measured 8.7 mm (docs/results.md); the paper's original GB: 7.4 mm.
    assert!(rmse < 0.010, "validation RMSE {rmse} m");

    // The push convenience on a simulated body of the same arm.
    let mut pushed = pull_loop::babbler(&arm, goals);
    let mut body = SimBody::new(Arc::new(arm.clone()), 0.0, stream(1, 0, Stream::Body)).unwrap();
    while pushed.samples() < 50_000 {
        pushed.step(&mut body).unwrap();
    }
    assert_eq!(pushed.to_model(), pulled.to_model());

    // The CLI's default job.
    let tmp = tempfile::tempdir().unwrap();
    common::ok(
        tmp.path(),
        &["run", "--preset", "planar10-paper", "--out", "cli", "-q", "--no-plots"],
    );
    let cli = common::read(tmp.path().join("cli/model.json"));
    let body = config::parse(None, Some("planar10-paper"), &[]).unwrap().body;
    assert_eq!(ModelFile::new(body, pulled.to_model()).to_json(), cli, "model.json");
}

#[test]
fn a_babbler_saved_at_random_samples_continues_identically() {
    let arm = pull_loop::arm();
    let goals = pull_loop::targets(&arm);
    let total = 20_000;
    let mut whole = pull_loop::babbler(&arm, goals.clone());
    pull_loop::learn(&arm, &mut whole, total, &mut |_| {});
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for _ in 0..3 {
        let at = rng.random_range(1..total);
        let mut first = pull_loop::babbler(&arm, goals.clone());
        pull_loop::learn(&arm, &mut first, at, &mut |_| {});
        // Half the time with a command handed out and not yet observed.
        let pending = rng.random::<bool>();
        if pending {
            first.next_command();
        }
        let json = serde_json::to_string(&first.state()).unwrap();
        drop(first);
        let state: GoalBabblerState = serde_json::from_str(&json).unwrap();
        let mut second = GoalBabbler::from_state(state).unwrap();
        let mut x = vec![0.0; 2];
        if pending {
            let q = second.next_command().to_vec();
            goalbabble::Kinematics::fk(&arm, &q, &mut x).unwrap();
            second.observe(Outcome::Observed(&x)).unwrap();
        }
        pull_loop::learn(&arm, &mut second, total, &mut |_| {});
        assert_eq!(second.samples(), total);
        assert_eq!(second.to_model(), whole.to_model(), "restored at sample {at}");
        assert_eq!(
            serde_json::to_string(&second.state()).unwrap(),
            serde_json::to_string(&whole.state()).unwrap(),
            "restored at sample {at} (pending: {pending})"
        );
    }
    // The body trait is not needed for any of this; a Body still works on the restored babbler.
    let mut body = SimBody::new(Arc::new(arm), 0.0, stream(1, 0, Stream::Body)).unwrap();
    assert_eq!(body.m(), whole.m());
    whole.step(&mut body).unwrap();
}
