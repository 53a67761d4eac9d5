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
//! goalbabble's variant (docs/design.md §14), each switch an [`OarbfParams`] field: local linear
//! outputs `b_i + A_i (z − c_i)` fitted by each neuron's own RLS ([`OarbfUpdate::LocalLinear`]),
//! growth of its own ([`OarbfParams::min_activation`], [`Oarbf::grow`]) and Gauss–Newton feedback
//! queries ([`OarbfQuery::Newton`]): on the 10R arm about 11 mm with about 90 neurons, where the
//! paper's network reaches 18 mm with 500 (docs/results.md).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::body::JointLimits;

/// Errors of the OARBF.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum OarbfError {
    /// A parameter out of range.
    #[error("oarbf.{name} should be {expected}, but is {value}")]
    Param {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it should be.
        expected: &'static str,
    },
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

/// Affine map of each coordinate from `[lo, hi]` to `[−1, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Normaliser {
    /// A normaliser for the box `[lo, hi]` (every `lo < hi`, finite).
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self, OarbfError> {
        if lo.len() != hi.len() || lo.is_empty() {
            return Err(OarbfError::Shape(format!(
                "normaliser bounds have {} and {} coordinates",
                lo.len(),
                hi.len()
            )));
        }
        if let Some(i) = (0..lo.len()).find(|&i| !(lo[i].is_finite() && hi[i].is_finite() && lo[i] < hi[i])) {
            return Err(OarbfError::Shape(format!(
                "normaliser bound {i} should be finite with lo < hi, but is [{}, {}]",
                lo[i], hi[i]
            )));
        }
        Ok(Self { lo, hi })
    }

    /// The normalisation docs/design.md §6 describes, for `n` task and `m` joint coordinates: the
    /// box around `points` (targets and home positions) widened by `margin` (at least 1 mm) on
    /// every side, then for the joints the limits, or with `joint_margin` the box around
    /// `home_postures` widened by it, within the limits.
    pub fn around(
        points: &[&[f64]],
        margin: f64,
        limits: &JointLimits,
        home_postures: &[&[f64]],
        joint_margin: Option<f64>,
    ) -> Result<Self, OarbfError> {
        let n = points.first().map_or(0, |p| p.len());
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        for p in points {
            if p.len() != n {
                return Err(OarbfError::Shape(format!(
                    "normaliser points have {} and {n} coordinates",
                    p.len()
                )));
            }
            for i in 0..n {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let (mut qlo, mut qhi) = (limits.min().to_vec(), limits.max().to_vec());
        if let Some(jm) = joint_margin {
            for j in 0..qlo.len() {
                let (a, b) = home_postures
                    .iter()
                    .filter_map(|q| q.get(j))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
                qlo[j] = (a - jm).max(limits.min()[j]);
                qhi[j] = (b + jm).min(limits.max()[j]);
            }
        }
        let lo: Vec<f64> = lo.iter().map(|v| v - margin.max(1e-3)).chain(qlo).collect();
        let hi: Vec<f64> = hi.iter().map(|v| v + margin.max(1e-3)).chain(qhi).collect();
        Self::new(lo, hi)
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.lo.len()
    }

    /// Whether there are no coordinates (never, for a constructed normaliser).
    pub fn is_empty(&self) -> bool {
        self.lo.is_empty()
    }

    /// `2 (v − lo)/(hi − lo) − 1`, coordinate by coordinate, into `out`.
    pub fn forward(&self, v: &[f64], out: &mut [f64]) {
        self.forward_at(0, v, out);
    }

    /// [`Normaliser::forward`] of the coordinates `start..start + v.len()` only.
    pub fn forward_at(&self, start: usize, v: &[f64], out: &mut [f64]) {
        for (i, (o, x)) in out.iter_mut().zip(v).enumerate() {
            let k = start + i;
            *o = 2.0 * (x - self.lo[k]) / (self.hi[k] - self.lo[k]) - 1.0;
        }
    }

    /// The inverse map, into `out`.
    pub fn backward(&self, u: &[f64], out: &mut [f64]) {
        for i in 0..self.lo.len() {
            out[i] = self.lo[i] + 0.5 * (u[i] + 1.0) * (self.hi[i] - self.lo[i]);
        }
    }
}

/// How a new neuron's output weights start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NeuronInit {
    /// Copied from the closest existing neuron (the paper's rule).
    CopyNearest,
    /// Equal to the (normalised) sample it is centred on.
    Sample,
}

/// How the OARBF's output weights learn (docs/design.md §14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OarbfUpdate {
    /// The paper's weighted gradient step (eq. 8), rate `η`.
    #[default]
    Gradient,
    /// Weighted recursive least squares on `E = Σ w ‖z − W_out h‖²` (second order; `η` unused):
    /// one covariance `P` (`H × H`) shared by every output, a new neuron entering with variance
    /// `prior`, forgetting `λ^w` per sample of weight `w`.
    Rls,
    /// Local linear outputs: neuron `i` answers `b_i + A_i (z − c_i)` instead of a constant, the
    /// blend `ẑ = Σ h_i (b_i + A_i (z − c_i))`; each neuron's `[b_i, A_i]` is its own weighted RLS
    /// fit of `z` (weight `w h_i`, prior variance `prior`, starting at `A_i = 0`), which tends to the
    /// projection onto the data's local tangent plane, so a feedback query makes damped
    /// least-squares steps towards a solution on its start's branch (docs/design.md §14).
    LocalLinear,
}

/// Activations below this are skipped by the local linear outputs and their update.
const TINY: f64 = 1e-9;

