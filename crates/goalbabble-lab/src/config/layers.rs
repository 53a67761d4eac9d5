//! How a config is put together: a preset (merged over its own base preset), the user's file over
//! it, `--set` overrides over both, then deserialised strictly into a [`RawConfig`].
//!
//! - Tables merge key by key. When a table's variant changes (`kind` or `shape`), the fields of
//!   the base that the new variant also has (the config types' schema says which:
//!   `reference::variant_has`) are kept, and a note says so (`Parsed::notes`); the others are
//!   dropped.
//! - The `[paper]` figures belong to the presets: a user's file that does not write its own
//!   `[paper]` table drops the base preset's.
//! - Unknown keys are errors in every table, and every error names where the offending value was
//!   written: the user's file with line and column, a `--set` flag, or the preset.

use super::presets::{preset, rename_note};
use super::reference::variant_has;

use super::{ConfigError, RawConfig, PRESETS};

/// A config as read, with what the reader should be told about how it was put together.
#[derive(Debug, Clone)]
pub struct Parsed {
    /// The whole config.
    pub raw: RawConfig,
    /// What the layering did that the user did not write (fields kept over a changed variant).
    pub notes: Vec<String>,
}

/// The tag that selects a table's variant.
const TAGS: [&str; 2] = ["kind", "shape"];

/// `base` becomes the variant of `over` (their tags differ): keeps the base's fields the new
/// variant has, drops the others, then merges `over` in.
fn change_variant(path: &str, tag: &str, base: &mut toml::Table, over: toml::Table, notes: &mut Vec<String>) {
    let (old, new) = (
        base.get(tag).cloned(),
        over.get(tag).cloned().unwrap_or(toml::Value::Boolean(false)),
    );
    let mut kept = Vec::new();
    base.retain(|k, v| {
        let keep = k != tag && !over.contains_key(k) && new.as_str().is_none_or(|n| variant_has(path, tag, n, k));
        if keep {
            kept.push(format!("{k} = {v}"));
        }
        keep
    });
    if !kept.is_empty() {
        let from = old.map_or("none".into(), |o| o.to_string());
        notes.push(format!(
            "{path}.{tag} changes from {from} to {new}: kept {} from the base",
            kept.join(", ")
        ));
    }
    merge(base, over, path, notes);
}

