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
use std::collections::HashMap;
use std::sync::Arc;

pub use crate::shader_constants::{LOCAL_SIZE, PIXELS_PER_INVOCATION};

/// A compute pipeline and its declared slots.
pub struct ComputePass {
    /// The timing name.
    pub name: &'static str,
    /// The images it binds, in binding order.
    pub slots: &'static [Slot],
    shader: Spirv,
    layout: Owned<vk::PipelineLayout>,
    /// Its pipelines by the value of the specialization constant ESTIMATOR (constant_id
    /// `ESTIMATOR_CONSTANT_ID`; glsl/include/curvature.glsl): the unspecialized one under
    /// 0 (the constant's default, hessian), others made by `prepare`.
    pipelines: HashMap<u32, Owned<vk::Pipeline>>,
    _images: Owned<vk::DescriptorSetLayout>,
}

/// The constant_id of the curvature shaders' ESTIMATOR (0 and 1 are the shading pass's
/// STYLE and TECHNIQUE, which include the same file).
pub const ESTIMATOR_CONSTANT_ID: usize = 2;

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
        let pipelines = HashMap::from([(0, pipeline)]);
        Ok(ComputePass { name, slots, shader, layout, pipelines, _images: images })
    }

    /// Makes the pipeline specialized to ESTIMATOR = `estimator` (once): the estimator is
    /// fixed per frame, so the shader is compiled for it rather than branching on it per
    /// tap (lavapipe pays for both sides of a uniform branch).
    pub fn prepare(&mut self, gpu: &Arc<Gpu>, estimator: u32) -> Result<()> {
        if !self.pipelines.contains_key(&estimator) {
            let mut constants = [0; ESTIMATOR_CONSTANT_ID + 1];
            constants[ESTIMATOR_CONSTANT_ID] = estimator;
            let name = format!("{}.pipeline(estimator {estimator})", self.name);
            let pipeline =
                crate::gpu::pipeline::compute_specialized(gpu, &name, &self.layout, self.shader, &constants)?;
            self.pipelines.insert(estimator, pipeline);
        }
        Ok(())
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
        self.dispatch_specialized(rec, globals, images, extent, 0)
    }

    /// `dispatch` with the pipeline specialized to ESTIMATOR = `estimator` (`prepare`).
    pub fn dispatch_specialized(
        &self,
        rec: &mut Recorder,
        globals: vk::DescriptorSet,
        images: &[&Image],
        extent: vk::Extent2D,
        estimator: u32,
    ) -> Result<()> {
        let pipeline = self.pipelines.get(&estimator).ok_or_else(|| {
            crate::Error::Device(format!("{}: no pipeline for estimator {estimator} (prepare it)", self.name))
        })?;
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
                d.cmd_bind_pipeline(cmd, point, pipeline.raw());
                d.cmd_bind_descriptor_sets(cmd, point, self.layout.raw(), 0, &[globals], &[]);
            }
            descriptors::push_images(gpu, cmd, point, &self.layout, 1, images);
            unsafe { gpu.device.cmd_dispatch(cmd, groups_x, groups_y, 1) };
        })
        .map(drop)
    }
}
