//! The goal-babbling sample weights of eq. (6):
//! `w_dir = ½ (1 + cos∠(x*_t − x*_{t−1}, x⁺_t − x⁺_{t−1}))`,
//! `w_eff = ‖x⁺_t − x⁺_{t−1}‖ · ‖q⁺_t − q⁺_{t−1}‖⁻¹`, `w = w_dir · w_eff`.

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|a| a * a).sum::<f64>().sqrt()
}

/// `w_dir` from the intended and the observed movement; 0 when either did not move.
pub fn direction(target_prev: &[f64], target: &[f64], x_prev: &[f64], x: &[f64]) -> f64 {
    let mut dot = 0.0;
    let (mut nt, mut nx) = (0.0, 0.0);
    for i in 0..target.len() {
        let dt = target[i] - target_prev[i];
        let dx = x[i] - x_prev[i];
        dot += dt * dx;
        nt += dt * dt;
        nx += dx * dx;
    }
    let denom = (nt * nx).sqrt();
    if denom > 0.0 && denom.is_finite() {
        (0.5 * (1.0 + dot / denom)).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// `w_eff`, optionally capped at `cap`; 0 when the joints did not move (no information about the
/// efficiency, and the ratio is undefined) or when the ratio overflows.
pub fn efficiency(x_prev: &[f64], x: &[f64], q_prev: &[f64], q: &[f64], cap: Option<f64>) -> f64 {
    let dx = norm(x.iter().zip(x_prev).map(|(a, b)| a - b));
    let dq = norm(q.iter().zip(q_prev).map(|(a, b)| a - b));
    let w = dx / dq;
    if dq > 0.0 && w.is_finite() {
        cap.map_or(w, |c| w.min(c))
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_weight_cases() {
        // Same direction: 1; opposite: 0; orthogonal: ½; 60°: ¾.
        assert!((direction(&[0.0, 0.0], &[1.0, 0.0], &[0.0, 0.0], &[0.3, 0.0]) - 1.0).abs() < 1e-15);
        assert!(direction(&[0.0, 0.0], &[1.0, 0.0], &[0.0, 0.0], &[-0.3, 0.0]).abs() < 1e-15);
        assert!((direction(&[0.0, 0.0], &[1.0, 0.0], &[1.0, 1.0], &[1.0, 3.0]) - 0.5).abs() < 1e-15);
        let c = 60f64.to_radians();
        assert!((direction(&[0.0, 0.0], &[2.0, 0.0], &[0.0, 0.0], &[c.cos(), c.sin()]) - 0.75).abs() < 1e-12);
        // No motion of either: weight 0.
        assert_eq!(direction(&[1.0, 1.0], &[1.0, 1.0], &[0.0, 0.0], &[1.0, 0.0]), 0.0);
        assert_eq!(direction(&[0.0, 0.0], &[1.0, 0.0], &[0.5, 0.5], &[0.5, 0.5]), 0.0);
    }

    #[test]
    fn efficiency_weight_cases() {
        // ‖Δx‖ = 0.5, ‖Δq‖ = 0.25 → 2; capped at 1 → 1.
        let w = efficiency(&[0.0, 0.0], &[0.3, 0.4], &[1.0, 1.0, 1.0], &[1.0, 1.0, 1.25], None);
        assert!((w - 2.0).abs() < 1e-12);
        assert_eq!(
            efficiency(&[0.0, 0.0], &[0.3, 0.4], &[1.0, 1.0, 1.0], &[1.0, 1.0, 1.25], Some(1.0)),
            1.0
        );
        // Joints still: 0.
        assert_eq!(
            efficiency(&[0.0, 0.0], &[0.3, 0.4], &[1.0, 1.0], &[1.0, 1.0], None),
            0.0
        );
    }
}
