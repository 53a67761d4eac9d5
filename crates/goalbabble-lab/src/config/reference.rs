//! The config reference ([`reference`]): the table of every field of a config file, generated from
//! the JSON schema of [`RawConfig`] and the core's params types, whose doc comments are the
//! fields' descriptions. docs/config.md holds its output (`goalbabble config --reference`), and a
//! test fails when the two differ: each field is described once, where it is defined.

use serde_json::{Map, Value};

use super::RawConfig;

/// The markdown table of every config field: its dotted path, the values it takes, its default
/// and its description (the doc comment of its definition).
pub fn reference() -> String {
    let (schema, defs) = self::schema();
    let walker = Walker {
        defs,
        seen: Default::default(),
    };
    let mut rows = Vec::new();
    walker.table(schema, "", None, &mut rows);
    let mut out = String::from("| field | value | default | meaning |\n|---|---|---|---|\n");
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            r.field, r.value, r.default, r.meaning
        ));
    }
    out
}

/// One row of the reference table.
struct Row {
    field: String,
    value: String,
    default: String,
    meaning: String,
}

struct Walker<'a> {
    defs: &'a Map<String, Value>,
    /// Tables already described, by definition name: where.
    seen: std::cell::RefCell<std::collections::BTreeMap<String, String>>,
}

