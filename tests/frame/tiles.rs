//! Tiled rendering (`--tile`, src/tiles.rs, Renderer::render) equals the frame rendered in
//! one piece: the frame as 2 x 2 and as 3 x 5 tiles (3 columns, 5 rows), each tile drawn
//! with the sub-frustum of the whole camera and a halo of frame.rs `tile_halo`, gives the
//! same k and colour for every technique, estimator and layout, perspective and
//! orthographic, on a relief that covers the image's borders with a sphere in front of it
//! (depth jumps, so the depth-aware taps are tested at tile edges too).
//!
//! Bounds: k within 2e-3 and the colour within 1/255 of the untiled frame, except at the
//! pixels within the post-process's reach of a decision that float rounding can flip
//! (`undecided`: a depth-aware tap at the threshold, n_z at --nz-min). A tile's clip
//! coordinates go through another matrix, so its G-buffer differs from the whole frame's
//! in the last bits (measured at 1024x768: depth by up to 1.5e-4, n_z by 2e-6), which the
//! derivative filter amplifies (k by up to 1.5e-3 at one pixel of 786432, ortho RS) and a
//! threshold can turn into a tap dropped (k by 0.57 at 9 pixels, perspective RS: n_z
//! 0.0500008 against 0.0499990 at --nz-min 0.05). Measured with
//! GBSHADE_TILES_SIZE=1024x768 (the test prints its worst differences); CI runs 160x120.
//!
//! `--technique unsharp-radiance` runs the post-shading stage, whose halo is its blur's
//! radius (ceil(3 --unsharp-sigma); sigma 1.5 here, radius 5): its depth-aware taps count
//! among the decisions, and a halo without that radius (`+ post_shading` dropped in
//! tile_halo) shows at the tile edges ("Perspective UnsharpRadiance Fused Hessian, 2x2
//! tiles: k differs by 0, colour by 5/255").
//!
//! Mutations this catches (each tried, at 160x120): a halo one pixel short (`blur +
//! curvature - 1` in frame.rs tile_halo: "Perspective Gbs Staged Hessian, 3x5 tiles: k
//! differs by 0.0030", a thin margin over the 2e-3 bound: the missing tap is the blur's
//! outermost, of small weight); a half-pixel shift of a tile's frustum (`x + 0.5` in
//! scene::camera::sub_frustum: "19200 of 19200 pixels undecided", and before the
//! undecided pixels were skipped, k by 1.03, colour by 79/255); the blur's depth-aware taps
//! at a tile edge missed (the halo without the blur's radius: k by 0.13, colour by 14/255,
//! tried before the skip and not again since).

use crate::common;

use gbshade::params::{Estimator, PassLayout, RenderParams, Technique};
use gbshade::scene::{builtin, Mesh, Projection};
use gbshade::{RenderOutput, RunOptions};
use glam::{Mat4, Vec3};

fn scene() -> Mesh {
    let mut mesh = builtin::by_name("relief").unwrap();
    mesh.append_transformed(&builtin::sphere(0.35, 96, 48), Mat4::from_translation(Vec3::new(0.1, 0.05, 1.3)));
    mesh
}

/// The frame size: 160x120 in CI, GBSHADE_TILES_SIZE=WxH for a measurement.
fn size() -> (u32, u32) {
    let text = std::env::var("GBSHADE_TILES_SIZE").unwrap_or_else(|_| "160x120".into());
    let (w, h) = text.split_once('x').expect("GBSHADE_TILES_SIZE=WxH");
    (w.parse().unwrap(), h.parse().unwrap())
}

