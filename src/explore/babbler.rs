//! The online goal-babbling loop (DESIGN §4), one executed sample per [`Babbler::step`]:
//! `q̂ = g(x*_t)`, `q⁺ = clip(q̂ + E_t(x*_t))`, `x⁺ = body(q⁺)`, `w = w_dir · w_eff`, learn.
//! After each goal trial the robot returns to its home posture with probability `p_home`
//! (a straight line in joint space, no noise, samples weighted by `w_eff` alone).

use rand::Rng as _;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::noise::ExploratoryNoise;
use super::path::{interpolate, PathLength};
use super::weight;
use crate::body::{Body, BodyError};
use crate::goal::{GoalSelector, Targets};
use crate::learner::{Llm, LlmScratch};
use crate::rng::Rng;

/// Exploration parameters (plain data, checked by the config).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BabbleParams {
    /// `σ`: standard deviation of every entry of `A_t`, `b_t`.
    pub sigma: f64,
    /// `σ_Δ`: standard deviation of the random walk's step.
    pub sigma_delta: f64,
    /// Intermediate targets per path.
    pub path: PathLength,
    /// Probability of a home return after a goal trial.
    pub p_home: f64,
    /// Samples of a home return.
    pub home_steps: usize,
    /// Cap on `w_eff` (`None`: no cap).
    pub w_eff_cap: Option<f64>,
    /// Consecutive refused commands after which [`Babbler::step`] gives up.
    pub max_consecutive_refusals: usize,
    /// Whether the last step of a path (the goal itself) is perturbed too. Without noise there,
    /// the trial's error `‖x⁺ − g_i‖` is the inverse estimate's own error at the goal, which the
    /// goal selectors learn from; the step is still executed, learned and counted.
    pub noise_at_goal: bool,
}

/// Why babbling cannot go on. What was learned stays in the learner.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BabbleError {
    /// The body failed in a way that is not a plain refusal.
    #[error("the body failed: {0}")]
    Body(BodyError),
    /// Too many commands in a row were refused or failed.
    #[error("the body refused or failed {0} commands in a row; the last reason: {1}")]
    Refusals(usize, String),
}

/// Which movement a sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// A step on the path to goal `goal`.
    Goal {
        /// Index of the goal in the training set.
        goal: usize,
    },
    /// A step of a home return.
    Home,
}

/// What one executed sample did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Goal path or home return.
    pub kind: StepKind,
    /// The sample weight `w`.
    pub weight: f64,
    /// Whether the LLM added a prototype.
    pub grew: bool,
    /// When this sample ended a goal trial: the goal and its error `‖x⁺ − g_i‖`.
    pub trial: Option<(usize, f64)>,
    /// Commands refused before this one was executed.
    pub refused: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
enum Movement {
    Idle {
        after_goal: bool,
    },
    /// Step `i` of `steps` on the path from `start_x` to the goal.
    ToGoal {
        goal: usize,
        steps: usize,
        i: usize,
    },
    /// Step `i` of `steps` on the joint-space line from `start_q` to `q_home`.
    Home {
        steps: usize,
        i: usize,
    },
}

/// The state of the babbling robot: its noise, where it is and what it is doing.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Babbler {
    params: BabbleParams,
    x_home: Vec<f64>,
    q_home: Vec<f64>,
    noise: ExploratoryNoise,
    movement: Movement,
    start_x: Vec<f64>,
    start_q: Vec<f64>,
    prev_target: Vec<f64>,
    prev_x: Vec<f64>,
    prev_q: Vec<f64>,
    target: Vec<f64>,
    q: Vec<f64>,
    x: Vec<f64>,
    #[serde(skip)]
    scratch: LlmScratch,
    samples: u64,
    refused: u64,
    trials: u64,
}

