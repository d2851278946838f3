//! One module per pass: its pipeline, its descriptor layout and its `record`; `Passes`
//! (set.rs) holds them all. The order in which they run, and the barriers between them,
//! are in `frame.rs` and the technique modules (src/techniques/).

pub mod blur;
pub mod compute;
pub mod contract;
pub mod curvature;
pub mod exaggerated;
pub mod floor;
pub mod gbuffer;
pub mod globals;
pub mod gradient;
pub mod poisson;
pub mod probe;
mod set;
pub mod shade;
pub mod unsharp;

pub use compute::ComputePass;
pub use gbuffer::{GBufferPass, GpuMesh};
pub use globals::FrameUniforms;
pub use set::Passes;
pub use shade::ShadePass;
