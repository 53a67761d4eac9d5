//! A [`GoalBabbler`]'s whole state as data, for checkpoints: parameters, learners, selector
//! statistics, noise `A_t`, `b_t`, motion, replay buffer, counters, every random stream and a
//! command in progress. [`GoalBabbler::from_state`] checks all of it, so a damaged or foreign
//! state is refused, never half restored; a restored babbler continues exactly as the saved one
//! would have (same draws, same model).

use serde::{Deserialize, Serialize};

use super::guard::HomeNoise;
use super::{BuildError, GoalBabbler, GoalBabblerParams, Healthy, Motion, Movement, Pending, Progress, StepKind};
use crate::explore::ExploratoryNoise;
use crate::goal::{GoalSelector, Selector};
use crate::learner::{Llm, LlmModel, LlmScratch, Memory, MemoryModel, MemoryScratch, Oarbf, OarbfModel};
use crate::replay::Replay;
use crate::rng::Rng;

/// Everything a [`GoalBabbler`] holds (see the module docs); serialise it with serde.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GoalBabblerState {
    params: GoalBabblerParams,
    llm: LlmModel,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    oarbf: Option<OarbfModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    memory: Option<MemoryModel>,
    phase_llms: Vec<LlmModel>,
    selector: Selector,
    noise: ExploratoryNoise,
    replay: Replay,
    noise_rng: Rng,
    goal_rng: Rng,
    motion: Motion,
    progress: Progress,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pending: Option<Pending>,
    /// Each goal's competence (m; −1: none yet); absent in older states: none yet.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    competence: Vec<f64>,
    /// Each goal's best noise-free error (m; −1: none yet).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    best: Vec<f64>,
    /// The collapse guard's last healthy learners.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    healthy_llm: Option<LlmModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    healthy_oarbf: Option<OarbfModel>,
    /// The observation noise seen at home.
    #[serde(default)]
    home_noise: HomeNoise,
}

impl GoalBabblerState {
    /// The parameters of the saved babbler.
    pub fn params(&self) -> &GoalBabblerParams {
        &self.params
    }
}

/// Per-goal values as saved: none when no goal has one yet (−1 everywhere).
fn known(v: &[f64]) -> Vec<f64> {
    if v.iter().all(|&e| e < 0.0) {
        Vec::new()
    } else {
        v.to_vec()
    }
}

fn bad(what: &'static str, detail: impl Into<String>) -> BuildError {
    BuildError::State {
        what,
        detail: detail.into(),
    }
}

impl GoalBabbler {
    /// The whole state, as data.
    pub fn state(&self) -> GoalBabblerState {
        GoalBabblerState {
            params: self.params.clone(),
            llm: self.llm.to_model(),
            oarbf: self.oarbf.as_ref().map(Oarbf::to_model),
            memory: self.memory.as_ref().map(Memory::to_model),
            phase_llms: self.phase_llms.iter().map(Llm::to_model).collect(),
            selector: self.selector.clone(),
            noise: self.noise.clone(),
            replay: self.replay.clone(),
            noise_rng: self.noise_rng.clone(),
            goal_rng: self.goal_rng.clone(),
            motion: self.motion.clone(),
            progress: self.progress,
            pending: self.pending,
            competence: known(&self.competence),
            best: known(&self.best),
            healthy_llm: self.healthy.as_ref().map(|h| h.llm.to_model()),
            healthy_oarbf: self
                .healthy
                .as_ref()
                .and_then(|h| h.oarbf.as_ref().map(Oarbf::to_model)),
            home_noise: self.home_noise.clone(),
        }
    }