impl Babbler {
    /// A robot resting in `q_home`, whose hand is at `x_home`, with fresh exploratory noise.
    pub fn new(params: BabbleParams, x_home: &[f64], q_home: &[f64], noise_rng: &mut Rng) -> Self {
        let (n, m) = (x_home.len(), q_home.len());
        Self {
            params,
            x_home: x_home.to_vec(),
            q_home: q_home.to_vec(),
            noise: ExploratoryNoise::new(m, n, params.sigma, params.sigma_delta, noise_rng),
            movement: Movement::Idle { after_goal: false },
            start_x: x_home.to_vec(),
            start_q: q_home.to_vec(),
            prev_target: x_home.to_vec(),
            prev_x: x_home.to_vec(),
            prev_q: q_home.to_vec(),
            target: vec![0.0; n],
            q: vec![0.0; m],
            x: vec![0.0; n],
            scratch: LlmScratch::default(),
            samples: 0,
            refused: 0,
            trials: 0,
        }
    }

    /// Executed samples so far (home returns included).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Refused commands so far (not samples).
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// Finished goal trials so far.
    pub fn trials(&self) -> u64 {
        self.trials
    }

    /// Moves the home to `(x_home, q_home)` (a new phase of associative goal babbling): the robot
    /// drops what it was doing and returns there along a joint-space line, as after a goal trial.
    pub fn set_home(&mut self, x_home: &[f64], q_home: &[f64]) {
        self.x_home.copy_from_slice(x_home);
        self.q_home.copy_from_slice(q_home);
        self.start_q.copy_from_slice(&self.prev_q);
        self.movement = Movement::Home {
            steps: self.params.home_steps.max(1),
            i: 0,
        };
    }

    /// Continues from `saved`, the state of a babbler with the same dimensions (from a
    /// checkpoint) for `goals` goals; keeps this babbler's parameters. On error nothing changes.
    pub fn restore(&mut self, saved: &Babbler, goals: usize) -> Result<(), String> {
        let (n, m) = (self.x_home.len(), self.q_home.len());
        let lens = [
            (saved.x_home.len(), n),
            (saved.q_home.len(), m),
            (saved.start_x.len(), n),
            (saved.start_q.len(), m),
            (saved.prev_target.len(), n),
            (saved.prev_x.len(), n),
            (saved.prev_q.len(), m),
            (saved.target.len(), n),
            (saved.q.len(), m),
            (saved.x.len(), n),
        ];
        if lens.iter().any(|(a, b)| a != b) || !saved.noise.fits(m, n) {
            return Err(format!("the saved babbler is not for n = {n}, m = {m}"));
        }
        match saved.movement {
            Movement::ToGoal { goal, .. } if goal >= goals => {
                return Err(format!(
                    "the saved babbler aims at goal {goal}, but there are {goals} goals"
                ));
            }
            Movement::ToGoal { steps, i, .. } | Movement::Home { steps, i } if i > steps => {
                return Err(format!("the saved movement is at step {i} of {steps}"));
            }
            _ => {}
        }
        let params = self.params;
        *self = saved.clone();
        self.params = params;
        Ok(())
    }

    /// The last executed posture `q⁺` and observed position `x⁺`.
    pub fn current(&self) -> (&[f64], &[f64]) {
        (&self.prev_q, &self.prev_x)
    }

    /// Plans the next movement after the previous one ended.
    fn plan(&mut self, after_goal: bool, selector: &mut dyn GoalSelector, goals: &Targets, rng: &mut Rng) {
        if after_goal && self.params.p_home > 0.0 && rng.random::<f64>() < self.params.p_home {
            self.start_q.copy_from_slice(&self.prev_q);
            self.movement = Movement::Home {
                steps: self.params.home_steps.max(1),
                i: 0,
            };
        } else {
            let goal = selector.select(rng);
            let steps = self.params.path.steps(&self.prev_target, goals.get(goal));
            self.start_x.copy_from_slice(&self.prev_target);
            self.movement = Movement::ToGoal { goal, steps, i: 0 };
        }
    }

