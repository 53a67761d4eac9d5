//! Straight target paths: `x*_i = x*_start + (i/L)(g − x*_start)`, `i = 1..L` (docs/design.md §4).

use serde::{Deserialize, Serialize};

/// How many intermediate targets a path from one goal to the next has.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PathLength {
    /// Always `L` steps.
    Fixed(usize),
    /// `L = max(1, ceil(‖g − x*_start‖ / step))`: steps of at most `step` metres.
    StepLength(f64),
}

impl PathLength {
    /// The number of steps `L` from `start` to `goal`.
    pub fn steps(&self, start: &[f64], goal: &[f64]) -> usize {
        match *self {
            PathLength::Fixed(l) => l.max(1),
            PathLength::StepLength(step) => {
                let d = start
                    .iter()
                    .zip(goal)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                let l = (d / step).ceil();
                if l.is_finite() && l >= 1.0 {
                    l.min(1e6) as usize
                } else {
                    1
                }
            }
        }
    }
}

/// Writes intermediate target `i` of `l` on the line from `start` to `goal` into `out`.
pub fn interpolate(start: &[f64], goal: &[f64], i: usize, l: usize, out: &mut [f64]) {
    let t = i as f64 / l as f64;
    for ((o, a), b) in out.iter_mut().zip(start).zip(goal) {
        *o = a + t * (b - a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_lengths() {
        assert_eq!(PathLength::Fixed(10).steps(&[0.0], &[5.0]), 10);
        assert_eq!(PathLength::StepLength(0.1).steps(&[0.0, 0.0], &[0.3, 0.4]), 5);
        assert_eq!(PathLength::StepLength(0.1).steps(&[0.0, 0.0], &[0.0, 0.0]), 1);
        assert_eq!(PathLength::StepLength(0.1).steps(&[0.0, 0.0], &[0.0, 0.51]), 6);
    }

    #[test]
    fn interpolation_ends_at_the_goal() {
        let mut out = [0.0; 2];
        interpolate(&[1.0, 1.0], &[2.0, 3.0], 1, 4, &mut out);
        assert_eq!(out, [1.25, 1.5]);
        interpolate(&[1.0, 1.0], &[2.0, 3.0], 4, 4, &mut out);
        assert_eq!(out, [2.0, 3.0]);
    }
}
