//! Blinn-Phong shading of the orthographic sphere against a CPU evaluation of the same
//! formula (SPEC eq. 12 with P = 0) from the analytic normal, then sRGB-encoded as the
//! RGBA8_SRGB target does.
//!
//! Tolerance 2/255 per channel: the target rounds to 8 bits (half a step), and the normal
//! error of the tessellation (below 0.02 degrees at n_z >= 0.5, see gbuffer_sphere.rs)
//! moves the specular lobe (f = 20) by well under one step.

use crate::common;

use gbshade::params::{Material, Technique};
use gbshade::scene::{builtin, DirectionalLight};
use glam::Vec3;

const SIZE: u32 = 200;

#[test]
fn sphere_shading_matches_the_cpu_formula() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let mut params = common::ortho_params(SIZE, SIZE);
    params.technique = Technique::None;
    params.material =
        Material { ambient: [0.05, 0.04, 0.03], diffuse: [0.7, 0.5, 0.3], specular: [0.3, 0.3, 0.4], shininess: 20.0 };
    let lights = [(Vec3::new(-0.4, 0.6, 1.0), [0.9, 0.9, 0.8]), (Vec3::new(0.8, -0.2, 0.5), [0.3, 0.35, 0.5])];
    params.lights =
        lights.iter().map(|&(d, c)| DirectionalLight { direction: d.normalize().to_array(), color: c }).collect();
    let out = common::render(&mut renderer, &mesh, &params);

    let m = &params.material;
    let v = Vec3::Z;
    let mut expected = out.color.clone();
    let (mut worst, mut checked) = (0u8, 0);
    for j in 0..SIZE {
        for i in 0..SIZE {
            let xy = common::ortho_pixel_xy(&out, i, j);
            let r2 = xy.length_squared();
            let k = 4 * (j * SIZE + i) as usize;
            if r2 >= 1.0 - 0.5f32.powi(2) {
                continue; // interior pixels only: n_z >= 0.5
            }
            assert!(common::gbuffer_at(&out, i, j).1 > 0.0, "pixel ({i}, {j}) inside the disc is not covered");
            let n = xy.extend((1.0 - r2).sqrt());
            let mut c = Vec3::from(m.ambient);
            for light in &params.lights {
                let l = Vec3::from(light.direction);
                let h = (l + v).normalize();
                let rho_d = n.dot(l).max(0.0);
                let rho_s = if rho_d > 0.0 { n.dot(h).max(0.0).powf(m.shininess) } else { 0.0 };
                c += Vec3::from(light.color) * (Vec3::from(m.diffuse) * rho_d + Vec3::from(m.specular) * rho_s);
            }
            for ch in 0..3 {
                expected[k + ch] = (common::srgb_encode(c[ch]) * 255.0).round() as u8;
                worst = worst.max(expected[k + ch].abs_diff(out.color[k + ch]));
            }
            checked += 1;
        }
    }
    if worst > 2 {
        let dir = common::dump_mismatch("blinn_phong", SIZE, SIZE, &out.color, &expected);
        panic!("shading differs from the CPU formula by up to {worst}/255 (images in {})", dir.display());
    }
    assert!(checked > 15_000, "only {checked} pixels checked");
    eprintln!("worst difference {worst}/255 over {checked} pixels");
    common::finish(renderer);
}

/// The unit direction toward the eye through the centre of pixel (i, j) under the
/// perspective camera, from the camera's own matrices: the pixel centre in NDC (rows grow
/// downward, NDC y up: the viewport's negative height puts +y at the top row), unprojected
/// through inverse(proj) to a point on the ray from the eye (the view-space origin).
fn eye_direction(out: &gbshade::RenderOutput, i: u32, j: u32) -> Vec3 {
    let ndc_x = (i as f32 + 0.5) / out.width as f32 * 2.0 - 1.0;
    let ndc_y = 1.0 - (j as f32 + 0.5) / out.height as f32 * 2.0;
    let on_ray = out.camera.proj.inverse().project_point3(Vec3::new(ndc_x, ndc_y, 0.5));
    -on_ray.normalize()
}

