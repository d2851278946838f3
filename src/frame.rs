//! THE frame. Everything the GPU does for one image is recorded by `record` below, top to
//! bottom: the targets it renders into, each pass in order inside its timing scope, where
//! each image goes before the pass that uses it (the barriers), and the readback copies.
//!
//! ```text
//!  mesh ─► [gbuffer] render pass ─► normal_depth (RGBA32F: n.xyz, linear depth; 0 = background)
//!  normal_depth ─► [blur_h] ─► partial (horizontal Gaussian sums)
//!  normal_depth, partial ─► [blur_v+enhance] ─► enhanced (n'.xyz, depth) (+ blurred n_s for --dump)
//!  enhanced (or normal_depth) ─► [curvature_h] ─► curvature_a, curvature_b (row sums of D's taps)
//!  staged: enhanced, row sums ─► [curvature_v] ─► curvature (k, k_u, k_v, w) (+ direction u.xy for --dump)
//!          normal_depth, enhanced, curvature ─► [shade] fullscreen ─► color (RGBA8 sRGB)
//!  fused:  normal_depth, enhanced, row sums ─► [curvature_v+shade] fullscreen ─► color
//!  --estimator shape-operator (not separable; either layout):
//!          enhanced ─► [shape_operator] ─► curvature, direction ─► [shade] as staged
//!  --estimator mesh: [gbuffer] also ─► mesh_curvature (R32F: the mesh's k1 + k2, interpolated)
//!          enhanced, mesh_curvature ─► [mesh_curvature] ─► curvature ─► [shade] as staged
//!  --estimator blend: as hessian, and [gbuffer] also ─► mesh_curvature, which the column
//!          sums (curvature_v or curvature_v+shade) mix in at grazing angles and edges
//!  post-shading stage (FramePlan::post_shading; --technique unsharp-radiance), after
//!          either layout's shading, which then writes its linear radiance to `radiance`:
//!          radiance, normal_depth ─► [technique's compute passes] ─► post_radiance
//!            unsharp-radiance: ─► [unsharp_h] ─► unsharp_rows ─► [unsharp_v] ─► post_radiance
//!          post_radiance ─► [composite] fullscreen, clamped to [0, 1] ─► color
//!            (+ color_linear when read back); the shading's own colour is overwritten
//!  gbshade view: color ─► [present] blit ─► the window's swapchain image (the viewer's
//!          step: timed in a scope of its own, never counted in the technique's frame)
//!          ─► [panel] the viewer's egui panel drawn over it (a viewer step likewise)
//!  --technique exaggerated (instead of the enhancement and the curvature), per blurred
//!          scale i = 1 .. N-1: normal_depth ─► [blur_h.scale<i>] ─► partial ─►
//!          [blur_v.scale<i>] ─► scale_<i> (n_i: the G-buffer's normals blurred at sigma_i);
//!          normal_depth, scale_1 .. ─► [exaggerated] ─► exaggerated (the summed light)
//!          ─► [shade] as staged (in Blinn-Phong's place; the coarsest scale as n')
//!  color (+ the float buffers when asked) ─► copies to host-visible readback buffers
//!          (not for a frame shown in the window: nothing on the host reads it)
//!  probe (Renderer::probe_pixel): every target written ─► a 1x1 copy each into one small
//!          host-visible buffer, instead of the whole images
//! ```
//!
//! `FramePlan` says which of the middle passes run: with `--technique none` or
//! `--normal-mode none` the enhancement passes are skipped, not run as no-ops, so the
//! baselines are timed without them. Every image remembers its last use (gpu/sync.rs), so
//! the barriers here name only where an image goes next, and one that needs no barrier
//! (a skipped pass's output, a read after a read the last write was made visible to)
//! records nothing.
//! `gbshade render --print-frame` prints what this function recorded.

