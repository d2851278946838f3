//! `Renderer::probe_pixel`: the one-pixel readback of every target gives, exactly, the
//! values the whole-image readback of `--dump` (`render` with `read_buffers`) has at that
//! pixel, in each layout and estimator (which targets a frame writes differs), on the
//! surface, at its silhouette and on the background.

use crate::common;

use gbshade::params::{Estimator, PassLayout, RenderParams, Technique};
use gbshade::{scene, RenderOutput, RunOptions};

/// The whole-image value of `target` at (x, y), as --dump writes it.
fn dumped(out: &RenderOutput, target: &str, x: u32, y: u32) -> Option<Vec<f32>> {
    let w = out.buffer_width as usize;
    let at = |buffer: &Option<Vec<f32>>, channels: usize| {
        buffer.as_ref().map(|b| b[(y as usize * w + x as usize) * channels..][..channels].to_vec())
    };
    match target {
        "normal_depth" => at(&out.normal_depth, 4),
        "enhanced" => at(&out.enhanced, 4),
        "blurred" => at(&out.blurred, 4),
        "curvature" => at(&out.curvature, 4),
        "direction" => at(&out.direction, 4),
        "mesh_curvature" => at(&out.mesh_curvature, 1),
        "color_linear" => at(&out.color_linear, 4),
        "color" => Some(out.color[(y as usize * w + x as usize) * 4..][..4].iter().map(|&c| c as f32).collect()),
        other => panic!("unknown target {other}"),
    }
}

#[test]
fn a_probe_reads_what_the_full_readback_has_at_that_pixel() {
    let mut renderer = common::renderer();
    let mesh = renderer.upload(&scene::load_model("builtin:torus").unwrap()).unwrap();
    let base = RenderParams { width: 96, height: 72, ..Default::default() };
    let mut staged = base.clone();
    staged.passes = PassLayout::Staged;
    staged.enhancement.estimator = Estimator::Hessian;
    let mut mesh_estimator = base.clone();
    mesh_estimator.enhancement.estimator = Estimator::Mesh;
    let mut none = base.clone();
    none.technique = Technique::None;
    // Every target a frame with the enhancement, the curvature and the mesh's curvature writes.
    const EVERY: &[&str] =
        &["normal_depth", "enhanced", "blurred", "curvature", "direction", "mesh_curvature", "color_linear", "color"];
    let expected_targets: [(&RenderParams, &[&str]); 4] = [
        (&base, EVERY),
        (&staged, &["normal_depth", "enhanced", "blurred", "curvature", "direction", "color_linear", "color"]),
        (&mesh_estimator, EVERY),
        (&none, &["normal_depth", "color_linear", "color"]),
    ];
    let mut checked_surface = 0;
    let all = RunOptions { read_buffers: true, ..Default::default() };
    for (params, targets) in expected_targets {
        // The centre row from the background, over the silhouette, onto the surface; each
        // probe after a frame of another view, so no target still holds this one's values.
        let mut other = params.clone();
        other.camera.yaw += 40.0;
        let probes: Vec<_> = [0, 10, 20, 30, 48, 95]
            .into_iter()
            .map(|x| {
                renderer.render(&mesh, &other, &all).unwrap();
                renderer.probe_pixel(&mesh, params, x, 36).unwrap()
            })
            .collect();
        let full = renderer.render(&mesh, params, &all).unwrap();
        for probe in probes {
            let (x, y) = probe.pixel;
            let names: Vec<&str> = probe.values.iter().map(|v| v.target).collect();
            assert_eq!(names, targets, "{:?}", params.passes);
            for v in &probe.values {
                let want = dumped(&full, v.target, x, y).unwrap_or_else(|| panic!("{} not dumped", v.target));
                // Exact: the same frame, the same floats, bit for bit.
                let bits = |c: &[f32]| c.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&v.channels), bits(&want), "{} at ({x}, {y}) in {:?}", v.target, params.passes);
            }
            checked_surface += (probe.get("normal_depth").unwrap()[3] > 0.0) as u32;
        }
    }
    assert!(checked_surface >= 8, "the row crosses the surface: {checked_surface}");
    let outside = renderer.probe_pixel(&mesh, &base, 96, 0).unwrap_err().to_string();
    assert!(outside.contains("outside the 96x72 buffers"), "{outside}");
    common::finish(renderer);
}

#[test]
fn a_probe_under_supersampling_reads_the_passes_resolution() {
    let mut renderer = common::renderer();
    let mesh = renderer.upload(&scene::load_model("builtin:sphere").unwrap()).unwrap();
    let params = RenderParams { width: 40, height: 30, supersample: 2, ..Default::default() };
    let full = renderer.render(&mesh, &params, &RunOptions { read_buffers: true, ..Default::default() }).unwrap();
    assert_eq!((full.buffer_width, full.buffer_height), (80, 60));
    let probe = renderer.probe_pixel(&mesh, &params, 41, 29).unwrap();
    assert_eq!(probe.get("curvature").map(<[f32]>::to_vec), dumped(&full, "curvature", 41, 29));
    assert_eq!(probe.get("normal_depth").map(<[f32]>::to_vec), dumped(&full, "normal_depth", 41, 29));
    common::finish(renderer);
}
