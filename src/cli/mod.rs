//! The binary's argument parsing and its subcommands.

pub mod accuracy;
pub mod args;
pub mod batch;
pub mod bench;
pub mod check;
pub mod check_report;
pub mod compare;
pub mod diff;
pub mod help;
pub mod progress;
pub mod render;
pub mod stdout;
pub mod suggest;
pub mod view;