/// The pixels whose output may go either way under the G-buffer's float rounding: those
/// within the post-process's reach (frame::tile_halo) of a decision on its edge: a
/// depth-aware tap t of a centre c (within the blur's radius or the derivative filter's
/// half size) with | |z_t - z_c| - threshold z_c | below 1e-4 z_c (the G-buffer's depth
/// differs between the two renderings by up to 2e-5 of the depth, measured), or a normal
/// with n_z within 1e-5 of --nz-min (n_z differs by up to 2e-6, measured), below which
/// the estimators give up on a tap; or a pixel whose centre lies on a triangle's edge, so
/// that the two renderings see another triangle there (their G-buffers differ by more
/// than 1e-3 in some channel).
fn undecided(out: &RenderOutput, other: &RenderOutput, threshold: f32, nz_min: f32) -> Vec<bool> {
    let (w, h) = (out.buffer_width as i32, out.buffer_height as i32);
    let g = out.normal_depth.as_ref().expect("read back");
    let z = |x: i32, y: i32| g[4 * (y * w + x) as usize + 3];
    let post_shading = out.plan.post_shading.map_or(0, |s| s.halo());
    let window = out.plan.blur_radius.max(out.plan.half_size).max(post_shading) as i32;
    let reach = gbshade::frame::tile_halo(&out.plan) as i32;
    let mut edge = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let zc = z(x, y);
            let i = 4 * (y * w + x) as usize;
            let seen_apart =
                other.normal_depth.as_ref().is_some_and(|o| (0..4).any(|c| (o[i + c] - g[i + c]).abs() > 1e-3));
            if seen_apart {
                edge[(y * w + x) as usize] = true;
                continue;
            }
            if zc <= 0.0 {
                continue;
            }
            if (g[i + 2] - nz_min).abs() < 1e-5 {
                edge[(y * w + x) as usize] = true;
                continue;
            }
            'taps: for dy in -window..=window {
                for dx in -window..=window {
                    let (tx, ty) = (x + dx, y + dy);
                    if tx < 0 || ty < 0 || tx >= w || ty >= h || z(tx, ty) <= 0.0 {
                        continue;
                    }
                    if ((z(tx, ty) - zc).abs() - threshold * zc).abs() < 1e-4 * zc {
                        edge[(y * w + x) as usize] = true;
                        break 'taps;
                    }
                }
            }
        }
    }
    let mut out_mask = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            if edge[(y * w + x) as usize] {
                for yy in (y - reach).max(0)..=(y + reach).min(h - 1) {
                    for xx in (x - reach).max(0)..=(x + reach).min(w - 1) {
                        out_mask[(yy * w + xx) as usize] = true;
                    }
                }
            }
        }
    }
    out_mask
}

/// The worst difference of k (channel 0 of the curvature) and of the colour's bytes, over
/// the pixels not `skipped`, and how many were skipped.
fn differences(a: &RenderOutput, b: &RenderOutput, skipped: &[bool]) -> (f32, u8, usize) {
    let keep = |i: usize| !skipped.get(i).copied().unwrap_or(false);
    let k = match (&a.curvature, &b.curvature) {
        (Some(x), Some(y)) => {
            (0..x.len() / 4).filter(|&i| keep(i)).map(|i| (x[4 * i] - y[4 * i]).abs()).fold(0.0, f32::max)
        }
        _ => 0.0,
    };
    // The colour at the image's size (the supersampled frames skip nothing).
    let c = (0..a.color.len() / 4)
        .filter(|&i| keep(i))
        .flat_map(|i| (0..4).map(move |j| 4 * i + j))
        .map(|i| a.color[i].abs_diff(b.color[i]))
        .max()
        .unwrap_or(0);
    (k, c, skipped.iter().filter(|&&s| s).count())
}

