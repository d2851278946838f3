//! Light warping (`--technique light-warping`, Vergne et al. 2009): the curvature of the
//! unenhanced normals, by the curvature passes of gbs.rs, turns each light in the plane
//! of the view and k_u's direction in the shading. Staged, the curvature passes store the
//! whole (k, k_u, k_v, w) and the direction (targets.rs `stored`), which the shading
//! reads; fused, the shading computes them itself.

use super::{gbs, Stage, Technique as Row};
use crate::params::{Style, Technique};

/// The row of `TECHNIQUES`: gbs.rs's passes (the enhancement never runs for it), its halo.
pub const TECHNIQUE: Row = Row {
    name: "light-warping",
    stage: Stage::BeforeShading,
    implements: &[Technique::LightWarping],
    passes: &["curvature_h", "curvature_v", "shape_operator"],
    targets: &["curvature_a", "curvature_b", "curvature_k", "curvature", "direction", "mesh_curvature"],
    halo: gbs::halo,
    serves,
    prepare: gbs::prepare,
    record: gbs::record,
    read_back: super::nothing,
};

/// Every style (the lighting ones warp their lights; the views show the buffers).
fn serves(_: Style) -> bool {
    true
}
