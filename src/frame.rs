//! THE frame. Everything the GPU does for one image is recorded by `record` below, top to
//! bottom: the targets it renders into, each pass in order inside its timing scope, the
//! barrier (with its layout transitions) between each pair, and the readback copies.
//!
//! ```text
//!  mesh ─► [gbuffer] render pass ─► normal_depth (RGBA32F: n.xyz, linear depth; 0 = background)
//!  normal_depth ─► [blur_h] ─► partial (horizontal Gaussian sums)
//!  normal_depth, partial ─► [blur_v+enhance] ─► enhanced (n'.xyz, depth) (+ blurred n_s for --dump)
//!  enhanced (or normal_depth) ─► [curvature] ─► curvature (k, k_u, k_v, w), direction (u.xy)
//!  normal_depth, enhanced (or normal_depth), curvature ─► [shade] fullscreen ─► color (RGBA8 sRGB)
//!  color (+ the float buffers when asked) ─► copies to host-visible readback buffers
//! ```
//!
//! `FramePlan` says which of the middle passes run: with `--technique none` or
//! `--normal-mode none` the enhancement passes are skipped, not run as no-ops, so the
//! baselines are timed without them.

use crate::error::Result;
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::sync::{self, Use};
use crate::gpu::{pipeline, Buffer, Gpu, GpuTimer, Image, MemoryLocation, Owned};
use crate::params::{NormalMode, RenderParams, Style, Technique};
use crate::passes::gbuffer::{DEPTH_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{ComputePass, GBufferPass, GpuMesh, ShadePass};
use ash::vk;
use std::sync::Arc;

/// The passes' pipelines: created once, independent of image size.
pub struct Passes {
    pub gbuffer: GBufferPass,
    pub blur_h: ComputePass,
    pub blur_v_enhance: ComputePass,
    pub curvature: ComputePass,
    pub shade: ShadePass,
}

/// Which optional passes a frame runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct FramePlan {
    /// blur_h and blur_v+enhance: n' differs from n.
    pub enhance: bool,
    /// curvature: k is used by the shading or shown.
    pub curvature: bool,
}

impl FramePlan {
    pub fn for_params(params: &RenderParams) -> FramePlan {
        let scales = matches!(params.technique, Technique::Gbs | Technique::Rs);
        FramePlan {
            enhance: params.effective_normal_mode() != NormalMode::None,
            curvature: scales || params.style.style == Style::Curvature,
        }
    }
}

/// Host-visible copies of the targets, filled at the end of every frame.
pub struct Readbacks {
    pub color: Buffer,
    pub normal_depth: Buffer,
    pub enhanced: Buffer,
    pub blurred: Buffer,
    pub curvature: Buffer,
    pub direction: Buffer,
}

/// Everything a frame renders into, for one image size.
pub struct Targets {
    pub extent: vk::Extent2D,
    /// G-buffer: view-space normal in xyz, linear depth in w; (0, 0, 0, 0) is background.
    pub normal_depth: Image,
    pub depth: Image,
    /// Horizontal blur sums (sum w m (n - n_c), sum w m).
    pub partial: Image,
    /// Enhanced normal n' in xyz, linear depth in w.
    pub enhanced: Image,
    /// Blurred normal n_s in xyz, linear depth in w; written only when the float buffers
    /// are read back (FLAG_WRITE_BLURRED).
    pub blurred: Image,
    /// k, k_u, k_v (per pixel, before tanh), w.
    pub curvature: Image,
    /// Unit direction of k_u in view x, y.
    pub direction: Image,
    pub color: Image,
    pub readbacks: Readbacks,
    gbuffer_framebuffer: Owned<vk::Framebuffer>,
    shade_framebuffer: Owned<vk::Framebuffer>,
    sets: TargetSets,
    _descriptor_pool: Owned<vk::DescriptorPool>,
}

/// The passes' image bindings, for both sources of the normals where that varies.
struct TargetSets {
    blur_h: vk::DescriptorSet,
    blur_v_enhance: vk::DescriptorSet,
    curvature_of_n: vk::DescriptorSet,
    curvature_of_enhanced: vk::DescriptorSet,
    shade_with_n: vk::DescriptorSet,
    shade_with_enhanced: vk::DescriptorSet,
}

impl Targets {
    /// The bytes a frame's targets and readback buffers take at this size.
    pub fn bytes(width: u32, height: u32) -> u64 {
        let pixels = width as u64 * height as u64;
        // Six RGBA32F images, depth, colour; readbacks: colour and five float buffers.
        pixels * (6 * 16 + 4 + 4) + pixels * (4 + 5 * 16)
    }

