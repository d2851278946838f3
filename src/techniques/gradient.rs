//! 3D gradient enhancement (`--technique gradient`, Zhao and Liu 2014), in the
//! post-shading stage: the shaded radiance's gradients amplified where the normal turns,
//! integrated back into an image by a screened Poisson solve on the GPU (passes/poisson.rs:
//! its set-up and one timing scope per V-cycle) anchored to the radiance.
//!
//! ```text
//!  radiance, normal_depth ─► [gradient_field] ─► gradient_divergence
//!  gradient_divergence, radiance ─► [poisson_setup] [poisson_v<i>] ─► level 0's solution
//! ```
//!
//! The solve is global: such a frame is never tiled (RenderParams::validate), its halo 0.

use super::{Recorded, Stage, Step, Technique};
use crate::error::{Error, Result};
use crate::gpu::recorder::Recorder;
use crate::gpu::sync::{COMPUTE_READ, COMPUTE_WRITE};
use crate::gpu::Gpu;
use crate::params::{FramePlan, PostShading, Style};
use crate::passes::compute::Specialization;
use crate::passes::{poisson, Passes};
use std::sync::Arc;

/// The row of `TECHNIQUES`.
pub const TECHNIQUE: Technique = Technique {
    name: "gradient",
    stage: Stage::PostShading,
    implements: &[crate::params::Technique::Gradient],
    passes: &["gradient_field", "poisson_setup", "poisson_v<i>"],
    targets: &["radiance", "gradient_divergence"],
    halo: |_| 0,
    serves: Style::lights,
    prepare,
    record,
    read_back,
};

/// The field's pipeline (the solver's kernels have one pipeline each, made with the passes).
fn prepare(passes: &mut Passes, gpu: &Arc<Gpu>, _: &FramePlan, spec: Specialization) -> Result<()> {
    passes.gradient_field.prepare(gpu, spec)
}

/// The amplified gradient field's divergence, then the solve, whose level-0 solution the
/// composite reads.
fn record<'s>(rec: &mut Recorder, s: &Step<'s>) -> Result<Recorded<'s>> {
    let Some(PostShading::Gradient { cycles }) = s.plan.post_shading else {
        return Err(Error::Device("gradient enhancement recorded for another plan".into()));
    };
    let (t, passes) = (s.t, s.passes);
    let (nd, radiance, divergence) = (&t.normal_depth.image, &t.radiance.image, &t.gradient_divergence.image);
    rec.to(&[(nd, COMPUTE_READ), (divergence, COMPUTE_WRITE)]);
    passes.gradient_field.dispatch(rec, s.globals, &[nd, radiance, divergence], s.extent, s.spec)?;
    rec.to(&[(divergence, COMPUTE_READ)]);
    let levels = t
        .poisson
        .as_ref()
        .ok_or_else(|| Error::Device("the targets were allocated without the Poisson solver's levels".into()))?;
    let settings = poisson::Settings { eps: s.gradient_anchor, cycles, start_at_anchor: true };
    Ok(Recorded::Radiance(passes.poisson.record(rec, divergence, radiance, levels, settings)?))
}

/// The solver's residual per cycle (a small copy).
fn read_back(rec: &mut Recorder, s: &Step) {
    if let Some(levels) = &s.t.poisson {
        levels.record_readback(rec);
    }
}
