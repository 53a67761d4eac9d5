//! The paper's interest measure (Rayyes et al. 2020, Sec. II-A, eqs. 1–5; docs/design.md §5):
//!
//! - `RE(g_i) = (E(g_i) − E_min)/(E_max − E_min)` over every goal's latest error (eq. 1);
//! - `Prog(g_i) = (Σ newest n/2 errors − Σ oldest n/2 errors)/n` over the goal's sliding window
//!   of its last `n` trials, then min–max normalised over the goals (eq. 2; positive when the error
//!   grows, i.e. the robot forgets);
//! - `REg(g_i) = (E(g_i) − E_min(g_i))/(E_max(g_i) − E_min(g_i))` with the goal's own historical
//!   minimum and maximum, starting at `E_min = ∞`, `E_max = 0` (eq. 3);
//! - `FF = γ·Prog + (1−γ)·REg` (eq. 4), `interest = λ·RE + (1−λ)·FF` (eq. 5).
//!
//! Every normalisation with a zero range gives 0. A goal never tried has interest 1 (everything is
//! interesting at first). Selection: while some goal is untried, a random
//! one of those (not the previous goal); then the goal of highest interest other than the previous
//! one (ties broken at random) — or, with probability `p_random`, a uniformly random goal other
//! than the previous one.

use std::collections::VecDeque;

use rand::Rng as _;

use super::{GoalSelector, WINDOW};
use crate::params::{unit, ParamError};
use crate::rng::Rng;

/// Parameters of the interest measure ([`InterestParams::check`] validates them).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "InterestFile")]
pub struct InterestParams {
    /// `λ`: weight of RE against FF.
    pub lambda: f64,
    /// `γ`: weight of Prog against REg inside FF.
    pub gamma: f64,
    /// How the interest picks the next goal.
    pub rule: ChoiceRule,
    /// Probability of a uniformly random goal instead of the interest's choice (0: the paper's
    /// rule; docs/design.md §14).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub p_random: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// [`InterestParams`] as files may hold it: `window` and `min_trials` were settings.
#[derive(serde::Deserialize)]
struct InterestFile {
    #[serde(default)]
    window: Option<usize>,
    lambda: f64,
    gamma: f64,
    #[serde(default)]
    min_trials: Option<usize>,
    rule: ChoiceRule,
    #[serde(default)]
    p_random: f64,
}

impl TryFrom<InterestFile> for InterestParams {
    type Error = String;

    fn try_from(f: InterestFile) -> Result<Self, String> {
        super::check_retired(f.window, f.min_trials)?;
        Ok(Self {
            lambda: f.lambda,
            gamma: f.gamma,
            rule: f.rule,
            p_random: f.p_random,
        })
    }
}

impl InterestParams {
    /// The paper's interest with weights `λ` and `γ`: the `max` rule, no random goals.
    pub fn paper(lambda: f64, gamma: f64) -> Self {
        Self {
            lambda,
            gamma,
            rule: ChoiceRule::Max,
            p_random: 0.0,
        }
    }

    /// Checks `λ`, `γ`, `p_random` in [0, 1].
    pub fn check(&self) -> Result<(), ParamError> {
        unit("selector.lambda", self.lambda)?;
        unit("selector.gamma", self.gamma)?;
        unit("selector.p_random", self.p_random)
    }
}

/// How an interest picks the next goal among those allowed (never the previous one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum ChoiceRule {
    /// The goal of highest interest (ties at random): docs/design.md §5's rule.
    Max,
    /// A goal drawn with probability proportional to its interest (uniform if all are zero).
    Proportional,
}

/// Draws an index of `weights` (over `allowed`) in proportion to the weights; uniform when they
/// sum to zero.
pub fn draw_proportional(allowed: &[usize], weights: &[f64], rng: &mut Rng) -> usize {
    let total: f64 = allowed.iter().map(|&i| weights[i].max(0.0)).sum();
    if !(total > 0.0 && total.is_finite()) {
        return allowed[rng.random_range(0..allowed.len())];
    }
    let mut u = rng.random::<f64>() * total;
    for &i in allowed {
        u -= weights[i].max(0.0);
        if u < 0.0 {
            return i;
        }
    }
    allowed[allowed.len() - 1]
}

/// Min–max normalisation `(v − min)/(max − min)` over the `Some` values; 0 where the range is zero.
/// `None` stays `None`.
pub fn normalise(values: &[Option<f64>]) -> Vec<Option<f64>> {
    let (lo, hi) = values
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let range = hi - lo;
    values
        .iter()
        .map(|v| {
            v.map(|v| {
                if range > 0.0 && range.is_finite() {
                    (v - lo) / range
                } else {
                    0.0
                }
            })
        })
        .collect()
}

