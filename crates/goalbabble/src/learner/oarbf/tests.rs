//! Tests of the OARBF: both variants, growth, queries, the model file.

use super::*;
use crate::body::{JointLimits, Kinematics, PlanarArm};
use rand::Rng as _;

fn norm2r() -> Normaliser {
    let pi = std::f64::consts::PI;
    Normaliser::new(vec![-1.0, -1.0, -pi, -pi], vec![1.0, 1.0, pi, pi]).unwrap()
}

fn params(beta_x: f64) -> OarbfParams {
    OarbfParams::paper(0.5, beta_x, NeuronInit::CopyNearest)
}

#[test]
fn normalisation_round_trips() {
    let nm = Normaliser::new(vec![-2.0, 0.0, 10.0], vec![2.0, 1.0, 20.0]).unwrap();
    let v = [0.5, 0.25, 17.0];
    let mut u = [0.0; 3];
    nm.forward(&v, &mut u);
    for (a, b) in u.iter().zip([0.25, -0.5, 0.4]) {
        assert!((a - b).abs() < 1e-12, "{u:?}");
    }
    let mut back = [0.0; 3];
    nm.backward(&u, &mut back);
    for (a, b) in v.iter().zip(&back) {
        assert!((a - b).abs() < 1e-12);
    }
    assert!(Normaliser::new(vec![1.0], vec![1.0]).is_err());
    assert!(Normaliser::new(vec![0.0, 0.0], vec![1.0]).is_err());
}

#[test]
fn starts_at_home_and_activations_sum_to_one() {
    let mut net = Oarbf::new(params(5.0), norm2r(), &[0.3, 0.4], &[0.5, 1.0]).unwrap();
    assert_eq!(net.neurons(), 1);
    assert_eq!(net.beta_q(), 5.0);
    let (x, q) = net.recall(&[0.9, -0.9], &[-2.0, 2.0]);
    // One neuron: the output is its weights, i.e. the home sample.
    assert!((x[0] - 0.3).abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12);
    net.add_neuron(&[0.0, 0.5], &[1.0, -1.0]);
    net.add_neuron(&[-0.5, 0.5], &[2.0, 0.5]);
    let h = net.activations(&[0.1, 0.2], &[0.3, 0.4]);
    assert_eq!(h.len(), 3);
    assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(h.iter().all(|v| *v > 0.0));
    // β_q = (n/m) β_x.
    let net7 = Oarbf::new(
        params(5.0),
        Normaliser::new(vec![-1.0; 10], vec![1.0; 10]).unwrap(),
        &[0.0; 3],
        &[0.0; 7],
    )
    .unwrap();
    assert!((net7.beta_q() - 5.0 * 3.0 / 7.0).abs() < 1e-15);
}

#[test]
fn model_round_trips() {
    let (_, net, data) = trained_2r();
    let json = serde_json::to_string(&net.to_model()).unwrap();
    let back = Oarbf::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
    let (x, up, _) = data[3];
    assert_eq!(net.recall(&x, &up), back.recall(&x, &up));
    let mut bad = net.to_model();
    bad.weights[2].pop();
    assert!(Oarbf::from_model(&bad).unwrap_err().to_string().contains("neuron 2"));
}

#[test]
fn copy_nearest_and_sample_initialisation() {
    let mut net = Oarbf::new(params(5.0), norm2r(), &[0.3, 0.4], &[0.5, 1.0]).unwrap();
    net.add_neuron(&[0.3, 0.41], &[0.5, 1.0]);
    // Copied from the home neuron: the output at the new centre is still the home sample.
    let (x, _) = net.recall(&[0.3, 0.41], &[0.5, 1.0]);
    assert!((x[1] - 0.4).abs() < 1e-12);
    let mut s = Oarbf::new(
        OarbfParams::paper(0.5, 5.0, NeuronInit::Sample),
        norm2r(),
        &[0.3, 0.4],
        &[0.5, 1.0],
    )
    .unwrap();
    s.add_neuron(&[-0.7, 0.9], &[-1.0, 2.0]);
    assert_eq!(s.neurons(), 2);
}

