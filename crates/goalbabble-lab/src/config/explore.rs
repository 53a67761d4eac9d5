//! The `[explore]` table: exploration, and its check.

use serde::{Deserialize, Serialize};

use goalbabble::explore::{ExploreParams, PathLength};

use super::{check_nonneg, invalid, is_zero, ConfigError};

/// The `[explore]` table (docs/design.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawExplore {
    /// `σ` of the exploratory noise.
    pub sigma: f64,
    /// `σ_Δ` of its random walk.
    pub sigma_delta: f64,
    /// Intermediate targets per path `L`.
    pub path_steps: usize,
    /// When > 0: `L = ceil(distance / step_length)` instead of `path_steps`.
    pub step_length: f64,
    /// Probability of a home return after a goal trial.
    pub p_home: f64,
    /// Samples of a home return.
    pub home_steps: usize,
    /// Cap on `w_eff` in units of the arm's size per rad (`inf`: none, the paper's presets; written
    /// `"inf"` in JSON). 2 in goalbabble's defaults: a real step has `w_eff ≲ 1`, so the cap clips
    /// only noise-dominated steps at joint limits, where uncapped runs diverged (CHANGELOG.md, "Measurements up to 0.2.0").
    #[schemars(with = "f64")]
    #[serde(with = "goalbabble::nonfinite")]
    pub w_eff_cap: f64,
    /// No longer a setting (`ExploreParams::MAX_CONSECUTIVE_REFUSALS`): read only to accept
    /// configs that write that value.
    #[schemars(skip)]
    #[serde(default, skip_serializing)]
    pub max_consecutive_refusals: Option<usize>,
    /// Perturb the last step of a path (at the goal) too; `false` makes the trial's error the
    /// estimate's own error at the goal.
    pub noise_at_goal: bool,
    /// Observed positions farther than this from the home's hand position (m) are refused like a
    /// non-finite reading; 0 (the default): 10 × the arm's reach.
    #[serde(default)]
    pub plausible_distance: f64,
    /// Probability of a noise-free probe trial, whose error is the goal's competence (0: none).
    #[schemars(extend("default" = 0.0))]
    #[serde(default, skip_serializing_if = "is_zero")]
    pub probe: f64,
    /// Competence-adaptive noise: a trial's noise is scaled by `clamp(ε_i / reference_error,
    /// 0.2, 1)` (in units of `scale`; 0: off; `ExploreParams::NOISE_FLOOR`).
    #[schemars(extend("default" = 0.0))]
    #[serde(default, skip_serializing_if = "is_zero")]
    pub reference_error: f64,
    /// Each joint's factor on the exploratory noise, in `[0, 1]`, one per joint (empty: 1 for
    /// every joint). `goalbabble init` writes 0.1 for a joint that moves the hand as much as the
    /// main joints but is not needed to span the hand's space (the upper-arm roll of a 7-joint
    /// arm), whose noise mostly swivels the arm about its own hand (docs/design.md §12).
    #[schemars(extend("default" = []))]
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joint_noise: Vec<f64>,
    /// No longer a setting (the floor is `ExploreParams::NOISE_FLOOR`): read only to accept
    /// configs that write that value.
    #[schemars(skip)]
    #[serde(default, skip_serializing)]
    pub noise_floor: Option<f64>,
}

impl RawExplore {
    /// The checked exploration with its lengths in metres (`scale`: the arm's size), and the
    /// plausible distance (m; 0 in the table: 10 × `reach`).
    pub(super) fn check(&self, scale: f64, reach: f64, m: usize) -> Result<(ExploreParams, f64), ConfigError> {
        let e = self;
        if !e.joint_noise.is_empty() && e.joint_noise.len() != m {
            return invalid(format!(
                "explore.joint_noise should have one factor per joint ({m}), but has {}",
                e.joint_noise.len()
            ));
        }
        if let Some((j, v)) = e
            .joint_noise
            .iter()
            .enumerate()
            .find(|(_, v)| !(0.0..=1.0).contains(*v))
        {
            return invalid(format!(
                "explore.joint_noise: joint {}'s factor should be in [0, 1], but is {}",
                j + 1,
                goalbabble::echo::number(*v)
            ));
        }
        if e.path_steps == 0 {
            return invalid("explore.path_steps should be >= 1, but is 0");
        }
        check_nonneg("explore.step_length", e.step_length)?;
        if e.w_eff_cap.is_nan() || e.w_eff_cap <= 0.0 {
            return invalid(format!(
                "explore.w_eff_cap should be > 0 (inf for no cap), but is {}",
                e.w_eff_cap
            ));
        }
        let explore = ExploreParams {
            sigma: e.sigma,
            sigma_delta: e.sigma_delta,
            path: if e.step_length > 0.0 {
                PathLength::StepLength(e.step_length)
            } else {
                PathLength::Fixed(e.path_steps)
            },
            p_home: e.p_home,
            home_steps: e.home_steps,
            w_eff_cap: if e.w_eff_cap.is_finite() {
                Some(e.w_eff_cap)
            } else {
                None
            },
            noise_at_goal: e.noise_at_goal,
            probe: e.probe,
            reference_error: e.reference_error,
        };
        if let Some(f) = e.noise_floor.filter(|f| *f != ExploreParams::NOISE_FLOOR) {
            return invalid(format!(
                    "explore.noise_floor = {f} is no longer a setting: competence-adaptive noise never goes below {} of the full noise (docs/design.md §12); remove the line",
                    ExploreParams::NOISE_FLOOR
                ));
        }
        goalbabble::params::retired(
            "explore.max_consecutive_refusals",
            e.max_consecutive_refusals,
            ExploreParams::MAX_CONSECUTIVE_REFUSALS,
            "a run stops after this many refused commands in a row",
        )
        .map_err(ConfigError::Invalid)?;
        explore.check()?;
        let explore = explore.scaled(scale);
        check_nonneg("explore.plausible_distance", e.plausible_distance)?;
        let plausible_distance = if e.plausible_distance > 0.0 {
            e.plausible_distance
        } else {
            10.0 * reach.max(0.1)
        };
        Ok((explore, plausible_distance))
    }
}
