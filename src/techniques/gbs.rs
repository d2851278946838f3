//! Geometry-based Shading, Radiance Scaling, normal enhancement alone and the original
//! shading (`--technique gbs|rs|normal|none`), and the views of n, n', n_s, k and the
//! mesh's curvature: the enhancement and curvature passes, as the plan runs them.
//!
//! ```text
//!  normal_depth ─► [blur_h] ─► partial ─► [blur_v+enhance] ─► enhanced (+ blurred, n_s)
//!  enhanced (or normal_depth) ─► [curvature_h] ─► curvature_a, curvature_b
//!  staged: ─► [curvature_v] ─► curvature_k (+ curvature, direction for the read-back)
//!          or [shape_operator] (not separable) or [mesh_curvature] (the mesh's own k)
//!  fused:  the row sums go to [curvature_v+shade] (frame.rs's shading step)
//! ```
//!
//! `--technique none` runs none of them, and neither do the post-shading stage's
//! techniques (unsharp.rs, gradient.rs), whose shading is the original's: the shading
//! reads the G-buffer's normals.

use super::{Recorded, Shading, Stage, Step, Technique};
use crate::error::Result;
use crate::gpu::recorder::Recorder;
use crate::gpu::sync::{COMPUTE_READ, COMPUTE_WRITE, SHADER_READ};
use crate::gpu::Gpu;
use crate::params::{Estimator, FramePlan, Style, Technique as T};
use crate::passes::compute::Specialization;
use crate::passes::Passes;
use std::sync::Arc;

/// The row of `TECHNIQUES`.
pub const TECHNIQUE: Technique = Technique {
    name: "gbs, rs, normal, none",
    stage: Stage::BeforeShading,
    implements: &[T::None, T::Normal, T::Rs, T::Gbs, T::UnsharpRadiance, T::Gradient],
    passes: &["blur_h", "blur_v+enhance", "curvature_h", "curvature_v", "shape_operator", "mesh_curvature"],
    targets: &[
        "partial",
        "enhanced",
        "blurred",
        "curvature_a",
        "curvature_b",
        "curvature_k",
        "curvature",
        "direction",
        "mesh_curvature",
    ],
    halo,
    serves,
    prepare,
    record,
    read_back: super::nothing,
};

/// Every style: the lighting ones and every view.
fn serves(_: Style) -> bool {
    true
}

/// The normal blur's radius when the enhancement runs, plus the derivative filter's half
/// size when the curvature does (every estimator reads its r x r window of n', the
/// depth-aware taps included).
pub fn halo(plan: &FramePlan) -> u32 {
    let blur = if plan.enhance { plan.blur_radius } else { 0 };
    let curvature = if plan.curvature { plan.half_size } else { 0 };
    blur + curvature
}

/// The blur and curvature pipelines the plan runs.
pub fn prepare(passes: &mut Passes, gpu: &Arc<Gpu>, plan: &FramePlan, spec: Specialization) -> Result<()> {
    if plan.enhance {
        passes.blur_h.prepare(gpu, spec)?;
        passes.blur_v_enhance.prepare(gpu, spec)?;
    }
    if plan.curvature {
        match plan.estimator {
            e if e.separable() => {
                passes.curvature_h.prepare(gpu, spec)?;
                passes.curvature_v.prepare(gpu, spec)?;
            }
            Estimator::Mesh => passes.mesh_curvature.prepare(gpu, spec)?,
            _ => passes.shape_operator.prepare(gpu, spec)?,
        }
    }
    Ok(())
}

/// Passes 2 to 4: the normal blur and enhancement, then the curvature of n' (passes 2 and
/// 3 skipped without the enhancement, 4 without the curvature; the fused layout's column
/// sums in the shading).
pub fn record<'s>(rec: &mut Recorder, s: &Step<'s>) -> Result<Recorded<'s>> {
    let (t, plan, passes, globals, extent, spec) = (s.t, s.plan, s.passes, s.globals, s.extent, s.spec);
    let nd = &t.normal_depth.image;
    let (partial, enhanced, blurred) = (&t.partial.image, &t.enhanced.image, &t.blurred.image);
    let (rows_a, rows_b, mesh_k) = (&t.curvature_a.image, &t.curvature_b.image, &t.mesh_curvature.image);
    let (curvature, direction, k_alone) = (&t.curvature.image, &t.direction.image, &t.curvature_k.image);

    // Passes 2 and 3: normal blur, then its vertical half fused with the enhancement.
    if plan.enhance {
        rec.to(&[(partial, COMPUTE_WRITE)]);
        passes.blur_h.dispatch(rec, globals, &[nd, partial], extent, spec)?;
        rec.to(&[(partial, COMPUTE_READ), (enhanced, COMPUTE_WRITE), (blurred, COMPUTE_WRITE)]);
        passes.blur_v_enhance.dispatch(rec, globals, &[nd, partial, enhanced, blurred], extent, spec)?;
        rec.to(&[(enhanced, SHADER_READ)]); // blurred is only read back, or shown:
        if plan.blurred_normals {
            rec.to(&[(blurred, SHADER_READ)]);
        }
    }
    // n' where it was computed, else n itself.
    let normals = if plan.enhance { enhanced } else { nd };

    // Pass 4: curvature of those normals. The separable estimators: the rows' sums, then
    // the columns' (inside the shading when fused, where k is used: it is stored only for
    // the read-back).
    let separable = plan.curvature && plan.estimator.separable();
    if separable {
        rec.to(&[(rows_a, COMPUTE_WRITE), (rows_b, COMPUTE_WRITE)]);
        passes.curvature_h.dispatch(rec, globals, &[normals, rows_a, rows_b], extent, spec)?;
    }
    if plan.fused {
        let rows = [rows_a, rows_b];
        return Ok(Recorded::Shading(Shading::Fused { normals, rows, mesh_k, curvature, direction }));
    }
    if separable {
        rec.to(&[(rows_a, COMPUTE_READ), (rows_b, COMPUTE_READ), (curvature, COMPUTE_WRITE)]);
        rec.to(&[(direction, COMPUTE_WRITE), (mesh_k, COMPUTE_READ), (k_alone, COMPUTE_WRITE)]);
        let images = [normals, rows_a, rows_b, mesh_k, curvature, direction, k_alone];
        passes.curvature_v.dispatch(rec, globals, &images, extent, spec)?;
    } else if plan.curvature && plan.estimator == Estimator::Mesh {
        // The mesh's own curvature, averaged over the kernel's footprint.
        rec.to(&[(mesh_k, COMPUTE_READ), (curvature, COMPUTE_WRITE), (direction, COMPUTE_WRITE)]);
        rec.to(&[(k_alone, COMPUTE_WRITE)]);
        let images = [normals, mesh_k, curvature, direction, k_alone];
        passes.mesh_curvature.dispatch(rec, globals, &images, extent, spec)?;
    } else if plan.curvature {
        // The shape operator, one r x r pass (not separable: its least squares sums
        // products of two taps' differences).
        rec.to(&[(curvature, COMPUTE_WRITE), (direction, COMPUTE_WRITE), (k_alone, COMPUTE_WRITE)]);
        let images = [normals, curvature, direction, k_alone];
        passes.shape_operator.dispatch(rec, globals, &images, extent, spec)?;
    }
    // The buffer views of n_s and of the mesh's curvature: the staged shading reads them
    // in the slots of n' and of k.
    let normals = if plan.blurred_normals { blurred } else { normals };
    let k = if plan.mesh_curvature_view { mesh_k } else { k_alone };
    Ok(Recorded::Shading(Shading::Staged { normals, k, fifth: curvature, direction }))
}
