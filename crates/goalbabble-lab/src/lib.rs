//! # goalbabble-lab
//!
//! The lab layer over the learning core ([`goalbabble`]): TOML configs merged over embedded
//! presets and checked once ([`config`]), a config with its targets built ([`prepared`]), runs
//! with per-epoch evaluation, checkpoints and repetitions ([`mod@run`]), the result files with one
//! typed schema each ([`files`]) and how a run's are written and read back ([`results`]),
//! statistics over repetitions ([`stats`]), the paper's Table I ([`table1`]), the comparison with
//! the paper and explauto ([`compare`]) and pattern-search tuning ([`tune`]). The references live in the repository's `docs/`: `docs/config.md`,
//! `docs/files.md`, `docs/results.md`.
#![warn(missing_docs)]

pub mod bench;
pub mod calibrate;
pub mod cells;
pub mod checkpoints;
pub mod compare;
pub mod config;
pub mod files;
pub mod folders;
pub mod init;
pub mod on_robot;
pub mod points;
pub mod prepared;
pub mod results;
pub mod run;
pub mod stats;
pub mod table1;
pub mod tune;

pub use config::{Config, ConfigError, RawConfig};
pub use prepared::{PrepareError, Prepared};
pub use run::{drive, run, run_reps, Run, RunError, RunResult};
