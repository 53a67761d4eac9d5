//! Table I of the paper (10R arm, goal-selection rows): which presets make its rows, the paper's
//! figures, and how our figures are computed from the repetitions' records.
//!
//! - `val_rmse_mm`: mean over repetitions of the final validation RMSE (training targets).
//! - `test_rmse_mm`: mean over repetitions of the test RMSE (held-out targets).
//! - `std_mm`: sample standard deviation across repetitions of the final validation RMSE.
//! - `median_mm`: median over repetitions of the final validation RMSE (robust to the few runs
//!   that lock into a wrong inverse early).
//! - `std_epochs_mm`: the across-repetition standard deviation of the validation RMSE, averaged
//!   over all epochs after epoch 0 (the shaded band of the paper's Fig. 5a, averaged).
//! - `converge_epoch`: the first epoch from which the mean validation RMSE stays within 10 % of its
//!   final value.
//! - `missed_targets`: mean over repetitions of the training targets missed by more than 1 cm at
//!   the end (`missed_test`: the same for test targets).
//! - `wall_s`: sum of the repetitions' wall times (their compute cost, whatever the parallelism).
//! - AGB rows: the RMSEs are those of the OARBF's output-feedback queries of the training (test)
//!   targets from both home postures at the end; `consistency` is the share of those queries that
//!   end in their start posture's branch (the sign of the curvature), `neurons` the mean network
//!   size; `converge_epoch` and `std_epochs_mm` still follow the LLM's per-epoch validation.

use crate::files::epochs::EpochRow;
use crate::files::summary::RunSummary;
use crate::files::table::Table1Row;
use crate::results::Rep;
use crate::stats::{converge_epoch, epoch_stats, mean, mean_std, median};

/// The paper's figures for a row (mm), where it has them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// avg. validation RMSE.
    pub val_mm: f64,
    /// avg. test RMSE.
    pub test_mm: f64,
    /// avg. RMSE std.
    pub std_mm: f64,
}

/// A row of Table I: a label, the preset that runs it, and the paper's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Method {
    /// Short name: the row's folder and its `method` column.
    pub key: &'static str,
    /// As the paper's table names it.
    pub label: &'static str,
    /// The preset run for it.
    pub preset: &'static str,
    /// The preset that runs it with goalbabble's learner as a whole ([`Learner::Goalbabble`]; the
    /// AGB rows' presets without `-paper`); `None`: `preset` with [`learner_overrides`].
    pub goalbabble_preset: Option<&'static str>,
    /// The paper's figures.
    pub paper: PaperRow,
}

impl Method {
    /// The preset this row runs with `learner`.
    pub fn preset_for(&self, learner: Learner) -> &'static str {
        match (learner, self.goalbabble_preset) {
            (Learner::Goalbabble, Some(p)) => p,
            _ => self.preset,
        }
    }
}

/// Table I's rows: goal selection, then associative goal babbling (AGB, whose RMSEs are the
/// OARBF's feedback queries from both home postures; the paper's AGB grew 66 neurons).
pub const METHODS: &[Method] = &[
    Method {
        key: "random",
        label: "Original GB (random selection)",
        preset: "planar10-tuned-paper",
        goalbabble_preset: None,
        paper: PaperRow {
            val_mm: 7.4,
            test_mm: 3.6,
            std_mm: 5.0,
        },
    },
    Method {
        key: "re-prog",
        label: "Interest: RE + Prog",
        preset: "planar10-interest-prog-paper",
        goalbabble_preset: None,
        paper: PaperRow {
            val_mm: 2.7,
            test_mm: 1.9,
            std_mm: 0.8,
        },
    },
    Method {
        key: "re-reg",
        label: "Interest: RE + REg",
        preset: "planar10-interest-reg-paper",
        goalbabble_preset: None,
        paper: PaperRow {
            val_mm: 4.7,
            test_mm: 2.0,
            std_mm: 1.5,
        },
    },
    Method {
        key: "re-prog-reg",
        label: "Interest: RE + Prog + REg",
        preset: "planar10-interest-paper",
        goalbabble_preset: None,
        paper: PaperRow {
            val_mm: 4.3,
            test_mm: 2.3,
            std_mm: 1.5,
        },
    },
    Method {
        key: "competence",
        label: "Competence progress",
        preset: "planar10-competence-paper",
        goalbabble_preset: None,
        paper: PaperRow {
            val_mm: 5.5,
            test_mm: 2.3,
            std_mm: 1.5,
        },
    },
    Method {
        key: "agb-random",
        label: "AGB (random selection)",
        preset: "planar10-agb-paper",
        goalbabble_preset: Some("planar10-agb"),
        paper: PaperRow {
            val_mm: 10.0,
            test_mm: 9.0,
            std_mm: 30.0,
        },
    },
    Method {
        key: "agb-interest",
        label: "AGB (interest-based)",
        preset: "planar10-agb-interest-paper",
        goalbabble_preset: Some("planar10-agb-interest"),
        paper: PaperRow {
            val_mm: 9.7,
            test_mm: 8.0,
            std_mm: 2.5,
        },
    },
];

