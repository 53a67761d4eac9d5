//! The collapse guard (docs/design.md §13): each epoch's mean goal-trial error, compared with the
//! best epoch's of the phase, and each noise-free trial's error, compared with the best its goal
//! ever had. An epoch far worse than the best, or a goal far worse than its best (a fold in one
//! part of the workspace), means the inverse estimate folded or locked (a joint jumped to another
//! branch for part of the workspace, a too-large learning rate). It is counted; with `recover`,
//! the babbler reverts its learners to the last healthy epoch's and returns home, at the same
//! learning rate (a diverging update halves it). Needs no forward model: trial errors are what a
//! real robot observes.

use serde::{Deserialize, Serialize};

use crate::params::ParamError;

/// The collapse guard's one setting (plain data): whether it recovers. How it judges is fixed
/// ([`GuardParams::FACTOR`], [`GuardParams::FLOOR`]: one value in every preset, `init`'s configs
/// and the builder's recommendation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(try_from = "GuardFile")]
pub struct GuardParams {
    /// Recover from a collapse (revert to the last healthy estimate, return home); `false` (the
    /// default, the paper's behaviour): only count.
    pub recover: bool,
}

impl GuardParams {
    /// An epoch whose mean trial error exceeds `FACTOR` × max(best epoch's, floor) collapsed, and
    /// so did one with a noise-free trial whose error exceeds `FACTOR` × max(its goal's best, floor).
    pub const FACTOR: f64 = 3.0;
    /// The smallest error the comparison takes as the best, in units of the arm's size
    /// (`GoalBabblerParams::scale`; 1 %): below it, a jump is noise, not a collapse.
    pub const FLOOR: f64 = 0.01;
    /// The value `guard.damping` (a factor on the learning rate at each recovery) had while
    /// files could write it. A recovery at an epoch's end keeps the rate: on the 10R arm, a rate
    /// damped by 0.8 per recovery left 2.0 mm after 50 000 samples (mean of 7 seeds), the kept
    /// rate 1.6 mm, and on `big6` it was no worse (docs/design.md §13). A diverging update halves
    /// the rate, down to [`MIN_DAMPING`].
    const FORMER_DAMPING: f64 = 0.8;

    /// goalbabble's defaults (those of the preset `planar10`): recovering.
    pub fn recommended() -> Self {
        Self { recover: true }
    }

    /// Checks the parameters (there is nothing to get wrong; kept for the pattern every params
    /// type follows).
    pub fn check(&self) -> Result<(), ParamError> {
        Ok(())
    }
}

/// [`GuardParams`] as files may hold it: `factor`, `floor` and `damping` were settings, and a file
/// that writes them is read if they are the values the guard used (`damping = 0.8` is read and
/// has no effect: recoveries keep the learning rate).
#[derive(Default, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields, default)]
struct GuardFile {
    /// On a collapse (an epoch's mean trial error, or a goal's noise-free error, above 3 ×
    /// max(best, 1 % of the arm's size)), revert to the last healthy estimate and return home;
    /// `false` (the paper's behaviour): only count (docs/design.md §13).
    recover: bool,
    #[cfg_attr(feature = "schema", schemars(skip))]
    factor: Option<f64>,
    #[cfg_attr(feature = "schema", schemars(skip))]
    floor: Option<f64>,
    #[cfg_attr(feature = "schema", schemars(skip))]
    damping: Option<f64>,
}

impl TryFrom<GuardFile> for GuardParams {
    type Error = String;

    fn try_from(f: GuardFile) -> Result<Self, String> {
        for (name, value, fixed) in [("factor", f.factor, Self::FACTOR), ("floor", f.floor, Self::FLOOR)] {
            if let Some(v) = value.filter(|v| *v != fixed) {
                return Err(format!(
                    "guard.{name} = {v} is no longer a setting: the guard uses {fixed} (docs/design.md §13); remove the line"
                ));
            }
        }
        if let Some(v) = f.damping.filter(|v| *v != Self::FORMER_DAMPING) {
            return Err(format!(
                "guard.damping = {v} is no longer a setting: a recovery keeps the learning rate (docs/design.md §13); remove the line"
            ));
        }
        Ok(Self { recover: f.recover })
    }
}

