//! The GPU Poisson solver: the screened Poisson equation of src/reference/poisson.rs (its
//! discretization, boundary condition and anchor are described there) solved on the
//! foreground pixels by multigrid V-cycles in compute passes (glsl/poisson_*.comp).
//!
//! Its input is two RGBA32F images of the frame's size: `divergence` (rgb: the divergence
//! of the guiding gradient field, a: 1 on the foreground, 0 on the background) and
//! `anchor` (rgb: the image I0 the anchor term pulls toward). Its output is the level-0
//! solution (rgb), which `Solver::record` returns.
//!
//! Timing: a V-cycle is about ten dispatches per level (eleven levels at 1024 x 768), too
//! many for a timestamp pair each, so the solver has one timing scope for its set-up (the
//! finest level's coefficients and right-hand side, every coarser level's coefficients,
//! and the starting residual) and one per V-cycle (`CYCLE_SCOPES`), each ending with the
//! residual norm of the finest level after it. The residual norms land in a small image
//! (a band of texels per cycle, one texel per RESIDUAL_BLOCK^2 pixels) that
//! `record_readback` copies to the host and `residuals` adds up.

use super::contract;
use crate::error::{Error, Result};
use crate::gpu::commands::copy_image_to_buffer;
use crate::gpu::recorder::{Access, Recorder, Slot};
use crate::gpu::shaders::{self, Spirv};
use crate::gpu::sync::{self, Use};
use crate::gpu::{descriptors, pipeline, Buffer, Gpu, Image, MemoryLocation, Owned};
use crate::passes::gbuffer::NORMAL_DEPTH_FORMAT;
use crate::reference::poisson::{level_sizes, COARSEST_SWEEPS, POST_SWEEPS, PRE_SWEEPS};
use crate::shader_constants::RESIDUAL_BLOCK;
use ash::vk;
use std::sync::Arc;

pub use crate::reference::poisson::MAX_CYCLES;

/// The timing scope of the set-up.
pub const SETUP_SCOPE: &str = "poisson_setup";

/// The timing scope of each V-cycle, in order.
pub const CYCLE_SCOPES: [&str; MAX_CYCLES as usize] = [
    "poisson_v1",
    "poisson_v2",
    "poisson_v3",
    "poisson_v4",
    "poisson_v5",
    "poisson_v6",
    "poisson_v7",
    "poisson_v8",
    "poisson_v9",
    "poisson_v10",
    "poisson_v11",
    "poisson_v12",
    "poisson_v13",
    "poisson_v14",
    "poisson_v15",
    "poisson_v16",
];

/// The workgroup of every poisson_*.comp (glsl/include/poisson.glsl): one pixel an
/// invocation.
const LOCAL: u32 = 8;
/// Push-constant bytes (the largest block: setup's two floats).
const PUSH_BYTES: u32 = 8;

/// What a solve is asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The anchor weight eps (> 0).
    pub eps: f32,
    /// V-cycles, 1..=MAX_CYCLES.
    pub cycles: u32,
    /// Start from the anchor image (else from zero).
    pub start_at_anchor: bool,
}

/// One compute kernel of the solver: its shader's pipeline and declared slots.
struct Kernel {
    name: &'static str,
    slots: &'static [Slot],
    pipeline: Owned<vk::Pipeline>,
}

/// The solver's pipelines (independent of the image size).
pub struct Solver {
    setup: Kernel,
    coarsen: Kernel,
    smooth: Kernel,
    restrict: Kernel,
    prolong: Kernel,
    residual: Kernel,
    layout: Owned<vk::PipelineLayout>,
    _images: Owned<vk::DescriptorSetLayout>,
}

const SETUP_SLOTS: &[Slot] =
    &[Slot::read("divergence"), Slot::read("anchor"), Slot::write("coef"), Slot::write("rhs"), Slot::write("solution")];
