//! The binary's argument parsing and its subcommands beyond `render`.

pub mod args;
pub mod bench;
pub mod compare;
