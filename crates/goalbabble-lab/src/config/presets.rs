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
        name: "planar10-random",
        toml: include_str!("../../presets/planar10-random.toml"),
    },
    Preset {
        name: "planar10-interest-prog",
        toml: include_str!("../../presets/planar10-interest-prog.toml"),
    },
    Preset {
        name: "planar10-interest-reg",
        toml: include_str!("../../presets/planar10-interest-reg.toml"),
    },
    Preset {
        name: "planar10-interest",
        toml: include_str!("../../presets/planar10-interest.toml"),
    },
    Preset {
        name: "planar10-competence",
        toml: include_str!("../../presets/planar10-competence.toml"),
    },
    Preset {
        name: "planar10-agb",
        toml: include_str!("../../presets/planar10-agb.toml"),
    },
    Preset {
        name: "planar10-agb-interest",
        toml: include_str!("../../presets/planar10-agb-interest.toml"),
    },
    Preset {
        name: "planar10-agb-default",
        toml: include_str!("../../presets/planar10-agb-default.toml"),
    },
    Preset {
        name: "planar10-agb-interest-default",
        toml: include_str!("../../presets/planar10-agb-interest-default.toml"),
    },
    Preset {
        name: "baxter",
        toml: include_str!("../../presets/baxter.toml"),
    },
    Preset {
        name: "baxter-default",
        toml: include_str!("../../presets/baxter-default.toml"),
    },
    Preset {
        name: "baxter-agb",
        toml: include_str!("../../presets/baxter-agb.toml"),
    },
    Preset {
        name: "baxter-agb-tuned",
        toml: include_str!("../../presets/baxter-agb-tuned.toml"),
    },
    Preset {
        name: "baxter-agb-default",
        toml: include_str!("../../presets/baxter-agb-default.toml"),
    },
    Preset {
        name: "explauto50",
        toml: include_str!("../../presets/explauto50.toml"),
    },
    Preset {
        name: "explauto50-memory",
        toml: include_str!("../../presets/explauto50-memory.toml"),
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

/// The preset called `name`.
pub fn preset(name: &str) -> Result<&'static Preset, ConfigError> {
    PRESETS
        .iter()
        .find(|p| p.name == name)
        .ok_or_else(|| ConfigError::UnknownPreset {
            name: name.into(),
            known: PRESETS.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
        })
}
