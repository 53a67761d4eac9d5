//! Hostile input: configs, CSVs, URDFs, protocol lines, checkpoints and model files that are
//! truncated, huge or nonsense never panic and never hang; they give errors. Property tests
//! mutate the seed corpus in `tests/corpus/` (valid files of every kind) and random text, from a
//! fixed seed so that every run tries the same cases; `PROPTEST_RNG_SEED=N` tries others, and a
//! failing case is kept by proptest in `proptest-regressions/`.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;

use goalbabble::body::urdf::chain_from_urdf;
use goalbabble::body::Body;
use goalbabble_lab::files::checkpoint::CheckpointFile;
use goalbabble_lab::files::model::ModelFile;
use goalbabble_lab::run::{sim_body, Run};
use goalbabble_lab::{config, points, Prepared};
use goalbabble_remote::protocol::{parse_command_line, parse_robot_line, read_line};

/// `cases` cases from [`FUZZ_SEED`], or from `PROPTEST_RNG_SEED` when it is set.
fn fixed(cases: u32) -> ProptestConfig {
    let from_env = ProptestConfig::default();
    let rng_seed = match from_env.rng_seed {
        RngSeed::Random => RngSeed::Fixed(FUZZ_SEED),
        seed => seed,
    };
    ProptestConfig {
        cases,
        rng_seed,
        ..from_env
    }
}

/// The seed of every property test here.
const FUZZ_SEED: u64 = 20_200_531;

fn corpus(kind: &str) -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus").join(kind);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let texts: Vec<String> = files.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect();
    assert!(!texts.is_empty(), "no corpus in {}", dir.display());
    texts
}

/// Pieces that tend to break parsers.
const HOSTILE: &[&str] = &[
    "\n[schedule]\nepochs = 99999999999999\n",
    "\nsamples_per_epoch = 18446744073709551615\n",
    "\n[[phase]]\nq_home = []\nepochs = 0\n",
    "1e308",
    "-1e308",
    "=cmd|' /C calc'!A0",
    "nan",
    "-inf",
    "\u{0}",
    "\u{feff}",
    "]]]]",
    "[[",
    "= = =",
    "\"",
    "'''",
    "99999999999999999999999999999999",
    "-0",
    ",,,,",
    "\r\n",
    "{\"type\":",
    "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
    "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"base\"/></joint>",
    "<link name=\"tip\"/>",
    "</robot>",
    "<!--",
    "é€😀",
];

#[derive(Debug, Clone)]
enum Edit {
    Truncate(usize),
    Delete(usize, usize),
    Insert(usize, usize),
    Byte(usize, u8),
    Repeat(usize, usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), 0usize..64).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0..HOSTILE.len()).prop_map(|(a, h)| Edit::Insert(a, h)),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Byte(a, b)),
        (any::<usize>(), 1usize..40, 1u8..6).prop_map(|(a, n, k)| Edit::Repeat(a, n, k)),
    ]
}

