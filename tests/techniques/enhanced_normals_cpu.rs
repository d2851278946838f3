//! The enhanced normals n' (SPEC section 3, eq. 5 and 6) against a CPU reference computed
//! from the read-back G-buffer: a noisy sphere in front of a plane, orthographic, smooth
//! and sharpen, with the depth-aware blur on and off.
//!
//! The reference is what SPEC section 3 says the blur is: the 2D Gaussian of scale sigma
//! over the (2 r + 1)^2 square, r = ceil(3 sigma), as a normalized convolution over the
//! taps that count: covered, and (depth-aware) on the centre's surface,
//!   n_s(p) = sum_t g(t - p) m(p, t) n_t / sum_t g(t - p) m(p, t),
//!   m(p, t) = covered(t) and |z_t - z_p| <= tau z_p.
//!
//! The GPU computes it separably, and the separable masks are not the 2D mask: the
//! horizontal pass tests each tap t against its row's pixel q = (p.x, t.y), and the
//! vertical pass tests q against p, so the GPU's mask is
//!   m_gpu(p, t) = m(p, q) and m(q, t),
//! which drops a tap on p's surface when q is not on it (at a silhouette seen from the
//! side) and keeps a tap off p's surface when it is within tau of q, which is within tau
//! of p (a chain across a steep slope). Without the depth-aware weight the masks differ
//! only where q is background while t is not, which a sphere over an axis-aligned plane
//! has nowhere. So the tolerance has two parts, per pixel:
//!
//! - the float32 error of the GPU's sums, `float_tolerance` (below);
//! - where the masks differ, the bound the difference implies. With A the taps in both
//!   masks (it holds the centre, so W_A >= 1), B the 2D mask's extra taps and C the GPU's,
//!   n_2d - n_A = W_B / W_2d (n_B - n_A) and n_gpu - n_A = W_C / W_gpu (n_C - n_A), so
//!   |n_2d - n_gpu| <= W_B / W_2d max_B |n_t - n_A| + W_C / W_gpu max_C |n_t - n_A|.
//!   Then |normalize(a) - normalize(b)| <= 2 |a - b| / |a|, with a = n_s (smooth) or
//!   n + lambda_n (n - n_s) (sharpen, where the difference is lambda_n times as large).
//!
//! Besides, every pixel must match the separable masks' result (the same sums with
//! m_gpu) within the float32 tolerance alone. The test reports both sets of pixels and the
//! worst error on each: measured, the separable result is up to 0.025 (smooth) and 0.037
//! (sharpen) from the 2D one on the pixels near the sphere's silhouette, within the bound.

use crate::common;

use gbshade::params::NormalMode;
use gbshade::scene::{builtin, Mesh};
use gbshade::RenderOutput;
use glam::{DVec3, Mat4, Vec3};

const SIZE: u32 = 224;
const SIGMA: f32 = 1.5;
const LAMBDA_N: f32 = 1.5;

/// The float32 error of the GPU's n_s and n': each pass sums up to 2 r + 1 = 11 terms
/// w (n_t - n_c), |n_t - n_c| <= 2, w <= 1, relative rounding 6e-8 per addition: at most
/// 11 * 11 * 2 * 6e-8 = 1.5e-5 before dividing by the weight (>= 1, the centre tap), so
/// 2e-5 on n_s with normalize's few ulp; sharpening multiplies the n_s error by lambda_n
/// (and adds n's own ulp): 2e-5 (1 + lambda_n).
fn float_tolerance(mode: NormalMode) -> f64 {
    match mode {
        NormalMode::Sharpen => 2e-5 * (1.0 + LAMBDA_N as f64),
        _ => 2e-5,
    }
}

/// The unit sphere with its vertex normals tilted by noise, and a plane 1.5 behind it.
fn noisy_sphere_before_a_plane() -> Mesh {
    let mut mesh = builtin::sphere(1.0, 256, 128);
    for (i, n) in mesh.normals.iter_mut().enumerate() {
        let i = i as u32;
        let noise = Vec3::new(common::hash_noise(i, 1), common::hash_noise(i, 2), common::hash_noise(i, 3));
        *n = (*n + noise * 0.05).normalize();
    }
    mesh.append_transformed(&builtin::plane(1.3, 8), Mat4::from_translation(Vec3::new(0.0, 0.0, -1.5)));
    mesh
}

