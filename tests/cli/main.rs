//! The gbshade binary as users and scripts run it: exit codes, options, outputs, tools, the
//! bench command, README's commands and the tools/ scripts. Each test spawns the binary.
//!
//! One test binary per area (docs/testing.md): each file below was a binary of its own.

#[path = "../common/mod.rs"]
mod common;

mod bench_cli;
mod cli;
mod cli_options;
mod cli_outputs;
mod cli_tools;
mod dump_camera;
mod image_checks;
mod outputs;
mod peer_opencv;
mod readme;
mod renderdoc;
mod table1_any_gpu;
