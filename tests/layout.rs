//! The workspace's layout: the learning core depends on none of the CLI's or the
//! figures' crates, and no module of any crate imports a module that imports it back.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `cargo tree` of a crate's normal dependencies, one crate name per line.
fn tree(package: &str, features: &[&str]) -> BTreeSet<String> {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(root()).args([
        "tree",
        "--offline",
        "-p",
        package,
        "-e",
        "normal",
        "--prefix",
        "none",
        "--format",
        "{p}",
    ]);
    if !features.is_empty() {
        cmd.args(["--features", &features.join(",")]);
    }
    let out = cmd.output().expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

#[test]
fn the_core_crate_depends_on_no_cli_or_figure_crate() {
    let core = tree("goalbabble", &["urdf"]);
    assert!(core.contains("nalgebra") && core.contains("urdf-rs"), "{core:?}");
    for banned in [
        "clap",
        "indicatif",
        "ctrlc",
        "plotters",
        "notosans",
        "ab_glyph",
        "anyhow",
        "rayon",
        "toml",
        "csv",
        "goalbabble-lab",
        "goalbabble-report",
        "goalbabble-remote",
    ] {
        assert!(!core.contains(banned), "the core depends on {banned}: {core:?}");
    }
    let lab = tree("goalbabble-lab", &[]);
    for banned in [
        "clap",
        "indicatif",
        "ctrlc",
        "plotters",
        "notosans",
        "goalbabble-remote",
    ] {
        assert!(!lab.contains(banned), "the lab depends on {banned}");
    }
    let remote = tree("goalbabble-remote", &[]);
    assert!(!remote.contains("urdf-rs"), "the protocol crate needs no URDF parser");
}

/// The top-level modules of the crate at `src` and, for each, those it names as `crate::X`.
fn imports(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut mods = BTreeSet::new();
    for e in std::fs::read_dir(src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if (p.is_dir() || p.extension().is_some_and(|x| x == "rs")) && name != "lib" && name != "main" {
            mods.insert(name);
        }
    }
    let mut edges = BTreeMap::new();
    for m in &mods {
        let mut files = Vec::new();
        let file = src.join(format!("{m}.rs"));
        if file.exists() {
            files.push(file);
        }
        let mut stack = vec![src.join(m)];
        while let Some(d) = stack.pop() {
            if let Ok(rd) = std::fs::read_dir(&d) {
                for e in rd {
                    let p = e.unwrap().path();
                    if p.is_dir() {
                        stack.push(p);
                    } else if p.extension().is_some_and(|x| x == "rs") {
                        files.push(p);
                    }
                }
            }
        }
        let mut to = BTreeSet::new();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            // Unit tests may reach anywhere.
            let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
            let code: String = text
                .lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n");
            for (i, _) in code.match_indices("crate::") {
                let rest = &code[i + 7..];
                let names: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                    group
                        .split('}')
                        .next()
                        .unwrap_or("")
                        .split(',')
                        .map(|s| s.trim().split("::").next().unwrap_or(""))
                        .collect()
                } else {
                    vec![rest
                        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .next()
                        .unwrap_or("")]
                };
                for n in names {
                    if mods.contains(n) && n != m {
                        to.insert(n.to_string());
                    }
                }
            }
        }
        edges.insert(m.clone(), to);
    }
    edges
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let mut srcs = vec![root().join("src")];
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let src = e.unwrap().path().join("src");
        // goalbabble-bench's lib is one file of comments (its code is its benches).
        if std::fs::read_dir(&src).unwrap().count() > 1 {
            srcs.push(src);
        }
    }
    assert!(srcs.len() >= 5, "{srcs:?}");
    for src in srcs {
        let edges = imports(&src);
        assert!(!edges.is_empty(), "{}", src.display());
        // Depth-first search for a path from each module back to itself.
        for start in edges.keys() {
            let mut stack: Vec<Vec<&String>> = vec![vec![start]];
            while let Some(path) = stack.pop() {
                let last = path[path.len() - 1];
                for next in &edges[last] {
                    assert!(
                        next != start,
                        "{}: an import cycle {} -> {next}",
                        src.display(),
                        path.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(" -> ")
                    );
                    if !path.contains(&next) {
                        let mut longer = path.clone();
                        longer.push(next);
                        stack.push(longer);
                    }
                }
            }
        }
    }
}
