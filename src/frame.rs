//! THE frame. Everything the GPU does for one image is recorded by `record` below, top to
//! bottom: the targets it renders into (targets.rs), the G-buffer, the technique's passes
//! (src/techniques/, one module each: the rows of `techniques::TECHNIQUES` its plan runs),
//! the shading, the post-shading stage, the viewer's present step and the read-back, each
//! pass inside its timing scope, with where each image goes before the pass that uses it
//! (the barriers).
//!
//! ```text
//!  mesh ─► [gbuffer] render pass ─► normal_depth (RGBA32F: n.xyz, linear depth; 0 = background)
//!          (+ mesh_curvature, R32F: the mesh's k1 + k2, for --estimator mesh|blend and its view)
//!  the technique before the shading (techniques/gbs.rs, light_warping.rs, exaggerated.rs):
//!          normal_depth ─► [its passes] ─► what the shading reads
//!  staged: normal_depth, n', k, ... ─► [shade] fullscreen ─► color (RGBA8 sRGB)
//!  fused:  normal_depth, n', row sums ─► [curvature_v+shade] fullscreen ─► color
//!  post-shading stage (FramePlan::post_shading; techniques/unsharp.rs, gradient.rs), after
//!          either layout's shading, which then writes its linear radiance to `radiance`:
//!          radiance, normal_depth ─► [the technique's passes] ─► its result
//!          ─► [composite] fullscreen, clamped to [0, 1] ─► color (+ color_linear when read back)
//!  gbshade view: color ─► [present] blit ─► the window's swapchain image (the viewer's
//!          step: timed in a scope of its own, never counted in the technique's frame)
//!          ─► [panel] the viewer's egui panel drawn over it (a viewer step likewise)
//!  color (+ the float buffers when asked) ─► copies to host-visible readback buffers
//!          (not for a frame shown in the window: nothing on the host reads it)
//!  probe (Renderer::probe_pixel): every target written ─► a 1x1 copy each into one small
//!          host-visible buffer, instead of the whole images
//! ```
//!
//! `FramePlan` says which passes run: with `--technique none` or `--normal-mode none` the
//! enhancement passes are skipped, not run as no-ops, so the baselines are timed without
//! them. Every image remembers its last use (gpu/sync.rs), so the barriers here name only
//! where an image goes next, and one that needs no barrier (a skipped pass's output, a read
//! after a read the last write was made visible to) records nothing.
//! `gbshade render --print-frame` prints what this function recorded.

use crate::error::Result;
use crate::gpu::commands::copy_image_to_buffer;
use crate::gpu::recorder::{Recorder, Slot};
use crate::gpu::sync::{self, Use};
use crate::gpu::{Buffer, Gpu, Image};
use crate::params::{Style, Technique};
use crate::passes::{GpuMesh, Passes};
use crate::targets::image_name;
use crate::techniques::{self, Recorded, Shading, Step};
use ash::vk;
use std::sync::Arc;

pub use crate::params::{FrameNeeds, FramePlan};
pub use crate::targets::{probed_targets, target_name, Target2d, TargetSize, Targets, CURVATURE_K_FORMAT};
pub use crate::techniques::{specialization, tile_halo};

/// Makes the pipelines a frame of `plan` records (on first use): each of its techniques'
/// passes, specialized (each pass keeps only the constants its shader declares), the
/// composite where the post-shading stage runs, and the shading pipeline (the fused
/// layout's pass or the staged one's, for `style` and `technique`), which it returns for
/// `FrameInputs::shading`.
pub fn prepare(
    passes: &mut Passes,
    gpu: &Arc<Gpu>,
    plan: &FramePlan,
    style: Style,
    technique: Technique,
) -> Result<vk::Pipeline> {
    let spec = specialization(plan);
    for t in techniques::of(plan) {
        (t.prepare)(passes, gpu, plan, spec)?;
    }
    if plan.post_shading.is_some() {
        passes.composite.prepare(gpu, style, technique, spec)?;
    }
    let shade = if plan.fused { &mut passes.curvature_v_shade } else { &mut passes.shade };
    shade.prepare(gpu, style, technique, spec)
}

