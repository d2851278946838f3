//! The library's entry point: open a GPU, upload a mesh, render frames with given
//! parameters and get back the image, the G-buffer and per-pass GPU timings.

use crate::error::{Error, Result};
use crate::frame::{self, FrameInputs, FramePlan, Passes, Targets};
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::recorder::{FrameListing, Recorder};
use crate::gpu::sync;
use crate::gpu::timing::FrameTimes;
use crate::gpu::upload::{self, Upload};
use crate::gpu::{Buffer, Commands, Gpu, GpuOptions, GpuTimer, MemoryLocation, Owned, TimingReport};
use crate::params::RenderParams;
use crate::passes::gbuffer::MeshCurvature;
use crate::passes::gbuffer::{DEPTH_FORMAT, MESH_CURVATURE_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{gbuffer, FrameUniforms, GpuMesh};
use crate::pixel_probe::{PixelValues, TargetValue};
use crate::scene::camera::sub_frustum;
use crate::scene::mesh_curvature;
use crate::scene::{Camera, Mesh};
use crate::tiles::{self, Tile};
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
    /// Count each pass's pipeline statistics too (`--stats`: PassTime::counters,
    /// TimingReport::counters), where the device can (DeviceProperties::pipeline_statistics;
    /// elsewhere the frames are timed only). Off, a frame records no statistics query.
    pub stats: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { warmup: 0, frames: 1, read_buffers: false, stats: false }
    }
}

/// What one `render` call produced. `color` and `color_linear` are `width` x `height`;
/// the other float buffers are what the passes computed, at `buffer_width` x
/// `buffer_height` (`--supersample` N times the image size each way).
pub struct RenderOutput {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The passes' (and the float buffers') width: `width` times the supersampling factor.
    pub buffer_width: u32,
    /// The passes' (and the float buffers') height.
    pub buffer_height: u32,
    /// RGBA8, sRGB-encoded, rows top to bottom (filtered down from the passes' resolution
    /// under `--supersample`).
    pub color: Vec<u8>,
    /// RGBA32F G-buffer (view-space normal, linear depth; 0 = background), if requested.
    pub normal_depth: Option<Vec<f32>>,
    /// RGBA32F enhanced normals n' and depth (equal to the G-buffer when no enhancement
    /// ran), if requested.
    pub enhanced: Option<Vec<f32>>,
    /// RGBA32F linear colour before the target's 8-bit sRGB encoding, unclamped, rows top to
    /// bottom (alpha as written), if the float buffers were requested; under
    /// `--supersample` always, filtered down to `width` x `height` (and clamped to [0, 1]).
    pub color_linear: Option<Vec<f32>>,
    /// RGBA32F blurred normals n_s and depth, if requested and the enhancement passes ran.
    pub blurred: Option<Vec<f32>>,
    /// RGBA32F (k, k_u, k_v, w) per pixel, if requested and the curvature pass ran.
    pub curvature: Option<Vec<f32>>,
    /// RGBA32F (u.x, u.y, 0, 0): the direction of k_u, when `curvature` is there.
    pub direction: Option<Vec<f32>>,
    /// R32F: the mesh's own k1 + k2 per view unit as the G-buffer interpolated it (no
    /// footprint average), if requested and the estimator is mesh.
    pub mesh_curvature: Option<Vec<f32>>,
    /// RGBA32F: the shading's linear radiance, unclamped, that the post-shading stage
    /// started from (frame.rs), if requested and the stage ran; `color_linear` is then the
    /// stage's result as the composite clamped it.
    pub radiance: Option<Vec<f32>>,
    /// --technique gradient: the Poisson solve's RMS residual over the foreground before its
    /// first V-cycle and after each (passes/poisson.rs), of the last frame.
    pub poisson_residuals: Option<Vec<f64>>,
    /// The camera the frame used (at the passes' resolution), with the mesh's recentring
    /// offset (`Camera::model_matrix`).
    pub camera: Camera,
    /// Which optional passes ran.
    pub plan: FramePlan,
    /// The frame as recorded: each pass, what it read and wrote, the barriers before it.
    pub listing: FrameListing,
    /// Per-pass GPU times.
    pub timings: TimingReport,
    /// Each measured frame's GPU times, in order: the samples `timings` summarizes.
    pub frame_times: Vec<FrameTimes>,
    /// Each measured frame's CPU wall milliseconds from just before its queue submit to
    /// the return of its fence wait (fence reset included, a few microseconds); its GPU
    /// frame time cannot be longer. Tiled: summed over the tiles.
    pub wall_ms: Vec<f64>,
    /// A tiled frame's tiles, each with its own GPU times (`timings` and `frame_times`
    /// are their sums); empty when the frame was rendered in one piece.
    pub tiles: Vec<TileTimes>,
}

