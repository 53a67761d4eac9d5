//! When and how a single run's checkpoint is written ([`Checkpointer`]): after an epoch at most
//! once per interval, and always on interruption and at the end; and how a run is continued from
//! its folder ([`resume_point`]).

use std::path::{Path, PathBuf};
use std::time::Instant;

use goalbabble::body::Body;

use crate::files::checkpoint::{CheckpointFile, CHECKPOINT, CHECKPOINT_PREV};
use crate::files::FileError;
use crate::prepared::Prepared;
use crate::run::Run;

/// Writes a run's checkpoints into its folder.
#[derive(Debug, Clone)]
pub struct Checkpointer {
    dir: PathBuf,
    config: String,
    base_dir: PathBuf,
    robot: Option<String>,
    interval_s: f64,
    enabled: bool,
    last: Option<Instant>,
}

impl Checkpointer {
    /// Checkpoints of a run of `prepared` into `dir`, after an epoch only when `interval_s`
    /// seconds have passed since the last one (0: after every epoch); none when not `enabled`.
    /// `base_dir` resolves the config's relative paths; `robot` is the remote robot's spec.
    pub fn new(
        dir: &Path,
        prepared: &Prepared,
        base_dir: &Path,
        robot: Option<String>,
        interval_s: f64,
        enabled: bool,
    ) -> Self {
        Self {
            dir: dir.to_path_buf(),
            config: toml::to_string(&prepared.config.raw).unwrap_or_default(),
            base_dir: base_dir.to_path_buf(),
            robot,
            interval_s,
            enabled,
            last: None,
        }
    }

    /// Writes the checkpoint now (`finished`: the run's results are written or about to be).
    pub fn write(&mut self, run: &Run<'_>, body: &dyn Body, finished: bool) -> Result<(), FileError> {
        if !self.enabled {
            return Ok(());
        }
        let file = CheckpointFile {
            format: CheckpointFile::FORMAT.into(),
            version: CheckpointFile::VERSION,
            goalbabble_version: env!("CARGO_PKG_VERSION").into(),
            config: self.config.clone(),
            base_dir: self.base_dir.clone(),
            robot: self.robot.clone(),
            body_rng: body.noise_stream().cloned(),
            finished,
            run: run.state(),
        };
        file.write(&self.dir)?;
        self.last = Some(Instant::now());
        Ok(())
    }

    /// Writes the checkpoint after an epoch if the interval has passed since the last one.
    pub fn after_epoch(&mut self, run: &Run<'_>, body: &dyn Body) -> Result<(), FileError> {
        if self.last.is_none_or(|t| t.elapsed().as_secs_f64() >= self.interval_s) {
            self.write(run, body, false)?;
        }
        Ok(())
    }

    /// The checkpoint's path.
    pub fn path(&self) -> PathBuf {
        self.dir.join(CHECKPOINT)
    }
}

/// Where a run in `dir` continues from: `explicit` if given, else `dir/checkpoint.json`, or the
/// previous checkpoint when the latest is missing (killed between the two renames of a write) or
/// damaged — a damaged one is moved aside to `checkpoint.json.damaged`, so that the next write
/// keeps the intact previous one. Returns the checkpoint and a note to show when it fell back.
pub fn resume_point(dir: &Path, explicit: Option<&Path>) -> Result<(CheckpointFile, Option<String>), ResumeError> {
    if let Some(p) = explicit {
        return Ok((CheckpointFile::read(p)?, None));
    }
    let path = dir.join(CHECKPOINT);
    let prev = dir.join(CHECKPOINT_PREV);
    match CheckpointFile::read(&path) {
        Ok(cp) => Ok((cp, None)),
        Err(e) if prev.exists() => {
            let older = CheckpointFile::read(&prev).map_err(|e2| ResumeError::Damaged {
                error: e.clone(),
                hint: format!("the previous checkpoint is not usable either: {e2}"),
            })?;
            if !path.exists() {
                let note = format!("{} is missing; continuing from {}", path.display(), prev.display());
                return Ok((older, Some(note)));
            }
            let aside = dir.join(format!("{CHECKPOINT}.damaged"));
            std::fs::rename(&path, &aside).map_err(|x| {
                ResumeError::File(FileError::Write {
                    path: aside.display().to_string(),
                    message: x.to_string(),
                })
            })?;
            let note = format!(
                "{e}\ncontinuing from the previous checkpoint {} instead (the epochs since it run again); the damaged one is kept as {}",
                prev.display(),
                aside.display()
            );
            Ok((older, Some(note)))
        }
        Err(e) => Err(e.into()),
    }
}

/// Whether `dir` holds a finished run's complete result files (each one parses).
pub fn results_complete(dir: &Path) -> bool {
    use crate::files::{epochs, model::ModelFile, summary::SummaryFile, targets};
    matches!(SummaryFile::read(dir), Ok(SummaryFile::Run(_)))
        && ModelFile::read(&dir.join("model.json")).is_ok()
        && epochs::read(dir).is_ok()
        && targets::read(&dir.join("train_targets.csv")).is_ok()
        && targets::read(&dir.join("test_targets.csv")).is_ok()
}

/// Why a run cannot be continued from its folder.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResumeError {
    /// A checkpoint that cannot be read.
    #[error(transparent)]
    File(#[from] FileError),
    /// The latest checkpoint is damaged.
    #[error("{error}\n{hint}")]
    Damaged {
        /// What is wrong with it.
        error: FileError,
        /// What to do.
        hint: String,
    },
}