/// What varies from frame to frame besides the targets.
pub struct FrameInputs<'a> {
    /// The uploaded mesh.
    pub mesh: &'a GpuMesh,
    /// Set 0 of every pass: the frame uniforms.
    pub globals: vk::DescriptorSet,
    /// Which optional passes run.
    pub plan: FramePlan,
    /// --technique gradient: the Poisson solver's anchor weight eps (--gradient-anchor).
    pub gradient_anchor: f32,
    /// Also copy the float buffers (G-buffer, n', n_s, curvature, direction) to the host.
    pub read_buffers: bool,
    /// Also copy the linear colour to the host (the supersampled image filtered down on
    /// the host); implied by `read_buffers`.
    pub read_linear_color: bool,
    /// The shading pipeline for this frame's style, technique and layout (ShadePass::prepare).
    pub shading: vk::Pipeline,
    /// The window's acquired swapchain image and the part of it the frame fills, when
    /// the frame is shown (`gbshade view`).
    pub present: Option<Present<'a>>,
    /// What the viewer draws over the window's image after the present blit (its panel).
    pub panel: Option<&'a dyn Overlay>,
    /// A one-pixel readback of every target written instead of the whole-image copies
    /// (`Renderer::probe_pixel`).
    pub probe: Option<PixelProbe<'a>>,
    /// Copy the colour (and what `read_buffers` asks) to the host; false for a frame
    /// nobody on the host reads (shown in the window, or timed as `render`'s frame rate
    /// by `Renderer::render_unread`).
    pub readback: bool,
}

/// Where a shown frame goes: the window's acquired image, and the rectangle of it the
/// frame fills (`gbshade view`'s 3D view: the part of the window beside its panel, the
/// frame rendered at that size, so the window shows `render`'s pixels there).
#[derive(Clone, Copy)]
pub struct Present<'a> {
    /// The swapchain image.
    pub image: &'a Image,
    /// The rectangle of it the colour image is blitted to.
    pub area: vk::Rect2D,
}

/// Draws over the window's image, inside a dynamic rendering of it (colour attachment,
/// loaded and stored): the viewer's panel. Lives above the frame (src/cli/view/), which
/// knows only that it draws.
pub trait Overlay {
    /// Records the drawing into `cmd`, between the begin and the end of the rendering
    /// into `window`.
    fn record(&self, cmd: vk::CommandBuffer, window: &Image) -> Result<()>;
}

/// Where a one-pixel probe reads: the pixel (at the passes' resolution) and the small
/// host-visible buffer that gets one `pixel_probe::SLOT_BYTES` slot per target of
/// `probed_targets`, in its order.
pub struct PixelProbe<'a> {
    /// The pixel, from the top left.
    pub pixel: vk::Offset2D,
    /// The host-visible buffer the texels are copied into.
    pub buffer: &'a Buffer,
}

impl FrameInputs<'_> {
    /// What these inputs need of the targets (`Targets::new`).
    pub fn needs(&self) -> FrameNeeds {
        FrameNeeds {
            plan: self.plan,
            read_buffers: self.read_buffers,
            read_linear_color: self.read_linear_color,
            shown: self.present.is_some(),
            probed: self.probe.is_some(),
        }
    }
}