/// Trains on a 2R arm's two solution branches (elbow up q2 > 0, elbow down q2 < 0) of the same
/// targets, one neuron per training pair.
/// A target with its elbow-up and elbow-down postures.
type TwoSolutions = ([f64; 2], [f64; 2], [f64; 2]);

fn trained_2r() -> (PlanarArm, Oarbf, Vec<TwoSolutions>) {
    let arm = PlanarArm::new(
        vec![0.5, 0.5],
        0.0,
        JointLimits::new(vec![-3.2; 2], vec![3.2; 2]).unwrap(),
    )
    .unwrap();
    // Targets on an arc, both elbow solutions analytically.
    let mut data = Vec::new();
    for i in 0..25 {
        let a = 0.2 + 1.0 * i as f64 / 24.0;
        let r = 0.7;
        let x = [r * a.cos(), r * a.sin()];
        let c2 = (r * r - 0.5) / 0.5;
        let q2 = c2.acos();
        let solve = |q2: f64| {
            let q1 = x[1].atan2(x[0]) - (0.5 * q2.sin()).atan2(0.5 + 0.5 * q2.cos());
            [q1, q2]
        };
        data.push((x, solve(q2), solve(-q2)));
    }
    let (x0, up0, _) = data[12];
    let mut net = Oarbf::new(OarbfParams::paper(0.5, 20.0, NeuronInit::Sample), norm2r(), &x0, &up0).unwrap();
    for (x, up, down) in &data {
        net.add_neuron(x, up);
        net.add_neuron(x, down);
    }
    let mut rng = crate::rng::stream(1, 0, crate::rng::Stream::Targets);
    for _ in 0..20_000 {
        let (x, up, down) = data[rng.random_range(0..data.len())];
        net.learn(&x, if rng.random::<bool>() { &up } else { &down }, 1.0)
            .unwrap();
    }
    (arm, net, data)
}

#[test]
fn a_trained_network_reproduces_its_training_pairs() {
    let (_, net, data) = trained_2r();
    let mut worst: f64 = 0.0;
    for (x, up, down) in &data {
        for q in [up, down] {
            let (xh, qh) = net.recall(x, q);
            worst = worst.max(crate::distance(&xh, x)).max(crate::distance(&qh, q) / 6.0);
        }
    }
    assert!(worst < 0.05, "worst reconstruction error {worst}");
}

#[test]
fn feedback_converges_to_the_solution_of_the_start_posture() {
    let (arm, net, data) = trained_2r();
    let mut x = [0.0; 2];
    for (target, up, down) in data.iter().skip(2).step_by(3) {
        for (want, sign) in [(up, 1.0), (down, -1.0)] {
            // Start near the branch: the right elbow sign, 0.3 rad off.
            let start = [want[0] + 0.3, want[1] - sign * 0.3];
            let fb = net.inverse(target, &start, 1e-6, 500, &mut OarbfScratch::default());
            assert!(fb.converged, "no fixed point from {start:?}");
            assert!(
                fb.value[1].signum() == sign,
                "switched branch: {:?} from {start:?}",
                fb.value
            );
            arm.fk_unchecked(&fb.value, &mut x);
            assert!(crate::distance(&x, target) < 0.03, "reached {x:?} for {target:?}");
        }
    }
    // Forward query: clamp q, iterate x.
    let (target, up, _) = data[10];
    let fb = net.forward(&up, &[0.0, 0.0], 1e-6, 500, &mut OarbfScratch::default());
    assert!(
        crate::distance(&fb.value, &target) < 0.03,
        "{:?} vs {target:?}",
        fb.value
    );
}