/// Fewest trials a judgement of the mean needs: an epoch with fewer (long paths, few trials) is
/// judged together with the next ones.
const MIN_TRIALS: u64 = 30;
/// Collapses in a row after which the guard takes the new level as the best (it did not go away
/// by reverting, so it is what the arm can do from here).
const MAX_IN_A_ROW: u32 = 3;
/// The smallest learning-rate factor recoveries go down to.
pub const MIN_DAMPING: f64 = 1.0 / 16.0;

/// What an epoch's end found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Too few trials to judge.
    Quiet,
    /// Healthy: the estimate is worth keeping as the last good one.
    Healthy,
    /// Not much worse than the best, not good enough to keep.
    Fair,
    /// Collapsed.
    Collapse,
    /// Collapsed for the third time in a row: whatever goes wrong lasts. If the epochs' mean
    /// errors jumped far (`factor²` × the best; `revert`: the robot or its sensor changed), the
    /// babbler reverts once more and
    /// the bests are forgotten, so it relearns the changed arm from the last healthy estimate; if
    /// only single goals folded, their new errors become their bests and learning goes on.
    Accept {
        /// Whether the mean error jumped during the streak.
        revert: bool,
    },
}

/// The observation noise, measured where the arm returns to the same posture again and again:
/// the hand positions observed at the end of home returns (Welford's running mean and sum of
/// squared distances from it). Part of a checkpoint.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct HomeNoise {
    count: u64,
    m2: f64,
    mean: Vec<f64>,
}

impl HomeNoise {
    /// Counts an observation at the end of a home return.
    pub fn seen(&mut self, x: &[f64]) {
        if self.mean.len() != x.len() {
            *self = Self {
                mean: vec![0.0; x.len()],
                ..Self::default()
            };
        }
        self.count += 1;
        let k = self.count as f64;
        let mut d2 = 0.0;
        for (m, &v) in self.mean.iter_mut().zip(x) {
            let d = v - *m;
            *m += d / k;
            d2 += d * (v - *m);
        }
        self.m2 += d2;
    }

    /// The RMS distance of a reading from the mean reading (m; 0 before five home returns).
    pub fn noise(&self) -> f64 {
        if self.count < 5 {
            0.0
        } else {
            (self.m2.max(0.0) / (self.count - 1) as f64).sqrt()
        }
    }

    /// Forgets everything (a new home).
    pub fn clear(&mut self) {
        *self = Self::default();
    }

    /// Whether it holds finite values for `n` coordinates (or none yet).
    pub fn is_valid(&self, n: usize) -> bool {
        self.m2.is_finite() && (self.mean.is_empty() || self.mean.len() == n) && self.mean.iter().all(|v| v.is_finite())
    }
}

/// The guard's running state (part of a checkpoint).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Guard {
    /// Sum and count of the epoch's trial errors (m).
    sum: f64,
    trials: u64,
    /// The phase's best epoch mean (m); negative: none yet.
    best: f64,
    in_a_row: u32,
    /// Whether the mean error jumped far (`factor²` × the best) during the streak of collapses.
    #[serde(default)]
    mean_failed: bool,
    /// Whether a goal folded during the epoch.
    #[serde(default)]
    folded: bool,
    /// Collapses detected (onsets) and recoveries made.
    pub collapses: u64,
    pub recoveries: u64,
    /// The learning-rate factor (1 until a recovery).
    pub damping: f64,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            sum: 0.0,
            trials: 0,
            best: -1.0,
            in_a_row: 0,
            mean_failed: false,
            folded: false,
            collapses: 0,
            recoveries: 0,
            damping: 1.0,
        }
    }
}