/// Merges `over` into `base` (see the module docs); `path` is the table's dotted path.
fn merge(base: &mut toml::Table, over: toml::Table, path: &str, notes: &mut Vec<String>) {
    for (k, v) in over {
        let sub = if path.is_empty() {
            k.clone()
        } else {
            format!("{path}.{k}")
        };
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                let changed = TAGS
                    .iter()
                    .find(|tag| o.get(**tag).is_some_and(|t| b.get(**tag) != Some(t)));
                match changed {
                    Some(tag) => change_variant(&sub, tag, b, o, notes),
                    None => merge(b, o, &sub, notes),
                }
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Parses TOML text; `what` names it in errors (the message has its line and column, and the
/// line itself, cut to 120 characters when it is longer).
pub(super) fn parse_table(text: &str, what: &str) -> Result<toml::Table, ConfigError> {
    text.parse::<toml::Table>().map_err(|e| {
        // `key =` with nothing after it: TOML's own message ("string values must be quoted")
        // suggests a string was meant.
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count());
        let empty = line
            .and_then(|n| text.lines().nth(n))
            .and_then(|l| l.split_once('='))
            .filter(|(key, value)| !key.trim().is_empty() && value.trim().is_empty() && !key.contains(['"', '\'']));
        match (line, empty) {
            (Some(n), Some((key, _))) => ConfigError::Parse(format!(
                "{what}, line {}: `{} =` has no value (give a number, \"text\", true or false, or [a, list])",
                n + 1,
                goalbabble::echo::echo(key.trim())
            )),
            _ => ConfigError::Parse(format!("{what}: {}", shorten_lines(&e.to_string(), 120))),
        }
    })
}

/// `text` with every line bounded to `max` characters (`goalbabble::echo`).
fn shorten_lines(text: &str, max: usize) -> String {
    text.lines()
        .map(|l| goalbabble::echo::echo_max(l, max))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Parses a `--set` value as TOML (`0.5`, `true`, `[1, 2]`, `"text"`), or else as a bare string.
fn parse_value(text: &str) -> toml::Value {
    match format!("v = {text}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.into()),
    }
}

/// Applies `key.path=value` overrides to a table. Setting a table's `kind` or `shape` to another
/// variant keeps only the fields the new variant has (noted in `notes`).
pub fn apply_overrides(table: &mut toml::Table, overrides: &[String]) -> Result<(), ConfigError> {
    apply_overrides_noting(table, overrides, &mut Vec::new())
}

fn apply_overrides_noting(
    table: &mut toml::Table,
    overrides: &[String],
    notes: &mut Vec<String>,
) -> Result<(), ConfigError> {
    'next: for ov in overrides {
        let Some((key, value)) = ov.split_once('=') else {
            return Err(ConfigError::Override(ov.clone()));
        };
        let key = key.trim();
        let parts: Vec<&str> = key.split('.').collect();
        if key.is_empty() || parts.iter().any(|p| p.is_empty()) {
            return Err(ConfigError::Override(ov.clone()));
        }
        if key == "preset" {
            return Err(ConfigError::Parse(format!(
                "--set {ov}: the base preset is chosen before overrides apply; use --preset NAME or the file's `preset` key"
            )));
        }
        let mut t = &mut *table;
        for p in &parts[..parts.len() - 1] {
            let entry = t
                .entry(p.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            t = match entry {
                toml::Value::Table(inner) => inner,
                // `phase.1.epochs`: an element of an array of tables, by index.
                toml::Value::Array(items) => {
                    set_in_array(items, &parts, p, value.trim(), key, notes)?;
                    continue 'next;
                }
                _ => return Err(ConfigError::Parse(format!("--set {key}: {p} is a value, not a table"))),
            };
        }
        let last = parts[parts.len() - 1];
        let v = parse_value(value.trim());
        if TAGS.contains(&last) && t.get(last).is_some_and(|old| *old != v) {
            let mut over = toml::Table::new();
            over.insert(last.to_string(), v);
            let path = parts[..parts.len() - 1].join(".");
            change_variant(&path, last, t, over, notes);
        } else {
            t.insert(last.to_string(), v);
        }
    }
    Ok(())
}

/// `--set a.K.rest=value` where `a` is an array of tables: sets `rest` in element `K`.
fn set_in_array(
    items: &mut [toml::Value],
    parts: &[&str],
    array: &str,
    value: &str,
    key: &str,
    notes: &mut Vec<String>,
) -> Result<(), ConfigError> {
    let at = parts.iter().position(|p| p == &array).unwrap_or(0);
    let bad = |why: String| Err(ConfigError::Parse(format!("--set {key}: {why}")));
    let Some(index) = parts.get(at + 1) else {
        return bad(format!("{array} is an array; name an element, e.g. {array}.0.<field>"));
    };
    let Ok(k) = index.parse::<usize>() else {
        return bad(format!(
            "{array} is an array; {index} should be an index 0..{}",
            items.len()
        ));
    };
    let len = items.len();
    let Some(toml::Value::Table(t)) = items.get_mut(k) else {
        return bad(format!("{array} has {len} elements, so index {k} is out of range"));
    };
    let rest = &parts[at + 2..];
    if rest.is_empty() {
        return bad(format!("name a field of {array}.{k}"));
    }
    let rest_key = rest.join(".");
    let mut sub = t.clone();
    apply_overrides_noting(&mut sub, &[format!("{rest_key}={value}")], notes)?;
    *t = sub;
    Ok(())
}

/// The whole table of a preset: its TOML merged over its own base preset, if it names one.
pub(super) fn preset_table(name: &str, depth: usize) -> Result<toml::Table, ConfigError> {
    let p = preset(name)?;
    let table = parse_table(p.toml, "preset")?;
    match table.get("preset") {
        Some(toml::Value::String(base)) if depth < 8 => {
            let mut full = preset_table(base, depth + 1)?;
            merge(&mut full, table, "", &mut Vec::new());
            Ok(full)
        }
        Some(_) => Err(ConfigError::Parse(format!(
            "preset {name}: bad or circular `preset` key"
        ))),
        None => Ok(table),
    }
}

/// Reads a config: `text` (a file's contents; `None` for just the preset) merged over its base
/// preset (its `preset` key, else `base_preset`, else `planar10`), then `overrides`, then
/// deserialised strictly (unknown keys and wrong types are errors). Errors name "the config
/// file"; [`parse_file`] names the file and the line.
pub fn parse(text: Option<&str>, base_preset: Option<&str>, overrides: &[String]) -> Result<RawConfig, ConfigError> {
    parse_file(text.map(|t| (t, "the config file")), base_preset, overrides).map(|p| p.raw)
}

/// [`parse`] of a file's `(text, name)`: errors name the file, line and column where the
/// offending value was written (or the `--set` flag, or the preset).
pub fn parse_file(
    file: Option<(&str, &str)>,
    base_preset: Option<&str>,
    overrides: &[String],
) -> Result<Parsed, ConfigError> {
    let user = match file {
        Some((t, name)) => parse_table(t, name)?,
        None => toml::Table::new(),
    };
    let base_name = match user.get("preset") {
        Some(toml::Value::String(s)) => s.clone(),
        Some(other) => {
            return Err(ConfigError::Parse(format!(
                "preset should be a preset name, but is {other}"
            )))
        }
        None => base_preset.unwrap_or(PRESETS[0].name).to_string(),
    };
    let mut notes = Vec::new();
    notes.extend(rename_note(&base_name, user.contains_key("preset")));
    let base_name = preset(&base_name)?.name.to_string();
    let mut table = preset_table(&base_name, 0)?;
    if file.is_some() && !user.contains_key("paper") {
        table.remove("paper");
    }
    // Lengths written without a `scale` are read in the base's unit: say so when that is the
    // arm's size, not metres (a config written before `scale` existed).
    let sets_length = [("llm", "radius"), ("llm", "width"), ("explore", "step_length")]
        .iter()
        .any(|(t, k)| user.get(*t).and_then(|v| v.get(*k)).is_some());
    let overridden = overrides.iter().any(|o| o.trim_start().starts_with("scale"));
    if sets_length && !user.contains_key("scale") && !overridden {
        if let Some(toml::Value::String(s)) = table.get("scale") {
            notes.push(format!(
                "scale = {s:?} comes from the preset {base_name}: the lengths in [llm] and [explore] are in units of the arm's size; write scale = 1.0 if they are in metres"
            ));
        }
    }
    merge(&mut table, user, "", &mut notes);
    apply_overrides_noting(&mut table, overrides, &mut notes)?;
    table.insert("preset".into(), toml::Value::String(base_name.clone()));
    if let Some(note) = migrate_oarbf(&mut table)? {
        notes.push(note);
    }
    let raw: RawConfig = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let path = e.path().to_string();
        let message = e.inner().message().to_string();
        let at = Origin::find(file, overrides, &base_name, &path, &message);
        ConfigError::Parse(at.describe(&path, &message))
    })?;
    Ok(Parsed { raw, notes })
}

/// An `[oarbf]` table that spells out its network's rules field by field (`enabled = true`,
/// `update`, `query`, …, as configs and checkpoints wrote it before the table named its `kind`)
/// rewritten as the network those rules are; a note says what it was read as. Rules that are
/// neither network's are an error that says what to write.
pub fn migrate_oarbf(table: &mut toml::Table) -> Result<Option<String>, ConfigError> {
    use goalbabble::learner::{GoalbabbleOarbf as G, NeuronInit, OarbfParams};
    let Some(toml::Value::Table(o)) = table.get("oarbf") else {
        return Ok(None);
    };
    let Some(enabled) = o.get("enabled").and_then(toml::Value::as_bool) else {
        return Ok(None);
    };
    let mut new = toml::Table::new();
    for key in ["margin", "joint_margin", "epoch_targets"] {
        if let Some(v) = o.get(key) {
            new.insert(key.into(), v.clone());
        }
    }
    let num = |k: &str, default: f64| {
        o.get(k)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .unwrap_or(default)
    };
    let word = |k: &str, default: &str| o.get(k).and_then(toml::Value::as_str).unwrap_or(default).to_string();
    let kind = if !enabled {
        new.clear();
        "none"
    } else {
        let common = o.get("beta_q").is_none()
            && o.get("eta").is_none()
            && num("forgetting", 1.0) == 1.0
            && num("anchor", 0.0) == 0.0
            && num("recycle_age", G::RECYCLE_AGE as f64) == G::RECYCLE_AGE as f64;
        let paper = OarbfParams::paper(1.0, 1.0, NeuronInit::CopyNearest);
        let tolerance = num("tolerance", paper.tolerance());
        let iterations = num("max_iterations", paper.max_iterations() as f64);
        let (update, query) = (word("update", "gradient"), word("query", "fixed_point"));
        if common
            && update == "gradient"
            && query == "fixed_point"
            && o.get("min_activation").is_none()
            && o.get("max_neurons").is_none()
            && num("center_rate", 0.0) == 0.0
            && num("recycle", 0.0) == 0.0
            && num("global_error", 0.0) == 0.0
            && (tolerance, iterations) == (paper.tolerance(), paper.max_iterations() as f64)
        {
            new.insert("beta_x".into(), toml::Value::Float(num("beta_x", 5.0)));
            new.insert("init".into(), toml::Value::String(word("init", "copy_nearest")));
            "paper"
        } else if common
            && update == "local_linear"
            && query == "newton"
            && num("beta_x", 0.0) == G::BETA_X
            && num("min_activation", 0.0) == G::MIN_ACTIVATION
            && num("prior", 1.0) == G::PRIOR
            && num("center_rate", 0.0) == G::CENTER_RATE
            && num("recycle", 0.0) == G::RECYCLE
            && num("global_error", 0.0) == G::GLOBAL_ERROR
            && (tolerance, iterations) == (G::TOLERANCE, G::MAX_ITERATIONS as f64)
        {
            if let Some(h) = o.get("max_neurons") {
                new.insert("max_neurons".into(), h.clone());
            }
            "goalbabble"
        } else {
            return Err(ConfigError::Parse(
                "[oarbf]: enabled = true with rules that are neither the paper's network nor goalbabble's; \
                 write kind = \"paper\" (with beta_x and init) or kind = \"goalbabble\" (with max_neurons) \
                 instead of enabled and the rules (docs/config.md)"
                    .into(),
            ));
        }
    };
    new.insert("kind".into(), toml::Value::String(kind.into()));
    table.insert("oarbf".into(), toml::Value::Table(new));
    Ok(Some(format!(
        "[oarbf] spells out its rules (enabled = {enabled}, …): read as kind = \"{kind}\"; write that instead"
    )))
}

/// Where a config value was written.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Origin {
    /// The user's file, at a 1-based line and column.
    File { name: String, line: usize, column: usize },
    /// A `--set` flag.
    Set(String),
    /// The base preset.
    Preset(String),
}