#[test]
fn the_fixed_point_iteration_is_the_network_fed_its_own_output() {
    // k iterations of the paper's query are k recalls, each fed the last one's answer in the free
    // coordinates and the query's own values in the clamped ones.
    let (_, net, data) = trained_2r();
    let (target, up, _) = data[7];
    let start = [up[0] + 0.4, up[1] - 0.3];
    let mut s = OarbfScratch::default();
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(u, v)| (u - v).abs() < 1e-12);
    let mut q = start.to_vec();
    let mut x = vec![0.0, 0.0];
    for k in 1..=4 {
        q = net.recall(&target, &q).1;
        let fb = net.inverse(&target, &start, 0.0, k, &mut s);
        assert_eq!(fb.iterations, k);
        assert!(
            close(&fb.value, &q),
            "inverse, {k} iterations: {:?} against {q:?}",
            fb.value
        );
        x = net.recall(&x, &up).0;
        let fb = net.forward(&up, &[0.0, 0.0], 0.0, k, &mut s);
        assert!(
            close(&fb.value, &x),
            "forward, {k} iterations: {:?} against {x:?}",
            fb.value
        );
    }
}

/// A sample `(x, q)` of the 2R arm.
type Pair = ([f64; 2], [f64; 2]);

/// A 2R arm (links 0.5 m) and samples of both elbow branches over a 2-D patch of postures.
fn patch_2r(count: usize) -> (PlanarArm, Vec<Pair>) {
    let arm = PlanarArm::new(
        vec![0.5, 0.5],
        0.0,
        JointLimits::new(vec![-3.2; 2], vec![3.2; 2]).unwrap(),
    )
    .unwrap();
    let mut rng = crate::rng::stream(3, 0, crate::rng::Stream::Targets);
    let mut x = [0.0; 2];
    let data = (0..count)
        .map(|i| {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            let q = [rng.random_range(0.0..1.5), sign * rng.random_range(0.6..2.4)];
            arm.fk_unchecked(&q, &mut x);
            (x, q)
        })
        .collect();
    (arm, data)
}

/// A network following `rules`, with one neuron at `(x0, q0)`.
fn with(rules: Rules, x0: &[f64], q0: &[f64]) -> Oarbf {
    Oarbf::with_rules(OarbfParams::goalbabble(rules.max_neurons), rules, norm2r(), x0, q0).unwrap()
}

fn grown(rules: Rules, data: &[Pair], passes: usize) -> Oarbf {
    let (x0, q0) = data[0];
    let mut net = with(rules, &x0, &q0);
    for _ in 0..passes {
        for (x, q) in data {
            net.grow(x, q, false);
            net.learn(x, q, 1.0).unwrap();
        }
    }
    net
}

/// goalbabble's local linear outputs, own growth below `min_activation` and Newton queries, with
/// `β_x = 20`, fixed centres, no recycling and each neuron fitting its own prediction.
fn local(min_activation: f64) -> Rules {
    Rules {
        beta_x: 20.0,
        min_activation: Some(min_activation),
        center_rate: 0.0,
        recycle: 0.0,
        global_error: 0.0,
        ..OarbfParams::goalbabble(None).rules()
    }
}

/// Mean task error and the share of queries that kept the start's elbow sign, for targets of
/// the patch queried from their own solution moved 0.3 rad.
fn queries(arm: &PlanarArm, net: &mut Oarbf, data: &[Pair], max_iter: usize) -> (f64, f64) {
    let (mut err, mut kept, mut k) = (0.0, 0.0, 0.0);
    let mut x = [0.0; 2];
    for (target, q) in data.iter().step_by(37).take(40) {
        let start = [q[0] + 0.3, q[1] - 0.3 * q[1].signum()];
        let fb = net.inverse(target, &start, 1e-6, max_iter, &mut OarbfScratch::default());
        arm.fk_unchecked(&fb.value, &mut x);
        err += crate::distance(&x, target);
        kept += f64::from(u8::from(fb.value[1].signum() == q[1].signum()));
        k += 1.0;
    }
    (err / k, kept / k)
}

