//! Benchmarks of goal babbling: one `GoalBabbler::step` on the 10R arm with the paper's scheme and
//! with goalbabble's defaults (~100 and ~1000 prototypes), one validation of 120 targets (fresh and
//! with the gathers kept), on Baxter likewise, one LLM query, an OARBF feedback query and a step with the OARBF learning alongside,
//! Baxter's chain FK and a Baxter step, a whole 500 × 100-sample run (validation every epoch
//! included), and learning explauto's 50-joint arm from 10 000 samples with the LLM and with the
//! sample memory (learning only, as explauto is timed), plus one memory query.
//!
//! `cargo bench -p goalbabble-bench --bench babble`; figures are recorded in docs/speed.md.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use goalbabble::body::{Body, SimBody};
use goalbabble::eval::{evaluate, evaluate_cached, validate_cached};
use goalbabble::learner::{GatherCache, LlmScratch};
use goalbabble::GoalBabbler;
use goalbabble_lab::run::{run, sim_body};
use goalbabble_lab::{config, Prepared};

fn prepared(preset: &str, overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some(preset), &ov).expect("preset")).expect("targets")
}

/// A babbling robot after `warm` samples, ready to step on.
struct Rig {
    body: SimBody,
    babbler: GoalBabbler,
}

impl Rig {
    fn new(preset: &str, overrides: &[&str], warm: usize) -> Self {
        let p = prepared(preset, overrides);
        let body = sim_body(&p, 1, 0).expect("body");
        let babbler = p.babbler(1, 0, body.limits()).expect("babbler");
        let mut rig = Rig { body, babbler };
        for _ in 0..warm {
            rig.step();
        }
        rig
    }

    fn step(&mut self) {
        self.babbler.step(&mut self.body).expect("step");
    }
}

