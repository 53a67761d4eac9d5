//! Output-feedback queries of the OARBF (Fig. 2b): the paper's fixed-point iteration and
//! goalbabble's damped Gauss–Newton steps (docs/design.md §14).

use super::Oarbf;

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

impl Oarbf {
    /// Inverse query by output feedback: clamps `x*`, starts at `q_start` and iterates
    /// `q ← [ẑ(x*, q)]_q` until a step moves less than `tol` (normalised units, max norm) or after
    /// `max_iter` iterations (with goalbabble's network: damped Gauss–Newton steps on the
    /// association's residual). `s` holds the query's buffers: one per thread, reused, and the
    /// query allocates nothing but its answer.
    pub fn inverse(
        &self,
        x_target: &[f64],
        q_start: &[f64],
        tol: f64,
        max_iter: usize,
        s: &mut OarbfScratch,
    ) -> Feedback {
        self.iterate(s, x_target, q_start, true, tol, max_iter)
    }

    /// Forward query by output feedback: clamps `q` and iterates `x ← [ẑ(x, q)]_x` from `x_start`.
    pub fn forward(&self, q: &[f64], x_start: &[f64], tol: f64, max_iter: usize, s: &mut OarbfScratch) -> Feedback {
        self.iterate(s, x_start, q, false, tol, max_iter)
    }

    fn iterate(
        &self,
        s: &mut OarbfScratch,
        x: &[f64],
        q: &[f64],
        inverse: bool,
        tol: f64,
        max_iter: usize,
    ) -> Feedback {
        let n = self.n;
        self.load(s, x, q);
        let free = if inverse { n..n + self.m } else { 0..n };
        if self.rules.newton {
            return self.newton(s, free, tol, max_iter);
        }
        let mut iterations = 0;
        let mut converged = false;
        let mut residual = f64::INFINITY;
        if !self.rules.local {
            self.clamped_distances(s, inverse);
        }
        while iterations < max_iter {
            if self.rules.local {
                self.activate(s);
                self.output(s);
            } else {
                self.activate_clamped(s, inverse);
                self.output_free(s, free.clone());
            }
            iterations += 1;
            let mut step: f64 = 0.0;
            for k in free.clone() {
                step = step.max((s.out[k] - s.z[k]).abs());
                s.z[k] = s.out[k];
            }
            residual = step;
            if step < tol {
                converged = true;
                break;
            }
        }
        let mut raw = vec![0.0; n + self.m];
        self.norm.backward(&s.z, &mut raw);
        let value = raw[free].to_vec();
        Feedback {
            value,
            iterations,
            converged,
            residual,
        }
    }

    /// Each neuron's weighted squared distance in the clamped coordinates (`x` for an inverse
    /// query, `q` for a forward one), which stay as loaded through the fixed-point iteration.
    fn clamped_distances(&self, s: &mut OarbfScratch, inverse: bool) {
        let (n, d) = (self.n, self.n + self.m);
        s.clamped.clear();
        for c in self.centers.chunks_exact(d) {
            let (cx, cq) = c.split_at(n);
            let (zx, zq) = s.z.split_at(n);
            s.clamped.push(if inverse {
                self.rules.beta_x * squared(zx, cx)
            } else {
                self.beta_q * squared(zq, cq)
            });
        }
    }

    /// [`Oarbf::activate`] with the clamped coordinates' part of every distance taken from
    /// [`Oarbf::clamped_distances`]: the same sums in the same order, so the same `h`.
    fn activate_clamped(&self, s: &mut OarbfScratch, inverse: bool) {
        let (n, d) = (self.n, self.n + self.m);
        s.h.clear();
        let mut lowest = f64::INFINITY;
        for (c, &part) in self.centers.chunks_exact(d).zip(&s.clamped) {
            let (cx, cq) = c.split_at(n);
            let (zx, zq) = s.z.split_at(n);
            let e = if inverse {
                part + self.beta_q * squared(zq, cq)
            } else {
                self.rules.beta_x * squared(zx, cx) + part
            };
            lowest = lowest.min(e);
            s.h.push(e);
        }
        normalise(s, lowest);
    }

    /// The paper's output `ẑ = W_out h` (eq. 10) in the coordinates `free` only: the others are
    /// clamped and not read.
    fn output_free(&self, s: &mut OarbfScratch, free: std::ops::Range<usize>) {
        let d = self.n + self.m;
        for k in free.clone() {
            s.out[k] = 0.0;
        }
        for (w, h) in self.weights.chunks_exact(d).zip(&s.h) {
            for (o, wk) in s.out[free.clone()].iter_mut().zip(&w[free.clone()]) {
                *o += h * wk;
            }
        }
    }

