//! Exploration of online goal babbling (Rolf, Steil, Gienger 2010; DESIGN §4): structured
//! exploratory noise, target paths, the `w_dir · w_eff` sample weights and the babbling loop.

pub mod babbler;
pub mod noise;
pub mod path;
pub mod weight;

pub use babbler::{BabbleError, BabbleParams, Babbler, StepInfo, StepKind};
pub use noise::ExploratoryNoise;
pub use path::PathLength;
