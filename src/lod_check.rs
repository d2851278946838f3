//! `--lod auto` held to what the image shows: the simplifier's candidate (scene::lod, half a
//! pixel of position error, the normals weighed) is rendered at the final size beside the
//! mesh as loaded, and kept only if the curvature's sign and the colour stay within
//! `ImageBound`; otherwise the reduction is backed off (bisected towards the loaded
//! count) until one passes, or the mesh is drawn as loaded.
//!
//! Position error is not what the image shows: the screen-space curvature differentiates
//! the interpolated normals per pixel, and a triangle that spans several pixels replaces
//! the loaded normals' detail inside it by a linear ramp. No bound on the simplifier's
//! error foretells the sign of k at a pixel, so the check measures it. It sits above the
//! renderer (it renders); scene::lod stays the plain-value simplifier it calls.

use crate::error::{Error, Result};
use crate::params::{Limits, RenderParams};
use crate::renderer::{RenderOutput, Renderer, RunOptions};
use crate::scene::lod::{self, ImageCheck, Lod, LodReport};
use crate::scene::{self, LoadReport, Mesh};

/// |k_full| above which a pixel's curvature sign counts (k = tanh(s_k (k_u + k_v)) is in
/// [-1, 1]; below 0.1 the shading barely changes with it).
pub const SIGN_THRESHOLD: f32 = 0.1;

/// The largest per-channel difference of the 8-bit colour that counts as unchanged.
pub const COLOUR_TOLERANCE: u8 = 2;

/// What a simplified mesh may change in the image, against the mesh as loaded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageBound {
    /// Largest share of the signed pixels (covered in both, |k_full| > SIGN_THRESHOLD)
    /// whose sign of k flips.
    pub max_sign_flips: f64,
    /// Smallest share of the pixels covered in either image whose colour stays within
    /// COLOUR_TOLERANCE on every channel.
    pub min_colour_within: f64,
}

/// `auto`'s bound (issue 21): k's sign flipped on at most 0.3 % of the signed pixels, the
/// colour within 2/255 on at least 99.5 % of the covered ones.
pub const AUTO_BOUND: ImageBound = ImageBound { max_sign_flips: 0.003, min_colour_within: 0.995 };

/// Candidates rendered after the first before the mesh is drawn as loaded: each halves the
/// interval between the largest reduction that failed and the smallest that passed, so
/// after four the kept count is within 1/16 of that interval of the smallest that passes.
pub const BACKOFF_STEPS: u32 = 4;

/// How one image of a simplified mesh differs from the loaded mesh's (same view).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Pixels covered in both.
    pub covered_both: usize,
    /// Covered in exactly one, over covered in either.
    pub coverage_mismatch: f64,
    /// Mean |dk| over the pixels covered in both.
    pub mean: f64,
    /// 95th percentile |dk| over the same pixels (nearest rank).
    pub p95: f64,
    /// Fraction of sign flips where |k_full| > SIGN_THRESHOLD (covered in both).
    pub sign_flips: f64,
    /// Fraction of the pixels covered in either whose 8-bit colour is within
    /// COLOUR_TOLERANCE on every channel (every pixel when the G-buffer is not at the
    /// image's size, as under --supersample).
    pub colour_within: f64,
}

impl ImageDiff {
    /// Whether this difference is within `bound`.
    pub fn within(&self, bound: &ImageBound) -> bool {
        self.sign_flips <= bound.max_sign_flips && self.colour_within >= bound.min_colour_within
    }
}