    pub fn new(gpu: &Arc<Gpu>, passes: &Passes, extent: vk::Extent2D) -> Result<Targets> {
        use vk::ImageUsageFlags as U;
        let color_aspect = vk::ImageAspectFlags::COLOR;
        let float_image = |name: &str, extra: U| {
            Image::new_2d(gpu, name, extent, NORMAL_DEPTH_FORMAT, U::STORAGE | U::TRANSFER_SRC | extra, color_aspect)
        };
        let normal_depth = float_image("normal_depth", U::COLOR_ATTACHMENT)?;
        let depth = Image::new_2d(
            gpu,
            "depth",
            extent,
            DEPTH_FORMAT,
            U::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let partial = float_image("partial", U::empty())?;
        let enhanced = float_image("enhanced", U::empty())?;
        let blurred = float_image("blurred", U::empty())?;
        let curvature = float_image("curvature", U::empty())?;
        let direction = float_image("direction", U::empty())?;
        let color =
            Image::new_2d(gpu, "color", extent, COLOR_FORMAT, U::COLOR_ATTACHMENT | U::TRANSFER_SRC, color_aspect)?;

        let pixels = extent.width as u64 * extent.height as u64;
        let readback = |name: &str, bytes_per_pixel: u64| {
            Buffer::new(
                gpu,
                name,
                pixels * bytes_per_pixel,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )
        };
        let readbacks = Readbacks {
            color: readback("color.readback", 4)?,
            normal_depth: readback("normal_depth.readback", 16)?,
            enhanced: readback("enhanced.readback", 16)?,
            blurred: readback("blurred.readback", 16)?,
            curvature: readback("curvature.readback", 16)?,
            direction: readback("direction.readback", 16)?,
        };

        let gbuffer_framebuffer = pipeline::framebuffer(
            gpu,
            "gbuffer.framebuffer",
            &passes.gbuffer.render_pass,
            &[normal_depth.view, depth.view],
            extent,
        )?;
        let shade_framebuffer =
            pipeline::framebuffer(gpu, "shade.framebuffer", &passes.shade.render_pass, &[color.view], extent)?;
        let pool = descriptors::pool(gpu, "targets.descriptors", 6, 4)?;
        let set =
            |layout: &Owned<vk::DescriptorSetLayout>, name: &str, images: &[&Image]| -> Result<vk::DescriptorSet> {
                let s = descriptors::allocate(gpu, &pool, layout, name)?;
                descriptors::write(gpu, s, &images.iter().map(|i| Resource::Storage(i)).collect::<Vec<_>>());
                Ok(s)
            };
        let sets = TargetSets {
            blur_h: set(&passes.blur_h.images, "blur_h.images", &[&normal_depth, &partial])?,
            blur_v_enhance: set(
                &passes.blur_v_enhance.images,
                "blur_v+enhance.images",
                &[&normal_depth, &partial, &enhanced, &blurred],
            )?,
            curvature_of_n: set(
                &passes.curvature.images,
                "curvature.images(n)",
                &[&normal_depth, &curvature, &direction],
            )?,
            curvature_of_enhanced: set(
                &passes.curvature.images,
                "curvature.images(n')",
                &[&enhanced, &curvature, &direction],
            )?,
            shade_with_n: set(&passes.shade.inputs, "shade.inputs(n)", &[&normal_depth, &normal_depth, &curvature])?,
            shade_with_enhanced: set(
                &passes.shade.inputs,
                "shade.inputs(n')",
                &[&normal_depth, &enhanced, &curvature],
            )?,
        };
        Ok(Targets {
            extent,
            normal_depth,
            depth,
            partial,
            enhanced,
            blurred,
            curvature,
            direction,
            color,
            readbacks,
            gbuffer_framebuffer,
            shade_framebuffer,
            sets,
            _descriptor_pool: pool,
        })
    }
}

/// What varies from frame to frame besides the targets.
pub struct FrameInputs<'a> {
    pub mesh: &'a GpuMesh,
    /// Set 0 of every pass: the frame uniforms.
    pub globals: vk::DescriptorSet,
    pub plan: FramePlan,
    /// Also copy the float buffers (G-buffer, n', n_s, curvature, direction) to the host.
    pub read_buffers: bool,
    /// The shading pipeline (prepared by the caller).
    pub shading: (Style, Technique),
}

/// Read by compute shaders and the shading pass alike.
const SHADER_READ: Use = Use {
    stage: vk::PipelineStageFlags2::from_raw(
        vk::PipelineStageFlags2::COMPUTE_SHADER.as_raw() | vk::PipelineStageFlags2::FRAGMENT_SHADER.as_raw(),
    ),
    access: vk::AccessFlags2::SHADER_STORAGE_READ,
    layout: vk::ImageLayout::GENERAL,
};

