//! Blinn-Phong shading of the orthographic sphere against a CPU evaluation of the same
//! formula (SPEC eq. 12 with P = 0) from the analytic normal, then sRGB-encoded as the
//! RGBA8_SRGB target does.
//!
//! Tolerance 2/255 per channel: the target rounds to 8 bits (half a step), and the normal
//! error of the tessellation (below 0.02 degrees at n_z >= 0.5, see gbuffer_sphere.rs)
//! moves the specular lobe (f = 20) by well under one step.

mod common;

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