/// Compares two renders of one view (both with the G-buffer and curvature read back).
pub fn image_diff(full: &RenderOutput, lod: &RenderOutput) -> Result<ImageDiff> {
    let missing = || Error::Output("the LOD comparison needs the G-buffer and curvature read back".into());
    let (gf, gl) = (full.normal_depth.as_ref().ok_or_else(missing)?, lod.normal_depth.as_ref().ok_or_else(missing)?);
    let (kf, kl) = (full.curvature.as_ref().ok_or_else(missing)?, lod.curvature.as_ref().ok_or_else(missing)?);
    if gf.len() != gl.len() || kf.len() != kl.len() || full.color.len() != lod.color.len() {
        return Err(Error::Output("the LOD comparison needs two images of one size".into()));
    }
    let (mut diffs, mut either, mut one, mut signed, mut flips) = (Vec::new(), 0usize, 0usize, 0usize, 0usize);
    for p in 0..gf.len() / 4 {
        let (cf, cl) = (gf[4 * p + 3] > 0.0, gl[4 * p + 3] > 0.0);
        either += (cf || cl) as usize;
        one += (cf != cl) as usize;
        if cf && cl {
            let (a, b) = (kf[4 * p], kl[4 * p]);
            diffs.push((a - b).abs() as f64);
            if a.abs() > SIGN_THRESHOLD {
                signed += 1;
                flips += (a.signum() != b.signum()) as usize;
            }
        }
    }
    // The colour over the covered pixels: the G-buffer's coverage where it has the image's
    // size, every pixel otherwise.
    let same_size = full.buffer_width == full.width && full.buffer_height == full.height;
    let (mut colour_pixels, mut colour_within) = (0usize, 0usize);
    for p in 0..full.color.len() / 4 {
        if same_size && !(gf[4 * p + 3] > 0.0 || gl[4 * p + 3] > 0.0) {
            continue;
        }
        colour_pixels += 1;
        let close = (0..3).all(|c| full.color[4 * p + c].abs_diff(lod.color[4 * p + c]) <= COLOUR_TOLERANCE);
        colour_within += close as usize;
    }
    let n = diffs.len();
    let mean = if n > 0 { diffs.iter().sum::<f64>() / n as f64 } else { 0.0 };
    diffs.sort_by(f64::total_cmp);
    let p95 = if n > 0 { diffs[((n as f64 * 0.95).ceil() as usize).clamp(1, n) - 1] } else { 0.0 };
    let share = |a: usize, b: usize| if b > 0 { a as f64 / b as f64 } else { 0.0 };
    Ok(ImageDiff {
        covered_both: n,
        coverage_mismatch: share(one, either),
        mean,
        p95,
        sign_flips: share(flips, signed),
        colour_within: if colour_pixels > 0 { share(colour_within, colour_pixels) } else { 1.0 },
    })
}

/// The run of one check render: one frame, no warm-up, the buffers read back.
const CHECK_RUN: RunOptions = RunOptions { warmup: 0, frames: 1, read_buffers: true, stats: false };

/// A view as the check renders it: at the final size without supersampling (the G-buffer
/// and curvature at the image's own pixels, where the bound is stated).
fn check_params(view: &RenderParams) -> RenderParams {
    RenderParams { supersample: 1, ..view.clone() }
}

/// The worst of `diffs` (largest sign flips, smallest colour share) as one difference.
fn worst(diffs: &[ImageDiff]) -> Option<ImageDiff> {
    diffs.iter().copied().reduce(|a, b| ImageDiff {
        covered_both: a.covered_both.min(b.covered_both),
        coverage_mismatch: a.coverage_mismatch.max(b.coverage_mismatch),
        mean: a.mean.max(b.mean),
        p95: a.p95.max(b.p95),
        sign_flips: a.sign_flips.max(b.sign_flips),
        colour_within: a.colour_within.min(b.colour_within),
    })
}

