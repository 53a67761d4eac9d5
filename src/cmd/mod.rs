//! The subcommands of the `goalbabble` binary, one module each.

pub mod bench;
pub mod compare;
pub mod init;
pub mod plot;
pub mod progress;
pub mod query;
pub mod run;
pub mod serve;
pub mod table;
pub mod tune;

/// What a command that writes results shows besides its files: shared by `run`, `resume`,
/// `table1` and `merge`.
#[derive(clap::Args, Debug, Default, Clone, Copy)]
pub struct ShowArgs {
    /// No progress bar and no summary.
    #[arg(long, short)]
    pub quiet: bool,
    /// Do not draw the figures and index.html (`goalbabble plot DIR` draws them later).
    #[arg(long)]
    pub no_plots: bool,
}
