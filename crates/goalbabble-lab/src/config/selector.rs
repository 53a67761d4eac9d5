//! The `[selector]` table: how goals are chosen, and its check.

use serde::{Deserialize, Serialize};

use goalbabble::goal::{ChoiceRule, CompetenceParams, InterestParams, SelectorParams};

use super::{default_true, is_zero, ConfigError};

/// The `[selector]` table: how goals are chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSelector {
    /// Uniform random goals, never the same twice in a row (original goal babbling).
    Random {},
    /// The paper's interest measure (Sec. II-A).
    Interest {
        /// Sliding window `n` of trials per goal (even).
        #[serde(default = "default_window")]
        window: usize,
        /// `λ`: weight of RE against the forgetting factor.
        #[serde(default = "default_half")]
        lambda: f64,
        /// `γ`: weight of Prog against REg in the forgetting factor.
        #[serde(default = "default_half")]
        gamma: f64,
        /// Random trials every goal gets before the interest decides.
        #[serde(default = "default_min_trials")]
        min_trials: usize,
        /// `"max"`: the most interesting goal; `"proportional"`: drawn in proportion to interest.
        #[serde(default = "default_rule")]
        rule: ChoiceRule,
        /// Probability of a uniformly random goal instead of the interest's choice (0: the
        /// paper's rule).
        #[schemars(extend("default" = 0.0))]
        #[serde(default, skip_serializing_if = "is_zero")]
        p_random: f64,
        /// Add `x_home` to the goals (the paper's scheme).
        #[serde(default = "default_true")]
        include_home: bool,
    },
    /// Competence progress mixed with random choice (the paper's \[12\]).
    Competence {
        /// Window `ζ` of competences per goal.
        #[serde(default = "default_window")]
        window: usize,
        /// Probability of a uniformly random goal.
        #[serde(default = "default_p_random")]
        p_random: f64,
        /// Random trials every goal gets before the competence progress decides.
        #[serde(default = "default_min_trials")]
        min_trials: usize,
        /// Add `x_home` to the goals.
        #[serde(default)]
        include_home: bool,
    },
}

fn default_window() -> usize {
    12
}
fn default_half() -> f64 {
    0.5
}
fn default_min_trials() -> usize {
    1
}
fn default_rule() -> ChoiceRule {
    ChoiceRule::Max
}

fn default_p_random() -> f64 {
    0.3
}

impl RawSelector {
    /// The checked goal selection, and whether `x_home` is one of the goals.
    pub(super) fn check(&self) -> Result<(SelectorParams, bool), ConfigError> {
        let (selector, home_goal) = match *self {
            RawSelector::Random {} => (SelectorParams::Random, false),
            RawSelector::Interest {
                window,
                lambda,
                gamma,
                min_trials,
                rule,
                p_random,
                include_home,
            } => (
                SelectorParams::Interest(InterestParams {
                    window,
                    lambda,
                    gamma,
                    min_trials,
                    rule,
                    p_random,
                }),
                include_home,
            ),
            RawSelector::Competence {
                window,
                p_random,
                min_trials,
                include_home,
            } => (
                SelectorParams::Competence(CompetenceParams {
                    window,
                    p_random,
                    min_trials,
                }),
                include_home,
            ),
        };
        selector.check()?;
        Ok((selector, home_goal))
    }
}
