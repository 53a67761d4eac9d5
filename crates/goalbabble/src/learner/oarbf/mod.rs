//! The online associative RBF network (OARBF) of the paper (Sec. II-C, eqs. 8–10; docs/design.md §6):
//! inputs and outputs `z = [x; q]`, each coordinate normalised to [−1, 1] from the task bounds and
//! the joint limits;
//!
//! `f_i = exp(−β_x ‖x − c_x,i‖² − β_q ‖q − c_q,i‖²)`, `β_q = (n/m) β_x`, `h_i = f_i / Σ_j f_j`
//! (eq. 9), `ẑ = W_out h` (eq. 10), and the weighted gradient step on `E = w ‖z − ẑ‖²`:
//! `W_out += η w (z − ẑ) hᵀ` (eq. 8).
//!
//! It starts with one neuron at `(x_home, q_home)` whose output weights equal its centre, and grows
//! only when told to ([`Oarbf::add_neuron`]: the parameter sharing with the LLM's clustering).
//! Queries close the loop through the output (Fig. 2b): [`Oarbf::inverse`] clamps `x*` and iterates
//! `q ← [ẑ(x*, q)]_q` from a start posture, so the attractor reached — one of several redundant
//! solutions — depends on where it starts.
//!
//! goalbabble's network ([`OarbfParams::Goalbabble`], docs/design.md §14): local linear outputs
//! `b_i + A_i (z − c_i)` fitted by each neuron's own RLS (`local.rs`), growth of its own
//! ([`Oarbf::grow`]), centres that follow the samples and Gauss–Newton feedback queries
//! (`query.rs`): on the 10R arm about 11 mm with about 90 neurons, where the
//! paper's network reaches 18 mm with 500 (CHANGELOG.md, "Measurements up to 0.2.0").

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::params::ParamError;

mod local;
mod model;
mod normaliser;
mod query;
#[cfg(test)]
mod tests;

pub(crate) use model::params_or_rules;
pub use model::OarbfModel;
pub use normaliser::Normaliser;
pub use query::{Feedback, OarbfScratch};

/// Errors of the OARBF.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OarbfError {
    /// A parameter out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Bounds or vectors of inconsistent sizes, or bounds with `lo >= hi`.
    #[error("{0}")]
    Shape(String),
    /// The network's output has diverged: its error at a sample is this large (or not finite).
    #[error("the OARBF diverged (an output error of {error:.3e} at a sample, more than 1e6): lower the learning rate llm.eta")]
    Diverged {
        /// The largest error at the sample (normalised units).
        error: f64,
    },
}

/// How a new neuron's output weights start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum NeuronInit {
    /// Copied from the closest existing neuron (the paper's rule).
    CopyNearest,
    /// Equal to the (normalised) sample it is centred on.
    Sample,
}

/// Which OARBF learns alongside the LLM, and its few settings (docs/design.md §6, §14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum OarbfParams {
    /// The paper's network (Sec. II-C, eqs. 8–10): a neuron with every LLM prototype (parameter
    /// sharing), constant outputs learned by the weighted gradient step with rate `η`, and the
    /// fixed-point iteration `q ← [ẑ(x*, q)]_q` as its query.
    Paper {
        /// Learning rate `η` of eq. 8 (the LLM's in the paper's scheme).
        eta: f64,
        /// `β_x` of eq. 9 in normalised units (`β_q = (n/m) β_x`).
        beta_x: f64,
        /// How a new neuron's output weights start.
        init: NeuronInit,
    },
    /// goalbabble's network: its own growth, local linear outputs each fitted by its own RLS,
    /// centres that follow the samples, recycling at a full budget and damped Gauss–Newton
    /// queries. Its constants are [`GoalbabbleOarbf`]'s.
    Goalbabble {
        /// The size budget: no neuron is grown beyond this many (`None`: no limit); the neurons
        /// it has go on learning and moving, and at the budget a novel sample takes over the
        /// least used one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_neurons: Option<usize>,
    },
}