#[test]
fn tiled_frames_equal_the_frame_in_one_piece() {
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&scene()).unwrap();
    let (width, height) = size();
    let mut cases: Vec<RenderParams> = Vec::new();
    for projection in [Projection::Perspective, Projection::Ortho] {
        let base = |technique, passes, estimator| {
            let mut p = RenderParams { width, height, technique, passes, ..Default::default() };
            p.camera.projection = projection;
            p.camera.zoom = 3.0;
            p.camera.pitch = 25.0;
            p.enhancement.estimator = estimator;
            p
        };
        for estimator in Estimator::ALL {
            cases.push(base(Technique::Gbs, PassLayout::Staged, estimator));
            if estimator.separable() {
                cases.push(base(Technique::Gbs, PassLayout::Fused, estimator));
            }
        }
        cases.push(base(Technique::Rs, PassLayout::Staged, Estimator::Hessian));
        cases.push(base(Technique::Rs, PassLayout::Fused, Estimator::Hessian));
        cases.push(base(Technique::None, PassLayout::Fused, Estimator::Hessian));
        cases.push(base(Technique::LightWarping, PassLayout::Staged, Estimator::Hessian));
        cases.push(base(Technique::LightWarping, PassLayout::Fused, Estimator::Blend));
        // The post-shading stage: its halo is 3D unsharp masking's blur radius (at sigma 1.5,
        // radius 5: the default's 12 leaves most of a 160x120 frame within reach of a
        // depth-aware tap near the threshold, all undecided).
        let mut unsharp = base(Technique::UnsharpRadiance, PassLayout::Fused, Estimator::Hessian);
        unsharp.unsharp.sigma = 1.5;
        cases.push(unsharp);
    }
    let run = RunOptions { read_buffers: true, ..Default::default() };
    let (mut worst_k, mut worst_c, mut worst_skipped) = (0f32, 0u8, 0usize);
    for p in cases {
        let case = format!("{:?} {:?} {:?} {:?}", p.camera.projection, p.technique, p.passes, p.enhancement.estimator);
        let whole = renderer.render(&gpu_mesh, &p, &run).unwrap();
        assert!(whole.tiles.is_empty(), "{case}: the whole frame fits in one piece");
        for (columns, rows) in [(2u32, 2u32), (3, 5)] {
            let tile = [width.div_ceil(columns), height.div_ceil(rows)];
            let tiled = renderer.render(&gpu_mesh, &RenderParams { tile, ..p.clone() }, &run).unwrap();
            assert_eq!(tiled.tiles.len() as u32, columns * rows, "{case}");
            assert_eq!((tiled.width, tiled.height), (width, height));
            let skipped = undecided(&whole, &tiled, p.enhancement.depth_threshold, p.enhancement.nz_min);
            let (k, c, skips) = differences(&whole, &tiled, &skipped);
            worst_skipped = worst_skipped.max(skips);
            // Not most: 6667 of 786432 at 1024x768 at most, 3318 of 19200 at 160x120
            // (measured; the halo around each decision is a larger part of a small frame).
            // A tile drawn at the wrong place sees other triangles almost everywhere.
            let pixels = (whole.buffer_width * whole.buffer_height) as usize;
            assert!(skips * 2 < pixels, "{case}, {columns}x{rows} tiles: {skips} of {pixels} pixels undecided");
            if k > 2e-3 || c > 1 {
                let (a, b) = (whole.normal_depth.as_ref().unwrap(), tiled.normal_depth.as_ref().unwrap());
                let flips =
                    a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| (p[3] > 0.0) != (q[3] > 0.0)).count();
                let worst_n = a.iter().zip(b).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
                // No curvature (the post-shading stage's technique): the diagnosis shows none.
                let no_k = vec![0.0; a.len()];
                let (ka, kb) = (whole.curvature.as_ref().unwrap_or(&no_k), tiled.curvature.as_ref().unwrap_or(&no_k));
                let bad: Vec<usize> = (0..ka.len() / 4).filter(|&i| (ka[4 * i] - kb[4 * i]).abs() > 1e-3).collect();
                let at: Vec<(usize, usize)> =
                    bad.iter().take(8).map(|&i| (i % width as usize, i / width as usize)).collect();
                for &i in bad.iter().take(9) {
                    let (x, y) = (&a[4 * i..4 * i + 4], &b[4 * i..4 * i + 4]);
                    eprintln!("  {i}: whole {x:?} tiled {y:?} k {} vs {}", ka[4 * i], kb[4 * i]);
                }
                eprintln!(
                    "{case}: {flips} coverage flips, G-buffer within {worst_n}, {} pixels of k off, at {at:?}",
                    bad.len()
                );
            }
            assert!(k <= 2e-3 && c <= 1, "{case}, {columns}x{rows} tiles: k differs by {k}, colour by {c}/255");
            worst_k = worst_k.max(k);
            worst_c = worst_c.max(c);
            // The timings are the tiles' sums.
            let sum: f64 = tiled.tiles.iter().map(|t| t.timings.frame.median).sum();
            assert!(tiled.frame_times[0].frame_ms > 0.0 && sum > 0.0);
        }
        // Not trivially equal: the scaled techniques' k is not zero everywhere.
        if matches!(p.technique, Technique::Gbs | Technique::Rs) {
            let k = whole.curvature.as_ref().unwrap();
            assert!(k.chunks_exact(4).filter(|c| c[0].abs() > 0.05).count() > 100, "{case}: no curvature");
        }
    }
    eprintln!(
        "{width}x{height}: tiled vs whole, k within {worst_k}, colour within {worst_c}/255, \
         at most {worst_skipped} pixels near a decision on the edge skipped"
    );
    common::finish(renderer);
}

