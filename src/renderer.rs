//! The library's entry point: open a GPU, upload a mesh, render frames with given
//! parameters and get back the image, the G-buffer and per-pass GPU timings.

use crate::error::{Error, Result};
use crate::frame::{self, FrameInputs, FramePlan, Passes, Targets};
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::sync;
use crate::gpu::timing::FrameTimes;
use crate::gpu::{Buffer, Commands, Gpu, GpuOptions, GpuTimer, MemoryLocation, Owned, TimingReport};
use crate::params::RenderParams;
use crate::passes::gbuffer::{DEPTH_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{blur, curvature, gbuffer, FrameUniforms, GBufferPass, GpuMesh, ShadePass};
use crate::scene::{Camera, Mesh};
use ash::vk;
use std::sync::Arc;

/// How many frames to render for one `render` call.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    /// Frames rendered first and not measured.
    pub warmup: u32,
    /// Frames measured (at least 1); the image comes from the last one.
    pub frames: u32,
    /// Read the float buffers back too (G-buffer, n', curvature; for `--dump` and tests).
    pub read_buffers: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { warmup: 0, frames: 1, read_buffers: false }
    }
}

/// What one `render` call produced.
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    /// RGBA8, sRGB-encoded, rows top to bottom.
    pub color: Vec<u8>,
    /// RGBA32F G-buffer (view-space normal, linear depth; 0 = background), if requested.
    pub normal_depth: Option<Vec<f32>>,
    /// RGBA32F enhanced normals n' and depth (equal to the G-buffer when no enhancement
    /// ran), if requested.
    pub enhanced: Option<Vec<f32>>,
    /// RGBA32F blurred normals n_s and depth, if requested and the enhancement passes ran.
    pub blurred: Option<Vec<f32>>,
    /// RGBA32F (k, k_u, k_v, w) per pixel, if requested and the curvature pass ran.
    pub curvature: Option<Vec<f32>>,
    /// RGBA32F (u.x, u.y, 0, 0): the direction of k_u, when `curvature` is there.
    pub direction: Option<Vec<f32>>,
    pub camera: Camera,
    /// Which optional passes ran.
    pub plan: FramePlan,
    pub timings: TimingReport,
    /// Each measured frame's GPU times, in order: the samples `timings` summarizes.
    pub frame_times: Vec<FrameTimes>,
    /// Each measured frame's CPU wall milliseconds from just before its queue submit to
    /// the return of its fence wait (fence reset included, a few microseconds); its GPU
    /// frame time cannot be longer.
    pub wall_ms: Vec<f64>,
}

pub struct Renderer {
    // Field order is drop order: everything before `gpu`.
    targets: Option<Targets>,
    passes: Passes,
    timer: GpuTimer,
    commands: Commands,
    uniforms: Buffer,
    globals: vk::DescriptorSet,
    _globals_pool: Owned<vk::DescriptorPool>,
    _globals_layout: Owned<vk::DescriptorSetLayout>,
    gpu: Arc<Gpu>,
}

