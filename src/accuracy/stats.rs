//! Error statistics of one render against its truth.
//!
//! Pixels compared: covered in both the truth and the render (depth > 0). Interior pixels
//! are those at least `margin` pixels from the silhouette (truth.rs's distance). The
//! estimate per view unit is the curvature buffer's value per pixel divided by the pixel
//! size at the rendered depth (`Camera::pixel_size`).
//!
//! - Relative error of k1 + k2: |k_u + k_v - (k1 + k2)| / |k1 + k2| on pixels where
//!   |k1 + k2| >= the scene's threshold (planar and inflection pixels have no relative error).
//! - Sign right: sign(k_u + k_v) = sign(k1 + k2), on the same pixels.
//! - Principal curvatures (where compared): max(|k_u - k1|, |k_v - k2|) / max(|k1|, |k2|),
//!   scaled by the larger so a flat direction (a cylinder's axis) does not divide by zero.
//! - "Own": against the quantity the estimator measures (the depth Hessian for the depth-
//!   slope estimators under an orthographic camera), with the same definitions.

use super::truth::Truth;
use serde::Serialize;

/// What an estimator's (k_u, k_v) are, beyond k_u + k_v estimating a curvature sum.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Measures {
    /// Eigenvalues of the Hessian of the depth slope D = -n_xy / n_z: under an
    /// orthographic camera, of the view-space height field z(x, y) (not the surface's
    /// principal curvatures; SPEC section 2).
    DepthHessian,
    /// k_u + k_v is k1 + k2 (the individual values are not principal curvatures).
    Sum,
    /// k_u and k_v are the principal curvatures k1 <= k2.
    Principal,
}

/// Median and 95th percentile of relative errors.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct ErrorStats {
    /// Pixels counted.
    pub count: usize,
    /// Median relative error.
    pub median: f64,
    /// 95th-percentile relative error.
    pub p95: f64,
}

/// The statistics of one bin (of n_z, distance to the silhouette, ...).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Bin {
    /// Lower edge (inclusive).
    pub lo: f64,
    /// Upper edge (exclusive).
    pub hi: f64,
    /// Relative error of k1 + k2 of the pixels in the bin.
    pub error: ErrorStats,
    /// Fraction of them with the right sign (NaN when empty).
    pub sign_right: f64,
    /// Pixels in the bin whose curvature buffer holds a NaN or infinity.
    pub non_finite: usize,
    /// Median edge weight w over every covered pixel in the bin (NaN when empty).
    pub w_median: f64,
}

/// The statistics of one render.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Evaluation {
    /// Relative error of k1 + k2 over interior pixels.
    pub sum: ErrorStats,
    /// Fraction of interior pixels with the right sign.
    pub sign_right: f64,
    /// Relative error of the principal curvatures over interior pixels (estimators that
    /// give them).
    pub principal: Option<ErrorStats>,
    /// Relative error of k_u + k_v against the estimator's own quantity (the depth
    /// Hessian's trace for the depth-slope estimators, orthographic only), interior.
    pub own_sum: Option<ErrorStats>,
    /// Relative error of (k_u, k_v) against the own quantity's eigenvalues, interior.
    pub own_principal: Option<ErrorStats>,
    /// Fraction of interior pixels whose sign agrees with the own quantity's.
    pub own_sign_right: Option<f64>,
    /// Interior pixels (covered in both, at least `margin` px from the silhouette).
    pub interior: usize,
    /// Covered pixels (both) whose curvature buffer holds a NaN or infinity.
    pub non_finite: usize,
    /// Pixels covered in the render but not in the truth, or the reverse, away from the
    /// truth's silhouette by more than 1.5 px (a mis-registered camera shows here).
    pub coverage_mismatch: usize,
    /// Binned against the view-space normal's n_z (every covered pixel).
    pub by_nz: Vec<Bin>,
    /// Binned against the distance to the silhouette in pixels (every covered pixel).
    pub by_distance: Vec<Bin>,
}

/// Bin edges of n_z.
pub const NZ_EDGES: [f64; 9] = [-1.0, 0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0001];
/// Bin edges of the distance to the silhouette, pixels.
pub const DISTANCE_EDGES: [f64; 11] = [0.0, 1.5, 2.5, 3.5, 4.5, 6.5, 8.5, 12.5, 16.5, 32.5, f64::INFINITY];

/// What a render gave, per pixel, for the comparison.
pub struct Estimate<'a> {
    /// RGBA32F (k, k_u, k_v, w) per pixel; k_u, k_v per pixel.
    pub curvature: &'a [f32],
    /// RGBA32F (n, linear depth; 0 = background).
    pub normal_depth: &'a [f32],
    /// The pixel size in view units at a linear depth.
    pub pixel_size: &'a dyn Fn(f32) -> f32,
    /// What (k_u, k_v) are.
    pub measures: Measures,
}

