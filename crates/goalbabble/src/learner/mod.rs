//! Learners of the inverse estimate `g(x) ≈ q`: the Local Linear Map (docs/design.md §3), the
//! OARBF (§5, §14) and the sample memory (§15); [`InverseEstimate`] is what evaluation queries.

pub mod grid;
pub mod llm;
pub mod memory;
pub mod oarbf;
pub mod prior;

pub use memory::{Memory, MemoryError, MemoryModel, MemoryParams, MemoryScratch};

pub use llm::{Llm, LlmError, LlmFit, LlmModel, LlmParams, LlmScratch};
pub use oarbf::{
    Feedback, GoalbabbleOarbf, NeuronInit, Normaliser, Oarbf, OarbfError, OarbfModel, OarbfParams, OarbfScratch,
};
pub use prior::llm_from_model;

/// An inverse estimate `g(x) ≈ q` that evaluation queries: the [`Llm`] or the [`Memory`].
pub trait InverseEstimate {
    /// Task dimensions `n`.
    fn n(&self) -> usize;
    /// Joints `m`.
    fn m(&self) -> usize;
    /// `g(x)` into `q` (unclipped): `x` of `n` finite values, `q` of `m`. Allocation-free once
    /// `s` has served a query.
    fn predict_into(&self, x: &[f64], q: &mut [f64], s: &mut EstimateScratch);
}

/// Reusable buffers for [`InverseEstimate::predict_into`], whichever learner answers; one per
/// thread that queries.
#[derive(Debug, Clone, Default)]
pub struct EstimateScratch {
    llm: LlmScratch,
    memory: MemoryScratch,
}

impl InverseEstimate for Llm {
    fn n(&self) -> usize {
        Llm::n(self)
    }
    fn m(&self) -> usize {
        Llm::m(self)
    }
    fn predict_into(&self, x: &[f64], q: &mut [f64], s: &mut EstimateScratch) {
        self.predict_unchecked(x, q, &mut s.llm);
    }
}

impl InverseEstimate for Memory {
    fn n(&self) -> usize {
        Memory::n(self)
    }
    fn m(&self) -> usize {
        Memory::m(self)
    }
    fn predict_into(&self, x: &[f64], q: &mut [f64], s: &mut EstimateScratch) {
        self.predict_unchecked(x, q, &mut s.memory);
    }
}