fn benches(c: &mut Criterion) {
    // The paper's scheme (the configuration recorded before goalbabble's own defaults), then goalbabble's defaults.
    let mut rig = Rig::new("planar10-paper", &[], 50_000);
    let k = rig.babbler.llm().prototypes();
    c.bench_function(&format!("babble step, 10R, paper's scheme, {k} prototypes"), |b| {
        b.iter(|| rig.step())
    });
    // One validation of the 120 training targets with that LLM: fresh queries, and with the
    // gathers kept from the last validation (as a run keeps them between epochs).
    let p = prepared("planar10-paper", &[]);
    let (llm, kin) = (rig.babbler.llm().clone(), p.config.body.model.as_ref());
    c.bench_function("validation of 120 targets, 10R, paper's scheme, fresh", |b| {
        b.iter(|| evaluate(&llm, kin, &p.train, None).rmse())
    });
    let mut cache = GatherCache::new();
    c.bench_function("validation of 120 targets, 10R, paper's scheme, gathers kept", |b| {
        b.iter(|| evaluate_cached(&llm, kin, &p.train, None, &mut cache).rmse())
    });
    // And the errors alone, as a run validates after every epoch.
    c.bench_function("validation of 120 targets, 10R, paper's scheme, errors alone", |b| {
        b.iter(|| validate_cached(&llm, kin, &p.train, None, &mut cache).rmse())
    });
    let mut rig = Rig::new(
        "baxter-paper",
        &["selector.kind=\"random\"", "replay.enabled=false"],
        5000,
    );
    let k = rig.babbler.llm().prototypes();
    c.bench_function(
        &format!("babble step, baxter-left, random goals, {k} prototypes"),
        |b| b.iter(|| rig.step()),
    );
    let mut rig = Rig::new("baxter", &[], 5000);
    let k = rig.babbler.llm().prototypes();
    c.bench_function(&format!("babble step, baxter, {k} prototypes"), |b| {
        b.iter(|| rig.step())
    });
    for (label, overrides) in [
        ("~100", vec![]),
        ("~100, one replay pass", vec!["replay.passes=1"]),
        ("~100, no replay", vec!["replay.enabled=false"]),
        ("~1000", vec!["llm.radius=0.03", "llm.width=0.03"]),
    ] {
        let mut rig = Rig::new("planar10", &overrides, 50_000);
        let k = rig.babbler.llm().prototypes();
        c.bench_function(&format!("babble step, 10R, {label} ({k} prototypes)"), |b| {
            b.iter(|| rig.step())
        });
        let llm = rig.babbler.llm().clone();
        let mut scratch = LlmScratch::default();
        let mut q = vec![0.0; llm.m()];
        c.bench_function(&format!("llm predict, 10R, {label} ({k} prototypes)"), |b| {
            b.iter(|| llm.predict_unchecked(black_box(&[0.1, 0.5]), &mut q, &mut scratch))
        });
    }
    // The OARBF: one output-feedback query from the home posture on a network grown by a whole AGB
    // run — the paper's network (planar10-agb-paper, fixed-point iteration) and goalbabble's
    // (planar10-agb: local linear outputs, Newton queries of 50 iterations) — and babbling
    // steps with the network learning alongside (parameter sharing).
    for (preset, label) in [("planar10-agb-paper", "feedback"), ("planar10-agb", "newton")] {
        let agb = prepared(preset, &[]);
        let babbler = run(&agb, 1, 0, &mut |_| {}).expect("run").babbler;
        let q_home = agb.config.q_home.clone();
        let target = agb.train.get(0).to_vec();
        let net = babbler.oarbf().expect("an OARBF");
        let (tol, iters) = (net.params().tolerance(), net.params().max_iterations());
        // One scratch for every query, as an evaluation keeps it.
        let mut scratch = goalbabble::learner::OarbfScratch::default();
        let fb = net.inverse(&target, &q_home, tol, iters, &mut scratch);
        let neurons = net.neurons();
        eprintln!(
            "{label} query: {neurons} neurons, {} iterations, converged: {}",
            fb.iterations, fb.converged
        );
        c.bench_function(&format!("oarbf {label} query, 10R, {neurons} neurons"), |b| {
            b.iter(|| net.inverse(black_box(&target), &q_home, tol, iters, &mut scratch))
        });
    }
    let mut rig = Rig::new("planar10-agb-paper", &[], 50_000);
    let neurons = rig.babbler.oarbf().map_or(0, |o| o.neurons());
    c.bench_function(&format!("babble step with the oarbf, 10R, {neurons} neurons"), |b| {
        b.iter(|| rig.step())
    });
    // Chain forward kinematics of the built-in 7-DoF Baxter arm (target: < 200 ns per call).
    let baxter = goalbabble::body::chain::baxter_left();
    let q7 = [0.1, -0.4, 0.2, 1.0, -0.3, 0.8, 0.5];
    let mut x3 = [0.0; 3];
    c.bench_function("baxter-left chain fk", |b| {
        b.iter(|| goalbabble::body::Kinematics::fk_unchecked(&baxter, black_box(&q7), &mut x3))
    });
    // The preset as it is (interest-driven goals, home as a goal, replay at every epoch's end).
    let mut brig = Rig::new("baxter-paper", &[], 5000);
    let k = brig.babbler.llm().prototypes();
    c.bench_function(&format!("babble step, baxter-paper preset, {k} prototypes"), |b| {
        b.iter(|| brig.step())
    });
    let p = prepared("planar10", &[]);
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.bench_function("planar10, 500 epochs x 100 samples", |b| {
        b.iter(|| run(&p, 1, 0, &mut |_| {}).expect("run"))
    });
    // explauto's arm: 10 000 samples learned, no evaluation (explauto's own loop takes 1.9 s).
    for preset in ["explauto50-paper", "explauto50"] {
        let p = prepared(preset, &[]);
        group.bench_function(format!("{preset}, 10 000 samples learned"), |b| {
            b.iter(|| {
                let mut rig = Rig {
                    body: sim_body(&p, 1, 0).expect("body"),
                    babbler: p.babbler(1, 0, &p.config.body.model.limits().clone()).expect("babbler"),
                };
                for _ in 0..10_000 {
                    rig.step();
                }
                rig.babbler.samples()
            })
        });
    }
    group.finish();
    let mut rig = Rig::new("explauto50", &[], 10_000);
    let memory = rig.babbler.memory().expect("a memory").clone();
    let mut scratch = goalbabble::learner::MemoryScratch::default();
    let mut q = vec![0.0; memory.m()];
    c.bench_function(&format!("memory query, explauto50, {} samples", memory.len()), |b| {
        b.iter(|| memory.predict_unchecked(black_box(&[0.3, 0.4]), &mut q, &mut scratch))
    });
    rig.step();
}

criterion_group!(babble, benches);
criterion_main!(babble);
