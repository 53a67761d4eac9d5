//! `index.html` in a real browser: headless Chromium (Debian's `chromium` package, or the program
//! `$CHROMIUM` names) loads the page of a run, of an associative run and of a table, every figure
//! must load, and a screenshot of the page must show them (not a blank page). The browser tier:
//! `./tools/test` installs Chromium and runs it with `-- --ignored`; without Chromium it fails and
//! says what to install.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::ok;

/// The page that loads `index.html` beside it in a frame and, once the frame and its images have
/// loaded, writes what it found into `<pre id="result">`.
const CHECK_PAGE: &str = r#"<!DOCTYPE html><html><body>
<iframe id="f" src="index.html" style="width:1280px;height:4000px"></iframe>
<script>
document.getElementById('f').addEventListener('load', () => {
  const d = document.getElementById('f').contentDocument;
  const imgs = [...d.images];
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'));
  const out = document.createElement('pre');
  out.id = 'result';
  out.textContent = 'RESULT ' + JSON.stringify({images: imgs.length, broken: broken, text: d.body.innerText.length});
  document.body.appendChild(out);
});
</script></body></html>"#;

/// The browser: `$CHROMIUM`, else `chromium` or `chromium-browser` on the path.
fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("CHROMIUM") {
        return PathBuf::from(p);
    }
    for name in ["chromium", "chromium-browser"] {
        if Command::new(name)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
        {
            return PathBuf::from(name);
        }
    }
    panic!(
        "the browser test needs headless Chromium: install Debian's package (apt-get install chromium), \
         or set CHROMIUM to the browser's program; ./tools/test installs it where it can"
    );
}

fn headless(args: &[&str]) -> String {
    let out = Command::new(chromium())
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"])
        .args(args)
        .output()
        .expect("Chromium runs");
    assert!(
        out.status.success(),
        "Chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// What the browser found on `dir/index.html`: how many images, which did not load, how much text.
fn load_page(dir: &Path) -> (usize, Vec<String>, usize) {
    let check = dir.join("browser-check.html");
    std::fs::write(&check, CHECK_PAGE).unwrap();
    let url = format!("file://{}", check.canonicalize().unwrap().display());
    let dom = headless(&[
        "--allow-file-access-from-files",
        "--virtual-time-budget=20000",
        "--dump-dom",
        &url,
    ]);
    std::fs::remove_file(&check).unwrap();
    let mark = "<pre id=\"result\">RESULT ";
    let start = dom.find(mark).unwrap_or_else(|| panic!("the page did not load: {dom}")) + mark.len();
    let json = &dom[start..start + dom[start..].find("</pre>").unwrap()];
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    let broken = v["broken"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_str().unwrap().to_string())
        .collect();
    (
        v["images"].as_u64().unwrap() as usize,
        broken,
        v["text"].as_u64().unwrap() as usize,
    )
}

/// Share of the screenshot's pixels that are not white, and how many colours it has.
fn screenshot(dir: &Path) -> (f64, usize) {
    let shot = dir.join("browser-shot.png");
    let url = format!("file://{}", dir.join("index.html").canonicalize().unwrap().display());
    headless(&[
        "--window-size=1280,2400",
        &format!("--screenshot={}", shot.display()),
        &url,
    ]);
    let img = image::open(&shot).expect("a PNG screenshot").to_rgb8();
    std::fs::remove_file(&shot).unwrap();
    let total = (img.width() * img.height()) as f64;
    let inked = img.pixels().filter(|p| p.0.iter().any(|&c| c < 235)).count() as f64;
    let colours: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    (inked / total, colours.len())
}

fn renders(dir: &Path, figures: usize) {
    let (images, broken, text) = load_page(dir);
    assert_eq!(images, figures, "{}: one image per figure", dir.display());
    assert!(
        broken.is_empty(),
        "{}: figures that did not load: {broken:?}",
        dir.display()
    );
    assert!(text > 200, "{}: {text} characters of text", dir.display());
    let (inked, colours) = screenshot(dir);
    assert!(
        inked > 0.01 && colours > 100,
        "{}: {:.1} % inked, {colours} colours",
        dir.display(),
        100.0 * inked
    );
}

#[test]
#[ignore = "browser tier: needs headless Chromium (Debian's chromium package); ./tools/test installs it and runs this with --ignored"]
fn index_html_shows_every_figure_in_a_real_browser() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let short = ["--set", "schedule.epochs=20", "-q"];
    ok(
        p,
        &[
            &["run", "--preset", "planar10-interest-paper", "--out", "one"][..],
            &short,
        ]
        .concat(),
    );
    renders(&p.join("one"), 6);
    ok(
        p,
        &[
            "run",
            "--preset",
            "planar10-agb",
            "--set",
            "phase.0.epochs=10",
            "--set",
            "phase.1.epochs=10",
            "--set",
            "schedule.epochs=20",
            "--out",
            "agb",
            "-q",
        ],
    );
    renders(&p.join("agb"), 4);
    ok(
        p,
        &[
            "table1",
            "--reps",
            "2",
            "--methods",
            "random,competence",
            "--epochs",
            "10",
            "--out",
            "t",
            "-q",
        ],
    );
    renders(&p.join("t"), 7);
    // The check sees a figure that is missing.
    std::fs::remove_file(p.join("one/arm.png")).unwrap();
    let (_, broken, _) = load_page(&p.join("one"));
    assert_eq!(broken, vec!["arm.png".to_string()]);
}
