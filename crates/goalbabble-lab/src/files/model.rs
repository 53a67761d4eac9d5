//! `model.json`: the learned inverse ([`goalbabble::Model`]) with the body it was learned on;
//! `goalbabble reach` loads it.

use std::path::Path;

use goalbabble::learner::{Llm, LlmModel, Memory, MemoryModel, Oarbf, OarbfModel};
use goalbabble::Model;
use serde::{Deserialize, Serialize};

use super::{read_text, versioned, FileError};
use crate::config::RawBody;

/// The contents of `model.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always [`ModelFile::FORMAT`].
    pub format: String,
    /// [`ModelFile::VERSION`].
    pub version: u32,
    /// The body description from the config.
    pub body: RawBody,
    /// The home posture.
    pub q_home: Vec<f64>,
    /// The LLM (`maps[k]` is `W_k` row-major).
    pub llm: LlmModel,
    /// The OARBF, when it learned alongside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf: Option<OarbfModel>,
    /// The sample memory, when it replaced the LLM (every sample learned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory: Option<MemoryModel>,
}

/// A model file read back, its learners rebuilt and checked.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    /// The file.
    pub file: ModelFile,
    /// Its LLM.
    pub llm: Llm,
    /// Its OARBF.
    pub oarbf: Option<Oarbf>,
    /// Its sample memory.
    pub memory: Option<Memory>,
}

impl ModelFile {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-model";
    /// The version this build writes and reads.
    pub const VERSION: u32 = 1;

    /// The file for `model`, learned on `body`.
    pub fn new(body: RawBody, model: Model) -> Self {
        Self {
            format: Self::FORMAT.into(),
            version: Self::VERSION,
            body,
            q_home: model.q_home,
            llm: model.llm,
            oarbf: model.oarbf,
            memory: model.memory,
        }
    }

    /// The file as JSON (floats round-trip exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Parses and checks a model file's text (`source` names it in errors), rebuilding its learners.
    pub fn parse(text: &str, source: &str) -> Result<LoadedModel, FileError> {
        let file: ModelFile = versioned(text, source, "model", Self::FORMAT, Self::VERSION)?;
        let bad = |message: String| FileError::Malformed {
            path: source.into(),
            what: "model",
            message,
        };
        let llm = Llm::from_model(&file.llm).map_err(|e| bad(e.to_string()))?;
        let oarbf = match &file.oarbf {
            Some(o) => Some(Oarbf::from_model(o).map_err(|e| bad(e.to_string()))?),
            None => None,
        };
        let memory = match &file.memory {
            Some(mm) => Some(Memory::from_model(mm).map_err(|e| bad(e.to_string()))?),
            None => None,
        };
        if let Some(mem) = &memory {
            if mem.n() != llm.n() || mem.m() != llm.m() {
                return Err(bad(format!(
                    "the memory maps {} to {} dimensions, the LLM {} to {}",
                    mem.n(),
                    mem.m(),
                    llm.n(),
                    llm.m()
                )));
            }
        }
        if file.q_home.len() != llm.m() {
            return Err(bad(format!(
                "q_home has {} values, the LLM {} joints",
                file.q_home.len(),
                llm.m()
            )));
        }
        Ok(LoadedModel {
            file,
            llm,
            oarbf,
            memory,
        })
    }

    /// Reads and checks a model file.
    pub fn read(path: &Path) -> Result<LoadedModel, FileError> {
        Self::parse(&read_text(path)?, &path.display().to_string())
    }
}
