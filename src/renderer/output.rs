//! What a render call gives back (`RenderOutput`), read from the targets a recorded frame
//! left once its last submission is done.

use crate::error::Result;
use crate::gpu::recorder::FrameListing;
use crate::gpu::timing::FrameTimes;
use crate::gpu::{Buffer, TimingReport};
use crate::params::FramePlan;
use crate::scene::Camera;
use crate::targets::{Target2d, Targets};
use crate::tiles::TileTimes;

/// What one `render` call produced. `color` and `color_linear` are `width` x `height`;
/// the other float buffers are what the passes computed, at `buffer_width` x
/// `buffer_height` (`--supersample` N times the image size each way).
pub struct RenderOutput {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The passes' (and the float buffers') width: `width` times the supersampling factor.
    pub buffer_width: u32,
    /// The passes' (and the float buffers') height.
    pub buffer_height: u32,
    /// RGBA8, sRGB-encoded, rows top to bottom (filtered down from the passes' resolution
    /// under `--supersample`).
    pub color: Vec<u8>,
    /// RGBA32F G-buffer (view-space normal, linear depth; 0 = background), if requested.
    pub normal_depth: Option<Vec<f32>>,
    /// RGBA32F enhanced normals n' and depth (equal to the G-buffer when no enhancement
    /// ran), if requested.
    pub enhanced: Option<Vec<f32>>,
    /// RGBA32F linear colour before the target's 8-bit sRGB encoding, unclamped, rows top to
    /// bottom (alpha as written), if the float buffers were requested; under
    /// `--supersample` always, filtered down to `width` x `height` (and clamped to [0, 1]).
    pub color_linear: Option<Vec<f32>>,
    /// RGBA32F blurred normals n_s and depth, if requested and the enhancement passes ran.
    pub blurred: Option<Vec<f32>>,
    /// RGBA32F (k, k_u, k_v, w) per pixel, if requested and the curvature pass ran.
    pub curvature: Option<Vec<f32>>,
    /// RGBA32F (u.x, u.y, 0, 0): the direction of k_u, when `curvature` is there.
    pub direction: Option<Vec<f32>>,
    /// R32F: the mesh's own k1 + k2 per view unit as the G-buffer interpolated it (no
    /// footprint average), if requested and the estimator is mesh.
    pub mesh_curvature: Option<Vec<f32>>,
    /// RGBA32F: the shading's linear radiance, unclamped, that the post-shading stage
    /// started from (frame.rs), if requested and the stage ran; `color_linear` is then the
    /// stage's result as the composite clamped it.
    pub radiance: Option<Vec<f32>>,
    /// --technique gradient: the Poisson solve's RMS residual over the foreground before its
    /// first V-cycle and after each (passes/poisson.rs), of the last frame.
    pub poisson_residuals: Option<Vec<f64>>,
    /// The camera the frame used (at the passes' resolution), with the mesh's recentring
    /// offset (`Camera::model_matrix`).
    pub camera: Camera,
    /// Which optional passes ran.
    pub plan: FramePlan,
    /// The frame as recorded: each pass, what it read and wrote, the barriers before it.
    pub listing: FrameListing,
    /// Per-pass GPU times.
    pub timings: TimingReport,
    /// Each measured frame's GPU times, in order: the samples `timings` summarizes.
    pub frame_times: Vec<FrameTimes>,
    /// Each measured frame's CPU wall milliseconds from just before its queue submit to
    /// the return of its fence wait (fence reset included, a few microseconds); its GPU
    /// frame time cannot be longer. Tiled: summed over the tiles.
    pub wall_ms: Vec<f64>,
    /// A tiled frame's tiles, each with its own GPU times (`timings` and `frame_times`
    /// are their sums); empty when the frame was rendered in one piece.
    pub tiles: Vec<TileTimes>,
}

/// What `Renderer::record_frame` recorded: the camera, the plan and the listing.
pub(super) struct RecordedFrame {
    pub(super) camera: Camera,
    pub(super) plan: FramePlan,
    pub(super) listing: FrameListing,
}

/// What a recorded frame left in `targets` once its last submission is done: the colour
/// (filtered down from the passes' resolution under supersampling `n`), the float buffers
/// with `read_buffers`, and the measured frames' times.
pub(super) fn read_output(
    targets: &Targets,
    recorded: RecordedFrame,
    n: u32,
    read_buffers: bool,
    measured: Vec<FrameTimes>,
    wall_ms: Vec<f64>,
) -> Result<RenderOutput> {
    let RecordedFrame { camera, plan, listing } = recorded;
    let (piece_width, piece_height) = (targets.extent.width, targets.extent.height);
    fn readback(t: &Target2d) -> Result<&Buffer> {
        let buffer = t.readback.as_ref().expect("targets read back have a readback buffer");
        buffer.invalidate()?;
        Ok(buffer)
    }
    let floats =
        |t: &Target2d| -> Result<Vec<f32>> { Ok(bytemuck::cast_slice::<u8, f32>(readback(t)?.mapped()).to_vec()) };
    // Under --supersample the colour is made from the linear one below.
    let mut color = if n > 1 { Vec::new() } else { readback(&targets.color)?.mapped().to_vec() };
    let (mut normal_depth, mut enhanced, mut blurred, mut curvature, mut direction) = (None, None, None, None, None);
    let (mut color_linear, mut mesh_curvature, mut radiance) = (None, None, None);
    let poisson_residuals = match (plan.post_shading, &targets.poisson) {
        (Some(crate::params::PostShading::Gradient { cycles }), Some(levels)) => Some(levels.residuals(cycles)?),
        _ => None,
    };
    if read_buffers {
        normal_depth = Some(floats(&targets.normal_depth)?);
        enhanced = if plan.enhance { Some(floats(&targets.enhanced)?) } else { normal_depth.clone() };
        if plan.enhance {
            blurred = Some(floats(&targets.blurred)?);
        }
        if plan.curvature {
            curvature = Some(floats(&targets.curvature)?);
            direction = Some(floats(&targets.direction)?);
        }
        color_linear = Some(floats(&targets.color_linear)?);
        if plan.draws_mesh_curvature() {
            mesh_curvature = Some(floats(&targets.mesh_curvature)?);
        }
        if plan.post_shading.is_some() {
            radiance = Some(floats(&targets.radiance)?);
        }
    }
    if n > 1 {
        let full = match color_linear.take() {
            Some(full) => full,
            None => floats(&targets.color_linear)?,
        };
        let small = crate::supersample::filter_down(&full, piece_width, piece_height, n);
        color = crate::srgb::srgb8_from_linear(&small);
        color_linear = Some(small);
    }
    Ok(RenderOutput {
        width: piece_width / n,
        height: piece_height / n,
        buffer_width: piece_width,
        buffer_height: piece_height,
        color,
        normal_depth,
        enhanced,
        blurred,
        curvature,
        direction,
        color_linear,
        mesh_curvature,
        radiance,
        poisson_residuals,
        camera,
        plan,
        listing,
        timings: TimingReport::from_frames(&measured),
        frame_times: measured,
        wall_ms,
        tiles: Vec::new(),
    })
}
