//! `--lod`: the simplification to the error the image resolves, triangle budgets, the
//! values refused, and the one load path that applies it.

use crate::common;

use common::{assert_exit, gbshade, stderr};
use gbshade::lod_check::{self, image_diff};
use gbshade::params::{Limits, RenderParams};
use gbshade::scene::lod::{self, Lod};
use gbshade::scene::{builtin, Mesh};

/// A dense unit sphere: 256 x 256 segments (130 560 triangles once the poles' empty ones
/// are dropped), exact normals.
fn dense_sphere() -> Mesh {
    builtin::sphere(1.0, 256, 256)
}

fn small_view() -> RenderParams {
    RenderParams { width: 200, height: 150, ..Default::default() }
}

/// The tolerances of the dense sphere's curvature image under auto against the full mesh:
/// mean |dk| and the share of sign flips where |k_full| > 0.1 (k in [-1, 1]). Measured
/// 0.0119 and 0.02 % (this test prints them), coverage mismatch 0.59 % (under 1 %).
const MEAN_DK: f64 = 0.02;
const SIGN_FLIPS: f64 = 0.005;

#[test]
fn auto_on_a_dense_mesh_reduces_it_and_keeps_the_curvature() {
    let full = dense_sphere();
    let params = small_view();
    let (simplified, report) = lod::apply(&full, Lod::Auto, &[params.lod_view()]).unwrap();
    assert_eq!(report.triangles_before, full.triangle_count());
    assert_eq!(report.triangles_after, simplified.triangle_count());
    assert!(
        simplified.triangle_count() * 4 < full.triangle_count(),
        "auto kept {} of {} triangles at 200x150",
        simplified.triangle_count(),
        full.triangle_count()
    );
    assert!(report.error_pixels <= lod::AUTO_PIXELS * 1.001, "{report:?}");
    // Every vertex is used, and the bounding sphere (so the framing) is the full mesh's.
    let mut used = vec![false; simplified.positions.len()];
    simplified.indices.iter().for_each(|&i| used[i as usize] = true);
    assert!(used.iter().all(|&u| u), "unreferenced vertices left");
    let (a, b) = (full.bounds(), simplified.bounds());
    assert_eq!((a.center, a.radius), (b.center, b.radius));

    let mut renderer = common::renderer();
    let reference = common::render(&mut renderer, &full, &params);
    let lod_out = common::render(&mut renderer, &simplified, &params);
    let diff = image_diff(&reference, &lod_out).unwrap();
    println!(
        "{} -> {} triangles: mean |dk| {:.4}, p95 {:.4}, sign flips {:.3} %, coverage mismatch {:.3} %",
        full.triangle_count(),
        simplified.triangle_count(),
        diff.mean,
        diff.p95,
        diff.sign_flips * 100.0,
        diff.coverage_mismatch * 100.0
    );
    assert!(diff.covered_both > 10_000, "{} pixels covered", diff.covered_both);
    assert!(diff.mean < MEAN_DK && diff.sign_flips < SIGN_FLIPS, "mean {} flips {}", diff.mean, diff.sign_flips);
    assert!(diff.coverage_mismatch < 0.01, "coverage mismatch {}", diff.coverage_mismatch);
    common::finish(renderer);
}

/// A dense relief (the builtin default scene at 100 cells a cube face: 120 000 triangles,
/// bumps, dimples, grooves and fine ripples), about 12 triangles a covered pixel at
/// 200x150.
fn dense_relief() -> Mesh {
    builtin::relief(100)
}

/// Whether `kept`'s image of `params` stays within the quarter-pixel move's change of the
/// full mesh's, measured again here.
fn within_quarter_pixel(
    renderer: &mut gbshade::Renderer,
    full: &Mesh,
    kept: &Mesh,
    params: &RenderParams,
) -> (bool, lod_check::ImageDiff, lod_check::ImageDiff) {
    let gpu = renderer.upload(full).unwrap();
    let reference = lod_check::reference(renderer, &gpu, &full.bounds(), params).unwrap();
    let out = common::render(renderer, kept, params);
    let diff = image_diff(&reference.image, &out).unwrap();
    (diff.within(&reference.bound), diff, reference.bound)
}

