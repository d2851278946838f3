//! What the tests, the benches and the CPU comparisons ask of the GPU outside a frame, or
//! of a frame's passes one at a time: the Poisson solver on host data, the floor, each
//! pass alone, the shader probe.

use super::{Renderer, RunOptions};
use crate::error::Result;
use crate::frame::{self, FrameInputs};
use crate::gpu::recorder::Recorder;
use crate::params::{Planned, RenderParams};
use crate::passes::GpuMesh;
use ash::vk;

impl Renderer {
    /// Solves a screened Poisson problem given as host data on the GPU, outside a frame
    /// (passes/poisson.rs `solve`): for the tests and the CPU comparison.
    pub fn solve_poisson(
        &mut self,
        width: u32,
        height: u32,
        divergence: &[[f32; 4]],
        anchor: &[[f32; 4]],
        settings: crate::passes::poisson::Settings,
    ) -> Result<crate::passes::poisson::Solution> {
        let extent = vk::Extent2D { width, height };
        crate::passes::poisson::solve(
            &self.gpu,
            &mut self.slot.timer,
            &self.passes.poisson,
            extent,
            divergence,
            anchor,
            settings,
        )
    }

    /// The floor at `width` x `height` (passes/floor.rs): the fastest read-write RGBA32F
    /// compute pass over the image, over `frames` submissions after `warmup`.
    pub fn measure_floor(
        &mut self,
        width: u32,
        height: u32,
        frames: u32,
        warmup: u32,
    ) -> Result<crate::passes::floor::Floor> {
        crate::passes::floor::measure(&self.gpu, &mut self.slot.timer, vk::Extent2D { width, height }, frames, warmup)
    }

    /// Each pass of the frame `params` gives, recorded and timed by itself on the inputs a
    /// full frame left (Recorder::isolating): `run.warmup` unmeasured then `run.frames`
    /// measured submissions per pass. Names as the frame's timing scopes.
    pub fn render_passes_alone(
        &mut self,
        mesh: &GpuMesh,
        params: &RenderParams,
        run: &RunOptions,
    ) -> Result<Vec<(String, crate::gpu::Stats)>> {
        let planned = Planned::new(params, false)?;
        let one = RunOptions { warmup: 0, frames: 1, read_buffers: false, stats: false };
        let full = self.render_planned(mesh, &planned, &one)?;
        let names: Vec<&'static str> =
            full.timings.passes.iter().filter_map(|(n, _)| self.passes.scope_name(n)).collect();
        let targets = self.slot.targets.as_ref().expect("render made the targets");
        let (plan, style) = (planned.plan(), planned.inner.style.style);
        let shading = frame::prepare(&mut self.passes, &self.gpu, &plan, style, planned.inner.technique)?;
        let inputs = FrameInputs {
            mesh,
            globals: self.slot.globals,
            plan,
            read_buffers: false,
            read_linear_color: targets.needs.read_linear_color,
            shading,
            present: None,
            panel: None,
            probe: None,
            readback: true,
            gradient_anchor: planned.inner.gradient.anchor,
        };
        let mut out = Vec::new();
        for name in names {
            let cmd = self.slot.commands.begin()?;
            let mut rec = Recorder::isolating(&self.gpu, cmd, &mut self.slot.timer, name);
            frame::record(&mut rec, &self.passes, targets, &inputs)?;
            rec.finish();
            self.slot.commands.end()?;
            let mut ms = Vec::new();
            for i in 0..run.warmup + run.frames.max(1) {
                self.slot.commands.submit_and_wait("a pass alone")?;
                if i >= run.warmup {
                    let times = self.slot.timer.read()?;
                    ms.extend(times.passes.iter().filter(|p| p.name == name).map(|p| p.ms));
                }
            }
            out.push((name.to_string(), crate::gpu::Stats::of(&ms)));
        }
        Ok(out)
    }

    /// Evaluates a shading function on the GPU (for tests of the GLSL itself).
    pub fn probe(&self, function: crate::passes::probe::ProbeFunction, inputs: &[[f32; 4]]) -> Result<Vec<[f32; 4]>> {
        crate::passes::probe::evaluate(&self.gpu, function, inputs)
    }
}