/// Records one whole frame.
pub fn record(rec: &mut Recorder, passes: &Passes, t: &Targets, inputs: &FrameInputs) -> Result<()> {
    use sync::{COLOR_ATTACHMENT, DEPTH_ATTACHMENT, FRAGMENT_READ, FRAGMENT_WRITE, SHADER_READ, STORAGE};
    let plan = inputs.plan;
    let (nd, depth, color, mesh_k) = (&t.normal_depth.image, &t.depth.image, &t.color.image, &t.mesh_curvature.image);
    let linear = &t.color_linear.image;
    // Where the shading writes its linear colour: the post-shading stage's input when it
    // runs, else the read-back's linear colour.
    let shaded = if plan.post_shading.is_some() { &t.radiance.image } else { linear };

    // Every target starts the frame discarded, once all earlier work on the queue is done
    // with it, in the layout of its first use. The storage images go to GENERAL for any
    // shader use: a skipped pass leaves its output unwritten but in the layout the shading
    // pass's descriptors name.
    rec.discard(&[(nd, COLOR_ATTACHMENT), (depth, DEPTH_ATTACHMENT), (color, COLOR_ATTACHMENT)]);
    // The mesh's curvature is drawn only for the estimators and the view that read it;
    // otherwise it waits in GENERAL, bound but unread by the curvature's column sums.
    let mesh_channel = plan.draws_mesh_curvature();
    rec.discard(&[(mesh_k, if mesh_channel { COLOR_ATTACHMENT } else { STORAGE })]);
    let mut storage: Vec<&Image> = [&t.partial, &t.enhanced, &t.blurred, &t.curvature_a, &t.curvature_b]
        .into_iter()
        .chain([&t.curvature_k, &t.curvature, &t.direction, &t.color_linear])
        .map(|target| &target.image)
        .collect();
    // The post-shading stage's and exaggerated shading's targets are bound by their own
    // passes only: the other frames leave them alone.
    if plan.post_shading.is_some() {
        storage.extend([&t.radiance.image, &t.unsharp_rows.image, &t.post_radiance.image]);
    }
    if plan.exaggerated_scales > 0 {
        storage.extend(t.scales.iter().map(|s| &s.image).chain([&t.exaggerated.image]));
    }
    rec.discard(&storage.iter().map(|&image| (image, STORAGE)).collect::<Vec<_>>());
    // Where a recording of one pass alone must leave every target (Recorder::isolating).
    let starts: Vec<_> =
        [nd, depth, mesh_k, color].iter().chain(&storage).map(|&i| (i, i.state.get().last.layout)).collect();

    // Pass 1: G-buffer (with the mesh's curvature as a second attachment for the mesh and
    // blend estimators and its view only: the others do not pay for its bandwidth).
    rec.to(&[(nd, COLOR_ATTACHMENT), (depth, DEPTH_ATTACHMENT)]);
    if mesh_channel {
        rec.to(&[(mesh_k, COLOR_ATTACHMENT)]);
        let framebuffer = t.gbuffer_mesh_framebuffer.as_ref().ok_or_else(|| {
            crate::error::Error::Device("the targets were allocated without the mesh's curvature".into())
        })?;
        passes.gbuffer.record(rec, framebuffer, inputs.globals, inputs.mesh, (nd, depth, Some(mesh_k)))?;
    } else {
        passes.gbuffer.record(rec, &t.gbuffer_framebuffer, inputs.globals, inputs.mesh, (nd, depth, None))?;
    }
    rec.to(&[(nd, SHADER_READ)]);

    // The technique's passes (passes 2 to 4 for GBS), then pass 5, the shading, on what
    // they left: staged, or fused with the curvature's column sums.
    let step = Step {
        passes,
        t,
        plan,
        globals: inputs.globals,
        extent: t.extent,
        spec: techniques::specialization(&plan),
        gradient_anchor: inputs.gradient_anchor,
    };
    let (technique, post_shading) = techniques::staged(&plan);
    let Recorded::Shading(shading) = (technique.record)(rec, &step)? else {
        return Err(crate::error::Error::Device(format!("{} left nothing to shade", technique.name)));
    };
    let framebuffer = &t.shade_framebuffer;
    match shading {
        Shading::Fused { normals, rows: [rows_a, rows_b], mesh_k, curvature, direction } => {
            rec.to(&[
                (rows_a, FRAGMENT_READ),
                (rows_b, FRAGMENT_READ),
                (mesh_k, FRAGMENT_READ),
                (color, COLOR_ATTACHMENT),
            ]);
            rec.to(&[(curvature, FRAGMENT_WRITE), (direction, FRAGMENT_WRITE), (shaded, FRAGMENT_WRITE)]);
            let images = [nd, normals, rows_a, rows_b, mesh_k, curvature, direction, shaded];
            passes.curvature_v_shade.record(rec, inputs.shading, framebuffer, inputs.globals, &images, color)?;
        }
        Shading::Staged { normals, k, fifth, direction } => {
            rec.to(&[(k, FRAGMENT_READ), (color, COLOR_ATTACHMENT), (shaded, FRAGMENT_WRITE)]);
            rec.to(&[(fifth, FRAGMENT_READ), (direction, FRAGMENT_READ)]);
            let images = [nd, normals, k, shaded, fifth, direction];
            passes.shade.record(rec, inputs.shading, framebuffer, inputs.globals, &images, color)?;
        }
    }

    // The post-shading stage, where the plan runs it: the technique's compute passes on the
    // shaded radiance (and the G-buffer, for their depth-aware weights), then the composite,
    // which clamps their linear result into the colour target and, when the linear colour
    // is read back, into `color_linear`.
    if let Some(stage) = post_shading {
        rec.to(&[(shaded, sync::COMPUTE_READ)]);
        let Recorded::Radiance(result) = (stage.record)(rec, &step)? else {
            return Err(crate::error::Error::Device(format!("{} left no radiance", stage.name)));
        };
        rec.to(&[(result, FRAGMENT_READ), (color, COLOR_ATTACHMENT), (linear, FRAGMENT_WRITE)]);
        let pipeline = passes.composite.single()?;
        passes.composite.record(rec, pipeline, framebuffer, inputs.globals, &[result, linear], color)?;
    }

    // The viewer's step: the colour image to the window's image, its old contents
    // discarded (the acquire's semaphore, waited for before this, orders it after the
    // presentation engine's read), then handed to the present.
    if let Some(Present { image: window, area }) = inputs.present {
        rec.discard(&[(window, sync::BLIT_WRITE)]);
        rec.to(&[(color, sync::BLIT_READ), (window, sync::BLIT_WRITE)]);
        let bound = [(Slot::read("color"), color, sync::BLIT_READ), (Slot::write("window"), window, sync::BLIT_WRITE)];
        let gpu = rec.gpu;
        rec.viewer_pass("present", "blit", &bound, |cmd| blit(gpu, cmd, color, window, area))?;
        // The viewer's panel over the blitted image, blended onto it (where the window's
        // images can be drawn into: they have a view).
        if let Some(panel) = inputs.panel.filter(|_| window.view != vk::ImageView::null()) {
            rec.to(&[(window, COLOR_ATTACHMENT)]);
            let bound = [(Slot::write("window"), window, COLOR_ATTACHMENT)];
            rec.viewer_pass("panel", "egui", &bound, |cmd| draw_over(gpu, cmd, window, panel))?.transpose()?;
        }
        rec.to(&[(window, sync::PRESENT)]);
    }

    // Readback (not a pass of the technique, so outside the timing scopes). A frame shown
    // in a window is read by nobody on the host: it copies nothing.
    if let Some(probe) = &inputs.probe {
        record_probe(rec, &probed_targets(t, &plan), probe);
    } else if inputs.readback {
        // The techniques' own copies (--technique gradient: the solver's residual per cycle).
        for technique in techniques::of(&plan) {
            (technique.read_back)(rec, &step);
        }
        record_readback(rec, &t.read_back(&inputs.needs())?);
    }
    rec.restore(&starts);
    Ok(())
}