/// The constants of goalbabble's network ([`OarbfParams::Goalbabble`]), each chosen on the 10R
/// arm's AGB rows (20 repetitions of seeds 2001 and 3001; CHANGELOG.md, "Measurements up to 0.2.0: goalbabble's OARBF")
/// and kept on Baxter.
pub struct GoalbabbleOarbf;

impl GoalbabbleOarbf {
    /// `β_x` in normalised units: chosen with [`GoalbabbleOarbf::MIN_ACTIVATION`] among (32, 0.03),
    /// (40, 0.01), (48, 0.005), (48, 0.01), (56, 0.003).
    pub const BETA_X: f64 = 48.0;
    /// Own growth: a neuron where no neuron's activation reaches this (about 95 neurons on the
    /// 10R arm, where the paper's network grows 500).
    pub const MIN_ACTIVATION: f64 = 0.008;
    /// The prior variance of a new neuron's local RLS fit (normalised units).
    pub const PRIOR: f64 = 100.0;
    /// The rate at which active neurons' centres follow the samples: 9.9 ± 1.1 mm with 95
    /// neurons against 9.7 ± 1.4 mm with 107 with fixed centres (0.005 / 0.02: 9.5 / 10.0 mm).
    pub const CENTER_RATE: f64 = 0.01;
    /// At a full budget, a novel sample takes over the least used neuron if it has served less
    /// than this much sample weight since it was placed: 9.8 ± 1.7 / 10.5 ± 3.9 mm against
    /// 10.2 ± 1.8 / 11.3 ± 4.2 mm without.
    pub const RECYCLE: f64 = 20.0;
    /// Learned samples before a neuron may be recycled (50 epochs of the 10R arm).
    pub const RECYCLE_AGE: u64 = 5000;
    /// The share of the blended network's error in each neuron's RLS fit: 9.6 ± 2.0 / 10.1 ± 2.7
    /// mm against 9.8 ± 1.7 / 10.5 ± 3.9 mm with each fitting only its own prediction.
    pub const GLOBAL_ERROR: f64 = 0.3;
    /// A Newton query has converged when a step moves less than this (normalised units).
    pub const TOLERANCE: f64 = 1e-4;
    /// Most Newton steps of a query.
    pub const MAX_ITERATIONS: usize = 50;
}

/// The paper's network's query: converged below this step (normalised units)…
const PAPER_TOLERANCE: f64 = 1e-6;
/// …or after this many fixed-point iterations.
const PAPER_MAX_ITERATIONS: usize = 200;

impl OarbfParams {
    /// The paper's network with rate `eta`, `β_x` and initialisation `init`.
    pub fn paper(eta: f64, beta_x: f64, init: NeuronInit) -> Self {
        Self::Paper { eta, beta_x, init }
    }

    /// goalbabble's network with at most `max_neurons` neurons (`None`: no limit).
    pub fn goalbabble(max_neurons: Option<usize>) -> Self {
        Self::Goalbabble { max_neurons }
    }

    /// A query has converged when a step moves less than this (normalised units, max norm).
    pub fn tolerance(&self) -> f64 {
        match self {
            Self::Paper { .. } => PAPER_TOLERANCE,
            Self::Goalbabble { .. } => GoalbabbleOarbf::TOLERANCE,
        }
    }

    /// Most iterations of a query.
    pub fn max_iterations(&self) -> usize {
        match self {
            Self::Paper { .. } => PAPER_MAX_ITERATIONS,
            Self::Goalbabble { .. } => GoalbabbleOarbf::MAX_ITERATIONS,
        }
    }

    /// Checks `η` and `β_x` (finite and > 0) and the size budget (at least 1).
    pub fn check(&self) -> Result<(), OarbfError> {
        match *self {
            Self::Paper { eta, beta_x, .. } => {
                crate::params::positive("oarbf.eta", eta)?;
                crate::params::positive("oarbf.beta_x", beta_x)?;
            }
            Self::Goalbabble { max_neurons } => {
                if let Some(h) = max_neurons.filter(|h| *h == 0) {
                    crate::params::require("oarbf.max_neurons", h as f64, false, "at least 1")?;
                }
            }
        }
        Ok(())
    }

