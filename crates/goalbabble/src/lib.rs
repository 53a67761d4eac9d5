//! # goalbabble
//!
//! A robot arm whose model is unknown or wrong learns its own inverse kinematics online, in few
//! samples, by hierarchical interest-driven goal babbling (Rayyes, Donat, Steil, ICRA 2020; the
//! goal babbling of Rolf, Steil and Gienger 2010/2011).
//!
//! This is the learning core: no I/O, no command line. [`GoalBabbler`] owns the whole per-sample
//! algorithm — the LLM inverse estimate ([`learner::Llm`]), the optional OARBF with parameter
//! sharing ([`learner::Oarbf`]), goal selection ([`goal`]), paths, exploratory noise and sample
//! weights ([`explore`]), home returns, phases of associative goal babbling, online episodic
//! mental replay ([`replay`]) and every random stream ([`rng`]). Drive it from your own robot loop:
//!
//! ```
//! use goalbabble::body::{JointLimits, Kinematics, PlanarArm};
//! use goalbabble::goal::Targets;
//! use goalbabble::{GoalBabbler, Home, Outcome};
//!
//! // A 3-link planar arm stands in for the robot; only `arm.fk` below is "the robot".
//! let arm = PlanarArm::new(vec![0.3; 3], 0.0, JointLimits::new(vec![-2.0; 3], vec![2.0; 3])?)?;
//! let q_home = vec![0.3, 0.6, 0.6];
//! let mut x_home = vec![0.0; 2];
//! arm.fk(&q_home, &mut x_home)?; // on a real robot: observe the hand at home
//! let goals = Targets::new(2, &[vec![0.5, 0.4], vec![0.3, 0.6], vec![0.6, 0.1]])?;
//! let mut gb = GoalBabbler::builder(arm.limits().clone(), Home { q: q_home, x: x_home }, goals)
//!     .seed(7)
//!     .build()?;
//! let mut x = vec![0.0; 2];
//! for _ in 0..2000 {
//!     let q = gb.next_command().to_vec(); // the joint command to execute
//!     arm.fk(&q, &mut x)?; // execute it; observe where the hand went
//!     gb.observe(Outcome::Observed(&x))?;
//! }
//! let q = gb.inverse(&[0.3, 0.6])?; // the learned inverse estimate
//! arm.fk(&q, &mut x)?;
//! assert!(goalbabble::distance(&x, &[0.3, 0.6]) < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The equations each item implements are indexed in the repository's `docs/equations.md`; the
//! design, with every choice where the paper leaves it open, is `docs/design.md`.
#![warn(missing_docs)]

pub mod babbler;
pub mod body;
pub mod echo;
pub mod eval;
pub mod explore;
pub mod goal;
pub mod learner;
mod linalg;
pub mod nonfinite;
pub mod params;
pub mod replay;
pub mod rng;

pub use babbler::{
    BabblerError, BuildError, EstimateParams, GoalBabbler, GoalBabblerBuilder, GoalBabblerParams, GoalBabblerState,
    GuardParams, Home, Model, OarbfSetup, Observation, Outcome, Phase, StepKind, Trial,
};
pub use body::{Body, BodyError, JointLimits, Kinematics, PlanarArm, SimBody};
pub use params::ParamError;

/// Euclidean distance `‖a − b‖` of two equally long vectors.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>().sqrt()
}

/// Squared Euclidean distance `‖a − b‖²` of two equally long vectors, summed in four partial sums
/// so that long vectors (50-joint postures) vectorise; it may differ from `distance²` in the last
/// bits for four or more coordinates.
pub fn distance_squared(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (u, v) in ca.zip(cb) {
        for i in 0..4 {
            let d = u[i] - v[i];
            acc[i] += d * d;
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(u, v)| (u - v) * (u - v)).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