/// Raw `Prog` of one goal's window (oldest first): `(Σ newest half − Σ oldest half)/k` for the
/// `k = 2⌊len/2⌋` newest errors; `None` with fewer than 2 errors.
pub fn progress(window: &[f64]) -> Option<f64> {
    let half = window.len() / 2;
    if half == 0 {
        return None;
    }
    let recent = &window[window.len() - 2 * half..];
    let old: f64 = recent[..half].iter().sum();
    let new: f64 = recent[half..].iter().sum();
    Some((new - old) / (2 * half) as f64)
}

/// `REg = (E − E_min(g))/(E_max(g) − E_min(g))`; 0 where the range is zero (a single trial).
pub fn regional_error(e: f64, hist_min: f64, hist_max: f64) -> f64 {
    let range = hist_max - hist_min;
    if range > 0.0 && range.is_finite() {
        (e - hist_min) / range
    } else {
        0.0
    }
}

/// `interest = λ·RE + (1−λ)·(γ·Prog + (1−γ)·REg)` (eqs. 4, 5).
pub fn interest(re: f64, prog: f64, reg: f64, lambda: f64, gamma: f64) -> f64 {
    lambda * re + (1.0 - lambda) * (gamma * prog + (1.0 - gamma) * reg)
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct GoalStats {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    latest: Option<f64>,
    window: VecDeque<f64>,
    trials: u64,
    #[serde(with = "crate::nonfinite")]
    hist_min: f64,
    hist_max: f64,
}

/// The interest-driven goal selector.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct InterestSelector {
    params: InterestParams,
    goals: Vec<GoalStats>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    previous: Option<usize>,
    #[serde(skip)]
    window_buf: Vec<f64>,
}