    /// The rules the network follows.
    fn rules(&self) -> Rules {
        match *self {
            Self::Paper { eta, beta_x, init } => Rules {
                eta,
                beta_x,
                init,
                local: false,
                prior: 1.0,
                min_activation: None,
                newton: false,
                center_rate: 0.0,
                max_neurons: None,
                recycle: 0.0,
                recycle_age: 0,
                global_error: 0.0,
            },
            Self::Goalbabble { max_neurons } => Rules {
                eta: 0.0,
                beta_x: GoalbabbleOarbf::BETA_X,
                init: NeuronInit::Sample,
                local: true,
                prior: GoalbabbleOarbf::PRIOR,
                min_activation: Some(GoalbabbleOarbf::MIN_ACTIVATION),
                newton: true,
                center_rate: GoalbabbleOarbf::CENTER_RATE,
                max_neurons,
                recycle: GoalbabbleOarbf::RECYCLE,
                recycle_age: GoalbabbleOarbf::RECYCLE_AGE,
                global_error: GoalbabbleOarbf::GLOBAL_ERROR,
            },
        }
    }
}

/// What the network does, spelled out from its [`OarbfParams`] (the tests vary one rule at a
/// time to measure what it brings).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rules {
    /// The gradient step's rate (constant outputs).
    eta: f64,
    /// `β_x`.
    beta_x: f64,
    /// New neurons' output weights (constant outputs).
    init: NeuronInit,
    /// Local linear outputs fitted by RLS, instead of constant outputs learned by the gradient step.
    local: bool,
    /// The local fits' prior variance.
    prior: f64,
    /// Own growth below this activation; `None`: a neuron with every LLM prototype.
    min_activation: Option<f64>,
    /// Gauss–Newton queries instead of the fixed-point iteration.
    newton: bool,
    /// The centres' rate of following the samples (0: fixed).
    center_rate: f64,
    /// The size budget.
    max_neurons: Option<usize>,
    /// The recycling threshold (0: never).
    recycle: f64,
    /// Learned samples before a neuron may be recycled.
    recycle_age: u64,
    /// The share of the blend's error in each local fit.
    global_error: f64,
}

/// The online associative RBF network.
#[derive(Debug, Clone)]
pub struct Oarbf {
    n: usize,
    m: usize,
    params: OarbfParams,
    rules: Rules,
    beta_q: f64,
    norm: Normaliser,
    /// Normalised centres, `n + m` per neuron.
    centers: Vec<f64>,
    /// Output weights, `n + m` per neuron (column `i` of `W_out`).
    weights: Vec<f64>,
    /// Local linear outputs: `A_i`, `d × d` row-major per neuron (empty otherwise).
    slopes: Vec<f64>,
    /// Local linear outputs: each neuron's RLS covariance, `(d+1) × (d+1)` row-major.
    local_cov: Vec<f64>,
    /// Local RLS scratch: `P u`.
    ph: Vec<f64>,
    /// The learning steps' buffers (queries take their own, [`OarbfScratch`]).
    work: OarbfScratch,
    /// Each neuron's usage `Σ w h_i` over the samples it has learned since it was placed.
    usage: Vec<f64>,
    /// The learned-sample count at which each neuron was placed.
    born: Vec<u64>,
    /// Samples learned so far.
    seen: u64,
}

impl Oarbf {
    /// A network with one neuron at `(x_home, q_home)`, its output weights equal to its centre.
    /// `norm` covers `[x; q]` (the task bounds, then the joint limits).
    pub fn new(params: OarbfParams, norm: Normaliser, x_home: &[f64], q_home: &[f64]) -> Result<Self, OarbfError> {
        params.check()?;
        Self::with_rules(params, params.rules(), norm, x_home, q_home)
    }

