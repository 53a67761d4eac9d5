//! `checkpoint.json`: the whole state of a single run ([`RunState`]: the [`GoalBabbler`]'s state,
//! the records so far and the run's own random stream), written after epochs and on interruption;
//! `goalbabble resume DIR` continues from it. A new checkpoint is written to a synced temporary
//! file; the one it replaces becomes `checkpoint.prev.json`, so one complete checkpoint always
//! exists under one of the two names.
//!
//! [`GoalBabbler`]: goalbabble::GoalBabbler

use std::io::Write;
use std::path::{Path, PathBuf};

use goalbabble::rng::Rng;
use goalbabble::GoalBabblerState;
use serde::{Deserialize, Serialize};

use super::epochs::EpochRow;
use super::{versioned, FileError};
use crate::config::RawConfig;

/// The checkpoint's file name in a run's folder.
pub const CHECKPOINT: &str = "checkpoint.json";
/// The checkpoint before it.
pub const CHECKPOINT_PREV: &str = "checkpoint.prev.json";

/// A run between two samples, as data ([`crate::run::Run::state`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunState {
    /// Learning seed.
    pub seed: u64,
    /// Repetition.
    pub rep: u64,
    /// The learner.
    pub babbler: GoalBabblerState,
    /// Records of the finished epochs (epoch 0 first).
    pub epochs: Vec<EpochRow>,
    /// The interest of every goal after every finished epoch.
    pub interest: Vec<Vec<f64>>,
    /// The stream of the "as observed" evaluation noise.
    pub eval_rng: Rng,
    /// Why the run stopped early, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped: Option<String>,
    /// Sum of the weights of the epoch in progress, and its samples.
    pub weight_sum: f64,
    /// What the run measured on its robot, when it learns on one that is not the model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<super::robot::RobotRecord>,
}

/// The contents of `checkpoint.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointFile {
    /// Always [`CheckpointFile::FORMAT`].
    pub format: String,
    /// [`CheckpointFile::VERSION`].
    pub version: u32,
    /// The goalbabble that wrote it.
    pub goalbabble_version: String,
    /// The whole merged config, as TOML.
    pub config: String,
    /// The folder relative paths in the config are resolved against.
    pub base_dir: PathBuf,
    /// The remote robot (`--robot`), if the run learned on one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// The simulated body's observation-noise stream, for a simulated body.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_rng: Option<Rng>,
    /// Whether the run had finished (its results are written).
    pub finished: bool,
    /// The run's state.
    pub run: RunState,
}

impl CheckpointFile {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-checkpoint";
    /// The version this build writes and reads (2: the state of a `GoalBabbler`).
    pub const VERSION: u32 = 2;

    /// The config of the run.
    pub fn raw_config(&self, source: &str) -> Result<RawConfig, FileError> {
        let malformed = |message: String| FileError::Malformed {
            path: source.into(),
            what: "checkpoint",
            message: format!("its config: {message}"),
        };
        let mut table: toml::Table = toml::from_str(&self.config).map_err(|e| malformed(e.to_string()))?;
        crate::config::migrate_oarbf(&mut table).map_err(|e| malformed(e.to_string()))?;
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| malformed(e.to_string()))
    }

    /// Parses and checks a checkpoint's text (`source` names it in errors).
    pub fn parse(text: &str, source: &str) -> Result<Self, FileError> {
        versioned(text, source, "checkpoint", Self::FORMAT, Self::VERSION)
    }

    /// Reads and checks a checkpoint file.
    pub fn read(path: &Path) -> Result<Self, FileError> {
        Self::parse(&super::read_text(path)?, &path.display().to_string())
    }

    /// Writes the checkpoint to `dir/checkpoint.json`, keeping the one it replaces as
    /// `dir/checkpoint.prev.json` (see the module docs).
    pub fn write(&self, dir: &Path) -> Result<(), FileError> {
        let path = dir.join(CHECKPOINT);
        let err = |e: std::io::Error| FileError::Write {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let json = serde_json::to_string(self).map_err(|e| err(std::io::Error::other(e)))?;
        super::manifest::record(dir, CHECKPOINT)?;
        super::manifest::record(dir, CHECKPOINT_PREV)?;
        let tmp = super::temp_path(&path);
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(json.as_bytes())?;
            f.sync_all()
        })();
        if let Err(e) = written {
            let _ = std::fs::remove_file(&tmp);
            return Err(err(e));
        }
        if path.exists() {
            std::fs::rename(&path, dir.join(CHECKPOINT_PREV)).map_err(err)?;
        }
        std::fs::rename(&tmp, &path).map_err(err)
    }
}
