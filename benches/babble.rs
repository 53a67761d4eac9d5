//! Benchmarks of goal babbling on the 10R arm: one babbling step with ~100 and ~1000 prototypes,
//! one LLM query, and a whole 500 × 100-sample run (validation every epoch included).
//!
//! `cargo bench --bench babble`; figures are recorded in the README.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use goalbabble::body::SimBody;
use goalbabble::config;
use goalbabble::experiment::{run, Prepared};
use goalbabble::explore::Babbler;
use goalbabble::goal::RandomSelector;
use goalbabble::learner::{Llm, LlmScratch};
use goalbabble::rng::{stream, Stream};

fn prepared(overrides: &[&str]) -> Prepared {
    prepared_from("planar10", overrides)
}

fn prepared_from(preset: &str, overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some(preset), &ov).expect("preset")).expect("targets")
}

/// A babbling robot after `warm` samples, ready to step on.
struct Rig {
    p: Prepared,
    body: SimBody,
    llm: Llm,
    babbler: Babbler,
    selector: RandomSelector,
    rng: goalbabble::rng::Rng,
    noise_rng: goalbabble::rng::Rng,
}

impl Rig {
    fn new(overrides: &[&str], warm: usize) -> Self {
        Self::from_preset("planar10", overrides, warm)
    }

    fn from_preset(preset: &str, overrides: &[&str], warm: usize) -> Self {
        let p = prepared_from(preset, overrides);
        let cfg = &p.config;
        let body = SimBody::new(cfg.body.model.clone(), 0.0, stream(1, 0, Stream::Body)).expect("body");
        let llm = Llm::new(cfg.llm, &p.x_home, &cfg.q_home).expect("llm");
        let mut noise_rng = stream(1, 0, Stream::Noise);
        let babbler = Babbler::new(cfg.babble, &p.x_home, &cfg.q_home, &mut noise_rng);
        let selector = RandomSelector::new(p.train.len());
        let mut rig = Rig {
            p,
            body,
            llm,
            babbler,
            selector,
            rng: stream(1, 0, Stream::Goals),
            noise_rng,
        };
        for _ in 0..warm {
            rig.step();
        }
        rig
    }

    fn step(&mut self) {
        self.babbler
            .step(
                &mut self.body,
                &mut self.llm,
                &mut self.selector,
                &self.p.train,
                &mut self.rng,
                &mut self.noise_rng,
            )
            .expect("step");
    }
}

fn benches(c: &mut Criterion) {
    for (label, overrides) in [("~100", vec![]), ("~1000", vec!["llm.radius=0.03", "llm.width=0.03"])] {
        let mut rig = Rig::new(&overrides, 50_000);
        let k = rig.llm.prototypes();
        c.bench_function(&format!("babble step, 10R, {label} prototypes ({k})"), |b| {
            b.iter(|| rig.step())
        });
        let llm = rig.llm.clone();
        let mut scratch = LlmScratch::default();
        let mut q = vec![0.0; llm.m()];
        c.bench_function(&format!("llm predict, 10R, {label} prototypes ({k})"), |b| {
            b.iter(|| llm.predict_unchecked(black_box(&[0.1, 0.5]), &mut q, &mut scratch))
        });
    }
    // The OARBF: one babbling step with the network learning alongside (parameter sharing), and
    // one output-feedback query from the home posture, on a network grown by a whole AGB run.
    let agb = Prepared::new(config::load(None, Some("planar10-agb"), &[]).expect("preset")).expect("targets");
    let res = run(&agb, 1, 0, &mut |_| {}).expect("run");
    let mut net = res.oarbf.expect("the preset learns an OARBF").net;
    let q_home = agb.config.q_home.clone();
    let target = agb.train.get(0).to_vec();
    let fb = net.inverse(&target, &q_home, 1e-6, 200);
    eprintln!(
        "feedback query: {} neurons, {} iterations, converged: {}",
        net.neurons(),
        fb.iterations,
        fb.converged
    );
    c.bench_function(&format!("oarbf feedback query, 10R, {} neurons", net.neurons()), |b| {
        b.iter(|| net.inverse(black_box(&target), &q_home, 1e-6, 200))
    });
    let mut rig = Rig::new(&[], 50_000);
    let mut learner = net.clone();
    c.bench_function(
        &format!("babble step + oarbf learning, 10R, {} neurons", learner.neurons()),
        |b| {
            b.iter(|| {
                rig.step();
                let (q, x) = rig.babbler.current();
                learner.learn(x, q, 0.5);
            })
        },
    );
    // Chain forward kinematics of the built-in 7-DoF Baxter arm (target: < 200 ns per call).
    let baxter = goalbabble::body::chain::baxter_left();
    let q7 = [0.1, -0.4, 0.2, 1.0, -0.3, 0.8, 0.5];
    let mut x3 = [0.0; 3];
    c.bench_function("baxter-left chain fk", |b| {
        b.iter(|| goalbabble::body::Kinematics::fk_unchecked(&baxter, black_box(&q7), &mut x3))
    });
    let mut brig = Rig::from_preset("baxter", &[], 5000);
    let k = brig.llm.prototypes();
    c.bench_function(&format!("babble step, baxter-left, {k} prototypes"), |b| {
        b.iter(|| brig.step())
    });
    let p = prepared(&[]);
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.bench_function("planar10, 500 epochs x 100 samples", |b| {
        b.iter(|| run(&p, 1, 0, &mut |_| {}).expect("run"))
    });
    group.finish();
}

criterion_group!(babble, benches);
criterion_main!(babble);
