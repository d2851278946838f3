//! The register-tiled passes (glsl/include/compute.glsl: blur_h and curvature_h over row
//! strips of STRIP pixels, blur_v+enhance and curvature_v over column strips, each loading
//! a window of taps once) against a per-pixel evaluation of the same sums on the CPU, from
//! the read-back G-buffer, at image sizes that cut strips and workgroups (neither a
//! multiple of STRIP nor of the workgroup's 8 x 8 invocations), on a surface that covers
//! the image's borders (so the windows hang over every edge), with depth jumps inside.
//!
//! What the references are: the shaders' formulas, tap by tap (SPEC sections 3 and 4,
//! glsl/include/curvature.glsl), in float64. Tolerances: float32 sums, so 2e-5 on the
//! blurred normal's components and on w, and on k_u, k_v 1e-4 relative plus the shader's
//! noise floor 1e-6 (1 + |D|^2) (entries below it are zeroed) plus 2e-6: measured, the
//! worst differences are printed.
//!
//! The curvature runs in both layouts: staged (curvature_v's column strips) and fused (the
//! column sums per fragment, glsl/include/curvature.glsl estimate).
//!
//! Mutations this catches (each tried): a window offset by one tap in any of the four
//! strips (`t - BLUR_RADIUS + 1` in blur_h or blur_v+enhance, `t - HALF_SIZE + 1` in
//! curvature_h or curvature_v); a strip's pixels one step off (`strip_step() * (i + 1)`
//! where blur_v+enhance stores); the specialization's half size not the frame's
//! (`half_size: 1` in frame.rs, a kernel 7 frame summing 3 taps). Not caught, and
//! harmless: column strips overlapping by a pixel (`gl_GlobalInvocationID.y * (STRIP -
//! 1)`), which write the same values twice and still cover these sizes.

use crate::common;

use gbshade::params::{self, Estimator, NormalMode, PassLayout, RenderParams, Technique};
use gbshade::scene::{builtin, Mesh};
use gbshade::RenderOutput;
use glam::{Mat4, Vec3};

/// Sizes that cut the strips (8 pixels) and the workgroups (8 x 8 invocations) at the
/// right and bottom edges.
const SIZES: [(u32, u32); 2] = [(203, 151), (77, 130)];

/// The relief under a sphere, zoomed so the surface covers every border of the image, with
/// a depth jump around the sphere.
fn scene() -> Mesh {
    let mut mesh = builtin::by_name("relief").unwrap();
    mesh.append_transformed(&builtin::sphere(0.35, 96, 48), Mat4::from_translation(Vec3::new(0.1, 0.05, 1.3)));
    mesh
}

fn params(width: u32, height: u32) -> RenderParams {
    let mut p = common::ortho_params(width, height);
    p.camera.zoom = 3.0;
    p.camera.pitch = 25.0;
    p.technique = Technique::Gbs;
    p
}

struct Texels<'a> {
    data: &'a [f32],
    width: i32,
    height: i32,
}

impl Texels<'_> {
    /// The texel at (x, y), zero outside the image (as the shaders' windows are).
    fn at(&self, x: i32, y: i32) -> [f64; 4] {
        if x < 0 || y < 0 || x >= self.width || y >= self.height {
            return [0.0; 4];
        }
        let k = 4 * (y * self.width + x) as usize;
        [0, 1, 2, 3].map(|c| self.data[k + c] as f64)
    }
}

#[test]
fn tiled_blur_matches_the_per_pixel_sums() {
    let mut renderer = common::renderer();
    let mesh = scene();
    for (width, height) in SIZES {
        for (sigma, depth_aware) in [(1.0f32, true), (2.0, false)] {
            let mut p = params(width, height);
            p.enhancement.normal_mode = NormalMode::Smooth;
            p.enhancement.sigma = sigma;
            p.enhancement.depth_aware_blur = depth_aware;
            let out = common::render(&mut renderer, &mesh, &p);
            let worst = compare_blur(&out, &p);
            eprintln!(
                "{width}x{height}, sigma {sigma}, depth-aware {depth_aware}: worst |n_s - reference| {worst:.2e}"
            );
            assert!(worst <= 2e-5, "{width}x{height}, sigma {sigma}: {worst}");
        }
    }
    common::finish(renderer);
}

