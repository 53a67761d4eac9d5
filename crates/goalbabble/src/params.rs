//! Checked hyperparameters (linfa's `ParamGuard` pattern): every parameter type is plain data with
//! a `check()` that names the parameter, its value and what was expected. [`ParamError`] is the
//! error those checks share; the names are the config's dotted field names (`explore.sigma`).

use thiserror::Error;

/// A parameter out of its range: "explore.sigma should be finite and >= 0, but is -1".
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{name} should be {expected}, but is {}", crate::echo::number(*value))]
pub struct ParamError {
    /// The parameter, as the config names it.
    pub name: &'static str,
    /// Its value (counts are shown as numbers too).
    pub value: f64,
    /// What it should be.
    pub expected: &'static str,
}

/// Checks `value` with `ok`, or names it.
pub(crate) fn require(name: &'static str, value: f64, ok: bool, expected: &'static str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError { name, value, expected })
    }
}

/// `value` finite and > 0.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), ParamError> {
    require(name, value, value.is_finite() && value > 0.0, "finite and > 0")
}

/// `value` finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<(), ParamError> {
    require(name, value, value.is_finite() && value >= 0.0, "finite and >= 0")
}

/// `value` in [0, 1].
pub(crate) fn unit(name: &'static str, value: f64) -> Result<(), ParamError> {
    require(name, value, (0.0..=1.0).contains(&value), "in [0, 1]")
}

/// A setting that is now a constant: a file may still write it, as long as it writes the
/// constant's value (`Err` names the line to remove, for serde's `try_from`).
pub fn retired<T: PartialEq + std::fmt::Display>(
    name: &str,
    value: Option<T>,
    fixed: T,
    reason: &str,
) -> Result<(), String> {
    match value {
        Some(v) if v != fixed => Err(format!(
            "{name} = {v} is no longer a setting: {reason} ({fixed}); remove the line"
        )),
        _ => Ok(()),
    }
}
