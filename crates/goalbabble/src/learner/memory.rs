//! The sample memory: every executed `(x, q)` kept, and the inverse estimate read from the stored
//! samples around a target by a locally weighted linear fit (docs/design.md §15). A learner for
//! arms where one continuous inverse from a home posture cannot cover the workspace (explauto's
//! 50-joint arm, which must fold behind its base): the memory holds as many solution branches as
//! exploration found, and each query answers from the branch of its nearest sample.
//!
//! A query `x*` (eqs. M1–M4 of docs/equations.md): the `k` stored samples nearest to `x*` in task
//! space; weights `w_j = exp(−‖q_j − q_1‖² / 2ρ²)` around the nearest one's posture `q_1` (its
//! branch), then once more around their weighted mean posture; the weighted means `x̄, q̄`; the
//! ridge fit `q ≈ q̄ + B (x − x̄)` with
//! `B = Σ ŵ_j (q_j − q̄)(x_j − x̄)ᵀ (Σ ŵ_j (x_j − x̄)(x_j − x̄)ᵀ + λ² I)⁻¹` evaluated at `x*`. With
//! `k = 1` it is explauto's nearest neighbour.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::params::ParamError;

use super::grid::Grid;
use crate::linalg::cholesky_solve;

/// Errors of the memory: bad parameters, inputs of the wrong size, bad model files.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MemoryError {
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
    /// A model file is not a memory model of a version this build reads.
    #[error("not a goalbabble memory model: {0}")]
    Format(String),
}

/// The memory's hyperparameters (plain data; [`MemoryParams::check`] validates them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MemoryFile")]
pub struct MemoryParams {
    /// Neighbours `k` of a query (1: the nearest sample's posture, explauto's nearest neighbour).
    pub neighbours: usize,
    /// Width `ρ` (rad) of the joint-space weights around the nearest sample's posture, then around
    /// their weighted mean posture: samples of other solution branches, farther than a few `ρ` in
    /// joint space, do not count.
    pub joint_width: f64,
    /// Ridge `λ` (m; of the order of the observation noise): task offsets smaller than this are
    /// not trusted to carry a direction, so the fit falls back to the weighted mean posture.
    pub ridge: f64,
    /// Standard deviation (rad) of the Gaussian exploration noise added to every joint of a goal
    /// command (explauto's motor noise; 0: none).
    pub sigma: f64,
}

/// [`MemoryParams`] as files may hold it: `cell`, the grid's edge, was a setting. It changes the
/// speed, never an answer, so any value a file holds is read and left unused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MemoryFile {
    neighbours: usize,
    joint_width: f64,
    ridge: f64,
    sigma: f64,
    #[serde(default, rename = "cell")]
    _cell: Option<f64>,
}

impl TryFrom<MemoryFile> for MemoryParams {
    type Error = String;

    fn try_from(f: MemoryFile) -> Result<Self, String> {
        Ok(Self {
            neighbours: f.neighbours,
            joint_width: f.joint_width,
            ridge: f.ridge,
            sigma: f.sigma,
        })
    }
}

impl Default for MemoryParams {
    /// docs/design.md §15's choice (tuned on explauto's arm, seeds 2–5): `k = 30`, `ρ = 0.4` rad,
    /// `λ = 0.02` m, `σ = 0.05` rad (explauto's 10 % of a ±π/12 range).
    fn default() -> Self {
        Self {
            neighbours: 30,
            joint_width: 0.4,
            ridge: 0.02,
            sigma: 0.05,
        }
    }
}

impl MemoryParams {
    /// Checks every parameter: `k ≥ 1`, `ρ`, `λ` finite and > 0, `σ` finite and ≥ 0.
    pub fn check(&self) -> Result<(), MemoryError> {
        let k = self.neighbours;
        crate::params::require("memory.neighbours", k as f64, k >= 1, "at least 1")?;
        crate::params::positive("memory.joint_width", self.joint_width)?;
        crate::params::positive("memory.ridge", self.ridge)?;
        crate::params::non_negative("memory.sigma", self.sigma)?;
        Ok(())
    }
}