const COARSEN_SLOTS: &[Slot] = &[Slot::read("fine_coef"), Slot::write("coarse_coef")];
const SMOOTH_SLOTS: &[Slot] =
    &[Slot::read("coef"), Slot::read("rhs"), Slot::read("source"), Slot::write("destination")];
const RESTRICT_SLOTS: &[Slot] = &[
    Slot::read("fine_coef"),
    Slot::read("fine_rhs"),
    Slot::read("fine_solution"),
    Slot::write("coarse_rhs"),
    Slot::write("coarse_solution"),
];
const PROLONG_SLOTS: &[Slot] = &[
    Slot::read("coarse_coef"),
    Slot::read("coarse_solution"),
    Slot::read("fine_coef"),
    Slot::read("source"),
    Slot::write("destination"),
];
const RESIDUAL_SLOTS: &[Slot] = &[Slot::read("coef"), Slot::read("rhs"), Slot::read("solution"), Slot::write("sums")];

impl Solver {
    /// Every kernel, each checked against its shader's reflection (passes/contract.rs).
    pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<Solver> {
        let images = descriptors::push_layout(gpu, "poisson.images", 5, vk::ShaderStageFlags::COMPUTE)?;
        let layout = descriptors::pipeline_layout(gpu, "poisson.layout", &[globals.raw(), images.raw()], PUSH_BYTES)?;
        let kernel = |name: &'static str, shader: Spirv, slots: &'static [Slot]| -> Result<Kernel> {
            contract::check(name, shader, slots, Some([LOCAL, LOCAL, 1]))?;
            let pipeline = pipeline::compute(gpu, &format!("{name}.pipeline"), &layout, shader)?;
            Ok(Kernel { name, slots, pipeline })
        };
        Ok(Solver {
            setup: kernel("poisson_setup", shaders::POISSON_SETUP_COMP, SETUP_SLOTS)?,
            coarsen: kernel("poisson_coarsen", shaders::POISSON_COARSEN_COMP, COARSEN_SLOTS)?,
            smooth: kernel("poisson_smooth", shaders::POISSON_SMOOTH_COMP, SMOOTH_SLOTS)?,
            restrict: kernel("poisson_restrict", shaders::POISSON_RESTRICT_COMP, RESTRICT_SLOTS)?,
            prolong: kernel("poisson_prolong", shaders::POISSON_PROLONG_COMP, PROLONG_SLOTS)?,
            residual: kernel("poisson_residual", shaders::POISSON_RESIDUAL_COMP, RESIDUAL_SLOTS)?,
            layout,
            _images: images,
        })
    }

