//! `goalbabble init --robot SPEC`: a commented config for a new arm that runs as it is.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use goalbabble_lab::files::write_atomic;
use goalbabble_lab::init::{init as make, InitOptions};
use goalbabble_lab::points;

/// Flags of `goalbabble init`.
#[derive(Args)]
pub struct InitArgs {
    /// The arm's model: urdf:PATH#END_LINK, baxter-left or a preset's name.
    #[arg(long)]
    pub robot: String,
    /// The home posture, one value per joint (rad), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        value_parser = number,
        conflicts_with = "home_x"
    )]
    pub home_q: Option<Vec<f64>>,
    /// A hand position (m, in the root frame) to solve the home posture for by numerical IK.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = number)]
    pub home_x: Option<Vec<f64>>,
    /// A CSV of demonstrated postures (one per row, rad) whose hand positions span the workspace.
    #[arg(long)]
    pub demonstration: Option<PathBuf>,
    /// The robot's observation noise σ per coordinate (m); default: the model's.
    #[arg(long, allow_negative_numbers = true)]
    pub noise: Option<f64>,
    /// The config's name (default: from the robot).
    #[arg(long)]
    pub name: Option<String>,
    /// Associative goal babbling from two homes: the home, then a second one on another
    /// solution branch for the same hand position (found by IK unless --second-home gives it).
    #[arg(long)]
    pub agb: bool,
    /// The second home posture for --agb, one value per joint (rad), comma-separated.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = number)]
    pub second_home: Option<Vec<f64>>,
    /// Where to write the config (default: NAME.toml).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Replace the file if it exists.
    #[arg(long)]
    pub force: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `goalbabble init`.
/// One value of a comma-separated posture or position, spaces around it allowed (as `init`
/// writes them in a config: `q = [1.1, 0.7]`).
fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("{} is not a number", goalbabble::echo::echo(&format!("{s:?}"))))
}

pub fn init(args: InitArgs) -> Result<()> {
    let demonstration = match &args.demonstration {
        Some(p) => Some(points::read_file(p, None).with_context(|| format!("--demonstration {}", p.display()))?),
        None => None,
    };
    let opts = InitOptions {
        robot: args.robot.clone(),
        home_q: args.home_q.clone(),
        home_x: args.home_x.clone(),
        demonstration,
        noise: args.noise,
        name: args.name.clone(),
        agb: args.agb,
        second_home: args.second_home.clone(),
    };
    let dir_of = |p: &PathBuf| p.parent().map(PathBuf::from).filter(|d| !d.as_os_str().is_empty());
    let dir = args.out.as_ref().and_then(dir_of).unwrap_or_else(|| PathBuf::from("."));
    let made = make(&opts, &dir)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.toml", made.name)));
    if out.exists() && !args.force {
        bail!(
            "{} exists; use --force to replace it, or --out for another file",
            out.display()
        );
    }
    write_atomic(&out, made.toml.as_bytes())?;
    if !args.quiet {
        println!("wrote {}", out.display());
        for line in &made.summary {
            println!("  {line}");
        }
        println!("  then: goalbabble run {}", out.display());
    }
    Ok(())
}