    /// [`Oarbf::new`] following `rules` (the tests' way to vary one rule).
    fn with_rules(
        params: OarbfParams,
        rules: Rules,
        norm: Normaliser,
        x_home: &[f64],
        q_home: &[f64],
    ) -> Result<Self, OarbfError> {
        let beta_q = rules.beta_x * x_home.len() as f64 / q_home.len().max(1) as f64;
        let (n, m) = (x_home.len(), q_home.len());
        if n == 0 || m == 0 || norm.len() != n + m {
            return Err(OarbfError::Shape(format!(
                "the normaliser has {} coordinates, but x and q have {n} + {m}",
                norm.len()
            )));
        }
        let mut net = Self {
            n,
            m,
            params,
            rules,
            beta_q,
            norm,
            centers: Vec::new(),
            weights: Vec::new(),
            slopes: Vec::new(),
            local_cov: Vec::new(),
            ph: Vec::new(),
            work: OarbfScratch::default(),
            usage: Vec::new(),
            born: Vec::new(),
            seen: 0,
        };
        let mut s = OarbfScratch::default();
        net.load(&mut s, x_home, q_home);
        let c = s.z.clone();
        net.push_neuron(&c, &c);
        net.work = s;
        Ok(net)
    }

    /// Task dimensions `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Joints `m`.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Hidden neurons `H`.
    pub fn neurons(&self) -> usize {
        self.centers.len() / (self.n + self.m)
    }

    /// `β_q = (n/m) β_x`.
    pub fn beta_q(&self) -> f64 {
        self.beta_q
    }

    /// The hyperparameters.
    pub fn params(&self) -> &OarbfParams {
        &self.params
    }

    /// Normalises `[x; q]` into the scratch's `z` (allocation-free once it is sized).
    fn load(&self, s: &mut OarbfScratch, x: &[f64], q: &[f64]) {
        let n = self.n;
        s.fit(n + self.m);
        self.norm.forward_at(0, x, &mut s.z[..n]);
        self.norm.forward_at(n, q, &mut s.z[n..]);
    }

    /// `h(z)` (eq. 9) for the scratch's normalised `z` into its `h`.
    fn activate(&self, s: &mut OarbfScratch) {
        let d = self.n + self.m;
        s.h.clear();
        let mut lowest = f64::INFINITY;
        for c in self.centers.chunks_exact(d) {
            let (cx, cq) = c.split_at(self.n);
            let (zx, zq) = s.z.split_at(self.n);
            let e = self.rules.beta_x * query::squared(zx, cx) + self.beta_q * query::squared(zq, cq);
            lowest = lowest.min(e);
            s.h.push(e);
        }
        query::normalise(s, lowest);
    }

    /// `ẑ = W_out h` (eq. 10) into the scratch's `out` (normalised).
    fn output(&self, s: &mut OarbfScratch) {
        let d = self.n + self.m;
        s.out.iter_mut().for_each(|v| *v = 0.0);
        if self.rules.local {
            self.output_and_jacobian(s, 0..0, &mut []);
            return;
        }
        for (w, h) in self.weights.chunks_exact(d).zip(&s.h) {
            for (o, wk) in s.out.iter_mut().zip(w) {
                *o += h * wk;
            }
        }
    }

    /// The normalised activations `h` at `(x, q)` (they sum to one).
    pub fn activations(&self, x: &[f64], q: &[f64]) -> Vec<f64> {
        let mut s = OarbfScratch::default();
        self.load(&mut s, x, q);
        self.activate(&mut s);
        s.h
    }

    /// The network's output `ẑ(x, q)` de-normalised: `(x̂, q̂)`.
    pub fn recall(&self, x: &[f64], q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut s = OarbfScratch::default();
        self.load(&mut s, x, q);
        self.activate(&mut s);
        self.output(&mut s);
        let mut raw = vec![0.0; self.n + self.m];
        self.norm.backward(&s.out, &mut raw);
        let q_hat = raw.split_off(self.n);
        (raw, q_hat)
    }