struct Reference {
    /// The 2D normalized convolution's n' (SPEC section 3).
    normal: DVec3,
    /// The same with the separable passes' mask m_gpu: what the GPU should compute.
    separable: DVec3,
    /// How far the separable result may be from it because the masks differ (0 where not).
    mask_bound: f64,
}

fn reference(out: &RenderOutput, i: u32, j: u32, depth_aware: bool, threshold: f32, mode: NormalMode) -> Reference {
    let (n_c, z) = common::gbuffer_at(out, i, j);
    let (w, h) = (out.width as i32, out.height as i32);
    let texel = |x: i32, y: i32| -> Option<(Vec3, f32)> {
        if x < 0 || y < 0 || x >= w || y >= h {
            return None;
        }
        let (n, d) = common::gbuffer_at(out, x as u32, y as u32);
        (d > 0.0).then_some((n, d))
    };
    // The shader's same_surface, in float32 as the shader evaluates it.
    let same = |t: f32, z: f32| !depth_aware || (t - z).abs() <= threshold * z;
    let radius = (3.0 * SIGMA).ceil() as i32;
    let g = |a: i32| (-0.5 * (a * a) as f64 / (SIGMA as f64 * SIGMA as f64)).exp();
    let (p_x, p_y) = (i as i32, j as i32);
    // Per tap: weight, normal, in the 2D mask, in the separable mask.
    let mut taps = Vec::new();
    for b in -radius..=radius {
        let row = texel(p_x, p_y + b);
        for a in -radius..=radius {
            let Some((n_t, z_t)) = texel(p_x + a, p_y + b) else { continue };
            let in_2d = same(z_t, z);
            let in_gpu = row.is_some_and(|(_, z_q)| same(z_q, z) && same(z_t, z_q));
            taps.push((g(a) * g(b), n_t.as_dvec3(), in_2d, in_gpu));
        }
    }
    let mean = |pick: &dyn Fn(bool, bool) -> bool| {
        let (mut sum, mut weight) = (DVec3::ZERO, 0.0);
        for &(w, n, m2, mg) in &taps {
            if pick(m2, mg) {
                sum += w * n;
                weight += w;
            }
        }
        (sum / weight.max(f64::MIN_POSITIVE), weight)
    };
    let (n_2d, w_2d) = mean(&|m2, _| m2);
    let (n_gpu_mask, w_gpu) = mean(&|_, mg| mg);
    let (n_both, _) = mean(&|m2, mg| m2 && mg);
    let (mut extra_2d, mut extra_gpu, mut far_2d, mut far_gpu) = (0.0, 0.0, 0.0f64, 0.0f64);
    for &(w, n, m2, mg) in &taps {
        if m2 && !mg {
            extra_2d += w;
            far_2d = far_2d.max((n - n_both).length());
        } else if mg && !m2 {
            extra_gpu += w;
            far_gpu = far_gpu.max((n - n_both).length());
        }
    }
    let blur_bound = extra_2d / w_2d * far_2d + extra_gpu / w_gpu * far_gpu;
    let n = n_c.as_dvec3();
    let enhance = |n_s: DVec3| match mode {
        NormalMode::Smooth => n_s,
        NormalMode::Sharpen => n + LAMBDA_N as f64 * (n - n_s),
        NormalMode::None => n,
    };
    let bound = if mode == NormalMode::Sharpen { LAMBDA_N as f64 * blur_bound } else { blur_bound };
    let unnormalized = enhance(n_2d);
    Reference {
        normal: unnormalized.normalize(),
        separable: enhance(n_gpu_mask).normalize(),
        mask_bound: 2.0 * bound / unnormalized.length(),
    }
}

