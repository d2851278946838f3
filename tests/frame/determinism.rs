//! The same render twice, in one renderer and in a fresh one, gives identical bytes.

use crate::common;

use gbshade::params::RenderParams;
use gbshade::scene;

#[test]
fn same_render_gives_identical_bytes() {
    let mesh = scene::load_model("builtin:relief").unwrap();
    let params = RenderParams { width: 320, height: 240, ..Default::default() };
    let mut first = common::renderer();
    let a = common::render(&mut first, &mesh, &params);
    let b = common::render(&mut first, &mesh, &params);
    common::finish(first);
    let mut second = common::fresh_renderer();
    let c = common::render(&mut second, &mesh, &params);
    common::finish(second);
    assert!(a.color == b.color && a.color == c.color, "colour differs between identical renders");
    assert!(
        a.normal_depth == b.normal_depth && a.normal_depth == c.normal_depth,
        "G-buffer differs between identical renders"
    );
    // Not trivially equal: the model covers a good part of the image.
    let covered = a.normal_depth.as_ref().unwrap().chunks_exact(4).filter(|g| g[3] > 0.0).count();
    assert!(covered > 320 * 240 / 4, "{covered} covered pixels");
}