impl<'a> Walker<'a> {
    /// `s` with its `$ref` followed.
    fn resolve<'s>(&self, s: &'s Value) -> &'s Value
    where
        'a: 's,
    {
        match s.get("$ref").and_then(Value::as_str) {
            Some(r) => r
                .strip_prefix("#/$defs/")
                .and_then(|name| self.defs.get(name))
                .map_or(s, |d| self.resolve(d)),
            None => s,
        }
    }

    /// The variants of a `oneOf` / `anyOf` schema, `null` left out (an `Option`).
    fn variants<'s>(&self, s: &'s Value) -> Vec<&'s Value>
    where
        'a: 's,
    {
        let list = s.get("oneOf").or_else(|| s.get("anyOf")).and_then(Value::as_array);
        list.map(|l| {
            l.iter()
                .map(|v| self.resolve(v))
                .filter(|v| v.get("type").and_then(Value::as_str) != Some("null"))
                .collect()
        })
        .unwrap_or_default()
    }

    /// `s` as a table: an object with properties (an `Option` of one included).
    fn as_table<'s>(&self, s: &'s Value) -> Option<&'s Value>
    where
        'a: 's,
    {
        let s = self.resolve(s);
        if s.get("properties").is_some() {
            return Some(s);
        }
        match self.variants(s).as_slice() {
            [one] if one.get("properties").is_some() => Some(one),
            _ => None,
        }
    }

    /// The name of the definition `s` refers to (through an `Option`).
    fn ref_name(&self, s: &Value) -> Option<String> {
        let direct = s.get("$ref").and_then(Value::as_str);
        let through = || {
            let list = s.get("anyOf").or_else(|| s.get("oneOf"))?.as_array()?;
            let refs: Vec<&str> = list.iter().filter_map(|v| v.get("$ref")?.as_str()).collect();
            (refs.len() == 1).then(|| refs[0])
        };
        direct.or_else(through)?.strip_prefix("#/$defs/").map(str::to_string)
    }

    /// The tag's name and the variants of `s` when it is a table tagged by one of its keys.
    fn tagged<'s>(&self, s: &'s Value) -> Option<(String, Vec<(String, &'s Value)>)>
    where
        'a: 's,
    {
        let s = self.resolve(s);
        let mut vs = self.variants(s);
        if let [one] = vs.as_slice() {
            vs = self.variants(one);
        }
        let first = vs.first()?.get("properties")?.as_object()?;
        let tag_of = |v: &Value, key: &str| -> Option<String> {
            let p = v.get("properties")?.get(key)?;
            Some(p.get("const").or_else(|| p.get("enum")?.get(0))?.as_str()?.to_string())
        };
        let key = first.keys().find(|k| vs.iter().all(|v| tag_of(v, k).is_some()))?;
        let tags: Vec<_> = vs.iter().map(|v| (tag_of(v, key).unwrap_or_default(), *v)).collect();
        (tags.len() > 1).then(|| (key.clone(), tags))
    }

    /// Rows for the properties of the table `s` under `prefix` (`kind`: the variant's tag, whose
    /// own key `tag` is left out).
    fn table(&self, s: &Value, prefix: &str, kind: Option<(&str, &str)>, rows: &mut Vec<Row>) {
        let Some(props) = s.get("properties").and_then(Value::as_object) else {
            return;
        };
        let required: Vec<&str> = s
            .get("required")
            .and_then(Value::as_array)
            .map(|r| r.iter().filter_map(Value::as_str).collect())
            .unwrap_or_default();
        // Every config's fields first, then the optional ones; each group alphabetical.
        let mut keys: Vec<&String> = props.keys().collect();
        keys.sort_by_key(|k| (!required.contains(&k.as_str()), k.as_str()));
        for key in keys {
            let prop = &props[key];
            if kind.is_some_and(|(tag, _)| tag == key) {
                continue;
            }
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            let field = match kind {
                Some((_, k)) => format!("`{path}` ({k})"),
                None => format!("`{path}`"),
            };
            let meaning = description(prop).or_else(|| description(self.resolve(prop)));
            let meaning = meaning.unwrap_or_default();
            let default = match prop.get("default") {
                Some(d) => show(d),
                None if required.contains(&key.as_str()) => "the preset's".into(),
                None => "none".into(),
            };
            let name = self.ref_name(prop);
            let before = name.as_ref().and_then(|n| self.seen.borrow().get(n).cloned());
            if let Some(first) = before {
                rows.push(Row {
                    field,
                    value: format!("a table like `{first}`"),
                    default,
                    meaning,
                });
                continue;
            }
            if let Some(n) = name.filter(|_| self.as_table(prop).is_some() || self.tagged(prop).is_some()) {
                self.seen.borrow_mut().insert(n, path.clone());
            }
            if let Some((tag, variants)) = self.tagged(prop) {
                let tags = quoted(variants.iter().map(|(t, _)| t.as_str()));
                rows.push(Row {
                    field,
                    value: format!("a table: `{tag}` {tags}"),
                    default,
                    meaning,
                });
                for (t, v) in variants {
                    let label = format!("`{tag} = \"{t}\"`");
                    rows.push(Row {
                        field: format!("`{path}.{tag} = \"{t}\"`"),
                        value: String::new(),
                        default: String::new(),
                        meaning: description(v).unwrap_or_default(),
                    });
                    self.table(v, &path, Some((&tag, &label)), rows);
                }
            } else if let Some(t) = self.as_table(prop) {
                rows.push(Row {
                    field,
                    value: "a table".into(),
                    default,
                    meaning,
                });
                self.table(t, &path, None, rows);
            } else if let Some(t) = self.array_of_tables(prop) {
                rows.push(Row {
                    field: format!("`[[{path}]]`"),
                    value: "tables".into(),
                    default,
                    meaning,
                });
                self.table(t, &path, None, rows);
            } else {
                rows.push(Row {
                    field,
                    value: self.value(prop),
                    default,
                    meaning,
                });
            }
        }
    }

    /// The item schema of an array of tables.
    fn array_of_tables<'s>(&self, s: &'s Value) -> Option<&'s Value>
    where
        'a: 's,
    {
        let s = self.resolve(s);
        let items = s.get("items")?;
        self.as_table(items)
    }

    /// The values a leaf takes, in words.
    fn value(&self, s: &Value) -> String {
        let s = self.resolve(s);
        if let Some(e) = s.get("enum").and_then(Value::as_array) {
            return quoted(e.iter().filter_map(Value::as_str));
        }
        if let Some(c) = s.get("const").and_then(Value::as_str) {
            return quoted([c]);
        }
        let vs = self.variants(s);
        if !vs.is_empty() {
            let mut words: Vec<String> = vs.iter().map(|v| self.value(v)).collect();
            words.dedup();
            return words.join(" or ");
        }
        let types: Vec<&str> = match s.get("type") {
            Some(Value::String(t)) => vec![t.as_str()],
            Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).filter(|t| *t != "null").collect(),
            _ => Vec::new(),
        };
        let words: Vec<String> = types
            .iter()
            .map(|t| match *t {
                "array" => match s.get("items") {
                    Some(i) => format!("array of {}", plural(&self.value(i))),
                    None => "array".into(),
                },
                "integer" => "integer".into(),
                "number" => "number".into(),
                "boolean" => "true or false".into(),
                "string" => "string".into(),
                other => other.into(),
            })
            .collect();
        words.join(" or ")
    }
}

