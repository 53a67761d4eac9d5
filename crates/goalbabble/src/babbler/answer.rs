//! What a babbler answers: the learned inverse at a target, the OARBF's feedback query, the model
//! as plain data.

use super::*;
use crate::learner::OarbfScratch;

impl GoalBabbler {
    /// `clip(g(x))`: the inverse estimate's joint vector for target `x` (the memory's if it has
    /// one, else the LLM's), clipped to the joint limits.
    pub fn inverse(&self, x: &[f64]) -> Result<Vec<f64>, BabblerError> {
        let bad = || BabblerError::Query {
            what: "the target",
            expected: self.n(),
            got: x.to_vec(),
        };
        let mut q = match &self.memory {
            Some(mem) => mem.query(x).map_err(|_| bad())?,
            None => self.llm.query(x).map_err(|_| bad())?,
        };
        self.params.limits.clip(&mut q);
        Ok(q)
    }

    /// The OARBF's solution for target `x` by output feedback from `q_start` (Fig. 2b): the
    /// attractor reached, hence which of several redundant solutions, depends on the start. The
    /// posture is clipped to the joint limits.
    pub fn inverse_from(&self, x: &[f64], q_start: &[f64]) -> Result<Feedback, BabblerError> {
        let (n, m) = (self.n(), self.m());
        let bad = |what, expected, v: &[f64]| BabblerError::Query {
            what,
            expected,
            got: v.to_vec(),
        };
        if x.len() != n || x.iter().any(|v| !v.is_finite()) {
            return Err(bad("the target", n, x));
        }
        if q_start.len() != m || q_start.iter().any(|v| !v.is_finite()) {
            return Err(bad("the start posture", m, q_start));
        }
        let (tol, iters) = match self.params.estimate.oarbf() {
            Some(o) => (o.params.tolerance(), o.params.max_iterations()),
            None => return Err(BabblerError::NoOarbf),
        };
        let net = self.oarbf.as_ref().ok_or(BabblerError::NoOarbf)?;
        let mut fb = net.inverse(x, q_start, tol, iters, &mut OarbfScratch::default());
        self.params.limits.clip(&mut fb.value);
        Ok(fb)
    }

    /// The learned inverse as plain data, for saving.
    pub fn to_model(&self) -> Model {
        Model {
            q_home: self.params.phases[0].home.q.clone(),
            llm: self.llm.to_model(),
            oarbf: self.oarbf.as_ref().map(Oarbf::to_model),
            memory: self.memory.as_ref().map(Memory::to_model),
        }
    }
}

/// The learned inverse estimate as data: the first home posture, the LLM, the OARBF and the
/// memory (what `model.json` holds besides the body).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// The (first) home posture.
    pub q_home: Vec<f64>,
    /// The LLM.
    pub llm: LlmModel,
    /// The OARBF, when it learned alongside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oarbf: Option<OarbfModel>,
    /// The sample memory, when it replaced the LLM.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory: Option<MemoryModel>,
}