impl Renderer {
    pub fn new(options: &GpuOptions) -> Result<Renderer> {
        let gpu = Gpu::new(options)?;
        check_formats(&gpu)?;
        let globals_layout = descriptors::set_layout(
            &gpu,
            "globals",
            &[vk::DescriptorType::UNIFORM_BUFFER],
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE,
        )?;
        let passes = Passes {
            gbuffer: GBufferPass::new(&gpu, &globals_layout)?,
            blur_h: blur::horizontal(&gpu, &globals_layout)?,
            blur_v_enhance: blur::vertical_and_enhance(&gpu, &globals_layout)?,
            curvature: curvature::new(&gpu, &globals_layout)?,
            shade: ShadePass::new(&gpu, &globals_layout)?,
        };
        let uniforms = Buffer::new(
            &gpu,
            "frame_uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let pool = descriptors::pool(&gpu, "globals.descriptors", 1, 1)?;
        let globals = descriptors::allocate(&gpu, &pool, &globals_layout, "globals")?;
        descriptors::write(&gpu, globals, &[Resource::Uniform(&uniforms)]);
        Ok(Renderer {
            targets: None,
            passes,
            timer: GpuTimer::new(&gpu, 16)?,
            commands: Commands::new(&gpu, "frame")?,
            uniforms,
            globals,
            _globals_pool: pool,
            _globals_layout: globals_layout,
            gpu,
        })
    }

    pub fn device_name(&self) -> &str {
        &self.gpu.properties.name
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Evaluates a shading function on the GPU (for tests of the GLSL itself).
    pub fn probe(&self, function: crate::passes::probe::ProbeFunction, inputs: &[[f32; 4]]) -> Result<Vec<[f32; 4]>> {
        crate::passes::probe::evaluate(&self.gpu, function, inputs)
    }

    /// An error when the validation layer has reported anything (each message was printed
    /// as it came); Ok when it has not, or when validation is off.
    pub fn check_validation(&self) -> Result<()> {
        let messages = self.validation_messages();
        if messages.is_empty() {
            return Ok(());
        }
        Err(Error::Device(format!("{} validation message(s) reported (see above)", messages.len())))
    }

    /// Validation messages so far (empty when validation is off).
    pub fn validation_messages(&self) -> Vec<String> {
        self.gpu.validation_messages()
    }

    /// Fails, before anything is allocated, when `mesh` and the targets of a
    /// `width` x `height` frame would take more GPU memory than `limits` allows or than
    /// the device's largest device-local heap holds.
    pub fn check_memory(&self, mesh: &Mesh, width: u32, height: u32, limits: &crate::params::Limits) -> Result<()> {
        let mesh_bytes = mesh.positions.len() as u64 * gbuffer::VERTEX_STRIDE as u64 + mesh.indices.len() as u64 * 4;
        let needed = 2 * mesh_bytes + frame::Targets::bytes(width, height);
        let limit = limits.max_gpu_memory_mib << 20;
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        if needed > limit {
            return Err(Error::Memory(format!(
                "this run needs about {:.0} MiB of GPU memory (mesh and staging {:.0} MiB, {width}x{height} targets {:.0} MiB); --max-gpu-memory is {} MiB",
                mib(needed),
                mib(2 * mesh_bytes),
                mib(frame::Targets::bytes(width, height)),
                limits.max_gpu_memory_mib
            )));
        }
        let heap = self.gpu.largest_device_heap();
        if needed > heap {
            return Err(Error::Memory(format!(
                "this run needs about {:.0} MiB of GPU memory; {} has {:.0} MiB",
                mib(needed),
                self.gpu.properties.name,
                mib(heap)
            )));
        }
        Ok(())
    }

    /// Uploads a validated mesh into device-local vertex and index buffers.
    pub fn upload(&self, mesh: &Mesh) -> Result<GpuMesh> {
        mesh.validate().map_err(|m| Error::model("mesh", m))?;
        let vertices: Vec<[f32; 6]> =
            mesh.positions.iter().zip(&mesh.normals).map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z]).collect();
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&vertices);
        let index_bytes: &[u8] = bytemuck::cast_slice(&mesh.indices);
        use vk::BufferUsageFlags as U;
        let vertex_buffer = Buffer::new(
            &self.gpu,
            "mesh.vertices",
            vertex_bytes.len() as u64,
            U::VERTEX_BUFFER | U::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let index_buffer = Buffer::new(
            &self.gpu,
            "mesh.indices",
            index_bytes.len() as u64,
            U::INDEX_BUFFER | U::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let mut staging = Buffer::new(
            &self.gpu,
            "mesh.staging",
            (vertex_bytes.len() + index_bytes.len()) as u64,
            U::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.mapped_mut()[..vertex_bytes.len()].copy_from_slice(vertex_bytes);
        staging.mapped_mut()[vertex_bytes.len()..].copy_from_slice(index_bytes);
        staging.flush()?;

        let upload = Commands::new(&self.gpu, "upload")?;
        let cmd = upload.begin()?;
        let d = &self.gpu.device;
        unsafe {
            d.cmd_copy_buffer(
                cmd,
                staging.raw,
                vertex_buffer.raw,
                &[vk::BufferCopy { src_offset: 0, dst_offset: 0, size: vertex_bytes.len() as u64 }],
            );
            d.cmd_copy_buffer(
                cmd,
                staging.raw,
                index_buffer.raw,
                &[vk::BufferCopy {
                    src_offset: vertex_bytes.len() as u64,
                    dst_offset: 0,
                    size: index_bytes.len() as u64,
                }],
            );
        }
        let vertex_read = sync::Use {
            stage: vk::PipelineStageFlags2::VERTEX_ATTRIBUTE_INPUT,
            access: vk::AccessFlags2::VERTEX_ATTRIBUTE_READ,
            layout: vk::ImageLayout::UNDEFINED,
        };
        let index_read = sync::Use {
            stage: vk::PipelineStageFlags2::INDEX_INPUT,
            access: vk::AccessFlags2::INDEX_READ,
            layout: vk::ImageLayout::UNDEFINED,
        };
        sync::barrier(
            &self.gpu,
            cmd,
            &[],
            &[
                sync::buffer(&vertex_buffer, sync::TRANSFER_WRITE, vertex_read),
                sync::buffer(&index_buffer, sync::TRANSFER_WRITE, index_read),
            ],
        );
        upload.end()?;
        upload.submit_and_wait("the mesh upload")?;
        Ok(GpuMesh {
            vertices: vertex_buffer,
            indices: index_buffer,
            index_count: mesh.indices.len() as u32,
            bounds: mesh.bounds(),
            triangle_count: mesh.triangle_count(),
        })
    }

    /// Renders `run.warmup + run.frames` frames of `mesh` and returns the last image and
    /// the statistics of the measured frames.
    pub fn render(&mut self, mesh: &GpuMesh, params: &RenderParams, run: &RunOptions) -> Result<RenderOutput> {
        params.validate()?;
        if run.frames == 0 {
            return Err(Error::usage("--frames must be at least 1"));
        }
        let limit = self.gpu.properties.max_image_dimension_2d;
        if params.width > limit || params.height > limit {
            return Err(Error::usage(format!(
                "image size {}x{} exceeds this device's limit of {limit} pixels a side ({})",
                params.width, params.height, self.gpu.properties.name
            )));
        }
        let extent = vk::Extent2D { width: params.width, height: params.height };
        if self.targets.as_ref().map(|t| t.extent) != Some(extent) {
            self.targets = None; // free the old size's memory before allocating the new
            self.targets = Some(Targets::new(&self.gpu, &self.passes, extent)?);
        }
        let targets = self.targets.as_ref().unwrap();

        let camera = Camera::framing(&mesh.bounds, &params.camera, params.width, params.height);
        let mut uniforms = FrameUniforms::new(params, &camera, &mesh.bounds);
        if run.read_buffers {
            uniforms.mode.y |= crate::shader_constants::FLAG_WRITE_BLURRED;
        }
        self.uniforms.mapped_mut().copy_from_slice(bytemuck::bytes_of(&uniforms));
        self.uniforms.flush()?;

        let cmd = self.commands.begin()?;
        let plan = FramePlan::for_params(params);
        let shading = (params.style.style, params.technique);
        self.passes.shade.prepare(&self.gpu, shading.0, shading.1)?;
        let inputs = FrameInputs { mesh, globals: self.globals, plan, read_buffers: run.read_buffers, shading };
        frame::record(&self.gpu, cmd, &mut self.timer, &self.passes, targets, &inputs)?;
        self.commands.end()?;

        let mut measured: Vec<FrameTimes> = Vec::with_capacity(run.frames as usize);
        let mut wall_ms = Vec::with_capacity(run.frames as usize);
        for i in 0..run.warmup + run.frames {
            let submitted = std::time::Instant::now();
            self.commands.submit_and_wait("a frame")?;
            let waited = submitted.elapsed();
            if i >= run.warmup {
                wall_ms.push(waited.as_secs_f64() * 1e3);
                measured.push(self.timer.read()?);
            }
        }

        let r = &targets.readbacks;
        let floats = |buffer: &Buffer| -> Result<Vec<f32>> {
            buffer.invalidate()?;
            Ok(bytemuck::cast_slice::<u8, f32>(buffer.mapped()).to_vec())
        };
        r.color.invalidate()?;
        let color = r.color.mapped().to_vec();
        let (mut normal_depth, mut enhanced, mut blurred, mut curvature, mut direction) =
            (None, None, None, None, None);
        if run.read_buffers {
            normal_depth = Some(floats(&r.normal_depth)?);
            enhanced = if plan.enhance { Some(floats(&r.enhanced)?) } else { normal_depth.clone() };
            if plan.enhance {
                blurred = Some(floats(&r.blurred)?);
            }
            if plan.curvature {
                curvature = Some(floats(&r.curvature)?);
                direction = Some(floats(&r.direction)?);
            }
        }
        Ok(RenderOutput {
            width: params.width,
            height: params.height,
            color,
            normal_depth,
            enhanced,
            blurred,
            curvature,
            direction,
            camera,
            plan,
            timings: TimingReport::from_frames(&measured),
            frame_times: measured,
            wall_ms,
        })
    }
}

fn check_formats(gpu: &Gpu) -> Result<()> {
    use vk::FormatFeatureFlags as F;
    let needs = [
        (NORMAL_DEPTH_FORMAT, F::COLOR_ATTACHMENT | F::STORAGE_IMAGE | F::TRANSFER_SRC, "the G-buffer"),
        (DEPTH_FORMAT, F::DEPTH_STENCIL_ATTACHMENT, "the depth buffer"),
        (COLOR_FORMAT, F::COLOR_ATTACHMENT | F::TRANSFER_SRC, "the colour target"),
    ];
    for (format, features, what) in needs {
        if !gpu.supports_format(format, features) {
            return Err(Error::Device(format!(
                "{} cannot use {format:?} for {what} (needs {features:?})",
                gpu.properties.name
            )));
        }
    }
    Ok(())
}
