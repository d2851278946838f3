//! The frame's plumbing on lavapipe: which passes and targets a frame has, the G-buffer,
//! the pass layouts and register/column tiling, tiles and supersampling, the pixel probe,
//! determinism, and the validated renderers' turns.
//!
//! One test binary per area (docs/testing.md): each file below was a binary of its own.

#[path = "../common/mod.rs"]
mod common;

mod background;
mod column_strips;
mod determinism;
mod floor;
mod frame_graph;
mod frame_memory;
mod framing;
mod gbuffer_orientation;
mod gbuffer_sphere;
mod hostile_params;
mod pass_layouts;
mod pass_plan;
mod pixel_probe;
mod supersample;
mod tiles;
mod tiling;
mod validated_renderers;
mod vulkan_1_2;
