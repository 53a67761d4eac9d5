//! The LLM as plain data ([`LlmModel`]), for `model.json` and checkpoints.

use serde::{Deserialize, Serialize};

use super::{check_vec, Llm, LlmError, LlmFit, LlmParams};
use crate::learner::grid::Grid;

impl Llm {
    /// The model as plain data, for saving.
    pub fn to_model(&self) -> LlmModel {
        let (m, n) = (self.m, self.n);
        let k = self.prototypes();
        let maps = (0..k)
            .map(|p| {
                let w = self.map(p);
                // Row-major in the file: W[r][c].
                (0..m).flat_map(|r| (0..n).map(move |c| w[c * m + r])).collect()
            })
            .collect();
        LlmModel {
            format: LlmModel::FORMAT.into(),
            version: LlmModel::VERSION,
            n,
            m,
            params: self.params,
            centers: self.centers.chunks_exact(n).map(<[f64]>::to_vec).collect(),
            offsets: self.offsets.chunks_exact(m).map(<[f64]>::to_vec).collect(),
            maps,
            covs: self.covs.chunks_exact((n + 1) * (n + 1)).map(<[f64]>::to_vec).collect(),
            seen: self.seen.clone(),
            learned: self.learned,
        }
    }

    /// Rebuilds an LLM from saved data, checking every size and value.
    pub fn from_model(model: &LlmModel) -> Result<Self, LlmError> {
        if model.format != LlmModel::FORMAT {
            return Err(LlmError::Format(format!(
                "format is {:?}, expected {:?}",
                model.format,
                LlmModel::FORMAT
            )));
        }
        if model.version != LlmModel::VERSION {
            return Err(LlmError::Format(format!(
                "version {} is not supported (this build reads version {})",
                model.version,
                LlmModel::VERSION
            )));
        }
        let (m, n) = (model.m, model.n);
        if model.centers.is_empty()
            || model.centers.len() != model.offsets.len()
            || model.centers.len() != model.maps.len()
        {
            return Err(LlmError::Format(format!(
                "{} centres, {} offsets and {} maps: expected the same number, at least one",
                model.centers.len(),
                model.offsets.len(),
                model.maps.len()
            )));
        }
        let mut llm = Self::new(model.params, &model.centers[0], &model.offsets[0])?;
        if llm.n != n || llm.m != m {
            return Err(LlmError::Format(format!(
                "declared n = {n}, m = {m}, but the first prototype has n = {}, m = {}",
                llm.n, llm.m
            )));
        }
        llm.centers.clear();
        llm.offsets.clear();
        llm.maps.clear();
        llm.covs.clear();
        llm.seen.clear();
        llm.grid = Grid::new(n, model.params.query_radius());
        // The resolution first: the prototypes' priors are those of the radius now.
        llm.set_learned(model.learned);
        for ((c, o), w) in model.centers.iter().zip(&model.offsets).zip(&model.maps) {
            check_vec("model centre", c, n)?;
            check_vec("model offset", o, m)?;
            check_vec("model map", w, m * n)?;
            let col: Vec<f64> = (0..n).flat_map(|c| (0..m).map(move |r| w[r * n + c])).collect();
            llm.push(c, o, &col);
        }
        // The annealed step's seen weights; a model saved without them starts afresh.
        if model.params.fit == LlmFit::Annealed && !model.seen.is_empty() {
            if !model.covs.is_empty() || model.seen.len() != model.centers.len() {
                return Err(LlmError::Format(format!(
                    "{} prototypes, {} seen weights and {} covariances: fit = \"annealed\" keeps one seen weight per prototype and no covariance",
                    model.centers.len(),
                    model.seen.len(),
                    model.covs.len()
                )));
            }
            check_seen(&model.seen)?;
            llm.seen.clone_from(&model.seen);
            return Ok(llm);
        }
        // The RLS state; a model saved without it (or by the gradient step) starts from the prior.
        if model.params.fit == LlmFit::Rls && !(model.covs.is_empty() && model.seen.is_empty()) {
            let k = model.centers.len();
            if model.covs.len() != k || model.seen.len() != k {
                return Err(LlmError::Format(format!(
                    "{k} prototypes, but {} covariances and {} seen weights",
                    model.covs.len(),
                    model.seen.len()
                )));
            }
            let n1 = (n + 1) * (n + 1);
            llm.covs.clear();
            for p in &model.covs {
                check_vec("model covariance", p, n1)?;
                llm.covs.extend_from_slice(p);
            }
            check_seen(&model.seen)?;
            llm.seen.clone_from(&model.seen);
        } else if model.params.fit == LlmFit::Gradient && !(model.covs.is_empty() && model.seen.is_empty()) {
            return Err(LlmError::Format(
                "covariances and seen weights are only kept with fit = \"rls\" or \"annealed\"".into(),
            ));
        } else if model.params.fit == LlmFit::Annealed && !model.covs.is_empty() {
            return Err(LlmError::Format("covariances are only kept with fit = \"rls\"".into()));
        }
        Ok(llm)
    }
}

/// Every seen weight finite and ≥ 0.
fn check_seen(seen: &[f64]) -> Result<(), LlmError> {
    match seen.iter().find(|a| !(a.is_finite() && **a >= 0.0)) {
        Some(&value) => Err(LlmError::NonFinite {
            what: "model seen weight",
            value,
        }),
        None => Ok(()),
    }
}

/// An [`Llm`] as saved in `model.json`: `maps[k]` is `W_k` row-major (`m` rows of `n`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LlmModel {
    /// Always `"goalbabble-llm"`.
    pub format: String,
    /// Format version.
    pub version: u32,
    /// Task dimensions.
    pub n: usize,
    /// Joints.
    pub m: usize,
    /// Hyperparameters.
    pub params: LlmParams,
    /// Centres `c_k`.
    pub centers: Vec<Vec<f64>>,
    /// Offsets `o_k`.
    pub offsets: Vec<Vec<f64>>,
    /// Maps `W_k`, row-major.
    pub maps: Vec<Vec<f64>>,
    /// With `fit = "rls"`: each prototype's covariance `P_k` of `[o_k, W_k]`, row-major `(n+1)²`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub covs: Vec<Vec<f64>>,
    /// With `fit = "rls"` or `"annealed"`: the weight `A_k` of the samples each prototype has
    /// learned.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seen: Vec<f64>,
    /// The samples learned with growth (`t` of `llm.refine_after`; 0 when absent).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub learned: u64,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

impl LlmModel {
    /// The `format` tag.
    pub const FORMAT: &'static str = "goalbabble-llm";
    /// The version this build writes and reads.
    pub const VERSION: u32 = 1;
}
