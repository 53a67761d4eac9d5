//! Exploration of online goal babbling (Rolf, Steil, Gienger 2010; docs/design.md §4): structured
//! exploratory noise, target paths, the `w_dir · w_eff` sample weights (eq. 6) and their
//! parameters. The loop that uses them is [`crate::GoalBabbler`].

pub mod noise;
pub mod path;
pub mod weight;

use serde::{Deserialize, Serialize};

use crate::params::{non_negative, positive, require, unit, ParamError};
pub use noise::ExploratoryNoise;
pub use path::PathLength;

/// Exploration parameters (plain data; [`ExploreParams::check`] validates them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ExploreFile")]
pub struct ExploreParams {
    /// `σ`: standard deviation of every entry of `A_t`, `b_t` (rad per m, rad).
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_eff_cap: Option<f64>,
    /// Whether the last step of a path (the goal itself) is perturbed too. Without noise there,
    /// the trial's error `‖x⁺ − g_i‖` is the inverse estimate's own error at the goal, which the
    /// goal selectors learn from; the step is still executed, learned and counted.
    pub noise_at_goal: bool,
    /// Probability that a goal trial is a *probe*: no noise on any of its steps, so its error
    /// `‖x⁺ − g_i‖` is the estimate's own error at the goal, kept as that goal's competence
    /// `ε_i` (docs/design.md §12; 0: no probes, the paper).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub probe: f64,
    /// Competence-adaptive noise: the noise of a trial towards goal `i` is scaled by
    /// `clamp(ε_i / reference_error, NOISE_FLOOR, 1)` ([`ExploreParams::NOISE_FLOOR`]), where `ε_i` is the goal's last probe error
    /// (unknown: 1). In units of the arm's size (`GoalBabblerParams::scale`); 0: off (the paper).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub reference_error: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// [`ExploreParams`] as files may hold it: `max_consecutive_refusals` was a setting.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExploreFile {
    sigma: f64,
    sigma_delta: f64,
    path: PathLength,
    p_home: f64,
    home_steps: usize,
    #[serde(default)]
    w_eff_cap: Option<f64>,
    #[serde(default)]
    max_consecutive_refusals: Option<usize>,
    noise_at_goal: bool,
    #[serde(default)]
    probe: f64,
    #[serde(default)]
    reference_error: f64,
}

impl TryFrom<ExploreFile> for ExploreParams {
    type Error = String;

    fn try_from(f: ExploreFile) -> Result<Self, String> {
        crate::params::retired(
            "explore.max_consecutive_refusals",
            f.max_consecutive_refusals,
            ExploreParams::MAX_CONSECUTIVE_REFUSALS,
            "a run stops after this many refused commands in a row",
        )?;
        Ok(Self {
            sigma: f.sigma,
            sigma_delta: f.sigma_delta,
            path: f.path,
            p_home: f.p_home,
            home_steps: f.home_steps,
            w_eff_cap: f.w_eff_cap,
            noise_at_goal: f.noise_at_goal,
            probe: f.probe,
            reference_error: f.reference_error,
        })
    }
}

impl Default for ExploreParams {
    /// docs/design.md §10's calibration on the paper's 10R arm (a ~1 m arm): `σ = 0.1`,
    /// `σ_Δ = 0.06`, paths of 10 steps, home returns after 10 % of the trials (10 steps), no
    /// `w_eff` cap, noise on the goal step, no probes, no competence-adaptive noise.
    fn default() -> Self {
        Self {
            sigma: 0.1,
            sigma_delta: 0.06,
            path: PathLength::Fixed(10),
            p_home: 0.1,
            home_steps: 10,
            w_eff_cap: None,
            noise_at_goal: true,
            probe: 0.0,
            reference_error: 0.0,
        }
    }
}

impl ExploreParams {
    /// The smallest noise factor of competence-adaptive noise: a fifth of the full noise even
    /// where the estimate is good, so that exploration never stops (one value in every preset and
    /// `init`'s configs).
    pub const NOISE_FLOOR: f64 = 0.2;

    /// Refused or failed commands in a row after which the babbler stops with
    /// [`crate::BabblerError::TooManyRefusals`]: a robot that refuses this many in a row is not
    /// going to be learned from (one value in every preset and `init`'s configs).
    pub const MAX_CONSECUTIVE_REFUSALS: usize = 100;

    /// goalbabble's defaults (those of the preset `planar10`, docs/design.md §12): `σ = 0.1` (rad
    /// per unit of size), `σ_Δ = 0.2`, one-step trials, home returns after 10 % of the trials (5
    /// steps), `w_eff` capped at 2 (in units of size per rad: only noise-dominated steps reach it,
    /// docs/design.md §4), probes 0.1, competence-adaptive noise with `reference_error = 0.02`
    /// (in units of size) and floor 0.2.
    pub fn recommended() -> Self {
        Self {
            sigma_delta: 0.2,
            path: PathLength::Fixed(1),
            home_steps: 5,
            w_eff_cap: Some(2.0),
            probe: 0.1,
            reference_error: 0.02,
            ..Self::default()
        }
    }

    /// These parameters with the path's step length given in units of `size` metres converted to
    /// metres (the other values are already relative to [`crate::GoalBabblerParams::scale`]).
    pub fn scaled(mut self, size: f64) -> Self {
        if let PathLength::StepLength(s) = self.path {
            self.path = PathLength::StepLength(s * size);
        }
        self
    }

    /// Checks every parameter.
    pub fn check(&self) -> Result<(), ParamError> {
        non_negative("explore.sigma", self.sigma)?;
        non_negative("explore.sigma_delta", self.sigma_delta)?;
        match self.path {
            PathLength::Fixed(l) => require("explore.path_steps", l as f64, l >= 1, ">= 1")?,
            PathLength::StepLength(s) => positive("explore.step_length", s)?,
        }
        unit("explore.p_home", self.p_home)?;
        require(
            "explore.home_steps",
            self.home_steps as f64,
            self.home_steps >= 1,
            ">= 1",
        )?;
        if let Some(cap) = self.w_eff_cap {
            positive("explore.w_eff_cap", cap)?;
        }
        unit("explore.probe", self.probe)?;
        non_negative("explore.reference_error", self.reference_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_that_write_the_retired_refusal_limit_are_read_with_its_value_only() {
        let json = serde_json::to_string(&ExploreParams::recommended()).unwrap();
        assert!(!json.contains("max_consecutive_refusals"), "{json}");
        let with = |n: usize| json.replacen('{', &format!("{{\"max_consecutive_refusals\": {n}, "), 1);
        let back: ExploreParams = serde_json::from_str(&with(100)).unwrap();
        assert_eq!(back, ExploreParams::recommended());
        let e = serde_json::from_str::<ExploreParams>(&with(3)).unwrap_err().to_string();
        assert!(
            e.contains("explore.max_consecutive_refusals = 3 is no longer a setting"),
            "{e}"
        );
        assert!(serde_json::from_str::<ExploreParams>(&json.replacen('{', "{\"typo\": 1, ", 1)).is_err());
    }
}
