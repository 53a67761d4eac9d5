//! Learners of the inverse estimate `g(x) ≈ q`: the Local Linear Map (DESIGN §3).

pub mod grid;
pub mod llm;

pub use llm::{Llm, LlmError, LlmModel, LlmParams, LlmScratch};
