//! The Local Linear Map inverse estimate of goal babbling (Rolf, Steil, Gienger 2010/2011;
//! docs/design.md §3):
//!
//! `g(x) = Σ_k ψ_k(x) (o_k + W_k (x − c_k))`, `ψ_k = b_k / Σ_j b_j`,
//! `b_k = exp(−‖x − c_k‖² / (2 s²))`.
//!
//! Only prototypes within `cutoff · s` (and at least within `r`) of `x` take part; a hash grid
//! finds them, so a step stays cheap with thousands of prototypes. With the default cutoff of
//! 4 s a left-out prototype weighs less than `e^{-8} ≈ 3·10⁻⁴` of the nearest ones.

use nalgebra::{DMatrixView, DMatrixViewMut, DVectorView, DVectorViewMut};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::params::ParamError;

use super::grid::Grid;

mod cache;
mod model;
#[cfg(test)]
mod tests;

pub use cache::GatherCache;
pub use model::LlmModel;

/// Errors of the LLM: bad parameters, inputs of the wrong size, non-finite values, bad model files.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LlmError {
    /// A parameter is out of its range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// An input or model array has the wrong length.
    #[error("{what} should have {expected} values, but has {got}")]
    Dimension {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// An input holds NaN or an infinite value.
    #[error("{what} should be finite, but holds {value}")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A model file is not an LLM model of a version this build reads.
    #[error("not a goalbabble LLM model: {0}")]
    Format(String),
    /// The estimate has diverged: its error at a sample is this large (or not finite).
    #[error(
        "the inverse estimate diverged (a joint error of {error:.3e} at a sample, more than 1e6): lower the learning rate llm.eta (near joint limits, cap explore.w_eff_cap = 2)"
    )]
    Diverged {
        /// The largest joint error at the sample.
        error: f64,
    },
}

/// A joint error at a sample (rad, or m for prismatic joints) beyond which the estimate counts as
/// diverged: no healthy estimate of any arm is off by a million radians.
pub const DIVERGED: f64 = 1e6;

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// How a learning step fits the local maps `(o_k, W_k)` to a sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "lowercase")]
pub enum LlmFit {
    /// The paper's weighted gradient step with learning rate `η` (and `map_rate` for the maps).
    #[default]
    Gradient,
    /// The gradient step with a rate that falls as each prototype learns (docs/design.md §3):
    /// `η_k = η · max(A₀ / (A₀ + A_k), ANNEAL_FLOOR)`, with `A_k` the weight `w ψ_k` of the
    /// samples prototype `k` has learned, this one included, and `A₀` = [`ANNEAL_FADE`] — a stochastic-approximation schedule
    /// per prototype, so a new prototype learns at full rate and a seasoned one settles instead of
    /// following every sample; the floor keeps it following a changing arm. goalbabble's default
    /// on the 10R arm (`planar10`).
    Annealed,
    /// Weighted recursive least squares per prototype (docs/design.md §3): each prototype keeps
    /// the covariance `P_k` of its `[o_k, W_k]`, so a new prototype learns at once and a seasoned
    /// one slowly, with a forgetting that fades as the prototype has seen more samples. `η` and
    /// `map_rate` take no part.
    Rls,
}

impl LlmFit {
    fn is_gradient(&self) -> bool {
        *self == LlmFit::Gradient
    }
}

/// The RLS fit's prior variance of an offset (rad²; docs/design.md §3); a map's is `RLS_PRIOR / r²`,
/// so that a map's effect over one radius starts as uncertain as an offset. Measured against 1 and
/// 10 on the iiwa and the 10R arm: 3 was as good or better on both.
pub const RLS_PRIOR: f64 = 3.0;
/// The RLS fit's forgetting factor of a fresh prototype: `λ = 1 − (1 − RLS_FORGET) · A₀ / (A₀ + A_k)`,
/// with `A_k` the weight the prototype has seen. On the 10R arm 0.8 collapsed in every
/// repetition, 0.95 learned slower on the 10R arm and the iiwa.
pub const RLS_FORGET: f64 = 0.9;
/// `A₀` of [`RLS_FORGET`]: the seen weight at which a prototype forgets half as fast as a fresh one.
/// On the 10R arm 30 and 300 both collapsed in several repetitions.
pub const RLS_FADE: f64 = 80.0;
/// `A₀` of [`LlmFit::Annealed`]: the seen weight at which a prototype's step is half of `η`. On
/// the 10R arm (20 repetitions of seeds 1 and 5002, 50 000 samples) 100 ended at 1.7 mm against
/// 2.0–2.1 mm for 30 and 2.2–2.4 mm for 300.
pub const ANNEAL_FADE: f64 = 100.0;
/// The smallest factor of `η` in [`LlmFit::Annealed`]: a seasoned prototype still follows a
/// changing arm. 0.05 ended as 0.15 on the 10R arm.
pub const ANNEAL_FLOOR: f64 = 0.15;

