//! Pass 5, shading: a fullscreen triangle in its own render pass that shades every pixel
//! in the chosen style from the normals and the curvature, with the curvature-based
//! reflectance scaling, and writes the sRGB colour target (glsl/shade.frag).

use crate::error::Result;
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{descriptors, shaders, Gpu, Owned};
use ash::vk;
use std::sync::Arc;

/// 8-bit sRGB: the shader writes linear colour and the hardware encodes it.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

pub struct ShadePass {
    pub render_pass: Owned<vk::RenderPass>,
    /// Set 1 (RGBA32F storage images): 0 the G-buffer normal_depth, 1 the normals to shade
    /// with (n' or n, with depth), 2 the curvature (k, k_u, k_v, w).
    pub inputs: Owned<vk::DescriptorSetLayout>,
    layout: Owned<vk::PipelineLayout>,
    pipeline: Owned<vk::Pipeline>,
}

impl ShadePass {
    pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<ShadePass> {
        // Every pixel is written, so the old contents need not be loaded.
        let render_pass = pipeline::render_pass(
            gpu,
            "shade.render_pass",
            COLOR_FORMAT,
            vk::AttachmentLoadOp::DONT_CARE,
            None,
        )?;
        let inputs = descriptors::set_layout(
            gpu,
            "shade.inputs",
            &[vk::DescriptorType::STORAGE_IMAGE; 3],
            vk::ShaderStageFlags::FRAGMENT,
        )?;
        let layout =
            descriptors::pipeline_layout(gpu, "shade.layout", &[globals.raw(), inputs.raw()], 0)?;
        let pipeline = pipeline::graphics(
            gpu,
            &GraphicsDesc {
                name: "shade.pipeline",
                vertex: shaders::FULLSCREEN_VERT,
                fragment: shaders::SHADE_FRAG,
                layout: &layout,
                render_pass: &render_pass,
                vertex_bindings: &[],
                vertex_attributes: &[],
                depth_test: false,
            },
        )?;
        Ok(ShadePass {
            render_pass,
            inputs,
            layout,
            pipeline,
        })
    }

    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        framebuffer: &Owned<vk::Framebuffer>,
        extent: vk::Extent2D,
        globals: vk::DescriptorSet,
        inputs: vk::DescriptorSet,
    ) {
        pipeline::begin_render_pass(gpu, cmd, &self.render_pass, framebuffer, extent, &[]);
        unsafe {
            let d = &gpu.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw());
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw(),
                0,
                &[globals, inputs],
                &[],
            );
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_render_pass(cmd);
        }
    }
}
