//! goalbabble's OARBF outputs: local linear models `b_i + A_i (z − c_i)`, each fitted by its own
//! weighted RLS, and centres that follow the samples (docs/design.md §14).

use super::{Oarbf, OarbfScratch};

/// Activations below this are skipped by the local linear outputs and their update.
pub(super) const TINY: f64 = 1e-9;

/// A local fit's RLS covariance update `P = P − k (Pu)(Pu)ᵀ` for the square row-major `p` and
/// `pu = P u`, then `P` scaled down so that no diagonal entry exceeds `prior` (no wind-up in
/// directions the samples do not excite). Allocation-free.
fn downdate(p: &mut [f64], pu: &[f64], k: f64, prior: f64) {
    let dim = pu.len();
    let mut top: f64 = 0.0;
    for (r, row) in p.chunks_exact_mut(dim).enumerate() {
        let ur = k * pu[r];
        for (pv, uc) in row.iter_mut().zip(pu) {
            *pv -= ur * uc;
        }
        top = top.max(row[r]);
    }
    if top > prior {
        let f = prior / top;
        p.iter_mut().for_each(|v| *v *= f);
    }
}

impl Oarbf {
    /// For local linear outputs: [`Oarbf::output`] and, added into `g` (`d × free.len()`,
    /// row-major), `Σ_i h_i A_i[:, free]`, the output's Jacobian in the free coordinates with the
    /// activations held fixed (docs/design.md §14), in one pass over the neurons (`free` empty:
    /// the output only).
    pub(super) fn output_and_jacobian(&self, s: &mut OarbfScratch, free: std::ops::Range<usize>, g: &mut [f64]) {
        let d = self.n + self.m;
        let k = free.len();
        let OarbfScratch { z, out, h, u, .. } = s;
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, h) in h.iter().enumerate() {
            if *h < TINY {
                continue;
            }
            let c = &self.centers[i * d..(i + 1) * d];
            let b = &self.weights[i * d..(i + 1) * d];
            let a = &self.slopes[i * d * d..(i + 1) * d * d];
            // `z − c_i` once per neuron (the local input, as `local_step`'s `u[1..]`).
            for ((u, z), c) in u[1..].iter_mut().zip(z.iter()).zip(c) {
                *u = z - c;
            }
            for (r, ((o, row), bk)) in out.iter_mut().zip(a.chunks_exact(d)).zip(b).enumerate() {
                let lin: f64 = row.iter().zip(&u[1..]).map(|(a, u)| a * u).sum();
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
    /// `output`: input `u = [1; z − c_i]`, target `z`, weight `a = w h_i`; each
    /// model's error is `(1 − κ)(z − ŷ_i) + κ (z − ẑ)` ([`OarbfParams::global_error`]), its own
    /// prediction `ŷ_i`'s and the blend `ẑ`'s. Allocation-free.
    pub(super) fn local_step(&mut self, s: &mut OarbfScratch, w: f64) {
        let d = self.n + self.m;
        let du = d + 1;
        let kappa = self.rules.global_error;
        let OarbfScratch { z, out, h, u, .. } = s;
        for (i, hi) in h.iter().enumerate() {
            let a = w * hi;
            if a < TINY {
                continue;
            }
            u[0] = 1.0;
            for k in 0..d {
                u[k + 1] = z[k] - self.centers[i * d + k];
            }
            let p = &mut self.local_cov[i * du * du..(i + 1) * du * du];
            self.ph.clear();
            for r in 0..du {
                self.ph
                    .push(p[r * du..(r + 1) * du].iter().zip(u.iter()).map(|(p, u)| p * u).sum());
            }
            let s: f64 = self.ph.iter().zip(u.iter()).map(|(v, u)| v * u).sum();
            let g = a / (1.0 + a * s);
            let b = &mut self.weights[i * d..(i + 1) * d];
            let sl = &mut self.slopes[i * d * d..(i + 1) * d * d];
            for k in 0..d {
                let row = &mut sl[k * d..(k + 1) * d];
                let pred = b[k] + row.iter().zip(&u[1..]).map(|(r, u)| r * u).sum::<f64>();
                let e = z[k] - pred + kappa * (pred - out[k]);
                b[k] += g * self.ph[0] * e;
                for (r, v) in row.iter_mut().zip(&self.ph[1..]) {
                    *r += g * v * e;
                }
            }
            downdate(p, &self.ph, g, self.rules.prior);
        }
    }

    /// Moves every active neuron's centre towards the loaded sample `z` by
    /// `Δ = min(1, ρ w h_i) (z − c_i)` ([`OarbfParams::center_rate`]). A local linear neuron's model
    /// `b + A (z − c)` is re-expanded around `c + Δ` (`b += A Δ`) and its RLS covariance moved to
    /// the new coordinates `u' = [1; z − c − Δ]` (`P ← S P Sᵀ`, `S = [[1, Δᵀ], [0, I]]`), so the
    /// neuron's own answer and its next fit are those it would have had (docs/design.md §14).
    /// Allocation-free.
    pub(super) fn follow(&mut self, s: &mut OarbfScratch, w: f64) {
        let d = self.n + self.m;
        let du = d + 1;
        let local = self.rules.local;
        let OarbfScratch { z, h, u, .. } = s;
        for (i, hi) in h.iter().enumerate() {
            if w * hi < TINY {
                continue;
            }
            let f = (self.rules.center_rate * w * hi).min(1.0);
            // `Δ` into `u[1..]` (free after the output update).
            let c = &mut self.centers[i * d..(i + 1) * d];
            for ((u, c), z) in u[1..].iter_mut().zip(c.iter_mut()).zip(z.iter()) {
                *u = f * (z - *c);
                *c += *u;
            }
            if !local {
                continue;
            }
            let delta = &u[1..];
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

    /// Neuron `i`'s local linear model as a new neuron's: `A_i = 0`, the RLS covariance `prior · I`.
    pub(super) fn reset_local(&mut self, i: usize) {
        let d = self.n + self.m;
        let du = d + 1;
        self.slopes[i * d * d..(i + 1) * d * d].fill(0.0);
        let prior = self.rules.prior;
        for (k, v) in self.local_cov[i * du * du..(i + 1) * du * du].iter_mut().enumerate() {
            *v = if k % (du + 1) == 0 { prior } else { 0.0 };
        }
    }
}