/// The factor of `η` for a prototype that has learned the weight `seen` ([`LlmFit::Annealed`]).
fn anneal(seen: f64) -> f64 {
    (ANNEAL_FADE / (ANNEAL_FADE + seen)).max(ANNEAL_FLOOR)
}

/// How fast `r` and `s` shrink after [`LlmParams::refine_after`] samples: `(t₀ / t)^0.2`. On the
/// iiwa, the Panda and the 2.9 m `big6` after 20 000 samples (seed 5001, 20 repetitions) 0.2 was
/// level with 0.15 and 0.25, better than 1/7 and 1/3 (the same samples per prototype in 3-D),
/// and the only one without a collapse on `big6` (docs/design.md §3).
pub const REFINE_EXPONENT: f64 = 0.2;

/// The LLM's hyperparameters (plain data; [`LlmParams::check`] validates them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct LlmParams {
    /// Learning rate `η` of the weighted gradient step (`fit = "gradient"`; with
    /// `fit = "annealed"` a fresh prototype's).
    pub eta: f64,
    /// Insertion radius `r`: a sample farther than `r` from every centre becomes a new prototype.
    pub radius: f64,
    /// Kernel width `s` of `b_k`.
    pub width: f64,
    /// Prototypes farther than `cutoff · s` from the query are left out (their weight is < e^{-cutoff²/2}).
    pub cutoff: f64,
    /// Gradient step: the maps' learning rate relative to the offsets' (`W_k += η · map_rate · w ψ_k e
    /// dᵀ`; 1 in the paper). The maps see the sample through `d = x − c_k`, which is small within a
    /// prototype's reach, so they learn `|d|²` times slower than the offsets at `map_rate = 1`.
    #[cfg_attr(feature = "schema", schemars(extend("default" = 1.0)))]
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub map_rate: f64,
    /// How the local maps are fitted: `"gradient"` (the paper's step, with `eta` and `map_rate`),
    /// `"annealed"` (that step with a rate that falls as each prototype learns, `planar10`'s) or
    /// `"rls"` (recursive least squares per prototype, what `goalbabble init` writes;
    /// docs/design.md §3).
    #[cfg_attr(feature = "schema", schemars(extend("default" = "gradient")))]
    #[serde(default, skip_serializing_if = "LlmFit::is_gradient")]
    pub fit: LlmFit,
    /// Coarse to fine: after this many samples learned with growth, `t₀`, the insertion radius and
    /// the kernel width shrink by `(t₀ / t)^0.2` at sample `t`, so that new prototypes fill in
    /// between the first ones where the arm has been. Unset: `r` and `s` stay fixed (the paper).
    /// docs/design.md §3.
    #[cfg_attr(feature = "schema", schemars(extend("default" = null)))]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refine_after: Option<u64>,
}

impl Default for LlmParams {
    /// docs/design.md §10's calibration on the paper's 10R arm (a ~1 m arm): `η = 0.9`,
    /// `r = s = 0.1` m, cutoff 4, the gradient step.
    fn default() -> Self {
        Self {
            eta: 0.9,
            radius: 0.1,
            width: 0.1,
            cutoff: 4.0,
            map_rate: 1.0,
            fit: LlmFit::Gradient,
            refine_after: None,
        }
    }
}

