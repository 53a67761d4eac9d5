//! Target-set tables (`[train_targets]`, `[test_targets]`: [`RawTargets`]) and their checked form
//! ([`TargetSource`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use goalbabble::body::{Kinematics, Workspace};
use goalbabble::goal::{Region, TargetSpec};

use super::{check_pos, invalid, ConfigError};
use crate::points;

/// A target set table (`[train_targets]`, `[test_targets]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawTargets {
    /// Explicit points.
    List {
        /// The points, each with `n` coordinates.
        points: Vec<Vec<f64>>,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Points from a CSV file (one row per point, `n` columns, optional header), relative to the
    /// config file's folder.
    Csv {
        /// The file.
        path: PathBuf,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Grid points of the given spacing inside a region.
    Grid {
        /// The region.
        region: Region,
        /// Grid spacing (m).
        spacing: f64,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
    /// Uniform random points in a region.
    Random {
        /// The region.
        region: Region,
        /// How many.
        count: usize,
        /// Drop points the body cannot reach (and draw until `count` reachable ones are found).
        reachable_only: bool,
    },
    /// The workspace an experimenter shows by moving the arm (the paper's Sec. IV-B): the box
    /// around the hand positions of the demonstrated `postures`, filled with a grid of `spacing`
    /// (`fill = "grid"`) or with `count` uniform random points (`fill = "random"`).
    Demonstration {
        /// Joint vectors the arm was moved through (rad).
        postures: Vec<Vec<f64>>,
        /// `"grid"` or `"random"`.
        fill: Fill,
        /// Grid spacing (m), for `fill = "grid"` (default 0.1).
        #[serde(default = "default_spacing")]
        spacing: f64,
        /// Number of random points, for `fill = "random"` (default 100).
        #[serde(default = "default_count")]
        count: usize,
        /// Drop points the body cannot reach.
        reachable_only: bool,
    },
}

/// How a demonstrated workspace is filled with targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Fill {
    /// A grid of `spacing`.
    Grid,
    /// `count` uniform random points.
    Random,
}

fn default_spacing() -> f64 {
    0.1
}
fn default_count() -> usize {
    100
}

/// A target set as checked: how to make it, and whether to keep only reachable points.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSource {
    /// The points or the generator.
    pub spec: TargetSpec,
    /// Drop unreachable points.
    pub reachable_only: bool,
}

