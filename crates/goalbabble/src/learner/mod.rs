//! Learners of the inverse estimate `g(x) ≈ q`: the Local Linear Map (docs/design.md §3), the
//! OARBF (§5, §14) and the sample memory (§15); [`InverseEstimate`] is what evaluation queries.

pub mod grid;
pub mod llm;
pub mod memory;
pub mod oarbf;
pub mod prior;

pub use memory::{Memory, MemoryError, MemoryModel, MemoryParams, MemoryScratch};

pub use llm::{GatherCache, Llm, LlmError, LlmFit, LlmModel, LlmParams, LlmScratch};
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
    /// `g(x)` for target `t` of a fixed list, as [`InverseEstimate::predict_into`] gives it,
    /// reusing `cache`'s earlier answer where the estimate can tell it is unchanged (the LLM:
    /// [`Llm::predict_cached`]); the default computes it.
    fn predict_cached(&self, t: usize, x: &[f64], q: &mut [f64], s: &mut EstimateScratch, cache: &mut GatherCache) {
        let _ = (t, cache);
        self.predict_into(x, q, s);
    }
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
    fn predict_cached(&self, t: usize, x: &[f64], q: &mut [f64], _s: &mut EstimateScratch, cache: &mut GatherCache) {
        Llm::predict_cached(self, t, x, q, cache);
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
