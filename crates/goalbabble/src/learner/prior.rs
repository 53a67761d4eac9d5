//! A start from the model you have (docs/design.md §3, "Starting from a model"): instead of one
//! prototype at the home, the LLM starts with prototypes where the goals are, each with the
//! posture the nominal model's IK gives there (continued from the nearest solved neighbour, so
//! that every one lies on the home's branch) and the map of the model's Jacobian there,
//! `W = Jᵀ (J Jᵀ + λ² I)⁻¹`. Learning from observed samples then corrects what the model has wrong.

use nalgebra::DMatrix;

use super::llm::{Llm, LlmError, LlmParams};
use crate::body::ik::{solve_from, ReachSearch};
use crate::body::Kinematics;
use crate::distance;
use crate::goal::Targets;
use crate::Home;

/// Damping `λ` of the maps' pseudo-inverse (in the model's units: m per rad).
const DAMPING: f64 = 0.01;

/// The damped pseudo-inverse of the model's Jacobian at `q`, column-major `m × n` (an LLM map).
fn map_at(model: &dyn Kinematics, q: &[f64]) -> Vec<f64> {
    let (m, n) = (model.m(), model.n());
    let mut x = vec![0.0; n];
    model.fk_unchecked(q, &mut x);
    let mut jac = DMatrix::<f64>::zeros(n, m);
    model.jacobian_unchecked(q, &x, &mut jac);
    let jjt = &jac * jac.transpose() + DMatrix::identity(n, n) * (DAMPING * DAMPING);
    match jjt.try_inverse() {
        Some(inv) => (jac.transpose() * inv).as_slice().to_vec(),
        None => vec![0.0; m * n],
    }
}

/// An LLM that starts from `model`: its home prototype `c = x_home, o = q_home` with the model's
/// map there, then, nearest to the home first, a prototype at every point of `points` farther than
/// the insertion radius from every one before it that the model's IK reaches (to 0.1 mm, from the
/// nearest prototype's posture). `home.x` should be the model's hand at `home.q`.
pub fn llm_from_model(
    params: LlmParams,
    model: &dyn Kinematics,
    home: &Home,
    points: &Targets,
) -> Result<Llm, LlmError> {
    let mut llm = Llm::new(params, &home.x, &home.q)?;
    llm.set_map(0, &map_at(model, &home.q))?;
    let mut order: Vec<&[f64]> = points.iter().collect();
    order.sort_by(|a, b| distance(a, &home.x).total_cmp(&distance(b, &home.x)));
    let search = ReachSearch::default();
    let r = params.radius;
    // The postures of the prototypes placed so far, to continue from.
    let mut placed: Vec<(Vec<f64>, Vec<f64>)> = vec![(home.x.clone(), home.q.clone())];
    for p in order {
        let Some((_, q_near)) = placed
            .iter()
            .min_by(|a, b| distance(&a.0, p).total_cmp(&distance(&b.0, p)))
            .filter(|(c, _)| distance(c, p) > r)
        else {
            continue;
        };
        let Some(q) = solve_from(model, p, q_near.clone(), &search) else {
            continue;
        };
        llm.add_prototype(p, &q, &map_at(model, &q))?;
        placed.push((p.to_vec(), q));
    }
    Ok(llm)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{JointLimits, PlanarArm};
    use crate::learner::LlmScratch;

    #[test]
    fn a_start_from_the_model_already_reaches_the_goals_on_the_model() {
        let arm = PlanarArm::new(
            vec![0.3, 0.3, 0.2],
            0.0,
            JointLimits::new(vec![-2.5; 3], vec![2.5; 3]).unwrap(),
        )
        .unwrap();
        let q_home = vec![0.3, 0.6, 0.6];
        let mut x_home = vec![0.0; 2];
        arm.fk_unchecked(&q_home, &mut x_home);
        let goals: Vec<Vec<f64>> = (0..30)
            .map(|i| {
                let a = 0.2 + 0.04 * i as f64;
                vec![0.55 * a.cos(), 0.55 * a.sin()]
            })
            .collect();
        let targets = Targets::new(2, &goals).unwrap();
        let params = LlmParams {
            radius: 0.05,
            width: 0.05,
            ..LlmParams::default()
        };
        let home = Home {
            q: q_home.clone(),
            x: x_home,
        };
        let llm = llm_from_model(params, &arm, &home, &targets).unwrap();
        assert!(llm.prototypes() > 10, "{}", llm.prototypes());
        let mut s = LlmScratch::default();
        let (mut q, mut x) = (vec![0.0; 3], vec![0.0; 2]);
        let mut worst: f64 = 0.0;
        for g in &goals {
            llm.predict(g, &mut q, &mut s).unwrap();
            arm.fk_unchecked(&q, &mut x);
            worst = worst.max(distance(&x, g));
        }
        assert!(worst < 0.01, "worst {worst}");
        // From the home alone it would answer q_home everywhere.
        let fresh = Llm::new(params, &home.x, &q_home).unwrap();
        fresh.predict(&goals[29], &mut q, &mut s).unwrap();
        assert_eq!(q, q_home);
    }
}