impl LlmParams {
    /// goalbabble's defaults (those of the preset `planar10`, docs/design.md §11–§12), with `r` and
    /// `s` in units of the arm's size: `η = 0.9`, `r = s = 0.1`, cutoff 3, `map_rate = 30`, the
    /// annealed gradient step. For an arm whose hand moves in 3-D, set `fit` to [`LlmFit::Rls`]
    /// (as `goalbabble init` does; docs/design.md §3). Convert with [`LlmParams::scaled`].
    pub fn recommended() -> Self {
        Self {
            cutoff: 3.0,
            map_rate: 30.0,
            fit: LlmFit::Annealed,
            ..Self::default()
        }
    }

    /// These parameters with `r` and `s` given in units of `size` metres converted to metres, and
    /// `map_rate` to the same rate per unit of size (`map_rate / size²`: the maps' step grows with
    /// `|x − c_k|²`, docs/design.md §11).
    pub fn scaled(mut self, size: f64) -> Self {
        self.radius *= size;
        self.width *= size;
        self.map_rate /= size * size;
        self
    }

    /// Checks every parameter: all finite and > 0.
    pub fn check(&self) -> Result<(), LlmError> {
        for (name, value) in [
            ("llm.eta", self.eta),
            ("llm.radius", self.radius),
            ("llm.width", self.width),
            ("llm.cutoff", self.cutoff),
            ("llm.map_rate", self.map_rate),
        ] {
            crate::params::positive(name, value)?;
        }
        if let Some(t0) = self.refine_after {
            crate::params::require("llm.refine_after", t0 as f64, t0 > 0, "> 0 samples")?;
        }
        Ok(())
    }

    /// The neighbourhood radius of a query: `max(cutoff · s, r)`.
    pub fn query_radius(&self) -> f64 {
        (self.cutoff * self.width).max(self.radius)
    }

    /// The factor of `r` and `s` after `learned` samples: 1 up to `refine_after = t₀`, then
    /// `(t₀ / t)^REFINE_EXPONENT` ([`LlmParams::refine_after`]).
    pub fn resolution(&self, learned: u64) -> f64 {
        match self.refine_after {
            Some(t0) if learned > t0 => (t0 as f64 / learned as f64).powf(REFINE_EXPONENT),
            _ => 1.0,
        }
    }
}

/// Reusable buffers for queries of an [`Llm`]; one per thread that queries it.
#[derive(Debug, Clone, Default)]
pub struct LlmScratch {
    ids: Vec<u32>,
    d2: Vec<f64>,
    psi: Vec<f64>,
    diff: Vec<f64>,
    dbar: Vec<f64>,
    gk: Vec<f64>,
    out: Vec<f64>,
    err: Vec<f64>,
    pu: Vec<f64>,
    nearest_d2: f64,
}

/// The Local Linear Map: centres `c_k ∈ R^n` (fixed once placed), offsets `o_k ∈ R^m` and maps
/// `W_k ∈ R^{m×n}` (learned).
#[derive(Debug, Clone)]
pub struct Llm {
    n: usize,
    m: usize,
    params: LlmParams,
    centers: Vec<f64>,
    offsets: Vec<f64>,
    /// Column-major `m × n` per prototype.
    maps: Vec<f64>,
    /// With [`LlmFit::Rls`]: the covariance `P_k` of `[o_k, W_k]`, row-major `(n+1)²` per prototype
    /// (empty with the gradient step).
    covs: Vec<f64>,
    /// With [`LlmFit::Rls`] and [`LlmFit::Annealed`]: the weight `A_k` of the samples each
    /// prototype has learned (empty with the gradient step).
    seen: Vec<f64>,
    grid: Grid,
    /// Samples learned with growth (the executed ones; replays do not grow).
    learned: u64,
    /// The factor of `r` and `s` after `learned` samples ([`LlmParams::resolution`]).
    resolution: f64,
    scratch: LlmScratch,
    /// Which LLM value this is, for [`GatherCache`].
    lineage: cache::Lineage,
}

fn check_vec(what: &'static str, v: &[f64], len: usize) -> Result<(), LlmError> {
    if v.len() != len {
        return Err(LlmError::Dimension {
            what,
            expected: len,
            got: v.len(),
        });
    }
    if let Some(&value) = v.iter().find(|v| !v.is_finite()) {
        return Err(LlmError::NonFinite { what, value });
    }
    Ok(())
}

