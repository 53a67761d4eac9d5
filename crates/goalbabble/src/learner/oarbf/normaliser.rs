//! The normalisation of the OARBF's `z = [x; q]` to [−1, 1] per coordinate (docs/design.md §6).

use serde::{Deserialize, Serialize};

use super::OarbfError;
use crate::body::JointLimits;

/// Affine map of each coordinate from `[lo, hi]` to `[−1, 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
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
