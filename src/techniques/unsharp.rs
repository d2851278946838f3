//! 3D unsharp masking of the radiance (`--technique unsharp-radiance`, Ritschel et al.
//! 2008), in the post-shading stage: L + lambda (L - G*L), G a depth-aware Gaussian over
//! the surface, separable.
//!
//! ```text
//!  radiance, normal_depth ─► [unsharp_h] ─► unsharp_rows ─► [unsharp_v] ─► post_radiance
//! ```

use super::{Recorded, Stage, Step, Technique};
use crate::error::Result;
use crate::gpu::recorder::Recorder;
use crate::gpu::sync::{COMPUTE_READ, COMPUTE_WRITE};
use crate::gpu::Gpu;
use crate::params::{FramePlan, PostShading, Style};
use crate::passes::compute::Specialization;
use crate::passes::Passes;
use std::sync::Arc;

/// The row of `TECHNIQUES`.
pub const TECHNIQUE: Technique = Technique {
    name: "unsharp-radiance",
    stage: Stage::PostShading,
    implements: &[crate::params::Technique::UnsharpRadiance],
    passes: &["unsharp_h", "unsharp_v"],
    targets: &["radiance", "unsharp_rows", "post_radiance"],
    halo,
    serves: Style::lights,
    prepare,
    record,
    read_back: super::nothing,
};

/// The Gaussian's radius: it reads the shaded radiance around the pixel.
fn halo(plan: &FramePlan) -> u32 {
    plan.post_shading.map_or(0, PostShading::halo)
}

fn prepare(passes: &mut Passes, gpu: &Arc<Gpu>, _: &FramePlan, spec: Specialization) -> Result<()> {
    passes.unsharp_h.prepare(gpu, spec)?;
    passes.unsharp_v.prepare(gpu, spec)
}

/// The depth-aware Gaussian's row sums, then the column sums with the gain.
fn record<'s>(rec: &mut Recorder, s: &Step<'s>) -> Result<Recorded<'s>> {
    let (t, passes, globals, extent, spec) = (s.t, s.passes, s.globals, s.extent, s.spec);
    let (nd, radiance, result, rows) =
        (&t.normal_depth.image, &t.radiance.image, &t.post_radiance.image, &t.unsharp_rows.image);
    rec.to(&[(rows, COMPUTE_WRITE)]);
    passes.unsharp_h.dispatch(rec, globals, &[nd, radiance, rows], extent, spec)?;
    rec.to(&[(rows, COMPUTE_READ), (result, COMPUTE_WRITE)]);
    passes.unsharp_v.dispatch(rec, globals, &[nd, radiance, rows, result], extent, spec)?;
    Ok(Recorded::Radiance(result))
}