/// The RLS covariance update shared by both RLS variants: `P = (P − k (Pu)(Pu)ᵀ) / λ` for the
/// square row-major `p` and `pu = P u`, then `P` scaled down so that no diagonal entry exceeds
/// `prior` (no wind-up in directions the samples do not excite). Allocation-free.
fn downdate(p: &mut [f64], pu: &[f64], k: f64, lambda: f64, prior: f64) {
    let dim = pu.len();
    let mut top: f64 = 0.0;
    for (r, row) in p.chunks_exact_mut(dim).enumerate() {
        let ur = k * pu[r];
        for (pv, uc) in row.iter_mut().zip(pu) {
            *pv = (*pv - ur * uc) / lambda;
        }
        top = top.max(row[r]);
    }
    if top > prior {
        let f = prior / top;
        p.iter_mut().for_each(|v| *v *= f);
    }
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn one() -> f64 {
    1.0
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// The OARBF's hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OarbfParams {
    /// Learning rate `η` (shared with the LLM in the paper's scheme).
    pub eta: f64,
    /// `β_x` (eq. 9).
    pub beta_x: f64,
    /// `β_q` (eq. 9); `None` is docs/design.md §6's `β_q = (n/m) β_x`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_q: Option<f64>,
    /// Initial output weights of new neurons.
    pub init: NeuronInit,
    /// Growth. `None`: a neuron exactly when the LLM adds a prototype (the paper's parameter
    /// sharing). `Some(a)`: the network's own growth, a neuron at a sample where no neuron's
    /// activation `exp(−β_x ‖x − c_x‖² − β_q ‖q − c_q‖²)` reaches `a` (in (0, 1); docs/design.md §14).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_activation: Option<f64>,
    /// How the output weights learn.
    #[serde(default, skip_serializing_if = "is_default")]
    pub update: OarbfUpdate,
    /// RLS: the variance a new neuron's output weights enter with (the inverse of a ridge penalty
    /// towards their initial values).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub prior: f64,
    /// RLS: the forgetting factor `λ` in (0, 1] per unit of sample weight (1: none).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub forgetting: f64,
    /// How feedback queries step.
    #[serde(default, skip_serializing_if = "is_default")]
    pub query: OarbfQuery,
    /// Newton queries: the weight `μ₀` of a pull towards the start posture, `μ_t ‖q − q_start‖²`
    /// added to the residual's squares with `μ_t = μ₀ · anchor_decay^t · tr(MᵀM)/k`, relative to
    /// the residual's curvature in the `k` free coordinates, so that one `μ₀` pulls alike on arms
    /// of other sizes (0: none). The first steps keep to the start's branch, the last ones are
    /// nearly unbiased (docs/design.md §14).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub anchor: f64,
    /// The anchor's decay per iteration, in (0, 1].
    #[serde(default = "default_anchor_decay", skip_serializing_if = "is_default_anchor_decay")]
    pub anchor_decay: f64,
    /// The rate `ρ` in [0, 1] at which each active neuron's centre follows the samples,
    /// `c_i += min(1, ρ w h_i) (z − c_i)` after the output update; a local linear neuron's model is
    /// re-expanded around its new centre, so that its own answer stays the same (0: fixed centres,
    /// the paper's; docs/design.md §14).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub center_rate: f64,
    /// The network's size budget: no neuron is grown beyond this many (`None`: no limit). The
    /// neurons it has go on learning and, with [`OarbfParams::center_rate`], moving.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_neurons: Option<usize>,
    /// With own growth and a full budget: a novel sample takes over the neuron that has served
    /// least, if its usage `Σ w h_i` (summed over every sample it has learned since it was placed)
    /// is below this and it is older than [`OarbfParams::recycle_age`] samples. Neurons placed
    /// where exploration passed once and never returned then move to where the data is
    /// (0: never; docs/design.md §14).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub recycle: f64,
    /// The samples a neuron has learned from since it was placed before it may be recycled.
    #[serde(default = "default_recycle_age", skip_serializing_if = "is_default_recycle_age")]
    pub recycle_age: u64,
    /// Local linear outputs: the share `κ` in [0, 1] of the network's error `z − ẑ` in each
    /// neuron's RLS error, `(1 − κ)(z − ŷ_i) + κ (z − ẑ)` (0: each neuron fits its own
    /// prediction; 1: every neuron fits the blend's error; docs/design.md §14).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub global_error: f64,
}

/// The age (learned samples) before a neuron may be recycled: 5000 (50 epochs of the 10R arm).
pub const DEFAULT_RECYCLE_AGE: u64 = 5000;

fn default_recycle_age() -> u64 {
    DEFAULT_RECYCLE_AGE
}

fn is_default_recycle_age(v: &u64) -> bool {
    *v == DEFAULT_RECYCLE_AGE
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The anchor's default decay per iteration: 0.9 (μ₀ shrinks 200-fold over 50 iterations).
pub const DEFAULT_ANCHOR_DECAY: f64 = 0.9;

fn default_anchor_decay() -> f64 {
    DEFAULT_ANCHOR_DECAY
}

fn is_default_anchor_decay(v: &f64) -> bool {
    *v == DEFAULT_ANCHOR_DECAY
}

/// How a feedback query steps from its start (docs/design.md §14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OarbfQuery {
    /// The paper's iteration `q ← [ẑ(x*, q)]_q` (Fig. 2b).
    #[default]
    FixedPoint,
    /// Damped Gauss–Newton steps on the whole association's residual `r(q) = ẑ(x*, q) − (x*, q)`:
    /// its joint part is the fixed-point equation of the iteration, its task part the network's
    /// own check that `q` reaches `x*` (a posture where neurons with little data agree with
    /// themselves but not with `x*` is no answer). `δ = −(MᵀM + εI)⁻¹ Mᵀ r` with
    /// `M = ∂r/∂q = Σ h_i A_i,·q − [0; I]` (the activations' own derivatives left out), each step
    /// at most 0.1 normalised units. With local linear outputs this solves in a few steps what the
    /// iteration needs hundreds for, and moves least along the self-motion, so the query stays on
    /// its start's branch; with constant outputs it is the iteration.
    Newton,
}

impl OarbfParams {
    /// The paper's parameters (eq. 8–10) with rate `eta`, `β_x` and initialisation `init`: shared
    /// growth, the gradient step.
    pub fn paper(eta: f64, beta_x: f64, init: NeuronInit) -> Self {
        Self {
            eta,
            beta_x,
            beta_q: None,
            init,
            min_activation: None,
            update: OarbfUpdate::Gradient,
            prior: 1.0,
            forgetting: 1.0,
            query: OarbfQuery::FixedPoint,
            anchor: 0.0,
            anchor_decay: DEFAULT_ANCHOR_DECAY,
            center_rate: 0.0,
            max_neurons: None,
            recycle: 0.0,
            recycle_age: DEFAULT_RECYCLE_AGE,
            global_error: 0.0,
        }
    }

    /// Checks `η`, `β_x`, `β_q` (when given) and the RLS prior: finite and > 0; the growth
    /// threshold in (0, 1), the forgetting factor in (0, 1], the centre rate and the global error
    /// share in [0, 1], the size budget at least 1, the recycling threshold finite and ≥ 0.
    pub fn check(&self) -> Result<(), OarbfError> {
        if !(self.recycle.is_finite() && self.recycle >= 0.0) {
            return Err(OarbfError::Param {
                name: "recycle",
                value: self.recycle,
                expected: "finite and ≥ 0",
            });
        }
        if let Some(a) = self.min_activation.filter(|a| !(*a > 0.0 && *a < 1.0)) {
            return Err(OarbfError::Param {
                name: "min_activation",
                value: a,
                expected: "in (0, 1)",
            });
        }
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return Err(OarbfError::Param {
                name: "forgetting",
                value: self.forgetting,
                expected: "in (0, 1]",
            });
        }
        if !(self.anchor.is_finite() && self.anchor >= 0.0) {
            return Err(OarbfError::Param {
                name: "anchor",
                value: self.anchor,
                expected: "finite and ≥ 0",
            });
        }
        if let Some(h) = self.max_neurons.filter(|h| *h == 0) {
            return Err(OarbfError::Param {
                name: "max_neurons",
                value: h as f64,
                expected: "at least 1",
            });
        }
        if !(self.center_rate >= 0.0 && self.center_rate <= 1.0) {
            return Err(OarbfError::Param {
                name: "center_rate",
                value: self.center_rate,
                expected: "in [0, 1]",
            });
        }
        if !(self.global_error >= 0.0 && self.global_error <= 1.0) {
            return Err(OarbfError::Param {
                name: "global_error",
                value: self.global_error,
                expected: "in [0, 1]",
            });
        }
        if !(self.anchor_decay > 0.0 && self.anchor_decay <= 1.0) {
            return Err(OarbfError::Param {
                name: "anchor_decay",
                value: self.anchor_decay,
                expected: "in (0, 1]",
            });
        }
        for (name, value) in [
            ("eta", Some(self.eta)),
            ("beta_x", Some(self.beta_x)),
            ("beta_q", self.beta_q),
            ("prior", Some(self.prior)),
        ] {
            if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(OarbfError::Param {
                    name,
                    value,
                    expected: "finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// The result of an output-feedback query.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    /// The state reached (joint values for [`Oarbf::inverse`], a position for [`Oarbf::forward`]).
    pub value: Vec<f64>,
    /// Iterations made.
    pub iterations: usize,
    /// Whether the last step moved less than the tolerance (in normalised units).
    pub converged: bool,
    /// The association's residual `max |ẑ(z) − z|` (normalised units) at the answer — for a
    /// converged Newton query at the iterate before its last step — the network's own check of
    /// it: about 10⁻⁴ where it has learned the target, 10⁻³–10⁻² where it has not (docs/design.md
    /// §14). For the fixed-point iteration, its last step.
    pub residual: f64,
}

/// The online associative RBF network.
#[derive(Debug, Clone)]
pub struct Oarbf {
    n: usize,
    m: usize,
    params: OarbfParams,
    beta_q: f64,
    norm: Normaliser,
    /// Normalised centres, `n + m` per neuron.
    centers: Vec<f64>,
    /// Output weights, `n + m` per neuron (column `i` of `W_out`).
    weights: Vec<f64>,
    /// RLS: the covariance `P` of the output weights, `H × H` row-major (empty for the gradient
    /// step).
    cov: Vec<f64>,
    z: Vec<f64>,
    out: Vec<f64>,
    h: Vec<f64>,
    /// Local linear outputs: `A_i`, `d × d` row-major per neuron (empty otherwise).
    slopes: Vec<f64>,
    /// Local linear outputs: each neuron's RLS covariance, `(d+1) × (d+1)` row-major.
    local_cov: Vec<f64>,
    /// RLS scratch: `P h`, or for a local model `[1; z − c]` then `P u`.
    ph: Vec<f64>,
    /// Local RLS scratch: the local input `[1; z − c]`.
    u: Vec<f64>,
    /// `min_i β‖z − c_i‖²` of the last activation.
    lowest: f64,
    /// Newton queries' scratch.
    newton: NewtonScratch,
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
        let beta_q = params
            .beta_q
            .unwrap_or(params.beta_x * x_home.len() as f64 / q_home.len().max(1) as f64);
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
            beta_q,
            norm,
            centers: Vec::new(),
            weights: Vec::new(),
            cov: Vec::new(),
            slopes: Vec::new(),
            local_cov: Vec::new(),
            z: vec![0.0; n + m],
            out: vec![0.0; n + m],
            h: Vec::new(),
            ph: Vec::new(),
            u: vec![0.0; n + m + 1],
            lowest: 0.0,
            newton: NewtonScratch::default(),
            usage: Vec::new(),
            born: Vec::new(),
            seen: 0,
        };
        net.load(x_home, q_home);
        let c = net.z.clone();
        net.push_neuron(&c, &c);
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

    /// Normalises `[x; q]` into the internal `z` (allocation-free).
    fn load(&mut self, x: &[f64], q: &[f64]) {
        let n = self.n;
        self.norm.forward_at(0, x, &mut self.z[..n]);
        self.norm.forward_at(n, q, &mut self.z[n..]);
    }

    /// `h(z)` (eq. 9) for the normalised `z` into `self.h`.
    fn activate(&mut self) {
        let d = self.n + self.m;
        self.h.clear();
        let mut lowest = f64::INFINITY;
        for c in self.centers.chunks_exact(d) {
            let (cx, cq) = c.split_at(self.n);
            let (zx, zq) = self.z.split_at(self.n);
            let sq = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>();
            let e = self.params.beta_x * sq(zx, cx) + self.beta_q * sq(zq, cq);
            lowest = lowest.min(e);
            self.h.push(e);
        }
        self.lowest = lowest;
        let mut total = 0.0;
        for v in self.h.iter_mut() {
            *v = (-(*v - lowest)).exp();
            total += *v;
        }
        self.h.iter_mut().for_each(|v| *v /= total);
    }

    /// `ẑ = W_out h` (eq. 10) into `self.out` (normalised).
    fn output(&mut self) {
        let d = self.n + self.m;
        self.out.iter_mut().for_each(|v| *v = 0.0);
        if self.params.update == OarbfUpdate::LocalLinear {
            self.output_and_jacobian(0..0, &mut []);
            return;
        }
        for (w, h) in self.weights.chunks_exact(d).zip(&self.h) {
            for (o, wk) in self.out.iter_mut().zip(w) {
                *o += h * wk;
            }
        }
    }

    /// For local linear outputs: [`Oarbf::output`] and, added into `g` (`d × free.len()`,
    /// row-major), `Σ_i h_i A_i[:, free]`, the output's Jacobian in the free coordinates with the
    /// activations held fixed (docs/design.md §14), in one pass over the neurons (`free` empty:
    /// the output only).
    fn output_and_jacobian(&mut self, free: std::ops::Range<usize>, g: &mut [f64]) {
        let d = self.n + self.m;
        let k = free.len();
        self.out.iter_mut().for_each(|v| *v = 0.0);
        for (i, h) in self.h.iter().enumerate() {
            if *h < TINY {
                continue;
            }
            let c = &self.centers[i * d..(i + 1) * d];
            let b = &self.weights[i * d..(i + 1) * d];
            let a = &self.slopes[i * d * d..(i + 1) * d * d];
            // `z − c_i` once per neuron (the local input, as `local_step`'s `u[1..]`).
            for ((u, z), c) in self.u[1..].iter_mut().zip(&self.z).zip(c) {
                *u = z - c;
            }
            for (r, ((o, row), bk)) in self.out.iter_mut().zip(a.chunks_exact(d)).zip(b).enumerate() {
                let lin: f64 = row.iter().zip(&self.u[1..]).map(|(a, u)| a * u).sum();
                *o += h * (bk + lin);
                if k > 0 {
                    for (gv, av) in g[r * k..(r + 1) * k].iter_mut().zip(&row[free.clone()]) {
                        *gv += h * av;
                    }
                }
            }
        }
    }

    /// One weighted RLS step of every active neuron's local linear model after `activate` and
    /// `output`: input `u = [1; z − c_i]`, target `z`, weight `a = w h_i`, forgetting `λ^a`; each
    /// model's error is `(1 − κ)(z − ŷ_i) + κ (z − ẑ)` ([`OarbfParams::global_error`]), its own
    /// prediction `ŷ_i`'s and the blend `ẑ`'s. Allocation-free.
    fn local_step(&mut self, w: f64) {
        let d = self.n + self.m;
        let du = d + 1;
        let kappa = self.params.global_error;
        for i in 0..self.h.len() {
            let a = w * self.h[i];
            if a < TINY {
                continue;
            }
            self.u[0] = 1.0;
            for k in 0..d {
                self.u[k + 1] = self.z[k] - self.centers[i * d + k];
            }
            let p = &mut self.local_cov[i * du * du..(i + 1) * du * du];
            self.ph.clear();
            for r in 0..du {
                self.ph
                    .push(p[r * du..(r + 1) * du].iter().zip(&self.u).map(|(p, u)| p * u).sum());
            }
            let s: f64 = self.ph.iter().zip(&self.u).map(|(v, u)| v * u).sum();
            let g = a / (1.0 + a * s);
            let b = &mut self.weights[i * d..(i + 1) * d];
            let sl = &mut self.slopes[i * d * d..(i + 1) * d * d];
            for k in 0..d {
                let row = &mut sl[k * d..(k + 1) * d];
                let pred = b[k] + row.iter().zip(&self.u[1..]).map(|(r, u)| r * u).sum::<f64>();
                let e = self.z[k] - pred + kappa * (pred - self.out[k]);
                b[k] += g * self.ph[0] * e;
                for (r, v) in row.iter_mut().zip(&self.ph[1..]) {
                    *r += g * v * e;
                }
            }
            let lambda = self.params.forgetting.powf(a.min(1.0));
            downdate(p, &self.ph, g, lambda, self.params.prior);
        }
    }

    /// The normalised activations `h` at `(x, q)` (they sum to one).
    pub fn activations(&mut self, x: &[f64], q: &[f64]) -> Vec<f64> {
        self.load(x, q);
        self.activate();
        self.h.clone()
    }

    /// The network's output `ẑ(x, q)` de-normalised: `(x̂, q̂)`.
    pub fn recall(&mut self, x: &[f64], q: &[f64]) -> (Vec<f64>, Vec<f64>) {
        self.load(x, q);
        self.activate();
        self.output();
        let mut raw = vec![0.0; self.n + self.m];
        self.norm.backward(&self.out, &mut raw);
        let q_hat = raw.split_off(self.n);
        (raw, q_hat)
    }

    /// One weighted gradient step on sample `(x, q, w)` (eq. 8): `W_out += η w (z − ẑ) hᵀ`, or the
    /// RLS step of [`OarbfUpdate::Rls`] / [`OarbfUpdate::LocalLinear`]. A network whose output has
    /// diverged (an error of more than [`crate::learner::llm::DIVERGED`] in normalised units, or
    /// not finite) learns nothing and gives [`OarbfError::Diverged`].
    pub fn learn(&mut self, x: &[f64], q: &[f64], w: f64) -> Result<(), OarbfError> {
        self.load(x, q);
        self.activate();
        self.output();
        let worst = self
            .z
            .iter()
            .zip(&self.out)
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
        for (u, h) in self.usage.iter_mut().zip(&self.h) {
            *u += w * h;
        }
        match self.params.update {
            OarbfUpdate::Rls => self.rls_step(w),
            OarbfUpdate::LocalLinear => self.local_step(w),
            OarbfUpdate::Gradient => {
                let rate = self.params.eta * w;
                for (wi, h) in self.weights.chunks_exact_mut(d).zip(&self.h) {
                    let a = rate * h;
                    for ((wk, z), o) in wi.iter_mut().zip(&self.z).zip(&self.out) {
                        *wk += a * (z - o);
                    }
                }
            }
        }
        if self.params.center_rate > 0.0 && w > 0.0 {
            self.follow(w);
        }
        Ok(())
    }

    /// Moves every active neuron's centre towards the loaded sample `z` by
    /// `Δ = min(1, ρ w h_i) (z − c_i)` ([`OarbfParams::center_rate`]). A local linear neuron's model
    /// `b + A (z − c)` is re-expanded around `c + Δ` (`b += A Δ`) and its RLS covariance moved to
    /// the new coordinates `u' = [1; z − c − Δ]` (`P ← S P Sᵀ`, `S = [[1, Δᵀ], [0, I]]`), so the
    /// neuron's own answer and its next fit are those it would have had (docs/design.md §14).
    /// Allocation-free.
    fn follow(&mut self, w: f64) {
        let d = self.n + self.m;
        let du = d + 1;
        let local = self.params.update == OarbfUpdate::LocalLinear;
        for i in 0..self.h.len() {
            if w * self.h[i] < TINY {
                continue;
            }
            let f = (self.params.center_rate * w * self.h[i]).min(1.0);
            // `Δ` into `u[1..]` (free after the output update).
            let c = &mut self.centers[i * d..(i + 1) * d];
            for ((u, c), z) in self.u[1..].iter_mut().zip(c.iter_mut()).zip(&self.z) {
                *u = f * (z - *c);
                *c += *u;
            }
            if !local {
                continue;
            }
            let delta = &self.u[1..];
            let b = &mut self.weights[i * d..(i + 1) * d];
            for (bk, row) in b
                .iter_mut()
                .zip(self.slopes[i * d * d..(i + 1) * d * d].chunks_exact(d))
            {
                *bk += row.iter().zip(delta).map(|(a, dl)| a * dl).sum::<f64>();
            }
            let p = &mut self.local_cov[i * du * du..(i + 1) * du * du];
            // Row 0 of `S P`, then column 0 of `(S P) Sᵀ`.
            for col in 0..du {
                let add: f64 = delta.iter().enumerate().map(|(j, dl)| dl * p[(1 + j) * du + col]).sum();
                p[col] += add;
            }
            for row in p.chunks_exact_mut(du) {
                let add: f64 = delta.iter().zip(&row[1..]).map(|(dl, v)| dl * v).sum();
                row[0] += add;
            }
        }
    }

    /// One weighted RLS step after `activate` and `output`: `u = P h`, `g = w u / (1 + w hᵀu)`,
    /// `W_out += (z − ẑ) gᵀ`, then [`downdate`] with `λ^w`. Allocation-free.
    fn rls_step(&mut self, w: f64) {
        if w <= 0.0 {
            return;
        }
        let hn = self.h.len();
        let d = self.n + self.m;
        self.ph.clear();
        for r in 0..hn {
            let row = &self.cov[r * hn..(r + 1) * hn];
            self.ph.push(row.iter().zip(&self.h).map(|(p, h)| p * h).sum());
        }
        let s: f64 = self.ph.iter().zip(&self.h).map(|(u, h)| u * h).sum();
        let k = w / (1.0 + w * s);
        for (i, wi) in self.weights.chunks_exact_mut(d).enumerate() {
            let g = k * self.ph[i];
            for ((wk, z), o) in wi.iter_mut().zip(&self.z).zip(&self.out) {
                *wk += g * (z - o);
            }
        }
        let lambda = self.params.forgetting.powf(w.min(1.0));
        downdate(&mut self.cov, &self.ph, k, lambda, self.params.prior);
    }

    /// Appends a neuron with normalised centre `c` and output weights `w`; for RLS the covariance
    /// gains a row and column, variance `prior`, uncorrelated.
    fn push_neuron(&mut self, c: &[f64], w: &[f64]) {
        let h = self.neurons();
        self.usage.push(0.0);
        self.born.push(self.seen);
        self.centers.extend_from_slice(c);
        self.weights.extend_from_slice(w);
        if self.params.update == OarbfUpdate::LocalLinear {
            let d = self.n + self.m;
            self.slopes.resize(self.slopes.len() + d * d, 0.0);
            self.local_cov.resize(self.local_cov.len() + (d + 1) * (d + 1), 0.0);
            self.reset_local(h);
        }
        if self.params.update == OarbfUpdate::Rls {
            let mut cov = vec![0.0; (h + 1) * (h + 1)];
            for r in 0..h {
                cov[r * (h + 1)..r * (h + 1) + h].copy_from_slice(&self.cov[r * h..(r + 1) * h]);
            }
            cov[h * (h + 1) + h] = self.params.prior;
            self.cov = cov;
        }
    }

    /// Neuron `i`'s local linear model as a new neuron's: `A_i = 0`, the RLS covariance `prior · I`.
    fn reset_local(&mut self, i: usize) {
        let d = self.n + self.m;
        let du = d + 1;
        self.slopes[i * d * d..(i + 1) * d * d].fill(0.0);
        let prior = self.params.prior;
        for (k, v) in self.local_cov[i * du * du..(i + 1) * du * du].iter_mut().enumerate() {
            *v = if k % (du + 1) == 0 { prior } else { 0.0 };
        }
    }

    /// The growth step of a sample `(x, q)`: adds a neuron there when the network grows with the
    /// LLM and `llm_grew`, or, with its own growth ([`OarbfParams::min_activation`]), when no
    /// neuron is activated that much; never beyond [`OarbfParams::max_neurons`], where with
    /// [`OarbfParams::recycle`] such a sample takes over the least used neuron instead. Returns
    /// whether it grew or recycled.
    pub fn grow(&mut self, x: &[f64], q: &[f64], llm_grew: bool) -> bool {
        if self.params.max_neurons.is_some_and(|h| self.neurons() >= h) {
            return self.recycle(x, q);
        }
        let add = match self.params.min_activation {
            None => llm_grew,
            Some(a) => {
                self.load(x, q);
                self.activate();
                (-self.lowest).exp() < a
            }
        };
        if add {
            self.add_neuron(x, q);
        }
        add
    }

    /// At a full budget, with own growth and local linear outputs: when no neuron is activated
    /// [`OarbfParams::min_activation`] by `(x, q)`, the least used neuron older than
    /// [`OarbfParams::recycle_age`] samples, if its usage is below [`OarbfParams::recycle`], starts
    /// afresh there as a new neuron would (centre and output at the sample, `A = 0`, prior
    /// covariance). Returns whether it did.
    fn recycle(&mut self, x: &[f64], q: &[f64]) -> bool {
        let threshold = self.params.recycle;
        let Some(a) = self.params.min_activation else {
            return false;
        };
        if threshold <= 0.0 || self.params.update != OarbfUpdate::LocalLinear {
            return false;
        }
        self.load(x, q);
        self.activate();
        if (-self.lowest).exp() >= a {
            return false;
        }
        let mut least: Option<usize> = None;
        for (i, (&u, &born)) in self.usage.iter().zip(&self.born).enumerate() {
            let old = self.seen.saturating_sub(born) > self.params.recycle_age;
            if old && u < threshold && least.is_none_or(|l| u < self.usage[l]) {
                least = Some(i);
            }
        }
        let Some(i) = least else {
            return false;
        };
        let d = self.n + self.m;
        self.centers[i * d..(i + 1) * d].copy_from_slice(&self.z);
        self.weights[i * d..(i + 1) * d].copy_from_slice(&self.z);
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
        if self.params.max_neurons.is_some_and(|h| self.neurons() >= h) {
            return self.recycle(x, q);
        }
        self.add_neuron(x, q);
        true
    }

    /// Adds a neuron centred on the sample `(x, q)`, its output weights copied from the closest
    /// neuron (or set to the sample, per [`NeuronInit`]), whatever the budget.
    pub fn add_neuron(&mut self, x: &[f64], q: &[f64]) {
        self.load(x, q);
        let d = self.n + self.m;
        let init: Vec<f64> = match self.params.init {
            // A local linear neuron starts as the sample (a point of the data's manifold) with
            // `A = 0`: copying a neighbour's local model measured far worse (docs/results.md).
            _ if self.params.update == OarbfUpdate::LocalLinear => self.z.clone(),
            NeuronInit::Sample => self.z.clone(),
            NeuronInit::CopyNearest => {
                let nearest = self
                    .centers
                    .chunks_exact(d)
                    .enumerate()
                    .map(|(i, c)| (i, c.iter().zip(&self.z).map(|(a, b)| (a - b) * (a - b)).sum::<f64>()))
                    .fold((0, f64::INFINITY), |best, cur| if cur.1 < best.1 { cur } else { best })
                    .0;
                self.weights[nearest * d..(nearest + 1) * d].to_vec()
            }
        };
        let z = self.z.clone();
        self.push_neuron(&z, &init);
    }

    /// Inverse query by output feedback: clamps `x*`, starts at `q_start` and iterates
    /// `q ← [ẑ(x*, q)]_q` until a step moves less than `tol` (normalised units, max norm) or after
    /// `max_iter` iterations.
    pub fn inverse(&mut self, x_target: &[f64], q_start: &[f64], tol: f64, max_iter: usize) -> Feedback {
        self.iterate(x_target, q_start, true, tol, max_iter)
    }

    /// Forward query by output feedback: clamps `q` and iterates `x ← [ẑ(x, q)]_x` from `x_start`.
    pub fn forward(&mut self, q: &[f64], x_start: &[f64], tol: f64, max_iter: usize) -> Feedback {
        self.iterate(x_start, q, false, tol, max_iter)
    }

    fn iterate(&mut self, x: &[f64], q: &[f64], inverse: bool, tol: f64, max_iter: usize) -> Feedback {
        let n = self.n;
        self.load(x, q);
        let free = if inverse { n..n + self.m } else { 0..n };
        if self.params.query == OarbfQuery::Newton {
            return self.newton(free, tol, max_iter);
        }
        let mut iterations = 0;
        let mut converged = false;
        let mut residual = f64::INFINITY;
        while iterations < max_iter {
            self.activate();
            self.output();
            iterations += 1;
            let mut step: f64 = 0.0;
            for k in free.clone() {
                step = step.max((self.out[k] - self.z[k]).abs());
                self.z[k] = self.out[k];
            }
            residual = step;
            if step < tol {
                converged = true;
                break;
            }
        }
        let mut raw = vec![0.0; n + self.m];
        self.norm.backward(&self.z, &mut raw);
        let value = raw[free].to_vec();
        Feedback {
            value,
            iterations,
            converged,
            residual,
        }
    }
}

impl Oarbf {
    /// [`OarbfQuery::Newton`] from the loaded `z`, the coordinates `free` unclamped.
    /// Allocation-free but for the answer, once a query has sized the scratch.
    fn newton(&mut self, free: std::ops::Range<usize>, tol: f64, max_iter: usize) -> Feedback {
        // Chosen on seed 2001 of planar10-agb: 1e-2 lost accuracy (13.6 against 10.0 mm), 1e-1
        // most of it; a step cap of 0.02 slowed the queries for no gain (docs/results.md).
        const EPS: f64 = 1e-3;
        const MAX_STEP: f64 = 0.1;
        let d = self.n + self.m;
        let k = free.len();
        let mut s = std::mem::take(&mut self.newton);
        // `g` (d × k, row-major): the residual's Jacobian `∂(ẑ(z) − z)/∂z_free` of the whole
        // association, clamped coordinates included; `f` the residual `ẑ(z) − z`.
        s.g.resize(d * k, 0.0);
        s.f.resize(d, 0.0);
        s.mtm.resize(k * k, 0.0);
        s.rhs.resize(k, 0.0);
        s.offset.resize(k, 0.0);
        s.start.clear();
        s.start.extend_from_slice(&self.z);
        s.best.clear();
        s.best.extend_from_slice(&self.z);
        let (mut iterations, mut converged) = (0, false);
        // The iterate with the smallest residual `max |F|` so far: a query that does not settle
        // answers with it.
        let mut best = f64::INFINITY;
        let mut last = f64::INFINITY;
        // The anchor `μ_t ‖q − q_start‖²` (off with `anchor = 0`): the start's branch first.
        let decay = self.params.anchor_decay;
        let mut mu = self.params.anchor / decay;
        while iterations < max_iter {
            mu *= decay;
            self.activate();
            iterations += 1;
            s.g.iter_mut().for_each(|v| *v = 0.0);
            if self.params.update == OarbfUpdate::LocalLinear {
                self.output_and_jacobian(free.clone(), &mut s.g);
            } else {
                self.output();
            }
            for row in 0..d {
                s.f[row] = self.out[row] - self.z[row];
            }
            for c in 0..k {
                s.g[(free.start + c) * k + c] -= 1.0;
            }
            let residual = s.f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            last = residual;
            if residual < best {
                best = residual;
                s.best.copy_from_slice(&self.z);
            }
            for (o, row) in s.offset.iter_mut().zip(free.clone()) {
                *o = self.z[row] - s.start[row];
            }
            anchored_step(&s.g, &s.f, &s.offset, mu, EPS, &mut s.mtm, &mut s.rhs);
            let big = s.rhs.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !big.is_finite() {
                break;
            }
            let scale = if big > MAX_STEP { MAX_STEP / big } else { 1.0 };
            for (r, row) in free.clone().enumerate() {
                self.z[row] += scale * s.rhs[r];
            }
            if big * scale < tol {
                converged = true;
                break;
            }
        }
        if !converged {
            self.z.copy_from_slice(&s.best);
            last = best;
        }
        self.newton = s;
        let mut raw = vec![0.0; d];
        self.norm.backward(&self.z, &mut raw);
        Feedback {
            value: raw[free].to_vec(),
            iterations,
            converged,
            residual: last,
        }
    }
}

/// One damped Gauss–Newton step on the anchored residual `‖f‖² + p ‖q − q_start‖²` (docs/design.md
/// §14) into `delta` (`k` values): `(GᵀG + (ε + p) I) δ = −Gᵀf − p (q − q_start)` with the pull
/// `p = μ tr(GᵀG)/k` relative to the curvature, so that scaling the residual and its Jacobian
/// alike leaves the step as it is. `g` is `f.len() × k` row-major, `offset = q − q_start`, `mtm`
/// a `k × k` buffer.
fn anchored_step(g: &[f64], f: &[f64], offset: &[f64], mu: f64, eps: f64, mtm: &mut [f64], delta: &mut [f64]) {
    let k = offset.len();
    let pull = if mu > 0.0 {
        mu * g.iter().map(|v| v * v).sum::<f64>() / k as f64
    } else {
        0.0
    };
    // The normal equations, lower triangle.
    for r in 0..k {
        for c in 0..=r {
            mtm[r * k + c] = g.chunks_exact(k).map(|row| row[r] * row[c]).sum();
        }
        mtm[r * k + r] += eps + pull;
        delta[r] = -g.chunks_exact(k).zip(f).map(|(row, f)| row[r] * f).sum::<f64>();
        if pull > 0.0 {
            delta[r] -= pull * offset[r];
        }
    }
    crate::linalg::cholesky_solve(mtm, delta, k);
}

/// Reusable buffers of a Newton query (sized by the first one).
#[derive(Debug, Clone, Default)]
struct NewtonScratch {
    g: Vec<f64>,
    f: Vec<f64>,
    mtm: Vec<f64>,
    rhs: Vec<f64>,
    offset: Vec<f64>,
    start: Vec<f64>,
    best: Vec<f64>,
}

/// An [`Oarbf`] as saved in `model.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OarbfModel {
    /// Task dimensions.
    pub n: usize,
    /// Joints.
    pub m: usize,
    /// Hyperparameters.
    pub params: OarbfParams,
    /// The normalisation of `[x; q]`.
    pub norm: Normaliser,
    /// Normalised centres, one per neuron.
    pub centers: Vec<Vec<f64>>,
    /// Output weights (normalised), one column per neuron.
    pub weights: Vec<Vec<f64>>,
    /// RLS: the covariance of the output weights, one row per neuron (absent for the gradient
    /// step).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub covariance: Vec<Vec<f64>>,
    /// Local linear outputs: each neuron's `A_i` (`(n+m)²`, row-major).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub slopes: Vec<Vec<f64>>,
    /// Local linear outputs: each neuron's RLS covariance (`(n+m+1)²`, row-major).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub local_covariances: Vec<Vec<f64>>,
    /// Each neuron's usage `Σ w h_i` since it was placed (absent in older files: all 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub usage: Vec<f64>,
    /// The learned-sample count at which each neuron was placed (absent in older files: all 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub born: Vec<u64>,
    /// Samples learned so far.
    #[serde(default)]
    pub seen: u64,
}

impl Oarbf {
    /// The network as plain data, for saving.
    pub fn to_model(&self) -> OarbfModel {
        let d = self.n + self.m;
        OarbfModel {
            n: self.n,
            m: self.m,
            params: self.params,
            norm: self.norm.clone(),
            centers: self.centers.chunks_exact(d).map(<[f64]>::to_vec).collect(),
            weights: self.weights.chunks_exact(d).map(<[f64]>::to_vec).collect(),
            covariance: if self.cov.is_empty() {
                Vec::new()
            } else {
                self.cov.chunks_exact(self.neurons()).map(<[f64]>::to_vec).collect()
            },
            slopes: self.slopes.chunks_exact(d * d).map(<[f64]>::to_vec).collect(),
            local_covariances: self
                .local_cov
                .chunks_exact((d + 1) * (d + 1))
                .map(<[f64]>::to_vec)
                .collect(),
            usage: self.usage.clone(),
            born: self.born.clone(),
            seen: self.seen,
        }
    }

    /// Rebuilds a network from saved data, checking every size and value.
    pub fn from_model(model: &OarbfModel) -> Result<Self, OarbfError> {
        let (n, m) = (model.n, model.m);
        let d = n + m;
        let norm = Normaliser::new(model.norm.lo.clone(), model.norm.hi.clone())?;
        if model.centers.is_empty() || model.centers.len() != model.weights.len() {
            return Err(OarbfError::Shape(format!(
                "{} centres and {} weight columns: expected the same number, at least one",
                model.centers.len(),
                model.weights.len()
            )));
        }
        let mut x0 = vec![0.0; n];
        let mut q0 = vec![0.0; m];
        let mut raw = vec![0.0; d];
        let first = model.centers[0]
            .get(..d)
            .ok_or_else(|| OarbfError::Shape(format!("centre 0 should have {d} values")))?;
        norm.backward(first, &mut raw);
        x0.copy_from_slice(&raw[..n]);
        q0.copy_from_slice(&raw[n..]);
        let mut net = Self::new(model.params, norm, &x0, &q0)?;
        net.centers.clear();
        net.weights.clear();
        net.cov.clear();
        net.usage.clear();
        net.born.clear();
        for (i, (c, w)) in model.centers.iter().zip(&model.weights).enumerate() {
            if c.len() != d || w.len() != d || c.iter().chain(w).any(|v| !v.is_finite()) {
                return Err(OarbfError::Shape(format!(
                    "neuron {i} should have {d} finite centre and weight values"
                )));
            }
            net.push_neuron(c, w);
        }
        if model.params.update == OarbfUpdate::Rls && !model.covariance.is_empty() {
            let h = model.centers.len();
            if model.covariance.len() != h
                || model
                    .covariance
                    .iter()
                    .any(|r| r.len() != h || r.iter().any(|v| !v.is_finite()))
            {
                return Err(OarbfError::Shape(format!(
                    "the covariance should have {h} rows of {h} finite values"
                )));
            }
            net.cov = model.covariance.concat();
        }
        if model.params.update == OarbfUpdate::LocalLinear {
            let h = model.centers.len();
            for (what, rows, len) in [
                ("slopes", &model.slopes, d * d),
                ("local_covariances", &model.local_covariances, (d + 1) * (d + 1)),
            ] {
                if rows.len() != h || rows.iter().any(|r| r.len() != len || r.iter().any(|v| !v.is_finite())) {
                    return Err(OarbfError::Shape(format!(
                        "{what} should have {h} rows of {len} finite values"
                    )));
                }
            }
            net.slopes = model.slopes.concat();
            net.local_cov = model.local_covariances.concat();
        }
        if !model.usage.is_empty() || !model.born.is_empty() {
            let h = model.centers.len();
            if model.usage.len() != h
                || model.born.len() != h
                || model.usage.iter().any(|u| !(u.is_finite() && *u >= 0.0))
                || model.born.iter().any(|&b| b > model.seen)
            {
                return Err(OarbfError::Shape(format!(
                    "usage and born should have {h} values each, usage finite and ≥ 0, born at most seen ({})",
                    model.seen
                )));
            }
            net.usage = model.usage.clone();
            net.born = model.born.clone();
        }
        net.seen = model.seen;
        Ok(net)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, Kinematics, PlanarArm};
    use rand::Rng as _;

    fn norm2r() -> Normaliser {
        let pi = std::f64::consts::PI;
        Normaliser::new(vec![-1.0, -1.0, -pi, -pi], vec![1.0, 1.0, pi, pi]).unwrap()
    }

    fn params(beta_x: f64) -> OarbfParams {
        OarbfParams::paper(0.5, beta_x, NeuronInit::CopyNearest)
    }

    #[test]
    fn normalisation_round_trips() {
        let nm = Normaliser::new(vec![-2.0, 0.0, 10.0], vec![2.0, 1.0, 20.0]).unwrap();
        let v = [0.5, 0.25, 17.0];
        let mut u = [0.0; 3];
        nm.forward(&v, &mut u);
        for (a, b) in u.iter().zip([0.25, -0.5, 0.4]) {
            assert!((a - b).abs() < 1e-12, "{u:?}");
        }
        let mut back = [0.0; 3];
        nm.backward(&u, &mut back);
        for (a, b) in v.iter().zip(&back) {
            assert!((a - b).abs() < 1e-12);
        }
        assert!(Normaliser::new(vec![1.0], vec![1.0]).is_err());
        assert!(Normaliser::new(vec![0.0, 0.0], vec![1.0]).is_err());
    }

    #[test]
    fn starts_at_home_and_activations_sum_to_one() {
        let mut net = Oarbf::new(params(5.0), norm2r(), &[0.3, 0.4], &[0.5, 1.0]).unwrap();
        assert_eq!(net.neurons(), 1);
        assert_eq!(net.beta_q(), 5.0);
        let (x, q) = net.recall(&[0.9, -0.9], &[-2.0, 2.0]);
        // One neuron: the output is its weights, i.e. the home sample.
        assert!((x[0] - 0.3).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12);
        net.add_neuron(&[0.0, 0.5], &[1.0, -1.0]);
        net.add_neuron(&[-0.5, 0.5], &[2.0, 0.5]);
        let h = net.activations(&[0.1, 0.2], &[0.3, 0.4]);
        assert_eq!(h.len(), 3);
        assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(h.iter().all(|v| *v > 0.0));
        // β_q = (n/m) β_x.
        let net7 = Oarbf::new(
            params(5.0),
            Normaliser::new(vec![-1.0; 10], vec![1.0; 10]).unwrap(),
            &[0.0; 3],
            &[0.0; 7],
        )
        .unwrap();
        assert!((net7.beta_q() - 5.0 * 3.0 / 7.0).abs() < 1e-15);
    }

    #[test]
    fn model_round_trips() {
        let (_, mut net, data) = trained_2r();
        let json = serde_json::to_string(&net.to_model()).unwrap();
        let mut back = Oarbf::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
        let (x, up, _) = data[3];
        assert_eq!(net.recall(&x, &up), back.recall(&x, &up));
        let mut bad = net.to_model();
        bad.weights[2].pop();
        assert!(Oarbf::from_model(&bad).unwrap_err().to_string().contains("neuron 2"));
    }

    #[test]
    fn copy_nearest_and_sample_initialisation() {
        let mut net = Oarbf::new(params(5.0), norm2r(), &[0.3, 0.4], &[0.5, 1.0]).unwrap();
        net.add_neuron(&[0.3, 0.41], &[0.5, 1.0]);
        // Copied from the home neuron: the output at the new centre is still the home sample.
        let (x, _) = net.recall(&[0.3, 0.41], &[0.5, 1.0]);
        assert!((x[1] - 0.4).abs() < 1e-12);
        let mut s = Oarbf::new(
            OarbfParams {
                init: NeuronInit::Sample,
                ..params(5.0)
            },
            norm2r(),
            &[0.3, 0.4],
            &[0.5, 1.0],
        )
        .unwrap();
        s.add_neuron(&[-0.7, 0.9], &[-1.0, 2.0]);
        assert_eq!(s.neurons(), 2);
    }

    /// Trains on a 2R arm's two solution branches (elbow up q2 > 0, elbow down q2 < 0) of the same
    /// targets, one neuron per training pair.
    /// A target with its elbow-up and elbow-down postures.
    type TwoSolutions = ([f64; 2], [f64; 2], [f64; 2]);

    fn trained_2r() -> (PlanarArm, Oarbf, Vec<TwoSolutions>) {
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-3.2; 2], vec![3.2; 2]).unwrap(),
        )
        .unwrap();
        // Targets on an arc, both elbow solutions analytically.
        let mut data = Vec::new();
        for i in 0..25 {
            let a = 0.2 + 1.0 * i as f64 / 24.0;
            let r = 0.7;
            let x = [r * a.cos(), r * a.sin()];
            let c2 = (r * r - 0.5) / 0.5;
            let q2 = c2.acos();
            let solve = |q2: f64| {
                let q1 = x[1].atan2(x[0]) - (0.5 * q2.sin()).atan2(0.5 + 0.5 * q2.cos());
                [q1, q2]
            };
            data.push((x, solve(q2), solve(-q2)));
        }
        let (x0, up0, _) = data[12];
        let mut net = Oarbf::new(OarbfParams::paper(0.5, 20.0, NeuronInit::Sample), norm2r(), &x0, &up0).unwrap();
        for (x, up, down) in &data {
            net.add_neuron(x, up);
            net.add_neuron(x, down);
        }
        let mut rng = crate::rng::stream(1, 0, crate::rng::Stream::Targets);
        for _ in 0..20_000 {
            let (x, up, down) = data[rng.random_range(0..data.len())];
            net.learn(&x, if rng.random::<bool>() { &up } else { &down }, 1.0)
                .unwrap();
        }
        (arm, net, data)
    }

    #[test]
    fn a_trained_network_reproduces_its_training_pairs() {
        let (_, mut net, data) = trained_2r();
        let mut worst: f64 = 0.0;
        for (x, up, down) in &data {
            for q in [up, down] {
                let (xh, qh) = net.recall(x, q);
                worst = worst.max(crate::distance(&xh, x)).max(crate::distance(&qh, q) / 6.0);
            }
        }
        assert!(worst < 0.05, "worst reconstruction error {worst}");
    }

    #[test]
    fn feedback_converges_to_the_solution_of_the_start_posture() {
        let (arm, mut net, data) = trained_2r();
        let mut x = [0.0; 2];
        for (target, up, down) in data.iter().skip(2).step_by(3) {
            for (want, sign) in [(up, 1.0), (down, -1.0)] {
                // Start near the branch: the right elbow sign, 0.3 rad off.
                let start = [want[0] + 0.3, want[1] - sign * 0.3];
                let fb = net.inverse(target, &start, 1e-6, 500);
                assert!(fb.converged, "no fixed point from {start:?}");
                assert!(
                    fb.value[1].signum() == sign,
                    "switched branch: {:?} from {start:?}",
                    fb.value
                );
                arm.fk_unchecked(&fb.value, &mut x);
                assert!(crate::distance(&x, target) < 0.03, "reached {x:?} for {target:?}");
            }
        }
        // Forward query: clamp q, iterate x.
        let (target, up, _) = data[10];
        let fb = net.forward(&up, &[0.0, 0.0], 1e-6, 500);
        assert!(
            crate::distance(&fb.value, &target) < 0.03,
            "{:?} vs {target:?}",
            fb.value
        );
    }

    /// A sample `(x, q)` of the 2R arm.
    type Pair = ([f64; 2], [f64; 2]);

    /// A 2R arm (links 0.5 m) and samples of both elbow branches over a 2-D patch of postures.
    fn patch_2r(count: usize) -> (PlanarArm, Vec<Pair>) {
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-3.2; 2], vec![3.2; 2]).unwrap(),
        )
        .unwrap();
        let mut rng = crate::rng::stream(3, 0, crate::rng::Stream::Targets);
        let mut x = [0.0; 2];
        let data = (0..count)
            .map(|i| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let q = [rng.random_range(0.0..1.5), sign * rng.random_range(0.6..2.4)];
                arm.fk_unchecked(&q, &mut x);
                (x, q)
            })
            .collect();
        (arm, data)
    }

    fn grown(params: OarbfParams, data: &[Pair], passes: usize) -> Oarbf {
        let (x0, q0) = data[0];
        let mut net = Oarbf::new(params, norm2r(), &x0, &q0).unwrap();
        for _ in 0..passes {
            for (x, q) in data {
                net.grow(x, q, false);
                net.learn(x, q, 1.0).unwrap();
            }
        }
        net
    }

    fn local(min_activation: f64) -> OarbfParams {
        OarbfParams {
            update: OarbfUpdate::LocalLinear,
            prior: 100.0,
            min_activation: Some(min_activation),
            query: OarbfQuery::Newton,
            ..OarbfParams::paper(0.5, 20.0, NeuronInit::Sample)
        }
    }

    /// Mean task error and the share of queries that kept the start's elbow sign, for targets of
    /// the patch queried from their own solution moved 0.3 rad.
    fn queries(arm: &PlanarArm, net: &mut Oarbf, data: &[Pair], max_iter: usize) -> (f64, f64) {
        let (mut err, mut kept, mut k) = (0.0, 0.0, 0.0);
        let mut x = [0.0; 2];
        for (target, q) in data.iter().step_by(37).take(40) {
            let start = [q[0] + 0.3, q[1] - 0.3 * q[1].signum()];
            let fb = net.inverse(target, &start, 1e-6, max_iter);
            arm.fk_unchecked(&fb.value, &mut x);
            err += crate::distance(&x, target);
            kept += f64::from(u8::from(fb.value[1].signum() == q[1].signum()));
            k += 1.0;
        }
        (err / k, kept / k)
    }

    #[test]
    fn local_linear_outputs_with_newton_queries_beat_constant_outputs_of_the_same_size() {
        let (arm, data) = patch_2r(3000);
        let mut ll = grown(local(0.05), &data, 2);
        let h = ll.neurons();
        assert!((10..200).contains(&h), "{h} neurons");
        // The paper's constant outputs with the same centres, fitted by the gradient step.
        let mut constant = Oarbf::new(
            OarbfParams::paper(0.5, 20.0, NeuronInit::Sample),
            norm2r(),
            &data[0].0,
            &data[0].1,
        )
        .unwrap();
        for c in ll.to_model().centers.iter().skip(1) {
            let mut raw = [0.0; 4];
            ll.norm.backward(c, &mut raw);
            constant.add_neuron(&raw[..2], &raw[2..]);
        }
        for _ in 0..20 {
            for (x, q) in &data {
                constant.learn(x, q, 1.0).unwrap();
            }
        }
        assert_eq!(constant.neurons(), h);
        let (e_ll, kept_ll) = queries(&arm, &mut ll, &data, 50);
        let (e_c, _) = queries(&arm, &mut constant, &data, 200);
        // Measured: 10.5 mm with 14 neurons against 91 mm.
        assert!(e_ll < 0.015, "local linear: {e_ll} m");
        assert!(e_ll < 0.3 * e_c, "local linear {e_ll} m against constant {e_c} m");
        assert!(kept_ll >= 0.95, "branch kept in {kept_ll}");
    }

    #[test]
    fn a_share_of_the_networks_error_in_the_local_fits_lowers_the_query_error() {
        let (arm, data) = patch_2r(3000);
        let mut own = grown(local(0.05), &data, 2);
        let mut shared = grown(
            OarbfParams {
                global_error: 0.3,
                ..local(0.05)
            },
            &data,
            2,
        );
        assert_eq!(own.neurons(), shared.neurons(), "growth does not depend on the error");
        let (e_own, _) = queries(&arm, &mut own, &data, 50);
        let (e_shared, kept) = queries(&arm, &mut shared, &data, 50);
        // Measured: 8.9 mm against 10.5 mm (κ 0.1 / 0.2 / 0.5 / 0.7: 9.9 / 9.4 / 8.2 / 8.5 mm).
        assert!(e_shared < 0.92 * e_own, "queries {e_shared} m against {e_own} m");
        assert!(kept >= 0.95, "branch kept in {kept}");
    }

    #[test]
    fn newton_queries_converge_in_fewer_steps_than_the_fixed_point_iteration() {
        let (arm, data) = patch_2r(3000);
        let mut newton = grown(local(0.05), &data, 2);
        let mut fixed = newton.clone();
        fixed.params.query = OarbfQuery::FixedPoint;
        let (e_newton, _) = queries(&arm, &mut newton, &data, 20);
        let (e_fixed, _) = queries(&arm, &mut fixed, &data, 20);
        assert!(
            e_newton < 0.5 * e_fixed,
            "20 steps: Newton {e_newton} m, fixed point {e_fixed} m"
        );
    }

    #[test]
    fn the_anchors_pull_is_relative_to_the_residuals_curvature() {
        // A residual of 3 rows in 2 free joints, and the same one 10× larger (an arm of another
        // size or normalisation): with the anchor the steps are the same, as without it up to ε.
        let g = [0.5, -0.2, 0.1, 0.8, -0.3, 0.4];
        let f = [0.02, -0.01, 0.03];
        let offset = [0.4, -0.6];
        let step = |scale: f64, mu: f64| {
            let gs: Vec<f64> = g.iter().map(|v| v * scale).collect();
            let fs: Vec<f64> = f.iter().map(|v| v * scale).collect();
            let (mut mtm, mut delta) = ([0.0; 4], [0.0; 2]);
            anchored_step(&gs, &fs, &offset, mu, 0.0, &mut mtm, &mut delta);
            delta
        };
        let (small, large) = (step(1.0, 0.3), step(10.0, 0.3));
        for (a, b) in small.iter().zip(&large) {
            assert!((a - b).abs() < 1e-12, "{small:?} against {large:?}");
        }
        // The anchor does pull: its step moves back towards the start, against the offset.
        let free = step(1.0, 0.0);
        let pull: f64 = small
            .iter()
            .zip(&free)
            .zip(&offset)
            .map(|((a, b), o)| (a - b) * o)
            .sum();
        assert!(pull < -1e-3, "anchored {small:?}, unanchored {free:?}");
    }

    #[test]
    fn the_residual_tells_learned_targets_from_unlearned_ones() {
        let (arm, data) = patch_2r(3000);
        let mut net = grown(local(0.05), &data, 2);
        let mut learned: Vec<f64> = data
            .iter()
            .step_by(37)
            .take(40)
            .map(|(t, q)| {
                net.inverse(t, &[q[0] + 0.3, q[1] - 0.3 * q[1].signum()], 1e-6, 50)
                    .residual
            })
            .collect();
        learned.sort_by(f64::total_cmp);
        // Targets the patch (shoulder 0..1.5 rad) never reached: shoulder 2.6..3 rad.
        let mut x = [0.0; 2];
        let mut unlearned: Vec<f64> = (0..10)
            .map(|i| {
                let q = [2.6 + 0.04 * i as f64, 1.2];
                arm.fk_unchecked(&q, &mut x);
                net.inverse(&x, &data[0].1, 1e-6, 50).residual
            })
            .collect();
        unlearned.sort_by(f64::total_cmp);
        // Measured: learned median 1.0e-4, largest 5.8e-4; unlearned smallest 2.6e-3, median 3.0e-3.
        assert!(learned[20] < 1e-3, "median residual of learned targets {}", learned[20]);
        assert!(
            unlearned[5] > 10.0 * learned[20] && unlearned[0] > 2.0 * learned[39],
            "unlearned {unlearned:?} against learned {learned:?}"
        );
    }

    #[test]
    fn own_growth_adds_a_neuron_only_where_none_is_active_enough() {
        let (_, data) = patch_2r(200);
        let (x0, q0) = data[0];
        let mut net = Oarbf::new(local(0.5), norm2r(), &x0, &q0).unwrap();
        assert!(
            !net.grow(&x0, &q0, true),
            "the home sample is the first neuron's centre"
        );
        let far = data.iter().find(|(_, q)| (q[1] - q0[1]).abs() > 2.0).unwrap();
        assert!(net.grow(&far.0, &far.1, false));
        assert_eq!(net.neurons(), 2);
        // Shared growth follows the LLM's flag alone.
        let mut shared = Oarbf::new(OarbfParams::paper(0.5, 20.0, NeuronInit::Sample), norm2r(), &x0, &q0).unwrap();
        assert!(!shared.grow(&far.0, &far.1, false) && shared.grow(&x0, &q0, true));
        // The size budget stops growth, not learning.
        let budget = OarbfParams {
            max_neurons: Some(5),
            ..local(0.5)
        };
        let unlimited = grown(local(0.5), &data, 1);
        let mut capped = grown(budget, &data, 1);
        assert!(unlimited.neurons() > 5, "{} neurons", unlimited.neurons());
        assert_eq!(capped.neurons(), 5);
        assert!(!capped.grow(&far.0, &far.1, false));
        let before = capped.recall(&far.0, &far.1);
        capped.learn(&far.0, &far.1, 1.0).unwrap();
        assert_ne!(capped.recall(&far.0, &far.1), before);
    }

    #[test]
    fn rls_fits_the_output_weights_faster_than_the_gradient_step() {
        let (_, data) = patch_2r(600);
        let gradient = OarbfParams::paper(0.5, 20.0, NeuronInit::Sample);
        let rls = OarbfParams {
            update: OarbfUpdate::Rls,
            prior: 100.0,
            ..gradient
        };
        let fit = |p: OarbfParams, passes: usize| {
            let (x0, q0) = data[0];
            let mut net = Oarbf::new(p, norm2r(), &x0, &q0).unwrap();
            for (x, q) in data.iter().step_by(20) {
                net.add_neuron(x, q);
            }
            for _ in 0..passes {
                for (x, q) in &data {
                    net.learn(x, q, 1.0).unwrap();
                }
            }
            data.iter()
                .map(|(x, q)| {
                    let (xh, qh) = net.recall(x, q);
                    crate::distance(&xh, x) + crate::distance(&qh, q)
                })
                .sum::<f64>()
                / data.len() as f64
        };
        // Measured: one RLS pass 0.409, one gradient pass 0.459, twenty 0.436.
        let (r1, g1, g20) = (fit(rls, 1), fit(gradient, 1), fit(gradient, 20));
        assert!(
            r1 < g1 && r1 < g20,
            "RLS once {r1}, the gradient step once {g1}, twenty times {g20}"
        );
    }

    #[test]
    fn a_full_budget_recycles_the_least_used_old_neuron() {
        let (_, data) = patch_2r(400);
        let up: Vec<Pair> = data.iter().filter(|(_, q)| q[1] > 0.0).copied().collect();
        let down: Vec<Pair> = data.iter().filter(|(_, q)| q[1] < 0.0).copied().collect();
        // One sample of the other branch, learned once (a neuron exploration placed and left),
        // then the elbow-up half of the patch three times.
        let run = |p: OarbfParams| {
            let (x0, q0) = up[0];
            let mut net = Oarbf::new(p, norm2r(), &x0, &q0).unwrap();
            let (xo, qo) = down[0];
            assert!(net.grow(&xo, &qo, false));
            net.learn(&xo, &qo, 1.0).unwrap();
            for _ in 0..3 {
                for (x, q) in &up {
                    net.grow(x, q, false);
                    net.learn(x, q, 1.0).unwrap();
                }
            }
            net
        };
        let recycling = |budget: usize, recycle: f64, recycle_age: u64| OarbfParams {
            max_neurons: Some(budget),
            recycle,
            recycle_age,
            ..local(0.5)
        };
        let h = run(local(0.5)).neurons();
        assert!(h > 3, "{h} neurons");
        // A sample of the other branch far from the left one: novel to every neuron.
        let (xn, qn) = *down
            .iter()
            .max_by(|a, b| distance_sq(&a.1, &down[0].1).total_cmp(&distance_sq(&b.1, &down[0].1)))
            .unwrap();
        let mut net = run(recycling(h, 5.0, 100));
        assert_eq!(net.neurons(), h, "the budget is full");
        let before = net.to_model();
        assert!(before.usage[1] < 5.0, "the left neuron served {}", before.usage[1]);
        assert!(before
            .usage
            .iter()
            .enumerate()
            .all(|(i, &u)| i == 1 || u > before.usage[1]));
        assert!(net.grow(&xn, &qn, false), "it recycles");
        let after = net.to_model();
        assert_eq!(net.neurons(), h);
        let mut z = vec![0.0; 4];
        norm2r().forward(&[xn[0], xn[1], qn[0], qn[1]], &mut z);
        assert_eq!(after.centers[1], z, "the least used neuron moved to the sample");
        assert_eq!((after.usage[1], after.born[1]), (0.0, after.seen));
        for i in (0..h).filter(|&i| i != 1) {
            assert_eq!(after.centers[i], before.centers[i], "neuron {i} kept");
        }
        // Not without recycling, not when the least used neuron is too young or used too much,
        // and never for a sample a neuron is active enough for.
        for p in [
            recycling(h, 0.0, 100),
            recycling(h, 5.0, 100_000),
            recycling(h, 1e-9, 100),
        ] {
            let mut net = run(p);
            assert!(!net.grow(&xn, &qn, false));
            assert_eq!(net.to_model().centers, run(p).to_model().centers);
        }
        let (xu, qu) = up[5];
        assert!(!run(recycling(h, 5.0, 100)).grow(&xu, &qu, false));
        // A new phase's home at a full budget: it takes a neuron's place, never one more.
        let mut net = run(recycling(h, 5.0, 100));
        assert!(net.add_home(&xn, &qn));
        assert_eq!(net.neurons(), h);
        assert_eq!(
            net.to_model().centers[1],
            z,
            "the home took the least used neuron's place"
        );
        let mut net = run(recycling(h, 0.0, 100));
        assert!(!net.add_home(&xn, &qn));
        assert_eq!(net.neurons(), h, "without recycling the full network keeps its neurons");
        let mut net = run(recycling(h + 1, 0.0, 100));
        assert!(net.add_home(&xn, &qn));
        assert_eq!(net.neurons(), h + 1, "below the budget the home gets a neuron");
    }

    #[test]
    fn local_linear_and_rls_networks_round_trip_through_their_model() {
        let (_, data) = patch_2r(400);
        for p in [
            local(0.2),
            OarbfParams {
                update: OarbfUpdate::Rls,
                prior: 10.0,
                forgetting: 0.999,
                ..OarbfParams::paper(0.5, 20.0, NeuronInit::CopyNearest)
            },
        ] {
            let mut net = grown(p, &data, 1);
            let json = serde_json::to_string(&net.to_model()).unwrap();
            let mut back = Oarbf::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
            let (x, q) = data[7];
            assert_eq!(net.recall(&x, &q), back.recall(&x, &q));
            net.learn(&x, &q, 1.0).unwrap();
            back.learn(&x, &q, 1.0).unwrap();
            assert_eq!(net.to_model(), back.to_model(), "{:?}", p.update);
            let mut bad = net.to_model();
            match p.update {
                OarbfUpdate::LocalLinear => bad.slopes[1].pop(),
                _ => bad.covariance[0].pop(),
            };
            assert!(Oarbf::from_model(&bad).is_err());
            let mut bad = net.to_model();
            bad.usage[0] = f64::NAN;
            assert!(Oarbf::from_model(&bad).is_err());
            let mut bad = net.to_model();
            bad.born[0] = bad.seen + 1;
            assert!(Oarbf::from_model(&bad).is_err());
            // A file written before usage was kept: all neurons start unused.
            let mut old = net.to_model();
            (old.usage, old.born, old.seen) = (Vec::new(), Vec::new(), 0);
            assert_eq!(
                Oarbf::from_model(&old).unwrap().to_model().usage,
                vec![0.0; net.neurons()]
            );
        }
    }

    #[test]
    fn a_followed_centre_leaves_its_neurons_answer_and_fit_unchanged() {
        let (_, data) = patch_2r(300);
        // One neuron (no growth): its answer is its own local model everywhere.
        let p = OarbfParams {
            min_activation: None,
            ..local(0.05)
        };
        let mut fixed = grown(p, &data, 1);
        let mut moved = fixed.clone();
        moved.params.center_rate = 0.5;
        let (x, q) = data[3];
        moved.load(&x, &q);
        moved.activate();
        moved.follow(1.0);
        // Half the way to the sample (rate 0.5, weight 1, the lone neuron's activation 1).
        let before = distance_sq(&fixed.centers, &moved.z);
        let after = distance_sq(&moved.centers, &moved.z);
        assert!(before > 1e-4, "the sample sits on the centre");
        assert!(
            (after - 0.25 * before).abs() < 1e-12 * before,
            "{after} against {before}"
        );
        moved.params.center_rate = 0.0;
        for (x, q) in data.iter().skip(5).step_by(29) {
            let (a, b) = (fixed.recall(x, q), moved.recall(x, q));
            assert!(
                distance_sq(&a.0, &b.0) + distance_sq(&a.1, &b.1) < 1e-20,
                "{a:?} against {b:?}"
            );
        }
        // The covariance moved with the coordinates: the next fits agree too.
        for (x, q) in data.iter().take(20) {
            fixed.learn(x, q, 1.0).unwrap();
            moved.learn(x, q, 1.0).unwrap();
        }
        for (x, q) in data.iter().skip(7).step_by(31) {
            let (a, b) = (fixed.recall(x, q), moved.recall(x, q));
            assert!(
                distance_sq(&a.0, &b.0) + distance_sq(&a.1, &b.1) < 1e-16,
                "{a:?} against {b:?}"
            );
        }
    }

    fn distance_sq(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum()
    }

    #[test]
    fn new_parameters_are_checked() {
        let base = OarbfParams::paper(0.5, 20.0, NeuronInit::Sample);
        for (p, name) in [
            (
                OarbfParams {
                    min_activation: Some(1.0),
                    ..base
                },
                "oarbf.min_activation should be in (0, 1), but is 1",
            ),
            (
                OarbfParams {
                    forgetting: 0.0,
                    ..base
                },
                "oarbf.forgetting should be in (0, 1], but is 0",
            ),
            (
                OarbfParams { prior: -1.0, ..base },
                "oarbf.prior should be finite and > 0, but is -1",
            ),
            (
                OarbfParams { anchor: -0.1, ..base },
                "oarbf.anchor should be finite and ≥ 0, but is -0.1",
            ),
            (
                OarbfParams {
                    anchor_decay: 1.5,
                    ..base
                },
                "oarbf.anchor_decay should be in (0, 1], but is 1.5",
            ),
            (
                OarbfParams {
                    max_neurons: Some(0),
                    ..base
                },
                "oarbf.max_neurons should be at least 1, but is 0",
            ),
            (
                OarbfParams { recycle: -1.0, ..base },
                "oarbf.recycle should be finite and ≥ 0, but is -1",
            ),
            (
                OarbfParams {
                    global_error: 1.5,
                    ..base
                },
                "oarbf.global_error should be in [0, 1], but is 1.5",
            ),
            (
                OarbfParams {
                    center_rate: -0.01,
                    ..base
                },
                "oarbf.center_rate should be in [0, 1], but is -0.01",
            ),
            (
                OarbfParams {
                    center_rate: f64::NAN,
                    ..base
                },
                "oarbf.center_rate should be in [0, 1], but is NaN",
            ),
        ] {
            assert_eq!(p.check().unwrap_err().to_string(), name);
        }
        assert!(base.check().is_ok());
    }
}