    /// goalbabble's Gauss–Newton query from the loaded `z`, the coordinates `free` unclamped.
    /// Allocation-free but for the answer, once a query has sized the scratch.
    fn newton(&self, sc: &mut OarbfScratch, free: std::ops::Range<usize>, tol: f64, max_iter: usize) -> Feedback {
        // Chosen on seed 2001 of planar10-agb-paper: 1e-2 lost accuracy (13.6 against 10.0 mm), 1e-1
        // most of it; a step cap of 0.02 slowed the queries for no gain (CHANGELOG.md, "Measurements up to 0.2.0").
        const EPS: f64 = 1e-3;
        const MAX_STEP: f64 = 0.1;
        let d = self.n + self.m;
        let k = free.len();
        let mut s = std::mem::take(&mut sc.newton);
        // `g` (d × k, row-major): the residual's Jacobian `∂(ẑ(z) − z)/∂z_free` of the whole
        // association, clamped coordinates included; `f` the residual `ẑ(z) − z`.
        s.g.resize(d * k, 0.0);
        s.f.resize(d, 0.0);
        s.mtm.resize(k * k, 0.0);
        s.rhs.resize(k, 0.0);
        s.best.clear();
        s.best.extend_from_slice(&sc.z);
        let (mut iterations, mut converged) = (0, false);
        // The iterate with the smallest residual `max |F|` so far: a query that does not settle
        // answers with it.
        let mut best = f64::INFINITY;
        let mut last = f64::INFINITY;
        while iterations < max_iter {
            self.activate(sc);
            iterations += 1;
            s.g.iter_mut().for_each(|v| *v = 0.0);
            if self.rules.local {
                self.output_and_jacobian(sc, free.clone(), &mut s.g);
            } else {
                self.output(sc);
            }
            for row in 0..d {
                s.f[row] = sc.out[row] - sc.z[row];
            }
            for c in 0..k {
                s.g[(free.start + c) * k + c] -= 1.0;
            }
            let residual = s.f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            last = residual;
            if residual < best {
                best = residual;
                s.best.copy_from_slice(&sc.z);
            }
            damped_step(&s.g, &s.f, EPS, &mut s.mtm, &mut s.rhs);
            let big = s.rhs.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if !big.is_finite() {
                break;
            }
            let scale = if big > MAX_STEP { MAX_STEP / big } else { 1.0 };
            for (r, row) in free.clone().enumerate() {
                sc.z[row] += scale * s.rhs[r];
            }
            if big * scale < tol {
                converged = true;
                break;
            }
        }
        if !converged {
            sc.z.copy_from_slice(&s.best);
            last = best;
        }
        sc.newton = s;
        let mut raw = vec![0.0; d];
        self.norm.backward(&sc.z, &mut raw);
        Feedback {
            value: raw[free].to_vec(),
            iterations,
            converged,
            residual: last,
        }
    }
}

/// One damped Gauss–Newton step on the residual `‖f‖²` (docs/design.md §14) into `delta` (`k`
/// values): `(GᵀG + ε I) δ = −Gᵀf`. `g` is `f.len() × k` row-major, `mtm` a `k × k` buffer.
fn damped_step(g: &[f64], f: &[f64], eps: f64, mtm: &mut [f64], delta: &mut [f64]) {
    let k = delta.len();
    // The normal equations, lower triangle.
    for r in 0..k {
        for c in 0..=r {
            mtm[r * k + c] = g.chunks_exact(k).map(|row| row[r] * row[c]).sum();
        }
        mtm[r * k + r] += eps;
        delta[r] = -g.chunks_exact(k).zip(f).map(|(row, f)| row[r] * f).sum::<f64>();
    }
    crate::linalg::cholesky_solve(mtm, delta, k);
}

/// Reusable buffers of the OARBF's queries (and of its learning steps, which keep their own): the
/// normalised iterate `z = [x; q]`, the output `ẑ`, the activations `h`, the local input and the
/// Newton step's matrices. Sized by its first use; one per thread, like the LLM's `LlmScratch`.
#[derive(Debug, Clone, Default)]
pub struct OarbfScratch {
    pub(super) z: Vec<f64>,
    pub(super) out: Vec<f64>,
    pub(super) h: Vec<f64>,
    /// The local input `[1; z − c]`.
    pub(super) u: Vec<f64>,
    /// `min_i β‖z − c_i‖²` of the last activation.
    pub(super) lowest: f64,
    /// Each neuron's part of that distance in a query's clamped coordinates.
    pub(super) clamped: Vec<f64>,
    newton: NewtonScratch,
}

impl OarbfScratch {
    /// Sizes the buffers for a network of `d = n + m` coordinates.
    pub(super) fn fit(&mut self, d: usize) {
        if self.z.len() != d {
            self.z.resize(d, 0.0);
            self.out.resize(d, 0.0);
            self.u.resize(d + 1, 0.0);
        }
    }
}

/// `‖a − b‖²`, summed in order.
pub(super) fn squared(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum::<f64>()
}

/// The activations from the weighted squared distances in the scratch's `h`, whose least is
/// `lowest`: `h_i = exp(−(e_i − lowest)) / Σ_j exp(−(e_j − lowest))` (eq. 9).
pub(super) fn normalise(s: &mut OarbfScratch, lowest: f64) {
    s.lowest = lowest;
    let mut total = 0.0;
    for v in s.h.iter_mut() {
        *v = (-(*v - lowest)).exp();
        total += *v;
    }
    s.h.iter_mut().for_each(|v| *v /= total);
}

/// Reusable buffers of a Newton query (sized by the first one).
#[derive(Debug, Clone, Default)]
struct NewtonScratch {
    g: Vec<f64>,
    f: Vec<f64>,
    mtm: Vec<f64>,
    rhs: Vec<f64>,
    best: Vec<f64>,
}
