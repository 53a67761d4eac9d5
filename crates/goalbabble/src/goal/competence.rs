//! Competence-progress goal selection (the paper's \[12\], after Baranes & Oudeyer's SAGG-RIAC,
//! adapted to a finite goal set; docs/design.md §5): the competence of a trial is `c = −‖x⁺ − g_i‖`; the
//! interest of a goal is `|mean(newer half) − mean(older half)|` of its last `ζ` ([`WINDOW`]) competences, so it
//! rewards progress in either direction. With probability `p_random` the next goal is uniform at
//! random, else drawn in proportion to the interests (uniform when all are zero). Like the interest
//! selector it first tries every goal once, at random; never the same goal twice running.

use std::collections::VecDeque;

use rand::Rng as _;

use super::interest::draw_proportional;
use super::GoalSelector;
use super::WINDOW;
use crate::params::{unit, ParamError};
use crate::rng::Rng;

/// Parameters of competence-progress selection ([`CompetenceParams::check`] validates them).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "CompetenceFile")]
pub struct CompetenceParams {
    /// Probability of a uniformly random goal.
    pub p_random: f64,
}

/// [`CompetenceParams`] as files may hold it: `window` and `min_trials` were settings.
#[derive(serde::Deserialize)]
struct CompetenceFile {
    #[serde(default)]
    window: Option<usize>,
    p_random: f64,
    #[serde(default)]
    min_trials: Option<usize>,
}

impl TryFrom<CompetenceFile> for CompetenceParams {
    type Error = String;

    fn try_from(f: CompetenceFile) -> Result<Self, String> {
        super::check_retired(f.window, f.min_trials)?;
        Ok(Self { p_random: f.p_random })
    }
}

impl CompetenceParams {
    /// Checks `p_random` in [0, 1].
    pub fn check(&self) -> Result<(), ParamError> {
        unit("selector.p_random", self.p_random)
    }
}

/// `|mean(newer half) − mean(older half)|` of a window (oldest first), over its newest
/// `2⌊len/2⌋` values; 0 with fewer than 2.
pub fn competence_progress(window: &[f64]) -> f64 {
    let half = window.len() / 2;
    if half == 0 {
        return 0.0;
    }
    let recent = &window[window.len() - 2 * half..];
    let old: f64 = recent[..half].iter().sum::<f64>() / half as f64;
    let new: f64 = recent[half..].iter().sum::<f64>() / half as f64;
    (new - old).abs()
}

/// The competence-progress goal selector.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CompetenceSelector {
    params: CompetenceParams,
    windows: Vec<VecDeque<f64>>,
    trials: Vec<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    previous: Option<usize>,
    #[serde(skip)]
    buf: Vec<f64>,
}

impl CompetenceSelector {
    /// A selector over `count ≥ 1` goals.
    pub fn new(count: usize, params: CompetenceParams) -> Self {
        assert!(count > 0, "a goal selector needs at least one goal");
        Self {
            params,
            windows: vec![VecDeque::with_capacity(WINDOW + 1); count],
            trials: vec![0; count],
            previous: None,
            buf: Vec::new(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &CompetenceParams {
        &self.params
    }

    /// Whether saved statistics are consistent: one window and count per goal, windows within
    /// their length, the previous goal one of them.
    pub fn is_consistent(&self) -> bool {
        !self.windows.is_empty()
            && self.trials.len() == self.windows.len()
            && self.previous.is_none_or(|p| p < self.windows.len())
            && self
                .windows
                .iter()
                .all(|w| w.len() <= WINDOW && w.iter().all(|c| c.is_finite()))
    }

    /// The interest (competence progress) of every goal.
    pub fn interests(&mut self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.windows.len());
        for w in &self.windows {
            self.buf.clear();
            self.buf.extend(w.iter());
            out.push(competence_progress(&self.buf));
        }
        out
    }
}

impl GoalSelector for CompetenceSelector {
    fn goals(&self) -> usize {
        self.windows.len()
    }

    fn select(&mut self, rng: &mut Rng) -> usize {
        let count = self.windows.len();
        let prev = self.previous;
        let allowed: Vec<usize> = (0..count).filter(|&i| count == 1 || Some(i) != prev).collect();
        let filling: Vec<usize> = allowed.iter().copied().filter(|&i| self.trials[i] == 0).collect();
        let choice = if !filling.is_empty() {
            filling[rng.random_range(0..filling.len())]
        } else if rng.random::<f64>() < self.params.p_random {
            allowed[rng.random_range(0..allowed.len())]
        } else {
            let interests = self.interests();
            draw_proportional(&allowed, &interests, rng)
        };
        self.previous = Some(choice);
        choice
    }

    fn record(&mut self, goal: usize, error: f64) {
        let w = &mut self.windows[goal];
        w.push_back(-error);
        while w.len() > WINDOW {
            w.pop_front();
        }
        self.trials[goal] += 1;
    }

    fn name(&self) -> &'static str {
        "competence"
    }

    fn interest(&mut self) -> Option<Vec<f64>> {
        Some(self.interests())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    #[test]
    fn competence_progress_rewards_change_either_way() {
        // Competences −4, −3 | −2, −1: means −3.5 and −1.5 → 2.
        assert_eq!(competence_progress(&[-4.0, -3.0, -2.0, -1.0]), 2.0);
        assert_eq!(competence_progress(&[-1.0, -2.0, -3.0, -4.0]), 2.0);
        assert_eq!(competence_progress(&[-1.0, -1.0, -1.0, -1.0]), 0.0);
        assert_eq!(competence_progress(&[-1.0]), 0.0);
        // Odd length: the oldest value is left out.
        assert_eq!(competence_progress(&[-9.0, -1.0, -3.0]), 2.0);
    }

    #[test]
    fn selection_follows_progress() {
        let mut s = CompetenceSelector::new(3, CompetenceParams { p_random: 0.0 });
        // Goal 0 improves, goals 1 and 2 are stuck.
        for e in [0.4, 0.3, 0.2, 0.1] {
            s.record(0, e);
            s.record(1, 0.2);
            s.record(2, 0.2);
        }
        let i = s.interests();
        assert!((i[0] - 0.2).abs() < 1e-12 && i[1] == 0.0 && i[2] == 0.0);
        let mut rng = stream(2, 0, Stream::Goals);
        let mut counts = [0; 3];
        for _ in 0..100 {
            let g = s.select(&mut rng);
            counts[g] += 1;
        }
        // Goal 0 whenever it is allowed (never twice running): about every second trial.
        assert!(counts[0] >= 45, "{counts:?}");
        // With p_random = 1 the choice is uniform.
        let mut u = CompetenceSelector::new(3, CompetenceParams { p_random: 1.0 });
        let mut c = [0; 3];
        for _ in 0..3000 {
            c[u.select(&mut rng)] += 1;
        }
        assert!(c.iter().all(|&k| (900..1100).contains(&k)), "{c:?}");
    }
}
