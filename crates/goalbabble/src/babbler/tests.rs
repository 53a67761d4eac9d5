use std::sync::Arc;

use super::*;
use crate::body::{JointLimits, Kinematics, PlanarArm, SimBody};
use crate::explore::{ExploreParams, PathLength};
use crate::goal::{InterestParams, SelectorParams, Targets};
use crate::learner::LlmParams;

/// The 2-link arm that refuses every `every`-th command and, with `garbage`, reports the given
/// position instead of the true one for every `k`-th.
struct Refuser {
    inner: SimBody,
    every: u64,
    count: u64,
    garbage: Option<(u64, [f64; 2])>,
}

impl Body for Refuser {
    fn m(&self) -> usize {
        self.inner.m()
    }
    fn n(&self) -> usize {
        self.inner.n()
    }
    fn limits(&self) -> &JointLimits {
        self.inner.limits()
    }
    fn execute(&mut self, q: &[f64], x: &mut [f64]) -> Result<(), BodyError> {
        self.count += 1;
        if self.every > 0 && self.count.is_multiple_of(self.every) {
            return Err(BodyError::Refused("self-collision".into()));
        }
        self.inner.execute(q, x)?;
        if let Some((_, bad)) = self.garbage.filter(|(k, _)| self.count.is_multiple_of(*k)) {
            x.copy_from_slice(&bad);
        }
        Ok(())
    }
    fn kinematics(&self) -> Option<&dyn Kinematics> {
        self.inner.kinematics()
    }
    fn observation_noise(&self) -> f64 {
        0.0
    }
}

fn arm() -> PlanarArm {
    PlanarArm::new(
        vec![0.5, 0.5],
        0.0,
        JointLimits::new(vec![-2.0; 2], vec![2.0; 2]).unwrap(),
    )
    .unwrap()
}

fn home(arm: &PlanarArm, q: &[f64]) -> Home {
    let mut x = vec![0.0; 2];
    arm.fk_unchecked(q, &mut x);
    Home { q: q.to_vec(), x }
}

fn builder() -> GoalBabblerBuilder {
    let arm = arm();
    let goals = Targets::new(2, &[vec![0.6, 0.3], vec![0.2, 0.7], vec![-0.1, 0.6]]).unwrap();
    GoalBabbler::builder(arm.limits().clone(), home(&arm, &[0.3, 0.8]), goals)
        .llm(LlmParams {
            eta: 0.5,
            radius: 0.1,
            width: 0.1,
            cutoff: 4.0,
            ..LlmParams::default()
        })
        .explore(ExploreParams {
            sigma: 0.05,
            sigma_delta: 0.02,
            path: PathLength::Fixed(5),
            p_home: 0.2,
            home_steps: 3,
            w_eff_cap: None,
            noise_at_goal: true,
            ..ExploreParams::default()
        })
}

/// The interest selector of the phase tests: λ = γ = 0.5, the `max` rule.
fn interest() -> SelectorParams {
    SelectorParams::Interest(InterestParams::paper(0.5, 0.5))
}

fn body(every: u64) -> Refuser {
    Refuser {
        inner: SimBody::new(Arc::new(arm()), 0.0, crate::rng::stream(0, 0, Stream::Body)).unwrap(),
        every,
        count: 0,
        garbage: None,
    }
}

#[test]
fn every_step_is_one_sample_and_trials_end_on_their_goal() {
    let mut b = builder().build().unwrap();
    let mut body = body(0);
    let (mut homes, mut goal_steps) = (0, 0);
    for k in 1..=500u64 {
        let info = b.step(&mut body).unwrap();
        assert_eq!(b.samples(), k);
        assert!(info.learned);
        match info.step {
            StepKind::Home => homes += 1,
            StepKind::Goal { .. } => goal_steps += 1,
        }
        if let Some(t) = info.trial {
            let (_, x) = b.current();
            assert_eq!(t.error, crate::distance(x, b.params().goals.get(t.goal)));
        }
        assert!((0.0..=2.0).contains(&info.weight));
        assert_eq!(info.epoch_ended, k % 100 == 0);
    }
    // Paths of 5 steps, home returns of 3 after 20 % of the trials.
    let t = b.trials() as usize;
    assert!(
        goal_steps >= 5 * t && goal_steps < 5 * (t + 1),
        "{goal_steps} goal steps for {t} trials"
    );
    assert!(homes > 0);
    assert!((80..=100).contains(&b.trials()), "{} trials", b.trials());
    assert_eq!(b.epochs(), 5);
}