fn plural(word: &str) -> String {
    match word {
        "number" | "integer" | "string" => format!("{word}s"),
        other => other.to_string(),
    }
}

/// A schema's doc comment, its lines joined.
fn description(s: &Value) -> Option<String> {
    let d = s.get("description")?.as_str()?;
    Some(d.split_whitespace().collect::<Vec<_>>().join(" ").replace('|', "\\|"))
}

fn quoted<'a>(words: impl IntoIterator<Item = &'a str>) -> String {
    words
        .into_iter()
        .map(|w| format!("`\"{w}\"`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A default value as TOML would write it.
fn show(v: &Value) -> String {
    match v {
        Value::Null => "none".into(),
        Value::String(s) => format!("`\"{s}\"`"),
        Value::Object(o) if o.is_empty() => "none".into(),
        other => match toml::Value::try_from(other) {
            Ok(t) => format!("`{t}`"),
            Err(_) => format!("`{other}`"),
        },
    }
}

/// The JSON schema of [`RawConfig`], made once.
fn schema() -> &'static (Value, Map<String, Value>) {
    static SCHEMA: std::sync::OnceLock<(Value, Map<String, Value>)> = std::sync::OnceLock::new();
    SCHEMA.get_or_init(|| {
        let schema = serde_json::to_value(schemars::schema_for!(RawConfig)).unwrap_or(Value::Null);
        let defs = schema
            .get("$defs")
            .and_then(Value::as_object)
            .cloned()
            .unwrap_or_default();
        (schema, defs)
    })
}

/// Whether the variant `tag = value` of the tagged table at the dotted `path` (e.g. `body`,
/// `train_targets.region`, `robot.body`) has a field `key`, read from the config types' schema;
/// `true` where the schema does not say (a table that is no tagged one).
pub(super) fn variant_has(path: &str, tag: &str, value: &str, key: &str) -> bool {
    let (root, defs) = schema();
    let walker = Walker {
        defs,
        seen: Default::default(),
    };
    // Down the path: a tagged table's segment is looked up in whichever variant has it.
    let mut node = root;
    for segment in path.split('.') {
        let table = |n: &'static Value| -> Vec<&'static Value> {
            let n = walker.resolve(n);
            let mut out: Vec<&Value> = walker.variants(n);
            if let [one] = out.as_slice() {
                if one.get("properties").is_none() {
                    out = walker.variants(one);
                }
            }
            if n.get("properties").is_some() {
                out.push(n);
            }
            out
        };
        let next = table(node).into_iter().find_map(|t| t.get("properties")?.get(segment));
        match next {
            Some(n) => node = n,
            None => return true,
        }
    }
    match walker.tagged(node) {
        Some((t, variants)) if t == tag => variants
            .iter()
            .find(|(v, _)| v == value)
            .is_none_or(|(_, v)| v.get("properties").is_some_and(|p| p.get(key).is_some())),
        _ => true,
    }
}
