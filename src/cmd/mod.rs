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

/// The flags `bench` and `compare` share: repetitions on one seed, overrides, an output file.
#[derive(clap::Args, Debug, Clone)]
pub struct RepsArgs {
    /// Repetitions per case.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub reps: u64,
    /// The learning seed (repetition r uses the streams of (seed, r)); keep it apart from the
    /// seeds parameters were tuned on.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Override any config field of every case (repeatable), e.g. --set schedule.epochs=100.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Write the table to this file too.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

impl RepsArgs {
    /// The repetition indices `0..reps`.
    pub fn indices(&self) -> Vec<u64> {
        (0..self.reps).collect()
    }

    /// "N repetitions, seed S[, --set …]", for a table's caption.
    pub fn caption(&self) -> String {
        let set = if self.set.is_empty() {
            String::new()
        } else {
            format!(", --set {}", self.set.join(" --set "))
        };
        format!("{} repetitions, seed {}{set}", self.reps, self.seed)
    }

    /// Prints `text` and writes it to `--out` when given.
    pub fn emit(&self, text: &str) -> anyhow::Result<()> {
        print!("{text}");
        if let Some(out) = &self.out {
            goalbabble_lab::files::write_atomic(out, text.as_bytes())?;
        }
        Ok(())
    }
}
