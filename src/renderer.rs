//! The library's entry point: open a GPU, upload a mesh, render frames with given
//! parameters and get back the image, the G-buffer and per-pass GPU timings.

use crate::error::{Error, Result};
use crate::frame::{self, FrameInputs};
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::recorder::{FrameListing, Recorder};
use crate::gpu::sync;
use crate::gpu::timing::FrameTimes;
use crate::gpu::upload::{self, Upload};
use crate::gpu::{Buffer, Commands, Gpu, GpuOptions, GpuTimer, MemoryLocation, Owned, TimingReport};
use crate::params::{FrameNeeds, Planned, RenderParams};
use crate::passes::gbuffer::{DEPTH_FORMAT, MESH_CURVATURE_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{gbuffer, FrameUniforms, GpuMesh, Passes};
use crate::pixel_probe::{PixelValues, TargetValue};
use crate::scene::camera::sub_frustum;
use crate::scene::{Camera, Mesh};
use crate::targets::{self, Targets};
use crate::tiles::{self, Tile};
use ash::vk;
use std::sync::Arc;

mod mesh;
mod output;
mod tools;
mod variants;

pub use output::RenderOutput;
use output::{read_output, RecordedFrame};
pub use variants::Variants;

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

/// Where a recorded frame goes besides its targets, and what the host reads of it.
#[derive(Clone, Copy, Default)]
struct FrameUse<'a> {
    /// The window's swapchain image and the rectangle of it the colour is blitted to
    /// (gbshade view).
    window: Option<crate::frame::Present<'a>>,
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

    /// Where the device's 1.3 features come from: "Vulkan 1.3", or "Vulkan 1.2 with" the
    /// extensions (gpu::api).
    pub fn vulkan(&self) -> String {
        self.gpu.properties.api_path.describe()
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

    /// Checks, before anything is allocated, that `mesh` and the targets of the frame
    /// `params` asks for (reading the float buffers back when `read_buffers`) fit in the GPU
    /// memory `limits` allows and the device's largest device-local heap holds: the bytes
    /// `targets::Targets::sizes` gives, which `--print-frame` lists. Returns the tile size
    /// (output pixels) to render it with when it fits only in tiles (`--tile` 0x0), or the
    /// `--tile` given; fails when not even 64 x 64 tiles fit.
    pub fn check_memory(
        &self,
        mesh: &Mesh,
        params: &RenderParams,
        read_buffers: bool,
        limits: &crate::params::Limits,
    ) -> Result<Option<[u32; 2]>> {
        let planned = Planned::new(params, read_buffers)?;
        let mesh_bytes = mesh.positions.len() as u64 * gbuffer::VERTEX_STRIDE as u64 + mesh.indices.len() as u64 * 4;
        let budget = (limits.max_gpu_memory_mib << 20).min(self.gpu.largest_device_heap());
        let (width, height, needs) = (planned.inner.width, planned.inner.height, planned.needs);
        let tile = tiles::tile_for(&planned, 2 * mesh_bytes, budget)?;
        let targets = tiles::largest_bytes(width, height, planned.n, &needs, tile);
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
        let whole = vk::Rect2D { offset: vk::Offset2D::default(), extent: window.extent };
        let window = crate::frame::Present { image: window, area: whole };
        self.render_to_window_with(mesh, params, window, None, acquired, rendered)
    }

    /// `render_to_window` into the rectangle `window.area` of the window's image (the
    /// frame is `params`' size: the viewer's 3D view beside its panel), with the viewer's
    /// `panel` drawn over the window's image after the present blit (frame.rs), in a
    /// viewer scope of its own ("panel").
    pub fn render_to_window_with(
        &mut self,
        mesh: &GpuMesh,
        params: &RenderParams,
        window: crate::frame::Present,
        panel: Option<&dyn crate::frame::Overlay>,
        acquired: vk::Semaphore,
        rendered: vk::Semaphore,
    ) -> Result<(FrameTimes, FrameListing)> {
        let planned = Planned::new(params, false)?;
        let to = FrameUse { window: Some(window), panel, stats: self.window_stats, ..FrameUse::default() };
        let listing = self.record_frame(mesh, &planned, to)?.listing;
        let wait = (acquired, vk::PipelineStageFlags2::ALL_TRANSFER);
        self.slot.commands.submit_and_wait_on("a frame shown in the window", Some(wait), Some(rendered))?;
        let times = self.slot.timer.read()?;
        crate::gpu::trace::gpu_frame(&self.gpu, &times);
        Ok((times, listing))
    }

    /// (Re)makes the targets for `planned`'s size (or `tile`'s rectangle of it), writes
    /// the uniforms and records its frame (presenting into `window` when given) into the
    /// command buffer.
    fn record_frame(&mut self, mesh: &GpuMesh, planned: &Planned, to: FrameUse) -> Result<RecordedFrame> {
        let FrameUse { window, panel, probe, readback, tile, stats } = to;
        let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Record, "a frame");
        let (n, params, read_buffers) = (planned.n, &planned.inner, planned.needs.read_buffers);
        let (width, height) = tile.map(|t| (t.rect.width, t.rect.height)).unwrap_or((params.width, params.height));
        let limit = self.gpu.properties.max_image_dimension_2d;
        if width > limit || height > limit {
            return Err(Error::usage(format!(
                "image size {width}x{height} exceeds this device's limit of {limit} pixels a side ({}); render it in tiles (--tile)",
                self.gpu.properties.name
            )));
        }
        let extent = vk::Extent2D { width, height };
        let plan = planned.plan();
        let needs = FrameNeeds { shown: window.is_some(), probed: probe.is_some(), ..planned.needs };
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
        let mut uniforms = FrameUniforms::new(params, &camera, &mesh.bounds);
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
            self.ensure_mesh_curvature(mesh, planned.outer.mesh_smoothing_radius(&mesh.bounds))?;
        }
        let shading = frame::prepare(&mut self.passes, &self.gpu, &plan, params.style.style, params.technique)?;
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
        listing.set_targets(targets.listed());
        self.slot.commands.end()?;
        Ok(RecordedFrame { camera, plan, listing })
    }

    /// Renders one frame of `mesh` with `params` (storing every float buffer, as for
    /// `--dump`) and reads back each target it wrote at the one pixel (`x`, `y`) of the
    /// passes' resolution (N times the image's under `--supersample N`): a 1x1 copy per
    /// target into one small buffer, not the whole images. The values are those
    /// `render` with `read_buffers` gives at that pixel.
    pub fn probe_pixel(&mut self, mesh: &GpuMesh, params: &RenderParams, x: u32, y: u32) -> Result<PixelValues> {
        let planned = Planned::new(params, false)?;
        let RecordedFrame { plan, .. } =
            self.record_frame(mesh, &planned, FrameUse { probe: Some((x, y)), ..FrameUse::default() })?;
        self.slot.commands.submit_and_wait("a probe of one pixel")?;
        self.probe.invalidate()?;
        let targets = self.slot.targets.as_ref().unwrap();
        let bytes = self.probe.mapped();
        let slot = crate::pixel_probe::SLOT_BYTES as usize;
        let values = targets::probed_targets(targets, &plan)
            .iter()
            .enumerate()
            .map(|(i, t)| TargetValue {
                target: targets::target_name(t),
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
        let planned = Planned::new(params, false)?;
        let started = std::time::Instant::now();
        let mut gpu_ms = Vec::with_capacity(frames as usize);
        for _ in 0..frames {
            self.record_frame(mesh, &planned, FrameUse::default())?;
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
        // The door: the parameters become the frame's plan here, once.
        let planned = Planned::new(outer, run.read_buffers)?;
        self.render_planned(mesh, &planned, run)
    }

    /// `render` of a planned frame: in one piece, or in tiles where it asks or must.
    fn render_planned(&mut self, mesh: &GpuMesh, planned: &Planned, run: &RunOptions) -> Result<RenderOutput> {
        let mesh_bytes = mesh.vertices.size + mesh.indices.size;
        match tiles::tile_for(planned, mesh_bytes, self.gpu.largest_device_heap())? {
            None => self.render_piece(mesh, planned, run, None),
            Some(core) => self.render_tiled(mesh, planned, run, core),
        }
    }

    /// Renders `planned`'s frame in tiles with cores of `core` output pixels (see `render`),
    /// assembled by tiles.rs.
    fn render_tiled(
        &mut self,
        mesh: &GpuMesh,
        planned: &Planned,
        run: &RunOptions,
        core: [u32; 2],
    ) -> Result<RenderOutput> {
        let (outer, inner, n) = (&planned.outer, &planned.inner, planned.n);
        let (iw, ih) = (inner.width, inner.height);
        let layout = tiles::layout(iw, ih, [core[0] * n, core[1] * n], frame::tile_halo(&planned.plan()), n);
        let mut whole = tiles::Whole::new([outer.width, outer.height], [iw, ih], n, run.frames);
        let mut last = None;
        for tile in &layout {
            let piece = self.render_piece(mesh, planned, run, Some(tile))?;
            let floats = [
                &piece.color_linear,
                &piece.normal_depth,
                &piece.enhanced,
                &piece.blurred,
                &piece.curvature,
                &piece.direction,
                &piece.mesh_curvature,
                &piece.radiance,
            ];
            whole.add(tile, &piece.color, floats, &piece.frame_times, &piece.wall_ms, &piece.timings);
            last = Some(piece);
        }
        let last = last.ok_or_else(|| Error::usage("a frame of no pixels"))?;
        let tiles::Whole { color, floats, summed, wall_ms, tiles: per_tile, .. } = whole;
        let [color_linear, normal_depth, enhanced, blurred, curvature, direction, mesh_curvature, radiance] = floats;
        Ok(RenderOutput {
            width: outer.width,
            height: outer.height,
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
            poisson_residuals: None, // never tiled (RenderParams::validate, tiles::tile_for)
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
        planned: &Planned,
        run: &RunOptions,
        tile: Option<&Tile>,
    ) -> Result<RenderOutput> {
        let n = planned.n;
        let to = FrameUse { readback: true, tile, stats: run.stats, ..FrameUse::default() };
        let recorded = self.record_frame(mesh, planned, to)?;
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
