//! Frames of several variants recorded once each, into frame slots of their own, and
//! submitted alternately (what an interleaved measurement, bench::interleave, needs).

use super::{read_output, FrameSlot, FrameUse, RecordedFrame, RenderOutput, Renderer};
use crate::error::{Error, Result};
use crate::gpu::timing::FrameTimes;
use crate::gpu::{Buffer, Gpu};
use crate::params::{FramePlan, Planned, RenderParams};
use crate::passes::GpuMesh;
use crate::tiles;
use std::sync::Arc;

impl Renderer {
    /// Records each of `variants`' frames of `mesh` once, each into a frame slot of its own
    /// (targets, command buffer, timestamp queries, uniforms), so that they can then be
    /// submitted in any order, one frame at a time (`Variants::submit`): what an
    /// interleaved measurement (bench::interleave) alternates. Each variant renders in one
    /// piece; one that would need tiles is refused. With `stats`, every frame counts its
    /// passes' pipeline statistics (`RunOptions::stats`).
    pub fn prepare_variants<'m>(
        &mut self,
        mesh: &'m GpuMesh,
        variants: &[RenderParams],
        stats: bool,
    ) -> Result<Variants<'m>> {
        let each: Vec<(&GpuMesh, &RenderParams)> = variants.iter().map(|p| (mesh, p)).collect();
        self.prepare_variants_of(&each, stats)
    }

    /// `prepare_variants` with a mesh of each variant's own (a triangle-count sweep
    /// interleaves levels of detail).
    pub fn prepare_variants_of<'m>(
        &mut self,
        variants: &[(&'m GpuMesh, &RenderParams)],
        stats: bool,
    ) -> Result<Variants<'m>> {
        let mut prepared = Vec::with_capacity(variants.len());
        for (i, &(mesh, params)) in variants.iter().enumerate() {
            let mesh_bytes = mesh.vertices.size + mesh.indices.size;
            let planned = Planned::new(params, false)?;
            // Every slot's targets are held at once.
            let budget = self.gpu.largest_device_heap() / variants.len().max(1) as u64;
            if tiles::tile_for(&planned, mesh_bytes, budget)?.is_some() {
                return Err(Error::usage(format!(
                    "variant {}: an interleaved measurement renders each variant in one piece, and its {}x{} frame \
                     needs tiles (--tile, or too large for {} variants' targets in GPU memory)",
                    i + 1,
                    params.width,
                    params.height,
                    variants.len()
                )));
            }
            let mut slot = FrameSlot::new(&self.gpu, &self.globals_layout, &format!("variant{}", i + 1))?;
            std::mem::swap(&mut self.slot, &mut slot);
            let recorded = self.record_frame(mesh, &planned, FrameUse { readback: true, stats, ..FrameUse::default() });
            std::mem::swap(&mut self.slot, &mut slot);
            // The mesh's curvature this frame draws, kept for as long as the frame is: the
            // next variant may smooth it over another radius and replace it.
            let curvature = mesh.curvature.borrow().as_ref().map(|c| c.buffer.clone());
            prepared.push(PreparedVariant {
                slot,
                recorded: recorded?,
                supersample: params.supersample.max(1),
                _curvature: curvature,
            });
        }
        Ok(Variants { prepared, gpu: self.gpu.clone(), _meshes: variants.iter().map(|(m, _)| *m).collect() })
    }
}

/// Frames of one mesh, each recorded once into its own slot (Renderer::prepare_variants),
/// submitted one at a time in the order the caller picks. The meshes are borrowed for as
/// long as the recorded frames draw them.
pub struct Variants<'m> {
    prepared: Vec<PreparedVariant>,
    gpu: Arc<Gpu>,
    _meshes: Vec<&'m GpuMesh>,
}

struct PreparedVariant {
    slot: FrameSlot,
    recorded: RecordedFrame,
    supersample: u32,
    _curvature: Option<std::rc::Rc<Buffer>>,
}

impl Variants<'_> {
    /// How many variants there are.
    pub fn len(&self) -> usize {
        self.prepared.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.prepared.is_empty()
    }

    /// Which optional passes variant `i` runs.
    pub fn plan(&self, i: usize) -> FramePlan {
        self.prepared[i].recorded.plan
    }

    /// Submits one frame of variant `i` and waits for it: its GPU times and the CPU's wall
    /// milliseconds from just before the submit to the fence wait's return (as `render`'s
    /// `wall_ms`).
    pub fn submit(&mut self, i: usize) -> Result<(FrameTimes, f64)> {
        let slot = &mut self.prepared[i].slot;
        let submitted = std::time::Instant::now();
        slot.commands.submit_and_wait("an interleaved frame")?;
        let wall_ms = submitted.elapsed().as_secs_f64() * 1e3;
        let times = slot.timer.read()?;
        crate::gpu::trace::gpu_frame(&self.gpu, &times);
        Ok((times, wall_ms))
    }

    /// Variant `i`'s output once its last frame is done: the image that frame left, and
    /// `measured` and `wall_ms` (the caller's samples of it) as its times.
    pub fn output(&self, i: usize, measured: Vec<FrameTimes>, wall_ms: Vec<f64>) -> Result<RenderOutput> {
        let v = &self.prepared[i];
        let recorded =
            RecordedFrame { camera: v.recorded.camera, plan: v.recorded.plan, listing: v.recorded.listing.clone() };
        let targets = v.slot.targets.as_ref().expect("a prepared variant has its targets");
        read_output(targets, recorded, v.supersample, false, measured, wall_ms)
    }
}