    /// Executes and learns one sample. Refused commands are skipped (not learned, not counted) and
    /// the movement goes on, up to `max_consecutive_refusals` in a row.
    pub fn step(
        &mut self,
        body: &mut dyn Body,
        llm: &mut Llm,
        selector: &mut dyn GoalSelector,
        goals: &Targets,
        rng: &mut Rng,
        noise_rng: &mut Rng,
    ) -> Result<StepInfo, BabbleError> {
        let mut refused = 0usize;
        loop {
            if let Movement::Idle { after_goal } = self.movement {
                self.plan(after_goal, selector, goals, rng);
            }
            // The command of this step.
            let (kind, last) = match &mut self.movement {
                Movement::ToGoal { goal, steps, i } => {
                    *i += 1;
                    interpolate(&self.start_x, goals.get(*goal), *i, *steps, &mut self.target);
                    llm.predict_unchecked(&self.target, &mut self.q, &mut self.scratch);
                    let at_goal = *i == *steps;
                    if !at_goal || self.params.noise_at_goal {
                        self.noise.apply(&self.target, &mut self.q);
                    }
                    (StepKind::Goal { goal: *goal }, at_goal)
                }
                Movement::Home { steps, i } => {
                    *i += 1;
                    interpolate(&self.start_q, &self.q_home, *i, *steps, &mut self.q);
                    self.target.copy_from_slice(&self.x_home);
                    (StepKind::Home, *i == *steps)
                }
                Movement::Idle { .. } => unreachable!("a movement was just planned"),
            };
            body.limits().clip(&mut self.q);
            let outcome = body.execute(&self.q, &mut self.x);
            self.noise.advance(noise_rng);
            if last {
                self.movement = Movement::Idle {
                    after_goal: matches!(kind, StepKind::Goal { .. }),
                };
            }
            match outcome {
                Ok(()) => {}
                Err(e) if e.is_skippable() => {
                    let reason = match e {
                        BodyError::Refused(r) => r,
                        other => other.to_string(),
                    };
                    self.refused += 1;
                    refused += 1;
                    // Not learned; the trial still ends, scored from the last observed position.
                    self.finish_trial(kind, last, goals, selector);
                    if refused >= self.params.max_consecutive_refusals {
                        return Err(BabbleError::Refusals(refused, reason));
                    }
                    continue;
                }
                Err(e) => return Err(BabbleError::Body(e)),
            }
            if let Some(bad) = self.x.iter().find(|v| !v.is_finite()) {
                return Err(BabbleError::Body(BodyError::Invalid(format!(
                    "the body reported a non-finite position {bad}"
                ))));
            }
            let w = match kind {
                StepKind::Goal { .. } => {
                    weight::direction(&self.prev_target, &self.target, &self.prev_x, &self.x)
                        * weight::efficiency(&self.prev_x, &self.x, &self.prev_q, &self.q, self.params.w_eff_cap)
                }
                StepKind::Home => {
                    weight::efficiency(&self.prev_x, &self.x, &self.prev_q, &self.q, self.params.w_eff_cap)
                }
            };
            let grew = llm.learn_unchecked(&self.x, &self.q, w, true);
            self.prev_target.copy_from_slice(&self.target);
            self.prev_x.copy_from_slice(&self.x);
            self.prev_q.copy_from_slice(&self.q);
            self.samples += 1;
            let trial = self.finish_trial(kind, last, goals, selector);
            return Ok(StepInfo {
                kind,
                weight: w,
                grew,
                trial,
                refused,
            });
        }
    }

