//! The embedded presets ([`PRESETS`]) and how one is printed whole ([`preset_toml`]).

use super::layers::parse_table;
use super::{parse, ConfigError};

/// An embedded preset: a complete config.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    /// Its name (`--preset NAME`).
    pub name: &'static str,
    /// One line on what it runs.
    pub description: &'static str,
    /// The whole TOML, with comments.
    pub toml: &'static str,
}

/// The embedded presets; the first is the default base of every config.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "planar10",
        description: "10R planar arm (10 links of 0.1 m), random goals, goalbabble's scale-free defaults (the default)",
        toml: include_str!("../../presets/planar10.toml"),
    },
    Preset {
        name: "planar10-paper",
        description: "10R planar arm, original goal babbling with random goals as in the paper (the base of Table I)",
        toml: include_str!("../../presets/planar10-paper.toml"),
    },
    Preset {
        name: "planar10-random",
        description: "10R arm, Table I row \"Original GB\": random goals with pattern-search tuned parameters",
        toml: include_str!("../../presets/planar10-random.toml"),
    },
    Preset {
        name: "planar10-interest-prog",
        description: "10R arm, Table I row \"RE, Prog\": interest-driven goal selection with γ = 1",
        toml: include_str!("../../presets/planar10-interest-prog.toml"),
    },
    Preset {
        name: "planar10-interest-reg",
        description: "10R arm, Table I row \"RE, REg\": interest-driven goal selection with γ = 0",
        toml: include_str!("../../presets/planar10-interest-reg.toml"),
    },
    Preset {
        name: "planar10-interest",
        description: "10R arm, Table I row \"RE, Prog, REg\": interest-driven goal selection with γ = 0.5",
        toml: include_str!("../../presets/planar10-interest.toml"),
    },
    Preset {
        name: "planar10-competence",
        description: "10R arm, Table I row \"Competence\": competence progress mixed with random goals",
        toml: include_str!("../../presets/planar10-competence.toml"),
    },
    Preset {
        name: "planar10-agb",
        description: "10R arm, Table I row \"AGB, random\": OARBF learned from two home postures, random goals",
        toml: include_str!("../../presets/planar10-agb.toml"),
    },
    Preset {
        name: "planar10-agb-interest",
        description: "10R arm, Table I row \"AGB, interest\": OARBF from two home postures, interest-driven goals",
        toml: include_str!("../../presets/planar10-agb-interest.toml"),
    },
    Preset {
        name: "planar10-agb-default",
        description: "10R arm, AGB with random goals and goalbabble's OARBF (local linear, own growth, Newton queries)",
        toml: include_str!("../../presets/planar10-agb-default.toml"),
    },
    Preset {
        name: "planar10-agb-interest-default",
        description: "10R arm, AGB with interest-driven goals and goalbabble's OARBF",
        toml: include_str!("../../presets/planar10-agb-interest-default.toml"),
    },
    Preset {
        name: "baxter",
        description: "Baxter's left arm (simulated, ±5 mm), interest-driven GB with replay: the paper's Sec. IV-B.1",
        toml: include_str!("../../presets/baxter.toml"),
    },
    Preset {
        name: "baxter-default",
        description: "Baxter's left arm (simulated, ±5 mm), random goals, goalbabble's defaults (those of planar10)",
        toml: include_str!("../../presets/baxter-default.toml"),
    },
    Preset {
        name: "baxter-agb",
        description: "Baxter's left arm (simulated), AGB from the paper's two home postures: Sec. IV-B.2",
        toml: include_str!("../../presets/baxter-agb.toml"),
    },
    Preset {
        name: "baxter-agb-tuned",
        description:
            "Baxter AGB (simulated): random selection, r = 0.04, β_x = 20, joint normalisation around the homes",
        toml: include_str!("../../presets/baxter-agb-tuned.toml"),
    },
    Preset {
        name: "baxter-agb-default",
        description: "Baxter AGB (simulated) from the paper's homes with goalbabble's OARBF, random goals",
        toml: include_str!("../../presets/baxter-agb-default.toml"),
    },
    Preset {
        name: "explauto50",
        description: "explauto's 50-joint planar arm (0.02 m links, limits ±π/12, noise 0.02), goals in the unit disc",
        toml: include_str!("../../presets/explauto50.toml"),
    },
    Preset {
        name: "explauto50-memory",
        description: "explauto's 50-joint arm learned by goalbabble's sample memory (local fits on the nearest branch)",
        toml: include_str!("../../presets/explauto50-memory.toml"),
    },
];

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
