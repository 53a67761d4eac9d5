//! Structured exploratory noise `E_t(x) = A_t x + b_t` (docs/design.md §4): entries start i.i.d.
//! `N(0, σ²)` and drift after every sample by `A ← ν (A + N(0, σ_Δ²))`, `b ← ν (b + N(0, σ_Δ²))`
//! with `ν = sqrt(σ² / (σ² + σ_Δ²))`, which keeps each entry's variance at `σ²`.

use rand::Rng as _;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::rng::Rng;

/// The time-correlated perturbation added to the inverse estimate's output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExploratoryNoise {
    m: usize,
    n: usize,
    sigma: f64,
    sigma_delta: f64,
    /// `A_t`, column-major `m × n`.
    a: Vec<f64>,
    /// `b_t`.
    b: Vec<f64>,
}

impl ExploratoryNoise {
    /// Whether this (saved) noise is for `m` joints and `n` task dimensions with `σ` and `σ_Δ`, with
    /// matching, finite matrices.
    pub fn fits(&self, m: usize, n: usize, sigma: f64, sigma_delta: f64) -> bool {
        self.m == m
            && self.n == n
            && self.sigma == sigma
            && self.sigma_delta == sigma_delta
            && self.a.len() == m * n
            && self.b.len() == m
            && self.a.iter().chain(&self.b).all(|v| v.is_finite())
    }

    /// Fresh noise for `m` joints and `n` task dimensions, entries drawn from `N(0, σ²)`.
    /// `sigma` and `sigma_delta` must be finite and ≥ 0 (the caller's checked config ensures it).
    pub fn new(m: usize, n: usize, sigma: f64, sigma_delta: f64, rng: &mut Rng) -> Self {
        let mut draw =
            |k: usize| -> Vec<f64> { (0..k).map(|_| sigma * rng.sample::<f64, _>(StandardNormal)).collect() };
        let a = draw(m * n);
        let b = draw(m);
        Self {
            m,
            n,
            sigma,
            sigma_delta,
            a,
            b,
        }
    }

    /// `ν = sqrt(σ² / (σ² + σ_Δ²))` (1 when both are zero).
    pub fn nu(&self) -> f64 {
        let s2 = self.sigma * self.sigma;
        let total = s2 + self.sigma_delta * self.sigma_delta;
        if total > 0.0 {
            (s2 / total).sqrt()
        } else {
            1.0
        }
    }

    /// Adds `E_t(x) = A_t x + b_t` to `q`.
    pub fn apply(&self, x: &[f64], q: &mut [f64]) {
        self.apply_scaled(x, 1.0, 1.0, &[], q);
    }

    /// Adds `f · D E_t(x · inv_scale)` to `q`: the noise of an arm whose task space is measured in
    /// units of `1 / inv_scale` metres (docs/design.md §11), scaled by the factor `f` and joint
    /// `i`'s entry by `joint[i]` (`D = diag(joint)`; empty: every joint 1, docs/design.md §12).
    pub fn apply_scaled(&self, x: &[f64], inv_scale: f64, f: f64, joint: &[f64], q: &mut [f64]) {
        for (i, qi) in q.iter_mut().enumerate().take(self.m) {
            let mut v = self.b[i];
            for (j, xj) in x.iter().enumerate().take(self.n) {
                v += self.a[j * self.m + i] * (xj * inv_scale);
            }
            *qi += f * joint.get(i).copied().unwrap_or(1.0) * v;
        }
    }

    /// One step of the variance-preserving random walk.
    pub fn advance(&mut self, rng: &mut Rng) {
        if self.sigma_delta == 0.0 {
            return;
        }
        let nu = self.nu();
        let sd = self.sigma_delta;
        for v in self.a.iter_mut().chain(self.b.iter_mut()) {
            *v = nu * (*v + sd * rng.sample::<f64, _>(StandardNormal));
        }
    }

    /// The current `A_t` (column-major `m × n`) and `b_t`.
    pub fn state(&self) -> (&[f64], &[f64]) {
        (&self.a, &self.b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    #[test]
    fn random_walk_keeps_each_entry_variance_at_sigma_squared() {
        let (sigma, sd) = (0.1, 0.05);
        let mut rng = stream(7, 0, Stream::Noise);
        // 400 independent noises of 3×2 + 3 entries each, 50 steps apart: the variance must stay
        // σ² = 0.01 after the walk (a stationary process), not grow to σ² + 50 σ_Δ² = 0.135.
        let mut values = Vec::new();
        for _ in 0..400 {
            let mut noise = ExploratoryNoise::new(3, 2, sigma, sd, &mut rng);
            for _ in 0..50 {
                noise.advance(&mut rng);
            }
            let (a, b) = noise.state();
            values.extend_from_slice(a);
            values.extend_from_slice(b);
        }
        let k = values.len() as f64;
        let mean = values.iter().sum::<f64>() / k;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0);
        // 3600 samples: the standard error of the variance is σ² sqrt(2/k) ≈ 2.4 % of σ².
        assert!((var - sigma * sigma).abs() < 0.1 * sigma * sigma, "variance {var}");
        assert!(mean.abs() < 0.01, "mean {mean}");
    }

    #[test]
    fn consecutive_noise_is_correlated_by_nu() {
        let mut rng = stream(8, 0, Stream::Noise);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for _ in 0..3000 {
            let mut noise = ExploratoryNoise::new(1, 1, 1.0, 0.5, &mut rng);
            let before = noise.state().1[0];
            noise.advance(&mut rng);
            let after = noise.state().1[0];
            sxy += before * after;
            sxx += before * before;
        }
        let nu = (1.0f64 / 1.25).sqrt();
        assert!((sxy / sxx - nu).abs() < 0.03, "correlation {} vs ν {nu}", sxy / sxx);
    }

    #[test]
    fn apply_adds_a_x_plus_b() {
        let mut rng = stream(9, 0, Stream::Noise);
        let noise = ExploratoryNoise::new(2, 2, 1.0, 0.0, &mut rng);
        let (a, b) = noise.state();
        let x = [0.3, -0.7];
        let mut q = [1.0, 2.0];
        noise.apply(&x, &mut q);
        assert!((q[0] - (1.0 + a[0] * x[0] + a[2] * x[1] + b[0])).abs() < 1e-15);
        assert!((q[1] - (2.0 + a[1] * x[0] + a[3] * x[1] + b[1])).abs() < 1e-15);
    }

    #[test]
    fn joint_factors_scale_each_joint_s_noise_and_none_leaves_it_whole() {
        let mut rng = stream(10, 0, Stream::Noise);
        let noise = ExploratoryNoise::new(3, 2, 1.0, 0.0, &mut rng);
        let x = [0.4, 0.2];
        let mut whole = [0.0; 3];
        noise.apply_scaled(&x, 0.5, 0.8, &[], &mut whole);
        let mut damped = [0.0; 3];
        noise.apply_scaled(&x, 0.5, 0.8, &[1.0, 0.1, 0.0], &mut damped);
        assert!(whole.iter().all(|v| v.abs() > 1e-3), "{whole:?}");
        assert_eq!(damped[0], whole[0]);
        assert!((damped[1] - 0.1 * whole[1]).abs() < 1e-15, "{damped:?} {whole:?}");
        assert_eq!(damped[2], 0.0);
    }
}
