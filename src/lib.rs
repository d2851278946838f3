//! gbshade: Geometry-based Shading (Al-Rousan, Sunar, Kolivand 2017) on Vulkan.
//!
//! Load a scene (`scene::load_model`), open a `Renderer`, `upload` the mesh and `render`
//! it with `RenderParams`. The frame itself, pass by pass, is in `frame.rs`, and each
//! technique's passes in `techniques/`.
//! `examples/embed.rs` does all of it, and reads back the float buffers and timings.
#![warn(missing_docs)]

pub mod accuracy;
pub mod bench;
pub mod checks;
pub mod error;
pub mod flip;
pub mod frame;
pub mod gpu;
pub mod image_diff;
pub mod lod_check;
pub mod montage;
pub mod output;
pub mod params;
pub mod passes;
pub mod pixel_probe;
pub mod reference;
mod renderer;
pub mod scene;
pub mod shader_constants;
pub mod srgb;
pub mod stats;
pub mod supersample;
pub mod targets;
pub mod techniques;
pub mod tiles;
pub use gpu::trace;

pub use error::{Error, Result};
pub use gpu::{GpuOptions, TimingReport};
pub use params::RenderParams;
pub use renderer::{RenderOutput, Renderer, RunOptions, Variants};
pub use tiles::TileTimes;
