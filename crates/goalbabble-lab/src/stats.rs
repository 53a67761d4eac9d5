//! Statistics over repetitions (docs/results.md, "What the figures are"): means, sample
//! standard deviations and medians, per-epoch means and spreads, convergence, samples to a bound.

use crate::files::epochs::EpochRow;

/// Mean and sample standard deviation (0 for fewer than two values; NaN for none).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let k = values.len();
    if k == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / k as f64;
    if k < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (k - 1) as f64;
    (mean, var.sqrt())
}

/// The mean alone.
pub fn mean(values: &[f64]) -> f64 {
    mean_std(values).0
}

/// The median (mean of the two middle values for an even count); NaN for none.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let k = v.len();
    match k {
        0 => f64::NAN,
        _ if k % 2 == 1 => v[k / 2],
        _ => 0.5 * (v[k / 2 - 1] + v[k / 2]),
    }
}

/// The `p`-quantile (`p` in [0, 1]) by linear interpolation between order statistics (the
/// "type 7" of R and numpy's default); NaN for no values.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let h = p.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + frac * (v[hi] - v[lo])
}

/// Per-epoch means and spreads over repetitions (each a run's rows); an epoch counts the
/// repetitions that reached it.
pub fn epoch_stats(reps: &[&[EpochRow]]) -> Vec<EpochRow> {
    let longest = reps.iter().map(|r| r.len()).max().unwrap_or(0);
    (0..longest)
        .map(|e| {
            let rows: Vec<&EpochRow> = reps.iter().filter_map(|r| r.get(e)).collect();
            let col = |f: &dyn Fn(&EpochRow) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let m = |f: &dyn Fn(&EpochRow) -> f64| mean(&col(f));
            let obs: Vec<f64> = rows.iter().filter_map(|r| r.val_observed_rmse_m).collect();
            let vals = col(&|r| r.val_rmse_m);
            let (val, val_sd) = mean_std(&vals);
            let llm: Vec<f64> = rows.iter().filter_map(|r| r.llm_val_rmse_m).collect();
            let (protos, protos_sd) = mean_std(&col(&|r| r.prototypes as f64));
            EpochRow {
                epoch: rows[0].epoch,
                samples: m(&|r| r.samples as f64).round() as u64,
                refused: m(&|r| r.refused as f64).round() as u64,
                trials: m(&|r| r.trials as f64).round() as u64,
                prototypes: protos.round() as usize,
                val_rmse_m: val,
                val_max_m: m(&|r| r.val_max_m),
                val_observed_rmse_m: if obs.is_empty() { None } else { Some(mean(&obs)) },
                mean_weight: m(&|r| r.mean_weight),
                neurons: m(&|r| r.neurons as f64).round() as usize,
                val_rmse_std_m: val_sd,
                prototypes_std: protos_sd,
                reps: rows.len(),
                llm_val_rmse_m: if llm.is_empty() { None } else { Some(mean(&llm)) },
                val_rmse_median_m: Some(median(&vals)),
                val_rmse_q1_m: Some(quantile(&vals, 0.25)),
                val_rmse_q3_m: Some(quantile(&vals, 0.75)),
                // The repetitions share one schedule; the mean's row keeps it.
                oarbf_epoch: rows[0].oarbf_epoch,
            }
        })
        .collect()
}

/// Executed samples at the end of the first epoch whose validation RMSE is below `threshold` (m);
/// `None` if no epoch got there.
pub fn samples_to(epochs: &[EpochRow], threshold: f64) -> Option<u64> {
    epochs.iter().find(|e| e.val_rmse_m < threshold).map(|e| e.samples)
}

/// The first epoch from which the mean validation RMSE stays within 10 % of its final value.
pub fn converge_epoch(stats: &[EpochRow]) -> usize {
    let Some(last) = stats.last() else { return 0 };
    let bound = 1.1 * last.val_rmse_m;
    let mut epoch = last.epoch;
    for st in stats.iter().rev() {
        if st.val_rmse_m <= bound {
            epoch = st.epoch;
        } else {
            break;
        }
    }
    epoch
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(epoch: usize, val: f64, protos: usize) -> EpochRow {
        EpochRow {
            epoch,
            samples: epoch as u64 * 100,
            refused: 0,
            trials: 0,
            prototypes: protos,
            val_rmse_m: val,
            val_max_m: val,
            val_observed_rmse_m: None,
            mean_weight: 0.5,
            neurons: 0,
            val_rmse_std_m: 0.0,
            prototypes_std: 0.0,
            reps: 1,
            llm_val_rmse_m: None,
            val_rmse_median_m: Some(val),
            val_rmse_q1_m: Some(val),
            val_rmse_q3_m: Some(val),
            oarbf_epoch: None,
        }
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.25) - 1.75).abs() < 1e-12);
        assert!((quantile(&v, 0.5) - median(&v)).abs() < 1e-12);
        assert!(quantile(&[], 0.5).is_nan());
        let st = epoch_stats(&[&[rec(0, 1.0, 1)], &[rec(0, 2.0, 1)], &[rec(0, 6.0, 1)]]);
        assert_eq!(
            (st[0].val_rmse_q1_m, st[0].val_rmse_median_m, st[0].val_rmse_q3_m),
            (Some(1.5), Some(2.0), Some(4.0))
        );
    }

    fn rep(vals: &[f64]) -> Vec<EpochRow> {
        vals.iter().enumerate().map(|(e, v)| rec(e, *v, 10 + e)).collect()
    }

    #[test]
    fn mean_median_and_sample_std() {
        assert_eq!(mean_std(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
        assert_eq!(mean_std(&[4.0]), (4.0, 0.0));
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn epoch_stats_and_convergence() {
        let (a, b) = (rep(&[1.0, 0.5, 0.30, 0.22, 0.20]), rep(&[1.0, 0.7, 0.30, 0.22, 0.20]));
        let st = epoch_stats(&[&a, &b]);
        assert_eq!(st.len(), 5);
        assert!((st[1].val_rmse_m - 0.6).abs() < 1e-15);
        assert!((st[1].val_rmse_std_m - (0.02f64).sqrt()).abs() < 1e-12);
        // Final 0.20: within 10 % (≤ 0.22) from epoch 3 on.
        assert_eq!(converge_epoch(&st), 3);
        let recs = [rec(0, 0.5, 1), rec(1, 0.009, 2), rec(2, 0.002, 3)];
        assert_eq!(samples_to(&recs, 0.01), Some(recs[1].samples));
        assert_eq!(samples_to(&recs, 0.001), None);
    }

    #[test]
    fn a_repetition_that_stopped_early_counts_where_it_ran() {
        let (a, b) = (rep(&[1.0, 0.5, 0.4]), rep(&[1.0, 0.7]));
        let st = epoch_stats(&[&a, &b]);
        assert_eq!(st[1].reps, 2);
        assert_eq!(st[2].reps, 1);
        assert_eq!(st[2].val_rmse_m, 0.4);
    }
}