/// A new prototype's RLS covariance `diag(p₀, p₀/r², …)` (`RLS_PRIOR`, radius² `r2`) into `p`
/// (`n1 × n1`, row-major).
fn prior_covariance(p: &mut [f64], n1: usize, r2: f64) {
    p.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..n1 {
        p[i * n1 + i] = if i == 0 { RLS_PRIOR } else { RLS_PRIOR / r2 };
    }
}

/// `P u` into `pu` with `u = [1; d]` (`P` row-major, `(d.len() + 1)²`), and `uᵀ P u`.
fn covariance_times(p: &[f64], d: &[f64], pu: &mut [f64]) -> f64 {
    let mut upu = 0.0;
    for (i, (v, row)) in pu.iter_mut().zip(p.chunks_exact(d.len() + 1)).enumerate() {
        *v = row[0] + row[1..].iter().zip(d).map(|(a, b)| a * b).sum::<f64>();
        upu += *v * if i == 0 { 1.0 } else { d[i - 1] };
    }
    upu
}

impl Llm {
    /// The start of goal babbling: one prototype `c_1 = x_home`, `o_1 = q_home`, `W_1 = 0`, so
    /// that `g ≡ q_home`.
    pub fn new(params: LlmParams, x_home: &[f64], q_home: &[f64]) -> Result<Self, LlmError> {
        params.check()?;
        let (n, m) = (x_home.len(), q_home.len());
        if n == 0 || m == 0 {
            return Err(LlmError::Dimension {
                what: "x_home and q_home",
                expected: 1,
                got: 0,
            });
        }
        check_vec("x_home", x_home, n)?;
        check_vec("q_home", q_home, m)?;
        let mut llm = Self {
            n,
            m,
            params,
            centers: Vec::new(),
            offsets: Vec::new(),
            maps: Vec::new(),
            covs: Vec::new(),
            seen: Vec::new(),
            grid: Grid::new(n, params.query_radius()),
            learned: 0,
            resolution: 1.0,
            scratch: LlmScratch::default(),
            lineage: cache::Lineage::default(),
        };
        llm.push(x_home, q_home, &vec![0.0; m * n]);
        Ok(llm)
    }

    /// Task dimensions `n` (the input size).
    pub fn n(&self) -> usize {
        self.n
    }

    /// Joints `m` (the output size).
    pub fn m(&self) -> usize {
        self.m
    }

    /// The hyperparameters.
    pub fn params(&self) -> &LlmParams {
        &self.params
    }

    /// Samples learned with growth so far (`t` of [`LlmParams::refine_after`]).
    pub fn learned(&self) -> u64 {
        self.learned
    }

    /// The insertion radius now: `r`, times the resolution's factor ([`LlmParams::refine_after`]).
    pub fn radius(&self) -> f64 {
        self.params.radius * self.resolution
    }

    /// The kernel width now: `s`, times the resolution's factor ([`LlmParams::refine_after`]).
    pub fn width(&self) -> f64 {
        self.params.width * self.resolution
    }

    /// The neighbourhood radius of a query now: `max(cutoff · s, r)` at the current resolution.
    pub(super) fn query_radius(&self) -> f64 {
        self.params.query_radius() * self.resolution
    }

    /// Sets the samples learned to `learned` and `r`, `s` to their resolution there; the
    /// neighbour grid is rebuilt when its cells have grown twice the query radius.
    fn set_learned(&mut self, learned: u64) {
        self.learned = learned;
        let resolution = self.params.resolution(learned);
        if resolution == self.resolution {
            return;
        }
        self.resolution = resolution;
        if self.grid.cell() > 2.0 * self.query_radius() {
            self.grid = Grid::new(self.n, self.query_radius());
            for (id, c) in self.centers.chunks_exact(self.n).enumerate() {
                self.grid.insert(id as u32, c);
            }
        }
    }

    /// Changes the learning rate `η` (e.g. for replay); must be finite and > 0.
    pub fn set_eta(&mut self, eta: f64) -> Result<(), LlmError> {
        LlmParams { eta, ..self.params }.check()?;
        self.params.eta = eta;
        Ok(())
    }

    /// Number of prototypes.
    pub fn prototypes(&self) -> usize {
        self.centers.len() / self.n
    }

