//! The two measurements the frame side provides for each cell: the floor
//! (Renderer::measure_floor) and each pass alone (Renderer::render_passes_alone).
//!
//! EXTENSION POINT 1, the floor: a fullscreen compute pass that reads one image of the
//! G-buffer's size and format (RGBA32F, `width` x `height`) and writes another, timed like
//! the frame's passes (`warmup` unmeasured dispatches, then `frames` measured, the median
//! and p5/p95 of its end-to-end GPU time). Each pass is then also reported as a multiple
//! of it (`PassRecord::x_floor`), which says how far a pass is from the cost of touching
//! every pixel once, on whatever device runs it. Expected on the frame side:
//!
//! ```ignore
//! impl Renderer {
//!     /// One fullscreen read-modify-write compute pass over a `width` x `height` RGBA32F
//!     /// image, alone in its command buffer, between timestamps.
//!     pub fn measure_floor(&mut self, width: u32, height: u32, run: &RunOptions) -> Result<TimingReport>;
//! }
//! ```
//!
//! EXTENSION POINT 2, each pass alone: each pass of the frame that `params` gives,
//! recorded in a command buffer by itself (its inputs left by a full frame rendered
//! first), timed the same way, so that a pass's time inside the frame can be compared with
//! its time without the passes around it (barriers, cache state, lavapipe's late begin
//! timestamps). Expected on the frame side, the names being those of the frame's scopes:
//!
//! ```ignore
//! impl Renderer {
//!     pub fn render_passes_alone(&mut self, mesh: &GpuMesh, params: &RenderParams, run: &RunOptions)
//!         -> Result<Vec<(String, Stats)>>;
//! }
//! ```

use super::Spread;
use crate::error::Result;
use crate::params::RenderParams;
use crate::passes::GpuMesh;
use crate::renderer::{Renderer, RunOptions};

/// The floor of one cell (see the module's EXTENSION POINT 1): the fastest of the shapes
/// passes/floor.rs tries.
pub fn floor(renderer: &mut Renderer, width: u32, height: u32, run: &RunOptions) -> Result<Option<Spread>> {
    let floor = renderer.measure_floor(width, height, run.frames, run.warmup)?;
    let s = floor.ms;
    Ok(Some(Spread::from(s)))
}

/// Each pass timed alone (see the module's EXTENSION POINT 2).
pub fn passes_alone(
    renderer: &mut Renderer,
    mesh: &GpuMesh,
    params: &RenderParams,
    run: &RunOptions,
) -> Result<Option<Vec<(String, Spread)>>> {
    let alone = renderer.render_passes_alone(mesh, params, run)?;
    Ok(Some(alone.into_iter().map(|(n, s)| (n, Spread::from(s))).collect()))
}