impl InterestSelector {
    /// A selector over `count ≥ 1` goals.
    pub fn new(count: usize, params: InterestParams) -> Self {
        assert!(count > 0, "a goal selector needs at least one goal");
        let stats = GoalStats {
            latest: None,
            window: VecDeque::with_capacity(WINDOW + 1),
            trials: 0,
            hist_min: f64::INFINITY,
            hist_max: 0.0,
        };
        Self {
            params,
            goals: vec![stats; count],
            previous: None,
            window_buf: Vec::new(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &InterestParams {
        &self.params
    }

    /// Whether saved statistics are consistent: at least one goal, windows within their length,
    /// the previous goal one of them.
    pub fn is_consistent(&self) -> bool {
        !self.goals.is_empty()
            && self.previous.is_none_or(|p| p < self.goals.len())
            && self.goals.iter().all(|g| {
                g.window.len() <= WINDOW
                    && g.window.iter().chain(&g.latest).all(|e| e.is_finite())
                    && !g.hist_min.is_nan()
                    && g.hist_max.is_finite()
            })
    }

    /// Trials recorded for every goal.
    pub fn trials(&self) -> Vec<u64> {
        self.goals.iter().map(|g| g.trials).collect()
    }

    /// The components `(RE, Prog, REg)` of every goal (normalised; `None` for goals never tried).
    pub fn components(&mut self) -> Vec<Option<(f64, f64, f64)>> {
        let latest: Vec<Option<f64>> = self.goals.iter().map(|g| g.latest).collect();
        let re = normalise(&latest);
        let mut raw_prog = Vec::with_capacity(self.goals.len());
        for g in &self.goals {
            self.window_buf.clear();
            self.window_buf.extend(g.window.iter());
            raw_prog.push(g.latest.map(|_| progress(&self.window_buf).unwrap_or(0.0)));
        }
        let prog = normalise(&raw_prog);
        self.goals
            .iter()
            .enumerate()
            .map(|(i, g)| {
                g.latest.map(|e| {
                    (
                        re[i].unwrap_or(0.0),
                        prog[i].unwrap_or(0.0),
                        regional_error(e, g.hist_min, g.hist_max),
                    )
                })
            })
            .collect()
    }

    /// The interest of every goal now (1 for goals never tried).
    pub fn interests(&mut self) -> Vec<f64> {
        let (l, g) = (self.params.lambda, self.params.gamma);
        self.components()
            .into_iter()
            .map(|c| c.map_or(1.0, |(re, prog, reg)| interest(re, prog, reg, l, g)))
            .collect()
    }
}

/// A random index among `candidates` (non-empty).
fn pick(candidates: &[usize], rng: &mut Rng) -> usize {
    candidates[rng.random_range(0..candidates.len())]
}

impl GoalSelector for InterestSelector {
    fn goals(&self) -> usize {
        self.goals.len()
    }

    fn select(&mut self, rng: &mut Rng) -> usize {
        let count = self.goals.len();
        let prev = self.previous;
        let allowed = |i: usize| count == 1 || Some(i) != prev;
        let filling: Vec<usize> = (0..count)
            .filter(|&i| allowed(i) && self.goals[i].trials == 0)
            .collect();
        let choice = if !filling.is_empty() {
            pick(&filling, rng)
        // No draw for the paper's rule (`p_random = 0`): its random stream stays as it was.
        } else if self.params.p_random > 0.0 && rng.random::<f64>() < self.params.p_random {
            let allowed: Vec<usize> = (0..count).filter(|&i| allowed(i)).collect();
            pick(&allowed, rng)
        } else if self.params.rule == ChoiceRule::Proportional {
            let interests = self.interests();
            let allowed: Vec<usize> = (0..count).filter(|&i| allowed(i)).collect();
            draw_proportional(&allowed, &interests, rng)
        } else {
            let interests = self.interests();
            let best = (0..count)
                .filter(|&i| allowed(i))
                .map(|i| interests[i])
                .fold(f64::NEG_INFINITY, f64::max);
            let ties: Vec<usize> = (0..count).filter(|&i| allowed(i) && interests[i] == best).collect();
            pick(&ties, rng)
        };
        self.previous = Some(choice);
        choice
    }

    fn record(&mut self, goal: usize, error: f64) {
        let g = &mut self.goals[goal];
        g.latest = Some(error);
        g.window.push_back(error);
        while g.window.len() > WINDOW {
            g.window.pop_front();
        }
        g.trials += 1;
        g.hist_min = g.hist_min.min(error);
        g.hist_max = g.hist_max.max(error);
    }

    fn name(&self) -> &'static str {
        "interest"
    }

    fn interest(&mut self) -> Option<Vec<f64>> {
        Some(self.interests())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    fn params(lambda: f64, gamma: f64) -> InterestParams {
        InterestParams::paper(lambda, gamma)
    }

    #[test]
    fn formulas_on_hand_made_histories() {
        // RE over latest errors 1, 3, 5 → 0, ½, 1.
        assert_eq!(
            normalise(&[Some(1.0), Some(3.0), Some(5.0), None]),
            vec![Some(0.0), Some(0.5), Some(1.0), None]
        );
        // Zero range → 0.
        assert_eq!(normalise(&[Some(2.0), Some(2.0)]), vec![Some(0.0), Some(0.0)]);
        // Prog over [1, 2, 4, 7] (n = 4): (4 + 7 − 1 − 2)/4 = 2.
        assert_eq!(progress(&[1.0, 2.0, 4.0, 7.0]), Some(2.0));
        // Falling errors: negative progress (learning, not forgetting).
        assert_eq!(progress(&[7.0, 4.0, 2.0, 1.0]), Some(-2.0));
        // An odd window uses its newest even part: [9 | 1, 2, 3, 4].
        assert_eq!(progress(&[9.0, 1.0, 2.0, 3.0, 4.0]), Some(1.0));
        assert_eq!(progress(&[5.0]), None);
        // REg: E = 3 between the goal's own 1 and 5 → ½; single trial → 0.
        assert_eq!(regional_error(3.0, 1.0, 5.0), 0.5);
        assert_eq!(regional_error(3.0, 3.0, 3.0), 0.0);
        // interest = λ RE + (1−λ)(γ Prog + (1−γ) REg).
        assert!((interest(1.0, 0.5, 0.25, 0.5, 0.5) - (0.5 + 0.5 * (0.25 + 0.125))).abs() < 1e-15);
        assert_eq!(interest(0.3, 0.9, 0.1, 1.0, 0.2), 0.3);
        assert_eq!(interest(0.3, 0.9, 0.1, 0.0, 1.0), 0.9);
        assert_eq!(interest(0.3, 0.9, 0.1, 0.0, 0.0), 0.1);
    }

    #[test]
    fn components_of_a_selector() {
        let mut s = InterestSelector::new(3, params(0.5, 0.5));
        // Goal 0: errors 4, 3, 2, 1 (learning); goal 1: 1, 2, 3, 4 (forgetting); goal 2: untried.
        for (a, b) in [(4.0, 1.0), (3.0, 2.0), (2.0, 3.0), (1.0, 4.0)] {
            s.record(0, a);
            s.record(1, b);
        }
        let c = s.components();
        assert!(c[2].is_none());
        let (re0, prog0, reg0) = c[0].unwrap();
        let (re1, prog1, reg1) = c[1].unwrap();
        // Latest errors 1 and 4: RE 0 and 1. Raw Prog −1 and +1: normalised 0 and 1.
        assert_eq!((re0, prog0, reg0), (0.0, 0.0, 0.0));
        assert_eq!((re1, prog1, reg1), (1.0, 1.0, 1.0));
        let i = s.interests();
        assert_eq!(i, vec![0.0, 1.0, 1.0]);
    }

    #[test]
    fn the_window_slides() {
        let mut s = InterestSelector::new(2, params(0.0, 1.0));
        let errors = [[10.0; 8], [1.0; 8], [2.0; 8]];
        for e in errors.iter().flatten().skip(2) {
            s.record(0, *e);
        }
        s.record(1, 5.0);
        s.record(1, 5.0);
        // Goal 0's window of 12 is [1 × 6, 2 × 6]: raw Prog (12 − 6)/12 = ½; goal 1: 0.
        // Normalised 1 and 0.
        let c = s.components();
        assert_eq!(c[0].unwrap().1, 1.0);
        assert_eq!(c[1].unwrap().1, 0.0);
        // REg of goal 0: E = 2 between its historical 1 and 10.
        assert!((c[0].unwrap().2 - 1.0 / 9.0).abs() < 1e-15);
    }

    #[test]
    fn selection_fills_windows_then_follows_interest_and_never_repeats() {
        let mut s = InterestSelector::new(4, InterestParams::paper(1.0, 0.5));
        let mut rng = stream(3, 0, Stream::Goals);
        let mut prev = None;
        // Filling: random goals until each has been tried once.
        let mut steps = 0;
        while s.trials().contains(&0) {
            let g = s.select(&mut rng);
            assert_ne!(Some(g), prev);
            prev = Some(g);
            s.record(g, [0.1, 0.5, 0.9, 0.3][g]);
            steps += 1;
            assert!(steps < 20);
        }
        // λ = 1: pure RE. Goal 2 has the largest error, goal 1 the second largest; never twice.
        for _ in 0..6 {
            let g = s.select(&mut rng);
            assert_eq!(g, if prev == Some(2) { 1 } else { 2 });
            prev = Some(g);
        }
    }

    #[test]
    fn p_random_mixes_uniform_goals_into_the_interest_choice() {
        let run = |p_random: f64| {
            let mut s = InterestSelector::new(
                4,
                InterestParams {
                    p_random,
                    ..InterestParams::paper(1.0, 0.5)
                },
            );
            let mut rng = stream(4, 0, Stream::Goals);
            let mut counts = [0usize; 4];
            let mut prev = None;
            for _ in 0..4000 {
                let g = s.select(&mut rng);
                assert_ne!(Some(g), prev, "never the previous goal");
                prev = Some(g);
                counts[g] += 1;
                s.record(g, [0.1, 0.5, 0.9, 0.3][g]);
            }
            counts
        };
        // λ = 1: the interest alternates goals 2 and 1 and never picks 0 or 3 after filling.
        let pure = run(0.0);
        assert!(pure[0] <= 1 && pure[3] <= 1, "{pure:?}");
        // Half the choices uniform among the three allowed: goals 0 and 3 get about 1/6 each.
        let mixed = run(0.5);
        for g in [0, 3] {
            let share = mixed[g] as f64 / 4000.0;
            assert!((share - 1.0 / 6.0).abs() < 0.03, "goal {g}: {share} ({mixed:?})");
        }
        let bad = InterestParams {
            p_random: 1.5,
            ..InterestParams::paper(0.5, 0.5)
        };
        assert!(bad.check().is_err());
    }

    #[test]
    fn proportional_choice_follows_the_interest() {
        let mut rng = stream(5, 0, Stream::Goals);
        let w = [0.0, 1.0, 3.0, 0.5];
        let mut c = [0usize; 4];
        for _ in 0..8000 {
            c[draw_proportional(&[0, 1, 2], &w, &mut rng)] += 1;
        }
        // Goal 3 is not allowed, goal 0 has no interest; 1 : 2 drawn as 1 : 3.
        assert_eq!(c[0] + c[3], 0);
        assert!((c[2] as f64 / c[1] as f64 - 3.0).abs() < 0.3, "{c:?}");
        assert!((0..20).all(|_| [0, 1].contains(&draw_proportional(&[0, 1], &[0.0, 0.0], &mut rng))));
    }

    #[test]
    fn untried_goals_are_most_interesting() {
        let mut s = InterestSelector::new(3, params(0.5, 0.5));
        s.record(0, 0.5);
        s.record(1, 0.1);
        let i = s.interests();
        assert_eq!(i[2], 1.0);
        let mut rng = stream(0, 0, Stream::Goals);
        assert_eq!(s.select(&mut rng), 2);
    }
}
