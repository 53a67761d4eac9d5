//! Goal babbling inside your own robot loop: the paper's 10R planar arm learns its inverse
//! kinematics through the pull API of `goalbabble::GoalBabbler` — no config file, no `Body`
//! implementation. The loop asks for the next joint command, "executes" it (here: the arm's
//! forward kinematics stands in for a robot and its camera), and tells the babbler where the hand
//! went. Every 50 epochs it prints the validation RMSE on the training targets.
//!
//! ```sh
//! cargo run --release --example pull_loop            # 50 000 samples, about a second
//! cargo run --release --example pull_loop -- 10000   # fewer samples
//! ```
//!
//! With the defaults (docs/design.md §10's calibration, seed 1) this is exactly the run of
//! `goalbabble run --preset planar10-paper` (the paper's scheme): `tests/embedding.rs` checks that both write the same
//! model.json, byte for byte.

use std::f64::consts::{FRAC_PI_2, PI};

use goalbabble::body::{JointLimits, Kinematics, PlanarArm};
use goalbabble::eval::evaluate;
use goalbabble::goal::{Region, TargetSpec, Targets};
use goalbabble::rng::{stream, Stream};
use goalbabble::{GoalBabbler, Home, Outcome};

/// The paper's 10R arm: ten links of 0.1 m, pointing up at `q = 0`, limits ±π/2.
pub fn arm() -> PlanarArm {
    let limits = JointLimits::new(vec![-FRAC_PI_2; 10], vec![FRAC_PI_2; 10]).expect("limits");
    PlanarArm::new(vec![0.1; 10], FRAC_PI_2, limits).expect("arm")
}

/// The training targets: a 0.1 m grid in the upper half-annulus between radii 0.3 and 0.9 m,
/// reachable points only (drawn as `goalbabble run` draws them, from target seed 7).
pub fn targets(arm: &PlanarArm) -> Targets {
    let region = Region::Annulus {
        center: vec![0.0, 0.0],
        r_min: 0.3,
        r_max: 0.9,
        angle_min: 0.0,
        angle_max: PI,
    };
    let spec = TargetSpec::Grid { region, spacing: 0.1 };
    Targets::generate(&spec, 2, Some(arm), &mut stream(7, 0, Stream::Targets)).expect("targets")
}

/// A babbler resting at the home posture with the hand at (0, 0.6) m, curvature up; every other
/// parameter is the builder's default.
pub fn babbler(arm: &PlanarArm, goals: Targets) -> GoalBabbler {
    let q = vec![-0.695, -0.695, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378, 0.378];
    let mut x = vec![0.0; 2];
    arm.fk(&q, &mut x).expect("home"); // a real robot: observe the hand at home
    GoalBabbler::builder(arm.limits().clone(), Home { q, x }, goals)
        .seed(1)
        .build()
        .expect("parameters")
}

/// Babbles `samples` commands in the caller's own loop; `report` hears the babbler after every
/// epoch.
pub fn learn(arm: &PlanarArm, gb: &mut GoalBabbler, samples: u64, report: &mut dyn FnMut(&GoalBabbler)) {
    let mut x = vec![0.0; 2];
    while gb.samples() < samples {
        let q = gb.next_command(); // the joint command to execute next
        arm.fk_unchecked(q, &mut x); // "execute" it and observe the hand
        match gb.observe(Outcome::Observed(&x)) {
            Ok(o) if o.epoch_ended => report(gb),
            Ok(_) => {}
            Err(e) => panic!("the simulated arm gave a bad observation: {e}"),
        }
    }
}

fn main() {
    let samples = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(50_000);
    let arm = arm();
    let goals = targets(&arm);
    let mut gb = babbler(&arm, goals.clone());
    learn(&arm, &mut gb, samples, &mut |gb| {
        if gb.epochs().is_multiple_of(50) {
            let rmse = evaluate(gb.llm(), &arm, &goals, None).rmse();
            println!(
                "{:>6} samples, {:>3} prototypes: validation RMSE {:.1} mm",
                gb.samples(),
                gb.llm().prototypes(),
                rmse * 1e3
            );
        }
    });
    let q = gb.inverse(&[0.3, 0.5]).expect("query");
    let mut x = vec![0.0; 2];
    arm.fk_unchecked(&q, &mut x);
    println!(
        "g(0.3, 0.5) reaches ({:.4}, {:.4}); {} targets, {} samples, {} trials",
        x[0],
        x[1],
        goals.len(),
        gb.samples(),
        gb.trials()
    );
}
