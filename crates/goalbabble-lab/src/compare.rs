//! The comparison with the paper and the field's peer (`goalbabble compare`, docs/results.md
//! "Many solutions, small networks"): each [`Experiment`] runs its presets — the paper's scheme and
//! goalbabble's — for several repetitions and reduces each to a [`CompareRow`]: validation and
//! test RMSE, the mean test error (explauto's measure), neurons and consistency, printed beside the
//! paper's or the peer's published figures.

use crate::run::RepOutcome;
use crate::stats::{mean, mean_std};

/// One experiment of the comparison.
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    /// Short key (`--rows`).
    pub key: &'static str,
    /// What it is.
    pub label: &'static str,
    /// The presets it runs: the paper's scheme first, then goalbabble's.
    pub presets: &'static [&'static str],
    /// The figures of the paper or the peer, as published or measured.
    pub reference: &'static str,
}

/// The experiments, in the order printed.
pub const EXPERIMENTS: &[Experiment] = &[
    Experiment {
        key: "agb-random",
        label: "10R AGB, random goals",
        presets: &["planar10-agb-paper", "planar10-agb"],
        reference: "paper, Table I: 10 / 9 mm, 66 neurons",
    },
    Experiment {
        key: "agb-interest",
        label: "10R AGB, interest-driven goals",
        presets: &["planar10-agb-interest-paper", "planar10-agb-interest"],
        reference: "paper, Table I: 9.7 ± 2.5 / 8 mm, 66 neurons",
    },
    Experiment {
        key: "baxter-agb",
        label: "Baxter AGB, the paper's homes and budget (simulated, ±5 mm)",
        presets: &["baxter-agb-paper", "baxter-agb"],
        reference: "paper, Sec. IV-B.2 (real Baxter): 22 of 27 test targets at 6.4 mm, 5 at 8.6 mm, no inconsistency",
    },
    Experiment {
        key: "explauto50",
        label: "explauto's 50-joint arm, 10 000 samples, goals in the unit disc",
        presets: &["explauto50-paper", "explauto50"],
        reference:
            "explauto 1.4 (nearest neighbour, random goals): mean error 84 / 44 / 42 mm after 1k / 5k / 10k samples",
    },
];

/// The experiment called `key`.
pub fn experiment(key: &str) -> Option<&'static Experiment> {
    EXPERIMENTS.iter().find(|e| e.key == key)
}

/// One preset's figures over its repetitions (m).
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// The experiment's label.
    pub experiment: String,
    /// The preset.
    pub preset: String,
    /// Repetitions.
    pub reps: usize,
    /// Mean and standard deviation of the final validation RMSE (the run's model: with an OARBF
    /// its feedback queries from every home).
    pub val: (f64, f64),
    /// Mean test RMSE.
    pub test_rmse: f64,
    /// Mean over repetitions of the mean Euclidean test error (explauto's measure).
    pub test_mean_error: f64,
    /// Mean OARBF neurons, with an OARBF.
    pub neurons: Option<f64>,
    /// Mean and lowest share of consistent queries, with an OARBF.
    pub consistency: Option<(f64, f64)>,
    /// Mean wall time of a repetition (s).
    pub wall_s: f64,
    /// The reference figures.
    pub reference: String,
}

/// The row of `preset` in `experiment` from its repetitions (at least one).
pub fn row(experiment: &Experiment, preset: &str, outcomes: &[RepOutcome]) -> CompareRow {
    let vals: Vec<f64> = outcomes.iter().map(|o| o.result.validation_rmse()).collect();
    let test_mean_error = mean(
        &outcomes
            .iter()
            .map(|o| {
                let errors = match &o.result.oarbf {
                    Some(net) => net.test.iter().flat_map(|e| e.errors.iter().copied()).collect(),
                    None => o.result.test.errors.clone(),
                };
                mean(&errors)
            })
            .collect::<Vec<f64>>(),
    );
    let nets: Vec<&crate::run::OarbfOutcome> = outcomes.iter().filter_map(|o| o.result.oarbf.as_ref()).collect();
    let consistency = (!nets.is_empty()).then(|| {
        let c: Vec<f64> = nets.iter().map(|n| n.consistency()).collect();
        (mean(&c), c.iter().copied().fold(f64::INFINITY, f64::min))
    });
    CompareRow {
        experiment: experiment.label.into(),
        preset: preset.into(),
        reps: outcomes.len(),
        val: mean_std(&vals),
        test_rmse: mean(&outcomes.iter().map(|o| o.result.test_rmse()).collect::<Vec<f64>>()),
        test_mean_error,
        neurons: (!nets.is_empty()).then(|| mean(&nets.iter().map(|n| n.neurons as f64).collect::<Vec<f64>>())),
        consistency,
        wall_s: mean(&outcomes.iter().map(|o| o.wall_s).collect::<Vec<f64>>()),
        reference: experiment.reference.into(),
    }
}