/// One tile of a tiled frame and its GPU times.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TileTimes {
    /// Where it lies, in the passes' pixels.
    pub tile: crate::tiles::Tile,
    /// Its passes' and its frame's GPU milliseconds over the measured frames.
    pub timings: TimingReport,
}

/// A device with the passes ready: upload meshes, render frames.
pub struct Renderer {
    // Field order is drop order: everything before `gpu`.
    /// The frame every render call records into and submits.
    slot: FrameSlot,
    passes: Passes,
    /// The one-pixel probe's host-visible texels (Renderer::probe_pixel).
    probe: Buffer,
    globals_layout: Owned<vk::DescriptorSetLayout>,
    /// Whether the frames shown in a window (`render_to_window*`) count their passes'
    /// pipeline statistics (`set_window_stats`, `gbshade view --stats`).
    window_stats: bool,
    gpu: Arc<Gpu>,
}

/// What one frame owns: its targets, command buffer, timestamp queries and uniforms, with
/// the descriptor set that binds them. The renderer records and submits through one;
/// `Renderer::prepare_variants` makes one per variant, so that variants can be submitted
/// alternately, frame by frame, without re-recording or remaking anything.
struct FrameSlot {
    targets: Option<Targets>,
    timer: GpuTimer,
    commands: Commands,
    uniforms: Buffer,
    globals: vk::DescriptorSet,
    _globals_pool: Owned<vk::DescriptorPool>,
}

impl FrameSlot {
    fn new(gpu: &Arc<Gpu>, globals_layout: &Owned<vk::DescriptorSetLayout>, name: &str) -> Result<FrameSlot> {
        let uniforms = Buffer::new(
            gpu,
            "frame_uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let pool = descriptors::pool(gpu, "globals.descriptors", 1, 1)?;
        let globals = descriptors::allocate(gpu, &pool, globals_layout, "globals")?;
        descriptors::write(gpu, globals, &[Resource::Uniform(&uniforms)]);
        Ok(FrameSlot {
            targets: None,
            // 16 scopes for the frame's passes, and --technique gradient's solver one per V-cycle.
            timer: GpuTimer::new(gpu, 64)?,
            commands: Commands::new(gpu, name)?,
            uniforms,
            globals,
            _globals_pool: pool,
        })
    }
}

/// What `Renderer::record_frame` recorded: the camera, the plan and the listing.
struct RecordedFrame {
    camera: Camera,
    plan: FramePlan,
    listing: FrameListing,
}

/// Where a recorded frame goes besides its targets, and what the host reads of it.
#[derive(Clone, Copy, Default)]
struct FrameUse<'a> {
    /// The window's swapchain image the colour is blitted to (gbshade view).
    window: Option<&'a crate::gpu::Image>,
    /// The viewer's panel, drawn over the window's image after the blit.
    panel: Option<&'a dyn crate::frame::Overlay>,
    /// A one-pixel probe at this pixel (the passes' resolution) instead of the readback.
    probe: Option<(u32, u32)>,
    /// Copy the colour (and the float buffers, with `read_buffers`) to the host.
    readback: bool,
    /// The rectangle of the whole frame this frame renders (tiled rendering).
    tile: Option<&'a Tile>,
    /// Count the passes' pipeline statistics (RunOptions::stats).
    stats: bool,
}

