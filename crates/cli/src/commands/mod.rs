//! One module per subcommand; each has `Args` (clap) and `run`.

pub mod bed;
pub mod bench;
pub mod calibrate;
pub mod optimize;
pub mod predict;
pub mod simulate;
pub mod study;
pub mod sweep;
pub mod tools;
pub mod verify;

/// The version string recorded in every JSON output.
pub const SOILBIN_VERSION: &str = env!("CARGO_PKG_VERSION");