impl Guard {
    /// The floor of the comparisons: `floor · S`, and at least twice the observation noise
    /// `noise`, so that noise alone is never a collapse.
    pub fn floor(scale: f64, noise: f64) -> f64 {
        (GuardParams::FLOOR * scale).max(2.0 * noise)
    }

    /// Counts a finished trial's error.
    pub fn record(&mut self, error: f64) {
        if error.is_finite() {
            self.sum += error;
            self.trials += 1;
        }
    }

    /// Judges a noise-free trial's `error` at a goal whose best is `best` (negative: none yet; all
    /// in m) and returns the goal's new best.
    pub fn probe(&mut self, floor: f64, best: f64, error: f64) -> f64 {
        if best < 0.0 {
            return error;
        }
        if error > GuardParams::FACTOR * best.max(floor) {
            self.folded = true;
        }
        best.min(error)
    }

    /// Judges the epoch that ended (errors in m; `floor` in m) and starts the next.
    pub fn end_epoch(&mut self, floor: f64) -> Verdict {
        let (sum, trials, folded) = (self.sum, self.trials, self.folded);
        if trials < MIN_TRIALS && !folded {
            return Verdict::Quiet;
        }
        self.sum = 0.0;
        self.trials = 0;
        self.folded = false;
        let mean = if trials > 0 {
            sum / trials as f64
        } else {
            self.best.max(0.0)
        };
        if self.best < 0.0 {
            self.best = mean;
            return Verdict::Healthy;
        }
        let jumped = mean > GuardParams::FACTOR * self.best.max(floor);
        if folded || jumped {
            if self.in_a_row == 0 {
                self.collapses += 1;
                self.mean_failed = false;
            }
            self.mean_failed |= mean > GuardParams::FACTOR * GuardParams::FACTOR * self.best.max(floor);
            self.in_a_row += 1;
            if self.in_a_row >= MAX_IN_A_ROW {
                let revert = self.mean_failed;
                self.best = if revert { -1.0 } else { mean };
                self.in_a_row = 0;
                self.mean_failed = false;
                return Verdict::Accept { revert };
            }
            return Verdict::Collapse;
        }
        self.in_a_row = 0;
        self.mean_failed = false;
        self.best = self.best.min(mean);
        if mean <= 1.5 * self.best.max(floor) {
            Verdict::Healthy
        } else {
            Verdict::Fair
        }
    }

    /// A recovery: the learning rate is multiplied by `factor` (down to [`MIN_DAMPING`]).
    pub fn recovered(&mut self, factor: f64) {
        self.recoveries += 1;
        self.damping = (self.damping * factor).max(MIN_DAMPING);
    }

    /// A new phase (a new home, perhaps a fresh LLM): no best yet.
    pub fn new_phase(&mut self) {
        self.best = -1.0;
        self.in_a_row = 0;
        self.mean_failed = false;
        self.folded = false;
        self.sum = 0.0;
        self.trials = 0;
    }

