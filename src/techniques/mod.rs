//! One module per technique: the passes it records, in order, between the G-buffer and the
//! shading (or, for the post-shading stage, between the shading and the composite), the
//! targets it uses and when, its halo and the views it serves. frame.rs records the
//! skeleton every technique shares and calls the rows of `TECHNIQUES` that a frame's plan
//! runs; adding a technique is a module here, a row below and its rows in targets.rs.

pub mod exaggerated;
pub mod gbs;
pub mod gradient;
pub mod light_warping;
pub mod unsharp;

use crate::error::Result;
use crate::gpu::recorder::Recorder;
use crate::gpu::{Gpu, Image};
use crate::params::{FramePlan, PostShading, Style};
use crate::passes::compute::Specialization;
use crate::passes::Passes;
use crate::targets::Targets;
use ash::vk;
use std::sync::Arc;

/// Where in the frame a technique's passes run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Between the G-buffer and the shading, which reads what they leave (`Shading`).
    /// Exactly one such technique runs in a frame.
    BeforeShading,
    /// The post-shading stage: on the shading's linear radiance, before the composite,
    /// which reads the image they return.
    PostShading,
}

/// What the shading pass reads, as the technique before it leaves it.
pub enum Shading<'a> {
    /// The staged layout's shading pass, its slots: n' (or what the view shows in its
    /// place), k alone, the fifth slot (k's terms, or exaggerated shading's light) and the
    /// direction.
    Staged {
        /// n' slot.
        normals: &'a Image,
        /// k slot.
        k: &'a Image,
        /// The whole curvature's slot.
        fifth: &'a Image,
        /// The direction's slot.
        direction: &'a Image,
    },
    /// The fused layout's last pass, curvature_v inside the shading: its row sums in, k
    /// and its direction out (stored only for the read-back).
    Fused {
        /// n'.
        normals: &'a Image,
        /// curvature_h's two row sums.
        rows: [&'a Image; 2],
        /// The mesh's curvature (the blend estimator mixes it in).
        mesh_k: &'a Image,
        /// (k, k_u, k_v, w), written for the read-back.
        curvature: &'a Image,
        /// k_u's direction, likewise.
        direction: &'a Image,
    },
}

/// What a technique's passes record with: plain values, the same for every pass.
pub struct Step<'a> {
    /// The pipelines.
    pub passes: &'a Passes,
    /// The frame's targets.
    pub t: &'a Targets,
    /// Which passes run.
    pub plan: FramePlan,
    /// Set 0 of every pass: the frame uniforms.
    pub globals: vk::DescriptorSet,
    /// The targets' size.
    pub extent: vk::Extent2D,
    /// What the passes are compiled for (`specialization`).
    pub spec: Specialization,
    /// --technique gradient: the Poisson solver's anchor weight eps (--gradient-anchor).
    pub gradient_anchor: f32,
}

/// One technique: a row of `TECHNIQUES`.
pub struct Technique {
    /// Its name, as `--technique` spells it (or the family's).
    pub name: &'static str,
    /// Where its passes run.
    pub stage: Stage,
    /// The `--technique` values whose frames run it (a plan's `technique`).
    pub implements: &'static [crate::params::Technique],
    /// Its passes' timing scopes, in recording order (those a plan runs are a subset).
    pub passes: &'static [&'static str],
    /// The targets it writes or reads (rows of targets.rs's `TARGETS`; when each is used
    /// is that row's predicate).
    pub targets: &'static [&'static str],
    /// How far, in the passes' pixels, a pixel's output reads from around it (each way).
    pub halo: fn(&FramePlan) -> u32,
    /// Whether it serves `--style`.
    pub serves: fn(Style) -> bool,
    /// Makes its pipelines for the plan (on first use).
    pub prepare: fn(&mut Passes, &Arc<Gpu>, &FramePlan, Specialization) -> Result<()>,
    /// Records its passes. A technique before the shading returns what the shading reads;
    /// one of the post-shading stage, the image the composite reads.
    pub record: for<'s> fn(&mut Recorder, &Step<'s>) -> Result<Recorded<'s>>,
    /// Records copies of its own for the host (after the frame's read-back copies).
    pub read_back: fn(&mut Recorder, &Step),
}