/// Applies `edits` to `text` (bytewise; the result may be invalid UTF-8, repaired lossily).
fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
        match *e {
            Edit::Truncate(p) => {
                let k = at(p, b.len());
                b.truncate(k);
            }
            Edit::Delete(p, n) => {
                let k = at(p, b.len());
                let end = (k + n).min(b.len());
                b.drain(k..end);
            }
            Edit::Insert(p, h) => {
                let k = at(p, b.len());
                let piece = HOSTILE[h].as_bytes().to_vec();
                b.splice(k..k, piece);
            }
            Edit::Byte(p, v) => {
                if !b.is_empty() {
                    let k = p % b.len();
                    b[k] = v;
                }
            }
            Edit::Repeat(p, n, k) => {
                // Duplicate a span up to 10^k times (huge inputs), capped at 2 MB.
                let s = at(p, b.len());
                let end = (s + n).min(b.len());
                let span = b[s..end].to_vec();
                let times = 10usize.pow(k as u32).min(2_000_000 / span.len().max(1));
                let rep: Vec<u8> = span.iter().copied().cycle().take(span.len() * times).collect();
                b.splice(end..end, rep);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

fn input(kind: &'static str) -> impl Strategy<Value = String> {
    let texts = corpus(kind);
    let n = texts.len();
    prop_oneof![
        4 => (0..n, prop::collection::vec(edit(), 1..6)).prop_map(move |(i, e)| mutate(&texts[i], &e)),
        1 => ".{0,400}",
    ]
}

/// A config, parsed and checked: an error or a config, never a panic.
fn config_case(text: &str) {
    if let Ok(raw) = config::parse(Some(text), None, &[]) {
        let _ = raw.check(Path::new("/nonexistent"));
    }
}

/// A URDF, read for two end links.
fn urdf_case(text: &str) {
    let _ = chain_from_urdf(text, "fuzz.urdf", "tip", [0.0; 3]);
    let _ = chain_from_urdf(text, "fuzz.urdf.xacro", &last_link(text), [0.0; 3]);
}

/// A CSV of points or of postures under joint names: finite rows, or an error that says something.
fn csv_case(text: &str, width: Option<usize>) -> Result<(), TestCaseError> {
    let names: Vec<String> = ["arm6/elbow_joint", "arm6/shoulder_pan_joint", "q1"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    if let Ok(rows) = points::read_joints(text, &names[..width.unwrap_or(2).min(3)]) {
        prop_assert!(rows.iter().flatten().all(|v| v.is_finite()));
    }
    match points::read(text.as_bytes(), width) {
        Ok(rows) => {
            prop_assert!(!rows.is_empty());
            prop_assert!(rows.iter().flatten().all(|v| v.is_finite()));
        }
        Err(e) => {
            let e = e.to_string();
            prop_assert!(!e.is_empty());
            prop_assert!(
                e.chars().count() <= 1000,
                "an unbounded message: {}",
                e.chars().take(1000).collect::<String>()
            );
        }
    }
    Ok(())
}

/// Protocol lines, parsed both ways, and read from a stream line by line.
fn protocol_case(text: &str) -> Result<(), TestCaseError> {
    for line in text.lines() {
        let _ = parse_robot_line(line);
        let _ = parse_command_line(line);
    }
    let mut r = std::io::BufReader::new(text.as_bytes());
    let mut buf = Vec::new();
    let mut lines = 0;
    while let Ok(Some(_)) = read_line(&mut r, &mut buf) {
        lines += 1;
        prop_assert!(lines <= text.len() + 1);
    }
    Ok(())
}

// The default tier: a few hundred cases of each kind.
proptest! {
    #![proptest_config(fixed(500))]

    #[test]
    fn configs_never_panic(text in input("config")) {
        config_case(&text);
    }

    #[test]
    fn csvs_never_panic(text in input("csv"), width in prop::option::of(0usize..8)) {
        csv_case(&text, width)?;
    }

    #[test]
    fn protocol_lines_never_panic(text in input("protocol")) {
        protocol_case(&text)?;
    }
}

proptest! {
    // URDF parsing of multi-megabyte inputs takes ~0.3 s each: fewer cases.
    #![proptest_config(fixed(100))]

    #[test]
    fn urdfs_never_panic(text in input("urdf")) {
        urdf_case(&text);
    }
}

// The second tier (`-- --ignored`): thousands.
proptest! {
    #![proptest_config(fixed(10000))]

    #[test]
    #[ignore = "fuzz tier: ./tools/test runs it with cargo test -- --ignored"]
    fn thousands_of_protocol_lines_and_csvs_never_panic(
        protocol in input("protocol"),
        csv in input("csv"),
        width in prop::option::of(0usize..8),
    ) {
        protocol_case(&protocol)?;
        csv_case(&csv, width)?;
    }
}

proptest! {
    #![proptest_config(fixed(3000))]

    #[test]
    #[ignore = "fuzz tier: ./tools/test runs it with cargo test -- --ignored"]
    fn thousands_of_configs_and_hundreds_of_urdfs_never_panic(config in input("config"), urdf in input("urdf"), deep in 0u8..5) {
        config_case(&config);
        // A fifth of the cases also read a URDF (600 in all, as many as the time allows).
        if deep == 0 {
            urdf_case(&urdf);
        }
    }
}

/// The name of the last `<link name="…">` in `text` (a chain's likely end), or "tip".
fn last_link(text: &str) -> String {
    text.rsplit("<link name=\"")
        .next()
        .filter(|_| text.contains("<link name=\""))
        .and_then(|rest| rest.split('"').next())
        .unwrap_or("tip")
        .to_string()
}

/// Every corpus file as it is, valid or not, is read or refused with a message; none panics.
#[test]
fn every_corpus_file_is_read_or_refused_with_a_message() {
    for text in corpus("config") {
        match config::parse(Some(&text), None, &[]) {
            Ok(raw) => match raw.check(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf").as_path()) {
                Ok(cfg) => {
                    let _ = Prepared::new(cfg);
                }
                Err(e) => assert!(!e.to_string().is_empty()),
            },
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    let mut chains = 0;
    for text in corpus("urdf") {
        for end in [last_link(&text), "tip".into(), "arm6/tool0".into()] {
            if chain_from_urdf(&text, "corpus.urdf", &end, [0.0; 3]).is_ok() {
                chains += 1;
                break;
            }
        }
    }
    assert!(chains >= 3, "the corpus' plain URDFs build chains");
    for text in corpus("csv") {
        if let Err(e) = points::read(text.as_bytes(), None) {
            assert!(!e.to_string().is_empty());
        }
    }
    let e = points::read("q1;q2;q3\n0;0.5;1\n".as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("separated by ';'"), "{e}");
    for text in corpus("protocol") {
        for line in text.lines() {
            let _ = parse_robot_line(line);
            let _ = parse_command_line(line);
        }
    }
}

/// A real checkpoint and model file, to mutate.
fn saved_files() -> (String, String) {
    let cfg = config::load(None, Some("planar10"), &["schedule.epochs=2".into()]).unwrap();
    let raw = cfg.raw.clone();
    let p = Prepared::new(cfg).unwrap();
    let mut body = sim_body(&p, 1, 0).unwrap();
    let mut s = Run::new(&p, 1, 0, body.limits()).unwrap();
    let _ = s.next_epoch(&mut body, &|| false);
    let _ = s.next_epoch(&mut body, &|| false);
    let cp = CheckpointFile {
        format: CheckpointFile::FORMAT.into(),
        version: CheckpointFile::VERSION,
        goalbabble_version: "test".into(),
        config: toml::to_string(&raw).unwrap(),
        base_dir: ".".into(),
        robot: None,
        body_rng: Some(body.rng().clone()),
        finished: false,
        run: s.state(),
    };
    let cp_text = serde_json::to_string(&cp).unwrap();
    let model = ModelFile::new(raw.body.clone(), s.finish().model());
    (cp_text, model.to_json())
}

#[test]
fn damaged_checkpoints_and_models_never_panic() {
    let (cp, model) = saved_files();
    assert!(CheckpointFile::parse(&cp, "cp.json").is_ok());
    assert!(ModelFile::parse(&model, "model.json").is_ok());
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 2000,
        ..ProptestConfig::default()
    });
    runner
        .run(
            &(prop::collection::vec(edit(), 1..5), any::<bool>()),
            |(edits, which)| {
                let text = mutate(if which { &cp } else { &model }, &edits);
                if which {
                    if let Ok(file) = CheckpointFile::parse(&text, "cp.json") {
                        // A checkpoint that still parses must be refused or accepted cleanly.
                        if let Ok(raw) = file.raw_config("cp.json") {
                            if let Ok(cfg) = raw.check(Path::new(".")) {
                                if let Ok(p) = Prepared::new(cfg) {
                                    let limits = p.config.body.model.limits().clone();
                                    let _ = Run::from_state(&p, file.run, &limits);
                                }
                            }
                        }
                    }
                } else {
                    let _ = ModelFile::parse(&text, "model.json");
                }
                Ok(())
            },
        )
        .unwrap();
}
