//! Checks on the repository itself that need no device: the library's module graph and how
//! the build finds shaderc.
//!
//! One test binary per area (docs/testing.md): each file below was a binary of its own.

mod build_fallback;
mod module_graph;