/// The method with this key.
pub fn method(key: &str) -> Option<&'static Method> {
    METHODS.iter().find(|m| m.key == key)
}

/// The learner a row runs with (`table1 --learner`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Learner {
    /// The row's preset as it is: the paper's scheme.
    Paper,
    /// goalbabble's defaults (the `[llm]`, `[explore]`, `[replay]`, `[guard]` tables and `scale`
    /// of the preset planar10) under the row's goal selection; interest rows draw goals in
    /// proportion to interest (with one-step trials the `max` rule spends whole epochs on one goal
    /// and the estimate drifts elsewhere: docs/results.md, "goalbabble's learner and the paper's scheme"). AGB rows run goalbabble's
    /// presets of the same name (planar10-agb, planar10-agb-interest: the rows' homes and
    /// goals with goalbabble's LLM and associative network, docs/design.md §14).
    Goalbabble,
}

/// The `--set` overrides that make `method`'s preset ([`Method::preset_for`]) run with `learner`.
pub fn learner_overrides(method: &Method, learner: Learner) -> Result<Vec<String>, crate::ConfigError> {
    // The AGB rows run goalbabble's presets of the same name as they are (Method::preset_for).
    if learner == Learner::Paper || method.goalbabble_preset.is_some() {
        return Ok(Vec::new());
    }
    let defaults = crate::config::parse(None, Some("planar10"), &[])?;
    let table = toml::Table::try_from(&defaults).map_err(|e| crate::ConfigError::Parse(e.to_string()))?;
    let mut out = Vec::new();
    for key in ["llm", "explore", "replay", "guard"] {
        if let Some(toml::Value::Table(t)) = table.get(key) {
            for (k, v) in t {
                out.push(format!("{key}.{k}={v}"));
            }
        }
    }
    if let Some(v) = table.get("scale") {
        out.push(format!("scale={v}"));
    }
    if method.key.starts_with("re-") {
        out.push("selector.rule=\"proportional\"".into());
    }
    Ok(out)
}

/// Computes a row of `table1.csv` from its repetitions (at least one).
pub fn row(method: &Method, reps: &[Rep]) -> Table1Row {
    let col = |f: &dyn Fn(&RunSummary) -> f64| reps.iter().map(|r| f(&r.summary)).collect::<Vec<f64>>();
    let runs: Vec<&[EpochRow]> = reps.iter().map(|r| r.epochs.as_slice()).collect();
    let stats = epoch_stats(&runs);
    let band: Vec<f64> = stats.iter().skip(1).map(|s| s.val_rmse_std_m).collect();
    let vals = col(&|s| s.validation_rmse());
    Table1Row {
        method: method.key.into(),
        label: method.label.into(),
        reps: reps.len(),
        val_rmse_mm: 1e3 * mean(&vals),
        test_rmse_mm: 1e3 * mean(&col(&|s| s.test_rmse())),
        std_mm: 1e3 * mean_std(&vals).1,
        median_mm: 1e3 * median(&vals),
        std_epochs_mm: 1e3 * if band.is_empty() { 0.0 } else { mean(&band) },
        converge_epoch: converge_epoch(&stats),
        missed_targets: mean(&col(&|s| s.train_missed() as f64)),
        missed_test: mean(&col(&|s| s.test_missed() as f64)),
        prototypes: mean(&col(&|s| s.prototypes as f64)),
        consistency: optional_mean(reps.iter().map(|r| r.summary.oarbf.as_ref().map(|o| o.consistency))),
        neurons: optional_mean(reps.iter().map(|r| r.summary.oarbf.as_ref().map(|o| o.neurons as f64))),
        wall_s: col(&|s| s.wall_s).iter().sum(),
        paper_val_rmse_mm: method.paper.val_mm,
        paper_test_rmse_mm: method.paper.test_mm,
        paper_std_mm: method.paper.std_mm,
        samples: reps.iter().map(|r| r.summary.samples).max(),
        eval_s: Some(col(&|s| s.eval_s).iter().sum()),
    }
}

/// The mean of the values present; `None` when none is.
fn optional_mean(values: impl Iterator<Item = Option<f64>>) -> Option<f64> {
    let v: Vec<f64> = values.flatten().collect();
    (!v.is_empty()).then(|| mean(&v))
}

/// `table1.csv`.
pub fn csv(rows: &[Table1Row]) -> String {
    crate::files::table::write(rows)
}