/// The blurred normals n_s (the read-back `blurred`) against blur_h's and blur_v's sums
/// per pixel: partial(q) = (sum_a g_a m (n_a - n_q), sum_a g_a m) along q's row, then
/// n_s = n_p + sum_b g_b m (h_q + w_q (n_q - n_p)) / sum_b g_b m w_q down p's column.
fn compare_blur(out: &RenderOutput, p: &RenderParams) -> f64 {
    let (w, h) = (out.width as i32, out.height as i32);
    let g = Texels { data: out.normal_depth.as_ref().unwrap(), width: w, height: h };
    let blurred = Texels { data: out.blurred.as_ref().unwrap(), width: w, height: h };
    let e = &p.enhancement;
    let radius = e.blur_radius() as i32;
    let sigma = e.sigma as f64;
    let gauss = |a: i32| (-0.5 * (a * a) as f64 / (sigma * sigma)).exp();
    let threshold = e.depth_threshold as f64;
    let same = |t: [f64; 4], z: f64| t[3] > 0.0 && (!e.depth_aware_blur || (t[3] - z).abs() <= threshold * z);
    let partial = |x: i32, y: i32| -> [f64; 4] {
        let c = g.at(x, y);
        let mut s = [0.0; 4];
        for a in -radius..=radius {
            let t = g.at(x + a, y);
            if !same(t, c[3]) {
                continue;
            }
            for k in 0..3 {
                s[k] += gauss(a) * (t[k] - c[k]);
            }
            s[3] += gauss(a);
        }
        s
    };
    let (mut worst, mut covered) = (0f64, 0);
    for y in 0..h {
        for x in 0..w {
            let c = g.at(x, y);
            if c[3] <= 0.0 {
                continue;
            }
            covered += 1;
            let (mut sum, mut weight) = ([0.0; 3], 0.0);
            for b in -radius..=radius {
                let t = g.at(x, y + b);
                if !same(t, c[3]) {
                    continue;
                }
                let row = partial(x, y + b);
                for k in 0..3 {
                    sum[k] += gauss(b) * (row[k] + row[3] * (t[k] - c[k]));
                }
                weight += gauss(b) * row[3];
            }
            let got = blurred.at(x, y);
            for k in 0..3 {
                worst = worst.max((got[k] - (c[k] + sum[k] / weight)).abs());
            }
        }
    }
    assert!(covered as f64 > 0.95 * (w * h) as f64, "the surface covers the image: {covered} of {}", w * h);
    worst
}

#[test]
fn tiled_curvature_matches_the_per_pixel_sums() {
    let mut renderer = common::renderer();
    let mesh = scene();
    for (width, height) in SIZES {
        for (kernel, passes) in
            [(3, PassLayout::Staged), (7, PassLayout::Staged), (3, PassLayout::Fused), (7, PassLayout::Fused)]
        {
            let mut p = params(width, height);
            p.enhancement.normal_mode = NormalMode::None;
            p.enhancement.kernel = kernel;
            p.enhancement.estimator = Estimator::Hessian;
            p.passes = passes;
            let out = common::render(&mut renderer, &mesh, &p);
            let (worst, differentiated) = compare_curvature(&out, &p);
            eprintln!(
                "{width}x{height}, kernel {kernel}, {passes:?}: worst excess over the tolerance {worst:.2e} over {differentiated} pixels"
            );
            assert!(worst <= 0.0, "{width}x{height}, kernel {kernel}, {passes:?}: {worst}");
            assert!(differentiated > (width * height / 2) as usize);
        }
    }
    common::finish(renderer);
}

