//! Exaggerated shading (`--technique exaggerated`, Rusinkiewicz, Burns, DeCarlo 2006), in
//! screen space, instead of the enhancement and the curvature:
//!
//! ```text
//!  per blurred scale i = 1 .. N-1:
//!    normal_depth ─► [blur_h.scale<i>] ─► partial ─► [blur_v.scale<i>] ─► scale_<i>
//!  normal_depth, scale_1 .. ─► [exaggerated] ─► exaggerated (the summed light)
//!  ─► the staged shading, its light in Blinn-Phong's place, the coarsest scale as n'
//! ```

use super::{Recorded, Shading, Stage, Step, Technique};
use crate::error::Result;
use crate::gpu::recorder::Recorder;
use crate::gpu::sync::{COMPUTE_READ, COMPUTE_WRITE, SHADER_READ};
use crate::gpu::{Gpu, Image};
use crate::params::{Exaggerated, FramePlan};
use crate::passes::compute::Specialization;
use crate::passes::Passes;
use std::sync::Arc;

/// The row of `TECHNIQUES`.
pub const TECHNIQUE: Technique = Technique {
    name: "exaggerated",
    stage: Stage::BeforeShading,
    implements: &[crate::params::Technique::Exaggerated],
    passes: &["blur_h.scale<i>", "blur_v.scale<i>", "exaggerated"],
    targets: &[
        "partial",
        "blurred",
        "scale_1",
        "scale_2",
        "scale_3",
        "scale_4",
        "scale_5",
        "scale_6",
        "scale_7",
        "exaggerated",
    ],
    halo,
    serves: Exaggerated::serves,
    prepare,
    record,
    read_back: super::nothing,
};

/// How many blurred scales (n_1 .. n_{N-1}) an exaggerated frame of `plan` has; 0 for the
/// other techniques.
pub fn blurred_scales(plan: &FramePlan) -> usize {
    plan.exaggerated_scales.saturating_sub(1) as usize
}

/// Every scale blurs the G-buffer's normals themselves (not the previous scale's), and
/// the exaggerated pass reads its own pixel of each, so the widest scale's radius (the
/// coarsest's), not their sum.
fn halo(plan: &FramePlan) -> u32 {
    plan.exaggerated_radii.iter().take(blurred_scales(plan)).copied().max().unwrap_or(0)
}

/// Each blurred scale's two blur pipelines, compiled for its radius, and the light's.
fn prepare(passes: &mut Passes, gpu: &Arc<Gpu>, plan: &FramePlan, spec: Specialization) -> Result<()> {
    for (blur, &radius) in passes.exaggerated_blurs.iter_mut().zip(&plan.exaggerated_radii).take(blurred_scales(plan)) {
        let scale = Specialization { blur_radius: radius, ..spec };
        blur.horizontal.prepare(gpu, scale)?;
        blur.vertical.prepare(gpu, scale)?;
    }
    passes.exaggerated.prepare(gpu, spec)
}

/// Per blurred scale i = 1 .. N-1, the G-buffer's normals blurred at sigma_i by the normal
/// blur's two passes compiled for that scale's radius (partial is their scratch, reused by
/// each scale in turn), into scale_i; then the exaggerated pass sums the scales' terms into
/// its light. The shading takes the light in the curvature slot (the views of k's terms,
/// which it does not serve, are that slot's only other readers), and its coarsest scale in
/// the shading normals' (the enhanced-normals view shows it).
fn record<'s>(rec: &mut Recorder, s: &Step<'s>) -> Result<Recorded<'s>> {
    let (t, plan, passes, globals, extent) = (s.t, s.plan, s.passes, s.globals, s.extent);
    let (nd, partial, blurred_scratch) = (&t.normal_depth.image, &t.partial.image, &t.blurred.image);
    let scales = &t.scales[..blurred_scales(&plan)];
    for ((blur, scale), &radius) in passes.exaggerated_blurs.iter().zip(scales).zip(&plan.exaggerated_radii) {
        let spec = Specialization { blur_radius: radius, ..s.spec };
        let scale = &scale.image;
        rec.to(&[(partial, COMPUTE_WRITE)]);
        blur.horizontal.dispatch(rec, globals, &[nd, partial], extent, spec)?;
        rec.to(&[(partial, COMPUTE_READ), (scale, COMPUTE_WRITE), (blurred_scratch, COMPUTE_WRITE)]);
        blur.vertical.dispatch(rec, globals, &[nd, partial, scale, blurred_scratch], extent, spec)?;
        rec.to(&[(scale, SHADER_READ)]);
    }
    // Scales past N - 1 are bound but never read (glsl/exaggerated.comp).
    let mut images: Vec<&Image> = vec![nd];
    images.extend(t.scales.iter().map(|s| &s.image));
    images.push(&t.exaggerated.image);
    rec.to(&t.scales[scales.len()..].iter().map(|s| (&s.image, COMPUTE_READ)).collect::<Vec<_>>());
    rec.to(&[(&t.exaggerated.image, COMPUTE_WRITE)]);
    passes.exaggerated.dispatch(rec, globals, &images, extent, s.spec)?;
    let normals = scales.last().map_or(nd, |s| &s.image);
    let (k, direction) = (&t.curvature_k.image, &t.direction.image);
    Ok(Recorded::Shading(Shading::Staged { normals, k, fifth: &t.exaggerated.image, direction }))
}