#[test]
fn local_linear_outputs_with_newton_queries_beat_constant_outputs_of_the_same_size() {
    let (arm, data) = patch_2r(3000);
    let mut ll = grown(local(0.05), &data, 2);
    let h = ll.neurons();
    assert!((10..200).contains(&h), "{h} neurons");
    // The paper's constant outputs with the same centres, fitted by the gradient step.
    let mut constant = Oarbf::new(
        OarbfParams::paper(0.5, 20.0, NeuronInit::Sample),
        norm2r(),
        &data[0].0,
        &data[0].1,
    )
    .unwrap();
    for c in ll.to_model().centers.iter().skip(1) {
        let mut raw = [0.0; 4];
        ll.norm.backward(c, &mut raw);
        constant.add_neuron(&raw[..2], &raw[2..]);
    }
    for _ in 0..20 {
        for (x, q) in &data {
            constant.learn(x, q, 1.0).unwrap();
        }
    }
    assert_eq!(constant.neurons(), h);
    let (e_ll, kept_ll) = queries(&arm, &mut ll, &data, 50);
    let (e_c, _) = queries(&arm, &mut constant, &data, 200);
    // Measured: 10.5 mm with 14 neurons against 91 mm.
    assert!(e_ll < 0.015, "local linear: {e_ll} m");
    assert!(e_ll < 0.3 * e_c, "local linear {e_ll} m against constant {e_c} m");
    assert!(kept_ll >= 0.95, "branch kept in {kept_ll}");
}

#[test]
fn a_share_of_the_networks_error_in_the_local_fits_lowers_the_query_error() {
    let (arm, data) = patch_2r(3000);
    let mut own = grown(local(0.05), &data, 2);
    let mut shared = grown(
        Rules {
            global_error: 0.3,
            ..local(0.05)
        },
        &data,
        2,
    );
    assert_eq!(own.neurons(), shared.neurons(), "growth does not depend on the error");
    let (e_own, _) = queries(&arm, &mut own, &data, 50);
    let (e_shared, kept) = queries(&arm, &mut shared, &data, 50);
    // Measured: 8.9 mm against 10.5 mm (κ 0.1 / 0.2 / 0.5 / 0.7: 9.9 / 9.4 / 8.2 / 8.5 mm).
    assert!(e_shared < 0.92 * e_own, "queries {e_shared} m against {e_own} m");
    assert!(kept >= 0.95, "branch kept in {kept}");
}

#[test]
fn newton_queries_converge_in_fewer_steps_than_the_fixed_point_iteration() {
    let (arm, data) = patch_2r(3000);
    let mut newton = grown(local(0.05), &data, 2);
    let mut fixed = newton.clone();
    fixed.rules.newton = false;
    let (e_newton, _) = queries(&arm, &mut newton, &data, 20);
    let (e_fixed, _) = queries(&arm, &mut fixed, &data, 20);
    assert!(
        e_newton < 0.5 * e_fixed,
        "20 steps: Newton {e_newton} m, fixed point {e_fixed} m"
    );
}

#[test]
fn the_residual_tells_learned_targets_from_unlearned_ones() {
    let (arm, data) = patch_2r(3000);
    let net = grown(local(0.05), &data, 2);
    let mut learned: Vec<f64> = data
        .iter()
        .step_by(37)
        .take(40)
        .map(|(t, q)| {
            net.inverse(
                t,
                &[q[0] + 0.3, q[1] - 0.3 * q[1].signum()],
                1e-6,
                50,
                &mut OarbfScratch::default(),
            )
            .residual
        })
        .collect();
    learned.sort_by(f64::total_cmp);
    // Targets the patch (shoulder 0..1.5 rad) never reached: shoulder 2.6..3 rad.
    let mut x = [0.0; 2];
    let mut unlearned: Vec<f64> = (0..10)
        .map(|i| {
            let q = [2.6 + 0.04 * i as f64, 1.2];
            arm.fk_unchecked(&q, &mut x);
            net.inverse(&x, &data[0].1, 1e-6, 50, &mut OarbfScratch::default())
                .residual
        })
        .collect();
    unlearned.sort_by(f64::total_cmp);
    // Measured: learned median 1.0e-4, largest 5.8e-4; unlearned smallest 2.6e-3, median 3.0e-3.
    assert!(learned[20] < 1e-3, "median residual of learned targets {}", learned[20]);
    assert!(
        unlearned[5] > 10.0 * learned[20] && unlearned[0] > 2.0 * learned[39],
        "unlearned {unlearned:?} against learned {learned:?}"
    );
}