use crate::error::Result;
use crate::gpu::commands::copy_image_to_buffer;
use crate::gpu::recorder::{Recorder, Slot};
use crate::gpu::sync::{self, Use};
use crate::gpu::{pipeline, Buffer, Gpu, Image, MemoryLocation, Owned};
use crate::params::RenderParams;
use crate::params::{Estimator, PostShading};
use crate::passes::compute::Specialization;
use crate::passes::exaggerated::ScaleBlur;
use crate::passes::gbuffer::{DEPTH_FORMAT, MESH_CURVATURE_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{
    blur, curvature, exaggerated, gradient, poisson, unsharp, ComputePass, GBufferPass, GpuMesh, ShadePass,
};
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

    /// Makes the pipelines a frame with `params` and `plan` records (on first use): the
    /// compute passes it runs, specialized (`specialization`; each pass keeps only the
    /// constants its shader declares), and the shading pipeline (the fused layout's pass or
    /// the staged one's, for the style and technique), which it returns for
    /// `FrameInputs::shading`.
    pub fn prepare(&mut self, gpu: &Arc<Gpu>, params: &RenderParams, plan: &FramePlan) -> Result<vk::Pipeline> {
        let spec = specialization(plan);
        if plan.enhance {
            self.blur_h.prepare(gpu, spec)?;
            self.blur_v_enhance.prepare(gpu, spec)?;
        }
        if plan.curvature {
            match plan.estimator {
                e if e.separable() => {
                    self.curvature_h.prepare(gpu, spec)?;
                    self.curvature_v.prepare(gpu, spec)?;
                }
                Estimator::Mesh => self.mesh_curvature.prepare(gpu, spec)?,
                _ => self.shape_operator.prepare(gpu, spec)?,
            }
        }
        if plan.exaggerated_scales > 0 {
            for (blur, &radius) in
                self.exaggerated_blurs.iter_mut().zip(&plan.exaggerated_radii).take(blurred_scales(plan))
            {
                let scale = Specialization { blur_radius: radius, ..spec };
                blur.horizontal.prepare(gpu, scale)?;
                blur.vertical.prepare(gpu, scale)?;
            }
            self.exaggerated.prepare(gpu, spec)?;
        }
        match plan.post_shading {
            Some(PostShading::Unsharp { .. }) => {
                self.unsharp_h.prepare(gpu, spec)?;
                self.unsharp_v.prepare(gpu, spec)?;
            }
            // The solver's kernels have one pipeline each, made with the passes.
            Some(PostShading::Gradient { .. }) => self.gradient_field.prepare(gpu, spec)?,
            None => {}
        }
        if plan.post_shading.is_some() {
            self.composite.prepare(gpu, params.style.style, params.technique, spec)?;
        }
        let shade = if plan.fused { &mut self.curvature_v_shade } else { &mut self.shade };
        shade.prepare(gpu, params.style.style, params.technique, spec)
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

pub use crate::params::FramePlan;

/// How far, in the passes' pixels, a pixel's output reads from around it in a frame with
/// `plan` (each way): the normal blur's radius when the enhancement runs, plus the
/// derivative filter's half size when the curvature does (every estimator reads its r x r
/// window of n', the depth-aware taps included; the shading reads its own pixel), plus the
/// post-shading stage's filter radius when it runs (it reads the shaded radiance around
/// the pixel). A tile rendered with a halo this wide gives its core exactly as the whole
/// frame does.
pub fn tile_halo(plan: &FramePlan) -> u32 {
    let blur = if plan.enhance { plan.blur_radius } else { 0 };
    let curvature = if plan.curvature { plan.half_size } else { 0 };
    let post_shading = plan.post_shading.map_or(0, PostShading::halo);
    blur + curvature + exaggerated_halo(plan) + post_shading
}

/// Exaggerated shading's share of the halo: every scale blurs the G-buffer's normals
/// themselves (not the previous scale's), and the exaggerated pass reads its own pixel of
/// each, so the widest scale's radius (the coarsest's), not their sum.
fn exaggerated_halo(plan: &FramePlan) -> u32 {
    plan.exaggerated_radii.iter().take(blurred_scales(plan)).copied().max().unwrap_or(0)
}

/// How many blurred scales (n_1 .. n_{N-1}) an exaggerated frame of `plan` has; 0 for the
/// other techniques.
fn blurred_scales(plan: &FramePlan) -> usize {
    plan.exaggerated_scales.saturating_sub(1) as usize
}

/// The specialization constants `plan`'s blur, curvature and shading passes are compiled for.
pub fn specialization(plan: &FramePlan) -> Specialization {
    Specialization {
        estimator: plan.estimator.index(),
        blur_radius: plan.blur_radius,
        half_size: plan.half_size,
        lights: plan.lights,
        post_radius: plan.post_shading.map_or(0, PostShading::halo),
    }
}

/// What decides a frame's targets besides its size: which passes run (its plan) and what
/// the host reads back. `Targets::new` allocates at full size only the targets a frame
/// with these needs uses, and a host-visible readback buffer only for what it reads back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameNeeds {
    /// Which optional passes run.
    pub plan: FramePlan,
    /// The float buffers are read back (`--dump`, EXR, 16-bit PNG, the library's
    /// `RunOptions::read_buffers`).
    pub read_buffers: bool,
    /// The linear colour is read back (`--supersample`: the host filters it down) instead
    /// of the 8-bit colour.
    pub read_linear_color: bool,
    /// The frame is shown in a window: nothing is read back.
    pub shown: bool,
    /// A one-pixel probe reads every target the frame wrote (`Renderer::probe_pixel`):
    /// the float buffers are stored at full size, as for `--dump`, but none is copied
    /// whole.
    pub probed: bool,
}

impl FrameNeeds {
    /// The passes' size (`--supersample` N times the image's) and what a frame with
    /// `params` (not yet supersampled) needs of its targets, read back by the host
    /// (reading the float buffers back when `read_buffers`), as `Renderer::render`
    /// allocates them.
    pub fn for_params(params: &RenderParams, read_buffers: bool) -> Result<(u32, u32, FrameNeeds)> {
        let inner = params.supersampled()?;
        let plan = FramePlan::for_params(&inner);
        let needs =
            FrameNeeds { plan, read_buffers, read_linear_color: params.supersample > 1, shown: false, probed: false };
        Ok((inner.width, inner.height, needs))
    }
}

/// One render target: a row of `TARGETS`, what `Targets::new` allocates and
/// `Targets::sizes` counts.
struct Target {
    name: &'static str,
    format: vk::Format,
    usage: vk::ImageUsageFlags,
    /// Whether a frame with these needs uses it. An unused target is a 1 x 1 stand-in,
    /// bound to its pass's slot but never read or written there (the shaders store into
    /// it only under the flags that make it used).
    used: fn(&FrameNeeds) -> bool,
    /// Whether its contents are copied to a host-visible readback buffer (implies used).
    read: fn(&FrameNeeds) -> bool,
}

/// Bytes a pixel of `format` (the formats `TARGETS` uses).
pub fn format_bytes(format: vk::Format) -> u64 {
    match format {
        NORMAL_DEPTH_FORMAT => 16,
        DEPTH_FORMAT | COLOR_FORMAT | MESH_CURVATURE_FORMAT => 4,
        other => unreachable!("no target has format {other:?}"),
    }
}

const FLOAT: vk::ImageUsageFlags =
    vk::ImageUsageFlags::from_raw(vk::ImageUsageFlags::STORAGE.as_raw() | vk::ImageUsageFlags::TRANSFER_SRC.as_raw());
const ATTACHMENT_FLOAT: vk::ImageUsageFlags =
    vk::ImageUsageFlags::from_raw(FLOAT.as_raw() | vk::ImageUsageFlags::COLOR_ATTACHMENT.as_raw());

fn always(_: &FrameNeeds) -> bool {
    true
}
fn never(_: &FrameNeeds) -> bool {
    false
}
fn dumped(n: &FrameNeeds) -> bool {
    n.read_buffers && !n.shown
}
/// The float buffers only the host reads are written: for the readback, a probe, a view
/// of k's terms (which the staged shading reads from the whole curvature buffer), light
/// warping's staged shading (which reads k's terms and direction; fused, it computes
/// them), or the view of n_s (which it reads from `blurred`).
fn stored(n: &FrameNeeds) -> bool {
    dumped(n) || n.probed || n.plan.curvature_terms || (n.plan.light_warping && !n.plan.fused) || n.plan.blurred_normals
}
fn enhanced(n: &FrameNeeds) -> bool {
    n.plan.enhance
}
fn mesh_channel(n: &FrameNeeds) -> bool {
    n.plan.draws_mesh_curvature()
}
fn row_sums(n: &FrameNeeds) -> bool {
    n.plan.curvature && n.plan.estimator.separable()
}
fn curvature_dumped(n: &FrameNeeds) -> bool {
    n.plan.curvature && dumped(n)
}
fn linear_color(n: &FrameNeeds) -> bool {
    n.read_buffers || n.read_linear_color
}
/// Exaggerated shading's blurred scales run (they use the enhancement's blur scratch).
fn exaggerated_blurs(n: &FrameNeeds) -> bool {
    blurred_scales(&n.plan) > 0
}
/// Exaggerated shading's blurred scale `i` (1 ..) is used.
fn exaggerated_scale<const I: usize>(n: &FrameNeeds) -> bool {
    I <= blurred_scales(&n.plan)
}
/// The post-shading stage runs (the shading writes `radiance`, the composite the colour).
fn post_shading(n: &FrameNeeds) -> bool {
    n.plan.post_shading.is_some()
}
fn unsharp(n: &FrameNeeds) -> bool {
    matches!(n.plan.post_shading, Some(PostShading::Unsharp { .. }))
}
/// --technique gradient runs (its result is the Poisson solver's level 0, not post_radiance).
fn gradient(n: &FrameNeeds) -> bool {
    matches!(n.plan.post_shading, Some(PostShading::Gradient { .. }))
}

/// Every target, in the order of `Targets`' fields: adding one is a row here and a field
/// there.
const TARGETS: [Target; 25] = [
    Target { name: "normal_depth", format: NORMAL_DEPTH_FORMAT, usage: ATTACHMENT_FLOAT, used: always, read: dumped },
    Target {
        name: "depth",
        format: DEPTH_FORMAT,
        usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        used: always,
        read: never,
    },
    Target {
        name: "mesh_curvature",
        format: MESH_CURVATURE_FORMAT,
        usage: ATTACHMENT_FLOAT,
        used: mesh_channel,
        read: |n| mesh_channel(n) && dumped(n),
    },
    Target {
        name: "partial",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| enhanced(n) || exaggerated_blurs(n),
        read: never,
    },
    Target {
        name: "enhanced",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: enhanced,
        read: |n| enhanced(n) && dumped(n),
    },
    // Written only for the read-back (FLAG_STORE_FOR_READBACK).
    Target {
        name: "blurred",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| (enhanced(n) || exaggerated_blurs(n)) && stored(n),
        read: |n| enhanced(n) && dumped(n),
    },
    Target { name: "curvature_a", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: row_sums, read: never },
    Target { name: "curvature_b", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: row_sums, read: never },
    // k alone, what the staged shading reads (R32F: a quarter of `curvature`).
    Target {
        name: "curvature_k",
        format: CURVATURE_K_FORMAT,
        usage: vk::ImageUsageFlags::STORAGE,
        used: |n| n.plan.curvature && !n.plan.fused,
        read: never,
    },
    // (k, k_u, k_v, w) and the direction: written only for the read-back.
    Target {
        name: "curvature",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.curvature && stored(n),
        read: curvature_dumped,
    },
    Target {
        name: "direction",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.curvature && stored(n),
        read: curvature_dumped,
    },
    Target {
        name: "color_linear",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| linear_color(n) || n.probed,
        read: |n| linear_color(n) && !n.shown,
    },
    Target {
        name: "color",
        format: COLOR_FORMAT,
        usage: vk::ImageUsageFlags::from_raw(
            vk::ImageUsageFlags::COLOR_ATTACHMENT.as_raw() | vk::ImageUsageFlags::TRANSFER_SRC.as_raw(),
        ),
        used: always,
        // Under --supersample the host makes the colour from the linear one.
        read: |n| !n.shown && !n.read_linear_color,
    },
    // Exaggerated shading: the blurred scales n_1 .. n_7 (unit normals, depth) and the light.
    Target { name: "scale_1", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<1>, read: never },
    Target { name: "scale_2", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<2>, read: never },
    Target { name: "scale_3", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<3>, read: never },
    Target { name: "scale_4", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<4>, read: never },
    Target { name: "scale_5", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<5>, read: never },
    Target { name: "scale_6", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<6>, read: never },
    Target { name: "scale_7", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<7>, read: never },
    Target {
        name: "exaggerated",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.exaggerated_scales > 0,
        read: never,
    },
    // The post-shading stage's: the shading's linear radiance (unclamped), the stage's
    // input; read back with the float buffers.
    Target {
        name: "radiance",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: post_shading,
        read: |n| post_shading(n) && dumped(n),
    },
    // 3D unsharp masking's row sums (sum w m L, sum w m).
    Target { name: "unsharp_rows", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: unsharp, read: never },
    // The stage's linear result before the composite's clamp.
    Target {
        name: "post_radiance",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| post_shading(n) && !gradient(n),
        read: never,
    },
    // --technique gradient: the amplified field's divergence (rgb) and the foreground (a),
    // the Poisson solver's input. Its levels (passes/poisson.rs Levels: about 85 bytes a
    // pixel over the pyramid) are allocated with the targets but not rows here.
    Target { name: "gradient_divergence", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: gradient, read: never },
];

/// The curvature measure k alone, as the staged shading reads it.
pub const CURVATURE_K_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// What one target takes at a frame's size: `--print-frame`'s table and the memory check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TargetSize {
    /// The target's name.
    pub name: &'static str,
    /// Its format.
    pub format: vk::Format,
    /// Its image's bytes (a 1 x 1 stand-in's when the frame does not use it).
    pub image_bytes: u64,
    /// Its host-visible readback buffer's bytes (0 when it is not read back).
    pub readback_bytes: u64,
    /// Whether the frame uses it (else it is a 1 x 1 stand-in).
    pub used: bool,
}

