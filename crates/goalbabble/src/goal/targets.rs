//! Target sets: explicit points, or generated in a region (a grid, or uniform random points),
//! optionally keeping only the points the body can reach.

use rand::Rng as _;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::body::ik::{self, ReachSearch};
use crate::body::Kinematics;
use crate::distance;
use crate::rng::Rng;

/// Errors while building a target set.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum TargetError {
    /// A target has the wrong number of coordinates.
    #[error("target {index} has {got} coordinates, but the body's task space has {expected}")]
    Dimension {
        /// Index of the target.
        index: usize,
        /// Task dimensions.
        expected: usize,
        /// Coordinates given.
        got: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("target {index} has a non-finite coordinate {value}")]
    NonFinite {
        /// Index of the target.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Nothing is left (no points given, or none reachable).
    #[error("the target set is empty: {0}")]
    Empty(String),
    /// The region does not fit the task space.
    #[error("{0}")]
    Region(String),
}

/// A region of the task space to generate targets in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Region {
    /// An axis-aligned box `[min, max]` (any `n`).
    Box {
        /// Lower corner.
        min: Vec<f64>,
        /// Upper corner.
        max: Vec<f64>,
    },
    /// A spherical shell `r_min ≤ ‖x − center‖ ≤ r_max` (any `n`).
    Ball {
        /// Centre.
        center: Vec<f64>,
        /// Inner radius (≥ 0).
        r_min: f64,
        /// Outer radius (> r_min).
        r_max: f64,
    },
    /// A planar annulus sector: `r_min ≤ ‖x − center‖ ≤ r_max` and polar angle in
    /// `[angle_min, angle_max]` (radians, from the x axis; `n = 2`).
    Annulus {
        /// Centre.
        center: Vec<f64>,
        /// Inner radius.
        r_min: f64,
        /// Outer radius.
        r_max: f64,
        /// Smallest polar angle (rad).
        angle_min: f64,
        /// Largest polar angle (rad).
        angle_max: f64,
    },
}

impl Region {
    /// Task dimensions of the region.
    pub fn n(&self) -> usize {
        match self {
            Region::Box { min, .. } => min.len(),
            Region::Ball { center, .. } | Region::Annulus { center, .. } => center.len(),
        }
    }