#[test]
fn own_growth_adds_a_neuron_only_where_none_is_active_enough() {
    let (_, data) = patch_2r(200);
    let (x0, q0) = data[0];
    let mut net = with(local(0.5), &x0, &q0);
    assert!(
        !net.grow(&x0, &q0, true),
        "the home sample is the first neuron's centre"
    );
    let far = data.iter().find(|(_, q)| (q[1] - q0[1]).abs() > 2.0).unwrap();
    assert!(net.grow(&far.0, &far.1, false));
    assert_eq!(net.neurons(), 2);
    // Shared growth follows the LLM's flag alone.
    let mut shared = Oarbf::new(OarbfParams::paper(0.5, 20.0, NeuronInit::Sample), norm2r(), &x0, &q0).unwrap();
    assert!(!shared.grow(&far.0, &far.1, false) && shared.grow(&x0, &q0, true));
    // The size budget stops growth, not learning.
    let budget = Rules {
        max_neurons: Some(5),
        ..local(0.5)
    };
    let unlimited = grown(local(0.5), &data, 1);
    let mut capped = grown(budget, &data, 1);
    assert!(unlimited.neurons() > 5, "{} neurons", unlimited.neurons());
    assert_eq!(capped.neurons(), 5);
    assert!(!capped.grow(&far.0, &far.1, false));
    let before = capped.recall(&far.0, &far.1);
    capped.learn(&far.0, &far.1, 1.0).unwrap();
    assert_ne!(capped.recall(&far.0, &far.1), before);
}

#[test]
fn a_full_budget_recycles_the_least_used_old_neuron() {
    let (_, data) = patch_2r(400);
    let up: Vec<Pair> = data.iter().filter(|(_, q)| q[1] > 0.0).copied().collect();
    let down: Vec<Pair> = data.iter().filter(|(_, q)| q[1] < 0.0).copied().collect();
    // One sample of the other branch, learned once (a neuron exploration placed and left),
    // then the elbow-up half of the patch three times.
    let run = |p: Rules| {
        let (x0, q0) = up[0];
        let mut net = with(p, &x0, &q0);
        let (xo, qo) = down[0];
        assert!(net.grow(&xo, &qo, false));
        net.learn(&xo, &qo, 1.0).unwrap();
        for _ in 0..3 {
            for (x, q) in &up {
                net.grow(x, q, false);
                net.learn(x, q, 1.0).unwrap();
            }
        }
        net
    };
    let recycling = |budget: usize, recycle: f64, recycle_age: u64| Rules {
        max_neurons: Some(budget),
        recycle,
        recycle_age,
        ..local(0.5)
    };
    let h = run(local(0.5)).neurons();
    assert!(h > 3, "{h} neurons");
    // A sample of the other branch far from the left one: novel to every neuron.
    let (xn, qn) = *down
        .iter()
        .max_by(|a, b| distance_sq(&a.1, &down[0].1).total_cmp(&distance_sq(&b.1, &down[0].1)))
        .unwrap();
    let mut net = run(recycling(h, 5.0, 100));
    assert_eq!(net.neurons(), h, "the budget is full");
    let before = net.to_model();
    assert!(before.usage[1] < 5.0, "the left neuron served {}", before.usage[1]);
    assert!(before
        .usage
        .iter()
        .enumerate()
        .all(|(i, &u)| i == 1 || u > before.usage[1]));
    assert!(net.grow(&xn, &qn, false), "it recycles");
    let after = net.to_model();
    assert_eq!(net.neurons(), h);
    let mut z = vec![0.0; 4];
    norm2r().forward(&[xn[0], xn[1], qn[0], qn[1]], &mut z);
    assert_eq!(after.centers[1], z, "the least used neuron moved to the sample");
    assert_eq!((after.usage[1], after.born[1]), (0.0, after.seen));
    for i in (0..h).filter(|&i| i != 1) {
        assert_eq!(after.centers[i], before.centers[i], "neuron {i} kept");
    }
    // Not without recycling, not when the least used neuron is too young or used too much,
    // and never for a sample a neuron is active enough for.
    for p in [
        recycling(h, 0.0, 100),
        recycling(h, 5.0, 100_000),
        recycling(h, 1e-9, 100),
    ] {
        let mut net = run(p);
        assert!(!net.grow(&xn, &qn, false));
        assert_eq!(net.to_model().centers, run(p).to_model().centers);
    }
    let (xu, qu) = up[5];
    assert!(!run(recycling(h, 5.0, 100)).grow(&xu, &qu, false));
    // A new phase's home at a full budget: it takes a neuron's place, never one more.
    let mut net = run(recycling(h, 5.0, 100));
    assert!(net.add_home(&xn, &qn));
    assert_eq!(net.neurons(), h);
    assert_eq!(
        net.to_model().centers[1],
        z,
        "the home took the least used neuron's place"
    );
    let mut net = run(recycling(h, 0.0, 100));
    assert!(!net.add_home(&xn, &qn));
    assert_eq!(net.neurons(), h, "without recycling the full network keeps its neurons");
    let mut net = run(recycling(h + 1, 0.0, 100));
    assert!(net.add_home(&xn, &qn));
    assert_eq!(net.neurons(), h + 1, "below the budget the home gets a neuron");
}