#[test]
fn refusals_are_skipped_and_too_many_stop_cleanly() {
    let mut b = builder().build().unwrap();
    let mut body = body(4);
    for _ in 0..300 {
        b.step(&mut body).unwrap();
    }
    assert_eq!(b.samples(), 300);
    // 399 commands: every 4th refused (99), 300 executed.
    assert_eq!(b.refused(), 99);
    // A body that refuses everything: the step gives up after 100 and the model stays usable.
    body.every = 1;
    let before = b.llm().prototypes();
    let err = b.step(&mut body).unwrap_err();
    assert_eq!(
        err,
        BabblerError::TooManyRefusals {
            count: ExploreParams::MAX_CONSECUTIVE_REFUSALS,
            reason: "self-collision".into()
        }
    );
    assert_eq!(b.llm().prototypes(), before);
    assert!(b.inverse(&[0.3, 0.3]).unwrap().iter().all(|v| v.is_finite()));
}

#[test]
fn implausible_readings_are_skipped_and_never_learned() {
    for far in [false, true] {
        let mut b = builder().build().unwrap();
        // The default: 1000 × the farthest goal's distance from home, at least 1000 m.
        assert_eq!(b.params().plausible_distance, 1000.0);
        let bad = if far { [7e3, 0.0] } else { [1e300, -1e300] };
        let mut body = Refuser {
            garbage: Some((5, bad)),
            ..body(0)
        };
        for _ in 0..400 {
            b.step(&mut body).unwrap();
        }
        // 499 commands: every 5th (99) skipped as a failed one, 400 learned.
        assert_eq!((b.samples(), b.refused()), (400, 99), "far = {far}");
        let llm = serde_json::to_string(&b.to_model().llm).unwrap();
        assert!(
            !llm.contains("null") && !llm.contains("e300"),
            "nothing of it learned: {llm}"
        );
        assert!(b.llm().prototypes() > 0);
        // Through the pull API: an error, and nothing changes.
        b.next_command();
        let before = serde_json::to_string(&b.state()).unwrap();
        let e = b.observe(Outcome::Observed(&[1e300, -1e300])).unwrap_err();
        assert!(matches!(e, BabblerError::ObservedImplausible { .. }), "{e}");
        assert!(e.to_string().contains("a wrong unit or a bad reading?"), "{e}");
        assert_eq!(serde_json::to_string(&b.state()).unwrap(), before);
    }
    // A configured limit refuses what the default lets through.
    let mut b = builder().plausible_distance(2.0).build().unwrap();
    b.next_command();
    assert!(matches!(
        b.observe(Outcome::Observed(&[3.0, 0.0])),
        Err(BabblerError::ObservedImplausible { limit, .. }) if limit == 2.0
    ));
}

#[test]
fn a_diverging_llm_stops_with_the_sample_and_keeps_a_finite_model() {
    let mut b = builder()
        .llm(LlmParams {
            eta: 30.0,
            radius: 0.1,
            width: 0.1,
            cutoff: 4.0,
            ..LlmParams::default()
        })
        .build()
        .unwrap();
    let mut body = body(0);
    let mut stopped = None;
    for _ in 0..5000 {
        match b.step(&mut body) {
            Ok(_) => {}
            Err(e) => {
                stopped = Some(e);
                break;
            }
        }
    }
    let Some(BabblerError::Diverged { sample, learner, .. }) = stopped else {
        panic!("η = 30 should diverge: {stopped:?}");
    };
    assert_eq!(learner, "LLM");
    assert_eq!(sample, b.samples() + 1, "the sample it diverged at is not counted");
    let llm = serde_json::to_string(&b.to_model().llm).unwrap();
    assert!(!llm.contains("null"), "the model stays finite: {llm}");
    assert!(b.llm().prototypes() > 0);
    assert!(b.inverse(&[0.3, 0.3]).unwrap().iter().all(|v| v.is_finite()));
}

