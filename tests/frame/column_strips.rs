//! The column-strip passes (blur_v+enhance and curvature_v: each invocation handles STRIP
//! rows of one column, glsl/include/compute.glsl) write every pixel of their outputs, at
//! image heights where the last strip is partial (not a multiple of STRIP = 8) and one
//! shorter than a strip. tests/frame/tiling.rs checks the values against the per-pixel sums; this
//! checks coverage directly, on a surface whose answer is known everywhere: a plane facing
//! the orthographic camera, zoomed to cover the whole image, gives n_s = n' = (0, 0, 1),
//! k = k_u = k_v = 0 and w > 0 at every pixel (w = 1 where the filter stays in the image).
//!
//! So that a pixel left unwritten cannot pass on what the image held, each size first
//! renders a sphere at the same size (curved normals, k != 0, background with w = 0
//! around it), whose values fail every check of the plane.
//!
//! Mutations this catches (each tried): a strip's last row left unwritten (`i < STRIP - 1`)
//! in blur_v+enhance or in curvature_v; the image's last row left unwritten.

use crate::common;

use gbshade::params::{Estimator, NormalMode, PassLayout, RenderParams, Technique};
use gbshade::scene::builtin;
use gbshade::RenderOutput;

/// Heights with a partial last strip (61 = 7 * 8 + 5, 130 = 16 * 8 + 2) and one shorter
/// than a strip (7); widths that cut the 64-invocation workgroups.
const SIZES: [(u32, u32); 3] = [(70, 61), (33, 130), (20, 7)];

fn params(width: u32, height: u32, zoom: f32) -> RenderParams {
    let mut p = common::estimator_params(width, height, 5);
    p.camera.zoom = zoom;
    p.technique = Technique::Gbs;
    p.enhancement.estimator = Estimator::Hessian;
    p.enhancement.normal_mode = NormalMode::Smooth;
    p.passes = PassLayout::Staged;
    p
}

/// Renders the sphere, then the plane, at `width` x `height`; returns the plane's frame.
fn plane_after_sphere(renderer: &mut gbshade::Renderer, width: u32, height: u32) -> RenderOutput {
    let _ = common::render(renderer, &builtin::sphere(1.0, 64, 32), &params(width, height, 1.0));
    let out = common::render(renderer, &builtin::plane(1.0, 4), &params(width, height, 8.0));
    let g = out.normal_depth.as_ref().unwrap();
    assert!(g.chunks_exact(4).all(|t| t[3] > 0.0 && t[2] == 1.0), "{width}x{height}: the plane covers the image");
    out
}

#[test]
fn blur_v_enhance_writes_every_row_of_every_strip() {
    let mut renderer = common::renderer();
    for (width, height) in SIZES {
        let out = plane_after_sphere(&mut renderer, width, height);
        for (name, image) in [("blurred", out.blurred.as_ref()), ("enhanced", out.enhanced.as_ref())] {
            let image = image.unwrap_or_else(|| panic!("{name} read back"));
            for (k, t) in image.chunks_exact(4).enumerate() {
                let (i, j) = (k as u32 % width, k as u32 / width);
                let depth = common::gbuffer_at(&out, i, j).1;
                let ok = t[0].abs() < 1e-6 && t[1].abs() < 1e-6 && (t[2] - 1.0).abs() < 1e-6 && t[3] == depth;
                assert!(ok, "{width}x{height}: {name} at ({i}, {j}) is {t:?}, not (0, 0, 1, {depth})");
            }
        }
    }
    common::finish(renderer);
}

#[test]
fn curvature_v_writes_every_row_of_every_strip() {
    let mut renderer = common::renderer();
    for (width, height) in SIZES {
        let out = plane_after_sphere(&mut renderer, width, height);
        let r = 5 / 2 + 1;
        for j in 0..height {
            for i in 0..width {
                let [k, k_u, k_v, w] = common::curvature_at(&out, i, j);
                assert!(
                    k == 0.0 && k_u == 0.0 && k_v == 0.0 && w > 0.0,
                    "{width}x{height}: curvature at ({i}, {j}) is {:?}",
                    [k, k_u, k_v, w]
                );
                let inside = i >= r && j >= r && i + r < width && j + r < height;
                assert!(!inside || w == 1.0, "{width}x{height}: w = {w} at ({i}, {j}), inside the image");
            }
        }
    }
    common::finish(renderer);
}