/// Records one whole frame into `cmd`.
pub fn record(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    timer: &mut GpuTimer,
    passes: &Passes,
    t: &Targets,
    inputs: &FrameInputs,
) -> Result<()> {
    use vk::PipelineStageFlags2 as Stage;
    let plan = inputs.plan;
    let globals = inputs.globals;
    // The previous frame's last use of any target: a shader read or a readback copy.
    let previous = Use::discard_after(Stage::COMPUTE_SHADER | Stage::FRAGMENT_SHADER | Stage::COPY);
    timer.reset(cmd);

    // Every target starts the frame discarded, once the previous frame (submitted on the
    // same queue) has finished with it. The middle targets go straight to GENERAL: a
    // skipped pass leaves its target unwritten but in the layout its descriptors name.
    sync::barrier(
        gpu,
        cmd,
        &[
            sync::image(&t.normal_depth, previous, sync::COLOR_ATTACHMENT),
            sync::image(&t.depth, Use::discard_after(Stage::LATE_FRAGMENT_TESTS), sync::DEPTH_ATTACHMENT),
            sync::image(&t.partial, previous, sync::COMPUTE_WRITE),
            sync::image(&t.enhanced, previous, sync::COMPUTE_WRITE),
            sync::image(&t.blurred, previous, sync::COMPUTE_WRITE),
            sync::image(&t.curvature, previous, sync::COMPUTE_WRITE),
            sync::image(&t.direction, previous, sync::COMPUTE_WRITE),
            sync::image(&t.color, previous, sync::COLOR_ATTACHMENT),
        ],
        &[],
    );

    // Pass 1: G-buffer.
    timer.scope(cmd, "gbuffer", || {
        passes.gbuffer.record(gpu, cmd, &t.gbuffer_framebuffer, t.extent, globals, inputs.mesh)
    });
    sync::barrier(gpu, cmd, &[sync::image(&t.normal_depth, sync::COLOR_ATTACHMENT, SHADER_READ)], &[]);

    // Passes 2 and 3: normal blur, then its vertical half fused with the enhancement.
    if plan.enhance {
        timer.scope(cmd, passes.blur_h.name, || passes.blur_h.record(gpu, cmd, globals, t.sets.blur_h, t.extent));
        sync::barrier(gpu, cmd, &[sync::image(&t.partial, sync::COMPUTE_WRITE, sync::COMPUTE_READ)], &[]);
        timer.scope(cmd, passes.blur_v_enhance.name, || {
            passes.blur_v_enhance.record(gpu, cmd, globals, t.sets.blur_v_enhance, t.extent)
        });
        sync::barrier(
            gpu,
            cmd,
            &[
                sync::image(&t.enhanced, sync::COMPUTE_WRITE, SHADER_READ),
                sync::image(&t.blurred, sync::COMPUTE_WRITE, SHADER_READ),
            ],
            &[],
        );
    }

    // Pass 4: curvature, of n' when it was computed, else of n.
    if plan.curvature {
        let set = if plan.enhance { t.sets.curvature_of_enhanced } else { t.sets.curvature_of_n };
        timer.scope(cmd, passes.curvature.name, || passes.curvature.record(gpu, cmd, globals, set, t.extent));
    }
    // Curvature written (or, skipped, left unread) -> read by the shading pass.
    sync::barrier(
        gpu,
        cmd,
        &[
            sync::image(&t.curvature, sync::COMPUTE_WRITE, sync::FRAGMENT_READ),
            sync::image(&t.direction, sync::COMPUTE_WRITE, SHADER_READ),
        ],
        &[],
    );

    // Pass 5: shading.
    let shade_set = if plan.enhance { t.sets.shade_with_enhanced } else { t.sets.shade_with_n };
    timer.scope(cmd, "shade", || {
        passes.shade.record(gpu, cmd, &t.shade_framebuffer, t.extent, globals, shade_set, inputs.shading)
    })?;

    // Readback (not a pass of the technique, so outside the timing scopes).
    let r = &t.readbacks;
    let mut copies = vec![(&t.color, &r.color, sync::COLOR_ATTACHMENT)];
    if inputs.read_buffers {
        copies.extend([
            (&t.normal_depth, &r.normal_depth, SHADER_READ),
            (&t.enhanced, &r.enhanced, SHADER_READ),
            (&t.blurred, &r.blurred, SHADER_READ),
            (&t.curvature, &r.curvature, sync::FRAGMENT_READ),
            (&t.direction, &r.direction, SHADER_READ),
        ]);
    }
    let to_copy: Vec<_> =
        copies.iter().map(|(image, _, from)| sync::image(image, *from, sync::TRANSFER_READ)).collect();
    sync::barrier(gpu, cmd, &to_copy, &[]);
    for (image, buffer, _) in &copies {
        copy_to_buffer(gpu, cmd, image, buffer);
    }
    let to_host: Vec<_> =
        copies.iter().map(|(_, buffer, _)| sync::buffer(buffer, sync::TRANSFER_WRITE, sync::HOST_READ)).collect();
    sync::barrier(gpu, cmd, &[], &to_host);
    Ok(())
}

/// Copies the whole of `image` (in TRANSFER_SRC_OPTIMAL) into `buffer`, tightly packed.
fn copy_to_buffer(gpu: &Gpu, cmd: vk::CommandBuffer, image: &Image, buffer: &Buffer) {
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).layer_count(1))
        .image_extent(vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 });
    unsafe {
        gpu.device.cmd_copy_image_to_buffer(
            cmd,
            image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw,
            &[region],
        )
    };
}