/// With recovery on, a learner that diverges in a new phase's first epoch (before any epoch of
/// that phase has ended healthy) is reverted to the phase's start and damped; without recovery it
/// stops the run, as at any other time.
#[test]
fn a_fresh_llm_diverging_in_its_phases_first_epoch_is_recovered() {
    let arm = arm();
    let run = |recover: bool| -> Result<GoalBabbler, BabblerError> {
        let mut b = builder()
            .samples_per_epoch(50)
            .guard(GuardParams { recover })
            .phase_with(Phase {
                start_epoch: 2,
                home: home(&arm, &[-0.3, -0.8]),
                restart_llm: true,
                restart_selector: false,
            })
            .build()
            .unwrap();
        let mut body = body(0);
        while b.phase() == 0 {
            b.step(&mut body)?;
        }
        assert!(
            b.healthy.is_some() == recover,
            "the phase's start is the healthy estimate"
        );
        // The fresh LLM diverges at its first samples.
        b.llm.set_eta(1e9).unwrap();
        for _ in 0..120 {
            b.step(&mut body)?;
        }
        Ok(b)
    };
    let b = run(true).expect("recovered, not stopped");
    assert!(
        b.collapses() >= 1 && b.recoveries() >= 1,
        "{} / {}",
        b.collapses(),
        b.recoveries()
    );
    assert!(b.epochs() >= 4 && b.phase() == 1);
    let llm = serde_json::to_string(&b.to_model().llm).unwrap();
    assert!(!llm.contains("null") && !llm.contains("NaN"), "the model stays finite");
    assert!(matches!(run(false), Err(BabblerError::Diverged { .. })));
}

/// The pull API with the caller's own loop and forward model learns exactly what `step` learns.
#[test]
fn the_pull_loop_and_step_learn_the_same() {
    let arm = arm();
    let mut pushed = builder().build().unwrap();
    let mut pulled = builder().build().unwrap();
    let mut body = body(0);
    let mut x = [0.0; 2];
    for _ in 0..1000 {
        pushed.step(&mut body).unwrap();
        let q = pulled.next_command().to_vec();
        assert_eq!(q, pulled.next_command(), "asking twice gives the same command");
        arm.fk_unchecked(&q, &mut x);
        pulled.observe(Outcome::Observed(&x)).unwrap();
    }
    assert_eq!(pushed.to_model(), pulled.to_model());
    assert_eq!(pushed.samples(), pulled.samples());
}

#[test]
fn bad_observations_change_nothing_and_the_command_stays_pending() {
    let mut b = builder().build().unwrap();
    assert_eq!(b.observe(Outcome::Observed(&[0.0, 0.0])), Err(BabblerError::NoCommand));
    let q = b.next_command().to_vec();
    let before = b.state();
    assert_eq!(
        b.observe(Outcome::Observed(&[0.1])),
        Err(BabblerError::ObservedDimension { expected: 2, got: 1 })
    );
    assert!(matches!(
        b.observe(Outcome::Observed(&[0.1, f64::NAN])),
        Err(BabblerError::ObservedNonFinite { coordinate: 1, .. })
    ));
    assert_eq!(
        serde_json::to_string(&b.state()).unwrap(),
        serde_json::to_string(&before).unwrap()
    );
    assert_eq!(b.next_command(), q.as_slice());
    let info = b.observe(Outcome::Refused("guard")).unwrap();
    assert!(!info.learned && info.weight == 0.0);
    assert_eq!((b.samples(), b.refused()), (0, 1));
    let info = b.observe(Outcome::Failed("timeout"));
    assert_eq!(
        info,
        Err(BabblerError::NoCommand),
        "a refused command is no longer pending"
    );
    // A body of another shape is refused before anything is executed.
    let mut other = SimBody::new(
        Arc::new(
            PlanarArm::new(
                vec![0.5; 3],
                0.0,
                JointLimits::new(vec![-1.0; 3], vec![1.0; 3]).unwrap(),
            )
            .unwrap(),
        ),
        0.0,
        crate::rng::stream(0, 0, Stream::Body),
    )
    .unwrap();
    assert!(matches!(
        b.step(&mut other),
        Err(BabblerError::BodyShape { body_m: 3, .. })
    ));
}

