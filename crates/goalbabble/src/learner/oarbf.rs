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
}

impl OarbfParams {
    /// Checks `η`, `β_x` and `β_q` (when given): finite and > 0.
    pub fn check(&self) -> Result<(), OarbfError> {
        for (name, value) in [
            ("eta", Some(self.eta)),
            ("beta_x", Some(self.beta_x)),
            ("beta_q", self.beta_q),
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
    z: Vec<f64>,
    out: Vec<f64>,
    h: Vec<f64>,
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
            z: vec![0.0; n + m],
            out: vec![0.0; n + m],
            h: Vec::new(),
        };
        net.load(x_home, q_home);
        let c = net.z.clone();
        net.centers.extend_from_slice(&c);
        net.weights.extend_from_slice(&c);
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
        for (w, h) in self.weights.chunks_exact(d).zip(&self.h) {
            for (o, wk) in self.out.iter_mut().zip(w) {
                *o += h * wk;
            }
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

    /// One weighted gradient step on sample `(x, q, w)` (eq. 8): `W_out += η w (z − ẑ) hᵀ`. A
    /// network whose output has diverged (an error of more than [`crate::learner::llm::DIVERGED`]
    /// in normalised units, or not finite) learns nothing and gives [`OarbfError::Diverged`].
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
        let rate = self.params.eta * w;
        for (wi, h) in self.weights.chunks_exact_mut(d).zip(&self.h) {
            let a = rate * h;
            for ((wk, z), o) in wi.iter_mut().zip(&self.z).zip(&self.out) {
                *wk += a * (z - o);
            }
        }
        Ok(())
    }

    /// Adds a neuron centred on the sample `(x, q)`, its output weights copied from the closest
    /// neuron (or set to the sample, per [`NeuronInit`]).
    pub fn add_neuron(&mut self, x: &[f64], q: &[f64]) {
        self.load(x, q);
        let d = self.n + self.m;
        let init: Vec<f64> = match self.params.init {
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
        self.centers.extend_from_slice(&z);
        self.weights.extend_from_slice(&init);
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
        let mut iterations = 0;
        let mut converged = false;
        while iterations < max_iter {
            self.activate();
            self.output();
            iterations += 1;
            let mut step: f64 = 0.0;
            for k in free.clone() {
                step = step.max((self.out[k] - self.z[k]).abs());
                self.z[k] = self.out[k];
            }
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
        }
    }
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
        for (i, (c, w)) in model.centers.iter().zip(&model.weights).enumerate() {
            if c.len() != d || w.len() != d || c.iter().chain(w).any(|v| !v.is_finite()) {
                return Err(OarbfError::Shape(format!(
                    "neuron {i} should have {d} finite centre and weight values"
                )));
            }
            net.centers.extend_from_slice(c);
            net.weights.extend_from_slice(w);
        }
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
        OarbfParams {
            eta: 0.5,
            beta_x,
            beta_q: None,
            init: NeuronInit::CopyNearest,
        }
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
        let mut net = Oarbf::new(
            OarbfParams {
                eta: 0.5,
                beta_x: 20.0,
                beta_q: None,
                init: NeuronInit::Sample,
            },
            norm2r(),
            &x0,
            &up0,
        )
        .unwrap();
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
}