/// Reusable buffers for queries of a [`Memory`]; one per thread that queries it.
#[derive(Debug, Clone, Default)]
pub struct MemoryScratch {
    /// The neighbours so far as [`Memory::key`]s: `(d²` bits`, id)`, ascending once found.
    best: Vec<(u64, u32)>,
    w: Vec<f64>,
    /// The first weights' mean posture, the second weights' centre.
    centre: Vec<f64>,
    xbar: Vec<f64>,
    a: Vec<f64>,
    y: Vec<f64>,
    c: Vec<f64>,
}

/// Every sample `(x_j, q_j)` learned, with a grid over the `x_j` for the neighbour search.
#[derive(Debug, Clone)]
pub struct Memory {
    n: usize,
    m: usize,
    params: MemoryParams,
    xs: Vec<f64>,
    qs: Vec<f64>,
    grid: Grid,
}

fn check_vec(what: &'static str, v: &[f64], len: usize) -> Result<(), MemoryError> {
    if v.len() != len {
        return Err(MemoryError::Dimension {
            what,
            expected: len,
            got: v.len(),
        });
    }
    if let Some(&value) = v.iter().find(|v| !v.is_finite()) {
        return Err(MemoryError::NonFinite { what, value });
    }
    Ok(())
}

impl Memory {
    /// Edge (m) of the neighbour search's grid cells. It changes the speed of a query, never its
    /// answer (a query visits rings of cells until the `k` nearest are certain).
    pub const CELL: f64 = 0.05;

    /// The start: one sample, the home `(x_home, q_home)`, so that `g ≡ q_home`.
    pub fn new(params: MemoryParams, x_home: &[f64], q_home: &[f64]) -> Result<Self, MemoryError> {
        Self::with_cell(params, Self::CELL, x_home, q_home)
    }

    /// [`Memory::new`] with grid cells of edge `cell` (finite and > 0).
    fn with_cell(params: MemoryParams, cell: f64, x_home: &[f64], q_home: &[f64]) -> Result<Self, MemoryError> {
        params.check()?;
        crate::params::positive("memory.cell", cell)?;
        let (n, m) = (x_home.len(), q_home.len());
        if n == 0 || m == 0 {
            return Err(MemoryError::Dimension {
                what: "x_home and q_home",
                expected: 1,
                got: 0,
            });
        }
        let mut memory = Self {
            n,
            m,
            params,
            xs: Vec::new(),
            qs: Vec::new(),
            grid: Grid::new(n, cell),
        };
        memory.learn(x_home, q_home)?;
        Ok(memory)
    }

    /// Task dimensions `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Joints `m`.
    pub fn m(&self) -> usize {
        self.m
    }

    /// The hyperparameters.
    pub fn params(&self) -> &MemoryParams {
        &self.params
    }

    /// The distance from `x` (of `n` values) to the nearest stored sample's position.
    pub fn nearest_distance(&self, x: &[f64]) -> f64 {
        (0..self.len())
            .map(|j| crate::distance(self.x(j), x))
            .fold(f64::INFINITY, f64::min)
    }

    /// Number of stored samples.
    pub fn len(&self) -> usize {
        self.xs.len() / self.n
    }

    /// Always false: a memory starts with its home sample.
    pub fn is_empty(&self) -> bool {
        self.xs.is_empty()
    }

    fn x(&self, j: usize) -> &[f64] {
        &self.xs[j * self.n..(j + 1) * self.n]
    }

    fn q(&self, j: usize) -> &[f64] {
        &self.qs[j * self.m..(j + 1) * self.m]
    }

    /// Stores the sample `(x, q)`: `x` of `n`, `q` of `m` finite values.
    pub fn learn(&mut self, x: &[f64], q: &[f64]) -> Result<(), MemoryError> {
        check_vec("the sample's position", x, self.n)?;
        check_vec("the sample's posture", q, self.m)?;
        self.learn_unchecked(x, q);
        Ok(())
    }

