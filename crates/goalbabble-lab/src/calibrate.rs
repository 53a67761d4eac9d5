//! The baseline a roboticist tries first (docs/design.md §2, "Calibration"): fit the nominal
//! chain's geometric errors ([`SerialChain::with_errors`]: every joint origin's translation and
//! rotation, the tail's translation) to observed samples `(q, x⁺)` by least squares
//! (Levenberg–Marquardt, the `levenberg-marquardt` crate), then solve IK on the calibrated model.
//! It explains what a rigid arm with small parameter errors has wrong; deflection such as sag is
//! no geometric parameter, and is left in its residual.

use goalbabble::body::chain::SerialChain;
use goalbabble::body::Kinematics;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

/// At most this many samples, evenly spaced, enter the fit: 30 residuals per parameter of a
/// 7-joint arm, at a fraction of a second per iteration.
pub const MAX_SAMPLES: usize = 2000;

/// A calibrated chain and how well it fits.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The nominal chain with the fitted errors.
    pub chain: SerialChain,
    /// RMS distance of the nominal model's hand from the observed positions (m).
    pub rms_before: f64,
    /// The same for the calibrated model (m).
    pub rms_after: f64,
    /// Samples used.
    pub samples: usize,
    /// Parameters fitted.
    pub params: usize,
}

struct Fit<'a> {
    base: &'a SerialChain,
    samples: Vec<(&'a [f64], &'a [f64])>,
    p: DVector<f64>,
}

impl Fit<'_> {
    fn residuals_of(&self, p: &[f64]) -> Option<DVector<f64>> {
        let chain = self.base.with_errors(p)?;
        let mut r = DVector::zeros(3 * self.samples.len());
        let mut x = [0.0; 3];
        for (i, (q, obs)) in self.samples.iter().enumerate() {
            chain.fk_unchecked(q, &mut x);
            for c in 0..3 {
                r[3 * i + c] = x[c] - obs[c];
            }
        }
        Some(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Fit<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_of(self.p.as_slice())
    }

    /// Forward differences, one parameter at a time (`h = 1e-7`).
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.residuals_of(self.p.as_slice())?;
        let h = 1e-7;
        let mut jac = DMatrix::zeros(r0.len(), self.p.len());
        let mut p = self.p.as_slice().to_vec();
        for k in 0..p.len() {
            p[k] += h;
            let rk = self.residuals_of(&p)?;
            p[k] -= h;
            jac.column_mut(k).copy_from(&((rk - &r0) / h));
        }
        Some(jac)
    }
}

fn rms(r: &DVector<f64>) -> f64 {
    (r.norm_squared() / (r.len() / 3).max(1) as f64).sqrt()
}

/// Fits `chain`'s geometric errors to `samples` (`(q, x⁺)` pairs: a command and the position
/// observed, 3-D). `None` without samples, or when the fit does not improve on the nominal chain.
pub fn calibrate(chain: &SerialChain, samples: &[(Vec<f64>, Vec<f64>)]) -> Option<Calibration> {
    let usable: Vec<&(Vec<f64>, Vec<f64>)> = samples
        .iter()
        .filter(|(q, x)| q.len() == chain.m() && x.len() == 3)
        .collect();
    if usable.is_empty() {
        return None;
    }
    let k = usable.len().min(MAX_SAMPLES);
    let picked = (0..k).map(|i| {
        let (q, x) = usable[i * usable.len() / k];
        (q.as_slice(), x.as_slice())
    });
    let fit = Fit {
        base: chain,
        samples: picked.collect(),
        p: DVector::zeros(chain.error_params()),
    };
    let before = rms(&fit.residuals()?);
    let (fit, _report) = LevenbergMarquardt::new().minimize(fit);
    let after = rms(&fit.residuals()?);
    if !(after.is_finite() && after <= before) {
        return None;
    }
    Some(Calibration {
        chain: chain.with_errors(fit.p.as_slice())?,
        rms_before: before,
        rms_after: after,
        samples: fit.samples.len(),
        params: fit.p.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use goalbabble::body::chain::baxter_left;
    use goalbabble::body::Perturbation;
    use rand::{Rng as _, SeedableRng};

    #[test]
    fn a_rigid_robot_s_errors_are_fitted_from_its_samples() {
        let model = baxter_left();
        let robot = model.perturbed(&Perturbation {
            origin: 0.01,
            tilt: 0.0175,
            marker: 0.1,
            ..Perturbation::default()
        });
        let mut rng = goalbabble::rng::Rng::seed_from_u64(3);
        let limits = model.limits().clone();
        let samples: Vec<(Vec<f64>, Vec<f64>)> = (0..400)
            .map(|_| {
                let q: Vec<f64> = (0..7)
                    .map(|j| rng.random_range(limits.min()[j]..limits.max()[j]))
                    .collect();
                let mut x = vec![0.0; 3];
                robot.fk_unchecked(&q, &mut x);
                (q, x)
            })
            .collect();
        let cal = calibrate(&model, &samples).unwrap();
        assert!(cal.rms_before > 0.05, "{}", cal.rms_before);
        assert!(cal.rms_after < 1e-4, "{}", cal.rms_after);
        assert_eq!((cal.samples, cal.params), (400, 45));
        assert!(calibrate(&model, &[]).is_none());
    }
}