impl Renderer {
    /// Opens the device and creates the passes.
    pub fn new(options: &GpuOptions) -> Result<Renderer> {
        let gpu = Gpu::new(options)?;
        check_formats(&gpu)?;
        let globals_layout = descriptors::set_layout(
            &gpu,
            "globals",
            &[vk::DescriptorType::UNIFORM_BUFFER],
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE,
        )?;
        let passes = Passes::new(&gpu, &globals_layout)?;
        let probe = Buffer::new(
            &gpu,
            "probe",
            crate::pixel_probe::SLOT_BYTES * crate::pixel_probe::MAX_SLOTS,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(Renderer {
            slot: FrameSlot::new(&gpu, &globals_layout, "frame")?,
            passes,
            probe,
            globals_layout,
            window_stats: false,
            gpu,
        })
    }

    /// The device's name.
    pub fn device_name(&self) -> &str {
        &self.gpu.properties.name
    }

    /// The device, for tests and tools.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Whether the frames `render_to_window*` shows from now on count their passes'
    /// pipeline statistics (as RunOptions::stats does for `render`). Returns whether they
    /// will: false on a device without pipeline statistics queries.
    pub fn set_window_stats(&mut self, on: bool) -> bool {
        self.window_stats = on && self.gpu.properties.pipeline_statistics;
        self.window_stats
    }

    /// How many pipelines each specialized pass has made so far (Passes::pipeline_counts).
    pub fn pipeline_counts(&self) -> Vec<(&'static str, usize)> {
        self.passes.pipeline_counts()
    }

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
        let full =
            self.render(mesh, params, &RunOptions { warmup: 0, frames: 1, read_buffers: false, stats: false })?;
        let params = &params.supersampled()?;
        let names: Vec<&'static str> =
            full.timings.passes.iter().filter_map(|(n, _)| self.passes.scope_name(n)).collect();
        let targets = self.slot.targets.as_ref().expect("render made the targets");
        let plan = FramePlan::for_params(params);
        let shading = self.passes.prepare(&self.gpu, params, &plan)?;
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
            gradient_anchor: params.gradient.anchor,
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
    /// `width` x `height` frame at the default parameters (GBS, nothing but the colour read
    /// back) would take more GPU memory than `limits` allows or than the device's largest
    /// device-local heap holds. `check_frame_memory` checks a frame's own parameters.
    pub fn check_memory(&self, mesh: &Mesh, width: u32, height: u32, limits: &crate::params::Limits) -> Result<()> {
        let params = RenderParams { width, height, ..RenderParams::default() };
        self.check_frame_memory(mesh, &params, false, limits).map(drop)
    }

    /// Checks, before anything is allocated, that `mesh` and the targets of a frame with
    /// `params` (reading the float buffers back when `read_buffers`) fit in the GPU memory
    /// `limits` allows and the device's largest device-local heap holds: the bytes
    /// `frame::Targets::sizes` gives, which `--print-frame` lists. Returns the tile size
    /// (output pixels) to render it with when it fits only in tiles (`--tile` 0x0), or the
    /// `--tile` given; fails when not even 64 x 64 tiles fit.
    pub fn check_frame_memory(
        &self,
        mesh: &Mesh,
        params: &RenderParams,
        read_buffers: bool,
        limits: &crate::params::Limits,
    ) -> Result<Option<[u32; 2]>> {
        let mesh_bytes = mesh.positions.len() as u64 * gbuffer::VERTEX_STRIDE as u64 + mesh.indices.len() as u64 * 4;
        let budget = (limits.max_gpu_memory_mib << 20).min(self.gpu.largest_device_heap());
        let (width, height, needs) = frame::FrameNeeds::for_params(params, read_buffers)?;
        let tile = tile_for(params, &needs, 2 * mesh_bytes, budget)?;
        let targets = match tile {
            None => frame::Targets::bytes(width, height, &needs),
            Some(core) => {
                let n = params.supersample.max(1);
                let halo = frame::tile_halo(&needs.plan);
                crate::tiles::layout(width, height, [core[0] * n, core[1] * n], halo, n)
                    .iter()
                    .map(|t| frame::Targets::bytes(t.rect.width, t.rect.height, &needs))
                    .max()
                    .unwrap_or(0)
            }
        };
        let needed = 2 * mesh_bytes + targets;
        let limit = limits.max_gpu_memory_mib << 20;
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        if needed > limit {
            return Err(Error::Memory(format!(
                "this run needs about {:.0} MiB of GPU memory (mesh and staging {:.0} MiB, {width}x{height} targets {:.0} MiB); --max-gpu-memory is {} MiB",
                mib(needed),
                mib(2 * mesh_bytes),
                mib(targets),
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
        Ok(tile)
    }

    /// Uploads a validated mesh into device-local vertex and index buffers.
    pub fn upload(&self, mesh: &Mesh) -> Result<GpuMesh> {
        let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Load, "upload");
        mesh.validate().map_err(|m| Error::model("mesh", m))?;
        let vertices: Vec<[f32; 6]> =
            mesh.positions.iter().zip(&mesh.normals).map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z]).collect();
        use vk::BufferUsageFlags as U;
        let uploads = [
            Upload {
                name: "mesh.vertices",
                bytes: bytemuck::cast_slice(&vertices),
                usage: U::VERTEX_BUFFER,
                first_use: sync::VERTEX_READ,
            },
            Upload {
                name: "mesh.indices",
                bytes: bytemuck::cast_slice(&mesh.indices),
                usage: U::INDEX_BUFFER,
                first_use: sync::INDEX_READ,
            },
        ];
        let [vertex_buffer, index_buffer]: [Buffer; 2] =
            upload::device_local(&self.gpu, &uploads)?.try_into().map_err(|_| Error::Device("upload".into()))?;
        Ok(GpuMesh {
            vertices: vertex_buffer,
            indices: index_buffer,
            curvature: std::cell::RefCell::new(None),
            source: mesh.clone(),
            index_count: mesh.indices.len() as u32,
            bounds: mesh.bounds(),
            triangle_count: mesh.triangle_count(),
        })
    }

    /// Makes sure `gpu_mesh` has the mesh's own curvature per vertex (scene::mesh_curvature)
    /// as the mesh and blend estimators read it for `params`: smoothed along the surface
    /// over the radius RenderParams::mesh_smoothing_radius gives. Computed on first use
    /// and again when the radius changes; values a caller set are kept.
    fn ensure_mesh_curvature(&self, gpu_mesh: &GpuMesh, params: &RenderParams) -> Result<()> {
        let radius = params.mesh_smoothing_radius(&gpu_mesh.bounds);
        let raw = match gpu_mesh.curvature.take() {
            Some(c) if c.radius == radius || c.radius.is_nan() => {
                gpu_mesh.curvature.replace(Some(c));
                return Ok(());
            }
            Some(c) => c.raw,
            None => mesh_curvature::mean_curvature_sum(&gpu_mesh.source),
        };
        let smoothed = mesh_curvature::smooth_over(&gpu_mesh.source, &raw, radius);
        let buffer = self.upload_curvature(gpu_mesh, &smoothed)?;
        gpu_mesh.curvature.replace(Some(MeshCurvature { buffer: std::rc::Rc::new(buffer), raw, radius }));
        Ok(())
    }

    /// Uploads `curvature` (one value per vertex, per world unit) as `gpu_mesh`'s curvature
    /// for the mesh and blend estimators, kept until GpuMesh::forget_curvature (the
    /// real-scan comparison draws its smoothed ground truth through the same channel).
    pub fn set_mesh_curvature(&self, gpu_mesh: &GpuMesh, curvature: &[f32]) -> Result<()> {
        let buffer = self.upload_curvature(gpu_mesh, curvature)?;
        gpu_mesh.curvature.replace(Some(MeshCurvature {
            buffer: std::rc::Rc::new(buffer),
            raw: Vec::new(),
            radius: f32::NAN,
        }));
        Ok(())
    }

    fn upload_curvature(&self, gpu_mesh: &GpuMesh, curvature: &[f32]) -> Result<Buffer> {
        let vertices = gpu_mesh.vertices.size / gbuffer::VERTEX_STRIDE as u64;
        if curvature.len() as u64 != vertices {
            return Err(Error::usage(format!(
                "{} curvature values for a mesh of {vertices} vertices",
                curvature.len()
            )));
        }
        let upload = Upload {
            name: "mesh.curvature",
            bytes: bytemuck::cast_slice(curvature),
            usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            first_use: sync::VERTEX_READ,
        };
        upload::device_local(&self.gpu, &[upload])?.pop().ok_or(Error::Device("upload".into()))
    }

    /// Renders one frame of `mesh` into the window's swapchain image `window` as well
    /// (frame.rs's present step): the submission waits for `acquired` (the acquire's
    /// semaphore) and signals `rendered` (the present's), and this returns once the GPU is
    /// done. The frame's GPU times (the present's apart, FrameTimes::viewer) and listing.
    pub fn render_to_window(
        &mut self,
        mesh: &GpuMesh,
        params: &RenderParams,
        window: &crate::gpu::Image,
        acquired: vk::Semaphore,
        rendered: vk::Semaphore,
    ) -> Result<(FrameTimes, FrameListing)> {
        self.render_to_window_with(mesh, params, window, None, acquired, rendered)
    }

    /// `render_to_window` with the viewer's `panel` drawn over the window's image after the
    /// present blit (frame.rs), in a viewer scope of its own ("panel").
    pub fn render_to_window_with(
        &mut self,
        mesh: &GpuMesh,
        params: &RenderParams,
        window: &crate::gpu::Image,
        panel: Option<&dyn crate::frame::Overlay>,
        acquired: vk::Semaphore,
        rendered: vk::Semaphore,
    ) -> Result<(FrameTimes, FrameListing)> {
        let listing = self
            .record_frame(
                mesh,
                params,
                false,
                FrameUse { window: Some(window), panel, stats: self.window_stats, ..FrameUse::default() },
            )?
            .listing;
        let wait = (acquired, vk::PipelineStageFlags2::ALL_TRANSFER);
        self.slot.commands.submit_and_wait_on("a frame shown in the window", Some(wait), Some(rendered))?;
        let times = self.slot.timer.read()?;
        crate::gpu::trace::gpu_frame(&self.gpu, &times);
        Ok((times, listing))
    }

    /// Validates `outer`, (re)makes the targets for its size (or `tile`'s rectangle of
    /// it), writes the uniforms and records its frame (presenting into `window` when
    /// given) into the command buffer.
    fn record_frame(
        &mut self,
        mesh: &GpuMesh,
        outer: &RenderParams,
        read_buffers: bool,
        to: FrameUse,
    ) -> Result<RecordedFrame> {
        let FrameUse { window, panel, probe, readback, tile, stats } = to;
        let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Record, "a frame");
        outer.validate()?;
        let n = outer.supersample.max(1);
        let params = outer.supersampled()?;
        let (width, height) = tile.map(|t| (t.rect.width, t.rect.height)).unwrap_or((params.width, params.height));
        let limit = self.gpu.properties.max_image_dimension_2d;
        if width > limit || height > limit {
            return Err(Error::usage(format!(
                "image size {width}x{height} exceeds this device's limit of {limit} pixels a side ({}); render it in tiles (--tile)",
                self.gpu.properties.name
            )));
        }
        let extent = vk::Extent2D { width, height };
        let plan = FramePlan::for_params(&params);
        let needs = frame::FrameNeeds {
            plan,
            read_buffers,
            read_linear_color: n > 1,
            shown: window.is_some(),
            probed: probe.is_some(),
        };
        if self.slot.targets.as_ref().map(|t| (t.extent, t.needs)) != Some((extent, needs)) {
            // Free the old targets' memory before allocating the new: a frame holds only
            // what its size and needs use.
            self.slot.targets = None;
            self.slot.targets = Some(Targets::new(&self.gpu, &self.passes, extent, needs)?);
        }
        let targets = self.slot.targets.as_ref().unwrap();
        if let Some((x, y)) = probe.filter(|&(x, y)| x >= params.width || y >= params.height) {
            return Err(Error::usage(format!(
                "probe pixel ({x}, {y}) is outside the {}x{} buffers",
                params.width, params.height
            )));
        }

        // The passes draw the recentred mesh; the camera also says where it lies in the
        // model's own coordinates, so frame.json's matrices map the file's vertices.
        let camera =
            Camera::framing(&mesh.bounds, &params.camera, params.width, params.height).for_model_at(mesh.source.origin);
        let mut uniforms = FrameUniforms::new(&params, &camera, &mesh.bounds);
        if let Some(t) = tile {
            // The tile's rectangle of the whole frame: its G-buffer drawn with that part of
            // the camera's frustum, its passes on an image of its size, which knows where it
            // lies in the frame (frame.glsl's view_position).
            let r = t.rect;
            uniforms.proj = sub_frustum(camera.proj, params.width, params.height, r.x, r.y, r.width, r.height);
            let (w, h) = (r.width as f32, r.height as f32);
            uniforms.viewport = glam::Vec4::new(w, h, 1.0 / w, 1.0 / h);
            uniforms.tile.x = r.x as f32;
            uniforms.tile.y = r.y as f32;
        }
        if read_buffers || probe.is_some() || plan.curvature_terms || plan.blurred_normals {
            uniforms.mode.y |= crate::shader_constants::FLAG_STORE_FOR_READBACK;
        }
        if n > 1 {
            uniforms.mode.y |= crate::shader_constants::FLAG_STORE_LINEAR_COLOR;
        }
        if plan.post_shading.is_some() {
            uniforms.mode.y |= crate::shader_constants::FLAG_POST_SHADING;
        }
        self.slot.uniforms.mapped_mut().copy_from_slice(bytemuck::bytes_of(&uniforms));
        self.slot.uniforms.flush()?;

        if plan.draws_mesh_curvature() {
            // At the requested size and kernel: the same world footprint the supersampled
            // passes' scaled kernel covers.
            self.ensure_mesh_curvature(mesh, outer)?;
        }
        let shading = self.passes.prepare(&self.gpu, &params, &plan)?;
        let inputs = FrameInputs {
            mesh,
            globals: self.slot.globals,
            plan,
            read_buffers,
            read_linear_color: n > 1,
            shading,
            present: window,
            panel,
            probe: probe.map(|(x, y)| frame::PixelProbe {
                pixel: vk::Offset2D { x: x as i32, y: y as i32 },
                buffer: &self.probe,
            }),
            readback: readback && window.is_none(),
            gradient_anchor: params.gradient.anchor,
        };
        let cmd = self.slot.commands.begin()?;
        self.slot.timer.set_counting(stats);
        let mut rec = Recorder::new(&self.gpu, cmd, &mut self.slot.timer);
        frame::record(&mut rec, &self.passes, targets, &inputs)?;
        let mut listing = rec.finish();
        listing.targets = targets.listed();
        self.slot.commands.end()?;
        Ok(RecordedFrame { camera, plan, listing })
    }

    /// Renders one frame of `mesh` with `params` (storing every float buffer, as for
    /// `--dump`) and reads back each target it wrote at the one pixel (`x`, `y`) of the
    /// passes' resolution (N times the image's under `--supersample N`): a 1x1 copy per
    /// target into one small buffer, not the whole images. The values are those
    /// `render` with `read_buffers` gives at that pixel.
    pub fn probe_pixel(&mut self, mesh: &GpuMesh, params: &RenderParams, x: u32, y: u32) -> Result<PixelValues> {
        let RecordedFrame { plan, .. } =
            self.record_frame(mesh, params, false, FrameUse { probe: Some((x, y)), ..FrameUse::default() })?;
        self.slot.commands.submit_and_wait("a probe of one pixel")?;
        self.probe.invalidate()?;
        let targets = self.slot.targets.as_ref().unwrap();
        let bytes = self.probe.mapped();
        let slot = crate::pixel_probe::SLOT_BYTES as usize;
        let values = frame::probed_targets(targets, &plan)
            .iter()
            .enumerate()
            .map(|(i, t)| TargetValue {
                target: frame::target_name(t),
                channels: crate::pixel_probe::decode(t.image.format, &bytes[i * slot..(i + 1) * slot]),
            })
            .collect();
        Ok(PixelValues { pixel: (x, y), values })
    }

    /// `render`'s frame rate as the viewer's is measured: `frames` frames of `mesh`, back
    /// to back, each recorded, submitted and waited for, its timestamps read, with no copy
    /// to the host (nothing reads it). The CPU wall seconds of all of them, and each
    /// frame's GPU milliseconds.
    pub fn render_unread(&mut self, mesh: &GpuMesh, params: &RenderParams, frames: u32) -> Result<(f64, Vec<f64>)> {
        let started = std::time::Instant::now();
        let mut gpu_ms = Vec::with_capacity(frames as usize);
        for _ in 0..frames {
            self.record_frame(mesh, params, false, FrameUse::default())?;
            self.slot.commands.submit_and_wait("a frame read by nobody")?;
            gpu_ms.push(self.slot.timer.read()?.frame_ms);
        }
        Ok((started.elapsed().as_secs_f64(), gpu_ms))
    }

    /// Renders `run.warmup + run.frames` frames of `mesh` and returns the last image and
    /// the statistics of the measured frames. Under `--supersample N` the passes run on
    /// `params.supersampled()` and the colour is filtered down on the host (not timed).
    ///
    /// In tiles (`tiles.rs`) when `outer.tile` asks or when the whole frame's targets do
    /// not fit the device's largest heap: each tile's rectangle rendered with the
    /// sub-frustum, its core copied into host images of the whole frame (the colour, 4
    /// bytes an output pixel; and what `run` reads back: 16 bytes a pixel of each float
    /// buffer); the timings are the tiles' sums, `RenderOutput::tiles` each tile's own.
    pub fn render(&mut self, mesh: &GpuMesh, outer: &RenderParams, run: &RunOptions) -> Result<RenderOutput> {
        if run.frames == 0 {
            return Err(Error::usage("--frames must be at least 1"));
        }
        outer.validate()?;
        let (_, _, needs) = frame::FrameNeeds::for_params(outer, run.read_buffers)?;
        let mesh_bytes = mesh.vertices.size + mesh.indices.size;
        match tile_for(outer, &needs, mesh_bytes, self.gpu.largest_device_heap())? {
            None => self.render_piece(mesh, outer, run, None),
            Some(core) => self.render_tiled(mesh, outer, run, core),
        }
    }

    /// Renders `outer`'s frame in tiles with cores of `core` output pixels (see `render`).
    fn render_tiled(
        &mut self,
        mesh: &GpuMesh,
        outer: &RenderParams,
        run: &RunOptions,
        core: [u32; 2],
    ) -> Result<RenderOutput> {
        let n = outer.supersample.max(1);
        let inner = outer.supersampled()?;
        let plan = FramePlan::for_params(&inner);
        let layout = tiles::layout(inner.width, inner.height, [core[0] * n, core[1] * n], frame::tile_halo(&plan), n);
        let (ow, oh, iw, ih) = (outer.width, outer.height, inner.width, inner.height);
        let mut color = vec![0u8; ow as usize * oh as usize * 4];
        // The float buffers, each made on the first tile that has it.
        let mut floats: [Option<Vec<f32>>; 8] = Default::default();
        let mut summed: Vec<FrameTimes> = Vec::new();
        let mut wall_ms = vec![0.0; run.frames as usize];
        let mut per_tile = Vec::with_capacity(layout.len());
        let mut last = None;
        for tile in &layout {
            let piece = self.render_piece(mesh, outer, run, Some(tile))?;
            tiles::place(&mut color, ow, &piece.color, tile, 4, n);
            let buffers = [
                (&piece.color_linear, ow, 4, n),
                (&piece.normal_depth, iw, 4, 1),
                (&piece.enhanced, iw, 4, 1),
                (&piece.blurred, iw, 4, 1),
                (&piece.curvature, iw, 4, 1),
                (&piece.direction, iw, 4, 1),
                (&piece.mesh_curvature, iw, 1, 1),
                (&piece.radiance, iw, 4, 1),
            ];
            for (whole, (part, width, channels, scale)) in floats.iter_mut().zip(buffers) {
                if let Some(part) = part {
                    let height = if scale == n { oh } else { ih };
                    let whole = whole.get_or_insert_with(|| vec![0.0; width as usize * height as usize * channels]);
                    tiles::place(whole, width, part, tile, channels, scale);
                }
            }
            if summed.is_empty() {
                // Sums over the tiles: no one frame's timestamps (each tile's are in the trace).
                summed = piece.frame_times.iter().map(|f| FrameTimes { ticks: None, ..f.clone() }).collect();
            } else {
                for (sum, frame) in summed.iter_mut().zip(&piece.frame_times) {
                    sum.frame_ms += frame.frame_ms;
                    for (s, p) in sum.passes.iter_mut().zip(&frame.passes) {
                        s.ms += p.ms;
                        // --stats: the tiles' work, halos included.
                        if let (Some(total), Some(tile)) = (s.counters.as_mut(), p.counters) {
                            *total += tile;
                        }
                    }
                }
            }
            for (sum, ms) in wall_ms.iter_mut().zip(&piece.wall_ms) {
                *sum += ms;
            }
            per_tile.push(TileTimes { tile: *tile, timings: piece.timings.clone() });
            last = Some(piece);
        }
        let last = last.ok_or_else(|| Error::usage("a frame of no pixels"))?;
        let [color_linear, normal_depth, enhanced, blurred, curvature, direction, mesh_curvature, radiance] = floats;
        Ok(RenderOutput {
            width: ow,
            height: oh,
            buffer_width: iw,
            buffer_height: ih,
            color,
            normal_depth,
            enhanced,
            color_linear,
            blurred,
            curvature,
            direction,
            mesh_curvature,
            radiance,
            poisson_residuals: None, // never tiled (RenderParams::validate, tile_for)
            camera: last.camera,
            plan: last.plan,
            listing: last.listing,
            timings: TimingReport::from_frames(&summed),
            frame_times: summed,
            wall_ms,
            tiles: per_tile,
        })
    }

    /// Renders the whole frame, or `tile`'s rectangle of it: the images are that
    /// rectangle's (its size over the supersampling factor).
    fn render_piece(
        &mut self,
        mesh: &GpuMesh,
        outer: &RenderParams,
        run: &RunOptions,
        tile: Option<&Tile>,
    ) -> Result<RenderOutput> {
        let n = outer.supersample.max(1);
        let recorded = self.record_frame(
            mesh,
            outer,
            run.read_buffers,
            FrameUse { readback: true, tile, stats: run.stats, ..FrameUse::default() },
        )?;
        let mut measured: Vec<FrameTimes> = Vec::with_capacity(run.frames as usize);
        let mut wall_ms = Vec::with_capacity(run.frames as usize);
        for i in 0..run.warmup + run.frames {
            let submitted = std::time::Instant::now();
            self.slot.commands.submit_and_wait("a frame")?;
            let waited = submitted.elapsed();
            if i >= run.warmup {
                wall_ms.push(waited.as_secs_f64() * 1e3);
                let times = self.slot.timer.read()?;
                crate::gpu::trace::gpu_frame(&self.gpu, &times);
                measured.push(times);
            } else if crate::gpu::trace::enabled() {
                // Warm-up frames are not measured, but a trace shows every frame.
                crate::gpu::trace::gpu_frame(&self.gpu, &self.slot.timer.read()?);
            }
        }
        let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Readback, "read-back");
        read_output(self.slot.targets.as_ref().unwrap(), recorded, n, run.read_buffers, measured, wall_ms)
    }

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
            params.validate()?;
            let (_, _, needs) = frame::FrameNeeds::for_params(params, false)?;
            // Every slot's targets are held at once.
            let budget = self.gpu.largest_device_heap() / variants.len().max(1) as u64;
            if tile_for(params, &needs, mesh_bytes, budget)?.is_some() {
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
            let recorded =
                self.record_frame(mesh, params, false, FrameUse { readback: true, stats, ..FrameUse::default() });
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

/// The tile size (output pixels) a frame with `params` and `needs` renders with: `--tile`
/// when given; else none when the whole frame's targets and `other` bytes fit `budget`, else
/// the largest core whose tiles fit (an error when not even 64 x 64 does).
fn tile_for(params: &RenderParams, needs: &frame::FrameNeeds, other: u64, budget: u64) -> Result<Option<[u32; 2]>> {
    if params.tile != [0, 0] {
        return Ok(Some(params.tile));
    }
    let inner = params.supersampled()?;
    if Targets::bytes(inner.width, inner.height, needs) + other <= budget {
        return Ok(None);
    }
    if matches!(needs.plan.post_shading, Some(crate::params::PostShading::Gradient { .. })) {
        return Err(Error::Memory(format!(
            "the frame does not fit in {:.0} MiB of GPU memory, and {}",
            budget as f64 / (1u64 << 20) as f64,
            crate::params::GRADIENT_UNTILED
        )));
    }
    let room = budget.saturating_sub(other + Targets::bytes(0, 0, needs));
    let halo = frame::tile_halo(&needs.plan);
    match tiles::core_that_fits(Targets::bytes_per_pixel(needs), params.supersample.max(1), halo, room) {
        Some(core) => Ok(Some(core)),
        None => Err(Error::Memory(format!(
            "not even 64x64 tiles of this frame fit in {:.0} MiB of GPU memory",
            budget as f64 / (1u64 << 20) as f64
        ))),
    }
}

/// What a recorded frame left in `targets` once its last submission is done: the colour
/// (filtered down from the passes' resolution under supersampling `n`), the float buffers
/// with `read_buffers`, and the measured frames' times.
fn read_output(
    targets: &Targets,
    recorded: RecordedFrame,
    n: u32,
    read_buffers: bool,
    measured: Vec<FrameTimes>,
    wall_ms: Vec<f64>,
) -> Result<RenderOutput> {
    let RecordedFrame { camera, plan, listing } = recorded;
    let (piece_width, piece_height) = (targets.extent.width, targets.extent.height);
    fn readback(t: &frame::Target2d) -> Result<&Buffer> {
        let buffer = t.readback.as_ref().expect("targets read back have a readback buffer");
        buffer.invalidate()?;
        Ok(buffer)
    }
    let floats = |t: &frame::Target2d| -> Result<Vec<f32>> {
        Ok(bytemuck::cast_slice::<u8, f32>(readback(t)?.mapped()).to_vec())
    };
    // Under --supersample the colour is made from the linear one below.
    let mut color = if n > 1 { Vec::new() } else { readback(&targets.color)?.mapped().to_vec() };
    let (mut normal_depth, mut enhanced, mut blurred, mut curvature, mut direction) = (None, None, None, None, None);
    let (mut color_linear, mut mesh_curvature, mut radiance) = (None, None, None);
    let poisson_residuals = match (plan.post_shading, &targets.poisson) {
        (Some(crate::params::PostShading::Gradient { cycles }), Some(levels)) => Some(levels.residuals(cycles)?),
        _ => None,
    };
    if read_buffers {
        normal_depth = Some(floats(&targets.normal_depth)?);
        enhanced = if plan.enhance { Some(floats(&targets.enhanced)?) } else { normal_depth.clone() };
        if plan.enhance {
            blurred = Some(floats(&targets.blurred)?);
        }
        if plan.curvature {
            curvature = Some(floats(&targets.curvature)?);
            direction = Some(floats(&targets.direction)?);
        }
        color_linear = Some(floats(&targets.color_linear)?);
        if plan.draws_mesh_curvature() {
            mesh_curvature = Some(floats(&targets.mesh_curvature)?);
        }
        if plan.post_shading.is_some() {
            radiance = Some(floats(&targets.radiance)?);
        }
    }
    if n > 1 {
        let full = match color_linear.take() {
            Some(full) => full,
            None => floats(&targets.color_linear)?,
        };
        let small = crate::supersample::filter_down(&full, piece_width, piece_height, n);
        color = crate::srgb::srgb8_from_linear(&small);
        color_linear = Some(small);
    }
    Ok(RenderOutput {
        width: piece_width / n,
        height: piece_height / n,
        buffer_width: piece_width,
        buffer_height: piece_height,
        color,
        normal_depth,
        enhanced,
        blurred,
        curvature,
        direction,
        color_linear,
        mesh_curvature,
        radiance,
        poisson_residuals,
        camera,
        plan,
        listing,
        timings: TimingReport::from_frames(&measured),
        frame_times: measured,
        wall_ms,
        tiles: Vec::new(),
    })
}

fn check_formats(gpu: &Gpu) -> Result<()> {
    use vk::FormatFeatureFlags as F;
    let needs = [
        (NORMAL_DEPTH_FORMAT, F::COLOR_ATTACHMENT | F::STORAGE_IMAGE | F::TRANSFER_SRC, "the G-buffer"),
        (DEPTH_FORMAT, F::DEPTH_STENCIL_ATTACHMENT, "the depth buffer"),
        (MESH_CURVATURE_FORMAT, F::COLOR_ATTACHMENT | F::STORAGE_IMAGE | F::TRANSFER_SRC, "the mesh's curvature"),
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
