//! Tests of config checking: every table's errors, presets, layering.

use super::*;
use goalbabble::goal::Region;

fn err(text: &str) -> String {
    match parse(Some(text), None, &[]).and_then(|r| r.check(Path::new("."))) {
        Ok(_) => panic!("config should have been rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Every dotted key path of a table (array elements by index).
fn paths(t: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in t {
        let p = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => paths(sub, &p, out),
            toml::Value::Array(items) if items.iter().all(|i| i.is_table()) && !items.is_empty() => {
                for (j, item) in items.iter().enumerate() {
                    if let toml::Value::Table(sub) = item {
                        paths(sub, &format!("{p}.{j}"), out);
                    }
                }
            }
            _ => out.push(p),
        }
    }
}

#[test]
fn config_preset_prints_every_field() {
    for p in PRESETS {
        let printed: toml::Table = preset_toml(p.name).unwrap().parse().unwrap();
        let full = toml::Table::try_from(parse(None, Some(p.name), &[]).unwrap()).unwrap();
        let (mut want, mut got) = (Vec::new(), Vec::new());
        paths(&full, "", &mut want);
        paths(&printed, "", &mut got);
        for w in want.iter().filter(|w| *w != "preset") {
            assert!(got.contains(w), "`config --preset {}` leaves out {w}", p.name);
        }
        // And it reads back as the same config.
        let again = parse(Some(&preset_toml(p.name).unwrap()), None, &[]).unwrap();
        let mut want_raw = parse(None, Some(p.name), &[]).unwrap();
        want_raw.preset = again.preset.clone();
        assert_eq!(again, want_raw, "{}", p.name);
    }
}

#[test]
fn layering_keeps_what_the_new_variant_has_and_says_so() {
    // A URDF body over Baxter's keeps its observation noise, and says so.
    let file = "preset = \"baxter-paper\"\n[body]\nkind = \"urdf\"\npath = \"arm.urdf\"\nend_link = \"tool0\"\n";
    let parsed = parse_file(Some((file, "mine.toml")), None, &[]).unwrap();
    match &parsed.raw.body {
        RawBody::Urdf { noise_sigma, .. } => assert_eq!(*noise_sigma, 0.0025),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        parsed.notes,
        vec!["body.kind changes from \"baxter_left\" to \"urdf\": kept noise_sigma = 0.0025 from the base"]
    );
    // The paper's figures belong to the preset, not to a user's arm.
    assert!(parsed.raw.paper.is_none());
    assert!(parse(None, Some("baxter-paper"), &[]).unwrap().paper.is_some());
    assert!(parse(
        Some("preset = \"baxter-paper\"\n[paper]\nvalidation_rmse_mm = 1.0\n"),
        None,
        &[]
    )
    .unwrap()
    .paper
    .is_some());
    // --set of another kind drops the fields the new variant does not have.
    let p = parse_file(
        None,
        Some("planar10-interest-paper"),
        &["selector.kind=\"random\"".into()],
    )
    .unwrap();
    assert_eq!(p.raw.selector, RawSelector::Random {});
    // Unknown keys are errors in every table, and name the line of the user's file.
    let e = parse_file(
        Some(("[selector]\nkind = \"random\"\nwindwo = 12\n", "a.toml")),
        None,
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("a.toml, line 3, column 1: selector: unknown field `windwo`"),
        "{e}"
    );
    let e = parse_file(Some(("name = \"x\"\n\n[llm]\neta = \"fast\"\n", "b.toml")), None, &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("b.toml, line 4, column 1: llm.eta: invalid type: string \"fast\""),
        "{e}"
    );
    let e = check_source(
        Some(("[explore]\n\np_home = 1.5\n", "c.toml")),
        Path::new("."),
        None,
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("c.toml, line 3, column 1: explore.p_home should be in [0, 1], but is 1.5"),
        "{e}"
    );
    let e = check_source(None, Path::new("."), None, &["llm.eta=-1".into()])
        .unwrap_err()
        .to_string();
    assert!(e.ends_with("(from --set llm.eta=-1)"), "{e}");
    let e = parse(None, None, &["preset=\"nonexistent\"".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("use --preset NAME"), "{e}");
    assert!(parse(Some("preset = \"nonexistent\"\n"), None, &[]).is_err());
    // Lengths without a scale over planar10 (whose scale is "auto"): a note says in what unit.
    let notes = |text: &str, ov: &[String]| parse_file(Some((text, "old.toml")), None, ov).unwrap().notes;
    let n = notes("[llm]\nradius = 0.05\n", &[]);
    assert!(
        n.iter()
            .any(|m| m.starts_with("scale = \"auto\" comes from the preset planar10")),
        "{n:?}"
    );
    assert!(notes("scale = 1.0\n[llm]\nradius = 0.05\n", &[]).is_empty());
    assert!(notes("[llm]\nradius = 0.05\n", &["scale=1.0".into()]).is_empty());
    assert!(notes("preset = \"planar10-paper\"\n[llm]\nradius = 0.05\n", &[]).is_empty());
    assert!(notes("[llm]\neta = 0.5\n", &[]).is_empty());
}

#[test]
fn presets_parse_and_check() {
    for p in PRESETS {
        let raw = parse(None, Some(p.name), &[]).unwrap();
        assert_eq!(raw.name, p.name);
        raw.check(Path::new(".")).unwrap();
    }
    assert!(matches!(preset("nope"), Err(ConfigError::UnknownPreset { .. })));
}

#[test]
fn a_partial_file_takes_the_rest_from_the_preset() {
    let raw = parse(Some("[llm]\neta = 0.5\n"), None, &[]).unwrap();
    assert_eq!(raw.llm.eta, 0.5);
    assert_eq!(raw.llm.radius, 0.1);
    assert_eq!(raw.name, "planar10");
    let raw = parse(Some("preset = \"explauto50-paper\"\nseed = 3\n"), None, &[]).unwrap();
    assert_eq!(raw.seed, 3);
    assert!(matches!(raw.body, RawBody::Planar { joints: 50, .. }));
}

#[test]
fn overrides_reach_into_arrays_of_tables() {
    let ov = vec![
        "phase.1.epochs=3".to_string(),
        "phase.0.epochs=4".into(),
        "schedule.epochs=7".into(),
    ];
    let raw = parse(None, Some("planar10-agb-paper"), &ov).unwrap();
    assert_eq!((raw.phase[0].epochs, raw.phase[1].epochs), (4, 3));
    let bad = |k: &str| {
        parse(None, Some("planar10-agb-paper"), &[k.to_string()])
            .unwrap_err()
            .to_string()
    };
    assert!(bad("phase.2.epochs=1").contains("phase has 2 elements, so index 2 is out of range"));
    assert!(bad("phase.x.epochs=1").contains("should be an index"));
}

#[test]
fn overrides_set_any_field() {
    let ov = vec![
        "llm.eta=0.25".to_string(),
        "schedule.epochs=7".into(),
        "test_targets.region.r_max=0.8".into(),
        "name=quick".into(),
    ];
    let raw = parse(None, None, &ov).unwrap();
    assert_eq!(raw.llm.eta, 0.25);
    assert_eq!(raw.schedule.epochs, 7);
    assert_eq!(raw.name, "quick");
    match raw.test_targets {
        RawTargets::Random {
            region: Region::Annulus { r_max, .. },
            ..
        } => assert_eq!(r_max, 0.8),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        parse(None, None, &["llm.eta".into()]),
        Err(ConfigError::Override(_))
    ));
    assert!(parse(None, None, &["llm.bogus=1".into()])
        .unwrap_err()
        .to_string()
        .contains("unknown field `bogus`"));
}

#[test]
fn a_changed_variant_replaces_the_table() {
    let raw = parse(
        Some("[train_targets]\nkind = \"list\"\npoints = [[0.0, 0.6]]\nreachable_only = false\n"),
        None,
        &[],
    )
    .unwrap();
    assert_eq!(
        raw.train_targets,
        RawTargets::List {
            points: vec![vec![0.0, 0.6]],
            reachable_only: false
        }
    );
}

#[test]
fn errors_name_the_field_the_value_and_the_expectation() {
    assert!(err("[llm]\nradius = -0.1\n").contains("llm.radius should be finite and > 0, but is -0.1"));
    assert!(err("[llm]\neta = nan\n").contains("llm.eta should be finite and > 0, but is NaN"));
    assert!(err("[llm]\nspeed = 1\n").contains("unknown field `speed`"));
    assert!(
        err("[oarbf]\nkind = \"paper\"\nbeta_x = -1.0\n").contains("oarbf.beta_x should be finite and > 0, but is -1")
    );
    assert!(err("[selector]\nkind = \"interest\"\np_random = 1.5\n")
        .contains("selector.p_random should be in [0, 1], but is 1.5"));
    assert!(err("[oarbf]\nkind = \"paper\"\njoint_margin = 0.0\n")
        .contains("oarbf.joint_margin should be finite and > 0, but is 0"));
    assert!(err("[oarbf]\nkind = \"goalbabble\"\nmax_neurons = 0\n")
        .contains("oarbf.max_neurons should be at least 1, but is 0"));
    assert!(err("[oarbf]\nkind = \"goalbabble\"\nepoch_targets = 0\n")
        .contains("oarbf.epoch_targets should be at least 1, but is 0"));
    // A setting of the other network, or one that is not a setting, is named.
    assert!(err("[oarbf]\nkind = \"goalbabble\"\nbeta_x = 5.0\n").contains("unknown field `beta_x`"));
    assert!(err("[oarbf]\nkind = \"paper\"\nmax_neurons = 5\n").contains("unknown field `max_neurons`"));
    assert!(err("[oarbf]\nkind = \"rls\"\n").contains("unknown variant `rls`"));
    assert!(err("[explore]\njoint_noise = [1.0, 0.1]\n")
        .contains("explore.joint_noise should have one factor per joint (10), but has 2"));
    assert!(err("[explore]\njoint_noise = [1, 1, 1, 1, 1, 1, 1, 1, 1, -0.5]\n")
        .contains("explore.joint_noise: joint 10's factor should be in [0, 1], but is -0.5"));
    // Settings that became constants: their value is still read, another one is refused.
    assert!(err("[explore]\nnoise_floor = 0.5\n").contains("explore.noise_floor = 0.5 is no longer a setting"));
    assert!(err("[guard]\nfactor = 2.0\n").contains("guard.factor = 2 is no longer a setting"));
    assert!(err("[explore]\nmax_consecutive_refusals = 3\n")
        .contains("explore.max_consecutive_refusals = 3 is no longer a setting"));
    let interest = "[selector]\nkind = \"interest\"\n";
    assert!(err(&format!("{interest}window = 8\n")).contains("selector.window = 8 is no longer a setting"));
    assert!(err(&format!("{interest}min_trials = 0\n")).contains("selector.min_trials = 0 is no longer a setting"));
    assert!(err("[selector]\nkind = \"competence\"\nwindow = 4\n").contains("selector.window = 4"));
    assert!(load(
        None,
        Some("planar10"),
        &[
            "explore.noise_floor=0.2".into(),
            "guard.damping=0.8".into(),
            "explore.max_consecutive_refusals=100".into(),
        ]
    )
    .is_ok());
    for kind in ["interest", "competence"] {
        let cfg = format!("[selector]\nkind = \"{kind}\"\nwindow = 12\nmin_trials = 1\n");
        assert!(
            parse(Some(&cfg), None, &[])
                .and_then(|r| r.check(Path::new(".")))
                .is_ok(),
            "{kind}"
        );
    }
    // The memory's grid cell changes only the speed: any value a config holds is read, unused.
    let explauto = |text: &str| {
        let cfg = parse(Some(text), Some("explauto50"), &[])
            .unwrap()
            .check(Path::new("."))
            .unwrap();
        cfg.memory
    };
    assert!(explauto("").is_some());
    assert_eq!(explauto("[memory]\nenabled = true\ncell = 0.3\n"), explauto(""));
    assert!(
        err("[replay]\nenabled = true\npasses = 0\n").contains("replay.passes should be between 1 and 1000, but is 0")
    );
    assert!(err("[[phase]]\nq_home = 0.0\nepochs = 500\n").contains("phase[0].q_home should equal home.q"));
    assert!(err("[replay]\nspeed = 1\n").contains("unknown field `speed`"));
    let demo = |extra: &str| format!("[train_targets]\nkind = \"demonstration\"\nreachable_only = true\n{extra}\n");
    let one = "postures = [[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]]";
    let two = "postures = [[0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0], [0.5,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0]]";
    assert!(err(&demo(&format!("fill = \"grid\"\n{one}"))).contains("span no volume"));
    assert!(err(&demo(&format!("fill = \"random\"\ncount = 0\n{two}")))
        .contains("train_targets.count should be between 1 and 1000000, but is 0"));
    assert!(err(&demo(&format!("fill = \"grid\"\nspacing = -1.0\n{two}")))
        .contains("train_targets.spacing should be finite and > 0"));
    assert!(err(&demo("fill = \"random\"\npostures = [[0.0]]"))
        .contains("train_targets.postures[0]: the command has 1 joint values, but the body has 10 joints"));
    assert!(
        err("[body]\nkind = \"urdf\"\npath = \"nope.urdf\"\nend_link = \"tip\"\n").contains("body.path: cannot read")
    );
    assert!(err("[explore]\np_home = 1.5\n").contains("explore.p_home should be in [0, 1], but is 1.5"));
    assert!(err("[home]\nq = [0.0, 0.0]\n").contains("home.q should have 10 values (one per joint), but has 2"));
    assert!(err("[home]\nq = 2.0\n").contains("home.q[0] should be within the joint limits"));
    assert!(err("[schedule]\nepochs = 0\n").contains("schedule.epochs should be between 1 and 10000000, but is 0"));
    assert!(
        err("[train_targets]\nkind = \"list\"\npoints = [[0.1, 0.2, 0.3]]\nreachable_only = true\n")
            .contains("train_targets point 0 should have 2 coordinates (the body's task space), but has 3")
    );
    assert!(
        err("[train_targets]\nkind = \"list\"\npoints = []\nreachable_only = true\n")
            .contains("train_targets is empty")
    );
    assert!(err("[train_targets]\nkind = \"sphere\"\n").contains("unknown variant `sphere`"));
    assert!(err("[body]\njoint_min = [0.0]\n").contains("body.joint_min should have 10 values"));
    assert!(err("[body]\nlink_length = -1.0\n").contains("body.link_length[0] should be > 0, but is -1"));
    assert!(err("[test_targets.region]\nr_min = 0.95\n")
        .contains("test_targets.region.r_max should be > r_min (0.95), but is 0.9"));
    assert!(err("[llm\n").contains("config file"));
    assert!(
        err("[train_targets]\nkind = \"csv\"\npath = \"does/not/exist.csv\"\nreachable_only = true\n")
            .contains("train_targets.path")
    );
}

#[test]
fn renamed_presets_read_as_their_new_name_with_a_note() {
    for (old, new) in RENAMED {
        assert!(
            PRESETS.iter().all(|p| p.name != *old),
            "{old} is both renamed and a preset"
        );
        assert_eq!(preset(old).unwrap().name, *new);
        let p = parse_file(None, Some(old), &[]).unwrap();
        assert_eq!(p.raw.preset.as_deref(), Some(*new));
        assert!(
            p.notes.iter().any(|n| n.contains(&format!("now called {new}"))),
            "{:?}",
            p.notes
        );
    }
    for (name, paper) in REUSED {
        assert!(preset(name).is_ok() && preset(paper).is_ok());
        // A file that names it as its base is told; --preset NAME (typed today) is not.
        let file = format!("preset = \"{name}\"\n");
        let p = parse_file(Some((&file, "f.toml")), None, &[]).unwrap();
        assert!(p.notes.iter().any(|n| n.contains(paper)), "{:?}", p.notes);
        assert!(parse_file(None, Some(name), &[]).unwrap().notes.is_empty());
    }
    // Each preset `NAME` beside a `NAME-paper` is goalbabble's learner (scale-free lengths, the
    // sample memory or goalbabble's network), the `-paper` one none of these.
    let goalbabble = |name: &str| {
        let c = parse(None, Some(name), &[]).unwrap().check(Path::new(".")).unwrap();
        let raw = &c.raw;
        matches!(raw.scale, RawScale::Word(_)) || c.memory.is_some() || matches!(raw.oarbf, RawOarbf::Goalbabble { .. })
    };
    let mut pairs = 0;
    for p in PRESETS {
        if let Some(base) = p.name.strip_suffix("-paper") {
            assert!(!goalbabble(p.name), "{}", p.name);
            if let Some(own) = PRESETS.iter().find(|q| q.name == base) {
                assert!(goalbabble(own.name), "{}", own.name);
                pairs += 1;
            }
        }
    }
    assert_eq!(pairs, 6);
}

#[test]
fn a_variants_fields_are_read_from_the_schema() {
    use super::reference::variant_has;
    for (path, tag, value, key, has) in [
        ("body", "kind", "urdf", "noise_sigma", true),
        ("body", "kind", "urdf", "joints", false),
        ("body", "kind", "baxter_left", "path", false),
        ("robot.body", "kind", "planar", "joints", true),
        ("train_targets.region", "shape", "ball", "r_min", true),
        ("train_targets.region", "shape", "box", "r_min", false),
        ("goal_targets", "kind", "grid", "spacing", true),
        ("goal_targets", "kind", "list", "spacing", false),
        ("selector", "kind", "competence", "p_random", true),
        ("selector", "kind", "random", "window", false),
        ("oarbf", "kind", "goalbabble", "beta_x", false),
        ("oarbf", "kind", "paper", "margin", true),
    ] {
        assert_eq!(
            variant_has(path, tag, value, key),
            has,
            "{path}.{tag} = {value:?}: {key}"
        );
    }
    // A goal set that changes kind keeps only what the new kind has (and says so).
    let p = parse_file(
        Some(("[goal_targets]\nkind = \"grid\"\nspacing = 0.1\n", "f.toml")),
        Some("explauto50"),
        &[],
    )
    .unwrap();
    // The base's random goals had a region and `count`: the grid keeps the region, not the count.
    let note = p
        .notes
        .iter()
        .find(|n| n.contains("goal_targets.kind changes"))
        .expect("a note");
    assert!(note.contains("region") && !note.contains("count"), "{note}");
    assert!(matches!(p.raw.goal_targets, Some(RawTargets::Grid { .. })));
}