    /// Checks the region's own consistency; `field` names it in messages.
    pub fn check(&self, field: &str, n: usize) -> Result<(), TargetError> {
        let bad = |msg: String| Err(TargetError::Region(format!("{field}.{msg}")));
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        match self {
            Region::Box { min, max } => {
                if min.len() != n || max.len() != n {
                    return bad(format!(
                        "min and max should have {n} coordinates (the task space), but have {} and {}",
                        min.len(),
                        max.len()
                    ));
                }
                if !finite(min) || !finite(max) {
                    return bad("min and max should be finite".into());
                }
                if let Some(i) = (0..n).find(|&i| min[i] >= max[i]) {
                    return bad(format!("max[{i}] should be > min[{i}] ({}), but is {}", min[i], max[i]));
                }
            }
            Region::Ball { center, r_min, r_max }
            | Region::Annulus {
                center, r_min, r_max, ..
            } => {
                if center.len() != n {
                    return bad(format!(
                        "center should have {n} coordinates (the task space), but has {}",
                        center.len()
                    ));
                }
                if !finite(center) {
                    return bad("center should be finite".into());
                }
                if !(r_min.is_finite() && *r_min >= 0.0) {
                    return bad(format!("r_min should be >= 0, but is {r_min}"));
                }
                if !(r_max.is_finite() && r_max > r_min) {
                    return bad(format!("r_max should be > r_min ({r_min}), but is {r_max}"));
                }
                if let Region::Annulus {
                    angle_min, angle_max, ..
                } = self
                {
                    if n != 2 {
                        return bad(format!(
                            "shape \"annulus\" is planar, but the task space has {n} dimensions"
                        ));
                    }
                    if !(angle_min.is_finite() && angle_max.is_finite() && angle_max > angle_min) {
                        return bad(format!(
                            "angle_max should be > angle_min ({angle_min}), but is {angle_max}"
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Whether `x` lies in the region.
    pub fn contains(&self, x: &[f64]) -> bool {
        match self {
            Region::Box { min, max } => x.iter().zip(min).zip(max).all(|((v, lo), hi)| v >= lo && v <= hi),
            Region::Ball { center, r_min, r_max } => {
                let r = distance(x, center);
                r >= *r_min && r <= *r_max
            }
            Region::Annulus {
                center,
                r_min,
                r_max,
                angle_min,
                angle_max,
            } => {
                let r = distance(x, center);
                if r < *r_min || r > *r_max {
                    return false;
                }
                let a = (x[1] - center[1]).atan2(x[0] - center[0]);
                // Accept the angle in any 2π turn that falls inside the interval.
                let tau = std::f64::consts::TAU;
                let k = ((angle_min - a) / tau).ceil();
                let a = a + k * tau;
                a >= *angle_min - 1e-12 && a <= *angle_max + 1e-12
            }
        }
    }

    /// The bounding box `(min, max)`.
    pub fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Region::Box { min, max } => (min.clone(), max.clone()),
            Region::Ball { center, r_max, .. } | Region::Annulus { center, r_max, .. } => (
                center.iter().map(|c| c - r_max).collect(),
                center.iter().map(|c| c + r_max).collect(),
            ),
        }
    }
}

/// How a target set is made.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetSpec {
    /// Exactly these points.
    List(Vec<Vec<f64>>),
    /// The points of a grid with the given spacing (anchored at the region's lower bound, centred
    /// in its bounding box) that lie in the region.
    Grid {
        /// The region.
        region: Region,
        /// Grid spacing (m).
        spacing: f64,
    },
    /// `count` points drawn uniformly from the region.
    Random {
        /// The region.
        region: Region,
        /// How many points.
        count: usize,
    },
}

/// A finite set of targets in an `n`-dimensional task space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Targets {
    n: usize,
    points: Vec<f64>,
}

impl Targets {
    /// A target set from points, each with `n` finite coordinates; must not be empty.
    pub fn new(n: usize, points: &[Vec<f64>]) -> Result<Self, TargetError> {
        if points.is_empty() {
            return Err(TargetError::Empty("no targets were given".into()));
        }
        let mut flat = Vec::with_capacity(points.len() * n);
        for (index, p) in points.iter().enumerate() {
            if p.len() != n {
                return Err(TargetError::Dimension {
                    index,
                    expected: n,
                    got: p.len(),
                });
            }
            if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
                return Err(TargetError::NonFinite { index, value });
            }
            flat.extend_from_slice(p);
        }
        Ok(Self { n, points: flat })
    }

    /// Task dimensions `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Whether a (saved) set is well formed: `n ≥ 1`, at least one point, all finite.
    pub fn is_valid(&self) -> bool {
        self.n > 0
            && !self.points.is_empty()
            && self.points.len().is_multiple_of(self.n)
            && self.points.iter().all(|v| v.is_finite())
    }

    /// Number of targets.
    pub fn len(&self) -> usize {
        self.points.len() / self.n
    }

    /// Whether there are no targets (never true for a constructed set).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Target `i`.
    pub fn get(&self, i: usize) -> &[f64] {
        &self.points[i * self.n..(i + 1) * self.n]
    }

    /// At most `k` of the targets (at least one), evenly spaced in their order: target
    /// `i · len / k` for `i < k`; all of them when there are no more than `k`.
    pub fn evenly_spaced(&self, k: usize) -> Targets {
        let k = k.min(self.len()).max(1);
        let mut points = Vec::with_capacity(k * self.n);
        for i in 0..k {
            points.extend_from_slice(self.get(i * self.len() / k));
        }
        Targets { n: self.n, points }
    }

    /// All targets in order.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.points.chunks_exact(self.n)
    }

    /// Builds a target set from a spec. With `reachable` set to a model, points the model cannot
    /// reach (numerical IK within the joint limits, to 0.1 mm) are dropped; random points are then
    /// drawn until `count` reachable ones are found (at most `200 · count` draws).
    pub fn generate(
        spec: &TargetSpec,
        n: usize,
        reachable: Option<&dyn Kinematics>,
        rng: &mut Rng,
    ) -> Result<Self, TargetError> {
        let search = ReachSearch::default();
        let keep = |p: &[f64], rng: &mut Rng| reachable.is_none_or(|k| ik::solve(k, p, &search, rng).is_some());
        let points = match spec {
            TargetSpec::List(points) => {
                let set = Self::new(n, points)?;
                let kept: Vec<Vec<f64>> = set.iter().filter(|p| keep(p, rng)).map(<[f64]>::to_vec).collect();
                if kept.is_empty() {
                    return Err(TargetError::Empty(format!(
                        "none of the {} listed targets is reachable",
                        set.len()
                    )));
                }
                kept
            }
            TargetSpec::Grid { region, spacing } => {
                region.check("region", n)?;
                let (lo, hi) = region.bounds();
                let counts: Vec<usize> = lo
                    .iter()
                    .zip(&hi)
                    .map(|(a, b)| (((b - a) / spacing).floor() as usize).saturating_add(1))
                    .collect();
                let total: usize = counts.iter().fold(1usize, |a, &c| a.saturating_mul(c));
                if total > 1_000_000 {
                    return Err(TargetError::Region(format!(
                        "a grid of spacing {spacing} m has {total} points (at most 1000000): is the spacing or the region in other units than metres?"
                    )));
                }
                let mut out = Vec::new();
                let mut idx = vec![0usize; n];
                let mut p = vec![0.0; n];
                for _ in 0..total {
                    for d in 0..n {
                        // Centre the grid in the bounding box.
                        let span = (counts[d] - 1) as f64 * spacing;
                        let margin = 0.5 * ((hi[d] - lo[d]) - span);
                        p[d] = lo[d] + margin + idx[d] as f64 * spacing;
                    }
                    if region.contains(&p) && keep(&p, rng) {
                        out.push(p.clone());
                    }
                    for d in 0..n {
                        idx[d] += 1;
                        if idx[d] < counts[d] {
                            break;
                        }
                        idx[d] = 0;
                    }
                }
                if out.is_empty() {
                    return Err(TargetError::Empty(format!(
                        "no grid point of spacing {spacing} in the region is reachable"
                    )));
                }
                out
            }
            TargetSpec::Random { region, count } => {
                region.check("region", n)?;
                let (lo, hi) = region.bounds();
                let mut out = Vec::with_capacity(*count);
                let mut draws = 0usize;
                while out.len() < *count {
                    if draws >= 200 * count {
                        return Err(TargetError::Empty(format!(
                            "only {} of {count} random targets found in {draws} draws: the region is mostly unreachable",
                            out.len()
                        )));
                    }
                    draws += 1;
                    let p: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| rng.random_range(*a..=*b)).collect();
                    if region.contains(&p) && keep(&p, rng) {
                        out.push(p);
                    }
                }
                out
            }
        };
        Self::new(n, &points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, PlanarArm};
    use crate::rng::{stream, Stream};

    fn half_annulus() -> Region {
        Region::Annulus {
            center: vec![0.0, 0.0],
            r_min: 0.3,
            r_max: 0.9,
            angle_min: 0.0,
            angle_max: std::f64::consts::PI,
        }
    }

    #[test]
    fn grid_in_a_half_annulus() {
        let mut rng = stream(0, 0, Stream::Targets);
        let t = Targets::generate(
            &TargetSpec::Grid {
                region: half_annulus(),
                spacing: 0.1,
            },
            2,
            None,
            &mut rng,
        )
        .unwrap();
        // Area π/2 (0.81 − 0.09) ≈ 1.13 m² at 0.01 m² per point.
        assert!((100..=130).contains(&t.len()), "{}", t.len());
        for p in t.iter() {
            assert!(half_annulus().contains(p));
        }
    }

    #[test]
    fn random_points_are_reachable_and_in_the_region() {
        let arm = PlanarArm::new(
            vec![0.3, 0.3],
            0.0,
            JointLimits::new(vec![-0.5, -2.0], vec![0.5, 2.0]).unwrap(),
        )
        .unwrap();
        let mut rng = stream(0, 0, Stream::Targets);
        let region = Region::Ball {
            center: vec![0.0, 0.0],
            r_min: 0.0,
            r_max: 0.6,
        };
        let t = Targets::generate(
            &TargetSpec::Random {
                region: region.clone(),
                count: 30,
            },
            2,
            Some(&arm),
            &mut rng,
        )
        .unwrap();
        assert_eq!(t.len(), 30);
        for p in t.iter() {
            // Base joint within ±0.5 rad: points behind the base are out of reach.
            assert!(p[0] > 0.0, "{p:?} should not be reachable");
            assert!(region.contains(p));
        }
    }

    #[test]
    fn errors_name_what_is_wrong() {
        assert_eq!(
            Targets::new(2, &[vec![0.0, 1.0], vec![1.0]]).unwrap_err(),
            TargetError::Dimension {
                index: 1,
                expected: 2,
                got: 1
            }
        );
        assert!(matches!(Targets::new(2, &[]), Err(TargetError::Empty(_))));
        let bad = Region::Ball {
            center: vec![0.0, 0.0],
            r_min: 0.5,
            r_max: 0.2,
        };
        assert_eq!(
            bad.check("train_targets.region", 2).unwrap_err().to_string(),
            "train_targets.region.r_max should be > r_min (0.5), but is 0.2"
        );
        let arm = PlanarArm::new(vec![0.3], 0.0, JointLimits::new(vec![-0.5], vec![0.5]).unwrap()).unwrap();
        let mut rng = stream(0, 0, Stream::Targets);
        let far = TargetSpec::List(vec![vec![5.0, 5.0]]);
        assert!(matches!(
            Targets::generate(&far, 2, Some(&arm), &mut rng),
            Err(TargetError::Empty(_))
        ));
    }

    #[test]
    fn annulus_angles_wrap() {
        let r = Region::Annulus {
            center: vec![0.0, 0.0],
            r_min: 0.0,
            r_max: 1.0,
            angle_min: 3.0,
            angle_max: 3.5,
        };
        assert!(r.contains(&[-0.5, -0.05]));
        assert!(r.contains(&[-0.5, 0.05]));
        assert!(!r.contains(&[0.5, 0.0]));
    }
}
