//! The CPU reference of the exact enhancement (gbshade::accuracy::fold::exact), which the
//! folded enhancement is measured against, is the GPU's exact path: on the G-buffer the
//! GPU read back, the CPU's k_u + k_v equals the staged passes' (blur_h, blur_v+enhance,
//! curvature_h, curvature_v; hessian estimator) at every covered pixel, smooth and sharpen,
//! on a noisy sphere in front of a plane (silhouettes, depth jumps, background, grazing rim).
//!
//! Tolerance: both sum the same terms in the same order, the GPU in f32 and the CPU in f64
//! from the same f32 inputs; D = n_xy / n_z magnifies the blurred normal's f32 error
//! (2e-5 (1 + lambda_n), tests/techniques/enhanced_normals_cpu.rs) by up to 1 / n_z^2 = 400 at the
//! grazing limit, through the derivative taps (sum of |taps| <= 2 per axis). Measured
//! worst differences are far below (about 1e-6 in k_u + k_v); the test asks 1e-4 absolute
//! plus 1e-4 relative, and a median below 1e-6.

use crate::common;

use gbshade::accuracy::fold::{self, Field, Settings};
use gbshade::params::{Estimator, NormalMode, PassLayout, Style, Technique};
use gbshade::scene::{builtin, Mesh};
use glam::{Mat4, Vec3};

fn noisy_sphere_before_a_plane() -> Mesh {
    let mut mesh = builtin::sphere(1.0, 192, 96);
    for (i, n) in mesh.normals.iter_mut().enumerate() {
        let i = i as u32;
        let noise = Vec3::new(common::hash_noise(i, 1), common::hash_noise(i, 2), common::hash_noise(i, 3));
        *n = (*n + noise * 0.05).normalize();
    }
    mesh.append_transformed(&builtin::plane(1.3, 8), Mat4::from_translation(Vec3::new(0.0, 0.0, -1.5)));
    mesh
}

#[test]
fn cpu_exact_path_matches_the_gpu_passes() {
    let mut renderer = common::renderer();
    let mesh = noisy_sphere_before_a_plane();
    let (w, h) = (160, 120);
    for (mode, sigma, lambda_n, kernel) in [(NormalMode::Smooth, 1.5, 1.0, 5), (NormalMode::Sharpen, 1.0, 2.0, 3)] {
        let mut p = common::ortho_params(w, h);
        p.passes = PassLayout::Staged;
        p.technique = Technique::Gbs;
        p.style.style = Style::Curvature;
        p.enhancement.estimator = Estimator::Hessian;
        p.enhancement.normal_mode = mode;
        p.enhancement.sigma = sigma;
        p.enhancement.sharpen = lambda_n;
        p.enhancement.kernel = kernel;
        let out = common::render(&mut renderer, &mesh, &p);
        let field = Field::from_rgba(w as usize, h as usize, out.normal_depth.as_ref().expect("G-buffer"));
        let e = &p.enhancement;
        let settings = Settings {
            mode,
            sigma: e.sigma as f64,
            lambda_n: e.sharpen as f64,
            kernel,
            depth_threshold: e.depth_threshold as f64,
            nz_min: e.nz_min as f64,
        };
        let cpu = fold::exact(&field, &settings);
        let gpu = out.curvature.as_ref().expect("curvature read back");
        let mut differences = Vec::new();
        let mut curved = 0;
        for (i, c) in cpu.iter().enumerate() {
            let Some(c) = c else { continue };
            let g = (gpu[4 * i + 1] + gpu[4 * i + 2]) as f64;
            let d = (c.sum() - g).abs();
            assert!(d <= 1e-4 + 1e-4 * g.abs(), "{mode:?} pixel {i}: CPU {} GPU {g}", c.sum());
            assert!(
                (c.w - gpu[4 * i + 3] as f64).abs() < 1e-5,
                "{mode:?} pixel {i}: w {} against {}",
                c.w,
                gpu[4 * i + 3]
            );
            curved += (g.abs() > 1e-3) as usize;
            differences.push(d);
        }
        differences.sort_by(f64::total_cmp);
        let median = differences[differences.len() / 2];
        assert!(median < 1e-6, "{mode:?}: median difference {median}");
        assert!(curved > 1000, "{mode:?}: only {curved} curved pixels");
    }
    common::finish(renderer);
}
