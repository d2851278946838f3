//! What the camera fits in the image at zoom 1 (`--framing`): the bounding sphere, or the
//! model's own outline from the camera's side, fitted exactly for either projection
//! (camera.rs places the camera from it).

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
/// What zoom 1 fits in the image.
pub enum Framing {
    /// The bounding sphere with a margin: the same size from every side, so an orbit, a
    /// turntable or a set of yaws keeps the model's scale.
    Sphere,
    /// The vertices' projection from this side, exactly: the model's extent touches the
    /// image's edges along its limiting axis, centred along the other.
    Tight,
}

/// The tightest view of `points` from `direction` (toward the eye): the target, on the view
/// axis at the depth of `center`, and the reach zoom 1 gives (the eye's distance from the
/// target in perspective, the half height in orthographic, `perspective` false). Every
/// point projects inside the image and, along the limiting axis, points touch both edges:
/// in view coordinates (a, b)
/// across and c toward the eye, a point lies inside the perspective frustum of an eye at
/// (ex, ey, ez) where |a - ex| <= tx (ez - c) (tx the tangent of the half angle), so the
/// nearest eye that holds every point has ez = (max(a + tx c) - min(a - tx c)) / (2 tx) and
/// ex midway; orthographic, the half extent of a and b.
pub fn tight_fit(
    points: &[Vec3],
    center: Vec3,
    direction: Vec3,
    perspective: bool,
    half_y: f32,
    aspect: f32,
) -> (Vec3, f32) {
    let right = Vec3::Y.cross(direction).normalize();
    let up = direction.cross(right);
    // In f64: a far-off mesh's sums lose nothing (the positions are recentred, but a long
    // thin model's extent still spans many magnitudes of its detail).
    let (r, u, d) = (right.as_dvec3(), up.as_dvec3(), direction.as_dvec3());
    let ty = (half_y as f64).tan();
    let tangents = if perspective { [ty * aspect as f64, ty] } else { [0.0, 0.0] };
    // Per axis: max(a + t c) and min(a - t c).
    let mut hi = [f64::MIN; 2];
    let mut lo = [f64::MAX; 2];
    for p in points {
        let p = p.as_dvec3();
        let c = p.dot(d);
        for (k, axis) in [r, u].into_iter().enumerate() {
            let a = p.dot(axis);
            hi[k] = hi[k].max(a + tangents[k] * c);
            lo[k] = lo[k].min(a - tangents[k] * c);
        }
    }
    let across = [(hi[0] + lo[0]) * 0.5, (hi[1] + lo[1]) * 0.5];
    let centre_depth = center.as_dvec3().dot(d);
    let reach = if perspective {
        let eye_depth = ((hi[0] - lo[0]) / (2.0 * tangents[0])).max((hi[1] - lo[1]) / (2.0 * tangents[1]));
        eye_depth - centre_depth
    } else {
        ((hi[1] - lo[1]) * 0.5).max((hi[0] - lo[0]) * 0.5 / aspect as f64)
    };
    let target = r * across[0] + u * across[1] + d * centre_depth;
    // A single point (or a mesh seen edge on) has no extent: keep a positive reach.
    (target.as_vec3(), (reach as f32).max(f32::MIN_POSITIVE.sqrt()))
}
