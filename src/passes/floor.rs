//! The floor (glsl/floor.comp): the cheapest full-image compute pass, an RGBA32F read and
//! an RGBA32F write per pixel at the frame's size. The bench measures it in the same run
//! as the frame and reports every pass as a multiple of it. Several workgroup shapes and
//! pixels-per-invocation are tried; the fastest is the floor.

use crate::error::Result;
use crate::gpu::commands::Commands;
use crate::gpu::recorder::{Recorder, Slot};
use crate::gpu::timing::{FrameTimes, Stats};
use crate::gpu::{descriptors, pipeline, shaders, sync, Gpu, GpuTimer, Image, Owned};
use crate::passes::gbuffer::NORMAL_DEPTH_FORMAT;
use ash::vk;
use std::sync::Arc;

/// A workgroup of `local.0 x local.1` invocations, each handling `pixels` along a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Shape {
    /// The workgroup size in invocations, x and y.
    pub local: (u32, u32),
    /// Pixels each invocation handles along a row.
    pub pixels: u32,
}

/// The shapes tried: square and row workgroups, 1 to 64 pixels per invocation.
pub const SHAPES: &[Shape] = &[
    Shape { local: (8, 8), pixels: 1 },
    Shape { local: (8, 8), pixels: 4 },
    Shape { local: (8, 8), pixels: 16 },
    Shape { local: (8, 8), pixels: 64 },
    Shape { local: (16, 16), pixels: 4 },
    Shape { local: (64, 1), pixels: 4 },
    Shape { local: (64, 1), pixels: 16 },
    Shape { local: (32, 2), pixels: 8 },
];

/// The floor at one size: the fastest shape's GPU time, and every shape's median.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Floor {
    /// The fastest shape.
    pub shape: Shape,
    /// The fastest shape's GPU time, milliseconds.
    pub ms: Stats,
    /// Every shape tried, with its median GPU milliseconds.
    pub tried: Vec<(Shape, f64)>,
}

const SLOTS: [Slot; 2] = [Slot::read("source"), Slot::write("destination")];

/// Measures the floor at `extent`: for each shape, `warmup` then `frames` submissions of
/// one dispatch, timed like a pass.
pub fn measure(gpu: &Arc<Gpu>, timer: &mut GpuTimer, extent: vk::Extent2D, frames: u32, warmup: u32) -> Result<Floor> {
    use vk::ImageUsageFlags as U;
    let make = |name| Image::new_2d(gpu, name, extent, NORMAL_DEPTH_FORMAT, U::STORAGE, vk::ImageAspectFlags::COLOR);
    let (source, destination) = (make("floor.source")?, make("floor.destination")?);
    let images = descriptors::push_layout(gpu, "floor.images", 2, vk::ShaderStageFlags::COMPUTE)?;
    let layout = descriptors::pipeline_layout(gpu, "floor.layout", &[images.raw()], 0)?;
    let commands = Commands::new(gpu, "floor")?;
    let mut tried = Vec::new();
    let mut best: Option<(Shape, Stats)> = None;
    for &shape in SHAPES {
        let pipeline = pipeline::compute_specialized(
            gpu,
            "floor.pipeline",
            &layout,
            shaders::FLOOR_COMP,
            &[shape.local.0, shape.local.1, shape.pixels],
        )?;
        let cmd = commands.begin()?;
        let mut rec = Recorder::new(gpu, cmd, timer);
        rec.discard(&[(&source, sync::STORAGE), (&destination, sync::STORAGE)]);
        rec.to(&[(&source, sync::COMPUTE_READ), (&destination, sync::COMPUTE_WRITE)]);
        // A pass is timed from the previous scope's end timestamp (gpu/timing.rs), since
        // lavapipe writes a dispatch's begin timestamp late. The floor follows the same
        // dispatch and a barrier, as a frame's passes follow theirs: after an empty scope
        // instead, lavapipe wrote that scope's end timestamp late in some runs, and the
        // floor came out at 0.2 ms where a read and write of the image takes 4 to 10.
        let bound = [(SLOTS[0], &source, sync::COMPUTE_READ), (SLOTS[1], &destination, sync::COMPUTE_WRITE)];
        dispatch(&mut rec, "start", &bound, &layout, &pipeline, shape, extent)?;
        rec.to(&[(&destination, sync::COMPUTE_WRITE)]);
        dispatch(&mut rec, "floor", &bound, &layout, &pipeline, shape, extent)?;
        rec.finish();
        commands.end()?;
        let mut measured: Vec<FrameTimes> = Vec::new();
        for i in 0..warmup + frames.max(1) {
            commands.submit_and_wait("the floor pass")?;
            if i >= warmup {
                measured.push(timer.read()?);
            }
        }
        let floor_ms: Vec<f64> =
            measured.iter().flat_map(|f| f.passes.iter().filter(|p| p.name == "floor")).map(|p| p.ms).collect();
        let stats = Stats::of(&floor_ms);
        tried.push((shape, stats.median));
        if best.as_ref().is_none_or(|(_, b)| stats.median < b.median) {
            best = Some((shape, stats));
        }
    }
    let (shape, ms) = best.expect("at least one shape");
    Ok(Floor { shape, ms, tried })
}

fn dispatch(
    rec: &mut Recorder,
    name: &'static str,
    bound: &[(Slot, &Image, sync::Use); 2],
    layout: &Owned<vk::PipelineLayout>,
    pipeline: &Owned<vk::Pipeline>,
    shape: Shape,
    extent: vk::Extent2D,
) -> Result<()> {
    let gpu = rec.gpu;
    rec.pass(name, "compute", bound, |cmd| {
        let point = vk::PipelineBindPoint::COMPUTE;
        unsafe { gpu.device.cmd_bind_pipeline(cmd, point, pipeline.raw()) };
        descriptors::push_images(gpu, cmd, point, layout, 0, &[bound[0].1, bound[1].1]);
        let groups_x = extent.width.div_ceil(shape.local.0 * shape.pixels);
        let groups_y = extent.height.div_ceil(shape.local.1);
        unsafe { gpu.device.cmd_dispatch(cmd, groups_x, groups_y, 1) };
    })
    .map(drop)
}
