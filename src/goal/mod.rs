//! Goals: target sets (DESIGN §5, §8) and goal selectors. A [`GoalSelector`] picks which training
//! target the robot tries next and hears the error of every finished trial.

pub mod competence;
pub mod interest;
pub mod targets;

use rand::Rng as _;

use crate::rng::Rng;
pub use competence::{CompetenceParams, CompetenceSelector};
pub use interest::{ChoiceRule, InterestParams, InterestSelector};
pub use targets::{Region, TargetError, TargetSpec, Targets};

/// Chooses the next goal among `count` goals and learns from the outcome of each trial.
pub trait GoalSelector {
    /// The index of the next goal.
    fn select(&mut self, rng: &mut Rng) -> usize;
    /// The reaching error `E(g_i) = ‖x⁺ − g_i‖` at the end of a trial on goal `goal`.
    fn record(&mut self, goal: usize, error: f64);
    /// A short name for result files ("random", ...).
    fn name(&self) -> &'static str;
    /// The current interest of every goal, for selectors that have one (kept per epoch, Fig. 7a).
    fn interest(&mut self) -> Option<Vec<f64>> {
        None
    }
    /// The selector's whole state (statistics, previous goal), for checkpoints.
    fn save(&self) -> serde_json::Value;
    /// Continues from a state [`GoalSelector::save`] wrote; on error the selector is unchanged.
    fn restore(&mut self, state: serde_json::Value) -> Result<(), String>;
}

/// A selector's state as JSON (its fields are plain numbers; cannot fail).
fn save_state<T: serde::Serialize>(selector: &T) -> serde_json::Value {
    serde_json::to_value(selector).unwrap_or(serde_json::Value::Null)
}

/// Reads a selector's state and checks that it is for `count` goals.
fn restore_state<T: serde::de::DeserializeOwned>(
    state: serde_json::Value,
    kind: &str,
    goals_of: impl Fn(&T) -> usize,
    count: usize,
) -> Result<T, String> {
    let s: T = serde_json::from_value(state).map_err(|e| format!("not a {kind} selector's state: {e}"))?;
    if goals_of(&s) != count {
        return Err(format!(
            "the saved {kind} selector has {} goals, but this run has {count}",
            goals_of(&s)
        ));
    }
    Ok(s)
}

/// The original goal babbling's selection: uniform over the goals, never the same goal twice in a
/// row (when there are at least two).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RandomSelector {
    count: usize,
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
    fn save(&self) -> serde_json::Value {
        save_state(self)
    }

    fn restore(&mut self, state: serde_json::Value) -> Result<(), String> {
        *self = restore_state(state, "random", |s: &Self| s.count, self.count)?;
        Ok(())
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
}
