//! `--lod auto` held to the image's own sampling: a simplified mesh may change the final
//! image (the technique and style being rendered) no more than moving the full mesh's
//! camera by a quarter of a pixel does — in FLIP's mean over the image and its 99th
//! percentile (crate::flip), and in the share of pixels whose curvature sign flips.
//!
//! Per view, the full mesh is rendered twice: as asked, and with the camera moved a quarter
//! pixel (`CameraParams::moved_by_pixels`); what the move changes is the bound. The levels
//! of `LEVELS` (shares of the loaded triangles, meshoptimizer's attribute-aware simplifier
//! with the normals weighed and the bounding vertices locked: scene::lod) are then
//! bisected: a level that stays within the bound in every view lets a coarser one be
//! tried, one that breaks it a finer one, so a few renders find the coarsest level that
//! holds (the change grows as the triangles shrink). Where no level holds, the mesh is
//! drawn as loaded, and the report says so. Choices are kept for the process (`cache`):
//! the viewer, batch and compare ask again for the same model and views.
//!
//! It sits above the renderer (it renders); scene::lod stays the plain-value simplifier.

use crate::error::{Error, Result};
use crate::flip::{self, FlipSummary};
use crate::gpu::trace::{self, Track};
use crate::params::{Limits, RenderParams};
use crate::renderer::{RenderOutput, Renderer, RunOptions};
use crate::scene::lod::{self, ImageCheck, Lod, LodReport};
use crate::scene::{self, LoadReport, Mesh};
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// |k_full| above which a pixel's curvature sign counts (k = tanh(s_k (k_u + k_v)) is in
/// [-1, 1]; below 0.1 the shading barely changes with it).
pub const SIGN_THRESHOLD: f32 = 0.1;

/// The largest per-channel difference of the 8-bit colour the bench's `colour_within`
/// counts as unchanged (a statistic shown beside FLIP; not part of the bound).
pub const COLOUR_TOLERANCE: u8 = 2;

/// The camera move, in pixels, whose change in the image bounds a level of detail's: a
/// quarter of a pixel, well inside the half pixel the rasterizer's sample spacing already
/// leaves undecided.
pub const REFERENCE_MOVE_PIXELS: f32 = 0.25;

/// The levels `auto` chooses from, as shares of the loaded triangle count, coarsest first;
/// the mesh as loaded (share 1) follows the last.
pub const LEVELS: [f64; 8] = [1.0 / 16.0, 1.0 / 8.0, 1.0 / 4.0, 3.0 / 8.0, 1.0 / 2.0, 5.0 / 8.0, 3.0 / 4.0, 7.0 / 8.0];

/// How one image of a view differs from the full mesh's image of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Pixels covered in both (the G-buffer's).
    pub covered_both: usize,
    /// Covered in exactly one, over covered in either.
    pub coverage_mismatch: f64,
    /// Mean |dk| over the pixels covered in both.
    pub mean: f64,
    /// 95th percentile |dk| over the same pixels (nearest rank).
    pub p95: f64,
    /// Share of the pixels covered in both with |k_full| > SIGN_THRESHOLD whose sign of k
    /// flips.
    pub sign_flips: f64,
    /// Share of the pixels covered in either whose 8-bit colour is within COLOUR_TOLERANCE
    /// on every channel (every pixel when the G-buffer is not at the image's size).
    pub colour_within: f64,
    /// FLIP between the two final images, over every pixel.
    pub flip: FlipSummary,
}

impl ImageDiff {
    /// Whether this change is within `bound` (what the quarter-pixel move changed): FLIP's
    /// mean and 99th percentile and the share of k's sign flips, each no larger.
    pub fn within(&self, bound: &ImageDiff) -> bool {
        self.flip.within(&bound.flip) && self.sign_flips <= bound.sign_flips
    }