    /// [`Memory::learn`] without the checks: `x`, `q` finite of lengths `n`, `m`.
    pub fn learn_unchecked(&mut self, x: &[f64], q: &[f64]) {
        let id = self.len() as u32;
        self.grid.insert(id, x);
        self.xs.extend_from_slice(x);
        self.qs.extend_from_slice(q);
    }

    /// A candidate's sort key: `d²`'s bits, which order like `d²` itself for the non-negative
    /// finite values a squared distance takes, then the id, so that ties go by storage order.
    fn key(d2: f64, id: u32) -> (u64, u32) {
        (d2.to_bits(), id)
    }

    /// The `k` stored samples nearest to `x` (ties by storage order) into `s.best` as
    /// [`Memory::key`]s, ascending, exactly: the grid's rings until no farther ring can hold a
    /// nearer one, or every sample when the rings would visit more cells than are occupied.
    fn nearest(&self, x: &[f64], s: &mut MemoryScratch) {
        let k = self.params.neighbours.min(self.len());
        let n = self.n;
        // The task space has few coordinates: a plain sum, inlined, beats the 4-way one.
        let d2 = |j: usize| -> f64 {
            x.iter()
                .zip(&self.xs[j * n..(j + 1) * n])
                .map(|(a, b)| (a - b) * (a - b))
                .sum()
        };
        s.best.clear();
        // The k-th smallest key so far: a candidate above it cannot be among the k nearest.
        let mut worst = (u64::MAX, u32::MAX);
        for r in 0i64.. {
            let cells = (2 * r + 1).checked_pow(self.grid.key_dims() as u32).unwrap_or(i64::MAX);
            if k == self.len() || cells as u128 > 2 * self.grid.occupied() as u128 {
                s.best.clear();
                s.best.extend((0..self.len()).map(|j| Self::key(d2(j), j as u32)));
                s.best.select_nth_unstable(k - 1);
                s.best.truncate(k);
                break;
            }
            let best = &mut s.best;
            self.grid.for_each_in_ring(x, r, |id| {
                let key = Self::key(d2(id as usize), id);
                if key < worst {
                    best.push(key);
                }
            });
            if s.best.len() >= k {
                // The k smallest first, the k-th of them at k − 1.
                s.best.select_nth_unstable(k - 1);
                s.best.truncate(k);
                worst = s.best[k - 1];
                let clear = self.grid.ring_clearance(x, r);
                if f64::from_bits(worst.0) < clear * clear {
                    break;
                }
            }
        }
        s.best.sort_unstable();
    }

    /// M1's normalised weights `ŵ_j ∝ exp(−‖q_j − c‖² / 2ρ²)` of the neighbours `best` around the
    /// posture `c` into `w`.
    fn joint_weights(&self, best: &[(u64, u32)], c: &[f64], w: &mut Vec<f64>) {
        let two_rho2 = 2.0 * self.params.joint_width * self.params.joint_width;
        w.clear();
        w.extend(
            best.iter()
                .map(|&(_, id)| (-crate::distance_squared(self.q(id as usize), c) / two_rho2).exp()),
        );
        let total: f64 = w.iter().sum();
        w.iter_mut().for_each(|w| *w /= total);
    }