    /// The distance from `x` (of `n` values) to the nearest prototype centre.
    pub fn nearest_distance(&self, x: &[f64]) -> f64 {
        (0..self.prototypes())
            .map(|k| crate::distance(self.center(k), x))
            .fold(f64::INFINITY, f64::min)
    }

    /// Centre `c_k`.
    pub fn center(&self, k: usize) -> &[f64] {
        &self.centers[k * self.n..(k + 1) * self.n]
    }

    /// Offset `o_k`.
    pub fn offset(&self, k: usize) -> &[f64] {
        &self.offsets[k * self.m..(k + 1) * self.m]
    }

    /// Map `W_k`, column-major `m × n`.
    pub fn map(&self, k: usize) -> &[f64] {
        let mn = self.m * self.n;
        &self.maps[k * mn..(k + 1) * mn]
    }

    /// Adds a prototype `c_k = c`, `o_k = o`, `W_k = w` (column-major `m × n`), checked: a start
    /// from a model ([`super::prior::llm_from_model`]).
    pub fn add_prototype(&mut self, c: &[f64], o: &[f64], w: &[f64]) -> Result<(), LlmError> {
        check_vec("a prototype's centre", c, self.n)?;
        check_vec("a prototype's offset", o, self.m)?;
        check_vec("a prototype's map", w, self.m * self.n)?;
        self.push(c, o, w);
        Ok(())
    }

    /// Replaces prototype `k`'s map `W_k` (column-major `m × n`), checked.
    pub fn set_map(&mut self, k: usize, w: &[f64]) -> Result<(), LlmError> {
        let mn = self.m * self.n;
        check_vec("a prototype's map", w, mn)?;
        if k >= self.prototypes() {
            return Err(LlmError::Dimension {
                what: "the prototype index",
                expected: self.prototypes(),
                got: k,
            });
        }
        self.maps[k * mn..(k + 1) * mn].copy_from_slice(w);
        Ok(())
    }

    fn push(&mut self, c: &[f64], o: &[f64], w: &[f64]) {
        let id = self.prototypes() as u32;
        self.centers.extend_from_slice(c);
        self.offsets.extend_from_slice(o);
        self.maps.extend_from_slice(w);
        if self.params.fit == LlmFit::Rls {
            let n1 = self.n + 1;
            let r2 = self.radius() * self.radius();
            let start = self.covs.len();
            self.covs.resize(start + n1 * n1, 0.0);
            prior_covariance(&mut self.covs[start..], n1, r2);
            self.seen.push(0.0);
        } else if self.params.fit == LlmFit::Annealed {
            self.seen.push(0.0);
        }
        self.grid.insert(id, c);
    }

    /// With [`LlmFit::Rls`]: prototype `k`'s covariance `P_k` (row-major `(n+1)²`) and seen
    /// weight `A_k`; `None` with the gradient step.
    pub fn fit_state(&self, k: usize) -> Option<(&[f64], f64)> {
        let n1 = (self.n + 1) * (self.n + 1);
        (self.params.fit == LlmFit::Rls).then(|| (&self.covs[k * n1..(k + 1) * n1], self.seen[k]))
    }

    /// Finds the prototypes that take part at `x` and their normalised weights `ψ_k`.
    fn gather(&self, x: &[f64], s: &mut LlmScratch) {
        let n = self.n;
        let r = self.query_radius();
        let r2 = r * r;
        s.ids.clear();
        s.d2.clear();
        let centers = &self.centers;
        let (ids, d2s) = (&mut s.ids, &mut s.d2);
        self.grid.for_each_candidate(x, |id| {
            let c = &centers[id as usize * n..(id as usize + 1) * n];
            let d2: f64 = c.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 <= r2 {
                ids.push(id);
                d2s.push(d2);
            }
        });
        if s.ids.is_empty() {
            // Far from every prototype: the nearest one alone (its weight would dominate anyway).
            let (mut best, mut best_d2) = (0u32, f64::INFINITY);
            for (k, c) in self.centers.chunks_exact(n).enumerate() {
                let d2: f64 = c.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum();
                if d2 < best_d2 {
                    best = k as u32;
                    best_d2 = d2;
                }
            }
            s.ids.push(best);
            s.d2.push(best_d2);
        }
        let d2min = s.d2.iter().copied().fold(f64::INFINITY, f64::min);
        s.nearest_d2 = d2min;
        let inv = 1.0 / (2.0 * self.width() * self.width());
        s.psi.clear();
        if d2min.is_finite() {
            s.psi.extend(s.d2.iter().map(|d2| (-(d2 - d2min) * inv).exp()));
        } else {
            // So far from every prototype that the distances overflow: the first one answers.
            s.psi.extend((0..s.d2.len()).map(|j| if j == 0 { 1.0 } else { 0.0 }));
        }
        let total: f64 = s.psi.iter().sum();
        s.psi.iter_mut().for_each(|p| *p /= total);
        s.diff.clear();
        for &id in &s.ids {
            let c = &self.centers[id as usize * n..(id as usize + 1) * n];
            s.diff.extend(x.iter().zip(c).map(|(a, b)| a - b));
        }
    }