    /// Records the error of a goal trial that just ended, from the last observed position.
    fn finish_trial(
        &mut self,
        kind: StepKind,
        last: bool,
        goals: &Targets,
        selector: &mut dyn GoalSelector,
    ) -> Option<(usize, f64)> {
        match kind {
            StepKind::Goal { goal } if last => {
                let g = goals.get(goal);
                let e = self
                    .prev_x
                    .iter()
                    .zip(g)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                selector.record(goal, e);
                self.trials += 1;
                Some((goal, e))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, Kinematics, PlanarArm, SimBody};
    use crate::goal::RandomSelector;
    use crate::learner::LlmParams;
    use crate::rng::{stream, Stream};
    use std::sync::Arc;

    struct Refuser {
        inner: SimBody,
        every: u64,
        count: u64,
    }

    impl Body for Refuser {
        fn m(&self) -> usize {
            self.inner.m()
        }
        fn n(&self) -> usize {
            self.inner.n()
        }
        fn limits(&self) -> &JointLimits {
            self.inner.limits()
        }
        fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
            self.count += 1;
            if self.every > 0 && self.count.is_multiple_of(self.every) {
                return Err(BodyError::Refused("self-collision".into()));
            }
            self.inner.execute(q, x)
        }
        fn kinematics(&self) -> Option<&dyn Kinematics> {
            self.inner.kinematics()
        }
        fn observation_noise(&self) -> f64 {
            0.0
        }
    }

    fn setup(every: u64) -> (Refuser, Llm, Babbler, Targets) {
        let arm = PlanarArm::new(
            vec![0.5, 0.5],
            0.0,
            JointLimits::new(vec![-2.0; 2], vec![2.0; 2]).unwrap(),
        )
        .unwrap();
        let q_home = [0.3, 0.8];
        let mut x_home = [0.0; 2];
        arm.fk_unchecked(&q_home, &mut x_home);
        let body = Refuser {
            inner: SimBody::new(Arc::new(arm), 0.0, stream(0, 0, Stream::Body)).unwrap(),
            every,
            count: 0,
        };
        let llm = Llm::new(
            LlmParams {
                eta: 0.5,
                radius: 0.1,
                width: 0.1,
                cutoff: 4.0,
            },
            &x_home,
            &q_home,
        )
        .unwrap();
        let params = BabbleParams {
            sigma: 0.05,
            sigma_delta: 0.02,
            path: PathLength::Fixed(5),
            p_home: 0.2,
            home_steps: 3,
            w_eff_cap: None,
            max_consecutive_refusals: 3,
            noise_at_goal: true,
        };
        let babbler = Babbler::new(params, &x_home, &q_home, &mut stream(0, 0, Stream::Noise));
        let goals = Targets::new(2, &[vec![0.6, 0.3], vec![0.2, 0.7], vec![-0.1, 0.6]]).unwrap();
        (body, llm, babbler, goals)
    }

    #[test]
    fn every_step_is_one_sample_and_trials_end_on_their_goal() {
        let (mut body, mut llm, mut b, goals) = setup(0);
        let mut sel = RandomSelector::new(goals.len());
        let (mut rng, mut nrng) = (stream(1, 0, Stream::Goals), stream(1, 0, Stream::Noise));
        let mut homes = 0;
        let mut goal_steps = 0;
        for k in 1..=500u64 {
            let info = b
                .step(&mut body, &mut llm, &mut sel, &goals, &mut rng, &mut nrng)
                .unwrap();
            assert_eq!(b.samples(), k);
            match info.kind {
                StepKind::Home => homes += 1,
                StepKind::Goal { .. } => goal_steps += 1,
            }
            if let Some((g, e)) = info.trial {
                let (_, x) = b.current();
                let want = ((x[0] - goals.get(g)[0]).powi(2) + (x[1] - goals.get(g)[1]).powi(2)).sqrt();
                assert_eq!(e, want);
            }
            assert!((0.0..=2.0).contains(&info.weight));
        }
        // Paths of 5 steps, home returns of 3 after 20 % of the trials.
        let t = b.trials() as usize;
        assert!(
            goal_steps >= 5 * t && goal_steps < 5 * (t + 1),
            "{goal_steps} goal steps for {t} trials"
        );
        assert!(homes > 0);
        assert!(b.trials() >= 80 && b.trials() <= 100, "{} trials", b.trials());
    }

    #[test]
    fn refusals_are_skipped_and_too_many_stop_cleanly() {
        let (mut body, mut llm, mut b, goals) = setup(4);
        let mut sel = RandomSelector::new(goals.len());
        let (mut rng, mut nrng) = (stream(1, 0, Stream::Goals), stream(1, 0, Stream::Noise));
        for _ in 0..300 {
            b.step(&mut body, &mut llm, &mut sel, &goals, &mut rng, &mut nrng)
                .unwrap();
        }
        assert_eq!(b.samples(), 300);
        // 399 commands: every 4th refused (99), 300 executed.
        assert_eq!(b.refused(), 99);
        // A body that refuses everything: the step gives up after 3 and the model stays usable.
        body.every = 1;
        let before = llm.prototypes();
        let err = b
            .step(&mut body, &mut llm, &mut sel, &goals, &mut rng, &mut nrng)
            .unwrap_err();
        assert_eq!(err, BabbleError::Refusals(3, "self-collision".into()));
        assert_eq!(llm.prototypes(), before);
        assert!(llm.query(&[0.3, 0.3]).unwrap().iter().all(|v| v.is_finite()));
    }
}