/// An image and, for those read back, its host-visible copy.
pub struct Target2d {
    /// The image the passes use (1 x 1 when the frame does not use it).
    pub image: Image,
    /// Its host-visible copy, for targets read back.
    pub readback: Option<Buffer>,
}

/// Everything a frame renders into, for one image size and one `FrameNeeds`.
pub struct Targets {
    /// The image size.
    pub extent: vk::Extent2D,
    /// What they were allocated for.
    pub needs: FrameNeeds,
    /// G-buffer: view-space normal in xyz, linear depth in w; (0, 0, 0, 0) is background.
    pub normal_depth: Target2d,
    /// Depth attachment of the G-buffer pass (D32).
    pub depth: Target2d,
    /// The mesh's own k1 + k2 per view unit, interpolated (R32F; drawn for `--estimator
    /// mesh` and `blend` only).
    pub mesh_curvature: Target2d,
    /// Horizontal blur sums (sum w m (n - n_c), sum w m).
    pub partial: Target2d,
    /// Enhanced normal n' in xyz, linear depth in w.
    pub enhanced: Target2d,
    /// Blurred normal n_s in xyz, linear depth in w; written only when the float buffers
    /// are read back (FLAG_STORE_FOR_READBACK).
    pub blurred: Target2d,
    /// curvature_h's row sums: (sum diff v dD, sum smooth v dD) and (sum diff v, sum smooth v, D).
    pub curvature_a: Target2d,
    /// The second row sums: (sum diff v, sum smooth v, D).
    pub curvature_b: Target2d,
    /// k alone (R32F), what the staged layout's shading reads.
    pub curvature_k: Target2d,
    /// k, k_u, k_v (per pixel, before tanh), w; written only when the float buffers are
    /// read back (FLAG_STORE_FOR_READBACK).
    pub curvature: Target2d,
    /// Unit direction of k_u in view x, y; written only when the float buffers are read
    /// back (FLAG_STORE_FOR_READBACK: the shading does not read it).
    pub direction: Target2d,
    /// The shading's linear colour before the 8-bit sRGB encoding (stored only when read back).
    pub color_linear: Target2d,
    /// The colour target (RGBA8 sRGB).
    pub color: Target2d,
    /// Exaggerated shading's blurred scales n_1 .. n_7 (unit normal, depth).
    pub scales: [Target2d; 7],
    /// Exaggerated shading's light: (sum over the lights of L E, 1).
    pub exaggerated: Target2d,
    /// The post-shading stage's input: the shading's linear radiance, unclamped.
    pub radiance: Target2d,
    /// 3D unsharp masking's row sums of the radiance's depth-aware Gaussian.
    pub unsharp_rows: Target2d,
    /// The post-shading stage's linear result, what the composite clamps into the colour.
    pub post_radiance: Target2d,
    /// --technique gradient: the amplified gradient field's divergence, the solver's input.
    pub gradient_divergence: Target2d,
    /// --technique gradient: the Poisson solver's levels (their residual readback included).
    pub poisson: Option<poisson::Levels>,
    gbuffer_framebuffer: Owned<vk::Framebuffer>,
    /// Only when the mesh's curvature is drawn (its attachment is full size then).
    gbuffer_mesh_framebuffer: Option<Owned<vk::Framebuffer>>,
    shade_framebuffer: Owned<vk::Framebuffer>,
}

