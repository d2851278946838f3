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

pub use crate::shader_constants::{LOCAL_SIZE, PIXELS_PER_INVOCATION, STRIP};

/// Which pixels one invocation handles (glsl/include/compute.glsl).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invocation {
    /// PIXELS_PER_INVOCATION adjacent pixels along a row, each computed on its own.
    Pixels,
    /// A register tile: STRIP adjacent pixels along a row, sharing their row's taps.
    RowStrip,
    /// A register tile: STRIP adjacent pixels along a column, sharing their column's taps
    /// (the shader defines STRIP_ALONG_COLUMN).
    ColumnStrip,
}

impl Invocation {
    /// The workgroup's shape in invocations (glsl/include/compute.glsl): 8 x 8, but 64 x 1
    /// for column strips, so that a workgroup's strips cover 1 KB of each of its rows (at
    /// RGBA32F), as a row-strip workgroup does, instead of 128 bytes of each of 64 rows. On
    /// lavapipe at 1024x768 that cut blur_v+enhance from 25.6 to 22.0 ms and curvature_v
    /// from 29.3 to 24.4 (interleaved runs); row strips with 64 x 1 workgroups gained 5 %
    /// on their own passes and lost it in the next, so they stay 8 x 8.
    pub fn local_size(self) -> [u32; 3] {
        match self {
            Invocation::ColumnStrip => [LOCAL_SIZE * LOCAL_SIZE, 1, 1],
            _ => [LOCAL_SIZE, LOCAL_SIZE, 1],
        }
    }

    /// The workgroups covering `extent`.
    pub fn groups(self, extent: vk::Extent2D) -> (u32, u32) {
        let [x, y, _] = self.local_size();
        let (per_x, per_y) = match self {
            Invocation::Pixels => (PIXELS_PER_INVOCATION, 1),
            Invocation::RowStrip => (STRIP, 1),
            Invocation::ColumnStrip => (1, STRIP),
        };
        (extent.width.div_ceil(x * per_x), extent.height.div_ceil(y * per_y))
    }
}

/// A compute pipeline and its declared slots.
pub struct ComputePass {
    /// The timing name.
    pub name: &'static str,
    /// The images it binds, in binding order.
    pub slots: &'static [Slot],
    /// The pixels each invocation handles.
    pub invocation: Invocation,
    shader: Spirv,
    layout: Owned<vk::PipelineLayout>,
    /// The constant_ids its shader declares (reflection).
    declared: &'static [u32],
    /// Its pipelines, made by `prepare`, keyed by the specialization `only` of `declared`.
    pipelines: HashMap<Specialization, Owned<vk::Pipeline>>,
    _images: Owned<vk::DescriptorSetLayout>,
}

/// What a frame fixes that the blur, curvature and shading shaders are compiled for: their
/// specialization constants, by constant_id (0 and 1 are the shading pass's STYLE and
/// TECHNIQUE, which include the same files). Compiled in, nothing branches on them per tap
/// (lavapipe pays for both sides of a uniform branch), and the loops over the blur's and
/// the derivative filter's taps and over the lights unroll, so a strip's window of taps is
/// loaded once into registers (glsl/include/compute.glsl). A pass keys its pipelines by
/// `only` the constants its shader declares, so frames that differ in the others share
/// them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Specialization {
    /// ESTIMATOR (constant_id 2; glsl/include/curvature.glsl): `Estimator::index`.
    pub estimator: u32,
    /// BLUR_RADIUS (constant_id 3; glsl/include/blur.glsl): the Gaussian's radius.
    pub blur_radius: u32,
    /// HALF_SIZE (constant_id 4; curvature.glsl): the derivative filter's half size.
    pub half_size: u32,
    /// LIGHTS (constant_id 5; shading.glsl): the number of lights.
    pub lights: u32,
    /// POST_RADIUS (constant_id 6; glsl/include/post_shading.glsl): the radius of the
    /// post-shading stage's filter (PostShading::halo), 0 when the stage does not run.
    pub post_radius: u32,
    /// EXAGGERATED_SCALES (constant_id 7; glsl/exaggerated.comp): exaggerated shading's
    /// number of scales N, 0 for the other techniques.
    pub exaggerated_scales: u32,
}

impl Specialization {
    /// The constant_ids of the fields, in field order.
    const IDS: [u32; 6] = [2, 3, 4, 5, 6, 7];

    fn fields(&self) -> [u32; 6] {
        [self.estimator, self.blur_radius, self.half_size, self.lights, self.post_radius, self.exaggerated_scales]
    }

    /// The values by constant_id (ids 0 and 1 at 0: the shading pass sets them).
    pub fn constants(&self) -> [u32; 8] {
        let mut constants = [0; 8];
        for (id, value) in Self::IDS.into_iter().zip(self.fields()) {
            constants[id as usize] = value;
        }
        constants
    }