#[test]
fn enhanced_normals_match_the_cpu_masked_gaussian_and_unsharp_mask() {
    let mut renderer = common::renderer();
    let mesh = noisy_sphere_before_a_plane();
    for depth_aware in [true, false] {
        for mode in [NormalMode::Smooth, NormalMode::Sharpen] {
            let mut params = common::ortho_params(SIZE, SIZE);
            params.enhancement.normal_mode = mode;
            params.enhancement.sigma = SIGMA;
            params.enhancement.sharpen = LAMBDA_N;
            params.enhancement.depth_aware_blur = depth_aware;
            let out = common::render(&mut renderer, &mesh, &params);
            assert!(out.plan.enhance, "the enhancement passes ran");
            let enhanced = out.enhanced.as_ref().unwrap();
            let threshold = params.enhancement.depth_threshold;
            let tolerance = float_tolerance(mode);
            let (mut agree, mut differ) = (0, 0);
            let (mut worst_agree, mut worst_differ_excess, mut largest_bound) = (0.0f64, f64::NEG_INFINITY, 0.0f64);
            // How far n' moved from n where the masks agree: the test sees the blur.
            let mut moved = 0.0f64;
            let (mut worst_separable, mut worst_differ) = (0.0f64, 0.0f64);
            let (mut failures, mut worst_failure) = (0, (0.0f64, String::new()));
            for j in 0..SIZE {
                for i in 0..SIZE {
                    let (n, z) = common::gbuffer_at(&out, i, j);
                    let px = 4 * (j * SIZE + i) as usize;
                    let got = DVec3::new(enhanced[px] as f64, enhanced[px + 1] as f64, enhanced[px + 2] as f64);
                    if z <= 0.0 {
                        assert_eq!(&enhanced[px..px + 4], &[0.0; 4], "background stays (0, 0, 0, 0) at ({i}, {j})");
                        continue;
                    }
                    assert_eq!(enhanced[px + 3], z, "n' carries the depth at ({i}, {j})");
                    let r = reference(&out, i, j, depth_aware, threshold, mode);
                    let error = (got - r.normal).length();
                    // And, to float precision, the separable masks' result, everywhere.
                    let separable_error = (got - r.separable).length();
                    let excess = (error - r.mask_bound - tolerance).max(separable_error - tolerance);
                    if excess > 0.0 {
                        failures += 1;
                        if excess > worst_failure.0 {
                            let message = format!(
                                "pixel ({i}, {j}): n' = {got}, CPU 2D {} (error {error:.2e}, mask bound {:.2e}), CPU \
                                 separable {} (error {separable_error:.2e}), float tolerance {tolerance:.0e}",
                                r.normal, r.mask_bound, r.separable
                            );
                            worst_failure = (excess, message);
                        }
                    }
                    worst_separable = worst_separable.max(separable_error);
                    if r.mask_bound == 0.0 {
                        agree += 1;
                        worst_agree = worst_agree.max(error);
                        moved = moved.max((r.normal - n.as_dvec3()).length());
                    } else {
                        differ += 1;
                        worst_differ_excess = worst_differ_excess.max(error - r.mask_bound);
                        worst_differ = worst_differ.max(error);
                        largest_bound = largest_bound.max(r.mask_bound);
                    }
                }
            }
            assert!(
                failures == 0,
                "depth-aware {depth_aware}, {mode:?}: {failures} pixels off the CPU references; the worst, {}",
                worst_failure.1
            );
            assert!(moved > 0.05, "n' moves from n by at most {moved}: the comparison would not see the blur");
            if !depth_aware {
                assert_eq!(differ, 0, "without the depth test the separable and 2D masks agree everywhere here");
            }
            eprintln!(
                "depth-aware {depth_aware}, {mode:?}: {agree} pixels with equal masks, worst error {worst_agree:.2e} \
                 (tolerance {tolerance:.0e}); {differ} with different masks, where the separable result is up to {worst_differ:.3} from the 2D one \
                 (bound up to {largest_bound:.3}, worst error - bound {worst_differ_excess:.2e}); separable model \
                 worst {worst_separable:.2e}; n' moves up to {moved:.3} from n"
            );
            // The plane covers about 120 x 120 pixels, the sphere a disc of radius 46 inside it.
            assert!(agree > 10_000, "only {agree} pixels where the masks agree");
        }
    }
    common::finish(renderer);
}