    /// Continues from a saved state, after checking every part against its parameters.
    pub fn from_state(state: GoalBabblerState) -> Result<Self, BuildError> {
        let p = &state.params;
        p.check()?;
        let (n, m) = (p.n(), p.m());
        let llm_of = |model: &LlmModel| -> Result<Llm, BuildError> {
            let llm = Llm::from_model(model)?;
            // With the memory the LLM is unused: files hold the parameters it was made with.
            let params_differ = p.estimate.llm().is_some_and(|own| llm.params() != own);
            if llm.n() != n || llm.m() != m || params_differ {
                return Err(bad(
                    "LLM",
                    format!("it maps {} to {} dimensions with {:?}", llm.n(), llm.m(), llm.params()),
                ));
            }
            Ok(llm)
        };
        let llm = llm_of(&state.llm)?;
        let healthy = match &state.healthy_llm {
            Some(model) => {
                let oarbf = match (&state.healthy_oarbf, p.estimate.oarbf()) {
                    (Some(model), Some(setup)) => {
                        let net = Oarbf::from_model(model)?;
                        if net.n() != n || net.m() != m || *net.params() != setup.params {
                            return Err(bad("healthy OARBF", "its dimensions or parameters differ"));
                        }
                        Some(net)
                    }
                    (None, None) => None,
                    _ => return Err(bad("healthy OARBF", "it does not match the parameters' OARBF")),
                };
                Some(Box::new(Healthy {
                    llm: llm_of(model)?,
                    oarbf,
                }))
            }
            None => None,
        };
        let goals = p.goals.len();
        let per_goal = |what: &'static str, v: &[f64]| {
            if v.is_empty() {
                Ok(vec![-1.0; goals])
            } else if v.len() != goals || v.iter().any(|e| !e.is_finite()) {
                Err(bad(what, format!("{goals} finite values are needed, one per goal")))
            } else {
                Ok(v.to_vec())
            }
        };
        let competence = per_goal("competences", &state.competence)?;
        let best = per_goal("best competences", &state.best)?;
        if !state.home_noise.is_valid(n) {
            return Err(bad("home noise", format!("it is not {n} finite coordinates")));
        }
        if !state.progress.guard.is_valid() {
            return Err(bad("collapse guard", "its values are out of range"));
        }
        let phase_llms = state.phase_llms.iter().map(llm_of).collect::<Result<Vec<_>, _>>()?;
        let oarbf = match (&state.oarbf, p.estimate.oarbf()) {
            (Some(model), Some(setup)) => {
                let net = Oarbf::from_model(model)?;
                if net.n() != n || net.m() != m || *net.params() != setup.params {
                    return Err(bad("OARBF", "its dimensions or parameters differ"));
                }
                Some(net)
            }
            (None, None) => None,
            (Some(_), None) => return Err(bad("OARBF", "there is one, but the parameters have none")),
            (None, Some(_)) => return Err(bad("OARBF", "the parameters have one, but there is none")),
        };
        let memory = match (&state.memory, p.estimate.memory()) {
            (Some(model), Some(params)) => {
                let mem = Memory::from_model(model)?;
                if mem.n() != n || mem.m() != m || mem.params() != params {
                    return Err(bad("memory", "its dimensions or parameters differ"));
                }
                Some(mem)
            }
            (None, None) => None,
            (Some(_), None) => return Err(bad("memory", "there is one, but the parameters have none")),
            (None, Some(_)) => return Err(bad("memory", "the parameters have one, but there is none")),
        };
        let sel = &state.selector;
        if sel.params() != p.selector || sel.goals() != p.goals.len() || !sel.is_consistent() {
            return Err(bad(
                "goal selector",
                format!("a {} selector over {} goals", sel.name(), sel.goals()),
            ));
        }
        let e = &p.explore;
        if !state.noise.fits(m, n, e.sigma, e.sigma_delta) {
            return Err(bad("exploratory noise", format!("it is not for m = {m}, n = {n}")));
        }
        if !state.replay.fits(n, m, p.samples_per_epoch) {
            return Err(bad("replay buffer", "its sizes differ or it holds more than an epoch"));
        }
        let mo = &state.motion;
        let lens = [
            (mo.start_x.len(), n),
            (mo.prev_target.len(), n),
            (mo.prev_x.len(), n),
            (mo.target.len(), n),
            (mo.start_q.len(), m),
            (mo.prev_q.len(), m),
            (mo.q.len(), m),
        ];
        let finite = [
            &mo.start_x,
            &mo.prev_target,
            &mo.prev_x,
            &mo.target,
            &mo.start_q,
            &mo.prev_q,
            &mo.q,
        ]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()));
        if lens.iter().any(|(a, b)| a != b) || !finite {
            return Err(bad("motion", format!("it is not for n = {n}, m = {m} finite values")));
        }
        match mo.movement {
            Movement::ToGoal { goal, .. } if goal >= goals => {
                return Err(bad("motion", format!("it aims at goal {goal} of {goals}")));
            }
            Movement::ToGoal { steps, i, .. } | Movement::Home { steps, i, .. } if i > steps || steps == 0 => {
                return Err(bad("motion", format!("it is at step {i} of {steps}")));
            }
            _ => {}
        }
        let pr = &state.progress;
        if pr.phase >= p.phases.len() || pr.in_epoch >= p.samples_per_epoch {
            return Err(bad(
                "progress",
                format!(
                    "phase {} of {}, sample {} of an epoch",
                    pr.phase,
                    p.phases.len(),
                    pr.in_epoch
                ),
            ));
        }
        if let Some(Pending {
            kind: StepKind::Goal { goal },
            ..
        }) = state.pending
        {
            if goal >= goals {
                return Err(bad("pending command", format!("it aims at goal {goal} of {goals}")));
            }
        }
        Ok(Self {
            llm,
            oarbf,
            memory,
            memory_scratch: MemoryScratch::default(),
            phase_llms,
            selector: state.selector,
            noise: state.noise,
            replay: state.replay,
            noise_rng: state.noise_rng,
            goal_rng: state.goal_rng,
            motion: state.motion,
            progress: state.progress,
            pending: state.pending,
            scratch: LlmScratch::default(),
            x_obs: vec![0.0; n],
            competence,
            best,
            healthy,
            home_noise: state.home_noise,
            params: state.params,
        })
    }
}