    /// `g(x)` into `q` (eqs. M1–M4; unclipped): `x` of `n` finite values, `q` of `m`.
    /// Allocation-free once `s` has served a query.
    pub fn predict_unchecked(&self, x: &[f64], q: &mut [f64], s: &mut MemoryScratch) {
        let n = self.n;
        self.nearest(x, s);
        let first = self.q(s.best[0].1 as usize);
        // M1: weights around the nearest sample's posture, then once more around their weighted
        // mean posture: the nearest sample is chosen by a noisy position and lies at the
        // neighbourhood's edge as often as at its centre; the mean lies on the same branch, nearer
        // the middle, so that more neighbours count.
        self.joint_weights(&s.best, first, &mut s.w);
        s.centre.clear();
        s.centre.resize(self.m, 0.0);
        for (&(_, id), &w) in s.best.iter().zip(&s.w) {
            s.centre
                .iter_mut()
                .zip(self.q(id as usize))
                .for_each(|(a, b)| *a += w * b);
        }
        self.joint_weights(&s.best, &s.centre, &mut s.w);
        // M2: the weighted mean position (the mean posture q̄ enters through M4's coefficients).
        s.xbar.clear();
        s.xbar.resize(n, 0.0);
        for (&(_, id), &w) in s.best.iter().zip(&s.w) {
            s.xbar
                .iter_mut()
                .zip(self.x(id as usize))
                .for_each(|(a, b)| *a += w * b);
        }
        s.c.clear();
        if s.best.len() < 2 {
            s.c.push(1.0);
        } else {
            // M3: the task covariance plus λ² I (lower triangle), and y = (·)⁻¹ (x* − x̄).
            s.a.clear();
            s.a.resize(n * n, 0.0);
            for (&(_, id), &w) in s.best.iter().zip(&s.w) {
                let xj = self.x(id as usize);
                for r in 0..n {
                    let dr = w * (xj[r] - s.xbar[r]);
                    let row = &mut s.a[r * n..r * n + r + 1];
                    for ((a, xc), mc) in row.iter_mut().zip(xj).zip(&s.xbar) {
                        *a += dr * (xc - mc);
                    }
                }
            }
            let lambda2 = self.params.ridge * self.params.ridge;
            for r in 0..n {
                s.a[r * n + r] += lambda2;
            }
            s.y.clear();
            s.y.extend(x.iter().zip(&s.xbar).map(|(a, b)| a - b));
            cholesky_solve(&mut s.a, &mut s.y, n);
            // M4: q = q̄ + Σ ŵ_j ((x_j − x̄)·y) (q_j − q̄) = Σ_j (ŵ_j (1 − Σ_i c_i) + c_j) q_j with
            // c_j = ŵ_j (x_j − x̄)·y.
            for (&(_, id), &w) in s.best.iter().zip(&s.w) {
                let xj = self.x(id as usize);
                s.c.push(
                    w * xj
                        .iter()
                        .zip(&s.xbar)
                        .zip(&s.y)
                        .map(|((a, b), y)| (a - b) * y)
                        .sum::<f64>(),
                );
            }
            let keep = 1.0 - s.c.iter().sum::<f64>();
            s.c.iter_mut().zip(&s.w).for_each(|(c, w)| *c += w * keep);
        }
        q.iter_mut().for_each(|v| *v = 0.0);
        for (&(_, id), &c) in s.best.iter().zip(&s.c) {
            q.iter_mut().zip(self.q(id as usize)).for_each(|(a, b)| *a += c * b);
        }
        if q.iter().any(|v| !v.is_finite()) {
            // Cannot happen with λ > 0 and finite samples; the nearest posture is the safe answer.
            q.copy_from_slice(first);
        }
    }

    /// `g(x)` (eqs. M1–M4; unclipped), checked: `x` of `n` finite values.
    pub fn query(&self, x: &[f64]) -> Result<Vec<f64>, MemoryError> {
        check_vec("the target", x, self.n)?;
        let mut q = vec![0.0; self.m];
        self.predict_unchecked(x, &mut q, &mut MemoryScratch::default());
        Ok(q)
    }

    /// The memory as plain data, for saving.
    pub fn to_model(&self) -> MemoryModel {
        MemoryModel {
            format: MemoryModel::FORMAT.into(),
            version: MemoryModel::VERSION,
            n: self.n,
            m: self.m,
            params: self.params,
            positions: (0..self.len()).map(|j| self.x(j).to_vec()).collect(),
            postures: (0..self.len()).map(|j| self.q(j).to_vec()).collect(),
        }
    }