/// The header of [`table`].
pub const HEADER: &str = "| experiment | preset | reps | validation RMSE ± std | test RMSE | mean test error | neurons | consistent (lowest) | s per rep | paper / peer |";

/// The rows as a Markdown table (mm).
pub fn table(rows: &[CompareRow]) -> String {
    let mut s = format!("{HEADER}\n|{}\n", "---|".repeat(10));
    for r in rows {
        let neurons = r.neurons.map_or("–".into(), |n| format!("{n:.0}"));
        let cons = r.consistency.map_or("–".into(), |(m, lo)| {
            format!("{:.1} % ({:.1} %)", 100.0 * m, 100.0 * lo)
        });
        s += &format!(
            "| {} | {} | {} | {:.1} ± {:.1} mm | {:.1} mm | {:.1} mm | {} | {} | {:.2} | {} |\n",
            r.experiment,
            r.preset,
            r.reps,
            r.val.0 * 1e3,
            r.val.1 * 1e3,
            r.test_rmse * 1e3,
            r.test_mean_error * 1e3,
            neurons,
            cons,
            r.wall_s,
            r.reference
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_experiment_names_presets_that_exist() {
        for e in EXPERIMENTS {
            assert!(experiment(e.key).is_some());
            for p in e.presets {
                assert!(crate::config::PRESETS.iter().any(|x| x.name == *p), "{p}");
            }
        }
        assert!(experiment("nope").is_none());
    }

    /// Baxter's AGB row runs the 10R interest row's network and goal choice,
    /// all but its size budget (docs/design.md §14); replay is the experiments' own.
    #[test]
    fn baxters_agb_row_shares_the_10r_interest_rows_network_and_goal_choice() {
        use goalbabble::goal::SelectorParams;
        let load = |p| crate::config::load(None, Some(p), &[]).unwrap();
        let (ten, bax) = (load("planar10-agb-interest"), load("baxter-agb"));
        let (mut a, b) = (ten.oarbf.clone().unwrap(), bax.oarbf.clone().unwrap());
        use goalbabble::learner::OarbfParams;
        assert_eq!(a.params, OarbfParams::goalbabble(Some(100)));
        assert_eq!(b.params, OarbfParams::goalbabble(None));
        a.params = b.params;
        // The 10R rows' homes' box ± 1.2 rad reaches every joint limit: the joint limits.
        assert_eq!((a.joint_margin, b.joint_margin), (None, Some(1.2)));
        a.joint_margin = b.joint_margin;
        assert_eq!(a, b);
        let (SelectorParams::Interest(si), SelectorParams::Interest(sb)) = (ten.selector, bax.selector) else {
            panic!(
                "both rows choose goals by interest: {:?} / {:?}",
                ten.selector, bax.selector
            );
        };
        assert_eq!((si.p_random, sb.p_random), (0.5, 0.5));
        // The second home's phase restarts the LLM and the selector (the first's flags do nothing).
        let restarts = |c: &crate::config::Config| -> Vec<(bool, bool)> {
            c.phases[1..]
                .iter()
                .map(|p| (p.restart_llm, p.restart_selector))
                .collect()
        };
        assert_eq!(restarts(&ten), [(true, true)]);
        assert_eq!(restarts(&bax), [(true, true)]);
        // Both replay every epoch once (OEMR; the paper's Baxter setup, and the 10R interest row
        // under goalbabble's LLM; docs/results.md).
        assert_eq!((ten.replay_passes, bax.replay_passes), (1, 1));
    }

    #[test]
    fn the_table_prints_every_column() {
        let r = CompareRow {
            experiment: "10R AGB, random goals".into(),
            preset: "planar10-agb".into(),
            reps: 2,
            val: (0.0123, 0.002),
            test_rmse: 0.011,
            test_mean_error: 0.008,
            neurons: Some(92.6),
            consistency: Some((0.995, 0.98)),
            wall_s: 3.25,
            reference: "paper".into(),
        };
        let t = table(&[r]);
        assert!(t.starts_with(HEADER));
        assert!(
            t.contains("| 12.3 ± 2.0 mm | 11.0 mm | 8.0 mm | 93 | 99.5 % (98.0 %) | 3.25 | paper |"),
            "{t}"
        );
    }
}