/// The colour-only frame (no float buffer read back) and a supersampled one tile too.
#[test]
fn tiled_colour_and_supersampled_frames_equal_the_frame_in_one_piece() {
    let mut renderer = common::renderer();
    let gpu_mesh = renderer.upload(&scene()).unwrap();
    for supersample in [1, 2] {
        let mut p = RenderParams { width: 90, height: 70, supersample, ..Default::default() };
        p.camera.zoom = 3.0;
        let whole = renderer.render(&gpu_mesh, &p, &RunOptions::default()).unwrap();
        let tiled = renderer.render(&gpu_mesh, &RenderParams { tile: [31, 24], ..p.clone() }, &RunOptions::default());
        let tiled = tiled.unwrap();
        assert_eq!(tiled.tiles.len(), 9);
        let (_, c, _) = differences(&whole, &tiled, &[]);
        assert!(c <= 1, "supersample {supersample}: colour differs by {c}/255");
    }
    common::finish(renderer);
}

#[test]
fn a_frame_over_the_memory_budget_renders_in_tiles_and_says_so() {
    // 640x480 GBS needs about 28 MiB of targets; a 20 MiB budget leaves room only for tiles.
    // Mutations caught: the automatic tiling removed (the run is refused as too large),
    // the note dropped.
    let dir = common::output_dir("tiles-auto");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("auto.png");
    // --lod auto's check renders the frame whole, so under a budget that needs tiles it
    // draws the mesh as loaded, and says why; the whole frame is compared with --lod off.
    let args = ["render", "--size", "640x480", "--max-gpu-memory", "20", "--out", out.to_str().unwrap()];
    let result = common::gbshade(&args);
    let stderr = common::stderr(&result);
    assert_eq!(result.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("does not fit the GPU's memory in one piece: rendering it in tiles of"), "{stderr}");
    assert!(
        stderr.contains("307200 triangles kept as loaded (the 640x480 frame fits the GPU's memory only in"),
        "{stderr}"
    );
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (640, 480));
    // The same frame in one piece (the default budget) is the same picture.
    let whole = dir.join("whole.png");
    let result = common::gbshade(&["render", "--size", "640x480", "--lod", "off", "--out", whole.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(0), "{}", common::stderr(&result));
    assert!(!common::stderr(&result).contains("in tiles"), "one piece needs no tiles");
    let (a, b) = (image.to_rgba8(), image::open(&whole).unwrap().to_rgba8());
    let within =
        a.pixels().zip(b.pixels()).filter(|(p, q)| p.0.iter().zip(q.0).all(|(x, y)| x.abs_diff(y) <= 1)).count();
    assert!(within * 1000 >= 995 * (640 * 480), "{within} of {} pixels within 1/255", 640 * 480);
}
