//! What a frame runs, derived once from its parameters where they enter
//! (`Planned::new`, at the renderer's door): which passes (`FramePlan`), and what decides
//! its targets besides their size (`FrameNeeds`). Everything below the door takes these,
//! or plain values, never the parameters again.

use super::{exaggerated, Estimator, NormalMode, PassLayout, RenderParams, Technique, MAX_LIGHTS};
use crate::error::Result;

/// Which optional passes a frame runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct FramePlan {
    /// The technique (`--technique`): which rows of techniques::TECHNIQUES record the
    /// frame's passes (not in frame.json's `passes_run`, which lists the passes).
    #[serde(skip)]
    pub technique: Technique,
    /// blur_h and blur_v+enhance: n' differs from n.
    pub enhance: bool,
    /// curvature: k is used by the shading or shown.
    pub curvature: bool,
    /// The fused layout with curvature to compute by a separable estimator: curvature_v
    /// runs inside the shading pass.
    pub fused: bool,
    /// Which curvature estimator's passes run (when `curvature`).
    pub estimator: Estimator,
    /// The normal blur's radius (Enhancement::blur_radius): the blur passes are compiled
    /// for it (a specialization constant), so their loops unroll over a register window.
    pub blur_radius: u32,
    /// The derivative filter's half size (Enhancement::half_size), likewise for the
    /// separable curvature passes.
    pub half_size: u32,
    /// The number of lights, likewise for the shading passes.
    pub lights: u32,
    /// Exaggerated shading's normal scales N (`--technique exaggerated`; 0 otherwise): the
    /// blurred scales n_1 .. n_{N-1} and the exaggerated pass run.
    pub exaggerated_scales: u32,
    /// The blur radius of each blurred scale n_1 .. n_{N-1} (0 past the last): each scale's
    /// blur passes are compiled for theirs.
    pub exaggerated_radii: [u32; exaggerated::MAX_BLURRED],
    /// The style is a view of k's terms (Style::views_curvature_terms): the curvature
    /// passes store the whole (k, k_u, k_v, w), as for the read-back, and the staged
    /// shading reads it.
    pub curvature_terms: bool,
    /// Light warping shades: the curvature passes store the whole (k, k_u, k_v, w) and
    /// k_u's direction, as for the read-back, and the staged shading reads both.
    pub light_warping: bool,
    /// The style is the view of n_s (Style::views_blurred_normals): the blur runs, and
    /// blur_v+enhance stores the blurred normals, as for the read-back, and the staged
    /// shading reads them in n''s slot (the fused layout's slot of n' also feeds its
    /// curvature, so this view shades in the staged layout).
    pub blurred_normals: bool,
    /// The style is the view of the mesh's own curvature (Style::views_mesh_curvature):
    /// the G-buffer draws it whatever the estimator, and the staged shading reads it in
    /// k's slot (the fused layout binds it already).
    pub mesh_curvature_view: bool,
    /// The post-shading stage (frame.rs): the shading writes its linear radiance into a
    /// float target, compute passes work on it, a composite pass writes the colour. None:
    /// the shading writes the colour itself.
    pub post_shading: Option<PostShading>,
}

/// Which technique's passes the post-shading stage runs between the shading and the
/// composite (frame.rs), with what their shaders are compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PostShading {
    /// 3D unsharp masking: the depth-aware Gaussian of the radiance, separable
    /// (unsharp_h, unsharp_v), of this radius in pixels (a specialization constant).
    Unsharp {
        /// ceil(3 sigma).
        radius: u32,
    },
    /// 3D gradient enhancement: the amplified gradient field's divergence
    /// (gradient_field), then the Poisson solver's set-up and V-cycles (passes/poisson.rs).
    Gradient {
        /// The solver's V-cycles (its timing scopes and residual bands).
        cycles: u32,
    },
}

impl PostShading {
    /// How far a pixel's output reads from around it, each way (frame.rs tile_halo).
    pub fn halo(self) -> u32 {
        match self {
            PostShading::Unsharp { radius } => radius,
            // The Poisson solve is global: the frame is never tiled (RenderParams::validate).
            PostShading::Gradient { .. } => 0,
        }
    }
}

