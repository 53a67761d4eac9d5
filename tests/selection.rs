//! The paper's qualitative Table I result on fixed seeds: interest-driven goal selection against
//! original goal babbling's random selection (planar10-tuned-paper; all rows tuned alike), identical
//! seeds and targets, 20 repetitions of the full 500 epochs (a few seconds each in release).
//!
//! What holds here, and is asserted: with all three terms (RE + Prog + REg, planar10-interest-paper)
//! interest-driven selection ends with a lower mean validation RMSE, a much smaller spread across
//! repetitions and fewer missed targets than random selection, as the paper claims; with RE + Prog
//! (planar10-interest-prog-paper) the typical (median) run is clearly better than the typical random
//! run, but one repetition in 20 still ends far off, so only the median is asserted there (docs/results.md,
//! "Table I").

use goalbabble_lab::stats::{mean_std, median};
use goalbabble_lab::{config, run_reps, Prepared};

struct Outcome {
    val_mean: f64,
    val_std: f64,
    val_median: f64,
    missed: f64,
}

fn outcome(preset: &str, epochs: usize, reps: u64) -> Outcome {
    let cfg = config::load(None, Some(preset), &[format!("schedule.epochs={epochs}")]).unwrap();
    let p = Prepared::new(cfg).unwrap();
    let reps: Vec<u64> = (0..reps).collect();
    let out = run_reps(&p, 1, &reps, &|_, _| {}).unwrap();
    let vals: Vec<f64> = out.iter().map(|o| o.result.train.rmse()).collect();
    let missed: Vec<f64> = out.iter().map(|o| o.result.train.missed(0.01) as f64).collect();
    let (val_mean, val_std) = mean_std(&vals);
    Outcome {
        val_mean,
        val_std,
        val_median: median(&vals),
        missed: mean_std(&missed).0,
    }
}

fn show(name: &str, o: &Outcome) {
    eprintln!(
        "{name}: {:.2} ± {:.2} mm (median {:.2}), {:.1} missed",
        o.val_mean * 1e3,
        o.val_std * 1e3,
        o.val_median * 1e3,
        o.missed
    );
}

#[test]
#[ignore = "learning tier: ./tools/test runs it with cargo test -- --ignored"]
fn interest_driven_selection_beats_random_selection() {
    let random = outcome("planar10-tuned-paper", EPOCHS, REPS);
    let prog = outcome("planar10-interest-prog-paper", EPOCHS, REPS);
    let full = outcome("planar10-interest-paper", EPOCHS, REPS);
    show("random", &random);
    show("RE + Prog", &prog);
    show("RE + Prog + REg", &full);
    // Measured 4.2 against 6.5 mm.
    assert!(
        prog.val_median < 0.8 * random.val_median,
        "RE + Prog median validation RMSE"
    );
    // Measured 4.5 ± 1.9 mm against 8.7 ± 7.5 mm (paper: 4.3 ± 1.5 against 7.4 ± 5), 4.0 against 7.1
    // missed targets.
    assert!(full.val_mean < 0.7 * random.val_mean, "mean validation RMSE");
    assert!(full.val_std < 0.5 * random.val_std, "spread across repetitions");
    assert!(full.missed < random.missed, "missed targets");
    assert!(
        full.val_mean < 0.006,
        "mean validation RMSE {} m (paper 4.3 mm)",
        full.val_mean
    );
}

const EPOCHS: usize = 500;
const REPS: u64 = 20;
