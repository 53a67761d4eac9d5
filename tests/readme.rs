//! Every command the README shows in a `sh` block runs, in order, in a fresh folder holding what
//! the repository holds for it (`tests/urdf/`): `goalbabble ARGS` and `cargo run --release [-- ARGS]`
//! run the real binary with ARGS; `cargo test`, `cargo bench` and `tools/test` lines are what this
//! test is run by, or measure speed, and are not run again (`tools/test` runs the Python package's
//! tests, among them the README's Python example).

use std::path::Path;

use crate::common;
use common::goalbabble;

/// The command lines of the README's `sh` blocks (comments after `#` removed).
fn readme_commands() -> Vec<String> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            continue;
        }
        if in_sh {
            let cmd = t.split(" #").next().unwrap_or("").trim();
            if !cmd.is_empty() && !cmd.starts_with('#') {
                out.push(cmd.to_string());
            }
        }
    }
    out
}

/// The binary's arguments for a README command, or `None` for the ones not run here.
fn args_of(cmd: &str) -> Option<Vec<String>> {
    let words: Vec<String> = cmd.split_whitespace().map(str::to_string).collect();
    match words.first().map(String::as_str) {
        Some("goalbabble") => Some(words[1..].to_vec()),
        Some("cargo") if words.get(1).map(String::as_str) == Some("run") => {
            Some(match words.iter().position(|w| w == "--") {
                Some(i) => words[i + 1..].to_vec(),
                None => Vec::new(),
            })
        }
        Some("cargo") if matches!(words.get(1).map(String::as_str), Some("test" | "bench" | "install")) => None,
        Some("./tools/test" | "tools/test") => None,
        _ => panic!("the README shows a command this test does not know how to run: {cmd}"),
    }
}

#[test]
fn every_command_the_readme_shows_runs() {
    let commands = readme_commands();
    assert!(commands.len() >= 5, "the README's commands: {commands:?}");
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path();
    let urdf = p.join("tests/urdf");
    std::fs::create_dir_all(&urdf).unwrap();
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/urdf");
    std::fs::copy(shipped.join("arm6.urdf"), urdf.join("arm6.urdf")).unwrap();
    let mut ran = 0;
    for cmd in &commands {
        let Some(args) = args_of(cmd) else { continue };
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = goalbabble(p, &args);
        assert!(
            out.status.success(),
            "README: `{cmd}` failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        ran += 1;
    }
    assert!(ran >= 4, "{ran} commands run");
}

#[test]
fn the_readme_python_example_is_the_shipped_one() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let start = readme.find("```python\n").expect("a Python block") + "```python\n".len();
    let block = &readme[start..start + readme[start..].find("```").unwrap()];
    let example = std::fs::read_to_string(root.join("python/examples/planar.py")).unwrap();
    // The file is the block after its docstring line; tools/test runs the file.
    assert_eq!(example.split_once('\n').unwrap().1, block);
    assert!(
        example.lines().count() < 20,
        "the plain numpy example stays under 20 lines"
    );
}

/// The README's printed output of the main job is what the binary prints (its run time aside).
#[test]
fn the_readme_shows_what_the_main_job_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let after = &readme[readme
        .find("and prints")
        .expect("the README says what the main job prints")..];
    let start = after.find("```text\n").expect("a text block") + "```text\n".len();
    let shown = &after[start..start + after[start..].find("```").unwrap()];
    let tmp = tempfile::tempdir().unwrap();
    let out = common::ok(tmp.path(), &[]);
    // "…, 0.36 s" on the first line: the run time, which the README gives as one example.
    let mask = |text: &str| -> String {
        text.lines()
            .map(|l| match l.rfind(", ").filter(|_| l.ends_with(" s")) {
                Some(i) => format!("{}, _ s", &l[..i]),
                None => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(mask(shown), mask(&out), "the README's main-job output has drifted");
}

/// The README's Baxter row is what `run --preset baxter-paper --reps 20` prints (mean validation RMSE,
/// as observed and noise-free).
#[test]
fn the_readme_baxter_row_is_what_the_run_prints() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let row = readme
        .lines()
        .find(|l| l.starts_with("| Baxter (`run --preset baxter-paper --reps 20`)"))
        .expect("the README's Baxter row");
    let tmp = tempfile::tempdir().unwrap();
    let out = common::ok(
        tmp.path(),
        &[
            "run",
            "--preset",
            "baxter-paper",
            "--reps",
            "20",
            "--out",
            "b",
            "--no-plots",
        ],
    );
    let line = out
        .lines()
        .find(|l| l.trim_start().starts_with("validation RMSE"))
        .unwrap();
    // "validation RMSE 7.0 ± 1.2 mm (median 7.2 mm; as observed 8.2 mm mean) …"
    let noise_free = line.split_whitespace().nth(2).unwrap();
    let observed = line.split("as observed ").nth(1).unwrap().split(" mm").next().unwrap();
    let shown = format!("{observed} mm ({noise_free} noise-free)");
    assert!(
        row.contains(&shown),
        "the README's Baxter row should say {shown:?}: {row}"
    );
}

/// Every repository path the README and docs name in backticks (`crates/…`, `src/…`, `tests/…`,
/// `python/…`, `tools/…`, `benches/…`, `examples/…`) exists.
#[test]
fn every_file_the_docs_name_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.push(root.join("README.md"));
    let mut missing = Vec::new();
    let mut checked = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).unwrap();
        for (i, quoted) in text.split('`').enumerate() {
            let is_path = i % 2 == 1
                && [
                    "crates/",
                    "src/",
                    "tests/",
                    "python/",
                    "tools/",
                    "benches/",
                    "examples/",
                ]
                .iter()
                .any(|d| quoted.starts_with(d))
                && !quoted.contains([' ', '*', '{', '<', '#', ':'])
                && quoted.rsplit('/').next().is_some_and(|last| last.contains('.'));
            if is_path {
                checked += 1;
                if !root.join(quoted).exists() {
                    missing.push(format!("{}: {quoted}", doc.file_name().unwrap().to_string_lossy()));
                }
            }
        }
    }
    assert!(checked > 20, "only {checked} paths found");
    assert!(
        missing.is_empty(),
        "the docs name files that do not exist: {missing:#?}"
    );
}

