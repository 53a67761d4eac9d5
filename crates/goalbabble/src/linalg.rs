//! Small dense linear algebra for the learners' inner loops: allocation-free, on row-major slices.

/// Solves `A y = b` in place for a symmetric positive definite `n × n` `A` (lower triangle, row
/// major; overwritten by its Cholesky factor) and `b` (overwritten by `y`). Pivots are floored at
/// the smallest positive `f64`, so a semidefinite `A` gives a large but finite `y`; NaN in `A` or
/// `b` gives NaN in `y`.
pub(crate) fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut v = a[i * n + j];
            for k in 0..j {
                v -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = v / d;
        }
    }
    for i in 0..n {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * n + k] * b[k];
        }
        b[i] = v / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for k in i + 1..n {
            v -= a[k * n + i] * b[k];
        }
        b[i] = v / a[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solve_solves_a_positive_definite_system() {
        // A = [[4, 2, 0.4], [2, 5, 1], [0.4, 1, 3]] (lower triangle given), x = [1, -2, 0.5].
        let full = [[4.0, 2.0, 0.4], [2.0, 5.0, 1.0], [0.4, 1.0, 3.0]];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = full
            .iter()
            .map(|r| r.iter().zip(&x).map(|(a, x)| a * x).sum())
            .collect();
        let mut a = vec![4.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.4, 1.0, 3.0];
        cholesky_solve(&mut a, &mut b, 3);
        for (y, x) in b.iter().zip(&x) {
            assert!((y - x).abs() < 1e-12, "{b:?} against {x:?}");
        }
    }
}