impl Targets {
    /// What each target takes for a `width` x `height` frame with `needs`, in `TARGETS`'
    /// order: what `Targets::new` allocates.
    /// The Poisson solver's levels (--technique gradient) come last: not a row of
    /// `TARGETS` (a pyramid, not one image of the frame's size), but counted the same way.
    pub fn sizes(width: u32, height: u32, needs: &FrameNeeds) -> Vec<TargetSize> {
        let pixels = width as u64 * height as u64;
        let mut sizes: Vec<TargetSize> = TARGETS
            .iter()
            .map(|t| {
                let used = (t.used)(needs);
                let per_pixel = format_bytes(t.format);
                TargetSize {
                    name: t.name,
                    format: t.format,
                    image_bytes: per_pixel * if used { pixels } else { 1 },
                    readback_bytes: if (t.read)(needs) { per_pixel * pixels } else { 0 },
                    used,
                }
            })
            .collect();
        if let Some(PostShading::Gradient { cycles }) = needs.plan.post_shading {
            let extent = vk::Extent2D { width, height };
            let image_bytes = if pixels == 0 { 0 } else { poisson::Levels::bytes(extent, cycles) };
            sizes.push(TargetSize {
                name: "poisson_levels",
                format: poisson::FORMAT,
                image_bytes,
                readback_bytes: 0,
                used: true,
            });
        }
        sizes
    }

    /// The bytes a frame's targets and readback buffers take at this size.
    pub fn bytes(width: u32, height: u32, needs: &FrameNeeds) -> u64 {
        Self::sizes(width, height, needs).iter().map(|s| s.image_bytes + s.readback_bytes).sum()
    }

    /// The bytes a pixel of the used targets and readback buffers (the 1 x 1 stand-ins
    /// apart): what `bytes` grows by per pixel.
    /// (Measured over a 1024 x 1024 frame: the Poisson solver's pyramid grows by about
    /// 4/3 of its finest level a pixel, not by a whole number of bytes.)
    pub fn bytes_per_pixel(needs: &FrameNeeds) -> u64 {
        const SIDE: u32 = 1024;
        (Self::bytes(SIDE, SIDE, needs) - Self::bytes(0, 0, needs)).div_ceil(SIDE as u64 * SIDE as u64)
    }