/// A babbler saved at any sample — mid-path, mid-epoch, with a command pending — and restored
/// through JSON continues exactly as the uninterrupted one.
#[test]
fn a_saved_and_restored_babbler_continues_identically() {
    let arm = arm();
    let make = || {
        builder()
            .selector(interest())
            .home_as_goal(true)
            .replay(2)
            .samples_per_epoch(37)
            .phase(3, home(&arm, &[-0.3, -0.8]), true)
            .oarbf(OarbfSetup {
                params: crate::learner::OarbfParams::paper(0.5, 5.0, crate::learner::NeuronInit::Sample),
                normaliser: crate::learner::Normaliser::new(vec![-1.0, -1.0, -2.0, -2.0], vec![1.0, 1.0, 2.0, 2.0])
                    .unwrap(),
            })
            .seed(9)
            .build()
            .unwrap()
    };
    let mut whole = make();
    let mut body_a = body(7);
    for _ in 0..400 {
        whole.step(&mut body_a).unwrap();
    }
    let mut parts = make();
    let mut body_b = body(7);
    let mut x = [0.0; 2];
    // Sample 112 (after 3 epochs of 37) starts the move to the second home: 113 stops inside it.
    for stop in [1usize, 36, 37, 39, 61, 17] {
        for _ in 0..stop {
            parts.step(&mut body_b).unwrap();
        }
        // Leave a command pending before saving.
        parts.next_command();
        let json = serde_json::to_string(&parts.state()).unwrap();
        parts = GoalBabbler::from_state(serde_json::from_str(&json).unwrap()).unwrap();
    }
    // Finish the pending command by hand, then go on with step.
    let q = parts.next_command().to_vec();
    assert!(body_b.execute(&q, &mut x).is_ok());
    parts.observe(Outcome::Observed(&x)).unwrap();
    while parts.samples() < 400 {
        parts.step(&mut body_b).unwrap();
    }
    assert_eq!(whole.samples(), 400);
    assert_eq!(whole.refused(), parts.refused());
    assert_eq!(whole.phase(), 1);
    assert_eq!(whole.to_model(), parts.to_model());
    assert_eq!(
        serde_json::to_string(&whole.state()).unwrap(),
        serde_json::to_string(&parts.state()).unwrap()
    );
}

#[test]
fn phases_move_home_and_restart_the_llm() {
    let arm = arm();
    let second = home(&arm, &[-0.3, -0.8]);
    let mut b = builder()
        .samples_per_epoch(50)
        .phase(2, second.clone(), true)
        .build()
        .unwrap();
    let mut body = body(0);
    for _ in 0..100 {
        b.step(&mut body).unwrap();
    }
    assert_eq!((b.epochs(), b.phase()), (2, 0));
    let grown = b.llm().prototypes();
    assert!(grown > 1);
    // The first sample of epoch 3 is the first step home, with a fresh LLM there. The move runs
    // from the first phase's branch, so the fresh LLM learns none of its three steps.
    let info = b.step(&mut body).unwrap();
    assert_eq!(info.step, StepKind::Home);
    assert_eq!(b.phase(), 1);
    assert_eq!(b.home(), &second);
    assert!(!info.learned && info.weight == 0.0 && !info.grew, "{info:?}");
    for _ in 0..2 {
        let info = b.step(&mut body).unwrap();
        assert!(!info.learned, "{info:?}");
    }
    assert_eq!(b.current().0, second.q.as_slice(), "home after home_steps = 3");
    assert_eq!(b.llm().prototypes(), 1, "the fresh LLM learned the move home");
    assert_eq!(b.samples(), 103, "the move home is executed and counted");
    // What follows is the new phase's own babbling, learned.
    let info = b.step(&mut body).unwrap();
    assert!(info.learned && info.weight > 0.0, "{info:?}");
    // Without a fresh LLM the move home is the same LLM's and learned.
    let mut b = builder()
        .samples_per_epoch(50)
        .phase(2, second.clone(), false)
        .build()
        .unwrap();
    let mut body = self::body(0);
    for _ in 0..100 {
        b.step(&mut body).unwrap();
    }
    let info = b.step(&mut body).unwrap();
    assert_eq!((info.step, b.phase()), (StepKind::Home, 1));
    assert!(info.learned, "{info:?}");
}