    /// The worst of two changes, field by field.
    fn worst(self, b: ImageDiff) -> ImageDiff {
        ImageDiff {
            covered_both: self.covered_both.min(b.covered_both),
            coverage_mismatch: self.coverage_mismatch.max(b.coverage_mismatch),
            mean: self.mean.max(b.mean),
            p95: self.p95.max(b.p95),
            sign_flips: self.sign_flips.max(b.sign_flips),
            colour_within: self.colour_within.min(b.colour_within),
            flip: FlipSummary {
                mean: self.flip.mean.max(b.flip.mean),
                p99: self.flip.p99.max(b.flip.p99),
                max: self.flip.max.max(b.flip.max),
            },
        }
    }

    /// The part of the change the report keeps.
    pub fn change(&self) -> lod::ImageChange {
        lod::ImageChange { flip_mean: self.flip.mean, flip_p99: self.flip.p99, sign_flips: self.sign_flips }
    }
}

/// Compares two renders of one view (both with the G-buffer and curvature read back).
pub fn image_diff(full: &RenderOutput, lod: &RenderOutput) -> Result<ImageDiff> {
    let missing = || Error::Output("the LOD comparison needs the G-buffer read back".into());
    let (gf, gl) = (full.normal_depth.as_ref().ok_or_else(missing)?, lod.normal_depth.as_ref().ok_or_else(missing)?);
    // A technique without the curvature pass (none, light warping's own ...) has no k to
    // flip: its sign term is 0 on both sides, and FLIP alone bounds the image.
    let no_k = Vec::new();
    let (kf, kl) = match (full.curvature.as_ref(), lod.curvature.as_ref()) {
        (Some(a), Some(b)) => (a, b),
        _ => (&no_k, &no_k),
    };
    if gf.len() != gl.len() || kf.len() != kl.len() || full.color.len() != lod.color.len() {
        return Err(Error::Output("the LOD comparison needs two images of one size".into()));
    }
    let (mut diffs, mut either, mut one, mut signed, mut flips) = (Vec::new(), 0usize, 0usize, 0usize, 0usize);
    let mut both = 0usize;
    for p in 0..gf.len() / 4 {
        let (cf, cl) = (gf[4 * p + 3] > 0.0, gl[4 * p + 3] > 0.0);
        either += (cf || cl) as usize;
        one += (cf != cl) as usize;
        both += (cf && cl) as usize;
        if cf && cl && !kf.is_empty() {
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
    let flip = {
        let _span = trace::span(Track::Load, "lod: FLIP");
        flip::summary_of_change(&full.color, &lod.color, full.width, full.height).map_err(Error::Output)?
    };
    Ok(ImageDiff {
        covered_both: both,
        coverage_mismatch: share(one, either),
        mean,
        p95,
        sign_flips: share(flips, signed),
        colour_within: if colour_pixels > 0 { share(colour_within, colour_pixels) } else { 1.0 },
        flip,
    })
}

/// The run of one check render: one frame, no warm-up, the buffers read back.
pub const CHECK_RUN: RunOptions = RunOptions { warmup: 0, frames: 1, read_buffers: true, stats: false };

/// One view's full-mesh image and what the quarter-pixel move changes in it.
pub struct Reference {
    /// The view as rendered.
    pub params: RenderParams,
    /// The full mesh's image of it.
    pub image: RenderOutput,
    /// What moving the camera by `REFERENCE_MOVE_PIXELS` changes: the bound.
    pub bound: ImageDiff,
}

/// The full mesh's `view` and its quarter-pixel move (two renders), the move along the
/// image's x axis.
pub fn reference(
    renderer: &mut Renderer,
    full: &crate::passes::GpuMesh,
    bounds: &scene::BoundingSphere,
    view: &RenderParams,
) -> Result<Reference> {
    let image = renderer.render(full, view, &CHECK_RUN)?;
    let moved_camera = view.camera.moved_by_pixels(bounds, view.width, view.height, REFERENCE_MOVE_PIXELS, 0.0);
    let moved = renderer.render(full, &RenderParams { camera: moved_camera, ..view.clone() }, &CHECK_RUN)?;
    let bound = image_diff(&image, &moved)?;
    Ok(Reference { params: view.clone(), image, bound })
}

/// What a level of `mesh` changes in every view: the worst over the views, and whether
/// each view stays within its own bound.
fn measure(renderer: &mut Renderer, level: &Mesh, references: &[Reference]) -> Result<(ImageDiff, bool)> {
    let gpu = renderer.upload(level)?;
    let mut worst: Option<ImageDiff> = None;
    let mut within = true;
    for r in references {
        let d = image_diff(&r.image, &renderer.render(&gpu, &r.params, &CHECK_RUN)?)?;
        within &= d.within(&r.bound);
        worst = Some(worst.map_or(d, |w| w.worst(d)));
    }
    Ok((worst.expect("one view or more"), within))
}

/// The worst bound over the views (the report's), field by field.
fn loosest_common(references: &[Reference]) -> ImageDiff {
    references.iter().map(|r| r.bound).reduce(|a, b| a.worst(b)).expect("one view or more")
}

/// The simplified mesh at share `share` of `mesh`'s triangles.
pub fn level(mesh: &Mesh, share: f64) -> lod::Simplified {
    at_budget(mesh, level_budget(mesh, share))
}

/// `mesh` simplified to `budget` triangles as `level` and `--lod N` do it: the one path by
/// which a budget becomes a mesh, so a cached choice or a printed `--lod N` draws the level
/// that was checked.
fn at_budget(mesh: &Mesh, budget: u32) -> lod::Simplified {
    let _span = trace::span(Track::Load, format!("lod: simplify to {budget} triangles"));
    lod::simplify(mesh, Some(budget as usize), None)
}

/// The triangle budget `level` gives the simplifier for `share` of `mesh`: `--lod` with it
/// draws the same mesh (the viewer's printed command says it).
pub fn level_budget(mesh: &Mesh, share: f64) -> u32 {
    ((mesh.triangle_count() as f64 * share).round() as u32).max(1)
}

/// `mesh` brought to the coarsest of `LEVELS` whose image stays within the quarter-pixel
/// bound in every one of `views` (bisected: about log2(9) candidates), or as loaded when
/// none does, and what was done. A frame that only fits the GPU's memory in tiles is not
/// checked (the check reads every buffer back untiled): the mesh is drawn as loaded, and the
/// report says why.
pub fn auto(
    renderer: &mut Renderer,
    mesh: &Mesh,
    views: &[RenderParams],
    limits: &Limits,
) -> Result<(Mesh, LodReport)> {
    let started = std::time::Instant::now();
    let lod_views: Vec<lod::View> = views.iter().map(RenderParams::lod_view).collect();
    let mut report = LodReport {
        lod: Lod::Auto.to_string(),
        triangles_before: mesh.triangle_count(),
        triangles_after: mesh.triangle_count(),
        pixel_size: lod::smallest_pixel(&mesh.bounds(), &lod_views),
        bound_pixels: None,
        error_pixels: 0.0,
        kept_for_valence: None,
        kept_reason: None,
        check: None,
        budget: None,
        cached: false,
    };
    let keep = |report: &mut LodReport, reason: Option<String>, check: Option<ImageCheck>| {
        report.triangles_after = mesh.triangle_count();
        report.error_pixels = 0.0;
        report.kept_reason = reason;
        report.check = check;
    };
    if views.is_empty() || mesh.triangle_count() < 2 {
        keep(&mut report, None, None);
        return Ok((mesh.clone(), report));
    }
    let valence = scene::mesh::mean_corner_valence(&mesh.indices, mesh.positions.len());
    if valence > scene::mesh::MAX_MEAN_VALENCE {
        keep(&mut report, None, None);
        report.kept_for_valence = Some(valence);
        return Ok((mesh.clone(), report));
    }
    for p in views {
        if let Some([w, h]) = renderer.check_memory(mesh, p, true, limits)? {
            let reason = format!(
                "the {}x{} frame fits the GPU's memory only in {w}x{h} tiles, and the check renders it whole",
                p.width, p.height
            );
            keep(&mut report, Some(reason), None);
            return Ok((mesh.clone(), report));
        }
    }
    let bounds = mesh.bounds();
    let full_gpu = renderer.upload(mesh)?;
    let mut references = Vec::with_capacity(views.len());
    for p in views {
        references.push(reference(renderer, &full_gpu, &bounds, p)?);
    }
    drop(full_gpu);
    // Bisect LEVELS: `passed` is the coarsest level known to hold (LEVELS.len() is the
    // mesh as loaded), `failed` the finest known to break it (-1: none yet).
    let (mut failed, mut passed) = (-1i64, LEVELS.len() as i64);
    let mut kept: Option<(Mesh, ImageDiff, f32, u32)> = None;
    let (mut candidates, mut rejected) = (0u32, 0u32);
    while passed - failed > 1 {
        let mid = (failed + passed) / 2;
        let s = level(mesh, LEVELS[mid as usize]);
        if s.mesh.triangle_count() >= mesh.triangle_count() {
            // The simplifier keeps every triangle at this share: nothing to render.
            failed = mid;
            continue;
        }
        candidates += 1;
        let (diff, within) = measure(renderer, &s.mesh, &references)?;
        if within {
            passed = mid;
            kept = Some((s.mesh, diff, s.error, level_budget(mesh, LEVELS[mid as usize])));
        } else {
            rejected += 1;
            failed = mid;
        }
    }
    let bound = loosest_common(&references);
    let check = |kept: Option<lod::ImageChange>| ImageCheck {
        views: views.len(),
        move_pixels: REFERENCE_MOVE_PIXELS,
        bound: bound.change(),
        kept,
        candidates,
        rejected,
        seconds: started.elapsed().as_secs_f64(),
    };
    // `kept` is the level at `passed`, when one passed.
    match kept {
        Some((m, diff, error, budget)) => {
            report.triangles_after = m.triangle_count();
            report.budget = Some(budget);
            report.error_pixels = error / report.pixel_size;
            report.check = Some(check(Some(diff.change())));
            Ok((m, report))
        }
        None => {
            let c = check(None);
            keep(&mut report, Some("no coarser level stays within the quarter-pixel bound".into()), Some(c));
            Ok((mesh.clone(), report))
        }
    }
}

/// How the share of triangles a view needs follows the model's size on screen when it is
/// drawn smaller than where `auto` chose: share ~ radius^SHRINK_EXPONENT. Measured on the
/// dragon (auto's choice at 400x300, 800x600 and 1024x768: 37.5, 50 and 62.5 % of the
/// triangles, an exponent of 0.42 and 0.89 between neighbours; docs/performance.md): the
/// smaller exponent of the two keeps more triangles than either measurement needed. Drawn
/// larger, the share grows in proportion to the radius (an exponent of 1), more than any
/// measurement needed.
pub const SHRINK_EXPONENT: f64 = 0.4;

/// The share of the loaded triangles a view needs whose model is drawn `radius` pixels
/// large, when `auto` chose `chosen_share` at `chosen_radius` pixels (SHRINK_EXPONENT):
/// clamped to 1 (the mesh as loaded).
pub fn share_for_radius(chosen_share: f64, chosen_radius: f32, radius: f32) -> f64 {
    if !(chosen_radius > 0.0 && radius > 0.0) {
        return 1.0;
    }
    let ratio = radius as f64 / chosen_radius as f64;
    let exponent = if ratio >= 1.0 { 1.0 } else { SHRINK_EXPONENT };
    (chosen_share * ratio.powf(exponent)).min(1.0)
}

/// The index of the coarsest of `shares` (ascending, the last 1: the mesh as loaded) that
/// holds at least `share` (the last when none does).
pub fn pick_level(shares: &[f64], share: f64) -> usize {
    shares.iter().position(|&s| s >= share - 1e-9).unwrap_or(shares.len().saturating_sub(1))
}

/// The shares of the loaded triangles the viewer keeps a level at (with auto's own choice
/// and the mesh as loaded), built once when a model is loaded.
pub const VIEWER_LEVELS: [f64; 5] = [1.0 / 8.0, 1.0 / 4.0, 3.0 / 8.0, 1.0 / 2.0, 3.0 / 4.0];

/// The choices `auto` made in this process, by what decides them: the model, its triangle
/// count, and every view's parameters (camera, size, technique, style ...). Only the
/// report is kept (its `budget` draws the same level again, one simplification), not the
/// mesh: a long batch of large models keeps no copies.
fn cache() -> &'static Mutex<HashMap<String, LodReport>> {
    static CACHE: OnceLock<Mutex<HashMap<String, LodReport>>> = OnceLock::new();
    CACHE.get_or_init(Default::default)
}

/// `mesh` as `lod` asks for drawing in every one of `views`: `auto` checked against the
/// quarter-pixel bound (`auto` above, its choice cached per model and views under `key`
/// when one is given), off and budgets as scene::lod::apply does them.
pub fn apply_cached(
    renderer: &mut Renderer,
    key: Option<&str>,
    mesh: &Mesh,
    lod: Lod,
    views: &[RenderParams],
    limits: &Limits,
) -> Result<(Mesh, LodReport)> {
    if lod != Lod::Auto {
        return lod::apply(mesh, lod, &views.iter().map(RenderParams::lod_view).collect::<Vec<_>>());
    }
    let key = key.map(|k| format!("{k}|{}|{views:?}", mesh.triangle_count()));
    if let Some(k) = &key {
        if let Some(mut report) = cache().lock().ok().and_then(|c| c.get(k).cloned()) {
            report.cached = true;
            let kept = match report.budget {
                Some(n) => at_budget(mesh, n).mesh,
                None => mesh.clone(),
            };
            return Ok((kept, report));
        }
    }
    let (kept, report) = auto(renderer, mesh, views, limits)?;
    if let (Some(k), Ok(mut c)) = (key, cache().lock()) {
        c.insert(k, report.clone());
    }
    Ok((kept, report))
}

/// `apply_cached` with no cache.
pub fn apply(
    renderer: &mut Renderer,
    mesh: &Mesh,
    lod: Lod,
    views: &[RenderParams],
    limits: &Limits,
) -> Result<(Mesh, LodReport)> {
    apply_cached(renderer, None, mesh, lod, views, limits)
}

/// Loads `spec` (as `scene::load_model_with_crease`) and brings it to `lod` for `views`
/// (`apply_cached`, keyed by `spec`): the load path of render, batch, compare and view.
pub fn load_for_views(
    renderer: &mut Renderer,
    spec: &str,
    limits: &Limits,
    crease_degrees: f32,
    lod: Lod,
    views: &[RenderParams],
) -> Result<(Mesh, LoadReport)> {
    let _span = trace::span(Track::Load, spec.to_string());
    let (mesh, dropped) = scene::load_model_with_crease(spec, limits, crease_degrees)?;
    // Upright before anything looks at it (every view of one load shares its --up).
    let mesh = views.first().map_or(crate::params::Up::Y, |v| v.up).orient(mesh);
    let key = format!("{spec}|crease {crease_degrees}");
    let (mesh, lod) = apply_cached(renderer, Some(&key), &mesh, lod, views, limits).map_err(|e| match e {
        Error::Model { message, .. } => Error::model(spec, message),
        other => other,
    })?;
    Ok((mesh, LoadReport { dropped, lod }))
}