#[test]
fn auto_keeps_more_of_a_mesh_whose_image_the_simplification_changes() {
    // The relief's bumps, grooves and ripples show every collapse in its shading; the dense
    // sphere is smooth, and its coarser levels draw the same picture. So auto keeps a larger
    // share of the relief than of the sphere, and what it keeps of each holds the bound
    // (measured again here). Catches: a bound compared the wrong way (within when over: both
    // at the coarsest level), a check that never passes (both as loaded) or that ignores the
    // FLIP or the sign terms (the relief as coarse as the sphere).
    let params = small_view();
    let mut renderer = common::renderer();
    let limits = Limits::default();
    let mut shares = Vec::new();
    for full in [dense_relief(), dense_sphere()] {
        let (kept, report) = lod_check::auto(&mut renderer, &full, std::slice::from_ref(&params), &limits).unwrap();
        let check = report.check.expect("auto rendered its check");
        let (within, diff, bound) = within_quarter_pixel(&mut renderer, &full, &kept, &params);
        println!("{}", report.line());
        println!("  measured again: {diff:?}\n  bound: {bound:?}");
        assert_eq!(report.triangles_after, kept.triangle_count());
        assert!(kept.triangle_count() <= full.triangle_count());
        if kept.triangle_count() < full.triangle_count() {
            assert!(within, "the kept level breaks the bound: {diff:?} against {bound:?}");
            let k = check.kept.expect("a level was kept");
            assert!(k.flip_mean <= check.bound.flip_mean && k.sign_flips <= check.bound.sign_flips, "{check:?}");
        }
        assert!(check.bound.flip_mean > 0.0, "a quarter-pixel move changes the image: {check:?}");
        shares.push(kept.triangle_count() as f64 / full.triangle_count() as f64);
    }
    let (relief, sphere) = (shares[0], shares[1]);
    assert!(sphere < 1.0, "the smooth sphere loses triangles: {sphere}");
    assert!(relief > sphere, "relief keeps {relief:.3} of its triangles, the sphere {sphere:.3}");
    common::finish(renderer);
}

#[test]
fn a_mesh_no_level_can_simplify_within_the_bound_is_drawn_as_loaded() {
    // 48 x 24 segments at 400x300 whose normals are tilted at random by up to 0.3 rad: each
    // vertex's own shading covers many pixels, and every level drops vertices, so each
    // changes far more than a quarter-pixel move does. The mesh is drawn as loaded, and the
    // report says so. Catches the fallback to the last candidate tried instead of the
    // loaded mesh.
    let mut full = builtin::sphere(1.0, 48, 24);
    let mut rng = 0x9e37_79b9_u32;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        rng as f32 / u32::MAX as f32 - 0.5
    };
    for n in &mut full.normals {
        *n = (*n + glam::Vec3::new(next(), next(), next()) * 0.6).normalize();
    }
    let params = RenderParams { width: 400, height: 300, ..Default::default() };
    let mut renderer = common::renderer();
    let (mesh, report) =
        lod_check::auto(&mut renderer, &full, std::slice::from_ref(&params), &Limits::default()).unwrap();
    assert!(
        mesh.indices == full.indices,
        "{} triangles drawn, not the {} loaded",
        mesh.triangle_count(),
        full.triangle_count()
    );
    let check = report.check.expect("checked");
    assert_eq!(check.kept, None);
    assert!(check.candidates >= 2 && check.candidates == check.rejected, "{check:?}");
    assert!(report.line().contains("kept as loaded (none of"), "{}", report.line());
    common::finish(renderer);
}