/// `restart_selector`: at the second home the interest selector starts afresh (every goal at
/// interest 1, untried) only when the phase says so.
#[test]
fn a_phase_can_restart_the_goal_selector_with_the_llm() {
    let arm = arm();
    let second = home(&arm, &[-0.3, -0.8]);
    let interest = |restart_selector: bool| {
        let mut b = builder()
            .selector(interest())
            .samples_per_epoch(50)
            .phase_with(Phase {
                start_epoch: 2,
                home: second.clone(),
                restart_llm: true,
                restart_selector,
            })
            .build()
            .unwrap();
        let mut body = body(0);
        for _ in 0..101 {
            b.step(&mut body).unwrap();
        }
        assert_eq!(b.phase(), 1);
        b.interest().unwrap()
    };
    assert!(interest(true).iter().all(|v| *v == 1.0), "{:?}", interest(true));
    assert!(interest(false).iter().any(|v| *v != 1.0), "{:?}", interest(false));
}

#[test]
fn a_joint_s_noise_factor_scales_its_exploration_and_zero_leaves_it_at_the_estimate() {
    // A fresh LLM answers the home posture everywhere: the first goal command is home + noise.
    let home_q = [0.3, 0.8];
    let first = |factors: Vec<f64>| builder().joint_noise(factors).build().unwrap().next_command().to_vec();
    let whole = first(Vec::new());
    let damped = first(vec![1.0, 0.0]);
    assert!(
        whole.iter().zip(&home_q).all(|(q, h)| (q - h).abs() > 1e-6),
        "{whole:?}"
    );
    assert_eq!(damped[0], whole[0]);
    assert_eq!(damped[1], home_q[1]);
    let tenth = first(vec![1.0, 0.1]);
    assert!(
        ((tenth[1] - home_q[1]) - 0.1 * (whole[1] - home_q[1])).abs() < 1e-12,
        "{tenth:?} {whole:?}"
    );
}

#[test]
fn the_builder_checks_every_parameter() {
    let e = |b: GoalBabblerBuilder| b.build().unwrap_err().to_string();
    assert_eq!(
        e(builder().joint_noise(vec![1.0, 0.5, 0.5])),
        "explore.joint_noise should have 2 values, but has 3"
    );
    assert_eq!(
        e(builder().joint_noise(vec![1.0, 2.0])),
        "explore.joint_noise should be in [0, 1], but is 2"
    );
    let p = ExploreParams {
        sigma: -1.0,
        ..ExploreParams::default()
    };
    assert_eq!(
        e(builder().explore(p)),
        "explore.sigma should be finite and >= 0, but is -1"
    );
    let p = ExploreParams {
        p_home: 1.5,
        ..ExploreParams::default()
    };
    assert_eq!(
        e(builder().explore(p)),
        "explore.p_home should be in [0, 1], but is 1.5"
    );
    assert_eq!(
        e(builder().llm(LlmParams {
            radius: -0.1,
            ..LlmParams::default()
        })),
        "llm.radius should be finite and > 0, but is -0.1"
    );
    assert_eq!(
        e(builder().samples_per_epoch(0)),
        "schedule.samples_per_epoch should be between 1 and 1000000000, but is 0"
    );
    let mut ip = InterestParams::paper(0.5, 0.5);
    ip.lambda = 2.0;
    assert_eq!(
        e(builder().selector(SelectorParams::Interest(ip))),
        "selector.lambda should be in [0, 1], but is 2"
    );
    let arm = arm();
    assert!(e(builder().phase(0, home(&arm, &[0.0, 0.0]), true)).contains("phase 1 should start after epoch 0"));
    let outside = Home {
        q: vec![0.0, 3.0],
        x: vec![0.0, 0.0],
    };
    assert!(matches!(
        builder().phase(5, outside, true).build(),
        Err(BuildError::OutsideLimits { phase: 1, joint: 1, .. })
    ));
}

#[test]
fn a_damaged_state_is_refused() {
    let mut b = builder().build().unwrap();
    let mut body = body(0);
    for _ in 0..120 {
        b.step(&mut body).unwrap();
    }
    let json = serde_json::to_string(&b.state()).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let refused = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        edit(&mut w);
        match serde_json::from_value::<GoalBabblerState>(w) {
            Ok(s) => GoalBabbler::from_state(s).is_err(),
            Err(_) => true,
        }
    };
    assert!(refused(&|w| w["motion"]["prev_q"] = serde_json::json!([0.0])));
    assert!(refused(&|w| w["progress"]["phase"] = serde_json::json!(3)));
    assert!(refused(&|w| w["params"]["llm"]["eta"] = serde_json::json!(-1.0)));
    assert!(refused(
        &|w| w["selector"] = serde_json::json!({"kind": "random", "count": 7, "previous": null})
    ));
    assert!(refused(&|w| w["noise"]["m"] = serde_json::json!(5)));
    assert!(!refused(&|_| {}));
}