/// What a technique's `record` leaves for the frame's next step.
pub enum Recorded<'a> {
    /// For the shading.
    Shading(Shading<'a>),
    /// For the composite: the post-shading stage's linear result.
    Radiance(&'a Image),
}

/// Every technique, before-shading ones first.
pub const TECHNIQUES: &[Technique] =
    &[gbs::TECHNIQUE, light_warping::TECHNIQUE, exaggerated::TECHNIQUE, unsharp::TECHNIQUE, gradient::TECHNIQUE];

/// The techniques a frame with `plan` runs, in frame order: the one before the shading,
/// then the post-shading stage's, if any.
pub fn of(plan: &FramePlan) -> impl Iterator<Item = &'static Technique> + '_ {
    TECHNIQUES.iter().filter(move |t| t.implements.contains(&plan.technique))
}

/// The technique a frame with `plan` runs before its shading, and the post-shading stage's.
pub fn staged(plan: &FramePlan) -> (&'static Technique, Option<&'static Technique>) {
    let before = of(plan).find(|t| t.stage == Stage::BeforeShading).expect("one technique shades every plan");
    (before, of(plan).find(|t| t.stage == Stage::PostShading))
}

/// How far, in the passes' pixels, a pixel's output reads from around it in a frame with
/// `plan` (each way): the sum of the halos of the techniques it runs (the shading reads
/// its own pixel). A tile rendered with a halo this wide gives its core exactly as the
/// whole frame does.
pub fn tile_halo(plan: &FramePlan) -> u32 {
    of(plan).map(|t| (t.halo)(plan)).sum()
}

/// The specialization constants `plan`'s blur, curvature and shading passes are compiled for.
pub fn specialization(plan: &FramePlan) -> Specialization {
    Specialization {
        estimator: plan.estimator.index(),
        blur_radius: plan.blur_radius,
        half_size: plan.half_size,
        lights: plan.lights,
        post_radius: plan.post_shading.map_or(0, PostShading::halo),
        exaggerated_scales: plan.exaggerated_scales,
    }
}

/// A `read_back` for the techniques that copy nothing of their own.
fn nothing(_: &mut Recorder, _: &Step) {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{RenderParams, Technique as T};

    fn plan(technique: T) -> FramePlan {
        FramePlan::for_params(&RenderParams { technique, ..RenderParams::default() })
    }

    #[test]
    fn every_plan_runs_one_technique_before_its_shading_and_the_declared_targets_exist() {
        let names: Vec<&str> = crate::targets::target_names().collect();
        for t in TECHNIQUES {
            for target in t.targets {
                assert!(names.contains(target), "{}: no target {target}", t.name);
            }
        }
        for technique in
            [T::None, T::Normal, T::Rs, T::Gbs, T::LightWarping, T::Exaggerated, T::UnsharpRadiance, T::Gradient]
        {
            let plan = plan(technique);
            let before: Vec<_> = of(&plan).filter(|t| t.stage == Stage::BeforeShading).map(|t| t.name).collect();
            assert_eq!(before.len(), 1, "{technique:?}: {before:?}");
            let post = of(&plan).filter(|t| t.stage == Stage::PostShading).count();
            assert_eq!(post, usize::from(plan.post_shading.is_some()), "{technique:?}");
            // The passes a technique declares are the ones its plan runs.
            let exaggerated = of(&plan).any(|t| t.name == "exaggerated");
            assert_eq!(exaggerated, plan.exaggerated_scales > 0, "{technique:?}");
            let warping = of(&plan).any(|t| t.name == "light-warping");
            assert_eq!(warping, plan.light_warping, "{technique:?}");
        }
    }

    #[test]
    fn the_styles_a_technique_serves_are_those_its_parameters_accept() {
        for &technique in <T as clap::ValueEnum>::value_variants() {
            for &style in <Style as clap::ValueEnum>::value_variants() {
                let mut p = RenderParams { technique, ..RenderParams::default() };
                p.style.style = style;
                let rows: Vec<_> = of(&FramePlan::for_params(&p)).collect();
                let served = rows.iter().all(|t| (t.serves)(style));
                assert_eq!(served, p.validate().is_ok(), "{technique:?} {style:?}: {:?}", p.validate().err());
            }
        }
    }
}