/// Column headers of the table as people read it (`table1.md`, `index.html`): units in brackets,
/// each of our RMSE figures followed by the paper's.
pub const DISPLAY_HEADER: [&str; 16] = [
    "goal selection",
    "reps",
    "samples",
    "validation RMSE [mm]",
    "paper [mm]",
    "test RMSE [mm]",
    "paper [mm]",
    "RMSE std over reps [mm]",
    "paper [mm]",
    "median validation RMSE [mm]",
    "converged at epoch",
    "missed > 1 cm (train / test)",
    "consistent [%]",
    "OARBF neurons",
    "wall [s]",
    "evaluation [%]",
];

/// One row's cells under [`DISPLAY_HEADER`] (mm with one decimal; "–" where there is no figure).
pub fn display_row(r: &Table1Row) -> Vec<String> {
    let mm = |v: f64| if v.is_finite() { format!("{v:.1}") } else { "–".into() };
    let paper = |v: f64| if v.is_finite() { format!("{v}") } else { "–".into() };
    vec![
        r.label.clone(),
        r.reps.to_string(),
        r.samples.map_or_else(|| "–".into(), |n| n.to_string()),
        mm(r.val_rmse_mm),
        paper(r.paper_val_rmse_mm),
        mm(r.test_rmse_mm),
        paper(r.paper_test_rmse_mm),
        mm(r.std_mm),
        paper(r.paper_std_mm),
        mm(r.median_mm),
        r.converge_epoch.to_string(),
        format!("{:.1} / {:.1}", r.missed_targets, r.missed_test),
        r.consistency
            .map_or_else(|| "–".into(), |c| format!("{:.1}", 100.0 * c)),
        r.neurons.map_or_else(|| "–".into(), |k| format!("{k:.0}")),
        format!("{:.1}", r.wall_s),
        match r.eval_s {
            Some(e) if r.wall_s > 0.0 => format!("{:.0}", 100.0 * e / r.wall_s),
            _ => "–".into(),
        },
    ]
}

/// The samples behind each of the paper's Table I figures: 500 epochs of 100 (Sec. IV-A).
pub const PAPER_SAMPLES: u64 = 50_000;

/// The sentences under the table: what the figures are, and, when some row ran fewer samples than
/// the paper's figures had (`table1 --epochs`), that the two are not comparable.
pub fn display_note(targets: (usize, usize), rows: &[Table1Row]) -> String {
    let mut note = format!(
        "{} training and {} test targets; RMSE of the final epoch, mean over repetitions; the paper's figures from its Table I, after {PAPER_SAMPLES} samples each; definitions in docs/results.md (\"How the figures are computed\").",
        targets.0, targets.1
    );
    let ran: Vec<u64> = rows.iter().filter_map(|r| r.samples).collect();
    let (fewest, most) = (ran.iter().min(), ran.iter().max());
    if let (Some(&lo), Some(&hi)) = (fewest, most) {
        if lo < PAPER_SAMPLES {
            let budget = if lo == hi {
                format!("{lo} samples each")
            } else {
                format!("{lo} to {hi} samples")
            };
            note.push_str(&format!(
                " A cut budget: these rows ran {budget}, not the paper's {PAPER_SAMPLES}, so their figures do not compare with the paper's."
            ));
        }
    }
    note
}

