//! The G-buffer of a unit sphere under an orthographic camera against the analytic sphere.
//!
//! Tessellation bound: builtin:sphere has 256 x 128 segments, so no triangle edge spans
//! more than sqrt((2 pi / 256)^2 + (pi / 128)^2) = 0.0347 rad, and the flat triangles lie
//! within g = R (1 - cos(0.0347 / 2)) = 1.5e-4 R of the sphere (the circumradius of a
//! triangle is at most half its longest edge). Along the view axis that is a depth gap of
//! g / n_z, and since the interpolated vertex normals of a UV sphere equal the normalized
//! position on the flat triangle, the normal error is at most (g / n_z) sqrt(1 - n_z^2) / R:
//! 0.042 degrees at n_z = 0.2, inside the 0.1 degree the test demands.

use crate::common;

use gbshade::scene::builtin;

const SIZE: u32 = 256;
const SAGITTA: f32 = 1.5e-4;

#[test]
fn sphere_normals_depth_and_silhouette_match_the_analytic_sphere() {
    let mut renderer = common::renderer();
    let mesh = builtin::by_name("sphere").unwrap();
    let out = common::render(&mut renderer, &mesh, &common::ortho_params(SIZE, SIZE));
    let s = out.camera.view_units_per_pixel.unwrap();
    // The linear depth of the sphere's centre, radius 1.
    let centre_depth = -out.camera.view.transform_point3(glam::Vec3::ZERO).z;

    let (mut checked, mut worst_angle, mut worst_depth) = (0, 0.0f32, 0.0f32);
    let mut rim_mismatches = Vec::new();
    for j in 0..SIZE {
        for i in 0..SIZE {
            let xy = common::ortho_pixel_xy(&out, i, j);
            let r2 = xy.length_squared();
            let (n, depth) = common::gbuffer_at(&out, i, j);
            let covered = depth > 0.0;
            if covered != (r2 < 1.0) && (r2.sqrt() - 1.0).abs() >= s {
                rim_mismatches.push((i, j, covered));
            }
            if !covered || r2 >= 1.0 {
                continue;
            }
            let nz = (1.0 - r2).sqrt();
            if nz < 0.2 {
                continue;
            }
            let analytic = xy.extend(nz);
            let angle = n.normalize().dot(analytic).clamp(-1.0, 1.0).acos().to_degrees();
            assert!((n.length() - 1.0).abs() < 1e-5, "pixel ({i}, {j}): |n| = {}", n.length());
            assert!(angle < 0.1, "pixel ({i}, {j}): normal {n} is {angle} degrees from the analytic {analytic}");
            let depth_error = (depth - (centre_depth - nz)).abs();
            let depth_bound = SAGITTA / nz + 1e-5;
            assert!(
                depth_error <= depth_bound,
                "pixel ({i}, {j}): depth {depth}, analytic {}, bound {depth_bound}",
                centre_depth - nz
            );
            worst_angle = worst_angle.max(angle);
            worst_depth = worst_depth.max(depth_error);
            checked += 1;
        }
    }
    assert!(
        rim_mismatches.is_empty(),
        "coverage differs from the analytic disc more than a pixel from the rim at {rim_mismatches:?}"
    );
    // The disc has radius 1 / s = 116 pixels: about 40000 pixels, 96 % of them at n_z >= 0.2.
    assert!(checked > 38_000, "only {checked} pixels checked");
    eprintln!("worst normal error {worst_angle:.4} degrees, worst depth error {worst_depth:.2e} over {checked} pixels");
    common::finish(renderer);
}
