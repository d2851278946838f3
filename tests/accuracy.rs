//! The accuracy harness end to end (src/accuracy): each estimator rendered on lavapipe and
//! compared, through the harness's own ray-cast truth and statistics, with the closed
//! forms of the analytic scenes. Small images except where a bound names its size.
//!
//! Mutations tried and caught: the truth's pixel centres shifted by half a pixel (the
//! ortho sphere's depth-Hessian error rises from 0.12 % / 1.6 % to 0.67 % / 4.6 %, past
//! its bounds); the pixel size dropped from one off-diagonal term of shape-operator's
//! symmetrized S (`0.5 * (s12 * size + s21)`: the torus's principal-curvature error goes
//! from 0.02 % to 1,590 % while k_u + k_v stays within 0.03 %). Expected to be caught, not
//! tried: a flipped sign or a dropped factor of the pixel size in the comparison; an
//! estimator that returns NaN at grazing angles or writes curvature on background. Not
//! caught here: a flipped row direction in Camera::pixel_ray (the sphere and torus are
//! symmetric; the camera's unit test catches it).

mod common;

use gbshade::accuracy::scenes::{self, Density};
use gbshade::accuracy::stats::{self, Estimate, Evaluation};
use gbshade::accuracy::sweep::{self, Job, NormalSetting, Part, View, ESTIMATORS, FRONT, INTERIOR_MARGIN};
use gbshade::accuracy::truth;
use gbshade::scene::{CameraParams, Projection};
use gbshade::{RenderOutput, Renderer, RunOptions};

fn estimator(name: &str) -> usize {
    ESTIMATORS.iter().position(|e| e.name == name).unwrap_or_else(|| panic!("no estimator {name}"))
}

fn job(scene: &str, view: View, size: (u32, u32), estimator: usize, kernel: u32) -> Job {
    let index = scenes::all().iter().position(|s| s.name == scene).expect("scene");
    Job {
        part: Part::Main,
        scene: index,
        density: Density::Fine,
        cells: scenes::all()[index].cells(Density::Fine, size.1),
        noise: 0.0,
        view,
        size,
        estimator,
        kernel,
        normals: NormalSetting::NONE,
        frames: 1,
        warmup: 0,
        lod: gbshade::scene::lod::Lod::Off,
    }
}

/// Renders `job` and evaluates it as the sweep does; returns the render too.
fn evaluate(renderer: &mut Renderer, job: &Job) -> (Evaluation, RenderOutput, truth::Truth) {
    let scene = &scenes::all()[job.scene];
    let mesh = renderer.upload(&scene.mesh(job.cells, job.noise)).expect("upload");
    let params = sweep::params(job);
    let out =
        renderer.render(&mesh, &params, &RunOptions { read_buffers: true, ..Default::default() }).expect("render");
    let t = truth::image(&scene.surface, &out.camera, job.size.0, job.size.1);
    let height = job.size.1;
    let camera = out.camera;
    let size = move |depth: f32| camera.pixel_size(depth, height);
    let estimate = Estimate {
        curvature: out.curvature.as_deref().expect("curvature read back"),
        normal_depth: out.normal_depth.as_deref().expect("G-buffer read back"),
        pixel_size: &size,
        measures: ESTIMATORS[job.estimator].measures,
    };
    let e = stats::evaluate(&t, &estimate, INTERIOR_MARGIN, scene.threshold);
    (e, out, t)
}

fn perspective(fov_y: f32) -> View {
    View {
        name: "front-perspective",
        camera: CameraParams {
            projection: Projection::Perspective,
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            fov_y,
            ..Default::default()
        },
    }
}

/// The paper's estimator on an orthographic sphere measures the depth Hessian (SPEC
/// section 2: eigenvalues -R^2/h^3 and -1/h), not the principal curvatures -1/R.
/// Tolerances: median 0.5 % and p95 3 % of the trace, 1 % median on the eigenvalues
/// (measured at 320x240, kernel 5: 0.12 %, 1.6 %); the coverage of the render and of the
/// ray-cast truth agree everywhere farther than 1.5 px from the rim.
#[test]
fn hessian_on_an_orthographic_sphere_is_the_depth_hessian() {
    let mut renderer = common::renderer();
    let (e, _, _) = evaluate(&mut renderer, &job("sphere", FRONT, (320, 240), estimator("hessian"), 5));
    let own = e.own_sum.expect("orthographic: the depth Hessian is compared");
    let own_eigen = e.own_principal.expect("eigenvalues compared");
    eprintln!(
        "hessian, ortho sphere 320x240 k5: depth Hessian trace {own:?}, eigenvalues {own_eigen:?}; k1 + k2 {:?}",
        e.sum
    );
    assert_eq!(e.coverage_mismatch, 0);
    assert!(e.interior > 20_000, "{} interior pixels", e.interior);
    assert!(own.median < 0.005 && own.p95 < 0.03, "{own:?}");
    assert!(own_eigen.median < 0.01, "{own_eigen:?}");
    assert_eq!(e.own_sign_right, Some(1.0));
    // And against k1 + k2 = -2 it is off by far more: the quantity differs, not the filter.
    assert!(e.sum.median > 0.2, "{:?}", e.sum);
    common::finish(renderer);
}