    /// The constants a shader declaring the constant_ids `declared` reads; the others 0.
    pub fn only(&self, declared: &[u32]) -> Specialization {
        let [estimator, blur_radius, half_size, lights, post_radius, exaggerated_scales] =
            std::array::from_fn(|i| if declared.contains(&Self::IDS[i]) { self.fields()[i] } else { 0 });
        Specialization { estimator, blur_radius, half_size, lights, post_radius, exaggerated_scales }
    }
}

impl ComputePass {
    /// Builds the pass after checking `shader` declares exactly `slots` and the local size
    /// `invocation` dispatches (passes/contract.rs).
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &'static str,
        shader: Spirv,
        invocation: Invocation,
        slots: &'static [Slot],
        globals: &Owned<vk::DescriptorSetLayout>,
    ) -> Result<ComputePass> {
        contract::check(name, shader, slots, Some(invocation.local_size()))?;
        let images =
            descriptors::push_layout(gpu, &format!("{name}.images"), slots.len(), vk::ShaderStageFlags::COMPUTE)?;
        let layout = descriptors::pipeline_layout(gpu, &format!("{name}.layout"), &[globals.raw(), images.raw()], 0)?;
        let declared: &'static [u32] = &crate::gpu::shaders::info(shader.0)?.spec_constants;
        let pipelines = HashMap::new();
        Ok(ComputePass { name, slots, invocation, shader, layout, declared, pipelines, _images: images })
    }

    /// Makes the pipeline specialized to `spec` (once per value of the constants its shader
    /// declares).
    pub fn prepare(&mut self, gpu: &Arc<Gpu>, spec: Specialization) -> Result<()> {
        let spec = spec.only(self.declared);
        if !self.pipelines.contains_key(&spec) {
            let name = format!("{}.pipeline({spec:?})", self.name);
            let constants = spec.constants();
            let pipeline =
                crate::gpu::pipeline::compute_specialized(gpu, &name, &self.layout, self.shader, &constants)?;
            self.pipelines.insert(spec, pipeline);
        }
        Ok(())
    }

    /// How many pipelines `prepare` has made.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Dispatches over the whole image with `images[i]` bound to slot i and the pipeline
    /// specialized to `spec` (made by `prepare`). Each image must already have been moved
    /// to its use (sync::COMPUTE_READ or COMPUTE_WRITE).
    pub fn dispatch(
        &self,
        rec: &mut Recorder,
        globals: vk::DescriptorSet,
        images: &[&Image],
        extent: vk::Extent2D,
        spec: Specialization,
    ) -> Result<()> {
        let pipeline = self.pipelines.get(&spec.only(self.declared)).ok_or_else(|| {
            crate::error::Error::Device(format!("{}: no pipeline for {spec:?} (prepare it)", self.name))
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
            let (groups_x, groups_y) = self.invocation.groups(extent);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shaders;

    const SPEC: Specialization =
        Specialization { estimator: 5, blur_radius: 3, half_size: 2, lights: 4, post_radius: 7, exaggerated_scales: 6 };

    #[test]
    fn constants_are_placed_by_constant_id() {
        assert_eq!(SPEC.constants(), [0, 0, 5, 3, 2, 4, 7, 6]);
    }

    /// Each pass keys its pipelines by the constants its shader declares (reflection), so a
    /// kernel sweep does not recompile the blur, nor a sigma sweep the curvature.
    #[test]
    fn only_keeps_the_constants_a_shader_declares() {
        let declared = |file: &str| shaders::info(file).unwrap().spec_constants.to_vec();
        assert_eq!(declared("blur_h.comp"), [3]);
        assert_eq!(declared("blur_v_enhance.comp"), [3]);
        assert_eq!(declared("curvature_h.comp"), [2, 4]);
        assert_eq!(declared("curvature_v.comp"), [2, 4]);
        assert_eq!(declared("shade.frag"), [0, 1, 5]);
        assert_eq!(declared("shade_fused.frag"), [0, 1, 2, 4, 5]);
        assert!(declared("shape_operator.comp").is_empty() && declared("mesh_curvature.comp").is_empty());
        assert_eq!(declared("unsharp_h.comp"), [6]);
        assert_eq!(declared("unsharp_v.comp"), [6]);
        assert!(declared("composite.frag").is_empty());
        assert_eq!(declared("exaggerated.comp"), [5, 7]);
        let none = Specialization::default();
        assert_eq!(SPEC.only(&declared("blur_h.comp")), Specialization { blur_radius: 3, ..none });
        assert_eq!(SPEC.only(&declared("curvature_v.comp")), Specialization { estimator: 5, half_size: 2, ..none });
        assert_eq!(SPEC.only(&declared("shade.frag")), Specialization { lights: 4, ..none });
        let fused = Specialization { blur_radius: 0, post_radius: 0, exaggerated_scales: 0, ..SPEC };
        assert_eq!(SPEC.only(&declared("shade_fused.frag")), fused);
        let exaggerated = Specialization { lights: 4, exaggerated_scales: 6, ..none };
        assert_eq!(SPEC.only(&declared("exaggerated.comp")), exaggerated);
        assert_eq!(SPEC.only(&declared("unsharp_v.comp")), Specialization { post_radius: 7, ..none });
        assert_eq!(SPEC.only(&[]), none);
    }
}