impl FramePlan {
    /// The G-buffer also draws the mesh's own curvature (the mesh and blend estimators, and
    /// its view).
    pub fn draws_mesh_curvature(&self) -> bool {
        (self.curvature && self.estimator.uses_mesh_curvature()) || self.mesh_curvature_view
    }
}

impl FramePlan {
    /// The passes a frame with `params` runs.
    pub fn for_params(params: &RenderParams) -> FramePlan {
        let scales = matches!(params.technique, Technique::Gbs | Technique::Rs | Technique::LightWarping);
        let exaggerated = params.technique == Technique::Exaggerated;
        FramePlan {
            technique: params.technique,
            // The view of n_s blurs whatever the technique (n' is then what it makes of it).
            enhance: params.effective_normal_mode() != NormalMode::None || params.style.style.views_blurred_normals(),
            curvature: scales || params.style.style.views_curvature(),
            fused: params.passes == PassLayout::Fused
                && (scales || params.style.style.views_curvature())
                && params.enhancement.estimator.separable()
                && !params.style.style.views_blurred_normals(),
            estimator: params.enhancement.estimator,
            blur_radius: params.enhancement.blur_radius(),
            half_size: params.enhancement.half_size(),
            lights: params.lights_in_use().len().min(MAX_LIGHTS) as u32,
            exaggerated_scales: if exaggerated { params.exaggerated.scales } else { 0 },
            exaggerated_radii: if exaggerated { params.exaggerated.radii() } else { [0; exaggerated::MAX_BLURRED] },
            curvature_terms: params.style.style.views_curvature_terms(),
            light_warping: params.technique == Technique::LightWarping,
            blurred_normals: params.style.style.views_blurred_normals(),
            mesh_curvature_view: params.style.style.views_mesh_curvature(),
            post_shading: match params.technique {
                Technique::UnsharpRadiance => Some(PostShading::Unsharp { radius: params.unsharp.radius() }),
                Technique::Gradient => Some(PostShading::Gradient { cycles: params.gradient.cycles }),
                _ => None,
            },
        }
    }
}

impl FramePlan {
    /// How many blurred scales (n_1 .. n_{N-1}) an exaggerated frame has; 0 for the other
    /// techniques.
    pub fn blurred_scales(&self) -> usize {
        self.exaggerated_scales.saturating_sub(1) as usize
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
    /// (reading the float buffers back when `read_buffers`): `Planned::new`'s.
    pub fn for_params(params: &RenderParams, read_buffers: bool) -> Result<(u32, u32, FrameNeeds)> {
        let planned = Planned::new(params, read_buffers)?;
        Ok((planned.inner.width, planned.inner.height, planned.needs))
    }
}

/// A frame's parameters as asked and as the passes run them, with its plan and needs:
/// derived once, where the parameters enter the renderer.
#[derive(Clone, Debug)]
pub struct Planned {
    /// As asked: the image's size, the supersampling factor, `--tile`, and the lengths the
    /// mesh's own curvature is smoothed over (RenderParams::mesh_smoothing_radius).
    pub outer: RenderParams,
    /// As the passes run them (RenderParams::supersampled): the passes' size and scaled
    /// lengths.
    pub inner: RenderParams,
    /// The supersampling factor N (1 without).
    pub n: u32,
    /// Which passes run and what the host reads back (neither shown nor probed: the
    /// renderer says so per frame).
    pub needs: FrameNeeds,
}

impl Planned {
    /// Validates `params` (once) and derives what the frame runs, reading the float
    /// buffers back when `read_buffers`.
    pub fn new(params: &RenderParams, read_buffers: bool) -> Result<Planned> {
        let inner = params.validated()?;
        let n = params.supersample.max(1);
        let plan = FramePlan::for_params(&inner);
        let needs = FrameNeeds { plan, read_buffers, read_linear_color: n > 1, shown: false, probed: false };
        Ok(Planned { outer: params.clone(), inner, n, needs })
    }

    /// Which passes run.
    pub fn plan(&self) -> FramePlan {
        self.needs.plan
    }
}
