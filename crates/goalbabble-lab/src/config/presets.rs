//! The embedded presets ([`PRESETS`]): each one's name and TOML text.

use super::ConfigError;

/// An embedded preset: a complete config.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Its name (`--preset NAME`).
    pub name: &'static str,
    /// The whole TOML, with comments.
    pub toml: &'static str,
}

/// The embedded presets; the first is the default base of every config.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "planar10",
        toml: include_str!("../../presets/planar10.toml"),
    },
    Preset {
        name: "planar10-paper",
        toml: include_str!("../../presets/planar10-paper.toml"),
    },
    Preset {
        name: "planar10-tuned-paper",
        toml: include_str!("../../presets/planar10-tuned-paper.toml"),
    },
    Preset {
        name: "planar10-interest-prog-paper",
        toml: include_str!("../../presets/planar10-interest-prog-paper.toml"),
    },
    Preset {
        name: "planar10-interest-reg-paper",
        toml: include_str!("../../presets/planar10-interest-reg-paper.toml"),
    },
    Preset {
        name: "planar10-interest-paper",
        toml: include_str!("../../presets/planar10-interest-paper.toml"),
    },
    Preset {
        name: "planar10-competence-paper",
        toml: include_str!("../../presets/planar10-competence-paper.toml"),
    },
    Preset {
        name: "planar10-agb",
        toml: include_str!("../../presets/planar10-agb.toml"),
    },
    Preset {
        name: "planar10-agb-paper",
        toml: include_str!("../../presets/planar10-agb-paper.toml"),
    },
    Preset {
        name: "planar10-agb-interest",
        toml: include_str!("../../presets/planar10-agb-interest.toml"),
    },
    Preset {
        name: "planar10-agb-interest-paper",
        toml: include_str!("../../presets/planar10-agb-interest-paper.toml"),
    },
    Preset {
        name: "baxter",
        toml: include_str!("../../presets/baxter.toml"),
    },
    Preset {
        name: "baxter-paper",
        toml: include_str!("../../presets/baxter-paper.toml"),
    },
    Preset {
        name: "baxter-agb",
        toml: include_str!("../../presets/baxter-agb.toml"),
    },
    Preset {
        name: "baxter-agb-paper",
        toml: include_str!("../../presets/baxter-agb-paper.toml"),
    },
    Preset {
        name: "baxter-agb-tuned-paper",
        toml: include_str!("../../presets/baxter-agb-tuned-paper.toml"),
    },
    Preset {
        name: "explauto50",
        toml: include_str!("../../presets/explauto50.toml"),
    },
    Preset {
        name: "explauto50-paper",
        toml: include_str!("../../presets/explauto50-paper.toml"),
    },
];

impl Preset {
    /// Its one line on what it runs: the `description` of its TOML (of its base preset's, if it
    /// has none of its own).
    pub fn description(&self) -> String {
        let own = self.toml.parse::<toml::Table>().ok().and_then(|t| {
            let own = t.get("description").and_then(|d| d.as_str()).map(str::to_string);
            own.or_else(|| {
                let base = t.get("preset")?.as_str()?;
                preset(base).ok().map(Preset::description)
            })
        });
        own.unwrap_or_default()
    }
}

/// Names that presets had before `NAME` meant goalbabble's learner and `NAME-paper` the paper's
/// scheme, and no preset has now: `(old, new)`. [`preset`] reads them as the new name.
pub const RENAMED: &[(&str, &str)] = &[
    ("planar10-random", "planar10-tuned-paper"),
    ("planar10-interest-prog", "planar10-interest-prog-paper"),
    ("planar10-interest-reg", "planar10-interest-reg-paper"),
    ("planar10-interest", "planar10-interest-paper"),
    ("planar10-competence", "planar10-competence-paper"),
    ("planar10-agb-default", "planar10-agb"),
    ("planar10-agb-interest-default", "planar10-agb-interest"),
    ("baxter-default", "baxter"),
    ("baxter-agb-default", "baxter-agb"),
    ("baxter-agb-tuned", "baxter-agb-tuned-paper"),
    ("explauto50-memory", "explauto50"),
];

/// Names that meant the paper's scheme before and mean goalbabble's learner now: `(name, the
/// paper's preset now)`. A config file that names one as its base gets a note.
pub const REUSED: &[(&str, &str)] = &[
    ("planar10-agb", "planar10-agb-paper"),
    ("planar10-agb-interest", "planar10-agb-interest-paper"),
    ("baxter", "baxter-paper"),
    ("baxter-agb", "baxter-agb-paper"),
    ("explauto50", "explauto50-paper"),
];

/// The note for a config that names the preset `name`: renamed (see [`RENAMED`]), or a name whose
/// meaning changed (see [`REUSED`]; only when a config file names it).
pub fn rename_note(name: &str, in_file: bool) -> Option<String> {
    if let Some((_, new)) = RENAMED.iter().find(|(old, _)| *old == name) {
        return Some(format!("the preset {name} is now called {new}; read as {new}"));
    }
    let (_, paper) = REUSED.iter().find(|(n, _)| *n == name).filter(|_| in_file)?;
    Some(format!(
        "the preset {name} is goalbabble's learner; in goalbabble 0.2 and before this name meant the paper's scheme, which is now the preset {paper}"
    ))
}

/// The preset called `name` (or, for a name in [`RENAMED`], its new name).
pub fn preset(name: &str) -> Result<&'static Preset, ConfigError> {
    let name = RENAMED
        .iter()
        .find(|(old, _)| *old == name)
        .map_or(name, |(_, new)| new);
    PRESETS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| ConfigError::UnknownPreset {
            name: name.into(),
            known: PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        })
}
