//! The sample memory (docs/design.md §15) on explauto's 50-joint arm, on fixed seeds: it beats
//! explauto's own figure (mean error 42 mm after 10 000 samples on goals uniform in the unit
//! disc) where one LLM from the stretched home stays above 15 cm; its model file, checkpoints and
//! config checks.

use goalbabble::body::SimBody;
use goalbabble::GoalBabbler;
use goalbabble_lab::files::model::ModelFile;
use goalbabble_lab::run::sim_body;
use goalbabble_lab::{config, run, Prepared};

fn prepared(preset: &str, overrides: &[&str]) -> Prepared {
    let ov: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Prepared::new(config::load(None, Some(preset), &ov).unwrap()).unwrap()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn the_memory_beats_explauto_on_its_own_arm() {
    let p = prepared("explauto50", &[]);
    let llm = prepared("explauto50-paper", &[]);
    assert_eq!(p.test.len(), 100);
    let seed = 11;
    let mut errors = vec![];
    for rep in 0..4 {
        let res = run(&p, seed, rep, &mut |_| {}).unwrap();
        assert_eq!(res.samples, 10_000);
        let e = mean(&res.test.errors);
        eprintln!("seed {seed}, rep {rep}: mean test error {:.1} mm", e * 1e3);
        // explauto's own figure after 10 000 samples: 42 mm.
        assert!(e < 0.042, "rep {rep}: mean test error {e} m");
        let memory = res.babbler.memory().expect("the preset learns a memory");
        assert_eq!(memory.len(), 10_001, "every sample and the home");
        assert_eq!(res.babbler.llm().prototypes(), 1, "the memory replaces the LLM");
        errors.push(e);
    }
    // Measured 25–29 mm on this seed (seeds 1 and 2: 27.1 and 27.9 mm over 8–10 repetitions).
    assert!(mean(&errors) < 0.034, "mean {} m", mean(&errors));
    // One continuous inverse from the stretched home stays far off on the same arm and goals.
    let res = run(&llm, seed, 0, &mut |_| {}).unwrap();
    let e = mean(&res.test.errors);
    assert!(e > 0.1, "the LLM's mean test error {e} m");
}

#[test]
fn a_saved_memory_answers_as_the_babbler_did() {
    let p = prepared("explauto50", &["schedule.epochs=20"]);
    let res = run(&p, 3, 0, &mut |_| {}).unwrap();
    let file = ModelFile::new(p.config.raw.body.clone(), res.model());
    let json = file.to_json();
    assert!(!json.contains("null") && !json.contains("NaN"));
    let loaded = ModelFile::parse(&json, "model.json").unwrap();
    let memory = loaded.memory.expect("the model file holds the memory");
    assert_eq!(memory.len(), 2001);
    for t in p.test.iter().take(10) {
        let mut q = memory.query(t).unwrap();
        p.config.body.model.limits().clip(&mut q);
        assert_eq!(q, res.babbler.inverse(t).unwrap());
    }
    // A memory whose posture sizes do not match the LLM's is refused, naming both.
    let mut broken: serde_json::Value = serde_json::from_str(&json).unwrap();
    broken["memory"]["m"] = serde_json::json!(3);
    let e = ModelFile::parse(&broken.to_string(), "model.json").unwrap_err();
    assert!(e.to_string().contains("declared n = 2, m = 3"), "{e}");
}

#[test]
fn a_restored_memory_babbler_continues_exactly() {
    let p = prepared("explauto50", &["schedule.samples_per_epoch=50"]);
    let mut body: SimBody = sim_body(&p, 5, 0).unwrap();
    let limits = p.config.body.model.limits().clone();
    let mut a = p.babbler(5, 0, &limits).unwrap();
    for _ in 0..730 {
        a.step(&mut body).unwrap();
    }
    let text = serde_json::to_string(&a.state()).unwrap();
    let mut b = GoalBabbler::from_state(serde_json::from_str(&text).unwrap()).unwrap();
    // Both go on with bodies of one fresh noise stream: only the babblers' states can differ.
    let (mut body, mut body_b) = (sim_body(&p, 77, 0).unwrap(), sim_body(&p, 77, 0).unwrap());
    for _ in 0..300 {
        a.step(&mut body).unwrap();
        b.step(&mut body_b).unwrap();
    }
    assert_eq!(a.to_model(), b.to_model());
    // A state whose memory was dropped is refused, not half restored.
    let mut state: serde_json::Value = serde_json::from_str(&text).unwrap();
    state.as_object_mut().unwrap().remove("memory");
    let e = GoalBabbler::from_state(serde_json::from_value(state).unwrap()).unwrap_err();
    assert!(e.to_string().contains("memory"), "{e}");
}

#[test]
fn memory_configs_are_checked() {
    let err = |sets: &[&str]| {
        let ov: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        config::load(None, Some("explauto50"), &ov).unwrap_err().to_string()
    };
    assert!(err(&["memory.neighbours=0"]).contains("memory.neighbours should be at least 1, but is 0"));
    assert!(err(&["memory.ridge=-0.1"]).contains("memory.ridge should be finite and > 0, but is -0.1"));
    assert!(err(&["memory.sigma=nan"]).contains("memory.sigma should be finite and >= 0"));
    let e = err(&["oarbf.kind=goalbabble"]);
    assert!(e.contains("memory.enabled") && e.contains("[oarbf]"), "{e}");
    assert!(err(&["memory.radius=1"]).contains("radius"));
}