    /// `out = Σ ψ_k (o_k + W_k d_k)` over the gathered prototypes.
    fn predict_gathered(&self, s: &LlmScratch, out: &mut [f64]) {
        let (m, n) = (self.m, self.n);
        let mn = m * n;
        let out = &mut out[..m];
        out.iter_mut().for_each(|v| *v = 0.0);
        // Plain loops in the order of nalgebra's axpy and column-wise gemv (same results), without
        // the views' overhead on these small sizes.
        for ((&id, &psi), d) in s.ids.iter().zip(&s.psi).zip(s.diff.chunks_exact(n)) {
            let k = id as usize;
            for (v, o) in out.iter_mut().zip(&self.offsets[k * m..(k + 1) * m]) {
                *v += psi * o;
            }
            for (col, &dc) in self.maps[k * mn..(k + 1) * mn].chunks_exact(m).zip(d) {
                for (v, w) in out.iter_mut().zip(col) {
                    *v += psi * w * dc;
                }
            }
        }
    }

    /// `J_g = Σ ψ_k W_k + Σ_k ĝ_k ∇ψ_kᵀ` with `∇ψ_k = ψ_k (d̄ − d_k) / s²`, `d_k = x − c_k`,
    /// `d̄ = Σ ψ_j d_j` (column-major `m × n` into `jac`).
    fn jacobian_gathered(&self, s: &mut LlmScratch, jac: &mut [f64]) {
        let (m, n) = (self.m, self.n);
        let mn = m * n;
        let inv_s2 = 1.0 / (self.width() * self.width());
        s.dbar.clear();
        s.dbar.resize(n, 0.0);
        for (j, psi) in s.psi.iter().enumerate() {
            for i in 0..n {
                s.dbar[i] += psi * s.diff[j * n + i];
            }
        }
        s.gk.resize(m, 0.0);
        jac.iter_mut().for_each(|v| *v = 0.0);
        let mut jv = DMatrixViewMut::from_slice(jac, m, n);
        for (j, &id) in s.ids.iter().enumerate() {
            let k = id as usize;
            let psi = s.psi[j];
            let w = DMatrixView::from_slice(&self.maps[k * mn..(k + 1) * mn], m, n);
            let d = DVectorView::from_slice(&s.diff[j * n..(j + 1) * n], n);
            // ĝ_k = o_k + W_k d_k
            s.gk.copy_from_slice(&self.offsets[k * m..(k + 1) * m]);
            let mut gk = DVectorViewMut::from_slice(&mut s.gk, m);
            gk.gemv(1.0, &w, &d, 1.0);
            jv += w * psi;
            for c in 0..n {
                let g = psi * (s.dbar[c] - s.diff[j * n + c]) * inv_s2;
                for r in 0..m {
                    jv[(r, c)] += gk[r] * g;
                }
            }
        }
    }

    /// `g(x)` into `out`, without checks (`x.len() == n`, `out.len() == m`). Allocation-free once
    /// the scratch has grown.
    pub fn predict_unchecked(&self, x: &[f64], out: &mut [f64], s: &mut LlmScratch) {
        self.gather(x, s);
        self.predict_gathered(s, out);
    }

