//! The OARBF as plain data, for `model.json` and checkpoints.

use serde::{Deserialize, Serialize};

use super::{Normaliser, Oarbf, OarbfError, OarbfParams};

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
        if net.rules.local {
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