    /// The timing scopes a solve of `cycles` V-cycles records, in order.
    pub fn scopes(cycles: u32) -> impl Iterator<Item = &'static str> {
        std::iter::once(SETUP_SCOPE).chain(CYCLE_SCOPES.into_iter().take(cycles as usize))
    }

    /// Records the solve of the problem `divergence` and `anchor` (RGBA32F, already moved
    /// to COMPUTE_READ) describe, into `levels`, with `settings`: the set-up scope, then one
    /// scope per V-cycle. Returns the image holding the solution (level 0, COMPUTE_WRITE).
    pub fn record<'t>(
        &self,
        rec: &mut Recorder,
        divergence: &Image,
        anchor: &Image,
        levels: &'t Levels,
        settings: Settings,
    ) -> Result<&'t Image> {
        if settings.cycles > levels.cycles || settings.cycles > MAX_CYCLES {
            return Err(Error::Device(format!(
                "poisson: {} cycles asked of levels allocated for {}",
                settings.cycles, levels.cycles
            )));
        }
        let gpu = rec.gpu;
        let ls = &levels.levels;
        let last = ls.len() - 1;
        // Which of each level's two solution images holds its current value.
        let mut current = vec![0usize; ls.len()];
        // The levels hold nothing from an earlier frame (every level is written before it
        // is read); in GENERAL for the storage accesses.
        let mut all: Vec<(&Image, Use)> = ls
            .iter()
            .flat_map(|l| [&l.coef, &l.rhs, &l.solution[0], &l.solution[1]])
            .map(|i| (i, sync::STORAGE))
            .collect();
        all.push((&levels.sums, sync::STORAGE));
        rec.discard(&all);

        // The set-up: every image the solve writes, from its first write.
        let mut writes: Vec<&Image> = ls.iter().map(|l| &l.coef).collect();
        writes.extend([&ls[0].rhs, &ls[0].solution[0], &levels.sums]);
        let moves: Vec<(&Image, Use)> = writes.iter().map(|&i| (i, sync::COMPUTE_WRITE)).collect();
        rec.to(&moves);
        let mut bound = vec![(Slot::read("divergence"), divergence, sync::COMPUTE_READ)];
        bound.push((Slot::read("anchor"), anchor, sync::COMPUTE_READ));
        bound.extend(writes.iter().map(|&i| (Slot::write("level"), i, sync::COMPUTE_WRITE)));
        rec.pass(SETUP_SCOPE, "compute", &bound, |cmd| {
            let push = [settings.eps, if settings.start_at_anchor { 1.0 } else { 0.0 }];
            let l0 = &ls[0];
            let images = [divergence, anchor, &l0.coef, &l0.rhs, &l0.solution[0]];
            self.dispatch(gpu, cmd, &self.setup, &images, bytemuck::bytes_of(&push), l0.extent);
            for pair in ls.windows(2) {
                self.dispatch(gpu, cmd, &self.coarsen, &[&pair[0].coef, &pair[1].coef], &[], pair[1].extent);
            }
            self.residual_norm(gpu, cmd, levels, &current, 0);
        })?;

        for cycle in 0..settings.cycles {
            let mut bound: Vec<(Slot, &Image, Use)> = Vec::new();
            for (i, l) in ls.iter().enumerate() {
                bound.push((Slot::read("coef"), &l.coef, sync::COMPUTE_READ));
                let rhs = if i == 0 {
                    (Slot::read("rhs"), sync::COMPUTE_READ)
                } else {
                    (Slot::write("rhs"), sync::COMPUTE_WRITE)
                };
                bound.push((rhs.0, &l.rhs, rhs.1));
                bound.extend(l.solution.iter().map(|s| (Slot::write("solution"), s, sync::COMPUTE_WRITE)));
            }
            bound.push((Slot::write("sums"), &levels.sums, sync::COMPUTE_WRITE));
            rec.to(&bound.iter().map(|&(_, i, u)| (i, u)).collect::<Vec<_>>());
            rec.pass(CYCLE_SCOPES[cycle as usize], "compute", &bound, |cmd| {
                self.v_cycle(gpu, cmd, ls, &mut current, 0, last);
                self.residual_norm(gpu, cmd, levels, &current, cycle + 1);
            })?;
        }
        Ok(&ls[0].solution[current[0]])
    }

    /// Records one V-cycle from level `l` down (the order of reference::poisson::v_cycle).
    fn v_cycle(&self, gpu: &Gpu, cmd: vk::CommandBuffer, ls: &[Level], current: &mut [usize], l: usize, last: usize) {
        if l == last {
            for _ in 0..COARSEST_SWEEPS {
                self.sweep(gpu, cmd, &ls[l], &mut current[l]);
            }
            return;
        }
        for _ in 0..PRE_SWEEPS {
            self.sweep(gpu, cmd, &ls[l], &mut current[l]);
        }
        let (fine, coarse) = (&ls[l], &ls[l + 1]);
        let images = [&fine.coef, &fine.rhs, &fine.solution[current[l]], &coarse.rhs, &coarse.solution[0]];
        self.dispatch(gpu, cmd, &self.restrict, &images, &[], coarse.extent);
        current[l + 1] = 0;
        self.v_cycle(gpu, cmd, ls, current, l + 1, last);
        let (from, to) = (current[l], 1 - current[l]);
        let images =
            [&coarse.coef, &coarse.solution[current[l + 1]], &fine.coef, &fine.solution[from], &fine.solution[to]];
        self.dispatch(gpu, cmd, &self.prolong, &images, &[], fine.extent);
        current[l] = to;
        for _ in 0..POST_SWEEPS {
            self.sweep(gpu, cmd, &ls[l], &mut current[l]);
        }
    }

    /// One red-black Gauss-Seidel sweep of `level`: the even pixels, then the odd ones,
    /// each half from the current solution image into the other.
    fn sweep(&self, gpu: &Gpu, cmd: vk::CommandBuffer, level: &Level, current: &mut usize) {
        for parity in [0i32, 1] {
            let images = [&level.coef, &level.rhs, &level.solution[*current], &level.solution[1 - *current]];
            self.dispatch(gpu, cmd, &self.smooth, &images, bytemuck::bytes_of(&parity), level.extent);
            *current = 1 - *current;
        }
    }

    /// The finest level's residual norm into band `band` of the sums.
    fn residual_norm(&self, gpu: &Gpu, cmd: vk::CommandBuffer, levels: &Levels, current: &[usize], band: u32) {
        let l0 = &levels.levels[0];
        let blocks = levels.blocks();
        let first_row = (band * blocks.height) as i32;
        let images = [&l0.coef, &l0.rhs, &l0.solution[current[0]], &levels.sums];
        self.dispatch(gpu, cmd, &self.residual, &images, bytemuck::bytes_of(&first_row), blocks);
    }

    /// One dispatch of `kernel` over `extent` (one invocation a pixel), its images moved
    /// to their uses first (the barriers between the solver's dispatches).
    fn dispatch(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        kernel: &Kernel,
        images: &[&Image],
        push: &[u8],
        extent: vk::Extent2D,
    ) {
        assert_eq!(images.len(), kernel.slots.len(), "{}: one image per slot", kernel.name);
        let uses: Vec<(&Image, Use)> = kernel
            .slots
            .iter()
            .zip(images)
            .map(|(slot, &i)| (i, if slot.access == Access::Read { sync::COMPUTE_READ } else { sync::COMPUTE_WRITE }))
            .collect();
        sync::to(gpu, cmd, &uses, &[]);
        let point = vk::PipelineBindPoint::COMPUTE;
        unsafe {
            gpu.device.cmd_bind_pipeline(cmd, point, kernel.pipeline.raw());
            if !push.is_empty() {
                gpu.device.cmd_push_constants(cmd, self.layout.raw(), vk::ShaderStageFlags::ALL, 0, push);
            }
        }
        descriptors::push_images(gpu, cmd, point, &self.layout, 1, images);
        unsafe { gpu.device.cmd_dispatch(cmd, extent.width.div_ceil(LOCAL), extent.height.div_ceil(LOCAL), 1) };
    }
}