    /// `g(x)` into `out`, checking the sizes and that `x` is finite.
    pub fn predict(&self, x: &[f64], out: &mut [f64], s: &mut LlmScratch) -> Result<(), LlmError> {
        check_vec("x", x, self.n)?;
        if out.len() != self.m {
            return Err(LlmError::Dimension {
                what: "output",
                expected: self.m,
                got: out.len(),
            });
        }
        self.predict_unchecked(x, out, s);
        Ok(())
    }

    /// `g(x)` as a new vector (convenience; allocates).
    pub fn query(&self, x: &[f64]) -> Result<Vec<f64>, LlmError> {
        let mut out = vec![0.0; self.m];
        self.predict(x, &mut out, &mut LlmScratch::default())?;
        Ok(out)
    }

    /// The Jacobian `J_g(x)` (column-major `m × n`) as a new vector.
    pub fn jacobian(&self, x: &[f64]) -> Result<Vec<f64>, LlmError> {
        check_vec("x", x, self.n)?;
        let mut s = LlmScratch::default();
        let mut jac = vec![0.0; self.m * self.n];
        self.gather(x, &mut s);
        self.jacobian_gathered(&mut s, &mut jac);
        Ok(jac)
    }

    /// One learning step on sample `(x, q, w)` (docs/design.md §3): first growth — if `x` is farther than
    /// `r` from every centre and `grow` is set, a prototype `c = x`, `o = g(x)`, `W = J_g(x)` is
    /// added — then the weighted gradient step `e = q − g(x)`, `o_k += η w ψ_k e`,
    /// `W_k += η w ψ_k e (x − c_k)ᵀ`. Returns whether a prototype was added.
    pub fn learn(&mut self, x: &[f64], q: &[f64], w: f64, grow: bool) -> Result<bool, LlmError> {
        check_vec("x", x, self.n)?;
        check_vec("q", q, self.m)?;
        if !(w.is_finite() && w >= 0.0) {
            return Err(LlmError::NonFinite {
                what: "sample weight",
                value: w,
            });
        }
        self.learn_unchecked(x, q, w, grow)
    }

    /// [`Llm::learn`] without the checks of its inputs. An estimate that has diverged — a joint
    /// error at the sample of more than [`DIVERGED`] or not finite — learns nothing and gives
    /// [`LlmError::Diverged`], so that the model stays finite.
    pub fn learn_unchecked(&mut self, x: &[f64], q: &[f64], w: f64, grow: bool) -> Result<bool, LlmError> {
        let (m, n) = (self.m, self.n);
        let mut s = std::mem::take(&mut self.scratch);
        s.out.resize(m, 0.0);
        s.err.resize(m, 0.0);
        self.gather(x, &mut s);
        let mut out = std::mem::take(&mut s.out);
        self.predict_gathered(&s, &mut out);
        let mut worst: f64 = 0.0;
        for (qi, gi) in q.iter().zip(&out) {
            let d = (qi - gi).abs();
            if d.is_nan() || d > DIVERGED {
                worst = d;
                break;
            }
            worst = worst.max(d);
        }
        if worst.is_nan() || worst > DIVERGED {
            s.out = out;
            self.scratch = s;
            return Err(LlmError::Diverged { error: worst });
        }
        if grow {
            let before = self.resolution;
            self.set_learned(self.learned + 1);
            if self.resolution != before {
                self.gather(x, &mut s);
                self.predict_gathered(&s, &mut out);
            }
        }
        let r = self.radius();
        let grew = grow && s.nearest_d2 > r * r;
        if grew {
            let mut jac = vec![0.0; m * n];
            self.jacobian_gathered(&mut s, &mut jac);
            self.push(x, &out, &jac);
            self.gather(x, &mut s);
        }
        if w > 0.0 {
            if grew {
                self.predict_gathered(&s, &mut out);
            }
            for ((e, qi), gi) in s.err.iter_mut().zip(q).zip(&out) {
                *e = qi - gi;
            }
            if self.params.fit == LlmFit::Rls {
                self.rls_step(&mut s, w);
                s.out = out;
                self.scratch = s;
                return Ok(grew);
            }
            let mn = m * n;
            let rate = self.params.eta * w;
            let e = DVectorView::from_slice(&s.err, m);
            let annealed = self.params.fit == LlmFit::Annealed;
            for (j, &id) in s.ids.iter().enumerate() {
                let k = id as usize;
                let mut a = rate * s.psi[j];
                if annealed {
                    self.seen[k] += w * s.psi[j];
                    a *= anneal(self.seen[k]);
                }
                DVectorViewMut::from_slice(&mut self.offsets[k * m..(k + 1) * m], m).axpy(a, &e, 1.0);
                let mut wk = DMatrixViewMut::from_slice(&mut self.maps[k * mn..(k + 1) * mn], m, n);
                wk.ger(
                    a * self.params.map_rate,
                    &e,
                    &DVectorView::from_slice(&s.diff[j * n..(j + 1) * n], n),
                    1.0,
                );
            }
        }
        s.out = out;
        self.scratch = s;
        Ok(grew)
    }