    /// Allocates every target for `extent` and `needs` (the unused ones 1 x 1).
    pub fn new(gpu: &Arc<Gpu>, passes: &Passes, extent: vk::Extent2D, needs: FrameNeeds) -> Result<Targets> {
        let pixels = extent.width as u64 * extent.height as u64;
        let make = |t: &Target| -> Result<Target2d> {
            let aspect =
                if t.format == DEPTH_FORMAT { vk::ImageAspectFlags::DEPTH } else { vk::ImageAspectFlags::COLOR };
            let size = if (t.used)(&needs) { extent } else { vk::Extent2D { width: 1, height: 1 } };
            let image = Image::new_2d(gpu, t.name, size, t.format, t.usage, aspect)?;
            let readback = if (t.read)(&needs) {
                let name = format!("{}.readback", t.name);
                let bytes = pixels * format_bytes(t.format);
                Some(Buffer::new(gpu, &name, bytes, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?)
            } else {
                None
            };
            Ok(Target2d { image, readback })
        };
        let [normal_depth, depth, mesh_curvature, partial, enhanced, blurred, curvature_a, curvature_b, curvature_k, curvature, direction, color_linear, color, s1, s2, s3, s4, s5, s6, s7, exaggerated, radiance, unsharp_rows, post_radiance, gradient_divergence] =
            &TARGETS;
        let (normal_depth, depth, mesh_curvature) = (make(normal_depth)?, make(depth)?, make(mesh_curvature)?);
        let color = make(color)?;
        let gbuffer_framebuffer = pipeline::framebuffer(
            gpu,
            "gbuffer.framebuffer",
            &passes.gbuffer.render_pass,
            &[normal_depth.image.view, depth.image.view],
            extent,
        )?;
        let gbuffer_mesh_framebuffer = if needs.plan.draws_mesh_curvature() {
            Some(pipeline::framebuffer(
                gpu,
                "gbuffer_mesh.framebuffer",
                &passes.gbuffer.mesh_render_pass,
                &[normal_depth.image.view, mesh_curvature.image.view, depth.image.view],
                extent,
            )?)
        } else {
            None
        };
        let shade_framebuffer =
            pipeline::framebuffer(gpu, "shade.framebuffer", &passes.shade.render_pass, &[color.image.view], extent)?;
        Ok(Targets {
            extent,
            needs,
            normal_depth,
            depth,
            mesh_curvature,
            partial: make(partial)?,
            enhanced: make(enhanced)?,
            blurred: make(blurred)?,
            curvature_a: make(curvature_a)?,
            curvature_b: make(curvature_b)?,
            curvature_k: make(curvature_k)?,
            curvature: make(curvature)?,
            direction: make(direction)?,
            color_linear: make(color_linear)?,
            color,
            scales: [make(s1)?, make(s2)?, make(s3)?, make(s4)?, make(s5)?, make(s6)?, make(s7)?],
            exaggerated: make(exaggerated)?,
            radiance: make(radiance)?,
            unsharp_rows: make(unsharp_rows)?,
            post_radiance: make(post_radiance)?,
            gradient_divergence: make(gradient_divergence)?,
            poisson: match needs.plan.post_shading {
                Some(PostShading::Gradient { cycles }) => Some(poisson::Levels::new(gpu, extent, cycles)?),
                _ => None,
            },
            gbuffer_framebuffer,
            gbuffer_mesh_framebuffer,
            shade_framebuffer,
        })
    }

    /// What `--print-frame` lists of these targets.
    pub fn listed(&self) -> Vec<crate::gpu::recorder::ListedTarget> {
        let pixels = self.extent.width as u64 * self.extent.height as u64;
        Self::sizes(self.extent.width, self.extent.height, &self.needs)
            .into_iter()
            .map(|s| crate::gpu::recorder::ListedTarget {
                name: s.name.to_string(),
                format: format!("{:?}", s.format),
                image_bytes: s.image_bytes,
                readback_bytes: s.readback_bytes,
                bytes_per_pixel: if s.used { (s.image_bytes + s.readback_bytes) / pixels.max(1) } else { 0 },
            })
            .collect()
    }

    /// Every target, in `TARGETS`' order.
    fn all(&self) -> Vec<&Target2d> {
        let mut all = vec![
            &self.normal_depth,
            &self.depth,
            &self.mesh_curvature,
            &self.partial,
            &self.enhanced,
            &self.blurred,
            &self.curvature_a,
            &self.curvature_b,
            &self.curvature_k,
            &self.curvature,
            &self.direction,
            &self.color_linear,
            &self.color,
        ];
        all.extend(&self.scales);
        all.push(&self.exaggerated);
        all.extend([&self.radiance, &self.unsharp_rows, &self.post_radiance, &self.gradient_divergence]);
        all
    }
}

/// What varies from frame to frame besides the targets.
pub struct FrameInputs<'a> {
    /// The uploaded mesh.
    pub mesh: &'a GpuMesh,
    /// Set 0 of every pass: the frame uniforms.
    pub globals: vk::DescriptorSet,
    /// Which optional passes run.
    pub plan: FramePlan,
    /// --technique gradient: the Poisson solver's anchor weight eps (--gradient-anchor).
    pub gradient_anchor: f32,
    /// Also copy the float buffers (G-buffer, n', n_s, curvature, direction) to the host.
    pub read_buffers: bool,
    /// Also copy the linear colour to the host (the supersampled image filtered down on
    /// the host); implied by `read_buffers`.
    pub read_linear_color: bool,
    /// The shading pipeline for this frame's style, technique and layout (ShadePass::prepare).
    pub shading: vk::Pipeline,
    /// The window's acquired swapchain image, when the frame is shown (`gbshade view`).
    pub present: Option<&'a Image>,
    /// What the viewer draws over the window's image after the present blit (its panel).
    pub panel: Option<&'a dyn Overlay>,
    /// A one-pixel readback of every target written instead of the whole-image copies
    /// (`Renderer::probe_pixel`).
    pub probe: Option<PixelProbe<'a>>,
    /// Copy the colour (and what `read_buffers` asks) to the host; false for a frame
    /// nobody on the host reads (shown in the window, or timed as `render`'s frame rate
    /// by `Renderer::render_unread`).
    pub readback: bool,
}

/// Draws over the window's image, inside a dynamic rendering of it (colour attachment,
/// loaded and stored): the viewer's panel. Lives above the frame (src/cli/view/), which
/// knows only that it draws.
pub trait Overlay {
    /// Records the drawing into `cmd`, between the begin and the end of the rendering
    /// into `window`.
    fn record(&self, cmd: vk::CommandBuffer, window: &Image) -> Result<()>;
}

/// Where a one-pixel probe reads: the pixel (at the passes' resolution) and the small
/// host-visible buffer that gets one `pixel_probe::SLOT_BYTES` slot per target of
/// `probed_targets`, in its order.
pub struct PixelProbe<'a> {
    /// The pixel, from the top left.
    pub pixel: vk::Offset2D,
    /// The host-visible buffer the texels are copied into.
    pub buffer: &'a Buffer,
}

/// The targets a frame of `plan` wrote that a probe reads (with FLAG_STORE_FOR_READBACK,
/// as for `--dump`), in frame order: the G-buffer, n' and n_s where the enhancement ran,
/// k and its direction where the curvature ran, the mesh's curvature where it was drawn,
/// the post-shading stage's radiance and result where it ran, the linear colour and the
/// colour.
pub fn probed_targets<'t>(t: &'t Targets, plan: &FramePlan) -> Vec<&'t Target2d> {
    let mut out = vec![&t.normal_depth];
    if plan.enhance {
        out.extend([&t.enhanced, &t.blurred]);
    }
    if plan.curvature {
        out.extend([&t.curvature, &t.direction]);
    }
    if plan.draws_mesh_curvature() {
        out.push(&t.mesh_curvature);
    }
    match plan.post_shading {
        // --technique gradient's result is the solver's, which the composite reads.
        Some(PostShading::Gradient { .. }) => out.extend([&t.radiance, &t.gradient_divergence]),
        Some(_) => out.extend([&t.radiance, &t.post_radiance]),
        None => {}
    }
    out.extend([&t.color_linear, &t.color]);
    out
}