#[test]
fn both_networks_round_trip_through_their_model() {
    let (_, data) = patch_2r(400);
    for p in [
        OarbfParams::goalbabble(Some(30)),
        OarbfParams::paper(0.5, 20.0, NeuronInit::CopyNearest),
    ] {
        let (x0, q0) = data[0];
        let mut net = Oarbf::new(p, norm2r(), &x0, &q0).unwrap();
        for (x, q) in &data {
            net.grow(x, q, true);
            net.learn(x, q, 1.0).unwrap();
        }
        assert!(net.neurons() > 5, "{p:?}: {} neurons", net.neurons());
        let json = serde_json::to_string(&net.to_model()).unwrap();
        let mut back = Oarbf::from_model(&serde_json::from_str(&json).unwrap()).unwrap();
        let (x, q) = data[7];
        assert_eq!(net.recall(&x, &q), back.recall(&x, &q));
        net.learn(&x, &q, 1.0).unwrap();
        back.learn(&x, &q, 1.0).unwrap();
        assert_eq!(net.to_model(), back.to_model(), "{p:?}");
        if matches!(p, OarbfParams::Goalbabble { .. }) {
            let mut bad = net.to_model();
            bad.slopes[1].pop();
            assert!(Oarbf::from_model(&bad).is_err());
        }
        let mut bad = net.to_model();
        bad.usage[0] = f64::NAN;
        assert!(Oarbf::from_model(&bad).is_err());
        let mut bad = net.to_model();
        bad.born[0] = bad.seen + 1;
        assert!(Oarbf::from_model(&bad).is_err());
        // A file without usage: all neurons start unused.
        let mut old = net.to_model();
        (old.usage, old.born, old.seen) = (Vec::new(), Vec::new(), 0);
        assert_eq!(
            Oarbf::from_model(&old).unwrap().to_model().usage,
            vec![0.0; net.neurons()]
        );
    }
}