/// One level's images.
pub struct Level {
    /// Its size.
    pub extent: vk::Extent2D,
    /// (cx, cy, a, fg): the links right and down, the anchor weight, an unknown or not.
    pub coef: Image,
    /// The right-hand side (rgb).
    pub rhs: Image,
    /// The solution (rgb), in two images: each half-sweep reads one and writes the other.
    pub solution: [Image; 2],
}

/// Every level's images for one image size, and the residual norms' image and readback.
pub struct Levels {
    /// Finest first, down to 1 x 1.
    pub levels: Vec<Level>,
    /// One band of `blocks()` texels per residual norm: (sum of r^2, unknowns).
    pub sums: Image,
    /// The sums' host-visible copy.
    pub readback: Buffer,
    /// The cycles the sums have room for.
    pub cycles: u32,
}

/// The solver's images' format: RGBA32F, like the frame's float targets.
pub const FORMAT: vk::Format = NORMAL_DEPTH_FORMAT;

impl Levels {
    /// Allocates the levels of a `extent` solve of up to `cycles` V-cycles.
    pub fn new(gpu: &Arc<Gpu>, extent: vk::Extent2D, cycles: u32) -> Result<Levels> {
        use vk::ImageUsageFlags as U;
        let make = |name: String, e: vk::Extent2D| {
            Image::new_2d(gpu, &name, e, FORMAT, U::STORAGE | U::TRANSFER_SRC, vk::ImageAspectFlags::COLOR)
        };
        let levels = level_sizes(extent.width as usize, extent.height as usize)
            .into_iter()
            .enumerate()
            .map(|(i, (w, h))| {
                let e = vk::Extent2D { width: w as u32, height: h as u32 };
                Ok(Level {
                    extent: e,
                    coef: make(format!("poisson_coef_{i}"), e)?,
                    rhs: make(format!("poisson_rhs_{i}"), e)?,
                    solution: [make(format!("poisson_u{i}_a"), e)?, make(format!("poisson_u{i}_b"), e)?],
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let blocks = blocks_of(extent);
        let sums_extent = vk::Extent2D { width: blocks.width, height: blocks.height * (cycles + 1) };
        let sums = make("poisson_residuals".into(), sums_extent)?;
        let bytes = sums_extent.width as u64 * sums_extent.height as u64 * 16;
        let readback = Buffer::new(
            gpu,
            "poisson_residuals.readback",
            bytes,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Levels { levels, sums, readback, cycles })
    }

    /// The residual sums' blocks of one band.
    fn blocks(&self) -> vk::Extent2D {
        blocks_of(self.levels[0].extent)
    }

    /// Bytes of device memory the levels take at `extent` (for the memory estimate): four
    /// RGBA32F images a level, the sums and their readback.
    pub fn bytes(extent: vk::Extent2D, cycles: u32) -> u64 {
        let texels: u64 =
            level_sizes(extent.width as usize, extent.height as usize).iter().map(|&(w, h)| (w * h) as u64).sum();
        let b = blocks_of(extent);
        4 * 16 * texels + 2 * 16 * (b.width * b.height * (cycles + 1)) as u64
    }

    /// Records the copy of the residual sums to the host (untimed, like the readback).
    pub fn record_readback(&self, rec: &mut Recorder) {
        rec.to(&[(&self.sums, sync::TRANSFER_READ)]);
        sync::forget(&self.readback); // the host read the previous copy before this submission
        rec.buffers_to(&[(&self.readback, sync::TRANSFER_WRITE)]);
        let bound = [(Slot::read("sums"), &self.sums, sync::TRANSFER_READ)];
        let gpu = rec.gpu;
        rec.untimed("poisson_residuals", "copy", &bound, |cmd| {
            copy_image_to_buffer(gpu, cmd, &self.sums, &self.readback)
        });
        rec.buffers_to(&[(&self.readback, sync::HOST_READ)]);
    }

    /// The RMS residual over the foreground (and over rgb) before the first cycle and after
    /// each of `cycles`, from the readback (after the submission's fence).
    pub fn residuals(&self, cycles: u32) -> Result<Vec<f64>> {
        self.readback.invalidate()?;
        let texels: &[[f32; 4]] = bytemuck::cast_slice(self.readback.mapped());
        let b = self.blocks();
        let band = (b.width * b.height) as usize;
        Ok((0..=cycles as usize)
            .map(|k| {
                let (squares, count) = texels[k * band..(k + 1) * band]
                    .iter()
                    .fold((0.0f64, 0.0f64), |(s, n), t| (s + t[0] as f64, n + t[1] as f64));
                (squares / (3.0 * count.max(1.0))).sqrt()
            })
            .collect())
    }
}

fn blocks_of(extent: vk::Extent2D) -> vk::Extent2D {
    vk::Extent2D { width: extent.width.div_ceil(RESIDUAL_BLOCK), height: extent.height.div_ceil(RESIDUAL_BLOCK) }
}

/// A solve of host data (`solve`): the solution and its residuals and times.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The solution, RGBA (rgb solved; a as the start left it), row by row.
    pub texels: Vec<[f32; 4]>,
    /// RMS residual before the first cycle, then after each.
    pub residuals: Vec<f64>,
    /// The set-up's and each cycle's GPU times.
    pub times: crate::gpu::timing::FrameTimes,
}

/// Solves the problem given as host data (`divergence` and `anchor`, RGBA per pixel, row by
/// row, `extent` in size) alone, outside a frame: for the tests and the CPU comparison.
pub fn solve(
    gpu: &Arc<Gpu>,
    timer: &mut crate::gpu::GpuTimer,
    solver: &Solver,
    extent: vk::Extent2D,
    divergence: &[[f32; 4]],
    anchor: &[[f32; 4]],
    settings: Settings,
) -> Result<Solution> {
    use vk::ImageUsageFlags as U;
    let pixels = (extent.width * extent.height) as usize;
    if divergence.len() != pixels || anchor.len() != pixels || settings.cycles == 0 {
        return Err(Error::Device(format!(
            "poisson::solve: {pixels} pixels, {} and {} given",
            divergence.len(),
            anchor.len()
        )));
    }
    let input = |name: &str| {
        Image::new_2d(gpu, name, extent, FORMAT, U::STORAGE | U::TRANSFER_DST, vk::ImageAspectFlags::COLOR)
    };
    let (div_image, anchor_image) = (input("poisson_divergence")?, input("poisson_anchor")?);
    let levels = Levels::new(gpu, extent, settings.cycles)?;
    let bytes = (pixels * 16) as u64;
    let mut staging =
        Buffer::new(gpu, "poisson.staging", 2 * bytes, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
    staging.mapped_mut()[..bytes as usize].copy_from_slice(bytemuck::cast_slice(divergence));
    staging.mapped_mut()[bytes as usize..2 * bytes as usize].copy_from_slice(bytemuck::cast_slice(anchor));
    staging.flush()?;
    let out = Buffer::new(
        gpu,
        "poisson.solution.readback",
        bytes,
        vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuToCpu,
    )?;
    let commands = crate::gpu::Commands::new(gpu, "poisson")?;
    let cmd = commands.begin()?;
    let mut rec = Recorder::new(gpu, cmd, timer);
    // The images' copy destination use (sync::TRANSFER_WRITE is a buffer's).
    let copied = Use {
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_WRITE,
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
    };
    rec.discard(&[(&div_image, copied), (&anchor_image, copied)]);
    // Marked as written by the copies below, so the barrier after them waits for them.
    rec.to(&[(&div_image, copied), (&anchor_image, copied)]);
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let whole = vk::Extent3D { width: extent.width, height: extent.height, depth: 1 };
    for (offset, image) in [(0, &div_image), (bytes, &anchor_image)] {
        let region = vk::BufferImageCopy::default().buffer_offset(offset).image_subresource(layers).image_extent(whole);
        unsafe {
            gpu.device.cmd_copy_buffer_to_image(
                cmd,
                staging.raw,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            )
        };
    }
    rec.to(&[(&div_image, sync::COMPUTE_READ), (&anchor_image, sync::COMPUTE_READ)]);
    let solution = solver.record(&mut rec, &div_image, &anchor_image, &levels, settings)?;
    levels.record_readback(&mut rec);
    rec.to(&[(solution, sync::TRANSFER_READ)]);
    rec.buffers_to(&[(&out, sync::TRANSFER_WRITE)]);
    copy_image_to_buffer(gpu, cmd, solution, &out);
    rec.buffers_to(&[(&out, sync::HOST_READ)]);
    rec.finish();
    commands.end()?;
    commands.submit_and_wait("the Poisson solve")?;
    let times = timer.read()?;
    out.invalidate()?;
    let texels = bytemuck::cast_slice(out.mapped()).to_vec();
    Ok(Solution { texels, residuals: levels.residuals(settings.cycles)?, times })
}
