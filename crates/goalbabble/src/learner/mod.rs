//! Learners of the inverse estimate `g(x) ≈ q`: the Local Linear Map (docs/design.md §3).

pub mod grid;
pub mod llm;
pub mod oarbf;

pub use llm::{Llm, LlmError, LlmModel, LlmParams, LlmScratch};
pub use oarbf::{
    Feedback, NeuronInit, Normaliser, Oarbf, OarbfError, OarbfModel, OarbfParams, OarbfQuery, OarbfUpdate,
};