/// The read-back's step: each of `copies` into its host-visible buffer (untimed).
fn record_readback(rec: &mut Recorder, copies: &[&Target2d]) {
    let to_copy: Vec<(&Image, Use)> = copies.iter().map(|c| (&c.image, sync::TRANSFER_READ)).collect();
    rec.to(&to_copy);
    let buffers: Vec<&Buffer> = copies.iter().map(|c| c.readback.as_ref().expect("read back")).collect();
    for b in &buffers {
        sync::forget(b); // the host read the previous frame's copy before this submission
    }
    rec.buffers_to(&buffers.iter().map(|&b| (b, sync::TRANSFER_WRITE)).collect::<Vec<_>>());
    let bound: Vec<_> = to_copy.iter().map(|&(image, u)| (Slot::read(image_name(image)), image, u)).collect();
    let gpu = rec.gpu;
    rec.untimed("readback", "copy", &bound, |cmd| {
        for c in copies {
            copy_image_to_buffer(gpu, cmd, &c.image, c.readback.as_ref().expect("read back"));
        }
    });
    rec.buffers_to(&buffers.iter().map(|&b| (b, sync::HOST_READ)).collect::<Vec<_>>());
}

/// The probe's step: a 1x1 copy of each of `targets` at the probe's pixel into its slot of
/// the probe buffer (untimed, like the readback it replaces).
fn record_probe(rec: &mut Recorder, targets: &[&Target2d], probe: &PixelProbe) {
    let to_copy: Vec<(&Image, Use)> = targets.iter().map(|c| (&c.image, sync::TRANSFER_READ)).collect();
    rec.to(&to_copy);
    sync::forget(probe.buffer); // the host read the previous probe before this submission
    rec.buffers_to(&[(probe.buffer, sync::TRANSFER_WRITE)]);
    let bound: Vec<_> = to_copy.iter().map(|&(image, u)| (Slot::read(image_name(image)), image, u)).collect();
    let gpu = rec.gpu;
    rec.untimed("probe", "copy", &bound, |cmd| {
        for (slot, c) in targets.iter().enumerate() {
            let region = vk::BufferImageCopy::default()
                .buffer_offset(slot as u64 * crate::pixel_probe::SLOT_BYTES)
                .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(c.image.aspect).layer_count(1))
                .image_offset(vk::Offset3D { x: probe.pixel.x, y: probe.pixel.y, z: 0 })
                .image_extent(vk::Extent3D { width: 1, height: 1, depth: 1 });
            let (image, buffer) = (c.image.raw, probe.buffer.raw);
            unsafe {
                gpu.device.cmd_copy_image_to_buffer(
                    cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer,
                    &[region],
                )
            };
        }
    });
    rec.buffers_to(&[(probe.buffer, sync::HOST_READ)]);
}