/// docs/config.md's field table is what `goalbabble config --reference` prints from the config
/// types (regenerate it with tools/config-reference).
#[test]
fn the_config_reference_in_the_docs_is_generated_from_the_config_types() {
    let docs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/config.md")).unwrap();
    let begin = docs
        .find("<!-- generated: `goalbabble config --reference`")
        .expect("the begin marker");
    let body = &docs[begin..];
    let body = &body[body.find('\n').unwrap() + 1..];
    let end = body.find("<!-- end of generated table -->").expect("the end marker");
    let printed = common::ok(Path::new(env!("CARGO_MANIFEST_DIR")), &["config", "--reference"]);
    assert!(
        body[..end] == printed,
        "docs/config.md's field table is stale: run tools/config-reference"
    );
    // Every field a preset writes is in the table.
    for p in goalbabble_lab::config::PRESETS {
        let raw = goalbabble_lab::config::parse(None, Some(p.name), &[]).unwrap();
        let table: toml::Table = toml::from_str(&toml::to_string(&raw).unwrap()).unwrap();
        for (key, value) in &table {
            // A table described as "like" another is described under the other's name.
            let like = format!("| `{key}` | a table like `");
            let name = match printed.find(&like) {
                Some(i) => printed[i + like.len()..].split('`').next().unwrap().to_string(),
                None => key.clone(),
            };
            let keys: Vec<String> = match value {
                toml::Value::Table(t) => t.keys().map(|k| format!("`{name}.{k}")).collect(),
                toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => items
                    .iter()
                    .filter_map(toml::Value::as_table)
                    .flat_map(|t| t.keys().map(|k| format!("`{name}.{k}")))
                    .collect(),
                _ => vec![format!("`{key}`")],
            };
            for k in keys {
                assert!(printed.contains(&k), "{}: {k} is not in the config reference", p.name);
            }
        }
    }
}

/// docs/results.md is what `tools/results` writes: its sections in the script's order, each the
/// commands that ran and the tables they printed, nothing else between them.
#[test]
fn the_results_are_the_tables_tools_results_writes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let script = std::fs::read_to_string(root.join("tools/results")).unwrap();
    let list = script
        .lines()
        .find_map(|l| l.strip_prefix("sections=("))
        .expect("tools/results lists its sections");
    let names: Vec<&str> = list.trim_end_matches(')').split_whitespace().collect();
    let doc = std::fs::read_to_string(root.join("docs/results.md")).unwrap();
    let mut at = 0;
    for name in &names {
        let marker = format!("<!-- section {name} -->\n");
        let i = doc[at..]
            .find(&marker)
            .map(|i| i + at)
            .unwrap_or_else(|| panic!("no section {name}"));
        let body = &doc[i + marker.len()..];
        let body = &body[..body.find("<!-- ").unwrap_or(body.len())];
        assert!(body.starts_with("## "), "{name}: a heading first");
        let sh = body.find("```sh\n").unwrap_or_else(|| panic!("{name}: its commands"));
        let commands = &body[sh + 6..sh + 6 + body[sh + 6..].find("```").unwrap()];
        assert!(
            commands.lines().all(|c| c.starts_with("goalbabble ")),
            "{name}: every command is goalbabble's: {commands}"
        );
        let after = &body[sh..];
        assert!(
            after.contains("\n|---|") || after.contains("\n| --- |"),
            "{name}: a table"
        );
        // Every goalbabble command there names a subcommand the binary has.
        for c in commands.lines() {
            let sub = c.split_whitespace().nth(1).unwrap();
            common::ok(root, &[sub, "--help"]);
        }
        at = i + marker.len();
    }
    assert!(doc[at..].contains("<!-- definitions -->"), "the definitions last");
}

/// Every figure of the README's headline table is one of the tables `tools/results` writes
/// (docs/results.md) or the recorded benches (docs/speed.md); the Baxter `run` row has its own
/// test above.
#[test]
fn the_readme_headline_figures_are_in_the_generated_tables() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let tables = std::fs::read_to_string(root.join("docs/results.md")).unwrap()
        + &std::fs::read_to_string(root.join("docs/speed.md")).unwrap();
    let head = readme.find("## Headline figures").expect("the headline table");
    let mut rows = 0;
    for line in readme[head..]
        .lines()
        .skip_while(|l| !l.starts_with("| experiment"))
        .skip(2)
    {
        if !line.starts_with('|') {
            break;
        }
        if line.starts_with("| Baxter (`run --preset baxter-paper --reps 20`)") {
            continue;
        }
        let ours = line.split('|').nth(2).unwrap();
        let mut number = String::new();
        for c in ours.chars().chain(std::iter::once(' ')) {
            if c.is_ascii_digit() || (c == '.' && !number.is_empty()) {
                number.push(c);
            } else if !number.is_empty() {
                let n = number.trim_end_matches('.');
                assert!(tables.contains(n), "the README's {n} ({line}) is in no generated table");
                number.clear();
            }
        }
        rows += 1;
    }
    assert!(rows >= 10, "{rows} headline rows");
}
