//! Pipeline and render-pass construction in the shapes the passes need.

use super::shaders::{self, Spirv};
use super::{Gpu, Owned};
use crate::error::{Result, VkResultExt};
use ash::vk;
use std::sync::Arc;

/// Colour attachments (and optionally a depth attachment after them) in one subpass. The
/// attachments stay in their attachment layouts across the pass (initial = subpass =
/// final layout), so every layout transition is an explicit barrier in frame.rs.
pub fn render_pass(
    gpu: &Arc<Gpu>,
    name: &str,
    colors: &[vk::Format],
    color_load: vk::AttachmentLoadOp,
    depth: Option<vk::Format>,
) -> Result<Owned<vk::RenderPass>> {
    let mut attachments: Vec<_> = colors
        .iter()
        .map(|&color| {
            vk::AttachmentDescription::default()
                .format(color)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(color_load)
                .store_op(vk::AttachmentStoreOp::STORE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        })
        .collect();
    if let Some(depth) = depth {
        attachments.push(
            vk::AttachmentDescription::default()
                .format(depth)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
                .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
        );
    }
    let color_ref: Vec<_> = (0..colors.len() as u32)
        .map(|attachment| vk::AttachmentReference { attachment, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL })
        .collect();
    let depth_ref = vk::AttachmentReference {
        attachment: colors.len() as u32,
        layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
    };
    let mut subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color_ref);
    if depth.is_some() {
        subpass = subpass.depth_stencil_attachment(&depth_ref);
    }
    let subpasses = [subpass];
    let info = vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses);
    let raw = unsafe { gpu.device.create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;
    Ok(Owned::new(gpu, raw, name))
}

/// A framebuffer of `views` for `render_pass`.
pub fn framebuffer(
    gpu: &Arc<Gpu>,
    name: &str,
    render_pass: &Owned<vk::RenderPass>,
    views: &[vk::ImageView],
    extent: vk::Extent2D,
) -> Result<Owned<vk::Framebuffer>> {
    let info = vk::FramebufferCreateInfo::default()
        .render_pass(render_pass.raw())
        .attachments(views)
        .width(extent.width)
        .height(extent.height)
        .layers(1);
    let raw = unsafe { gpu.device.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
    Ok(Owned::new(gpu, raw, name))
}

/// What differs between the graphics pipelines of the passes.
pub struct GraphicsDesc<'a> {
    /// The pipeline's debug name.
    pub name: &'a str,
    /// The vertex shader.
    pub vertex: Spirv,
    /// The fragment shader.
    pub fragment: Spirv,
    /// The pipeline layout.
    pub layout: &'a Owned<vk::PipelineLayout>,
    /// The render pass it runs in.
    pub render_pass: &'a Owned<vk::RenderPass>,
    /// Vertex buffer bindings.
    pub vertex_bindings: &'a [vk::VertexInputBindingDescription],
    /// Vertex attributes.
    pub vertex_attributes: &'a [vk::VertexInputAttributeDescription],
    /// Whether depth is tested and written.
    pub depth_test: bool,
    /// Specialization constants of the fragment shader: constant_id i takes value i.
    pub fragment_constants: &'a [u32],
    /// How many colour attachments the subpass has (each written whole, unblended).
    pub color_attachments: usize,
}

/// A graphics pipeline with dynamic viewport and scissor, no culling, no blending.
pub fn graphics(gpu: &Arc<Gpu>, desc: &GraphicsDesc) -> Result<Owned<vk::Pipeline>> {
    let vert = shaders::module(gpu, desc.vertex)?;
    let frag = shaders::module(gpu, desc.fragment)?;
    let entries: Vec<vk::SpecializationMapEntry> = (0..desc.fragment_constants.len() as u32)
        .map(|i| vk::SpecializationMapEntry { constant_id: i, offset: 4 * i, size: 4 })
        .collect();
    let specialization =
        vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(desc.fragment_constants));
    let stages = [
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vert.raw())
            .name(c"main"),
        vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::FRAGMENT)
            .module(frag.raw())
            .name(c"main")
            .specialization_info(&specialization),
    ];
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(desc.vertex_bindings)
        .vertex_attribute_descriptions(desc.vertex_attributes);
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(vk::CullModeFlags::NONE)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth_test)
        .depth_write_enable(desc.depth_test)
        .depth_compare_op(vk::CompareOp::LESS);
    let blend_attachments = vec![
        vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA);
        desc.color_attachments
    ];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(desc.layout.raw())
        .render_pass(desc.render_pass.raw())
        .subpass(0);
    let raw = unsafe { gpu.device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) }
        .map_err(|(_, e)| e)
        .vk("vkCreateGraphicsPipelines")?[0];
    Ok(Owned::new(gpu, raw, desc.name))
}

/// Begins `render_pass` on `framebuffer` over the whole of `extent`, sets the viewport
/// (negative height: +y up on screen, as in view space) and the scissor.
pub fn begin_render_pass(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    render_pass: &Owned<vk::RenderPass>,
    framebuffer: &Owned<vk::Framebuffer>,
    extent: vk::Extent2D,
    clear: &[vk::ClearValue],
) {
    let area = vk::Rect2D { offset: vk::Offset2D::default(), extent };
    let begin = vk::RenderPassBeginInfo::default()
        .render_pass(render_pass.raw())
        .framebuffer(framebuffer.raw())
        .render_area(area)
        .clear_values(clear);
    let viewport = vk::Viewport {
        x: 0.0,
        y: extent.height as f32,
        width: extent.width as f32,
        height: -(extent.height as f32),
        min_depth: 0.0,
        max_depth: 1.0,
    };
    unsafe {
        gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
        gpu.device.cmd_set_viewport(cmd, 0, &[viewport]);
        gpu.device.cmd_set_scissor(cmd, 0, &[area]);
    }
}

/// A compute pipeline from one embedded shader.
pub fn compute(
    gpu: &Arc<Gpu>,
    name: &str,
    layout: &Owned<vk::PipelineLayout>,
    shader: Spirv,
) -> Result<Owned<vk::Pipeline>> {
    compute_specialized(gpu, name, layout, shader, &[])
}

/// A compute pipeline whose specialization constant i takes `constants[i]`.
pub fn compute_specialized(
    gpu: &Arc<Gpu>,
    name: &str,
    layout: &Owned<vk::PipelineLayout>,
    shader: Spirv,
    constants: &[u32],
) -> Result<Owned<vk::Pipeline>> {
    let module = shaders::module(gpu, shader)?;
    let entries: Vec<vk::SpecializationMapEntry> = (0..constants.len() as u32)
        .map(|i| vk::SpecializationMapEntry { constant_id: i, offset: 4 * i, size: 4 })
        .collect();
    let specialization = vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(constants));
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module.raw())
        .name(c"main")
        .specialization_info(&specialization);
    let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw());
    let raw = unsafe { gpu.device.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) }
        .map_err(|(_, e)| e)
        .vk("vkCreateComputePipelines")?[0];
    Ok(Owned::new(gpu, raw, name))
}