    /// The RLS step of every gathered prototype on the error `e = q − g(x)` in `s.err`
    /// (docs/design.md §3): with `a = w ψ_k`, `u = [1; x − c_k]`, `γ = a / (1 + a uᵀP_k u)`:
    /// `[o_k, W_k] += γ e (P_k u)ᵀ`, `P_k −= γ (P_k u)(P_k u)ᵀ`, `A_k += a`, then the forgetting
    /// `P_k /= λ_k` with `λ_k = 1 − (1 − RLS_FORGET) · RLS_FADE / (RLS_FADE + A_k) · min(a, 1)`,
    /// and `P_k` scaled down where it would exceed its prior (so a quiet prototype does not blow up).
    fn rls_step(&mut self, s: &mut LlmScratch, w: f64) {
        let (m, n) = (self.m, self.n);
        let (mn, n1) = (m * n, n + 1);
        let r2 = self.radius() * self.radius();
        s.pu.resize(2 * n1, 0.0);
        let (pu, u) = s.pu.split_at_mut(n1);
        u[0] = 1.0;
        let u = &mut u[..n1];
        let err = &s.err[..m];
        for ((&id, &psi), d) in s.ids.iter().zip(&s.psi).zip(s.diff.chunks_exact(n)) {
            let k = id as usize;
            let a = w * psi;
            if a <= 0.0 {
                continue;
            }
            u[1..].copy_from_slice(d);
            let p = &mut self.covs[k * n1 * n1..(k + 1) * n1 * n1];
            // Pu and uᵀPu, with u = [1; d].
            let mut upu = covariance_times(p, d, pu);
            if upu <= 0.0 || upu.is_nan() {
                // `P_k` is no longer positive definite: many samples in one direction (a home
                // posture's, replayed) shrink its variance there while the cap below holds the
                // forgetting off, until rounding leaves it negative. It restarts from its prior.
                prior_covariance(p, n1, r2);
                upu = covariance_times(p, d, pu);
            }
            let gamma = a / (1.0 + a * upu);
            for (o, e) in self.offsets[k * m..(k + 1) * m].iter_mut().zip(err) {
                *o += gamma * e * pu[0];
            }
            let map = &mut self.maps[k * mn..(k + 1) * mn];
            for (col, pc) in map.chunks_exact_mut(m).zip(&pu[1..]) {
                let g = gamma * pc;
                for (wv, e) in col.iter_mut().zip(err) {
                    *wv += g * e;
                }
            }
            for (row, pr) in p.chunks_exact_mut(n1).zip(pu.iter()) {
                let g = gamma * pr;
                for (v, pc) in row.iter_mut().zip(pu.iter()) {
                    *v -= g * pc;
                }
            }
            self.seen[k] += a;
            let lambda = 1.0 - (1.0 - RLS_FORGET) * RLS_FADE / (RLS_FADE + self.seen[k]) * a.min(1.0);
            // The largest variance relative to its prior caps the forgetting.
            let worst = p
                .iter()
                .step_by(n1 + 1)
                .enumerate()
                .map(|(i, v)| if i == 0 { v / RLS_PRIOR } else { v * r2 / RLS_PRIOR })
                .fold(0.0, f64::max);
            let scale = (1.0 / lambda).min(1.0 / worst.max(f64::MIN_POSITIVE));
            if scale != 1.0 {
                p.iter_mut().for_each(|v| *v *= scale);
            }
        }
    }
}