/// Median and 95th percentile (nearest rank) of `values`, which it sorts.
pub fn error_stats(values: &mut [f64]) -> ErrorStats {
    if values.is_empty() {
        return ErrorStats { count: 0, median: f64::NAN, p95: f64::NAN };
    }
    values.sort_by(f64::total_cmp);
    let rank = |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    ErrorStats { count: values.len(), median: rank(0.5), p95: rank(0.95) }
}

fn relative(estimate: f64, truth: f64) -> f64 {
    (estimate - truth).abs() / truth.abs()
}

fn principal_error(est: [f64; 2], truth: [f64; 2]) -> f64 {
    let scale = truth[0].abs().max(truth[1].abs());
    (est[0] - truth[0]).abs().max((est[1] - truth[1]).abs()) / scale
}

fn fraction(right: usize, of: usize) -> f64 {
    if of == 0 {
        f64::NAN
    } else {
        right as f64 / of as f64
    }
}

/// One compared pixel.
struct Pixel {
    nz: f64,
    distance: f64,
    w: f64,
    finite: bool,
    /// Relative error and sign, where |k1 + k2| is above the threshold.
    sum: Option<(f64, bool)>,
}

fn bins(pixels: &[Pixel], edges: &[f64], key: impl Fn(&Pixel) -> f64) -> Vec<Bin> {
    edges
        .windows(2)
        .map(|e| {
            let inside: Vec<&Pixel> = pixels.iter().filter(|p| (e[0]..e[1]).contains(&key(p))).collect();
            let mut errors: Vec<f64> = inside.iter().filter_map(|p| p.sum.map(|s| s.0)).collect();
            let right = inside.iter().filter(|p| matches!(p.sum, Some((_, true)))).count();
            let mut w: Vec<f64> = inside.iter().map(|p| p.w).collect();
            let w_median = error_stats(&mut w).median;
            Bin {
                lo: e[0],
                hi: e[1],
                sign_right: fraction(right, errors.len()),
                error: error_stats(&mut errors),
                non_finite: inside.iter().filter(|p| !p.finite).count(),
                w_median,
            }
        })
        .collect()
}

/// Compares `estimate` with `truth`: interior pixels are `margin` px or more from the
/// silhouette; `threshold` is the |k1 + k2| (per view unit) below which a pixel's sign
/// and relative error are not counted.
pub fn evaluate(truth: &Truth, estimate: &Estimate, margin: f64, threshold: f64) -> Evaluation {
    let n = (truth.width * truth.height) as usize;
    let mut pixels = Vec::new();
    let (mut sum_errors, mut principal, mut own_sum, mut own_principal) = (vec![], vec![], vec![], vec![]);
    let (mut sign_right, mut signed, mut own_right, mut own_signed) = (0, 0, 0, 0);
    let (mut interior, mut non_finite, mut coverage_mismatch) = (0, 0, 0);
    for i in 0..n {
        let depth = estimate.normal_depth[4 * i + 3];
        let rendered = depth > 0.0;
        if rendered != truth.covered[i] {
            // Within 1.5 px of the silhouette a pixel centre can fall either side of the
            // tessellated rim; farther in, a mismatch means a misplaced camera.
            let near_rim = truth.distance[i] <= 1.5
                || !truth.covered[i] && {
                    let (x, y) = (i as u32 % truth.width, i as u32 / truth.width);
                    neighbour_covered(truth, x, y)
                };
            if !near_rim {
                coverage_mismatch += 1;
            }
            continue;
        }
        if !rendered {
            continue;
        }
        let c = &estimate.curvature[4 * i..4 * i + 4];
        let finite = c.iter().all(|v| v.is_finite());
        let s = (estimate.pixel_size)(depth) as f64;
        let (ku, kv, w) = (c[1] as f64 / s, c[2] as f64 / s, c[3] as f64);
        let truth_sum = truth.sum(i) as f64;
        let is_interior = truth.distance[i] as f64 >= margin;
        let mut sum = None;
        if truth_sum.abs() >= threshold {
            let est = if finite { ku + kv } else { f64::NAN };
            // A NaN estimate counts as the largest error and the wrong sign.
            let err = if est.is_finite() { relative(est, truth_sum) } else { f64::INFINITY };
            let right = est.is_finite() && est.signum() == truth_sum.signum();
            sum = Some((err, right));
            if is_interior {
                sum_errors.push(err);
                signed += 1;
                sign_right += right as usize;
            }
        }
        if !finite {
            non_finite += 1;
        }
        if is_interior {
            interior += 1;
            let t = [truth.k1[i] as f64, truth.k2[i] as f64];
            let dh = truth.depth_hessian[i].map(|v| v as f64);
            let e = |v: f64| if v.is_finite() { v } else { f64::INFINITY };
            match estimate.measures {
                Measures::Principal => {
                    principal.push(e(principal_error([ku, kv], t)));
                    own_principal.push(e(principal_error([ku, kv], t)));
                }
                Measures::DepthHessian if dh[0].is_finite() => {
                    own_principal.push(e(principal_error([ku, kv], dh)));
                    let dh_sum = dh[0] + dh[1];
                    if dh_sum.abs() >= threshold {
                        own_sum.push(e(relative(ku + kv, dh_sum)));
                        own_signed += 1;
                        own_right += ((ku + kv).signum() == dh_sum.signum()) as usize;
                    }
                }
                _ => {}
            }
        }
        pixels.push(Pixel { nz: truth.nz[i] as f64, distance: truth.distance[i] as f64, w, finite, sum });
    }
    let own = match estimate.measures {
        Measures::Sum | Measures::Principal => None,
        Measures::DepthHessian => (!own_principal.is_empty()).then_some(()),
    };
    let sum_stats = error_stats(&mut sum_errors);
    Evaluation {
        own_sum: match estimate.measures {
            Measures::Sum | Measures::Principal => Some(sum_stats),
            Measures::DepthHessian => own.map(|_| error_stats(&mut own_sum)),
        },
        own_principal: match estimate.measures {
            Measures::Sum => None,
            _ => (!own_principal.is_empty()).then(|| error_stats(&mut own_principal)),
        },
        own_sign_right: match estimate.measures {
            Measures::Sum | Measures::Principal => Some(fraction(sign_right, signed)),
            Measures::DepthHessian => own.map(|_| fraction(own_right, own_signed)),
        },
        sum: sum_stats,
        sign_right: fraction(sign_right, signed),
        principal: (!principal.is_empty()).then(|| error_stats(&mut principal)),
        interior,
        non_finite,
        coverage_mismatch,
        by_nz: bins(&pixels, &NZ_EDGES, |p| p.nz),
        by_distance: bins(&pixels, &DISTANCE_EDGES, |p| p.distance),
    }
}