    /// Rebuilds a memory from its data, checking every value.
    pub fn from_model(model: &MemoryModel) -> Result<Self, MemoryError> {
        if model.format != MemoryModel::FORMAT {
            return Err(MemoryError::Format(format!(
                "format is {:?}, expected {:?}",
                model.format,
                MemoryModel::FORMAT
            )));
        }
        if model.version != MemoryModel::VERSION {
            return Err(MemoryError::Format(format!(
                "version {} is not supported (this build reads version {})",
                model.version,
                MemoryModel::VERSION
            )));
        }
        if model.positions.is_empty() || model.positions.len() != model.postures.len() {
            return Err(MemoryError::Format(format!(
                "{} positions and {} postures: expected the same number, at least one",
                model.positions.len(),
                model.postures.len()
            )));
        }
        let mut memory = Self::new(model.params, &model.positions[0], &model.postures[0])?;
        if memory.n != model.n || memory.m != model.m {
            return Err(MemoryError::Format(format!(
                "declared n = {}, m = {}, but the first sample has n = {}, m = {}",
                model.n, model.m, memory.n, memory.m
            )));
        }
        for (x, q) in model.positions.iter().zip(&model.postures).skip(1) {
            memory.learn(x, q)?;
        }
        Ok(memory)
    }
}

/// A [`Memory`] as data: its parameters and every stored sample (`model.json`'s `memory`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MemoryModel {
    /// Always [`MemoryModel::FORMAT`].
    pub format: String,
    /// [`MemoryModel::VERSION`].
    pub version: u32,
    /// Task dimensions.
    pub n: usize,
    /// Joints.
    pub m: usize,
    /// The hyperparameters.
    pub params: MemoryParams,
    /// The observed positions `x_j`, in learning order (the first is the home's).
    pub positions: Vec<Vec<f64>>,
    /// The executed postures `q_j`.
    pub postures: Vec<Vec<f64>>,
}

impl MemoryModel {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-memory";
    /// The version this build writes and reads.
    pub const VERSION: u32 = 1;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A planar 3R arm of 0.3 m links: the hand's position.
    fn fk(q: &[f64]) -> [f64; 2] {
        let (mut a, mut x, mut y) = (0.0, 0.0, 0.0);
        for v in q {
            a += v;
            x += 0.3 * f64::cos(a);
            y += 0.3 * f64::sin(a);
        }
        [x, y]
    }

    fn lattice(step: f64, lo: f64, hi: f64) -> Vec<[f64; 3]> {
        let k = ((hi - lo) / step).round() as i64;
        let v: Vec<f64> = (0..=k).map(|i| lo + i as f64 * step).collect();
        let mut out = vec![];
        for &a in &v {
            for &b in &v {
                for &c in &v {
                    out.push([a, b, c]);
                }
            }
        }
        out
    }

    fn filled(params: MemoryParams, postures: &[[f64; 3]]) -> Memory {
        let mut mem = Memory::new(params, &fk(&postures[0]), &postures[0]).unwrap();
        for q in &postures[1..] {
            mem.learn(&fk(q), q).unwrap();
        }
        mem
    }

    #[test]
    fn the_grid_search_finds_the_exact_nearest_samples() {
        let params = MemoryParams {
            neighbours: 7,
            ..MemoryParams::default()
        };
        let points = lattice(0.25, -1.0, 1.0);
        let mut mem = Memory::with_cell(params, 0.03, &fk(&points[0]), &points[0]).unwrap();
        for q in &points[1..] {
            mem.learn(&fk(q), q).unwrap();
        }
        let mut s = MemoryScratch::default();
        for x in [[0.5, 0.2], [-0.3, 0.6], [0.0, 0.0], [0.89, 0.0], [3.0, -2.0]] {
            mem.nearest(&x, &mut s);
            let mut all: Vec<(f64, u32)> = (0..mem.len() as u32)
                .map(|j| (crate::distance_squared(&x, mem.x(j as usize)), j))
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let found: Vec<(f64, u32)> = s.best.iter().map(|&(b, id)| (f64::from_bits(b), id)).collect();
            assert_eq!(found, all[..7].to_vec(), "at {x:?}");
        }
    }