#[test]
fn a_memory_replaces_the_llm_and_refuses_what_acts_on_the_llm() {
    use crate::learner::MemoryParams;
    let params = MemoryParams {
        ridge: 0.005,
        ..MemoryParams::default()
    };
    let mut b = builder().memory(params).build().unwrap();
    let mut body = body(0);
    let mut learned = 0;
    for _ in 0..600 {
        if b.step(&mut body).unwrap().learned {
            learned += 1;
        }
    }
    let mem = b.memory().expect("a memory");
    assert_eq!(mem.len(), learned + 1, "every learned sample, and the home");
    assert_eq!(b.llm().prototypes(), 1, "the LLM stays at its start");
    // Every answer is the memory's, clipped; the goals are reached.
    let arm = arm();
    let mut x = [0.0; 2];
    for g in b.params().goals.clone().iter() {
        let q = b.inverse(g).unwrap();
        let mut want = mem.query(g).unwrap();
        arm.limits().clip(&mut want);
        assert_eq!(q, want);
        arm.fk_unchecked(&q, &mut x);
        let e = crate::distance(&x, g);
        assert!(e < 0.02, "goal {g:?} missed by {e} m");
    }
    let mut q = [0.0; 2];
    b.estimate().predict_into(
        b.params().goals.get(0),
        &mut q,
        &mut crate::learner::EstimateScratch::default(),
    );
    assert_eq!(q.to_vec(), mem.query(b.params().goals.get(0)).unwrap());
    // What acts on the LLM is refused with the memory, naming what to change.
    let setup = || OarbfSetup {
        params: crate::learner::OarbfParams::goalbabble(None),
        normaliser: crate::learner::Normaliser::new(vec![-1.0, -1.0, -2.0, -2.0], vec![1.0, 1.0, 2.0, 2.0]).unwrap(),
    };
    for (b, what) in [
        (builder().memory(params).oarbf(setup()), "an OARBF"),
        (builder().oarbf(setup()).memory(params), "an OARBF"),
        (builder().memory(params).llm(LlmParams::default()), "LLM parameters"),
        (builder().memory(params).replay(1), "replay"),
        (
            builder().memory(params).guard(GuardParams { recover: true }),
            "guard.recover",
        ),
    ] {
        match b.build() {
            Err(BuildError::Incompatible(why)) => assert!(why.contains(what), "{why}"),
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// The parameters are written as files always held them (the estimate's parts as optional
/// fields) and read back as the same estimate.
#[test]
fn the_estimate_round_trips_through_its_file_form() {
    let setup = OarbfSetup {
        params: crate::learner::OarbfParams::goalbabble(Some(50)),
        normaliser: crate::learner::Normaliser::new(vec![-1.0, -1.0, -2.0, -2.0], vec![1.0, 1.0, 2.0, 2.0]).unwrap(),
    };
    for b in [
        builder(),
        builder().oarbf(setup),
        builder().memory(crate::learner::MemoryParams::default()),
    ] {
        let p = b.params().clone();
        let text = serde_json::to_string(&p).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert!(v.get("llm").is_some() && v.get("estimate").is_none(), "{text}");
        assert_eq!(v.get("oarbf").is_some(), p.estimate.oarbf().is_some());
        assert_eq!(v.get("memory").is_some(), p.estimate.memory().is_some());
        let back: GoalBabblerParams = serde_json::from_str(&text).unwrap();
        assert_eq!(back, p);
    }
    // A file that held LLM parameters beside the memory (which never used them) is the memory.
    let mut v = serde_json::to_value(builder().params()).unwrap();
    v["memory"] = serde_json::to_value(crate::learner::MemoryParams::default()).unwrap();
    let p: GoalBabblerParams = serde_json::from_value(v).unwrap();
    assert!(matches!(p.estimate, EstimateParams::Memory(_)));
}