impl FrameInputs<'_> {
    /// What these inputs need of the targets (`Targets::new`).
    pub fn needs(&self) -> FrameNeeds {
        FrameNeeds {
            plan: self.plan,
            read_buffers: self.read_buffers,
            read_linear_color: self.read_linear_color,
            shown: self.present.is_some(),
            probed: self.probe.is_some(),
        }
    }
}

/// Records one whole frame.
pub fn record(rec: &mut Recorder, passes: &Passes, t: &Targets, inputs: &FrameInputs) -> Result<()> {
    use sync::{COLOR_ATTACHMENT, COMPUTE_READ, COMPUTE_WRITE, DEPTH_ATTACHMENT, FRAGMENT_READ, SHADER_READ, STORAGE};
    let (plan, globals, extent) = (inputs.plan, inputs.globals, t.extent);
    let spec = specialization(&plan);
    let (nd, depth, color) = (&t.normal_depth.image, &t.depth.image, &t.color.image);
    let mesh_k = &t.mesh_curvature.image;
    let (partial, enhanced, blurred) = (&t.partial.image, &t.enhanced.image, &t.blurred.image);
    let (rows_a, rows_b) = (&t.curvature_a.image, &t.curvature_b.image);
    let (curvature, direction, linear) = (&t.curvature.image, &t.direction.image, &t.color_linear.image);
    let k_alone = &t.curvature_k.image;
    // Where the shading writes its linear colour: the post-shading stage's input when it
    // runs, else the read-back's linear colour.
    let shaded = if plan.post_shading.is_some() { &t.radiance.image } else { linear };
    let post = [&t.radiance.image, &t.unsharp_rows.image, &t.post_radiance.image];

    // Every target starts the frame discarded, once all earlier work on the queue is done
    // with it, in the layout of its first use. The storage images go to GENERAL for any
    // shader use: a skipped pass leaves its output unwritten but in the layout the shading
    // pass's descriptors name.
    rec.discard(&[(nd, COLOR_ATTACHMENT), (depth, DEPTH_ATTACHMENT), (color, COLOR_ATTACHMENT)]);
    // The mesh's curvature is drawn only for the estimators that read it; otherwise it
    // waits in GENERAL, bound but unread by the curvature's column sums.
    let mesh_channel = plan.draws_mesh_curvature();
    let mesh_estimator = plan.curvature && plan.estimator == Estimator::Mesh;
    rec.discard(&[(mesh_k, if mesh_channel { COLOR_ATTACHMENT } else { STORAGE })]);
    let mut storage = vec![partial, enhanced, blurred, rows_a, rows_b, k_alone, curvature, direction, linear];
    // The post-shading stage's and exaggerated shading's targets are bound by their own
    // passes only: the other frames leave them alone.
    if plan.post_shading.is_some() {
        storage.extend(post);
    }
    if plan.exaggerated_scales > 0 {
        storage.extend(t.scales.iter().map(|s| &s.image).chain([&t.exaggerated.image]));
    }
    rec.discard(&storage.iter().map(|&image| (image, STORAGE)).collect::<Vec<_>>());
    // Where a recording of one pass alone must leave every target (Recorder::isolating).
    let starts: Vec<_> =
        [nd, depth, mesh_k, color].iter().chain(&storage).map(|&i| (i, i.state.get().last.layout)).collect();

    // Pass 1: G-buffer (with the mesh's curvature as a second attachment for the mesh and
    // blend estimators only: the others do not pay for its bandwidth).
    rec.to(&[(nd, COLOR_ATTACHMENT), (depth, DEPTH_ATTACHMENT)]);
    if mesh_channel {
        rec.to(&[(mesh_k, COLOR_ATTACHMENT)]);
        let framebuffer = t.gbuffer_mesh_framebuffer.as_ref().ok_or_else(|| {
            crate::error::Error::Device("the targets were allocated without the mesh's curvature".into())
        })?;
        passes.gbuffer.record(rec, framebuffer, globals, inputs.mesh, (nd, depth, Some(mesh_k)))?;
    } else {
        passes.gbuffer.record(rec, &t.gbuffer_framebuffer, globals, inputs.mesh, (nd, depth, None))?;
    }
    rec.to(&[(nd, SHADER_READ)]);

    // Exaggerated shading (instead of passes 2 to 4): its scales and its light.
    let exaggerated = plan.exaggerated_scales > 0;
    if exaggerated {
        record_exaggerated(rec, passes, t, inputs)?;
    }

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
    // The buffer views of n_s and of the mesh's curvature: the staged shading reads them
    // in the slots of n' and of k (the fused layout binds the mesh's curvature already).
    let shaded_normals = if plan.blurred_normals { blurred } else { normals };
    let shaded_k = if plan.mesh_curvature_view { mesh_k } else { k_alone };

    // Pass 4: curvature of those normals. The separable estimators: the rows' sums, then
    // the columns'.
    let separable = plan.curvature && plan.estimator.separable();
    if separable {
        rec.to(&[(rows_a, COMPUTE_WRITE), (rows_b, COMPUTE_WRITE)]);
        passes.curvature_h.dispatch(rec, globals, &[normals, rows_a, rows_b], extent, spec)?;
    }
    if plan.fused {
        // Pass 4b + 5, fused: the columns' sums inside the shading, where k is used (it is
        // stored only for the read-back).
        rec.to(&[(rows_a, FRAGMENT_READ), (rows_b, FRAGMENT_READ), (mesh_k, FRAGMENT_READ), (color, COLOR_ATTACHMENT)]);
        rec.to(&[(curvature, sync::FRAGMENT_WRITE), (direction, sync::FRAGMENT_WRITE), (shaded, sync::FRAGMENT_WRITE)]);
        let images = [nd, normals, rows_a, rows_b, mesh_k, curvature, direction, shaded];
        passes.curvature_v_shade.record(rec, inputs.shading, &t.shade_framebuffer, globals, &images, color)?;
    } else {
        if separable {
            rec.to(&[(rows_a, COMPUTE_READ), (rows_b, COMPUTE_READ), (curvature, COMPUTE_WRITE)]);
            rec.to(&[(direction, COMPUTE_WRITE), (mesh_k, COMPUTE_READ), (k_alone, COMPUTE_WRITE)]);
            let images = [normals, rows_a, rows_b, mesh_k, curvature, direction, k_alone];
            passes.curvature_v.dispatch(rec, globals, &images, extent, spec)?;
        } else if mesh_estimator {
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
        // Pass 5: shading. Exaggerated shading's light takes the curvature slot (the views
        // of k's terms, which it does not serve, are that slot's only other readers), and
        // its coarsest scale the shading normals' (the enhanced-normals view shows it).
        let (normals, fifth) = match exaggerated {
            true => (blurred_scales(&plan).checked_sub(1).map_or(nd, |i| &t.scales[i].image), &t.exaggerated.image),
            false => (shaded_normals, curvature),
        };
        rec.to(&[(shaded_k, FRAGMENT_READ), (color, COLOR_ATTACHMENT), (shaded, sync::FRAGMENT_WRITE)]);
        rec.to(&[(fifth, FRAGMENT_READ), (direction, FRAGMENT_READ)]);
        let images = [nd, normals, shaded_k, shaded, fifth, direction];
        passes.shade.record(rec, inputs.shading, &t.shade_framebuffer, globals, &images, color)?;
    }

    // The post-shading stage, where the plan runs it: the technique's compute passes on the
    // shaded radiance, then the composite into the colour.
    if let Some(stage) = plan.post_shading {
        record_post_shading(rec, passes, t, inputs, stage)?;
    }

    // The viewer's step: the colour image to the window's image, its old contents
    // discarded (the acquire's semaphore, waited for before this, orders it after the
    // presentation engine's read), then handed to the present.
    if let Some(window) = inputs.present {
        rec.discard(&[(window, sync::BLIT_WRITE)]);
        rec.to(&[(color, sync::BLIT_READ), (window, sync::BLIT_WRITE)]);
        let bound = [(Slot::read("color"), color, sync::BLIT_READ), (Slot::write("window"), window, sync::BLIT_WRITE)];
        let gpu = rec.gpu;
        rec.viewer_pass("present", "blit", &bound, |cmd| blit(gpu, cmd, color, window))?;
        // The viewer's panel over the blitted image, blended onto it (where the window's
        // images can be drawn into: they have a view).
        if let Some(panel) = inputs.panel.filter(|_| window.view != vk::ImageView::null()) {
            rec.to(&[(window, COLOR_ATTACHMENT)]);
            let bound = [(Slot::write("window"), window, COLOR_ATTACHMENT)];
            rec.viewer_pass("panel", "egui", &bound, |cmd| draw_over(gpu, cmd, window, panel))?.transpose()?;
        }
        rec.to(&[(window, sync::PRESENT)]);
    }

    // Readback (not a pass of the technique, so outside the timing scopes). A frame shown
    // in a window is read by nobody on the host: it copies nothing.
    if let Some(probe) = &inputs.probe {
        record_probe(rec, &probed_targets(t, &plan), probe);
    } else if inputs.readback {
        // --technique gradient: the solver's residual per cycle (a small copy).
        if let Some(levels) = t.poisson.as_ref().filter(|_| plan.post_shading.is_some()) {
            levels.record_readback(rec);
        }
        // What these inputs read back (TARGETS' `read`), each into its own buffer.
        let needs = inputs.needs();
        let mut copies = Vec::new();
        for (row, target) in TARGETS.iter().zip(t.all()) {
            if (row.read)(&needs) {
                if target.readback.is_none() {
                    let what = format!("{} is read back but its targets were allocated without a buffer", row.name);
                    return Err(crate::error::Error::Device(what));
                }
                copies.push(target);
            }
        }
        let to_copy: Vec<(&Image, Use)> = copies.iter().map(|c| (&c.image, sync::TRANSFER_READ)).collect();
        rec.to(&to_copy);
        let buffers: Vec<&Buffer> = copies.iter().map(|c| c.readback.as_ref().expect("read back")).collect();
        for b in &buffers {
            sync::forget(b); // the host read the previous frame's copy before this submission
        }
        rec.buffers_to(&buffers.iter().map(|&b| (b, sync::TRANSFER_WRITE)).collect::<Vec<_>>());
        let bound: Vec<_> = to_copy.iter().map(|&(image, u)| (Slot::read(image_name(image)), image, u)).collect();
        let gpu = rec.gpu;
        rec.untimed("readback", "copy", &bound, |cmd| {
            for c in &copies {
                copy_image_to_buffer(gpu, cmd, &c.image, c.readback.as_ref().expect("read back"));
            }
        });
        rec.buffers_to(&buffers.iter().map(|&b| (b, sync::HOST_READ)).collect::<Vec<_>>());
    }
    rec.restore(&starts);
    Ok(())
}

/// Exaggerated shading's passes (`--technique exaggerated`): per blurred scale i = 1 ..
/// N-1, the G-buffer's normals blurred at sigma_i by the normal blur's two passes compiled
/// for that scale's radius (partial is their scratch, reused by each scale in turn), into
/// scale_i; then the exaggerated pass sums the scales' terms into its light.
fn record_exaggerated(rec: &mut Recorder, passes: &Passes, t: &Targets, inputs: &FrameInputs) -> Result<()> {
    use sync::{COMPUTE_READ, COMPUTE_WRITE, SHADER_READ};
    let (plan, globals, extent) = (inputs.plan, inputs.globals, t.extent);
    let spec = specialization(&plan);
    let (nd, partial, blurred_scratch) = (&t.normal_depth.image, &t.partial.image, &t.blurred.image);
    let scales = &t.scales[..blurred_scales(&plan)];
    for ((blur, scale), &radius) in passes.exaggerated_blurs.iter().zip(scales).zip(&plan.exaggerated_radii) {
        let spec = Specialization { blur_radius: radius, ..spec };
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
    passes.exaggerated.dispatch(rec, globals, &images, extent, spec)
}

/// The post-shading stage (FramePlan::post_shading), after the shading has written its
/// linear radiance into `radiance` (FLAG_POST_SHADING): the technique's compute passes,
/// which read it and the G-buffer (for their depth-aware weights) and leave their linear
/// result in `post_radiance`; then the composite, a fullscreen pass that clamps that result
/// into the colour target and, when the linear colour is read back, into `color_linear`.
/// Every technique of the stage ends with the same composite.
fn record_post_shading(
    rec: &mut Recorder,
    passes: &Passes,
    t: &Targets,
    inputs: &FrameInputs,
    stage: PostShading,
) -> Result<()> {
    use sync::{COLOR_ATTACHMENT, COMPUTE_READ, COMPUTE_WRITE, FRAGMENT_READ, FRAGMENT_WRITE};
    let (globals, extent, spec) = (inputs.globals, t.extent, specialization(&inputs.plan));
    let (nd, radiance, result) = (&t.normal_depth.image, &t.radiance.image, &t.post_radiance.image);
    let (color, linear) = (&t.color.image, &t.color_linear.image);
    rec.to(&[(radiance, COMPUTE_READ)]);
    match stage {
        // 3D unsharp masking: the depth-aware Gaussian's row sums, then the column sums with
        // the gain, L + lambda (L - G*L).
        PostShading::Unsharp { .. } => {
            let rows = &t.unsharp_rows.image;
            rec.to(&[(rows, COMPUTE_WRITE)]);
            passes.unsharp_h.dispatch(rec, globals, &[nd, radiance, rows], extent, spec)?;
            rec.to(&[(rows, COMPUTE_READ), (result, COMPUTE_WRITE)]);
            passes.unsharp_v.dispatch(rec, globals, &[nd, radiance, rows, result], extent, spec)?;
        }
        // 3D gradient enhancement: the amplified gradient field's divergence, then the
        // screened Poisson solve anchored to the radiance (its set-up and one timing scope
        // per V-cycle, passes/poisson.rs), whose level-0 solution the composite reads.
        PostShading::Gradient { cycles } => {
            let divergence = &t.gradient_divergence.image;
            rec.to(&[(nd, COMPUTE_READ), (divergence, COMPUTE_WRITE)]);
            passes.gradient_field.dispatch(rec, globals, &[nd, radiance, divergence], extent, spec)?;
            rec.to(&[(divergence, COMPUTE_READ)]);
            let levels = t.poisson.as_ref().ok_or_else(|| {
                crate::error::Error::Device("the targets were allocated without the Poisson solver's levels".into())
            })?;
            let settings = poisson::Settings { eps: inputs.gradient_anchor, cycles, start_at_anchor: true };
            let solution = passes.poisson.record(rec, divergence, radiance, levels, settings)?;
            rec.to(&[(solution, FRAGMENT_READ), (color, COLOR_ATTACHMENT), (linear, FRAGMENT_WRITE)]);
            let pipeline = passes.composite.single()?;
            return passes.composite.record(rec, pipeline, &t.shade_framebuffer, globals, &[solution, linear], color);
        }
    }
    rec.to(&[(result, FRAGMENT_READ), (color, COLOR_ATTACHMENT), (linear, FRAGMENT_WRITE)]);
    let pipeline = passes.composite.single()?;
    passes.composite.record(rec, pipeline, &t.shade_framebuffer, globals, &[result, linear], color)
}

/// The probe's step: a 1x1 copy of each of `targets` at the probe's pixel into its slot of
/// the probe buffer (untimed, like the readback it replaces).
fn record_probe(rec: &mut Recorder, targets: &[&Target2d], probe: &PixelProbe) {
    let to_copy: Vec<(&Image, Use)> = targets.iter().map(|c| (&c.image, sync::TRANSFER_READ)).collect();
    rec.to(&to_copy);
    sync::forget(probe.buffer); // the host read the previous probe before this submission
    rec.buffers_to(&[(probe.buffer, sync::TRANSFER_WRITE)]);
    let bound: Vec<_> = to_copy.iter().map(|&(image, u)| (Slot::read(image_name(image)), image, u)).collect();
    let gpu = rec.gpu;
    rec.untimed("probe", "copy", &bound, |cmd| {
        for (slot, c) in targets.iter().enumerate() {
            let region = vk::BufferImageCopy::default()
                .buffer_offset(slot as u64 * crate::pixel_probe::SLOT_BYTES)
                .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(c.image.aspect).layer_count(1))
                .image_offset(vk::Offset3D { x: probe.pixel.x, y: probe.pixel.y, z: 0 })
                .image_extent(vk::Extent3D { width: 1, height: 1, depth: 1 });
            let (image, buffer) = (c.image.raw, probe.buffer.raw);
            unsafe {
                gpu.device.cmd_copy_image_to_buffer(
                    cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer,
                    &[region],
                )
            };
        }
    });
    rec.buffers_to(&[(probe.buffer, sync::HOST_READ)]);
}

/// The name of a target, as frame.rs's TARGETS spell it.
pub fn target_name(t: &Target2d) -> &'static str {
    image_name(&t.image)
}

