#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod aggregate;
pub mod body;
pub mod config;
pub mod eval;
pub mod experiment;
pub mod explore;
pub mod goal;
pub mod learner;
mod nonfinite;
pub mod output;
pub mod points;
pub mod remote;
pub mod replay;
pub mod report;
pub mod rng;
pub mod session;
pub mod table1;
pub mod tune;

pub use body::{Body, BodyError, JointLimits, Kinematics, PlanarArm, SimBody};
pub use config::{Config, ConfigError, RawConfig};
pub use experiment::{run, EpochRecord, Prepared, RunResult};
pub use explore::Babbler;
pub use goal::{GoalSelector, RandomSelector, Targets};
pub use learner::{Llm, LlmParams};

/// Euclidean distance `‖a − b‖` of two equally long vectors.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>().sqrt()
}