    proptest::proptest! {
        // A fixed seed: every run checks the same clouds.
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 300,
            rng_seed: proptest::test_runner::RngSeed::Fixed(7),
            ..Default::default()
        })]

        /// Any cloud (duplicates and ties included, 1–5 task coordinates, so the grid's projection
        /// onto its first four is exercised too), any `k`, any cell: the brute-force k nearest.
        #[test]
        fn the_grid_search_matches_brute_force(
            n in 1usize..=5,
            k in 1usize..=25,
            cell in 0.01f64..1.0,
            raw in proptest::collection::vec(-20i32..=20, 5..400),
            at in proptest::collection::vec(-1.5f64..1.5, 5),
        ) {
            // Coordinates on a 0.05 lattice: many exact ties between distances.
            let points: Vec<Vec<f64>> = raw.chunks_exact(n).map(|c| c.iter().map(|&v| v as f64 * 0.05).collect()).collect();
            proptest::prop_assume!(!points.is_empty());
            let params = MemoryParams { neighbours: k, ..MemoryParams::default() };
            let mut mem = Memory::with_cell(params, cell, &points[0], &[0.0]).unwrap();
            for p in &points[1..] {
                mem.learn(p, &[0.0]).unwrap();
            }
            let x = &at[..n];
            let mut s = MemoryScratch::default();
            mem.nearest(x, &mut s);
            let mut all: Vec<(u64, u32)> = (0..mem.len() as u32)
                .map(|j| (mem.x(j as usize).iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().to_bits(), j))
                .collect();
            all.sort();
            all.truncate(k);
            proptest::prop_assert_eq!(&s.best, &all);
        }
    }

    #[test]
    fn the_weights_are_recentred_on_the_mean_posture() {
        // One branch, positions observed with a deterministic ±1 cm jitter, so that the nearest
        // sample by position is often not the central one in joint space.
        let postures = lattice(0.1, 0.2, 1.0);
        let params = MemoryParams {
            joint_width: 0.15,
            ..MemoryParams::default()
        };
        let jitter = |i: usize| {
            [
                0.01 * ((i * 7919 % 13) as f64 / 6.0 - 1.0),
                0.01 * ((i * 104729 % 11) as f64 / 5.0 - 1.0),
            ]
        };
        let mut mem = Memory::new(params, &fk(&postures[0]), &postures[0]).unwrap();
        for (i, q) in postures.iter().enumerate().skip(1) {
            let [x, y] = fk(q);
            let [dx, dy] = jitter(i);
            mem.learn(&[x + dx, y + dy], q).unwrap();
        }
        let (mut recentred, mut at_nearest) = (0.0, 0.0);
        let mut s = MemoryScratch::default();
        let mut q = [0.0; 3];
        for x in [[0.35, 0.55], [0.2, 0.7], [0.5, 0.45], [0.1, 0.6], [0.3, 0.4]] {
            mem.predict_unchecked(&x, &mut q, &mut s);
            // Effective neighbour counts 1 / Σ ŵ² of the weights used and of those around q_1.
            recentred += 1.0 / s.w.iter().map(|w| w * w).sum::<f64>();
            let first = mem.q(s.best[0].1 as usize).to_vec();
            mem.joint_weights(&s.best, &first, &mut s.w);
            at_nearest += 1.0 / s.w.iter().map(|w| w * w).sum::<f64>();
        }
        assert!(
            recentred > 1.1 * at_nearest,
            "{recentred} effective neighbours with the weights re-centred, {at_nearest} around the nearest"
        );
    }

    #[test]
    fn one_neighbour_is_the_nearest_samples_posture() {
        let params = MemoryParams {
            neighbours: 1,
            ..MemoryParams::default()
        };
        let postures = lattice(0.25, -1.0, 1.0);
        let mem = filled(params, &postures);
        let x = [0.41, 0.37];
        let q = mem.query(&x).unwrap();
        let best = postures
            .iter()
            .min_by(|a, b| crate::distance(&fk(*a), &x).total_cmp(&crate::distance(&fk(*b), &x)))
            .unwrap();
        assert_eq!(q, best.to_vec());
    }

    #[test]
    fn the_local_fit_reaches_between_the_samples() {
        // Samples every 0.1 rad on one branch (elbow up); targets between them.
        let postures: Vec<[f64; 3]> = lattice(0.1, 0.2, 1.0);
        let params = MemoryParams {
            ridge: 1e-3,
            ..MemoryParams::default()
        };
        let fit = filled(params, &postures);
        let nearest = filled(
            MemoryParams {
                neighbours: 1,
                ..params
            },
            &postures,
        );
        let (mut e_fit, mut e_nn) = (0.0, 0.0);
        let targets = [[0.35, 0.55], [0.2, 0.7], [0.5, 0.45], [0.1, 0.6]];
        for x in targets {
            e_fit += crate::distance(&fk(&fit.query(&x).unwrap()), &x);
            e_nn += crate::distance(&fk(&nearest.query(&x).unwrap()), &x);
        }
        let (e_fit, e_nn) = (e_fit / 4.0, e_nn / 4.0);
        assert!(e_fit < 0.01, "local fit misses by {e_fit} m on average");
        assert!(e_fit < 0.3 * e_nn, "local fit {e_fit} m, nearest sample {e_nn} m");
    }

    #[test]
    fn the_joint_weights_keep_the_nearest_samples_branch() {
        // Two branches reach the same points: elbow up and elbow down (q2 → −q2 mirrored).
        let mut postures = vec![];
        for q in lattice(0.1, 0.3, 0.9) {
            postures.push(q);
            // The mirror posture about the line through base and hand reaches the same point.
            let [x, y] = fk(&q);
            let phi = y.atan2(x);
            postures.push([2.0 * phi - q[0], -q[1], -q[2]]);
        }
        let error = |joint_width: f64| {
            let params = MemoryParams {
                ridge: 1e-3,
                joint_width,
                ..MemoryParams::default()
            };
            let mem = filled(params, &postures);
            // Between the lattice's postures, inside it.
            let targets = [
                fk(&[0.55, 0.65, 0.45]),
                fk(&[0.75, 0.35, 0.55]),
                fk(&[0.45, 0.75, 0.65]),
            ];
            targets
                .iter()
                .map(|x| crate::distance(&fk(&mem.query(x).unwrap()), x))
                .sum::<f64>()
                / 3.0
        };
        let (kept, mixed) = (error(0.3), error(100.0));
        assert!(kept < 0.015, "one branch: {kept} m");
        assert!(mixed > 3.0 * kept, "both branches averaged: {mixed} m, one: {kept} m");
    }

    #[test]
    fn bad_input_is_refused_and_changes_nothing() {
        let mut mem = Memory::new(MemoryParams::default(), &[0.5, 0.0], &[0.0, 0.0]).unwrap();
        assert!(matches!(
            mem.learn(&[f64::NAN, 0.0], &[0.0, 0.0]),
            Err(MemoryError::NonFinite { .. })
        ));
        assert!(matches!(
            mem.learn(&[0.1, 0.0, 0.0], &[0.0, 0.0]),
            Err(MemoryError::Dimension { .. })
        ));
        assert_eq!(mem.len(), 1);
        assert!(mem.query(&[0.1]).is_err());
        for bad in [
            MemoryParams {
                neighbours: 0,
                ..MemoryParams::default()
            },
            MemoryParams {
                ridge: 0.0,
                ..MemoryParams::default()
            },
            MemoryParams {
                sigma: -1.0,
                ..MemoryParams::default()
            },
        ] {
            let e = Memory::new(bad, &[0.5, 0.0], &[0.0, 0.0]).unwrap_err();
            assert!(e.to_string().starts_with("memory."), "{e}");
        }
    }

    #[test]
    fn a_model_round_trips_and_answers_the_same() {
        let mem = filled(MemoryParams::default(), &lattice(0.3, -0.9, 0.9));
        let json = serde_json::to_string(&mem.to_model()).unwrap();
        let back = Memory::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(back.to_model(), mem.to_model());
        let x = [0.2, 0.3];
        assert_eq!(back.query(&x).unwrap(), mem.query(&x).unwrap());
        let mut broken = mem.to_model();
        broken.postures.pop();
        assert!(Memory::from_model(&broken).is_err());
        let mut broken = mem.to_model();
        broken.positions[3][1] = f64::INFINITY;
        assert!(Memory::from_model(&broken).is_err());
    }
}