/// Blits the whole of `from` (TRANSFER_SRC_OPTIMAL) onto the rectangle `area` of `to`
/// (TRANSFER_DST_OPTIMAL): the codes as they are where both are sRGB and the same size
/// (nearest); filtered where the sizes differ (`--supersample`, approximated on screen).
fn blit(gpu: &Gpu, cmd: vk::CommandBuffer, from: &Image, to: &Image, area: vk::Rect2D) {
    let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let (x, y) = (area.offset.x, area.offset.y);
    let (w, h) = (area.extent.width as i32, area.extent.height as i32);
    let region = vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(from.extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D { x, y, z: 0 }, vk::Offset3D { x: x + w, y: y + h, z: 1 }]);
    let filter = if from.extent == area.extent { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
    unsafe {
        gpu.device.cmd_blit_image(
            cmd,
            from.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            to.raw,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
            filter,
        )
    };
}

/// Records `overlay` inside a dynamic rendering of `window` (COLOR_ATTACHMENT_OPTIMAL) that
/// keeps what the blit wrote.
fn draw_over(gpu: &Gpu, cmd: vk::CommandBuffer, window: &Image, overlay: &dyn Overlay) -> Result<()> {
    let attachments = [vk::RenderingAttachmentInfo::default()
        .image_view(window.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)];
    let info = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: window.extent })
        .layer_count(1)
        .color_attachments(&attachments);
    unsafe { gpu.vk13.cmd_begin_rendering(cmd, &info) };
    let drawn = overlay.record(cmd, window);
    unsafe { gpu.vk13.cmd_end_rendering(cmd) };
    drawn
}
