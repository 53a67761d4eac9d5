//! `model.json`: the learned inverse ([`goalbabble::Model`]) with the body it was learned on;
//! `goalbabble reach` loads it.

use std::path::Path;

use goalbabble::learner::{Llm, LlmModel, Memory, MemoryModel, Oarbf, OarbfModel};
use goalbabble::Model;
use serde::{Deserialize, Serialize};

use super::{read_text, versioned, FileError};
use crate::config::{BodySpec, ConfigError, RawBody};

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

/// How far beyond the learned positions a target is still answered without a warning, in
/// prototype radii: every position learned lies within one radius of a prototype centre.
const LEARNED_MARGIN: f64 = 2.0;

impl LoadedModel {
    /// The body the model was learned on, built from the file's description. A relative URDF
    /// path is relative to the config the run read, which usually sits above its results: it is
    /// looked for from the model's folder, the two folders above it, then the current folder.
    pub fn body(&self, model_path: &Path) -> Result<BodySpec, ConfigError> {
        let folder = model_path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let mut tried: Vec<&Path> = folder.ancestors().take(3).collect();
        tried.push(Path::new("."));
        let mut first_error = None;
        for base in tried {
            match self.file.body.build(base) {
                Ok(b) if b.model.m() == self.llm.m() && b.model.n() == self.llm.n() => return Ok(b),
                Ok(b) => {
                    first_error.get_or_insert(ConfigError::Invalid(format!(
                        "the model's body built from {} has m = {}, n = {}, but the model m = {}, n = {}",
                        base.display(),
                        b.model.m(),
                        b.model.n(),
                        self.llm.m(),
                        self.llm.n()
                    )));
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.unwrap_or_else(|| ConfigError::Invalid("the model's body cannot be built".into())))
    }

    /// The posture the model gives for target `x` (the sample memory's when it has one, else the
    /// LLM's), clipped to `limits`, as `GoalBabbler::inverse` answers.
    pub fn inverse(&self, x: &[f64], limits: &goalbabble::JointLimits) -> Result<Vec<f64>, String> {
        let mut q = match &self.memory {
            Some(mem) => mem.query(x).map_err(|e| e.to_string())?,
            None => self.llm.query(x).map_err(|e| e.to_string())?,
        };
        limits.clip(&mut q);
        Ok(q)
    }

    /// How far target `x` is from every position the model learned, when that is farther than
    /// [`LEARNED_MARGIN`] prototype radii (the nearest prototype centre, or with a sample memory
    /// the nearest stored sample): its answer there is an extrapolation. `None` inside.
    pub fn outside(&self, x: &[f64]) -> Option<f64> {
        let d = match &self.memory {
            Some(mem) => mem.nearest_distance(x),
            None => self.llm.nearest_distance(x),
        };
        (d.is_nan() || d > LEARNED_MARGIN * self.llm.radius()).then_some(d)
    }
}
