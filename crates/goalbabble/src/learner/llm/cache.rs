//! Faster repeated queries of an LLM at fixed targets (a learning curve's evaluation): centres
//! never move once placed, so the prototypes a target gathers, their weights `ψ_k` and offsets
//! `x − c_k` stay the same until a new prototype is placed within the query radius or the
//! resolution changes (`llm.refine_after`). A
//! [`GatherCache`] keeps them per target; a query then only sums `Σ ψ_k (o_k + W_k d_k)` with the
//! current offsets and maps. Its answers are bit-identical to [`super::Llm::predict_unchecked`]'s.

use std::sync::atomic::{AtomicU64, Ordering};

use super::LlmScratch;

/// Source of lineages: every LLM value (new, cloned, read from a file) gets its own.
static LINEAGES: AtomicU64 = AtomicU64::new(1);

/// Which LLM value a [`GatherCache`] was filled from. A clone gets a new one, so a cache is never
/// trusted for another LLM value (a restored snapshot, say), only for the one that grew from it.
#[derive(Debug)]
pub(super) struct Lineage(u64);

impl Default for Lineage {
    fn default() -> Self {
        Self(LINEAGES.fetch_add(1, Ordering::Relaxed))
    }
}

impl Clone for Lineage {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// One target's gathered prototypes.
#[derive(Debug, Clone, Default)]
struct Entry {
    /// The target.
    x: Vec<f64>,
    /// Its gather: ids, weights, offsets `x − c_k`.
    gathered: LlmScratch,
    /// The LLM's prototype count at the gather.
    prototypes: usize,
    /// The LLM's resolution at the gather (the factor of `r` and `s`).
    resolution: f64,
    /// Whether a prototype was within the query radius (otherwise the nearest of all answered,
    /// which any new prototype can change: not kept).
    kept: bool,
}

/// The gathers of one LLM at a fixed list of targets, kept between queries
/// ([`super::Llm::predict_cached`], [`crate::learner::InverseEstimate::predict_cached`]).
#[derive(Debug, Clone, Default)]
pub struct GatherCache {
    lineage: u64,
    entries: Vec<Entry>,
    reused: u64,
    gathered: u64,
}

impl GatherCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// How many queries reused a gather and how many gathered afresh so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.reused, self.gathered)
    }
}

impl super::Llm {
    /// `g(x)` into `out` for target `t` of a fixed list, as [`super::Llm::predict_unchecked`]
    /// gives it, reusing `cache`'s gather of `x` when no prototype has been placed within the
    /// query radius since. Without checks (`x.len() == n`, `out.len() == m`).
    pub fn predict_cached(&self, t: usize, x: &[f64], out: &mut [f64], cache: &mut GatherCache) {
        if cache.lineage != self.lineage.0 {
            cache.lineage = self.lineage.0;
            cache.entries.clear();
        }
        if cache.entries.len() <= t {
            cache.entries.resize_with(t + 1, Entry::default);
        }
        let r2 = self.query_radius() * self.query_radius();
        let e = &mut cache.entries[t];
        let reusable = e.kept
            && e.resolution == self.resolution
            && e.x == x
            && e.prototypes <= self.prototypes()
            && (e.prototypes..self.prototypes()).all(|k| {
                let d2: f64 = self.center(k).iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
                d2 > r2
            });
        if reusable {
            cache.reused += 1;
        } else {
            self.gather(x, &mut e.gathered);
            e.x.clear();
            e.x.extend_from_slice(x);
            e.kept = e.gathered.d2.first().is_some_and(|&d2| d2 <= r2);
            e.resolution = self.resolution;
            cache.gathered += 1;
        }
        e.prototypes = self.prototypes();
        self.predict_gathered(&e.gathered, out);
    }
}
