//! A task space made of some of another model's coordinates ([`TaskAxes`]): a planar arm
//! described in a URDF moves its hand in a plane of the root frame, and learning the constant
//! coordinate too would give the learner a dimension without information (docs/design.md §2).

use nalgebra::DMatrix;

use super::{BodyError, JointLimits, Kinematics};

/// The names of task coordinates `0, 1, 2, …`: `x`, `y`, `z`, then `x3`, `x4`, ….
pub fn axis_name(i: usize) -> String {
    ["x", "y", "z"].get(i).map_or(format!("x{i}"), |a| a.to_string())
}

/// The model `inner` observed through some of its coordinates: `x_k = f(q)[axes[k]]`. At most
/// three inner coordinates (a URDF chain's hand position).
#[derive(Debug, Clone, PartialEq)]
pub struct TaskAxes<K> {
    inner: K,
    axes: Vec<usize>,
    names: Vec<String>,
}

impl<K: Kinematics> TaskAxes<K> {
    /// Keeps `axes` (indices into `inner`'s coordinates, each at most once, in the order given).
    pub fn new(inner: K, axes: &[usize]) -> Result<Self, BodyError> {
        let n = inner.n();
        if n > 3 {
            return Err(BodyError::Invalid(format!(
                "task axes can be chosen from at most 3 coordinates, but the model has {n}"
            )));
        }
        if axes.is_empty() {
            return Err(BodyError::Invalid(
                "the task axes should name at least one coordinate, but name none".into(),
            ));
        }
        for (k, &a) in axes.iter().enumerate() {
            if a >= n {
                return Err(BodyError::Invalid(format!(
                    "task axis {a} should be below the model's {n} coordinates"
                )));
            }
            if axes[..k].contains(&a) {
                return Err(BodyError::Invalid(format!(
                    "the task axes should name each coordinate at most once, but name {} twice",
                    axis_name(a)
                )));
            }
        }
        let names = axes.iter().map(|&a| axis_name(a)).collect();
        Ok(Self {
            inner,
            axes: axes.to_vec(),
            names,
        })
    }

    /// The kept coordinates, as indices into the inner model's.
    pub fn axes(&self) -> &[usize] {
        &self.axes
    }

    /// The whole model.
    pub fn inner(&self) -> &K {
        &self.inner
    }
}

impl<K: Kinematics> Kinematics for TaskAxes<K> {
    fn m(&self) -> usize {
        self.inner.m()
    }
    fn n(&self) -> usize {
        self.axes.len()
    }
    fn limits(&self) -> &JointLimits {
        self.inner.limits()
    }
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names()
    }
    fn task_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// The inner model's `f(q)` into a stack buffer, then the kept coordinates: allocation-free.
    fn fk_unchecked(&self, q: &[f64], x: &mut [f64]) {
        let mut full = [0.0; 3];
        self.inner.fk_unchecked(q, &mut full[..self.inner.n()]);
        for (xk, &a) in x.iter_mut().zip(&self.axes) {
            *xk = full[a];
        }
    }
    /// The inner model's Jacobian, its kept rows (allocates: numerical IK only, never the
    /// learner).
    fn jacobian_unchecked(&self, q: &[f64], _x: &[f64], jac: &mut DMatrix<f64>) {
        let (n, m) = (self.inner.n(), self.inner.m());
        let mut full = [0.0; 3];
        self.inner.fk_unchecked(q, &mut full[..n]);
        let mut j = DMatrix::zeros(n, m);
        self.inner.jacobian_unchecked(q, &full[..n], &mut j);
        for (k, &a) in self.axes.iter().enumerate() {
            for c in 0..m {
                jac[(k, c)] = j[(a, c)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::chain::baxter_left;

    #[test]
    fn keeps_the_chosen_coordinates_and_their_jacobian_rows() {
        let arm = baxter_left();
        let q = [0.3, -0.5, 0.2, 1.1, -0.4, 0.9, 0.1];
        let mut full = [0.0; 3];
        arm.fk_unchecked(&q, &mut full);
        let xz = TaskAxes::new(arm.clone(), &[2, 0]).unwrap();
        assert_eq!((xz.m(), xz.n()), (7, 2));
        assert_eq!(xz.task_names(), ["z", "x"]);
        assert_eq!(xz.joint_names(), arm.joint_names());
        let mut x = [0.0; 2];
        xz.fk(&q, &mut x).unwrap();
        assert_eq!(x, [full[2], full[0]]);
        let (mut jf, mut j) = (DMatrix::zeros(3, 7), DMatrix::zeros(2, 7));
        arm.jacobian_unchecked(&q, &full, &mut jf);
        xz.jacobian_unchecked(&q, &x, &mut j);
        for c in 0..7 {
            assert_eq!((j[(0, c)], j[(1, c)]), (jf[(2, c)], jf[(0, c)]));
        }
        // A wrong output length is an error, not a panic.
        assert!(xz.fk(&q, &mut [0.0; 3]).is_err());
    }

    #[test]
    fn refuses_empty_repeated_or_missing_axes() {
        let arm = baxter_left();
        let e = TaskAxes::new(arm.clone(), &[]).unwrap_err().to_string();
        assert!(e.contains("at least one coordinate"), "{e}");
        let e = TaskAxes::new(arm.clone(), &[1, 1]).unwrap_err().to_string();
        assert!(e.contains("name y twice"), "{e}");
        let e = TaskAxes::new(arm, &[3]).unwrap_err().to_string();
        assert!(
            e.contains("task axis 3 should be below the model's 3 coordinates"),
            "{e}"
        );
    }
}
