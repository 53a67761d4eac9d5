//! Goals: target sets and goal selectors (docs/design.md, "Goal selection"). A [`GoalSelector`] picks which training
//! target the robot tries next and hears the error of every finished trial.

pub mod competence;
pub mod interest;
pub mod targets;

use rand::Rng as _;
use serde::{Deserialize, Serialize};

use crate::params::ParamError;
use crate::rng::Rng;
pub use competence::{CompetenceParams, CompetenceSelector};
pub use interest::{ChoiceRule, InterestParams, InterestSelector};
pub use targets::{Region, TargetError, TargetSpec, Targets};

/// Chooses the next goal among a fixed number of goals and learns from the outcome of each trial.
pub trait GoalSelector {
    /// The index of the next goal.
    fn select(&mut self, rng: &mut Rng) -> usize;
    /// The reaching error `E(g_i) = ‖x⁺ − g_i‖` at the end of a trial on goal `goal`.
    fn record(&mut self, goal: usize, error: f64);
    /// A short name for result files ("random", ...).
    fn name(&self) -> &'static str;
    /// The number of goals it chooses among.
    fn goals(&self) -> usize;
    /// The current interest of every goal, for selectors that have one (kept per epoch, Fig. 7a).
    fn interest(&mut self) -> Option<Vec<f64>> {
        None
    }
}

/// How goals are chosen (plain data; [`SelectorParams::check`] validates it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SelectorParams {
    /// [`RandomSelector`]: original goal babbling.
    Random,
    /// [`InterestSelector`]: the paper's interest measure (eqs. 1–5).
    Interest(InterestParams),
    /// [`CompetenceSelector`]: competence progress (the paper's \[12\]).
    Competence(CompetenceParams),
}

impl SelectorParams {
    /// Checks the selector's parameters.
    pub fn check(&self) -> Result<(), ParamError> {
        match self {
            SelectorParams::Random => Ok(()),
            SelectorParams::Interest(p) => p.check(),
            SelectorParams::Competence(p) => p.check(),
        }
    }
}

/// Length of every goal's sliding window of trials: `n` of the interest's `Prog` (eq. 2) and `ζ`
/// of competence progress. One value in every preset and `init`'s configs; the paper does not
/// give its `n`.
pub const WINDOW: usize = 12;

/// `selector.window` and `selector.min_trials` as files may still write them: with the values
/// the selectors use ([`WINDOW`]; every goal tried once before its interest counts).
pub fn check_retired(window: Option<usize>, min_trials: Option<usize>) -> Result<(), String> {
    crate::params::retired(
        "selector.window",
        window,
        WINDOW,
        "every goal's window holds its last trials",
    )?;
    crate::params::retired(
        "selector.min_trials",
        min_trials,
        1,
        "every goal is tried once, at random, before the selector decides",
    )
}

/// One of the selectors, as data: what a [`crate::GoalBabbler`] holds and saves in its state.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Selector {
    /// Random goals.
    Random(RandomSelector),
    /// Interest-driven goals.
    Interest(InterestSelector),
    /// Competence progress.
    Competence(CompetenceSelector),
}

impl Selector {
    /// A fresh selector over `count ≥ 1` goals.
    pub fn new(params: &SelectorParams, count: usize) -> Self {
        match params {
            SelectorParams::Random => Selector::Random(RandomSelector::new(count)),
            SelectorParams::Interest(p) => Selector::Interest(InterestSelector::new(count, *p)),
            SelectorParams::Competence(p) => Selector::Competence(CompetenceSelector::new(count, *p)),
        }
    }

    /// The parameters it was made with.
    pub fn params(&self) -> SelectorParams {
        match self {
            Selector::Random(_) => SelectorParams::Random,
            Selector::Interest(s) => SelectorParams::Interest(*s.params()),
            Selector::Competence(s) => SelectorParams::Competence(*s.params()),
        }
    }

    fn inner(&mut self) -> &mut dyn GoalSelector {
        match self {
            Selector::Random(s) => s,
            Selector::Interest(s) => s,
            Selector::Competence(s) => s,
        }
    }

