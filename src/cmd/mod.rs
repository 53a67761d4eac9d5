//! The subcommands of the `goalbabble` binary, one module each.

pub mod plot;
pub mod progress;
pub mod query;
pub mod run;
pub mod serve;
pub mod table;
pub mod tune;