/// Blinn-Phong of the sphere under the default perspective camera, technique none, against
/// the CPU with v from each pixel's ray. The light stands high (l_y = 0.8) and the lobe is
/// narrow (f = 80), so the highlight sits in the upper half where v_y reaches 0.25: with v
/// mirrored in y, or v = +z, the highlight moves by several pixels.
///
/// The normal is the read-back G-buffer normal, not the analytic one: this test is about v
/// and the shading pass, and the narrow lobe would turn the tessellation's normal error
/// (up to 0.04 degrees, gbuffer_sphere.rs) into up to 4/255 near black on the sRGB curve,
/// more than the 2/255 tolerance. The G-buffer normal is still checked against the
/// analytic normal at the ray's intersection with the sphere (0.1 degrees where n.v >= 0.2,
/// gbuffer_sphere.rs's bound): that cross-checks the unprojection (a ray that went up
/// where the image goes down would hit the sphere elsewhere) and the G-buffer.
///
/// Tolerance 2/255 per channel, as above: the 8-bit rounding of the target (half a step)
/// and float32 evaluation; both sides shade the same normal, so the normal error is out.
#[test]
fn perspective_sphere_shading_uses_each_pixels_view_ray() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let mut params = gbshade::params::RenderParams { width: SIZE, height: SIZE, ..Default::default() };
    assert_eq!(params.camera.projection, gbshade::scene::Projection::Perspective);
    params.technique = Technique::None;
    params.material =
        Material { ambient: [0.04, 0.04, 0.05], diffuse: [0.5, 0.4, 0.3], specular: [0.6, 0.6, 0.55], shininess: 80.0 };
    let lights = [(Vec3::new(0.25, 0.8, 0.5), [1.0, 0.95, 0.9]), (Vec3::new(-0.7, -0.3, 0.6), [0.2, 0.25, 0.4])];
    params.lights =
        lights.iter().map(|&(d, c)| DirectionalLight { direction: d.normalize().to_array(), color: c }).collect();
    let out = common::render(&mut renderer, &mesh, &params);
    assert!(out.camera.view_units_per_pixel.is_none(), "perspective");

    let m = &params.material;
    let centre = out.camera.view.transform_point3(Vec3::ZERO);
    let mut expected = out.color.clone();
    let (mut worst, mut worst_angle, mut checked, mut max_vy) = (0u8, 0.0f32, 0, 0.0f32);
    for j in 0..SIZE {
        for i in 0..SIZE {
            let (n, depth) = common::gbuffer_at(&out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let v = eye_direction(&out, i, j);
            // The ray -v t from the eye meets the unit sphere at the smaller root t.
            let d = -v;
            let b = d.dot(centre);
            let disc = b * b - (centre.length_squared() - 1.0);
            if disc > 0.0 {
                let hit = d * (b - disc.sqrt());
                let analytic = (hit - centre).normalize();
                if analytic.dot(v) >= 0.2 {
                    let angle = n.normalize().dot(analytic).clamp(-1.0, 1.0).acos().to_degrees();
                    assert!(angle < 0.1, "pixel ({i}, {j}): G-buffer normal {n} is {angle} degrees from {analytic}");
                    worst_angle = worst_angle.max(angle);
                    // The linear depth of the hit, as the G-buffer stores it.
                    assert!((depth + hit.z).abs() < 1e-3, "pixel ({i}, {j}): depth {depth}, ray hit at {}", -hit.z);
                }
            }
            max_vy = max_vy.max(v.y.abs());
            let mut c = Vec3::from(m.ambient);
            for light in &params.lights {
                let l = Vec3::from(light.direction);
                let h = (l + v).normalize();
                let rho_d = n.dot(l).max(0.0);
                let rho_s = if rho_d > 0.0 { n.dot(h).max(0.0).powf(m.shininess) } else { 0.0 };
                c += Vec3::from(light.color) * (Vec3::from(m.diffuse) * rho_d + Vec3::from(m.specular) * rho_s);
            }
            let k = 4 * (j * SIZE + i) as usize;
            for ch in 0..3 {
                expected[k + ch] = (common::srgb_encode(c[ch]) * 255.0).round() as u8;
                worst = worst.max(expected[k + ch].abs_diff(out.color[k + ch]));
            }
            checked += 1;
        }
    }
    if worst > 2 {
        let dir = common::dump_mismatch("blinn_phong_perspective", SIZE, SIZE, &out.color, &expected);
        panic!("perspective shading differs from the CPU formula by up to {worst}/255 (images in {})", dir.display());
    }
    assert!(checked > 15_000, "only {checked} covered pixels");
    assert!(max_vy > 0.2, "v_y reaches only {max_vy}: the test would not see a wrong v");
    eprintln!(
        "perspective: worst difference {worst}/255 over {checked} pixels; G-buffer normal within {worst_angle:.4} degrees of the ray's hit; |v_y| up to {max_vy:.3}"
    );
    common::finish(renderer);
}
