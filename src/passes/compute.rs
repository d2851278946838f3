//! The shape every image-space compute pass shares: set 0 the frame uniforms, set 1 its
//! storage images as push descriptors (binding i = slot i, all RGBA32F in GENERAL layout),
//! and a dispatch of LOCAL_SIZE x LOCAL_SIZE invocations per workgroup, each handling
//! PIXELS_PER_INVOCATION pixels along a row (src/shader_constants.rs, glsl/include/compute.glsl).
//!
//! A pass is declared by its name, its shader and its slots; `dispatch` binds the images
//! for each slot, checks that each is ready for its use, and records the dispatch inside
//! the pass's timing scope and debug label.

use super::contract;
use crate::error::Result;
use crate::gpu::recorder::{Access, Recorder, Slot};
use crate::gpu::shaders::Spirv;
use crate::gpu::{descriptors, sync, Gpu, Image, Owned};
use ash::vk;
use std::sync::Arc;

pub use crate::shader_constants::{LOCAL_SIZE, PIXELS_PER_INVOCATION};

/// A compute pipeline and its declared slots.
pub struct ComputePass {
    /// The timing name.
    pub name: &'static str,
    /// The images it binds, in binding order.
    pub slots: &'static [Slot],
    layout: Owned<vk::PipelineLayout>,
    pipeline: Owned<vk::Pipeline>,
    _images: Owned<vk::DescriptorSetLayout>,
}

impl ComputePass {
    /// Builds the pass after checking `shader` declares exactly `slots` (passes/contract.rs).
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &'static str,
        shader: Spirv,
        slots: &'static [Slot],
        globals: &Owned<vk::DescriptorSetLayout>,
    ) -> Result<ComputePass> {
        contract::check(name, shader, slots, true)?;
        let images =
            descriptors::push_layout(gpu, &format!("{name}.images"), slots.len(), vk::ShaderStageFlags::COMPUTE)?;
        let layout = descriptors::pipeline_layout(gpu, &format!("{name}.layout"), &[globals.raw(), images.raw()], 0)?;
        let pipeline = crate::gpu::pipeline::compute(gpu, &format!("{name}.pipeline"), &layout, shader)?;
        Ok(ComputePass { name, slots, layout, pipeline, _images: images })
    }

    /// Dispatches over the whole image with `images[i]` bound to slot i. Each image must
    /// already have been moved to its use (sync::COMPUTE_READ or COMPUTE_WRITE).
    pub fn dispatch(
        &self,
        rec: &mut Recorder,
        globals: vk::DescriptorSet,
        images: &[&Image],
        extent: vk::Extent2D,
    ) -> Result<()> {
        assert_eq!(images.len(), self.slots.len(), "{}: one image per slot", self.name);
        let bound: Vec<_> = self
            .slots
            .iter()
            .zip(images)
            .map(|(&slot, &image)| {
                (slot, image, if slot.access == Access::Read { sync::COMPUTE_READ } else { sync::COMPUTE_WRITE })
            })
            .collect();
        let gpu = rec.gpu;
        rec.pass(self.name, "compute", &bound, |cmd| {
            let groups_x = extent.width.div_ceil(LOCAL_SIZE * PIXELS_PER_INVOCATION);
            let groups_y = extent.height.div_ceil(LOCAL_SIZE);
            let point = vk::PipelineBindPoint::COMPUTE;
            unsafe {
                let d = &gpu.device;
                d.cmd_bind_pipeline(cmd, point, self.pipeline.raw());
                d.cmd_bind_descriptor_sets(cmd, point, self.layout.raw(), 0, &[globals], &[]);
            }
            descriptors::push_images(gpu, cmd, point, &self.layout, 1, images);
            unsafe { gpu.device.cmd_dispatch(cmd, groups_x, groups_y, 1) };
        })
        .map(drop)
    }
}