/// SPEC bound: `divergence` on an orthographic sphere and torus, 800x600, kernel 3:
/// median relative error of k1 + k2 under 1 %.
#[test]
fn divergence_on_orthographic_sphere_and_torus_is_within_one_percent() {
    let mut renderer = common::renderer();
    for scene in ["sphere", "torus"] {
        let (e, _, _) = evaluate(&mut renderer, &job(scene, FRONT, (800, 600), estimator("divergence"), 3));
        eprintln!("divergence, ortho {scene} 800x600 k3: {:?}, sign right {}", e.sum, e.sign_right);
        assert!(e.sum.count > 50_000, "{scene}: {} pixels", e.sum.count);
        assert!(e.sum.median < 0.01, "{scene}: median relative error {}", e.sum.median);
    }
    common::finish(renderer);
}

/// SPEC bound: `shape-operator` under perspective on a sphere and torus: median relative
/// error of k1 + k2 under 2 %, here at 400x300, kernel 5, field of view 35 degrees.
#[test]
fn shape_operator_under_perspective_is_within_two_percent() {
    let mut renderer = common::renderer();
    for scene in ["sphere", "torus"] {
        let (e, _, _) =
            evaluate(&mut renderer, &job(scene, perspective(35.0), (400, 300), estimator("shape-operator"), 5));
        eprintln!("shape-operator, perspective {scene} 400x300 k5: {:?}, principal {:?}", e.sum, e.principal);
        assert!(e.sum.count > 15_000, "{scene}: {} pixels", e.sum.count);
        assert!(e.sum.median < 0.02, "{scene}: median relative error {}", e.sum.median);
    }
    common::finish(renderer);
}

/// `shape-operator`'s k_u and k_v each (not only their sum) are the principal curvatures
/// k1 <= k2 of the sphere, the cylinder and the torus: orthographic (front, and oblique so
/// the cylinder's axis is not a view axis) and perspective (35 degrees), 400x300, kernel 5.
/// The error is stats.rs's max(|k_u - k1|, |k_v - k2|) / max(|k1|, |k2|) over interior
/// pixels. Tolerances from measurement (printed), several times the worst case seen:
/// median 0.2 %, p95 0.5 % (measured medians 0.001 to 0.026 %, p95 0.002 to 0.077 %, the
/// torus the largest; with one off-diagonal term of S not scaled to pixels the torus is
/// off by thousands of percent while k_u + k_v stays right).
#[test]
fn shape_operator_gives_each_principal_curvature() {
    let mut renderer = common::renderer();
    let oblique = gbshade::accuracy::sweep::OTHER_VIEWS[0];
    for scene in ["sphere", "cylinder", "torus"] {
        for view in [FRONT, oblique, perspective(35.0)] {
            let (e, _, _) = evaluate(&mut renderer, &job(scene, view, (400, 300), estimator("shape-operator"), 5));
            let principal = e.principal.expect("shape-operator's k_u, k_v are compared with k1, k2");
            eprintln!("shape-operator, {} {scene} 400x300 k5: principal {principal:?}, sum {:?}", view.name, e.sum);
            assert!(principal.count > 10_000, "{scene} {}: {} pixels", view.name, principal.count);
            assert!(
                principal.median < 0.002 && principal.p95 < 0.005,
                "{scene} {}: principal curvature error {principal:?}",
                view.name
            );
        }
    }
    common::finish(renderer);
}

/// Every estimator, every analytic scene, orthographic front view, 320x240, kernel 5:
/// the sign of k_u + k_v is that of k1 + k2 on at least 99 % of the interior pixels whose
/// |k1 + k2| is at least the scene's threshold (a tenth of its typical curvature sum:
/// sphere 0.2, ellipsoid 0.25, cylinder 0.1, torus 0.3, saddle 0.05, sine 0.5 per unit).
#[test]
fn every_estimator_has_the_right_sign_inside_every_scene() {
    let mut renderer = common::renderer();
    let mut failures = Vec::new();
    for scene in scenes::all() {
        for (e_index, est) in ESTIMATORS.iter().enumerate() {
            let (e, _, _) = evaluate(&mut renderer, &job(scene.name, FRONT, (320, 240), e_index, 5));
            eprintln!(
                "{} {}: sign right {:.4} over {} px, median error {:.4}",
                scene.name, est.name, e.sign_right, e.sum.count, e.sum.median
            );
            assert!(e.sum.count > 1000, "{} {}: {} pixels", scene.name, est.name, e.sum.count);
            if e.sign_right.is_nan() || e.sign_right < 0.99 {
                failures.push(format!("{} {}: {:.4}", scene.name, est.name, e.sign_right));
            }
        }
    }
    assert!(failures.is_empty(), "sign right on fewer than 99 %: {}", failures.join("; "));
    common::finish(renderer);
}

