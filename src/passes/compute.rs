//! The shape every image-space compute pass shares: set 0 the frame uniforms, set 1 its
//! storage images (binding i = image i, all RGBA32F in GENERAL layout), and a dispatch of
//! 8 x 8 invocations per workgroup, each handling `PIXELS_PER_INVOCATION` pixels along a
//! row (glsl/include/compute.glsl).

use crate::error::Result;
use crate::gpu::{descriptors, shaders::Spirv, Gpu, Owned};
use ash::vk;
use std::sync::Arc;

pub use crate::shader_constants::{LOCAL_SIZE, PIXELS_PER_INVOCATION};

pub struct ComputePass {
    pub name: &'static str,
    /// Set 1: the pass's images.
    pub images: Owned<vk::DescriptorSetLayout>,
    layout: Owned<vk::PipelineLayout>,
    pipeline: Owned<vk::Pipeline>,
}

impl ComputePass {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &'static str,
        shader: Spirv,
        image_count: usize,
        globals: &Owned<vk::DescriptorSetLayout>,
    ) -> Result<ComputePass> {
        let images = descriptors::set_layout(
            gpu,
            &format!("{name}.images"),
            &vec![vk::DescriptorType::STORAGE_IMAGE; image_count],
            vk::ShaderStageFlags::COMPUTE,
        )?;
        let layout = descriptors::pipeline_layout(gpu, &format!("{name}.layout"), &[globals.raw(), images.raw()], 0)?;
        let pipeline = crate::gpu::pipeline::compute(gpu, &format!("{name}.pipeline"), &layout, shader)?;
        Ok(ComputePass { name, images, layout, pipeline })
    }

    /// Dispatches over the whole image.
    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        globals: vk::DescriptorSet,
        images: vk::DescriptorSet,
        extent: vk::Extent2D,
    ) {
        let groups_x = extent.width.div_ceil(LOCAL_SIZE * PIXELS_PER_INVOCATION);
        let groups_y = extent.height.div_ceil(LOCAL_SIZE);
        unsafe {
            let d = &gpu.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw());
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout.raw(),
                0,
                &[globals, images],
                &[],
            );
            d.cmd_dispatch(cmd, groups_x, groups_y, 1);
        }
    }
}