impl Origin {
    /// Where the value at `path` (dotted, with `[i]` for array elements) came from; an unknown
    /// field named in `message` is looked for below `path`.
    pub(super) fn find(
        file: Option<(&str, &str)>,
        overrides: &[String],
        preset: &str,
        path: &str,
        message: &str,
    ) -> Origin {
        let mut keys = path_keys(path);
        if let Some(field) = unknown_field(message) {
            keys.push(Key::Name(field));
        }
        let dotted: String = keys
            .iter()
            .map(|k| match k {
                Key::Name(n) => n.clone(),
                Key::Index(i) => i.to_string(),
            })
            .collect::<Vec<_>>()
            .join(".");
        if let Some(o) = overrides.iter().rev().find(|o| {
            o.split_once('=').is_some_and(|(k, _)| {
                let k = k.trim();
                dotted == k || dotted.starts_with(&format!("{k}."))
            })
        }) {
            return Origin::Set(o.clone());
        }
        if let Some((text, name)) = file {
            if let Some(offset) = span_of(text, &keys) {
                let (line, column) = line_column(text, offset);
                return Origin::File {
                    name: name.into(),
                    line,
                    column,
                };
            }
        }
        Origin::Preset(preset.into())
    }

    /// `message` about `path`, located.
    pub(super) fn describe(&self, path: &str, message: &str) -> String {
        let what = if path.is_empty() || path == "." {
            message.to_string()
        } else {
            format!("{path}: {message}")
        };
        match self {
            Origin::File { name, line, column } => format!("{name}, line {line}, column {column}: {what}"),
            Origin::Set(ov) => format!("{what} (from --set {ov})"),
            Origin::Preset(p) => format!("{what} (in the preset {p})"),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Key {
    Name(String),
    Index(usize),
}

/// `a.b[1].c` → [a, b, 1, c].
fn path_keys(path: &str) -> Vec<Key> {
    let mut keys = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty() && *p != "?") {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            keys.push(Key::Name(rest[..i].to_string()));
            rest = &rest[i..];
            while let Some(end) = rest.find(']') {
                if let Ok(k) = rest[1..end].parse() {
                    keys.push(Key::Index(k));
                }
                rest = &rest[end + 1..];
            }
        } else {
            keys.push(Key::Name(rest.to_string()));
        }
    }
    keys
}

/// The field an "unknown field `x`" message names.
fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest.split('`').next()?.to_string())
}

