//! goalbabble's integration tests, linked into one binary (one link instead of one per file):
//! each file of `tests/` is a module here. The learning outcomes with margins are `#[ignore]`d
//! (the second tier: `cargo test -- --ignored`).

#[path = "../agb.rs"]
mod agb;
#[path = "../browser.rs"]
mod browser;
#[path = "../checkpoint.rs"]
mod checkpoint;
#[path = "../cli.rs"]
mod cli;
#[path = "../common/mod.rs"]
mod common;
#[path = "../efficient.rs"]
mod efficient;
#[path = "../embedding.rs"]
mod embedding;
#[path = "../hostile.rs"]
mod hostile;
#[path = "../layout.rs"]
mod layout;
#[path = "../learning.rs"]
mod learning;
#[path = "../memory.rs"]
mod memory;
#[path = "../mistakes.rs"]
mod mistakes;
#[path = "../new_arm.rs"]
mod new_arm;
#[path = "../plots.rs"]
mod plots;
#[path = "../readme.rs"]
mod readme;
#[path = "../remote.rs"]
mod remote;
#[path = "../replay.rs"]
mod replay;
#[path = "../robot.rs"]
mod robot;
#[path = "../selection.rs"]
mod selection;
#[path = "../urdf.rs"]
mod urdf;
#[path = "../urdf_real.rs"]
mod urdf_real;
