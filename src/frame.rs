//! THE frame. Everything the GPU does for one image is recorded by `record` below, top to
//! bottom: the targets it renders into, each pass in order inside its timing scope, the
//! barrier (with its layout transitions) between each pair, and the readback copies.
//!
//! ```text
//!   mesh ──► [gbuffer]  render pass, 1 subpass ──► normal_depth (RGBA32F: n.xyz, linear depth)
//!                                                  depth (D32, visibility only)
//!   normal_depth ──► [shade]  fullscreen triangle ──► color (RGBA8 sRGB)
//!   color, normal_depth ──► copies to host-visible readback buffers
//! ```

use crate::error::Result;
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::sync::{self, Use};
use crate::gpu::{pipeline, Buffer, Gpu, GpuTimer, Image, MemoryLocation, Owned};
use crate::passes::gbuffer::{DEPTH_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{GBufferPass, GpuMesh, ShadePass};
use ash::vk;
use std::sync::Arc;

/// The passes' pipelines: created once, independent of image size.
pub struct Passes {
    pub gbuffer: GBufferPass,
    pub shade: ShadePass,
}

/// Everything a frame renders into, for one image size.
pub struct Targets {
    pub extent: vk::Extent2D,
    /// G-buffer: view-space normal in xyz, linear depth in w; (0, 0, 0, 0) is background.
    pub normal_depth: Image,
    pub depth: Image,
    pub color: Image,
    pub color_readback: Buffer,
    pub normal_depth_readback: Buffer,
    gbuffer_framebuffer: Owned<vk::Framebuffer>,
    shade_framebuffer: Owned<vk::Framebuffer>,
    shade_inputs: vk::DescriptorSet,
    _descriptor_pool: Owned<vk::DescriptorPool>,
}

impl Targets {
    pub fn new(gpu: &Arc<Gpu>, passes: &Passes, extent: vk::Extent2D) -> Result<Targets> {
        use vk::ImageUsageFlags as U;
        let color_aspect = vk::ImageAspectFlags::COLOR;
        let normal_depth = Image::new_2d(gpu, "normal_depth", extent, NORMAL_DEPTH_FORMAT, U::COLOR_ATTACHMENT | U::STORAGE | U::TRANSFER_SRC, color_aspect)?;
        let depth = Image::new_2d(gpu, "depth", extent, DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT, vk::ImageAspectFlags::DEPTH)?;
        let color = Image::new_2d(gpu, "color", extent, COLOR_FORMAT, U::COLOR_ATTACHMENT | U::TRANSFER_SRC, color_aspect)?;
        let pixels = extent.width as u64 * extent.height as u64;
        let dst = vk::BufferUsageFlags::TRANSFER_DST;
        let color_readback = Buffer::new(gpu, "color.readback", pixels * 4, dst, MemoryLocation::GpuToCpu)?;
        let normal_depth_readback = Buffer::new(gpu, "normal_depth.readback", pixels * 16, dst, MemoryLocation::GpuToCpu)?;
        let gbuffer_framebuffer = pipeline::framebuffer(gpu, "gbuffer.framebuffer", &passes.gbuffer.render_pass, &[normal_depth.view, depth.view], extent)?;
        let shade_framebuffer = pipeline::framebuffer(gpu, "shade.framebuffer", &passes.shade.render_pass, &[color.view], extent)?;
        let pool = descriptors::pool(gpu, "targets.descriptors", 1, 4)?;
        let shade_inputs = descriptors::allocate(gpu, &pool, &passes.shade.inputs, "shade.inputs")?;
        descriptors::write(gpu, shade_inputs, &[Resource::Storage(&normal_depth)]);
        Ok(Targets {
            extent,
            normal_depth,
            depth,
            color,
            color_readback,
            normal_depth_readback,
            gbuffer_framebuffer,
            shade_framebuffer,
            shade_inputs,
            _descriptor_pool: pool,
        })
    }
}

/// What varies from frame to frame besides the targets.
pub struct FrameInputs<'a> {
    pub mesh: &'a GpuMesh,
    /// Set 0 of every pass: the frame uniforms.
    pub globals: vk::DescriptorSet,
    /// Also copy the G-buffer to `normal_depth_readback`.
    pub read_normal_depth: bool,
}

/// Records one whole frame into `cmd`.
pub fn record(gpu: &Gpu, cmd: vk::CommandBuffer, timer: &mut GpuTimer, passes: &Passes, t: &Targets, inputs: &FrameInputs) {
    use vk::PipelineStageFlags2 as Stage;
    timer.reset(cmd);

    // Each frame starts by discarding its targets, once the previous frame (submitted on
    // the same queue) has finished reading them.
    sync::barrier(gpu, cmd, &[
        sync::image(&t.normal_depth, Use::discard_after(Stage::FRAGMENT_SHADER | Stage::COPY), sync::COLOR_ATTACHMENT),
        sync::image(&t.depth, Use::discard_after(Stage::LATE_FRAGMENT_TESTS), sync::DEPTH_ATTACHMENT),
    ], &[]);

    // Pass 1: G-buffer.
    timer.scope(cmd, "gbuffer", || passes.gbuffer.record(gpu, cmd, &t.gbuffer_framebuffer, t.extent, inputs.globals, inputs.mesh));

    // G-buffer written -> read by the shading fragment shader; colour target discarded.
    sync::barrier(gpu, cmd, &[
        sync::image(&t.normal_depth, sync::COLOR_ATTACHMENT, sync::FRAGMENT_READ),
        sync::image(&t.color, Use::discard_after(Stage::COPY), sync::COLOR_ATTACHMENT),
    ], &[]);

    // Pass 2: shading.
    timer.scope(cmd, "shade", || passes.shade.record(gpu, cmd, &t.shade_framebuffer, t.extent, inputs.globals, t.shade_inputs));

    // Readback (not a pass of the technique, so outside the timing scopes).
    let mut to_copy = vec![sync::image(&t.color, sync::COLOR_ATTACHMENT, sync::TRANSFER_READ)];
    if inputs.read_normal_depth {
        to_copy.push(sync::image(&t.normal_depth, sync::FRAGMENT_READ, sync::TRANSFER_READ));
    }
    sync::barrier(gpu, cmd, &to_copy, &[]);
    copy_to_buffer(gpu, cmd, &t.color, &t.color_readback);
    if inputs.read_normal_depth {
        copy_to_buffer(gpu, cmd, &t.normal_depth, &t.normal_depth_readback);
    }
    sync::barrier(gpu, cmd, &[], &[
        sync::buffer(&t.color_readback, sync::TRANSFER_WRITE, sync::HOST_READ),
        sync::buffer(&t.normal_depth_readback, sync::TRANSFER_WRITE, sync::HOST_READ),
    ]);
}

/// Copies the whole of `image` (in TRANSFER_SRC_OPTIMAL) into `buffer`, tightly packed.
fn copy_to_buffer(gpu: &Gpu, cmd: vk::CommandBuffer, image: &Image, buffer: &Buffer) {
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).layer_count(1))
        .image_extent(vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 });
    unsafe { gpu.device.cmd_copy_image_to_buffer(cmd, image.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buffer.raw, &[region]) };
}