/// k_u, k_v and w (the read-back `curvature`) against curvature_h's row sums and
/// curvature_v's column sums evaluated per pixel (glsl/include/curvature.glsl). Returns the
/// largest amount by which a difference exceeds its tolerance (<= 0: all within) and the
/// number of pixels differentiated.
fn compare_curvature(out: &RenderOutput, p: &RenderParams) -> (f64, usize) {
    let (w, h) = (out.width as i32, out.height as i32);
    let g = Texels { data: out.normal_depth.as_ref().unwrap(), width: w, height: h };
    let curvature = Texels { data: out.curvature.as_ref().unwrap(), width: w, height: h };
    let e = &p.enhancement;
    let half = e.half_size() as i32;
    let (smooth, diff) = params::derivative_filter(e.kernel);
    let (smooth, diff) = (|i: i32| smooth[(i + half) as usize] as f64, |i: i32| diff[(i + half) as usize] as f64);
    let nz_min = e.nz_min as f64;
    let threshold = e.depth_threshold as f64;
    let differentiable = |t: [f64; 4]| t[3] > 0.0 && t[2] >= nz_min;
    let same = |t: [f64; 4], z: f64| t[3] > 0.0 && (t[3] - z).abs() <= threshold * z;
    let slope = |t: [f64; 4]| [-t[0] / t[2].max(nz_min), -t[1] / t[2].max(nz_min)];
    // curvature_h at m: (sum diff v dD, sum smooth v dD), (sum diff v, sum smooth v).
    let rows = |x: i32, y: i32| -> ([f64; 4], [f64; 2]) {
        let c = g.at(x, y);
        let (mut a, mut mass) = ([0.0; 4], [0.0; 2]);
        if !differentiable(c) {
            return (a, mass);
        }
        let d_m = slope(c);
        for i in -half..=half {
            let t = g.at(x + i, y);
            if !differentiable(t) || !same(t, c[3]) {
                continue;
            }
            let d = slope(t);
            let d = [d[0] - d_m[0], d[1] - d_m[1]];
            a = [a[0] + diff(i) * d[0], a[1] + diff(i) * d[1], a[2] + smooth(i) * d[0], a[3] + smooth(i) * d[1]];
            mass = [mass[0] + diff(i), mass[1] + smooth(i)];
        }
        (a, mass)
    };
    let (mut worst, mut differentiated) = (f64::NEG_INFINITY, 0);
    for y in 0..h {
        for x in 0..w {
            let c = g.at(x, y);
            if !differentiable(c) {
                continue;
            }
            differentiated += 1;
            let d_p = slope(c);
            let (mut d_dx, mut d_drow, mut valid) = ([0.0; 2], [0.0; 2], 0.0);
            for b in -half..=half {
                let t = g.at(x, y + b);
                if !differentiable(t) || !same(t, c[3]) {
                    continue;
                }
                let (a, mass) = rows(x, y + b);
                let d_m = slope(t);
                let shift = [d_m[0] - d_p[0], d_m[1] - d_p[1]];
                for k in 0..2 {
                    d_dx[k] += smooth(b) * (a[k] + shift[k] * mass[0]);
                    d_drow[k] += diff(b) * (a[2 + k] + shift[k] * mass[1]);
                }
                valid += smooth(b) * mass[1];
            }
            let (hxx, hyy, hxy) = (d_dx[0], -d_drow[1], 0.5 * (-d_drow[0] + d_dx[1]));
            let mean = 0.5 * (hxx + hyy);
            let radius = (0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy).sqrt();
            let (k_u, k_v) = (mean - radius, mean + radius);
            let noise_floor = 1e-6 * (1.0 + d_p[0] * d_p[0] + d_p[1] * d_p[1]);
            let got = curvature.at(x, y);
            for (got, want) in [(got[1], k_u), (got[2], k_v)] {
                let tolerance = 1e-4 * want.abs() + 2.0 * noise_floor + 2e-6;
                worst = worst.max((got - want).abs() - tolerance);
            }
            worst = worst.max((got[3] - valid.clamp(0.0, 1.0)).abs() - 2e-5);
        }
    }
    (worst, differentiated)
}