    /// Whether the state holds finite values in range.
    pub fn is_valid(&self) -> bool {
        self.sum.is_finite()
            && self.best.is_finite()
            && self.damping.is_finite()
            && (MIN_DAMPING..=1.0).contains(&self.damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn epoch(g: &mut Guard, e: f64) -> Verdict {
        for _ in 0..MIN_TRIALS {
            g.record(e);
        }
        g.end_epoch(0.01)
    }

    #[test]
    fn a_jump_is_a_collapse_and_a_lasting_one_becomes_the_new_level() {
        let mut g = Guard::default();
        assert_eq!(epoch(&mut g, 0.1), Verdict::Healthy);
        assert_eq!(epoch(&mut g, 0.05), Verdict::Healthy);
        assert_eq!(epoch(&mut g, 0.1), Verdict::Fair);
        assert_eq!(epoch(&mut g, 0.2), Verdict::Collapse);
        assert_eq!(g.collapses, 1);
        assert_eq!(epoch(&mut g, 0.2), Verdict::Collapse);
        assert_eq!(epoch(&mut g, 0.2), Verdict::Accept { revert: false });
        assert_eq!(g.collapses, 1, "one onset");
        // The new level is the best now.
        assert_eq!(epoch(&mut g, 0.2), Verdict::Healthy);
        // A jump beyond factor² × the best, lasting, asks for a revert and a fresh best.
        let mut h = Guard::default();
        epoch(&mut h, 0.05);
        for _ in 0..2 {
            assert_eq!(epoch(&mut h, 0.5), Verdict::Collapse);
        }
        assert_eq!(epoch(&mut h, 0.5), Verdict::Accept { revert: true });
        assert_eq!(epoch(&mut h, 0.5), Verdict::Healthy);
        // A goal far worse than its best is a fold, even when the mean is fine.
        assert_eq!(g.probe(0.01, 0.002, 0.001), 0.001);
        assert_eq!(epoch(&mut g, 0.2), Verdict::Healthy);
        assert_eq!(g.probe(0.01, 0.002, 0.05), 0.002);
        assert_eq!(epoch(&mut g, 0.2), Verdict::Collapse);
        assert_eq!(g.collapses, 2);
        // Below the floor, a jump is noise.
        let mut g = Guard::default();
        epoch(&mut g, 0.001);
        assert_eq!(epoch(&mut g, 0.02), Verdict::Fair);
        // Too few trials: no judgement yet; they count with the next epoch's.
        g.record(1.0);
        assert_eq!(g.end_epoch(0.01), Verdict::Quiet);
        for _ in 1..MIN_TRIALS {
            g.record(1.0);
        }
        assert_eq!(g.end_epoch(0.01), Verdict::Collapse);
    }

    #[test]
    fn the_noise_at_home_raises_the_floor() {
        let mut h = HomeNoise::default();
        assert_eq!(Guard::floor(0.5, h.noise()), 0.005);
        // Readings ±3 mm around one point, then one at it: sum of squares 4 · (3 mm)², over 4.
        for k in 0..4 {
            h.seen(&[1.0 + if k % 2 == 0 { 0.003 } else { -0.003 }, 2.0]);
        }
        assert_eq!(h.noise(), 0.0, "fewer than five");
        h.seen(&[1.0, 2.0]);
        let want = (4.0 * 0.003f64.powi(2) / 4.0).sqrt();
        assert!((h.noise() - want).abs() < 1e-12, "{}", h.noise());
        assert!((Guard::floor(0.5, h.noise()) - 2.0 * want).abs() < 1e-12);
        assert_eq!(Guard::floor(2.0, h.noise()), 0.02);
        assert!(h.is_valid(2) && !h.is_valid(3));
    }

    #[test]
    fn recoveries_halve_the_rate_down_to_a_floor() {
        let mut g = Guard::default();
        for _ in 0..10 {
            g.recovered(0.5);
        }
        assert_eq!(g.damping, MIN_DAMPING);
        assert_eq!(g.recoveries, 10);
        assert!(g.is_valid());
    }

    #[test]
    fn files_may_write_the_fixed_values_and_nothing_else() {
        let read = |text: &str| serde_json::from_str::<GuardParams>(text).map_err(|e| e.to_string());
        assert_eq!(read(r#"{"recover": true}"#), Ok(GuardParams { recover: true }));
        assert_eq!(
            read(r#"{"factor": 3.0, "floor": 0.01, "recover": true, "damping": 0.8}"#),
            Ok(GuardParams { recover: true })
        );
        let e = read(r#"{"factor": 2.0, "recover": true}"#).unwrap_err();
        assert!(
            e.contains("guard.factor = 2 is no longer a setting: the guard uses 3"),
            "{e}"
        );
        let e = read(r#"{"damping": 0.5, "recover": true}"#).unwrap_err();
        assert!(
            e.contains("guard.damping = 0.5 is no longer a setting: a recovery keeps the learning rate"),
            "{e}"
        );
        assert!(read(r#"{"recover": true, "beta": 1}"#)
            .unwrap_err()
            .contains("unknown field"));
    }
}