/// The byte offset in `text` of the deepest key of `keys` the document has.
fn span_of(text: &str, keys: &[Key]) -> Option<usize> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut value: Option<&DeValue> = None;
    let mut found = None;
    for k in keys {
        match (k, value) {
            (Key::Name(n), None | Some(DeValue::Table(_))) => {
                if let Some(DeValue::Table(t)) = value {
                    table = t;
                }
                let (key, v) = table.iter().find(|(key, _)| key.get_ref().as_ref() == n.as_str())?;
                found = Some(key.span().start);
                value = Some(v.get_ref());
            }
            (Key::Index(i), Some(DeValue::Array(items))) => {
                let item = items.get(*i)?;
                found = Some(item.span().start);
                value = Some(item.get_ref());
            }
            _ => break,
        }
    }
    found
}

/// The 1-based line and column (in characters) of byte `offset`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// A preset's whole config as TOML: a complete preset file as it is (with its comments); a
/// partial one as its comments followed by the merged config, every field written out.
pub fn preset_toml(name: &str) -> Result<String, ConfigError> {
    let p = preset(name)?;
    let table = parse_table(p.toml, "preset")?;
    if !table.contains_key("preset") {
        return Ok(p.toml.to_string());
    }
    let mut raw = parse(None, Some(name), &[])?;
    // Over the complete preset at the root of its chain, so that what serialisation leaves out
    // (values at their defaults) reads back as the same defaults.
    let mut root = p;
    while let Some(base) = parse_table(root.toml, "preset")?.get("preset").and_then(|v| v.as_str()) {
        root = preset(base)?;
    }
    raw.preset = Some(root.name.to_string());
    let comments: String = p
        .toml
        .lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let body = toml::to_string(&raw).map_err(|e| ConfigError::Parse(e.to_string()))?;
    Ok(format!("{comments}# Every field, merged over its base preset:\n{body}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RawOarbf;

    #[test]
    fn an_oarbf_table_that_spells_out_its_rules_reads_as_its_network() {
        let read = |text: &str| parse(Some(text), Some("planar10-agb-paper"), &[]);
        let gb = "[oarbf]\nenabled = true\nupdate = \"local_linear\"\nprior = 100.0\nmin_activation = 0.008\n\
                  beta_x = 48.0\ncenter_rate = 0.01\nmax_neurons = 100\nrecycle = 20.0\nglobal_error = 0.3\n\
                  query = \"newton\"\nmax_iterations = 50\ntolerance = 1e-4\njoint_margin = 1.2\n";
        let mut t = toml::Table::new();
        t.insert(
            "oarbf".into(),
            toml::Value::Table(gb.parse::<toml::Table>().unwrap()["oarbf"].as_table().unwrap().clone()),
        );
        let note = migrate_oarbf(&mut t).unwrap().unwrap();
        assert!(note.contains("read as kind = \"goalbabble\""), "{note}");
        assert_eq!(
            t["oarbf"].as_table().unwrap().keys().collect::<Vec<_>>(),
            ["joint_margin", "kind", "max_neurons"]
        );
        assert!(read(gb).is_ok());
        let paper = read("[oarbf]\nenabled = true\nbeta_x = 20.0\ninit = \"sample\"\n").unwrap();
        assert_eq!(
            paper.oarbf,
            RawOarbf::Paper {
                beta_x: 20.0,
                init: goalbabble::learner::NeuronInit::Sample,
                common: super::super::OarbfCommon {
                    margin: 0.1,
                    joint_margin: None,
                    epoch_targets: 16
                },
            }
        );
        assert_eq!(
            read("[oarbf]\nenabled = false\nbeta_x = 3.0\n").unwrap().oarbf,
            RawOarbf::None {}
        );
        let e = read("[oarbf]\nenabled = true\nupdate = \"rls\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("neither the paper's network nor goalbabble's"), "{e}");
    }

    #[test]
    fn paths_and_positions() {
        assert_eq!(
            path_keys("phase[1].q_home"),
            vec![Key::Name("phase".into()), Key::Index(1), Key::Name("q_home".into())]
        );
        let text = "name = \"x\"\n[llm]\neta = 1.0\n\n[[phase]]\nepochs = 1\n[[phase]]\nq_home = 2.0\n";
        let at = |path: &str| span_of(text, &path_keys(path)).map(|o| line_column(text, o));
        assert_eq!(at("llm.eta"), Some((3, 1)));
        assert_eq!(at("phase[1].q_home"), Some((8, 1)));
        assert_eq!(at("llm.radius"), None, "absent keys are not found");
        assert_eq!(line_column("ab\ncdé f", 8), (2, 5));
    }
}