fn neighbour_covered(truth: &Truth, x: u32, y: u32) -> bool {
    let (w, h) = (truth.width as i64, truth.height as i64);
    (-1..=1i64).any(|dy| {
        (-1..=1i64).any(|dx| {
            let (xx, yy) = (x as i64 + dx, y as i64 + dy);
            xx >= 0 && yy >= 0 && xx < w && yy < h && truth.covered[(yy * w + xx) as usize]
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_nearest_rank() {
        let mut v: Vec<f64> = (1..=100).rev().map(|i| i as f64).collect();
        let s = error_stats(&mut v);
        assert_eq!((s.count, s.median, s.p95), (100, 50.0, 95.0));
        let mut one = vec![3.0];
        assert_eq!(error_stats(&mut one).p95, 3.0);
        assert!(error_stats(&mut []).median.is_nan());
    }

    /// A 20 x 10 synthetic truth: every pixel covered except the first column, k1 + k2 =
    /// -2 on the left half and +1 on the right, n_z falling from 1 to 0 across the image.
    fn synthetic() -> Truth {
        let (w, h) = (20u32, 10u32);
        let n = (w * h) as usize;
        let mut t = Truth {
            width: w,
            height: h,
            covered: (0..n).map(|i| i % w as usize != 0).collect(),
            nz: (0..n).map(|i| 1.0 - ((i % w as usize) as f32 + 0.5) / w as f32).collect(),
            depth: vec![5.0; n],
            k1: (0..n).map(|i| if (i % w as usize) < 10 { -1.0 } else { 0.5 }).collect(),
            k2: (0..n).map(|i| if (i % w as usize) < 10 { -1.0 } else { 0.5 }).collect(),
            depth_hessian: vec![[-1.0, -0.5]; n],
            distance: vec![],
        };
        t.distance = super::super::truth::distance_to_uncovered(&t.covered, w, h);
        t
    }

    #[test]
    fn errors_signs_and_bins_of_a_synthetic_estimate() {
        let truth = synthetic();
        let n = (truth.width * truth.height) as usize;
        let pixel = 0.5f32;
        let normal_depth: Vec<f32> =
            (0..n).flat_map(|i| [0.0, 0.0, 1.0, if truth.covered[i] { 5.0 } else { 0.0 }]).collect();
        // Estimate per pixel = truth * pixel size * (1 + 10 %) on every pixel, but the
        // wrong sign in column 15 and a NaN at one pixel of column 5.
        let mut curvature = vec![0.0f32; 4 * n];
        for i in 0..n {
            let x = i % truth.width as usize;
            let mut f = 1.1 * pixel;
            if x == 15 {
                f = -f;
            }
            curvature[4 * i + 1] = truth.k1[i] * f;
            curvature[4 * i + 2] = truth.k2[i] * f;
            curvature[4 * i + 3] = 1.0;
            if i == 4 * truth.width as usize + 5 {
                curvature[4 * i + 1] = f32::NAN;
            }
        }
        let size = |_: f32| pixel;
        let est = Estimate {
            curvature: &curvature,
            normal_depth: &normal_depth,
            pixel_size: &size,
            measures: Measures::Principal,
        };
        let e = evaluate(&truth, &est, 2.0, 0.1);
        // Interior: distance >= 2: columns 2..=18, rows 1..=8 -> 17 x 8.
        assert_eq!(e.interior, 136);
        assert_eq!(e.non_finite, 1);
        assert_eq!(e.coverage_mismatch, 0);
        // Column 15 (8 pixels) has the wrong sign, and the NaN pixel too.
        assert!((e.sign_right - (136.0 - 9.0) / 136.0).abs() < 1e-12, "{}", e.sign_right);
        assert!((e.sum.median - 0.1).abs() < 1e-5, "{:?}", e.sum);
        // The p95 pixel is one of the 9 bad ones (2.1 relative error or infinite).
        assert!(e.sum.p95 > 2.0);
        let p = e.principal.unwrap();
        assert!((p.median - 0.1).abs() < 1e-5);
        // n_z bins: column x has n_z = 1 - (x + 0.5) / 20; the bin [0.9, 1] holds column 1.
        let top = e.by_nz.iter().find(|b| b.lo == 0.9).unwrap();
        assert_eq!(top.error.count, 10);
        let first_distance = &e.by_distance[0];
        assert!(first_distance.error.count > 0 && first_distance.w_median == 1.0);
        assert_eq!(e.by_distance.iter().map(|b| b.non_finite).sum::<usize>(), 1);
    }

    #[test]
    fn below_threshold_and_uncovered_pixels_are_not_counted_and_mismatch_is_seen() {
        let mut truth = synthetic();
        let n = (truth.width * truth.height) as usize;
        for v in truth.k1.iter_mut().chain(truth.k2.iter_mut()) {
            *v *= 0.01; // |k1 + k2| <= 0.02, under the threshold 0.1
        }
        // The render covers column 0 too, and misses the pixel (10, 5) deep inside.
        let normal_depth: Vec<f32> =
            (0..n).flat_map(|i| [0.0, 0.0, 1.0, if i == 5 * truth.width as usize + 10 { 0.0 } else { 5.0 }]).collect();
        let curvature = vec![0.0f32; 4 * n];
        let size = |_: f32| 1.0;
        let est =
            Estimate { curvature: &curvature, normal_depth: &normal_depth, pixel_size: &size, measures: Measures::Sum };
        let e = evaluate(&truth, &est, 2.0, 0.1);
        assert_eq!(e.sum.count, 0);
        assert!(e.sign_right.is_nan());
        assert_eq!(e.coverage_mismatch, 1, "column 0 lies on the rim; (10, 5) does not");
    }

    #[test]
    fn depth_hessian_estimators_are_also_compared_with_their_own_quantity() {
        let truth = synthetic();
        let n = (truth.width * truth.height) as usize;
        let normal_depth: Vec<f32> =
            (0..n).flat_map(|i| [0.0, 0.0, 1.0, if truth.covered[i] { 5.0 } else { 0.0 }]).collect();
        // Exactly the depth Hessian (-1, -0.5), per pixel of size 1.
        let curvature: Vec<f32> = (0..n).flat_map(|_| [0.0, -1.0, -0.5, 1.0]).collect();
        let size = |_: f32| 1.0;
        let est = Estimate {
            curvature: &curvature,
            normal_depth: &normal_depth,
            pixel_size: &size,
            measures: Measures::DepthHessian,
        };
        let e = evaluate(&truth, &est, 2.0, 0.1);
        let own = e.own_sum.unwrap();
        assert!(own.median < 1e-9 && own.p95 < 1e-9);
        assert!(e.own_principal.unwrap().p95 < 1e-9);
        assert_eq!(e.own_sign_right, Some(1.0));
        // Against k1 + k2 (-2 left, +1 right) the same estimate (-1.5) is 25 % off on the
        // left and the wrong sign on the right.
        assert!(e.sign_right > 0.4 && e.sign_right < 0.6);
    }
}
