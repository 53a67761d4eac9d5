//! Figures from the result files of small runs, drawn by the real binary: valid, non-empty PNG and
//! SVG files of the expected pixel sizes, and an index.html whose every reference exists.

use std::path::Path;

use crate::common;
use common::{goalbabble, ok};

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 1000, "{} is nearly empty", path.display());
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is not a PNG", path.display());
    assert_eq!(&b[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

/// Width and height of an SVG's root element.
fn svg_size(path: &Path) -> (u32, u32) {
    let s = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let start = s
        .find("<svg")
        .unwrap_or_else(|| panic!("{} has no <svg", path.display()));
    let tag = &s[start..start + s[start..].find('>').unwrap()];
    let attr = |name: &str| -> u32 {
        let k = tag
            .find(&format!("{name}=\""))
            .unwrap_or_else(|| panic!("no {name} in {tag}"));
        let rest = &tag[k + name.len() + 2..];
        rest[..rest.find('"').unwrap()].parse().unwrap()
    };
    assert!(s.trim_end().ends_with("</svg>"), "{} is truncated", path.display());
    assert!(s.contains("<text"), "{} has no text", path.display());
    (attr("width"), attr("height"))
}

fn check(dir: &Path, expected: &[(&str, (u32, u32))]) {
    for (stem, size) in expected {
        assert_eq!(png_size(&dir.join(format!("{stem}.png"))), *size, "{stem}.png");
        assert_eq!(svg_size(&dir.join(format!("{stem}.svg"))), *size, "{stem}.svg");
    }
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<table>"));
    let mut refs = 0;
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            let target = &part[..part.find('"').unwrap()];
            assert!(dir.join(target).is_file(), "index.html references missing {target}");
            refs += 1;
        }
    }
    assert_eq!(refs, 2 * expected.len(), "one image and one SVG link per figure");
}

#[test]
fn a_run_draws_its_figures_and_page() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    ok(
        p,
        &[
            "run",
            "--preset",
            "planar10-interest-paper",
            "--set",
            "schedule.epochs=30",
            "--out",
            "one",
            "-q",
        ],
    );
    check(
        &p.join("one"),
        &[
            ("rmse", (1200, 750)),
            ("growth", (1200, 750)),
            ("targets", (710, 580)),
            ("interest", (1200, 750)),
            ("interest_goals", (760, 640)),
            ("arm", (640, 640)),
        ],
    );
    // Drawn again from the files alone: the same set.
    let out = ok(p, &["plot", "one"]);
    assert!(out.contains("6 figures"), "{out}");
    // A single run: no spread claimed; the summary in readable rows with units.
    let html = std::fs::read_to_string(p.join("one/index.html")).unwrap();
    assert!(!html.contains("mean ± std") && !html.contains("repetitions"), "{html}");
    assert!(html.contains("<tr><td>test RMSE [mm]</td><td>"), "{html}");
    let arm = std::fs::read_to_string(p.join("one/arm.svg")).unwrap();
    assert!(
        arm.contains("the posture&apos;s training target") && arm.contains("posture for ("),
        "a legend for the marks, a colour per posture"
    );
}

#[test]
fn associative_baxter_runs_draw_projections_and_both_solutions() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let args = [
        "run",
        "--preset",
        "baxter-agb-paper",
        "--set",
        "schedule.epochs=2",
        "--set",
        "phase.0.epochs=1",
        "--set",
        "phase.1.epochs=1",
        "--out",
        "agb",
        "-q",
    ];
    ok(p, &args);
    check(
        &p.join("agb"),
        &[
            ("rmse", (1200, 750)),
            ("targets", (1650, 480)),
            ("interest", (1200, 750)),
            ("interest_goals", (1500, 520)),
            ("postures", (1200, 750)),
            ("growth", (1200, 750)),
        ],
    );
}

#[test]
fn a_table_draws_one_line_per_method_and_no_plots_draws_none() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    ok(
        p,
        &[
            "table1",
            "--reps",
            "2",
            "--methods",
            "random,competence",
            "--set",
            "schedule.epochs=10",
            "--out",
            "t",
            "-q",
        ],
    );
    let t = p.join("t");
    check(
        &t,
        &[
            ("rmse", (1200, 750)),
            ("growth", (1200, 750)),
            ("targets", (1270, 580)),
            ("arm_random", (640, 640)),
            ("interest_competence", (1200, 750)),
            ("interest_goals_competence", (760, 640)),
            ("arm_competence", (640, 640)),
        ],
    );
    // The summary reads like the paper's table: readable headers with units, the paper beside us.
    let html = std::fs::read_to_string(t.join("index.html")).unwrap();
    assert!(
        html.contains("<th>goal selection</th><th>reps</th><th>samples</th><th>validation RMSE [mm]</th><th>paper [mm]</th><th>test RMSE [mm]</th><th>paper [mm]</th>"),
        "{html}"
    );
    assert!(
        html.contains("<tr><td>Original GB (random selection)</td><td>2</td><td>1000</td>"),
        "{html}"
    );
    assert!(
        html.contains("</td><td>7.4</td><td>"),
        "the paper's 7.4 mm beside ours: {html}"
    );
    assert!(!html.contains("val_rmse_mm"), "no raw CSV names: {html}");
    assert!(html.contains("(median and quartiles over 2 repetitions)"), "{html}");
    let svg = std::fs::read_to_string(t.join("rmse.svg")).unwrap();
    assert!(
        svg.contains("Original GB") && svg.contains("Competence progress"),
        "a legend entry per method"
    );
    assert!(
        svg.contains("validation RMSE [mm], log axis") && svg.contains("executed samples"),
        "axes with units"
    );
    // Each target coloured by its error, with the scale beside; a cut budget is said.
    let targets = std::fs::read_to_string(t.join("targets.svg")).unwrap();
    assert!(
        targets.contains("error [mm]") && targets.contains("training target (colour: its error)"),
        "the targets' errors and their scale"
    );
    assert!(
        html.contains("A cut budget: these rows ran 1000 samples each"),
        "{html}"
    );
    assert!(html.contains("<th>samples</th>"), "{html}");
    ok(
        p,
        &["run", "--set", "schedule.epochs=3", "--out", "bare", "-q", "--no-plots"],
    );
    assert!(!p.join("bare/index.html").exists() && !p.join("bare/rmse.png").exists());
    let err = goalbabble(p, &["plot", "nowhere"]);
    assert!(!err.status.success());
    assert!(String::from_utf8_lossy(&err.stderr).contains("holds no results"));
}

#[test]
fn a_planar_urdf_arm_is_drawn_in_its_plane() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf/wall3.urdf");
    std::fs::copy(&urdf, p.join("wall3.urdf")).unwrap();
    ok(p, &["init", "--robot", "urdf:wall3.urdf#tool", "-q"]);
    ok(
        p,
        &["run", "wall3.toml", "--set", "schedule.epochs=10", "--out", "w", "-q"],
    );
    let w = p.join("w");
    assert_eq!(png_size(&w.join("arm.png")), (640, 640));
    let svg = std::fs::read_to_string(w.join("arm.svg")).unwrap();
    // The wall arm moves in the root frame's x–z plane: those are its axes.
    assert!(
        svg.contains("x [m]") && svg.contains("z [m]") && svg.contains("posture for ("),
        "{svg:.300}"
    );
    // Drawn again from the files alone, from the folder the config named the URDF from.
    let out = ok(p, &["plot", "w"]);
    assert!(out.contains("4 figures"), "{out}");
}
