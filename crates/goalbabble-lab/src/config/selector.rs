//! The `[selector]` table: how goals are chosen, and its check.

use serde::{Deserialize, Serialize};

use goalbabble::goal::{check_retired, ChoiceRule, CompetenceParams, InterestParams, SelectorParams};

use super::{default_true, is_zero, ConfigError};

/// The `[selector]` table: how goals are chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSelector {
    /// Uniform random goals, never the same twice in a row (original goal babbling).
    Random {},
    /// The paper's interest measure (Sec. II-A).
    Interest {
        /// `λ`: weight of RE against the forgetting factor.
        #[serde(default = "default_half")]
        lambda: f64,
        /// `γ`: weight of Prog against REg in the forgetting factor.
        #[serde(default = "default_half")]
        gamma: f64,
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
        /// No longer a setting (`goalbabble::goal::WINDOW`): read only to accept configs that
        /// write that value.
        #[schemars(skip)]
        #[serde(default, skip_serializing)]
        window: Option<usize>,
        /// No longer a setting (every goal is tried once first): read only to accept configs
        /// that write 1.
        #[schemars(skip)]
        #[serde(default, skip_serializing)]
        min_trials: Option<usize>,
    },
    /// Competence progress mixed with random choice (the paper's \[12\]).
    Competence {
        /// Probability of a uniformly random goal.
        #[serde(default = "default_p_random")]
        p_random: f64,
        /// Add `x_home` to the goals.
        #[serde(default)]
        include_home: bool,
        /// No longer a setting (`goalbabble::goal::WINDOW`): read only to accept configs that
        /// write that value.
        #[schemars(skip)]
        #[serde(default, skip_serializing)]
        window: Option<usize>,
        /// No longer a setting (every goal is tried once first): read only to accept configs
        /// that write 1.
        #[schemars(skip)]
        #[serde(default, skip_serializing)]
        min_trials: Option<usize>,
    },
}

fn default_half() -> f64 {
    0.5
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
                lambda,
                gamma,
                rule,
                p_random,
                include_home,
                window,
                min_trials,
            } => {
                check_retired(window, min_trials).map_err(ConfigError::Invalid)?;
                (
                    SelectorParams::Interest(InterestParams {
                        lambda,
                        gamma,
                        rule,
                        p_random,
                    }),
                    include_home,
                )
            }
            RawSelector::Competence {
                p_random,
                include_home,
                window,
                min_trials,
            } => {
                check_retired(window, min_trials).map_err(ConfigError::Invalid)?;
                (SelectorParams::Competence(CompetenceParams { p_random }), include_home)
            }
        };
        selector.check()?;
        Ok((selector, home_goal))
    }
}
