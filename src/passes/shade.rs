//! Pass 5, shading: a fullscreen triangle in its own render pass that shades every pixel
//! in the chosen style from the normals and the curvature, with the curvature-based
//! reflectance scaling, and writes the sRGB colour target (glsl/shade.frag).
//!
//! The style and technique are specialization constants: one pipeline per pair, made the
//! first time a frame asks for it (`prepare`) and kept.

use crate::error::{Error, Result};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{descriptors, shaders, Gpu, Owned};
use crate::params::{Style, Technique};
use ash::vk;
use std::collections::HashMap;
use std::sync::Arc;

/// 8-bit sRGB: the shader writes linear colour and the hardware encodes it.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

pub struct ShadePass {
    pub render_pass: Owned<vk::RenderPass>,
    /// Set 1 (RGBA32F storage images): 0 the G-buffer normal_depth, 1 the normals to shade
    /// with (n' or n, with depth), 2 the curvature (k, k_u, k_v, w).
    pub inputs: Owned<vk::DescriptorSetLayout>,
    layout: Owned<vk::PipelineLayout>,
    pipelines: HashMap<(Style, Technique), Owned<vk::Pipeline>>,
}

impl ShadePass {
    pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<ShadePass> {
        // Every pixel is written, so the old contents need not be loaded.
        let render_pass =
            pipeline::render_pass(gpu, "shade.render_pass", COLOR_FORMAT, vk::AttachmentLoadOp::DONT_CARE, None)?;
        let inputs = descriptors::set_layout(
            gpu,
            "shade.inputs",
            &[vk::DescriptorType::STORAGE_IMAGE; 3],
            vk::ShaderStageFlags::FRAGMENT,
        )?;
        let layout = descriptors::pipeline_layout(gpu, "shade.layout", &[globals.raw(), inputs.raw()], 0)?;
        Ok(ShadePass { render_pass, inputs, layout, pipelines: HashMap::new() })
    }

    /// Makes sure the pipeline for `style` and `technique` exists.
    pub fn prepare(&mut self, gpu: &Arc<Gpu>, style: Style, technique: Technique) -> Result<()> {
        if self.pipelines.contains_key(&(style, technique)) {
            return Ok(());
        }
        let name = format!("shade.pipeline({style:?}, {technique:?})");
        let pipeline = pipeline::graphics(
            gpu,
            &GraphicsDesc {
                name: &name,
                vertex: shaders::FULLSCREEN_VERT,
                fragment: shaders::SHADE_FRAG,
                layout: &self.layout,
                render_pass: &self.render_pass,
                vertex_bindings: &[],
                vertex_attributes: &[],
                depth_test: false,
                fragment_constants: &[style.index(), technique.index()],
            },
        )?;
        self.pipelines.insert((style, technique), pipeline);
        Ok(())
    }

    /// Records the pass with the pipeline `prepare` made for `style` and `technique`.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        framebuffer: &Owned<vk::Framebuffer>,
        extent: vk::Extent2D,
        globals: vk::DescriptorSet,
        inputs: vk::DescriptorSet,
        (style, technique): (Style, Technique),
    ) -> Result<()> {
        let pipeline = self
            .pipelines
            .get(&(style, technique))
            .ok_or_else(|| Error::Device(format!("no shading pipeline prepared for {style:?} / {technique:?}")))?;
        pipeline::begin_render_pass(gpu, cmd, &self.render_pass, framebuffer, extent, &[]);
        unsafe {
            let d = &gpu.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw());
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
        Ok(())
    }
}