/// `mesh` simplified by `auto` for `views`, checked against `bound` by rendering each view
/// at its final size: the simplifier's candidate at auto's error bound if it passes,
/// otherwise the smallest of the bisected back-offs that passes, otherwise the mesh as
/// loaded. (`scene::lod::apply` gives the candidate unchecked; the LOD bench shows both.)
pub fn auto(
    renderer: &mut Renderer,
    mesh: &Mesh,
    views: &[RenderParams],
    limits: &Limits,
    bound: &ImageBound,
) -> Result<(Mesh, LodReport)> {
    let lod_views: Vec<lod::View> = views.iter().map(RenderParams::lod_view).collect();
    let (candidate, mut report) = lod::apply(mesh, Lod::Auto, &lod_views)?;
    let (before, first) = (mesh.triangle_count(), candidate.triangle_count());
    if first == before || views.is_empty() {
        return Ok((candidate, report));
    }
    let checks: Vec<RenderParams> = views.iter().map(check_params).collect();
    for p in &checks {
        renderer.check_memory(mesh, p, CHECK_RUN.read_buffers, limits)?;
    }
    let full_gpu = renderer.upload(mesh)?;
    let mut references = Vec::with_capacity(checks.len());
    for p in &checks {
        references.push(renderer.render(&full_gpu, p, &CHECK_RUN)?);
    }
    drop(full_gpu);
    let mut measure = |m: &Mesh| -> Result<ImageDiff> {
        let gpu = renderer.upload(m)?;
        let mut diffs = Vec::with_capacity(checks.len());
        for (p, reference) in checks.iter().zip(&references) {
            diffs.push(image_diff(reference, &renderer.render(&gpu, p, &CHECK_RUN)?)?);
        }
        Ok(worst(&diffs).expect("one view or more"))
    };
    let bound_view_units = lod::AUTO_PIXELS * report.pixel_size;
    let mut rendered = 1;
    let diff = measure(&candidate)?;
    let mut kept: Option<(Mesh, ImageDiff, f32)> =
        diff.within(bound).then_some((candidate, diff, report.error_pixels * report.pixel_size));
    if kept.is_none() {
        // Bisect the triangle count between the failed reduction and the loaded mesh.
        let (mut failed, mut passed) = (first, before);
        for _ in 0..BACKOFF_STEPS {
            let target = failed + (passed - failed) / 2;
            if target <= failed || target >= passed {
                break;
            }
            let s = lod::simplify(mesh, Some(target), Some(bound_view_units));
            let count = s.mesh.triangle_count();
            if count >= before {
                break;
            }
            rendered += 1;
            let diff = measure(&s.mesh)?;
            if diff.within(bound) {
                passed = passed.min(count);
                kept = Some((s.mesh, diff, s.error));
            } else {
                failed = failed.max(count);
            }
        }
    }
    let rejected = rendered - kept.is_some() as u32;
    let (mesh, diff) = match kept {
        Some((m, diff, error)) => {
            report.error_pixels = error / report.pixel_size;
            (m, Some(diff))
        }
        None => {
            report.error_pixels = 0.0;
            (mesh.clone(), None)
        }
    };
    report.triangles_after = mesh.triangle_count();
    report.check = Some(ImageCheck {
        views: views.len(),
        max_sign_flips: bound.max_sign_flips,
        min_colour_within: bound.min_colour_within,
        sign_flips: diff.map(|d| d.sign_flips),
        colour_within: diff.map(|d| d.colour_within),
        candidates: rendered,
        rejected,
    });
    Ok((mesh, report))
}

/// `mesh` as `lod` asks for drawing in every one of `views`: `auto` checked against
/// `AUTO_BOUND` (`auto` above), off and budgets as scene::lod::apply does them.
pub fn apply(
    renderer: &mut Renderer,
    mesh: &Mesh,
    lod: Lod,
    views: &[RenderParams],
    limits: &Limits,
) -> Result<(Mesh, LodReport)> {
    match lod {
        Lod::Auto => auto(renderer, mesh, views, limits, &AUTO_BOUND),
        other => lod::apply(mesh, other, &views.iter().map(RenderParams::lod_view).collect::<Vec<_>>()),
    }
}

/// Loads `spec` (as `scene::load_model_with_crease`) and brings it to `lod` for `views`
/// (`apply`): the load path of render, batch, compare and view.
pub fn load_for_views(
    renderer: &mut Renderer,
    spec: &str,
    limits: &Limits,
    crease_degrees: f32,
    lod: Lod,
    views: &[RenderParams],
) -> Result<(Mesh, LoadReport)> {
    let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Load, spec.to_string());
    let (mesh, dropped) = scene::load_model_with_crease(spec, limits, crease_degrees)?;
    let (mesh, lod) = apply(renderer, &mesh, lod, views, limits).map_err(|e| match e {
        Error::Model { message, .. } => Error::model(spec, message),
        other => other,
    })?;
    Ok((mesh, LoadReport { dropped, lod }))
}
