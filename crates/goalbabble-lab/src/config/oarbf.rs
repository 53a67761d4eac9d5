//! The `[oarbf]` table: which associative network learns alongside the LLM, and its check.

use serde::{Deserialize, Serialize};

use goalbabble::learner::{NeuronInit, OarbfParams};

use super::{check_nonneg, check_pos, invalid, ConfigError};

/// The `[oarbf]` table: which OARBF learns alongside the LLM (docs/design.md §6, §14), by its
/// `kind`; without the table (or with `kind = "none"`), none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawOarbf {
    /// No OARBF.
    None {},
    /// The paper's network (eqs. 8–10): a neuron with every LLM prototype, constant outputs
    /// learned by the gradient step with the LLM's `η`, fixed-point queries (tolerance 1e-6, 200
    /// iterations).
    Paper {
        /// `β_x` of the activations in normalised units (`β_q = (n/m) β_x`).
        #[serde(default = "default_beta_x")]
        beta_x: f64,
        /// Output weights of a new neuron: `"copy_nearest"` (the paper's rule) or `"sample"`.
        #[serde(default = "default_init")]
        init: NeuronInit,
        /// How its inputs are normalised and its epochs validated.
        #[serde(flatten)]
        common: OarbfCommon,
    },
    /// goalbabble's network: its own growth, local linear outputs each fitted by its own RLS,
    /// centres that follow the samples, recycling of unused neurons at a full budget, damped
    /// Gauss–Newton queries (tolerance 1e-4, 50 steps); its constants and their reasons are in
    /// docs/design.md §14.
    Goalbabble {
        /// The size budget: no neuron is grown beyond this many, not even at a new phase's home;
        /// the existing ones go on learning and moving, and a novel sample takes over the least
        /// used one (at least 1; absent: no limit; 100 in `planar10-agb` and `planar10-agb-interest`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_neurons: Option<usize>,
        /// How its inputs are normalised and its epochs validated.
        #[serde(flatten)]
        common: OarbfCommon,
    },
}

impl Default for RawOarbf {
    fn default() -> Self {
        RawOarbf::None {}
    }
}

impl RawOarbf {
    pub(super) fn is_none(&self) -> bool {
        *self == RawOarbf::None {}
    }
}

fn default_beta_x() -> f64 {
    5.0
}

fn default_init() -> NeuronInit {
    NeuronInit::CopyNearest
}

/// The `[oarbf]` settings both networks have: the normalisation of their inputs and the cost of
/// validating them every epoch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct OarbfCommon {
    /// The task bounds for the normalisation: the box around all targets and home positions,
    /// widened by this much on every side (m).
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// The joint bounds for the normalisation: absent, the joint limits (docs/design.md §6); a
    /// value, the box around every phase's home posture widened by this much (rad), within the
    /// limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_margin: Option<f64>,
    /// Each epoch's validation of the OARBF (docs/design.md §14: epoch 0, every ⌈epochs / 25⌉-th
    /// and each phase's last) queries it from every home on at most this many training targets,
    /// evenly spaced (the final evaluation queries them all).
    #[serde(default = "default_epoch_targets")]
    pub epoch_targets: usize,
}

fn default_margin() -> f64 {
    0.1
}

fn default_epoch_targets() -> usize {
    16
}

/// The checked `[oarbf]` table.
#[derive(Debug, Clone, PartialEq)]
pub struct OarbfConfig {
    /// Which network (the paper's `η` is the LLM's).
    pub params: OarbfParams,
    /// Margin of the task bounds (m).
    pub margin: f64,
    /// Margin of the joint bounds around the home postures (rad); `None`: the joint limits.
    pub joint_margin: Option<f64>,
    /// Most training targets of each epoch's feedback validation.
    pub epoch_targets: usize,
}

impl RawOarbf {
    /// The checked network; `llm_eta` is the paper's network's rate (the LLM's).
    pub(super) fn check(&self, llm_eta: f64) -> Result<Option<OarbfConfig>, ConfigError> {
        let oarbf = match self {
            RawOarbf::None {} => None,
            RawOarbf::Paper { beta_x, init, common } => Some((OarbfParams::paper(llm_eta, *beta_x, *init), common)),
            RawOarbf::Goalbabble { max_neurons, common } => Some((OarbfParams::goalbabble(*max_neurons), common)),
        };
        Ok(match oarbf {
            None => None,
            Some((params, c)) => {
                params.check()?;
                if c.epoch_targets == 0 {
                    return invalid("oarbf.epoch_targets should be at least 1, but is 0");
                }
                check_nonneg("oarbf.margin", c.margin)?;
                if let Some(jm) = c.joint_margin {
                    check_pos("oarbf.joint_margin", jm)?;
                }
                Some(OarbfConfig {
                    params,
                    margin: c.margin,
                    joint_margin: c.joint_margin,
                    epoch_targets: c.epoch_targets,
                })
            }
        })
    }
}
