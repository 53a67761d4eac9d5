//! The paper's qualitative Table I result on fixed seeds: interest-driven goal selection (RE + Prog,
//! the preset planar10-interest-prog) against original goal babbling's random selection (planar10-random; both tuned alike), identical
//! seeds and targets, 20 repetitions of the full 500 epochs (a few seconds in release).
//!
//! What holds here, and is asserted: the typical (median) run of interest-driven selection ends with
//! a clearly lower validation RMSE than the typical random run. What the paper also claims and does
//! NOT hold in this reproduction: a smaller spread across repetitions and fewer missed targets —
//! a few interest-driven runs lock into a wrong inverse in their first epochs and never recover, so
//! the mean, the spread and the missed count are dominated by them (README, "Table I"). The test
//! prints all three so that a change that fixes this shows up.

use goalbabble::aggregate::mean_std;
use goalbabble::config;
use goalbabble::experiment::{run_reps, Prepared};
use goalbabble::table1::median;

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

#[test]
fn interest_driven_selection_beats_random_selection() {
    let random = outcome("planar10-random", EPOCHS, REPS);
    let interest = outcome("planar10-interest-prog", EPOCHS, REPS);
    eprintln!(
        "random {:.2} ± {:.2} mm (median {:.2}), {:.1} missed; interest {:.2} ± {:.2} mm (median {:.2}), {:.1} missed",
        random.val_mean * 1e3,
        random.val_std * 1e3,
        random.val_median * 1e3,
        random.missed,
        interest.val_mean * 1e3,
        interest.val_std * 1e3,
        interest.val_median * 1e3,
        interest.missed
    );
    assert!(interest.val_median < 0.8 * random.val_median, "median validation RMSE");
    // The typical interest-driven run is within 2 mm of the paper's 2.7 mm.
    assert!(
        interest.val_median < 0.0047,
        "median validation RMSE {} m",
        interest.val_median
    );
}

const EPOCHS: usize = 500;
const REPS: u64 = 20;
