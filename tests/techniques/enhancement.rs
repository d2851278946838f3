//! Behaviour of the whole technique: planes are left alone, bumps brighten and dimples
//! darken per lobe, smoothing and sharpening move the spread of k the right way, and no
//! halo appears at silhouettes.

use crate::common;

use gbshade::params::{Material, NormalMode, RenderParams, Technique};
use gbshade::scene::{builtin, CameraParams, DirectionalLight, Mesh, Projection};
use glam::{Mat4, Vec2, Vec3};

fn technique(params: &RenderParams, technique: Technique) -> RenderParams {
    RenderParams { technique, ..params.clone() }
}

#[test]
fn planes_have_zero_curvature_and_every_technique_renders_them_as_the_original() {
    let mut renderer = common::renderer();
    let plane = builtin::by_name("plane").unwrap();
    let views = [
        CameraParams { projection: Projection::Ortho, yaw: 25.0, pitch: -15.0, ..Default::default() },
        CameraParams { projection: Projection::Perspective, yaw: -35.0, pitch: 20.0, ..Default::default() },
    ];
    for camera in views {
        for mode in [NormalMode::None, NormalMode::Smooth, NormalMode::Sharpen] {
            let mut params = RenderParams { width: 160, height: 120, camera, ..Default::default() };
            params.enhancement.normal_mode = mode;
            let gbs = common::render(&mut renderer, &plane, &params);
            let original = common::render(&mut renderer, &plane, &technique(&params, Technique::None));
            for other in [Technique::Normal, Technique::Rs] {
                let out = common::render(&mut renderer, &plane, &technique(&params, other));
                assert!(out.color == original.color, "{camera:?} {mode:?}: {other:?} changes a plane");
            }
            let curvature = gbs.curvature.as_ref().unwrap();
            let covered = curvature
                .chunks_exact(4)
                .zip(gbs.normal_depth.as_ref().unwrap().chunks_exact(4))
                .filter(|(_, g)| g[3] > 0.0);
            let mut count = 0;
            for (c, _) in covered {
                assert!(c[0] == 0.0 && c[1] == 0.0 && c[2] == 0.0, "{camera:?} {mode:?}: curvature {c:?} on a plane");
                count += 1;
            }
            assert!(count > 2000, "the plane covers {count} pixels");
            assert!(
                gbs.color == original.color,
                "{camera:?} {mode:?}: the enhanced render of a plane differs from the original"
            );
        }
    }
    common::finish(renderer);
}

/// z = height exp(-|q|^2 / w^2) on a 2 x 2 square.
fn gaussian_heightfield(height: f32) -> Mesh {
    builtin::heightfield(1.0, 256, |q: Vec2| height * (-q.length_squared() / 0.09).exp())
}

#[test]
fn bumps_brighten_and_dimples_darken_each_lobe() {
    let mut renderer = common::renderer();
    let (w, h) = (128, 128);
    let lobes = [
        ("diffuse", Material { ambient: [0.0; 3], diffuse: [0.8; 3], specular: [0.0; 3], shininess: 40.0 }),
        ("specular", Material { ambient: [0.0; 3], diffuse: [0.0; 3], specular: [0.8; 3], shininess: 40.0 }),
    ];
    for (shape, height) in [("bump", 0.15f32), ("dimple", -0.15)] {
        let mesh = gaussian_heightfield(height);
        for (lobe, material) in lobes {
            let mut params = common::estimator_params(w, h, 5);
            params.material = material;
            params.lights = vec![DirectionalLight::white(Vec3::new(0.3, 0.4, 1.0))];
            let gbs = common::render(&mut renderer, &mesh, &params);
            let original = common::render(&mut renderer, &mesh, &technique(&params, Technique::None));
            let [k, ..] = common::curvature_at(&gbs, w / 2, h / 2);
            let (after, before) =
                (common::color_at(&gbs, w / 2, h / 2)[0], common::color_at(&original, w / 2, h / 2)[0]);
            if height > 0.0 {
                assert!(k < -0.05, "{shape}: k = {k} at its top, not convex");
                assert!(after > before, "{shape}, {lobe}: {before} -> {after}, not brightened");
            } else {
                assert!(k > 0.05, "{shape}: k = {k} at its bottom, not concave");
                assert!(after < before, "{shape}, {lobe}: {before} -> {after}, not darkened");
            }
            eprintln!("{shape} {lobe}: k = {k:.3}, centre {before} -> {after}");
        }
    }
    common::finish(renderer);
}

/// The unit sphere with every vertex normal tilted by pseudo-random noise of size `amount`.
fn noisy_sphere(amount: f32) -> Mesh {
    let mut mesh = builtin::sphere(1.0, 256, 128);
    for (i, n) in mesh.normals.iter_mut().enumerate() {
        let i = i as u32;
        let noise = Vec3::new(common::hash_noise(i, 1), common::hash_noise(i, 2), common::hash_noise(i, 3));
        *n = (*n + noise * amount).normalize();
    }
    mesh
}

/// The standard deviation of k_u + k_v about the clean sphere's value (the noise the
/// normals carry into the curvature), over pixels with n_z >= 0.5.
fn spread(renderer: &mut gbshade::Renderer, mesh: &Mesh, mode: NormalMode, sigma: f32, sharpen: f32) -> f32 {
    let mut params = common::estimator_params(192, 192, 3);
    params.enhancement.normal_mode = mode;
    params.enhancement.sigma = sigma;
    params.enhancement.sharpen = sharpen;
    let out = common::render(renderer, mesh, &params);
    let s = out.camera.view_units_per_pixel.unwrap();
    let mut values = Vec::new();
    for j in 0..out.height {
        for i in 0..out.width {
            let r2 = common::ortho_pixel_xy(&out, i, j).length_squared();
            if r2 < 0.75 {
                let [_, k_u, k_v, _] = common::curvature_at(&out, i, j);
                // Trace of the depth Hessian of the unit sphere: -(1 / h^3 + 1 / h), per pixel.
                let h = (1.0 - r2).sqrt();
                values.push(k_u + k_v + (1.0 / h.powi(3) + 1.0 / h) * s);
            }
        }
    }
    common::mean_std(&values).1
}