/// `table1.md`: [`DISPLAY_HEADER`] and [`display_row`] as a Markdown table, then [`display_note`].
pub fn markdown(rows: &[Table1Row], targets: (usize, usize)) -> String {
    let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
    let head: Vec<String> = DISPLAY_HEADER.iter().map(|h| h.to_string()).collect();
    let mut s = line(&head);
    s.push_str(&line(&vec!["---".to_string(); head.len()]));
    for r in rows {
        s.push_str(&line(&display_row(r)));
    }
    s.push('\n');
    s.push_str(&display_note(targets, rows));
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config;
    use crate::files::summary::SetFigures;

    fn rep(final_val: f64, test: f64, missed: usize, wall: f64) -> Rep {
        let epochs = (0..3)
            .map(|e| EpochRow {
                epoch: e,
                samples: 100 * e as u64,
                refused: 0,
                trials: 0,
                prototypes: 10,
                val_rmse_m: [0.1, 0.02, final_val][e],
                val_max_m: 0.0,
                val_observed_rmse_m: None,
                mean_weight: 0.0,
                neurons: 0,
                val_rmse_std_m: 0.0,
                prototypes_std: 0.0,
                reps: 1,
                llm_val_rmse_m: None,
                val_rmse_median_m: None,
                val_rmse_q1_m: None,
                val_rmse_q3_m: None,
                oarbf_epoch: None,
            })
            .collect();
        let set = |rmse_m: f64, missed_1cm: usize| SetFigures {
            targets: 10,
            rmse_m,
            max_m: rmse_m,
            observed_rmse_m: None,
            missed_1cm,
        };
        Rep {
            summary: RunSummary {
                goalbabble_version: "test".into(),
                name: "t".into(),
                seed: 1,
                repetition: 0,
                wall_s: wall,
                eval_s: wall / 4.0,
                samples: 200,
                base_dir: None,
                refused: 0,
                trials: 20,
                prototypes: 10,
                epochs: 2,
                validation: set(final_val, missed),
                test: set(test, 0),
                samples_to_1cm: None,
                stopped: None,
                collapses: 0,
                recoveries: 0,
                oarbf: None,
                robot: None,
                config: config::parse(None, None, &[]).unwrap(),
            },
            epochs,
        }
    }

    #[test]
    fn the_goalbabble_learner_overlays_planar10s_tables_on_the_rows() {
        let re = method("re-prog").unwrap();
        assert!(learner_overrides(re, Learner::Paper).unwrap().is_empty());
        let ov = learner_overrides(re, Learner::Goalbabble).unwrap();
        for want in [
            "llm.map_rate=30.0",
            "explore.path_steps=1",
            "guard.recover=true",
            "scale=\"auto\"",
            "selector.rule=\"proportional\"",
        ] {
            assert!(ov.iter().any(|o| o == want), "{want} in {ov:?}");
        }
        let cfg = crate::config::load(None, Some(re.preset), &ov).unwrap();
        assert_eq!(cfg.llm.map_rate, 30.0 / (cfg.scale * cfg.scale));
        // The random row keeps its rule-free selector; AGB rows run goalbabble's presets of the
        // same name as they are: the rows' LLM and phases with goalbabble's network.
        let random = learner_overrides(method("random").unwrap(), Learner::Goalbabble).unwrap();
        assert!(!random.iter().any(|o| o.starts_with("selector.")));
        assert_eq!(re.preset_for(Learner::Goalbabble), re.preset);
        for (key, preset) in [
            ("agb-random", "planar10-agb"),
            ("agb-interest", "planar10-agb-interest"),
        ] {
            let m = method(key).unwrap();
            assert_eq!(m.preset_for(Learner::Paper), m.preset);
            assert_eq!(m.preset_for(Learner::Goalbabble), preset);
            assert!(learner_overrides(m, Learner::Goalbabble).unwrap().is_empty());
            let cfg = crate::config::load(None, Some(m.preset_for(Learner::Goalbabble)), &[]).unwrap();
            let o = cfg.oarbf.unwrap();
            assert_eq!(o.params, goalbabble::learner::OarbfParams::goalbabble(Some(100)));
            assert_eq!(cfg.phases.len(), 2);
        }
    }

    #[test]
    fn row_figures() {
        let r = row(&METHODS[0], &[rep(0.004, 0.003, 2, 1.0), rep(0.006, 0.005, 4, 2.0)]);
        assert!((r.val_rmse_mm - 5.0).abs() < 1e-9);
        assert!((r.test_rmse_mm - 4.0).abs() < 1e-9);
        assert!((r.std_mm - 2f64.sqrt()).abs() < 1e-9);
        assert_eq!(r.missed_targets, 3.0);
        assert_eq!(r.wall_s, 3.0);
        // Mean validation 0.1, 0.02, 0.005: within 10 % of 0.005 only at the last epoch.
        assert_eq!(r.converge_epoch, 2);
        // Epoch stds: epoch 1: 0, epoch 2: √2 mm → mean √2/2.
        assert!((r.std_epochs_mm - 2f64.sqrt() / 2.0).abs() < 1e-9);
        let c = csv(std::slice::from_ref(&r));
        assert!(c.starts_with("method,label,reps,val_rmse_mm,test_rmse_mm,std_mm"));
        assert!(c.contains("\nrandom,Original GB (random selection),2,"), "{c}");
        let back = crate::files::table::parse(&c, "t.csv").unwrap();
        assert_eq!(back[0], r);
        let md = markdown(std::slice::from_ref(&r), (120, 100));
        assert!(
            md.contains("| 2 | 200 | 5.0 | 7.4 | 4.0 | 3.6 | 1.4 | 5 | 5.0 | 2 | 3.0 / 0.0 | – | – | 3.0 |"),
            "{md}"
        );
        assert!(
            md.starts_with("| goal selection | reps | samples | validation RMSE [mm] | paper [mm] |"),
            "{md}"
        );
        // 200 samples against the paper's 50 000: the note says the two do not compare.
        assert!(
            md.contains("A cut budget: these rows ran 200 samples each, not the paper's 50000"),
            "{md}"
        );
        let full = Table1Row {
            samples: Some(PAPER_SAMPLES),
            ..r
        };
        assert!(!markdown(&[full], (120, 100)).contains("cut budget"));
    }
}
