//! Pattern search (compass search with step halving; the paper tuned its parameters by pattern
//! search, its [35]) over a box of continuous parameters: poll `x ± step·(hi − lo)` along each
//! coordinate, move to the first improvement, halve the step after a full poll without one; stop
//! at the evaluation budget or when the step falls below `min_step`. Points are never evaluated
//! twice. The objective is the caller's (for goalbabble: the mean final validation RMSE over a
//! few seeds).

/// Settings of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternSearch {
    /// First step, as a fraction of each parameter's range.
    pub initial_step: f64,
    /// Smallest step (fraction of the range) before stopping.
    pub min_step: f64,
    /// Most objective evaluations.
    pub budget: usize,
}

impl Default for PatternSearch {
    fn default() -> Self {
        Self {
            initial_step: 0.25,
            min_step: 0.02,
            budget: 40,
        }
    }
}

/// One evaluation of the objective.
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    /// Evaluation number, from 1.
    pub eval: usize,
    /// The point.
    pub x: Vec<f64>,
    /// Its objective value.
    pub value: f64,
    /// The step (fraction of the ranges) at which it was polled.
    pub step: f64,
    /// Whether it was the best point so far when evaluated.
    pub improved: bool,
}

/// Minimises `f` over the box `[lo, hi]` from `x0` (clamped into the box). Returns the best point,
/// its value and the trace of every evaluation. `f` may return an error, which stops the search.
pub fn pattern_search<E>(
    x0: &[f64],
    lo: &[f64],
    hi: &[f64],
    settings: &PatternSearch,
    f: &mut dyn FnMut(&[f64]) -> Result<f64, E>,
) -> Result<(Vec<f64>, f64, Vec<TracePoint>), E> {
    let d = x0.len();
    let clamp = |v: f64, k: usize| v.clamp(lo[k], hi[k]);
    let mut x: Vec<f64> = (0..d).map(|k| clamp(x0[k], k)).collect();
    let mut trace: Vec<TracePoint> = Vec::new();
    let mut step = settings.initial_step;
    let mut eval = |p: &[f64], step: f64, best: f64, trace: &mut Vec<TracePoint>| -> Result<Option<f64>, E> {
        if trace.len() >= settings.budget {
            return Ok(None);
        }
        if let Some(t) = trace.iter().find(|t| t.x == p) {
            return Ok(Some(t.value));
        }
        let v = f(p)?;
        trace.push(TracePoint {
            eval: trace.len() + 1,
            x: p.to_vec(),
            value: v,
            step,
            improved: v < best,
        });
        Ok(Some(v))
    };
    let Some(mut fx) = eval(&x, step, f64::INFINITY, &mut trace)? else {
        return Ok((x, f64::INFINITY, trace));
    };
    'search: while step >= settings.min_step {
        let mut improved = false;
        for k in 0..d {
            for sign in [1.0, -1.0] {
                let mut y = x.clone();
                y[k] = clamp(x[k] + sign * step * (hi[k] - lo[k]), k);
                if y[k] == x[k] {
                    continue;
                }
                match eval(&y, step, fx, &mut trace)? {
                    None => break 'search,
                    Some(v) if v < fx => {
                        x = y;
                        fx = v;
                        improved = true;
                        break;
                    }
                    Some(_) => {}
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok((x, fx, trace))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_quadratic_within_bounds() {
        let mut calls = 0;
        let mut f = |x: &[f64]| -> Result<f64, ()> {
            calls += 1;
            Ok((x[0] - 0.3).powi(2) + 10.0 * (x[1] + 0.2).powi(2))
        };
        let s = PatternSearch {
            initial_step: 0.25,
            min_step: 1e-3,
            budget: 200,
        };
        let (x, v, trace) = pattern_search(&[0.9, 0.9], &[0.0, -1.0], &[1.0, 1.0], &s, &mut f).unwrap();
        assert!((x[0] - 0.3).abs() < 0.01 && (x[1] + 0.2).abs() < 0.01, "{x:?}");
        assert!(v < 1e-3);
        assert_eq!(trace.len(), calls);
        assert!(trace.windows(2).all(|w| w[0].eval + 1 == w[1].eval));
        // A constrained minimum lands on the bound.
        let mut g = |x: &[f64]| -> Result<f64, ()> { Ok((x[0] - 5.0).powi(2)) };
        let (x, _, _) = pattern_search(&[0.5], &[0.0], &[1.0], &s, &mut g).unwrap();
        assert_eq!(x, vec![1.0]);
    }

    #[test]
    fn respects_the_budget_and_stops_on_errors() {
        let mut f = |x: &[f64]| -> Result<f64, String> { Ok(x.iter().map(|v| v * v).sum()) };
        let s = PatternSearch {
            initial_step: 0.25,
            min_step: 1e-9,
            budget: 7,
        };
        let (_, _, trace) = pattern_search(&[0.7, 0.7, 0.7], &[-1.0; 3], &[1.0; 3], &s, &mut f).unwrap();
        assert_eq!(trace.len(), 7);
        let mut n = 0;
        let mut bad = |_: &[f64]| -> Result<f64, String> {
            n += 1;
            if n > 2 {
                Err("boom".into())
            } else {
                Ok(1.0)
            }
        };
        assert_eq!(
            pattern_search(&[0.0], &[-1.0], &[1.0], &s, &mut bad).unwrap_err(),
            "boom"
        );
    }
}
