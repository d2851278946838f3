//! Every pass's pipelines, created once and independent of image size; the techniques
//! (src/techniques/) make the specialized ones a frame needs on first use.

use super::exaggerated::ScaleBlur;
use super::{blur, curvature, exaggerated, gradient, poisson, unsharp, ComputePass, GBufferPass, ShadePass};
use crate::error::Result;
use crate::gpu::{Gpu, Owned};
use ash::vk;
use std::sync::Arc;

/// The passes' pipelines: created once, independent of image size.
pub struct Passes {
    /// The G-buffer pass: normals and depth.
    pub gbuffer: GBufferPass,
    /// The horizontal blur of the normals.
    pub blur_h: ComputePass,
    /// The vertical blur, fused with the enhancement.
    pub blur_v_enhance: ComputePass,
    /// curvature_h: the row sums of the depth slope's derivative and smoothing taps.
    pub curvature_h: ComputePass,
    /// curvature_v: the column sums, the Hessian, k and its direction (staged layout).
    pub curvature_v: ComputePass,
    /// The shape-operator estimator's one pass (--estimator shape-operator).
    pub shape_operator: ComputePass,
    /// The mesh estimator's pass (--estimator mesh).
    pub mesh_curvature: ComputePass,
    /// The staged layout's shading pass.
    pub shade: ShadePass,
    /// The fused layout's last pass: curvature_v inside the shading.
    pub curvature_v_shade: ShadePass,
    /// Exaggerated shading: each blurred scale's blur, finest first.
    pub exaggerated_blurs: Vec<ScaleBlur>,
    /// Exaggerated shading: the scales' clamped terms summed into its light.
    pub exaggerated: ComputePass,
    /// 3D unsharp masking's horizontal half (the post-shading stage).
    pub unsharp_h: ComputePass,
    /// 3D unsharp masking's vertical half, with the gain (the post-shading stage).
    pub unsharp_v: ComputePass,
    /// The post-shading stage's last pass: its linear result into the colour.
    pub composite: ShadePass,
    /// --technique gradient: the amplified gradient field's divergence (passes/gradient.rs).
    pub gradient_field: ComputePass,
    /// --technique gradient: the Poisson solver's kernels (passes/poisson.rs).
    pub poisson: poisson::Solver,
}

impl Passes {
    /// Every pass, each checked against its shader's reflection (passes/contract.rs).
    pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<Passes> {
        Ok(Passes {
            gbuffer: GBufferPass::new(gpu, globals)?,
            blur_h: blur::horizontal(gpu, globals)?,
            blur_v_enhance: blur::vertical_and_enhance(gpu, globals)?,
            curvature_h: curvature::horizontal(gpu, globals)?,
            curvature_v: curvature::vertical(gpu, globals)?,
            shape_operator: curvature::shape_operator(gpu, globals)?,
            mesh_curvature: curvature::mesh(gpu, globals)?,
            shade: ShadePass::staged(gpu, globals)?,
            curvature_v_shade: ShadePass::fused(gpu, globals)?,
            exaggerated_blurs: exaggerated::scale_blurs(gpu, globals)?,
            exaggerated: exaggerated::light(gpu, globals)?,
            unsharp_h: unsharp::horizontal(gpu, globals)?,
            unsharp_v: unsharp::vertical(gpu, globals)?,
            composite: ShadePass::composite(gpu, globals)?,
            gradient_field: gradient::field(gpu, globals)?,
            poisson: poisson::Solver::new(gpu, globals)?,
        })
    }

    /// The compute passes, in recording order.
    fn computes(&self) -> Vec<&ComputePass> {
        let scales = self.exaggerated_blurs.iter().flat_map(|b| [&b.horizontal, &b.vertical]);
        let mut out: Vec<&ComputePass> = scales.chain([&self.exaggerated]).collect();
        out.extend([
            &self.blur_h,
            &self.blur_v_enhance,
            &self.curvature_h,
            &self.curvature_v,
            &self.shape_operator,
            &self.mesh_curvature,
            &self.unsharp_h,
            &self.unsharp_v,
            &self.gradient_field,
        ]);
        out
    }

    /// The fullscreen passes, in recording order.
    fn fullscreen(&self) -> [&ShadePass; 3] {
        [&self.shade, &self.curvature_v_shade, &self.composite]
    }

    /// The timing scope name of the pass called `name`, if there is one.
    pub fn scope_name(&self, name: &str) -> Option<&'static str> {
        let computes = self.computes().into_iter().map(|p| p.name);
        let shades = self.fullscreen().map(|p| p.name);
        std::iter::once(GBufferPass::NAME).chain(computes).chain(shades).find(|n| *n == name)
    }

    /// How many pipelines each specialized pass has made so far (one per value of the
    /// constants its shader declares that a frame asked for).
    pub fn pipeline_counts(&self) -> Vec<(&'static str, usize)> {
        let computes = self.computes().into_iter().map(|p| (p.name, p.pipeline_count()));
        let shades = self.fullscreen().map(|p| (p.name, p.pipeline_count()));
        computes.into_iter().chain(shades).collect()
    }
}