/// The name of a target (they are named after `TARGETS`, which are 'static).
fn image_name(image: &Image) -> &'static str {
    TARGETS.iter().find(|t| t.name == image.name).map(|t| t.name).unwrap_or("image")
}

/// Blits the whole of `from` (TRANSFER_SRC_OPTIMAL) onto the whole of `to`
/// (TRANSFER_DST_OPTIMAL): the codes as they are where both are sRGB and the same size
/// (nearest); filtered where the sizes differ (`--supersample`, approximated on screen).
fn blit(gpu: &Gpu, cmd: vk::CommandBuffer, from: &Image, to: &Image) {
    let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let region = vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(from.extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner(to.extent)]);
    let filter = if from.extent == to.extent { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
    unsafe {
        gpu.device.cmd_blit_image(
            cmd,
            from.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            to.raw,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
            filter,
        )
    };
}

/// Records `overlay` inside a dynamic rendering of `window` (COLOR_ATTACHMENT_OPTIMAL) that
/// keeps what the blit wrote.
fn draw_over(gpu: &Gpu, cmd: vk::CommandBuffer, window: &Image, overlay: &dyn Overlay) -> Result<()> {
    let attachments = [vk::RenderingAttachmentInfo::default()
        .image_view(window.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)];
    let info = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: window.extent })
        .layer_count(1)
        .color_attachments(&attachments);
    unsafe { gpu.device.cmd_begin_rendering(cmd, &info) };
    let drawn = overlay.record(cmd, window);
    unsafe { gpu.device.cmd_end_rendering(cmd) };
    drawn
}
