//! Online episodic mental replay on fixed seeds: replayed samples are not samples, and replay
//! reaches a given validation RMSE on the 10R arm in fewer executed samples.

use goalbabble_lab::{config, run_reps, Prepared};

/// Executed samples until the mean validation RMSE over the repetitions first falls below
/// `threshold` (m), and the samples of the whole run.
fn samples_to(replay: bool, threshold: f64) -> (u64, u64) {
    let ov = vec![format!("replay.enabled={replay}"), "schedule.epochs=200".into()];
    let p = Prepared::new(config::load(None, Some("planar10-paper"), &ov).unwrap()).unwrap();
    let out = run_reps(&p, 2001, &[0, 1, 2, 3], &|_, _| {}).unwrap();
    let epochs = out[0].result.epochs.len();
    let mean = |e: usize| out.iter().map(|o| o.result.epochs[e].val_rmse_m).sum::<f64>() / out.len() as f64;
    let first = (0..epochs)
        .find(|&e| mean(e) < threshold)
        .map_or(u64::MAX, |e| out[0].result.epochs[e].samples);
    (first, out[0].result.samples)
}

#[test]
fn replay_learns_faster_and_does_not_count_as_samples() {
    let (with, total_with) = samples_to(true, 0.015);
    let (without, total_without) = samples_to(false, 0.015);
    eprintln!("samples to 15 mm: {with} with replay, {without} without");
    assert_eq!(total_with, 20_000);
    assert_eq!(total_without, 20_000);
    // Measured: about half the samples (docs/design.md §7: replay's claim is faster learning).
    assert!((with as f64) < 0.8 * without as f64, "{with} vs {without}");
}