#[test]
fn a_followed_centre_leaves_its_neurons_answer_and_fit_unchanged() {
    let (_, data) = patch_2r(300);
    // One neuron (no growth): its answer is its own local model everywhere.
    let p = Rules {
        min_activation: None,
        ..local(0.05)
    };
    let mut fixed = grown(p, &data, 1);
    let mut moved = fixed.clone();
    moved.rules.center_rate = 0.5;
    let (x, q) = data[3];
    let mut s = OarbfScratch::default();
    moved.load(&mut s, &x, &q);
    moved.activate(&mut s);
    moved.follow(&mut s, 1.0);
    // Half the way to the sample (rate 0.5, weight 1, the lone neuron's activation 1).
    let before = distance_sq(&fixed.centers, &s.z);
    let after = distance_sq(&moved.centers, &s.z);
    assert!(before > 1e-4, "the sample sits on the centre");
    assert!(
        (after - 0.25 * before).abs() < 1e-12 * before,
        "{after} against {before}"
    );
    moved.rules.center_rate = 0.0;
    for (x, q) in data.iter().skip(5).step_by(29) {
        let (a, b) = (fixed.recall(x, q), moved.recall(x, q));
        assert!(
            distance_sq(&a.0, &b.0) + distance_sq(&a.1, &b.1) < 1e-20,
            "{a:?} against {b:?}"
        );
    }
    // The covariance moved with the coordinates: the next fits agree too.
    for (x, q) in data.iter().take(20) {
        fixed.learn(x, q, 1.0).unwrap();
        moved.learn(x, q, 1.0).unwrap();
    }
    for (x, q) in data.iter().skip(7).step_by(31) {
        let (a, b) = (fixed.recall(x, q), moved.recall(x, q));
        assert!(
            distance_sq(&a.0, &b.0) + distance_sq(&a.1, &b.1) < 1e-16,
            "{a:?} against {b:?}"
        );
    }
}

fn distance_sq(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| (u - v) * (u - v)).sum()
}

#[test]
fn new_parameters_are_checked() {
    for (p, name) in [
        (
            OarbfParams::goalbabble(Some(0)),
            "oarbf.max_neurons should be at least 1, but is 0",
        ),
        (
            OarbfParams::paper(-0.5, 20.0, NeuronInit::Sample),
            "oarbf.eta should be finite and > 0, but is -0.5",
        ),
        (
            OarbfParams::paper(0.5, f64::NAN, NeuronInit::Sample),
            "oarbf.beta_x should be finite and > 0, but is NaN",
        ),
    ] {
        assert_eq!(p.check().unwrap_err().to_string(), name);
    }
    assert!(OarbfParams::goalbabble(None).check().is_ok());
}

#[test]
fn files_that_spell_out_a_networks_rules_read_as_that_network() {
    let read = |params: &str| -> Result<OarbfModel, serde_json::Error> {
        serde_json::from_str(&format!(
            r#"{{"n":2,"m":2,"params":{params},"norm":{{"lo":[-1,-1,-3,-3],"hi":[1,1,3,3]}},"centers":[[0,0,0,0]],"weights":[[0,0,0,0]]}}"#
        ))
    };
    let paper = read(r#"{"eta":0.9,"beta_x":32.375,"init":"copy_nearest"}"#).unwrap();
    assert_eq!(paper.params, OarbfParams::paper(0.9, 32.375, NeuronInit::CopyNearest));
    let gb = read(
        r#"{"eta":0.9,"beta_x":48.0,"init":"copy_nearest","min_activation":0.008,"update":"local_linear","prior":100.0,"query":"newton","center_rate":0.01,"max_neurons":100,"recycle":20.0,"global_error":0.3}"#,
    )
    .unwrap();
    assert_eq!(gb.params, OarbfParams::goalbabble(Some(100)));
    let e = read(r#"{"eta":0.9,"beta_x":5.0,"init":"sample","update":"rls"}"#).unwrap_err();
    assert!(
        e.to_string().contains("neither the paper's network nor goalbabble's"),
        "{e}"
    );
    let named = read(r#"{"kind":"goalbabble"}"#).unwrap();
    assert_eq!(named.params, OarbfParams::goalbabble(None));
}