/// Near silhouettes and at grazing angles, every estimator: no NaN or infinity anywhere
/// (orthographic rims, where n_z -> 0, and a wide perspective view of the torus, whose
/// hole shows the tube's inner wall with n_z <= 0 though it faces the eye); no curvature and w = 0 on background (no halo outside the
/// silhouette); w < 1 on every pixel beside the background (a rim pixel is attenuated) and
/// w = 1 where the whole kernel footprint is covered by one surface (no depth jump).
#[test]
fn rims_and_grazing_angles_give_no_nan_no_halo_and_attenuated_weights() {
    let mut renderer = common::renderer();
    let kernel = 5;
    let depth_threshold = gbshade::RenderParams::default().enhancement.depth_threshold;
    for (e_index, est) in ESTIMATORS.iter().enumerate() {
        for (scene, view) in [("sphere", FRONT), ("torus", FRONT), ("torus", perspective(100.0))] {
            let (e, out, t) = evaluate(&mut renderer, &job(scene, view, (160, 120), e_index, kernel));
            let what = format!("{} {scene} {:?}", est.name, view.camera.projection);
            let c = out.curvature.as_ref().unwrap();
            let g = out.normal_depth.as_ref().unwrap();
            let (w, h) = (out.width as i64, out.height as i64);
            let covered = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && g[4 * (y * w + x) as usize + 3] > 0.0;
            assert!(c.iter().all(|v| v.is_finite()), "{what}: a NaN or infinity in the curvature buffer");
            assert_eq!(e.non_finite, 0, "{what}");
            let (mut rim, mut rim_full, mut inner, mut inner_partial, mut grazing) = (0, 0, 0, 0, 0);
            for y in 0..h {
                for x in 0..w {
                    let k = (y * w + x) as usize;
                    let [kk, _, _, ww] = [c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]];
                    if !covered(x, y) {
                        assert!(kk == 0.0 && ww == 0.0, "{what}: background pixel ({x}, {y}) has k = {kk}, w = {ww}");
                        continue;
                    }
                    if t.covered[k] && t.nz[k] <= 0.0 {
                        grazing += 1;
                    }
                    let beside = [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|&(dx, dy)| !covered(x + dx, y + dy));
                    if beside {
                        rim += 1;
                        rim_full += (ww >= 1.0) as usize;
                    }
                    let r = kernel as i64 / 2 + 1;
                    // The footprint covered by one surface: no tap across the curvature
                    // pass's relative depth jump (a perspective torus occludes itself).
                    let z = g[4 * k + 3];
                    let same = |x: i64, y: i64| {
                        covered(x, y) && ((g[4 * (y * w + x) as usize + 3] - z) / z).abs() < depth_threshold
                    };
                    let footprint = (-r..=r).all(|dy| (-r..=r).all(|dx| same(x + dx, y + dy)));
                    if footprint && t.covered[k] && t.distance[k] > r as f32 + 2.0 && t.nz[k] > 0.3 {
                        inner += 1;
                        inner_partial += (ww < 1.0) as usize;
                    }
                }
            }
            eprintln!("{what}: {rim} rim pixels ({rim_full} with w = 1), {inner} inner ({inner_partial} with w < 1), {grazing} with n_z <= 0");
            if view.camera.projection == Projection::Perspective {
                assert!(grazing > 0, "{what}: the wide view should show surface with n_z <= 0");
            }
            assert_eq!(rim_full, 0, "{what}: rim pixels with w = 1");
            assert_eq!(inner_partial, 0, "{what}: interior pixels with w < 1");
        }
    }
    common::finish(renderer);
}

/// The command refuses an output folder it cannot make, before rendering anything.
#[test]
fn the_command_says_why_it_cannot_write() {
    // Missing folders are made (output::prepare_dir's one rule), so the refusal needs a
    // folder that cannot be: one under /proc. Refused before any GPU work.
    let out = common::gbshade(&["accuracy", "--quick", "--out", "/proc/gbshade-accuracy"]);
    common::assert_exit(&out, 1, "/proc/gbshade-accuracy: cannot create the output folder");
}