    fn inner_ref(&self) -> &dyn GoalSelector {
        match self {
            Selector::Random(s) => s,
            Selector::Interest(s) => s,
            Selector::Competence(s) => s,
        }
    }

    /// Whether the saved statistics are consistent (every per-goal table has `goals()` entries).
    pub fn is_consistent(&self) -> bool {
        match self {
            Selector::Random(s) => s.previous.is_none_or(|p| p < s.count) && s.count > 0,
            Selector::Interest(s) => s.is_consistent(),
            Selector::Competence(s) => s.is_consistent(),
        }
    }
}

impl GoalSelector for Selector {
    fn select(&mut self, rng: &mut Rng) -> usize {
        self.inner().select(rng)
    }
    fn record(&mut self, goal: usize, error: f64) {
        self.inner().record(goal, error)
    }
    fn name(&self) -> &'static str {
        self.inner_ref().name()
    }
    fn goals(&self) -> usize {
        self.inner_ref().goals()
    }
    fn interest(&mut self) -> Option<Vec<f64>> {
        self.inner().interest()
    }
}

/// The original goal babbling's selection: uniform over the goals, never the same goal twice in a
/// row (when there are at least two).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RandomSelector {
    count: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    previous: Option<usize>,
}

impl RandomSelector {
    /// A selector over `count ≥ 1` goals.
    pub fn new(count: usize) -> Self {
        assert!(count > 0, "a goal selector needs at least one goal");
        Self { count, previous: None }
    }
}

impl GoalSelector for RandomSelector {
    fn goals(&self) -> usize {
        self.count
    }

    fn select(&mut self, rng: &mut Rng) -> usize {
        let pick = match self.previous {
            Some(p) if self.count > 1 => {
                // Uniform over the other count − 1 goals.
                let k = rng.random_range(0..self.count - 1);
                if k >= p {
                    k + 1
                } else {
                    k
                }
            }
            _ => rng.random_range(0..self.count),
        };
        self.previous = Some(pick);
        pick
    }

    fn record(&mut self, _goal: usize, _error: f64) {}

    fn name(&self) -> &'static str {
        "random"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    #[test]
    fn random_selection_is_uniform_and_never_repeats() {
        let mut sel = RandomSelector::new(5);
        let mut rng = stream(1, 0, Stream::Goals);
        let mut counts = [0usize; 5];
        let mut prev = None;
        for _ in 0..50_000 {
            let g = sel.select(&mut rng);
            assert_ne!(Some(g), prev);
            prev = Some(g);
            counts[g] += 1;
        }
        for c in counts {
            assert!((c as f64 - 10_000.0).abs() < 400.0, "{counts:?}");
        }
        let mut one = RandomSelector::new(1);
        assert_eq!(one.select(&mut rng), 0);
        assert_eq!(one.select(&mut rng), 0);
    }

    #[test]
    fn files_that_write_the_retired_window_and_min_trials_are_read_with_their_values_only() {
        let read = |json: &str| serde_json::from_str::<SelectorParams>(json).map_err(|e| e.to_string());
        let interest = r#"{"kind": "interest", "lambda": 0.5, "gamma": 0.5, "rule": "max""#;
        let want = SelectorParams::Interest(InterestParams::paper(0.5, 0.5));
        assert_eq!(read(&format!("{interest}}}")).unwrap(), want);
        assert_eq!(
            read(&format!("{interest}, \"window\": 12, \"min_trials\": 1}}")).unwrap(),
            want
        );
        let e = read(&format!("{interest}, \"window\": 4}}")).unwrap_err();
        assert!(e.contains("selector.window = 4 is no longer a setting"), "{e}");
        let e = read(r#"{"kind": "competence", "p_random": 0.3, "window": 12, "min_trials": 2}"#).unwrap_err();
        assert!(e.contains("selector.min_trials = 2 is no longer a setting"), "{e}");
        assert_eq!(
            read(r#"{"kind": "competence", "p_random": 0.3, "window": 12, "min_trials": 1}"#).unwrap(),
            SelectorParams::Competence(CompetenceParams { p_random: 0.3 })
        );
    }
}