/// The centroid (column, row) of the pixels whose centre ray meets the unit sphere at
/// `bounds`' centre, seen by `camera`: the CPU reference of a render's coverage.
fn ray_cast_centroid(camera: &gbshade::scene::Camera, centre: glam::Vec3, radius: f64, w: u32, h: u32) -> (f64, f64) {
    let c = camera.view.transform_point3(centre).as_dvec3();
    let (mut n, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
    for j in 0..h {
        for i in 0..w {
            let (o, d) = camera.pixel_ray(i as f64 + 0.5, j as f64 + 0.5, w, h);
            let oc = o - c;
            let b = oc.dot(d);
            if b * b - (oc.length_squared() - radius * radius) >= 0.0 {
                (n, sx, sy) = (n + 1.0, sx + i as f64, sy + j as f64);
            }
        }
    }
    (sx / n, sy / n)
}

#[test]
fn the_quarter_pixel_move_shifts_the_image_by_a_quarter_pixel() {
    // The bound's reference is the full mesh's image with the camera moved by 1/4 px. The
    // sphere's covered pixels move as a ray cast of the sphere through the moved camera says
    // (their centroid within 0.01 px): 0.25 px left under the orthographic camera, 0.22 px
    // under the perspective one (the target's plane moves 0.25 px; the silhouette's centroid
    // less), and not vertically. Catches a move in radii or view units instead of pixels, a
    // flipped direction, or a move along y.
    let full = dense_sphere();
    let bounds = full.bounds();
    let centre = glam::Vec3::from(bounds.center);
    let (w, h) = (240u32, 180u32);
    let mut renderer = common::renderer();
    let gpu = renderer.upload(&full).unwrap();
    for params in [RenderParams { width: w, height: h, ..Default::default() }, common::ortho_params(w, h)] {
        let centroid = |out: &gbshade::RenderOutput| {
            let (mut n, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
            for j in 0..out.height {
                for i in 0..out.width {
                    if common::gbuffer_at(out, i, j).1 > 0.0 {
                        (n, sx, sy) = (n + 1.0, sx + i as f64, sy + j as f64);
                    }
                }
            }
            (sx / n, sy / n)
        };
        let run = lod_check::CHECK_RUN;
        let still = renderer.render(&gpu, &params, &run).unwrap();
        let camera = params.camera.moved_by_pixels(&bounds, w, h, lod_check::REFERENCE_MOVE_PIXELS, 0.0);
        let moved = renderer.render(&gpu, &RenderParams { camera, ..params.clone() }, &run).unwrap();
        let (a, b) = (centroid(&still), centroid(&moved));
        let cpu_a = ray_cast_centroid(
            &gbshade::scene::Camera::framing(&bounds, &params.camera, w, h),
            centre,
            bounds.radius as f64,
            w,
            h,
        );
        let cpu_b = ray_cast_centroid(
            &gbshade::scene::Camera::framing(&bounds, &camera, w, h),
            centre,
            bounds.radius as f64,
            w,
            h,
        );
        let projection = params.camera.projection;
        println!("{projection:?}: centroid {a:?} -> {b:?}; ray cast {cpu_a:?} -> {cpu_b:?}");
        let (dx, cpu_dx) = (b.0 - a.0, cpu_b.0 - cpu_a.0);
        assert!((dx - cpu_dx).abs() < 0.01, "{projection:?}: moved {dx} px, the ray cast {cpu_dx}");
        assert!((b.1 - a.1).abs() < 0.01, "{projection:?}: y moved by {}", b.1 - a.1);
        let expected = if projection == gbshade::scene::Projection::Ortho { -0.25 } else { -0.22 };
        assert!((cpu_dx - expected).abs() < 0.01, "{projection:?}: the ray cast moved {cpu_dx}");
        // And the bound auto uses is that move's change.
        let reference = lod_check::reference(&mut renderer, &gpu, &bounds, &params).unwrap();
        assert_eq!(reference.bound, image_diff(&still, &moved).unwrap());
    }
    drop(gpu);
    common::finish(renderer);
}

#[test]
fn the_viewer_level_follows_the_models_size_on_screen() {
    // Drawn at the size auto chose for, the chosen share; larger, a finer level in
    // proportion; smaller, a coarser one, but never below what the measured exponent allows.
    // Catches the exponent applied the wrong way, a pick of the finest level below the share
    // asked (a level too coarse), or a level kept when the zoom changes.
    let shares = [0.125, 0.25, 0.375, 0.5, 0.625, 1.0];
    let at = |radius: f32| lod_check::pick_level(&shares, lod_check::share_for_radius(0.375, 100.0, radius));
    assert_eq!(at(100.0), 2);
    assert_eq!(at(130.0), 3, "0.4875 needs 0.5");
    assert_eq!(at(300.0), 5, "three times as large: the mesh as loaded");
    assert_eq!(at(50.0), 2, "half as large: 0.375 * 0.5^0.4 = 0.284 needs 0.375");
    assert_eq!(at(10.0), 1, "0.375 * 0.1^0.4 = 0.149 needs 0.25");
    assert_eq!(at(2.0), 0);
    let mut last = 0;
    for r in [5.0f32, 20.0, 60.0, 100.0, 150.0, 250.0, 400.0] {
        let i = at(r);
        assert!(i >= last, "a larger model on screen never draws a coarser level ({r} px: {i} after {last})");
        last = i;
    }
    assert_eq!(lod_check::pick_level(&shares, 2.0), 5);
    assert_eq!(lod_check::share_for_radius(0.5, 0.0, 10.0), 1.0);
}

#[test]
fn the_simplifier_keeps_the_vertices_where_the_normals_turn() {
    // Two flat squares of 200 x 200 cells: one with its plane's normal, one whose normals
    // ripple (up to 0.3 rad, 10 waves across). Position error alone would collapse both to
    // a few triangles; the normals weighed as attributes keep the rippled one's.
    let view = small_view().lod_view();
    let flat = builtin::plane(1.0, 200);
    let rippled = builtin::grid(200, 200, |u, v| {
        let tilt = 0.3 * (20.0 * std::f32::consts::PI * u).sin();
        (glam::Vec3::new(2.0 * u - 1.0, 2.0 * v - 1.0, 0.0), glam::Vec3::new(tilt, 0.0, 1.0))
    });
    let (f, _) = lod::apply(&flat, Lod::Auto, &[view]).unwrap();
    let (r, _) = lod::apply(&rippled, Lod::Auto, &[view]).unwrap();
    println!(
        "flat {} -> {}, rippled {} -> {}",
        flat.triangle_count(),
        f.triangle_count(),
        rippled.triangle_count(),
        r.triangle_count()
    );
    assert!(f.triangle_count() < 100, "{}", f.triangle_count());
    assert!(
        r.triangle_count() > 20 * f.triangle_count().max(2),
        "{} rippled, {} flat",
        r.triangle_count(),
        f.triangle_count()
    );
}

#[test]
fn auto_leaves_a_mesh_that_is_already_coarse_for_the_image_unchanged() {
    // 24 x 12 segments drawn at 1024x768: every collapse would move the surface by many
    // pixels.
    let coarse = builtin::sphere(1.0, 24, 12);
    let params = RenderParams { width: 1024, height: 768, ..Default::default() };
    let (same, report) = lod::apply(&coarse, Lod::Auto, &[params.lod_view()]).unwrap();
    assert_eq!(report.triangles_after, report.triangles_before);
    assert_eq!(same.indices, coarse.indices);
    assert_eq!(same.positions, coarse.positions);
    assert!(report.line().contains("kept"), "{}", report.line());
}

#[test]
fn the_bound_follows_the_pixel_not_the_model_units() {
    // The same sphere in millimetres: the camera frames it the same, so auto must keep the
    // same triangles (an error bound taken in view units instead of pixels would not).
    let params = small_view();
    let unit = dense_sphere();
    let mut big = unit.clone();
    big.positions.iter_mut().for_each(|p| *p *= 1000.0);
    let (a, ra) = lod::apply(&unit, Lod::Auto, &[params.lod_view()]).unwrap();
    let (b, rb) = lod::apply(&big, Lod::Auto, &[params.lod_view()]).unwrap();
    let (na, nb) = (a.triangle_count() as f64, b.triangle_count() as f64);
    // Not exactly: the simplifier's float rounding differs at the two scales (measured 1855
    // and 1752); a bound in view units would keep all or almost none.
    assert!((na / nb - 1.0).abs() < 0.1, "{na} triangles at radius 1, {nb} at radius 1000");
    assert!((rb.pixel_size / ra.pixel_size - 1000.0).abs() < 1.0, "{} vs {}", ra.pixel_size, rb.pixel_size);
    // A larger image resolves more: more triangles kept.
    let large = RenderParams { width: 800, height: 600, ..Default::default() };
    let (c, _) = lod::apply(&unit, Lod::Auto, &[large.lod_view()]).unwrap();
    assert!(c.triangle_count() as f64 > na * 2.0, "{} at 800x600, {na} at 200x150", c.triangle_count());
    // Orthographic: exactly the camera's pixel.
    let ortho = common::ortho_params(200, 150);
    let (_, ro) = lod::apply(&unit, Lod::Auto, &[ortho.lod_view()]).unwrap();
    let camera = gbshade::scene::Camera::framing(&unit.bounds(), &ortho.camera, 200, 150);
    assert_eq!(Some(ro.pixel_size), camera.view_units_per_pixel);
}

#[test]
fn a_triangle_budget_is_respected() {
    let full = dense_sphere();
    for budget in [20_000u32, 1_000, 300] {
        let (mesh, report) = lod::apply(&full, Lod::Triangles(budget), &[]).unwrap();
        assert!(mesh.triangle_count() <= budget as usize, "{} > {budget}", mesh.triangle_count());
        assert!(mesh.triangle_count() as f64 > budget as f64 * 0.5, "{} for {budget}", mesh.triangle_count());
        assert_eq!(report.bound_pixels, None);
        mesh.validate().unwrap();
    }
    // A budget above the mesh's count keeps it.
    let (mesh, _) = lod::apply(&full, Lod::Triangles(1_000_000), &[]).unwrap();
    assert_eq!(mesh.indices, full.indices);
    // Off is the mesh as loaded.
    let (mesh, _) = lod::apply(&full, Lod::Off, &[]).unwrap();
    assert_eq!(mesh.indices, full.indices);
    // One the simplifier cannot reach (it keeps the bounding vertices) is an error, not
    // more triangles than asked.
    let e = lod::apply(&full, Lod::Triangles(1), &[]).unwrap_err();
    assert!(e.is_usage() && e.to_string().contains("--lod 1: the simplifier stops at"), "{e}");
}

#[test]
fn bad_values_are_usage_errors() {
    assert_exit(&gbshade(&["render", "--lod", "-3"]), 2, "-3 triangles; allowed: auto, off, or a triangle budget");
    assert_exit(&gbshade(&["render", "--lod", "foo"]), 2, "\"foo\" is not auto, off or a whole number of triangles");
    assert_exit(&gbshade(&["render", "--lod", "0"]), 2, "0 triangles; allowed");
    assert_exit(&gbshade(&["compare", "--variant", "a: --lod 0"]), 2, "--variant \"a\"");
    let mut p = RenderParams { lod: Lod::Triangles(0), ..Default::default() };
    assert!(p.validate().unwrap_err().to_string().contains("--lod is 0; allowed: 1 to"));
    p.lod = Lod::Auto;
    p.validate().unwrap();
}

#[test]
fn the_cli_says_what_it_did_unless_quiet() {
    let dir = common::output_dir("lod_cli");
    let png = dir.join("relief.png");
    let args =
        ["render", "--model", "builtin:sphere", "--size", "64x48", "--lod", "auto", "--out", png.to_str().unwrap()];
    let out = gbshade(&args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let line = stderr(&out).lines().find(|l| l.contains("lod auto")).map(str::to_string).unwrap_or_default();
    assert!(line.contains("65024 ->") && line.contains("within a 0.25 px camera move: FLIP"), "{}", stderr(&out));
    let out = gbshade(&[&["-q"], &args[..]].concat());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("lod auto"), "{}", stderr(&out));
    // auto is the default: without --lod the same line (catches a default left at off).
    let default: Vec<&str> = args.iter().copied().filter(|a| *a != "--lod" && *a != "auto").collect();
    let out = gbshade(&default);
    assert!(stderr(&out).contains("lod auto: 65024 ->"), "{}", stderr(&out));
    let out = gbshade(&[
        "render",
        "--model",
        "builtin:sphere",
        "--size",
        "64x48",
        "--lod",
        "off",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(!stderr(&out).contains("lod off"), "{}", stderr(&out));
}

#[test]
fn the_lod_bench_writes_its_tables_and_chart() {
    let dir = common::output_dir("lod_bench");
    let out = gbshade(&[
        "bench",
        "--lod",
        "--model",
        "builtin:sphere",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--device",
        &common::test_device(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    for name in ["lod.csv", "lod.json", "lod.md", "lod.png", "lod.svg"] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    let csv = std::fs::read_to_string(dir.join("lod.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    // Two sizes; off is the reference (no difference); the fixed shares draw fewer
    // triangles; auto rendered its check, drew no more than the full mesh and holds the
    // quarter-pixel bound; the G-buffer's speed-up over off has an interval.
    let num = |r: &Vec<&str>, name: &str| r[col(name)].parse::<f64>().unwrap();
    let off: Vec<_> = rows.iter().filter(|r| r[col("lod")] == "off").collect();
    assert_eq!(off.len(), 2);
    assert!(off
        .iter()
        .all(|r| num(r, "flip_mean") == 0.0 && num(r, "k_sign_flips") == 0.0 && r[col("within_bound")] == "true"));
    for r in rows.iter().filter(|r| r[col("lod")] == "25%") {
        assert!(num(r, "triangles") < num(r, "triangles_full"), "{r:?}");
        assert!(num(r, "gbuffer_ms_median") > 0.0 && num(r, "gbuffer_speedup") > 0.0);
        assert!(num(r, "gbuffer_speedup_ci_low") <= num(r, "gbuffer_speedup_ci_high"), "{r:?}");
    }
    let auto: Vec<_> = rows.iter().filter(|r| r[col("lod")] == "auto").collect();
    assert_eq!(auto.len(), 2);
    for r in auto {
        assert!(num(r, "triangles") <= num(r, "triangles_full") && num(r, "check_renders") >= 1.0, "{r:?}");
        assert_eq!(r[col("within_bound")], "true", "{r:?}");
        assert!(num(r, "bound_flip_mean") > 0.0, "{r:?}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lod.json")).unwrap()).unwrap();
    assert_eq!(json["records"].as_array().unwrap().len(), rows.len());
}

/// A dense unit sphere with a broad bump (0.2 high, 0.3 rad wide) whose tip is a vertex in
/// the (1, 1, 1) direction: the unique farthest point from the bounding box's centre and
/// an extreme on no axis, so only the radius lock keeps it. Normals are the bumped
/// surface's own.
fn bumped_sphere() -> Mesh {
    let mut mesh = builtin::sphere(1.0, 256, 256);
    let d = glam::Vec3::ONE.normalize();
    let tip = mesh.positions.iter().copied().max_by(|a, b| a.dot(d).total_cmp(&b.dot(d))).unwrap().normalize();
    let (height, width) = (0.2f32, 0.3f32);
    for (p, n) in mesh.positions.iter_mut().zip(&mut mesh.normals) {
        let radial = p.normalize();
        let angle = radial.dot(tip).clamp(-1.0, 1.0).acos();
        let bump = height * (-(angle / width).powi(2)).exp();
        // r(angle) = 1 + bump: the normal tilts toward the tip by r' / r.
        let slope = -2.0 * angle / (width * width) * bump;
        let away = (radial * angle.cos() - tip).normalize_or_zero();
        *p = radial * (1.0 + bump);
        *n = (radial * (1.0 + bump) - away * slope).normalize();
    }
    mesh
}

/// Rows and columns of the covered pixels: (first column, last column, first row, last row).
fn silhouette_extent(out: &gbshade::RenderOutput) -> (u32, u32, u32, u32) {
    let mut e = (u32::MAX, 0, u32::MAX, 0);
    for j in 0..out.height {
        for i in 0..out.width {
            if common::gbuffer_at(out, i, j).1 > 0.0 {
                e = (e.0.min(i), e.1.max(i), e.2.min(j), e.3.max(j));
            }
        }
    }
    e
}

#[test]
fn the_locked_vertices_keep_the_framing_exactly() {
    // The bounding sphere's centre and radius, the camera that frames it and the rendered
    // silhouette's extent are the full mesh's, bit for bit, under auto and under a triangle
    // budget. The mesh is made so that this needs the locks: without its tip, the
    // farthest remaining vertex is more than a rounding error closer (asserted below), and
    // the simplifier does take the tip unless it is locked. Tried: without the radius lock
    // auto's radius is 1.19866 against 1.19999 (1.3e-3, not a last-place difference);
    // without the x axis' locks its centre's x is 6.1e-4 against 4.1e-6.
    let full = bumped_sphere();
    let bounds = full.bounds();
    let center = glam::Vec3::from(bounds.center);
    let mut distances: Vec<f32> = full.positions.iter().map(|p| p.distance(center)).collect();
    distances.sort_by(|a, b| b.total_cmp(a));
    assert!(distances[0] == bounds.radius && distances[0] - distances[1] > 1e-4, "{:?}", &distances[..3]);
    let params = RenderParams { width: 200, height: 150, ..Default::default() };
    let mut renderer = common::renderer();
    let reference = common::render(&mut renderer, &full, &params);
    for lod in [Lod::Auto, Lod::Triangles(2000)] {
        let (simplified, report) = lod::apply(&full, lod, &[params.lod_view()]).unwrap();
        let b = simplified.bounds();
        eprintln!(
            "{lod}: {} -> {} triangles; centre {:?} radius {} (full {:?} {})",
            report.triangles_before, report.triangles_after, b.center, b.radius, bounds.center, bounds.radius
        );
        assert!(report.triangles_after * 4 < report.triangles_before, "{lod}: {report:?}");
        assert_eq!((b.center, b.radius), (bounds.center, bounds.radius), "{lod}: the bounding sphere moved");
        let out = common::render(&mut renderer, &simplified, &params);
        assert_eq!((out.camera.view, out.camera.proj), (reference.camera.view, reference.camera.proj), "{lod}");
        if lod == Lod::Auto {
            // Drawn within half a pixel of the full mesh, in the same frame: the silhouette
            // spans the same columns and rows, up to the one pixel whose centre a changed
            // triangle beside a locked extreme vertex leaves or takes (measured: the last
            // row, 129 against 130). A framing off by a lost lock moves it further.
            let (a, b) = (silhouette_extent(&out), silhouette_extent(&reference));
            let off = [a.0.abs_diff(b.0), a.1.abs_diff(b.1), a.2.abs_diff(b.2), a.3.abs_diff(b.3)];
            eprintln!("{lod}: silhouette columns {}..={}, rows {}..={} (full {b:?})", a.0, a.1, a.2, a.3);
            assert!(off.iter().all(|&d| d <= 1), "{lod}: silhouette {a:?}, full mesh {b:?}");
        }
    }
    common::finish(renderer);
}

#[test]
fn a_cached_choice_draws_the_same_level_without_checking_again() {
    // The second ask for the same model and views reuses the first's choice: the report
    // says so, no check runs (no time recorded anew), and the mesh is the same level,
    // triangle for triangle. Catches a cache that returns the mesh as loaded (its budget
    // ignored), one keyed without the views (a second size would reuse the first's), and
    // a check run again.
    let full = dense_relief();
    let params = small_view();
    let mut renderer = common::renderer();
    let limits = Limits::default();
    let key = "tests/lod: cached relief";
    let views = std::slice::from_ref(&params);
    let (first, a) = lod_check::apply_cached(&mut renderer, Some(key), &full, Lod::Auto, views, &limits).unwrap();
    let (second, b) = lod_check::apply_cached(&mut renderer, Some(key), &full, Lod::Auto, views, &limits).unwrap();
    assert!(!a.cached && b.cached, "{a:?} / {b:?}");
    assert!(first.triangle_count() < full.triangle_count(), "{}", a.line());
    assert_eq!(second.indices, first.indices);
    assert_eq!(b.check.map(|c| c.seconds), a.check.map(|c| c.seconds), "the check ran again");
    assert!(b.line().contains("chosen earlier in this run"), "{}", b.line());
    let other = RenderParams { width: 80, height: 60, ..small_view() };
    let (_, c) =
        lod_check::apply_cached(&mut renderer, Some(key), &full, Lod::Auto, std::slice::from_ref(&other), &limits)
            .unwrap();
    assert!(!c.cached, "another size is another choice");
    common::finish(renderer);
}