    /// One learning step on sample `(x, q, w)`: the paper's weighted gradient step (eq. 8)
    /// `W_out += η w (z − ẑ) hᵀ`, or goalbabble's local RLS fits and moving centres. A network whose output has
    /// diverged (an error of more than [`crate::learner::llm::DIVERGED`] in normalised units, or
    /// not finite) learns nothing and gives [`OarbfError::Diverged`].
    pub fn learn(&mut self, x: &[f64], q: &[f64], w: f64) -> Result<(), OarbfError> {
        let mut s = std::mem::take(&mut self.work);
        let learned = self.learn_with(&mut s, x, q, w);
        self.work = s;
        learned
    }

    fn learn_with(&mut self, s: &mut OarbfScratch, x: &[f64], q: &[f64], w: f64) -> Result<(), OarbfError> {
        self.load(s, x, q);
        self.activate(s);
        self.output(s);
        let worst =
            s.z.iter()
                .zip(&s.out)
                .map(|(a, b)| (a - b).abs())
                .fold(
                    0.0,
                    |m: f64, v| if v.is_nan() || m.is_nan() { f64::NAN } else { m.max(v) },
                );
        if worst.is_nan() || worst > super::llm::DIVERGED {
            return Err(OarbfError::Diverged { error: worst });
        }
        let d = self.n + self.m;
        self.seen += 1;
        for (u, h) in self.usage.iter_mut().zip(&s.h) {
            *u += w * h;
        }
        if self.rules.local {
            self.local_step(s, w);
        } else {
            let rate = self.rules.eta * w;
            for (wi, h) in self.weights.chunks_exact_mut(d).zip(&s.h) {
                let a = rate * h;
                for ((wk, z), o) in wi.iter_mut().zip(&s.z).zip(&s.out) {
                    *wk += a * (z - o);
                }
            }
        }
        if self.rules.center_rate > 0.0 && w > 0.0 {
            self.follow(s, w);
        }
        Ok(())
    }

    /// Appends a neuron with normalised centre `c` and output weights `w` (a local linear one with
    /// `A = 0` and its prior covariance).
    fn push_neuron(&mut self, c: &[f64], w: &[f64]) {
        let h = self.neurons();
        self.usage.push(0.0);
        self.born.push(self.seen);
        self.centers.extend_from_slice(c);
        self.weights.extend_from_slice(w);
        if self.rules.local {
            let d = self.n + self.m;
            self.slopes.resize(self.slopes.len() + d * d, 0.0);
            self.local_cov.resize(self.local_cov.len() + (d + 1) * (d + 1), 0.0);
            self.reset_local(h);
        }
    }

    /// The growth step of a sample `(x, q)`: adds a neuron there when the network grows with the
    /// LLM and `llm_grew`, or, with its own growth ([`OarbfParams::min_activation`]), when no
    /// neuron is activated that much; never beyond [`OarbfParams::max_neurons`], where with
    /// [`OarbfParams::recycle`] such a sample takes over the least used neuron instead. Returns
    /// whether it grew or recycled.
    pub fn grow(&mut self, x: &[f64], q: &[f64], llm_grew: bool) -> bool {
        let mut s = std::mem::take(&mut self.work);
        let grew = self.grow_with(&mut s, x, q, llm_grew);
        self.work = s;
        grew
    }

    fn grow_with(&mut self, s: &mut OarbfScratch, x: &[f64], q: &[f64], llm_grew: bool) -> bool {
        if self.rules.max_neurons.is_some_and(|h| self.neurons() >= h) {
            return self.recycle(s, x, q);
        }
        let add = match self.rules.min_activation {
            None => llm_grew,
            Some(a) => {
                self.load(s, x, q);
                self.activate(s);
                (-s.lowest).exp() < a
            }
        };
        if add {
            self.add_neuron_with(s, x, q);
        }
        add
    }