impl RawTargets {
    pub(super) fn check(
        &self,
        field: &str,
        model: &dyn Kinematics,
        workspace: &Workspace,
        base_dir: &Path,
    ) -> Result<TargetSource, ConfigError> {
        let n = model.n();
        let region_err = |e: goalbabble::goal::TargetError| ConfigError::Invalid(e.to_string());
        let (spec, reachable_only) = match self {
            RawTargets::Demonstration {
                postures,
                fill,
                spacing,
                count,
                reachable_only,
            } => {
                if postures.is_empty() {
                    return invalid(format!(
                        "{field}.postures is empty, but a demonstration needs at least one posture"
                    ));
                }
                let (mut lo, mut hi) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
                let mut x = vec![0.0; n];
                for (i, q) in postures.iter().enumerate() {
                    model
                        .fk(q, &mut x)
                        .map_err(|e| ConfigError::Invalid(format!("{field}.postures[{i}]: {e}")))?;
                    for k in 0..n {
                        lo[k] = lo[k].min(x[k]);
                        hi[k] = hi[k].max(x[k]);
                    }
                }
                if let Some(k) = (0..n).find(|&k| hi[k] - lo[k] < 1e-6) {
                    return invalid(format!(
                        "{field}.postures span no volume: every hand position has coordinate {k} = {}",
                        lo[k]
                    ));
                }
                let region = Region::Box { min: lo, max: hi };
                match fill {
                    Fill::Grid => {
                        check_pos(&format!("{field}.spacing"), *spacing)?;
                        (
                            TargetSpec::Grid {
                                region,
                                spacing: *spacing,
                            },
                            *reachable_only,
                        )
                    }
                    Fill::Random if (1..=1_000_000).contains(count) => {
                        (TargetSpec::Random { region, count: *count }, *reachable_only)
                    }
                    Fill::Random => {
                        return invalid(format!("{field}.count should be between 1 and 1000000, but is {count}"))
                    }
                }
            }
            RawTargets::List { points, reachable_only } => {
                check_points(field, points, n)?;
                (TargetSpec::List(points.clone()), *reachable_only)
            }
            RawTargets::Csv { path, reachable_only } => {
                let full = if path.is_absolute() {
                    path.clone()
                } else {
                    base_dir.join(path)
                };
                let pts = points::read_file(&full, Some(n)).map_err(|e| ConfigError::File {
                    field: format!("{field}.path"),
                    message: e.to_string(),
                })?;
                check_points(field, &pts, n)?;
                (TargetSpec::List(pts), *reachable_only)
            }
            RawTargets::Grid {
                region,
                spacing,
                reachable_only,
            } => {
                region.check(&format!("{field}.region"), n).map_err(region_err)?;
                check_pos(&format!("{field}.spacing"), *spacing)?;
                (
                    TargetSpec::Grid {
                        region: region.clone(),
                        spacing: *spacing,
                    },
                    *reachable_only,
                )
            }
            RawTargets::Random {
                region,
                count,
                reachable_only,
            } => {
                region.check(&format!("{field}.region"), n).map_err(region_err)?;
                if *count == 0 || *count > 1_000_000 {
                    return invalid(format!("{field}.count should be between 1 and 1000000, but is {count}"));
                }
                (
                    TargetSpec::Random {
                        region: region.clone(),
                        count: *count,
                    },
                    *reachable_only,
                )
            }
        };
        check_units(field, &spec, workspace)?;
        Ok(TargetSource { spec, reachable_only })
    }
}

/// The hint for numbers that are not metres.
const UNITS: &str = "goalbabble takes metres: are the numbers in millimetres (1 mm = 0.001 m) or centimetres?";

/// Refuses a target set that lies far beyond what the arm can reach (a likely unit mistake).
fn check_units(field: &str, spec: &TargetSpec, ws: &Workspace) -> Result<(), ConfigError> {
    let reach = ws.reach.max(1e-3);
    match spec {
        TargetSpec::Grid { region, .. } | TargetSpec::Random { region, .. } => {
            let (lo, hi) = region.bounds();
            let extent = lo.iter().zip(&hi).map(|(a, b)| b - a).fold(0.0, f64::max);
            if extent > 20.0 * reach {
                return invalid(format!(
                    "{field}.region spans {extent} m, far more than the arm reaches (its hand stays within {}); {UNITS}",
                    ws.describe()
                ));
            }
            if !ws.overlaps(&lo, &hi, 0.1 * reach) {
                return invalid(format!(
                    "{field}.region lies outside everything the arm can reach (its hand stays within {}); is it in the arm's root frame? {UNITS}",
                    ws.describe()
                ));
            }
        }
        TargetSpec::List(points) => {
            let near = |p: &Vec<f64>| {
                let d = goalbabble::distance(p, &vec![0.0; p.len()]);
                d <= 3.0 * reach
            };
            if !points.iter().any(near) {
                return invalid(format!(
                    "{field}: every point lies more than 3 × the arm's reach from its base (its hand stays within {}); {UNITS}",
                    ws.describe()
                ));
            }
        }
    }
    Ok(())
}

fn check_points(field: &str, points: &[Vec<f64>], n: usize) -> Result<(), ConfigError> {
    if points.is_empty() {
        return invalid(format!("{field} is empty, but a target set needs at least one point"));
    }
    for (i, p) in points.iter().enumerate() {
        if p.len() != n {
            return invalid(format!(
                "{field} point {i} should have {n} coordinates (the body's task space), but has {}",
                p.len()
            ));
        }
        if let Some(v) = p.iter().find(|v| !v.is_finite()) {
            return invalid(format!("{field} point {i} should be finite, but has {v}"));
        }
    }
    Ok(())
}
