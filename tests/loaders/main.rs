//! Loading models: the glTF loader, the OBJ, PLY and STL readers, bad input, meshes that used
//! to hang or be drawn wrong, vertex order and levels of detail (`--lod`).
//!
//! One test binary per area (docs/testing.md): each file below was a binary of its own.

#[path = "../common/mod.rs"]
mod common;

mod bad_input;
mod formats;
mod gltf_scene;
mod loader;
mod lod;
mod mesh_loading;
mod vertex_order;