    /// At a full budget, with own growth and local linear outputs: when no neuron is activated
    /// [`OarbfParams::min_activation`] by `(x, q)`, the least used neuron older than
    /// [`GoalbabbleOarbf::RECYCLE_AGE`] samples, if its usage is below [`GoalbabbleOarbf::RECYCLE`], starts
    /// afresh there as a new neuron would (centre and output at the sample, `A = 0`, prior
    /// covariance). Returns whether it did.
    fn recycle(&mut self, s: &mut OarbfScratch, x: &[f64], q: &[f64]) -> bool {
        let threshold = self.rules.recycle;
        let Some(a) = self.rules.min_activation else {
            return false;
        };
        if threshold <= 0.0 || !self.rules.local {
            return false;
        }
        self.load(s, x, q);
        self.activate(s);
        if (-s.lowest).exp() >= a {
            return false;
        }
        let mut least: Option<usize> = None;
        for (i, (&u, &born)) in self.usage.iter().zip(&self.born).enumerate() {
            let old = self.seen.saturating_sub(born) > self.rules.recycle_age;
            if old && u < threshold && least.is_none_or(|l| u < self.usage[l]) {
                least = Some(i);
            }
        }
        let Some(i) = least else {
            return false;
        };
        let d = self.n + self.m;
        self.centers[i * d..(i + 1) * d].copy_from_slice(&s.z);
        self.weights[i * d..(i + 1) * d].copy_from_slice(&s.z);
        self.reset_local(i);
        self.usage[i] = 0.0;
        self.born[i] = self.seen;
        true
    }

    /// A new phase's home posture `(x_home, q_home)` (docs/design.md §6, "Start"): a neuron there
    /// while the network is below [`OarbfParams::max_neurons`]; at a full budget the home is
    /// treated as a novel sample, which takes over the least used neuron if
    /// [`OarbfParams::recycle`] allows it (else the network keeps its neurons). Returns whether a
    /// neuron was placed there.
    pub fn add_home(&mut self, x: &[f64], q: &[f64]) -> bool {
        let mut s = std::mem::take(&mut self.work);
        let placed = if self.rules.max_neurons.is_some_and(|h| self.neurons() >= h) {
            self.recycle(&mut s, x, q)
        } else {
            self.add_neuron_with(&mut s, x, q);
            true
        };
        self.work = s;
        placed
    }

    /// Adds a neuron centred on the sample `(x, q)`, its output weights copied from the closest
    /// neuron (or set to the sample, per [`NeuronInit`]), whatever the budget.
    pub fn add_neuron(&mut self, x: &[f64], q: &[f64]) {
        let mut s = std::mem::take(&mut self.work);
        self.add_neuron_with(&mut s, x, q);
        self.work = s;
    }

    fn add_neuron_with(&mut self, s: &mut OarbfScratch, x: &[f64], q: &[f64]) {
        self.load(s, x, q);
        let d = self.n + self.m;
        let init: Vec<f64> = match self.rules.init {
            // A local linear neuron starts as the sample (a point of the data's manifold) with
            // `A = 0`: copying a neighbour's local model measured far worse (CHANGELOG.md, "Measurements up to 0.2.0").
            _ if self.rules.local => s.z.clone(),
            NeuronInit::Sample => s.z.clone(),
            NeuronInit::CopyNearest => {
                let nearest = self
                    .centers
                    .chunks_exact(d)
                    .enumerate()
                    .map(|(i, c)| (i, c.iter().zip(&s.z).map(|(a, b)| (a - b) * (a - b)).sum::<f64>()))
                    .fold((0, f64::INFINITY), |best, cur| if cur.1 < best.1 { cur } else { best })
                    .0;
                self.weights[nearest * d..(nearest + 1) * d].to_vec()
            }
        };
        let z = s.z.clone();
        self.push_neuron(&z, &init);
    }
}
