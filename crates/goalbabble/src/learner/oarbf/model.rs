//! The OARBF as plain data, for `model.json` and checkpoints.

use serde::{Deserialize, Serialize};

use super::{GoalbabbleOarbf, NeuronInit, Normaliser, Oarbf, OarbfError, OarbfParams};

/// An [`Oarbf`] as saved in `model.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OarbfModel {
    /// Task dimensions.
    pub n: usize,
    /// Joints.
    pub m: usize,
    /// Which network (files written before the network was named by its kind, which spelled out
    /// its rules field by field, are read as the network those rules are).
    #[serde(deserialize_with = "params_or_rules")]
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

/// The OARBF's settings as files wrote them field by field: the rules of one of the two networks.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Spelled {
    eta: f64,
    beta_x: f64,
    #[serde(default)]
    beta_q: Option<f64>,
    init: NeuronInit,
    #[serde(default)]
    min_activation: Option<f64>,
    #[serde(default)]
    update: Option<String>,
    #[serde(default)]
    prior: Option<f64>,
    #[serde(default)]
    forgetting: Option<f64>,
    #[serde(default)]
    query: Option<String>,
    #[serde(default)]
    anchor: Option<f64>,
    #[serde(default)]
    anchor_decay: Option<f64>,
    #[serde(default)]
    center_rate: Option<f64>,
    #[serde(default)]
    max_neurons: Option<usize>,
    #[serde(default)]
    recycle: Option<f64>,
    #[serde(default)]
    recycle_age: Option<u64>,
    #[serde(default)]
    global_error: Option<f64>,
}

impl Spelled {
    /// The network these rules are, if they are one of the two.
    fn network(&self) -> Option<OarbfParams> {
        let unset = self.beta_q.is_none()
            && self.forgetting.is_none_or(|f| f == 1.0)
            && self.anchor.is_none_or(|a| a == 0.0)
            && self.anchor_decay.is_none_or(|d| d == 0.9)
            && self.recycle_age.is_none_or(|a| a == GoalbabbleOarbf::RECYCLE_AGE);
        let paper = unset
            && self.update.as_deref().is_none_or(|u| u == "gradient")
            && self.query.as_deref().is_none_or(|q| q == "fixed_point")
            && self.min_activation.is_none()
            && self.prior.is_none_or(|p| p == 1.0)
            && self.center_rate.is_none_or(|c| c == 0.0)
            && self.max_neurons.is_none()
            && self.recycle.is_none_or(|r| r == 0.0)
            && self.global_error.is_none_or(|g| g == 0.0);
        let goalbabble = unset
            && self.update.as_deref() == Some("local_linear")
            && self.query.as_deref() == Some("newton")
            && self.beta_x == GoalbabbleOarbf::BETA_X
            && self.min_activation == Some(GoalbabbleOarbf::MIN_ACTIVATION)
            && self.prior == Some(GoalbabbleOarbf::PRIOR)
            && self.center_rate == Some(GoalbabbleOarbf::CENTER_RATE)
            && self.recycle == Some(GoalbabbleOarbf::RECYCLE)
            && self.global_error == Some(GoalbabbleOarbf::GLOBAL_ERROR);
        if paper {
            Some(OarbfParams::paper(self.eta, self.beta_x, self.init))
        } else if goalbabble {
            Some(OarbfParams::goalbabble(self.max_neurons))
        } else {
            None
        }
    }
}

/// Reads [`OarbfParams`], or the rules of one of its networks spelled out field by field.
pub(crate) fn params_or_rules<'de, D: serde::Deserializer<'de>>(d: D) -> Result<OarbfParams, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Named(OarbfParams),
        Spelled(Box<Spelled>),
    }
    match Either::deserialize(d)? {
        Either::Named(p) => Ok(p),
        Either::Spelled(s) => s.network().ok_or_else(|| {
            serde::de::Error::custom(format!(
                "the OARBF's settings are neither the paper's network nor goalbabble's ({s:?}); this build learns only those two"
            ))
        }),
    }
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