#[test]
fn smoothing_lowers_and_sharpening_raises_the_spread_of_curvature_monotonically() {
    let mut renderer = common::renderer();
    let mesh = noisy_sphere(0.03);
    let original = spread(&mut renderer, &mesh, NormalMode::None, 1.0, 1.0);
    let smoothed: Vec<f32> =
        [0.5, 1.0, 2.0, 4.0].iter().map(|&s| spread(&mut renderer, &mesh, NormalMode::Smooth, s, 1.0)).collect();
    let sharpened: Vec<f32> =
        [0.25, 0.5, 1.0, 2.0].iter().map(|&l| spread(&mut renderer, &mesh, NormalMode::Sharpen, 1.5, l)).collect();
    eprintln!("spread of k_u + k_v: original {original:.5}, smoothed {smoothed:.5?} (sigma 0.5..4), sharpened {sharpened:.5?} (lambda_n 0.25..2)");
    assert!(smoothed[0] < original, "smoothing must lower the spread");
    assert!(smoothed.windows(2).all(|w| w[1] < w[0]), "the spread must fall as sigma grows");
    assert!(sharpened[0] > original, "sharpening must raise the spread");
    assert!(sharpened.windows(2).all(|w| w[1] > w[0]), "the spread must grow with lambda_n");
    common::finish(renderer);
}

#[test]
fn no_halo_at_a_silhouette_against_a_distant_plane() {
    let mut renderer = common::renderer();
    let mut mesh = builtin::sphere(1.0, 256, 128);
    let backdrop = builtin::plane(1.6, 8);
    mesh.append_transformed(&backdrop, Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)));
    let size = 384;
    for mode in [NormalMode::None, NormalMode::Smooth, NormalMode::Sharpen] {
        let mut params = common::estimator_params(size, size, 7);
        params.enhancement.normal_mode = mode;
        params.enhancement.sigma = 2.0;
        let out = common::render(&mut renderer, &mesh, &params);
        // Which pixels show the sphere: the sphere is nearer than the plane by far.
        let sphere_depth_limit = -out.camera.view.transform_point3(Vec3::new(0.0, 0.0, -1.5)).z;
        let on_sphere = |i: u32, j: u32| {
            let (_, d) = common::gbuffer_at(&out, i, j);
            d > 0.0 && d < sphere_depth_limit
        };
        // Distance (pixels, Chebyshev) to the nearest pixel on the other surface, up to 4.
        let near_edge = |i: u32, j: u32| -> u32 {
            let here = on_sphere(i, j);
            for r in 1..=4i32 {
                for dj in -r..=r {
                    for di in -r..=r {
                        let (x, y) = (i as i32 + di, j as i32 + dj);
                        if x >= 0
                            && y >= 0
                            && (x as u32) < size
                            && (y as u32) < size
                            && on_sphere(x as u32, y as u32) != here
                        {
                            return r as u32;
                        }
                    }
                }
            }
            5
        };
        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
        let mut edge = Vec::new();
        // Plane pixels within 2 px outside the silhouette: (|k|, i, j), the worst first.
        let mut outside = Vec::new();
        for j in 0..size {
            for i in 0..size {
                if common::gbuffer_at(&out, i, j).1 <= 0.0 {
                    continue;
                }
                let k = common::curvature_at(&out, i, j)[0];
                match near_edge(i, j) {
                    d if d <= 2 => {
                        edge.push((i, j, k));
                        if !on_sphere(i, j) {
                            outside.push((k.abs(), i, j));
                        }
                    }
                    5 => {
                        lo = lo.min(k);
                        hi = hi.max(k);
                    }
                    _ => {}
                }
            }
        }
        assert!(edge.len() > 500, "{} silhouette pixels", edge.len());
        // The interval test below is one-sided: [lo, hi] holds the sphere's own convex k
        // (down to -0.99 near its rim), so a convex halo on the plane would pass it. The
        // plane outside the silhouette must stay planar: its taps across the depth jump take
        // the centre's slope, so k is 0 there as on the rest of the plane (the noise floor,
        // planes_have_zero_curvature...). Bound 1e-3: with the default lambda 2, alpha 0.7 it
        // gives |P| = 0.013, which moves a reflectance by at most 0.013 / 4 = 0.0033, under
        // one 8-bit step.
        outside.sort_by(|a, b| b.0.total_cmp(&a.0));
        assert!(outside.len() > 300, "{} plane pixels outside the silhouette", outside.len());
        let (worst, i, j) = outside[0];
        assert!(worst < 1e-3, "{mode:?}: |k| = {worst} at ({i}, {j}) on the plane just outside the silhouette: a halo");
        for &(i, j, k) in &edge {
            assert!(
                k >= lo && k <= hi,
                "{mode:?}: k = {k} at ({i}, {j}) near the silhouette, outside the interior's [{lo}, {hi}]"
            );
        }
        eprintln!(
            "{mode:?}: interior k in [{lo:.3}, {hi:.3}], {} silhouette pixels inside it; |k| <= {worst:.1e} on {} plane \
             pixels outside",
            edge.len(),
            outside.len()
        );
    }
    common::finish(renderer);
}
