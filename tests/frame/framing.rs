//! `--framing tight`: the model's covered pixels reach the image's edges along the limiting
//! axis, within a pixel, for both projections, where the sphere's framing leaves a margin.

use crate::common;

use gbshade::params::RenderParams;
use gbshade::scene::{builtin, CameraParams, Framing, Mesh, Projection};

/// The covered pixels' first and last column and row.
fn covered_box(out: &gbshade::RenderOutput) -> ([u32; 2], [u32; 2]) {
    let g = out.normal_depth.as_ref().expect("G-buffer read back");
    let (mut lo, mut hi) = ([u32::MAX; 2], [0u32; 2]);
    for j in 0..out.height {
        for i in 0..out.width {
            if g[4 * (j * out.width + i) as usize + 3] > 0.0 {
                lo = [lo[0].min(i), lo[1].min(j)];
                hi = [hi[0].max(i), hi[1].max(j)];
            }
        }
    }
    assert!(lo[0] <= hi[0], "nothing covered");
    (lo, hi)
}

/// A standing cylinder (its height limits a square image) and a torus seen from above
/// (its width limits a tall one), each from an oblique side, perspective and orthographic:
/// tight framing's covered box touches both edges of the limiting axis within a pixel; the
/// sphere's covers at least 3 pixels less of it. Catches the renderer framing the sphere
/// under --framing tight (a mesh's bounds without its points): those are the sphere's
/// renders, which miss an edge (the cylinder's 5..=45 of 48 in perspective; seen failing
/// with the points left out of Mesh::bounds); an overflow
/// past the edges, which a covered box cannot see, is scene/camera.rs's unit test's.
#[test]
fn tight_framing_reaches_the_edges_along_the_limiting_axis() {
    let mut renderer = common::renderer();
    let cases: [(&str, Mesh, (u32, u32), f32); 2] = [
        ("cylinder", builtin::cylinder(0.4, 1.6, 24), (48, 48), 15.0),
        ("torus", builtin::torus(1.0, 0.3, 32, 12), (40, 56), 50.0),
    ];
    for (name, mesh, (w, h), pitch) in cases {
        for projection in [Projection::Perspective, Projection::Ortho] {
            let params = |framing| RenderParams {
                width: w,
                height: h,
                camera: CameraParams { projection, yaw: 30.0, pitch, framing, ..Default::default() },
                ..Default::default()
            };
            let what = format!("{name} {projection:?} {w}x{h}");
            let (lo, hi) = covered_box(&common::render(&mut renderer, &mesh, &params(Framing::Tight)));
            let size = [w, h];
            // The limiting axis: the one the model fills the larger share of.
            let share = |k: usize| (hi[k] - lo[k] + 1) as f32 / size[k] as f32;
            let k = if share(0) >= share(1) { 0 } else { 1 };
            assert!(lo[k] <= 1 && hi[k] + 2 >= size[k], "{what}: axis {k} covers {}..={} of {}", lo[k], hi[k], size[k]);
            let (slo, shi) = covered_box(&common::render(&mut renderer, &mesh, &params(Framing::Sphere)));
            assert!(
                shi[k] - slo[k] + 3 < hi[k] - lo[k],
                "{what}: the sphere's framing covers {}..={} of {}, as much as tight framing",
                slo[k],
                shi[k],
                size[k]
            );
        }
    }
    common::finish(renderer);
}
