//! The camera: perspective or orthographic, framing the mesh's bounding sphere (or, with
//! `Framing::Tight`, its vertices' projection: framing.rs) and orbiting it by yaw and
//! pitch. View space is right-handed, x right, y up, looking down -z; depth is mapped to
//! [0, 1] as Vulkan wants, and the viewport's negative height (frame.rs) puts +y up on
//! screen.

use super::framing::tight_fit;
pub use super::framing::Framing;
use super::mesh::BoundingSphere;
use glam::{DMat4, DVec3, Mat4, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
/// Perspective or orthographic.
pub enum Projection {
    /// A perspective camera (field of view: --fov).
    Perspective,
    #[value(alias = "orthographic")]
    /// An orthographic camera: parallel rays, sizes kept at every depth.
    Ortho,
}

/// How the user placed the camera (validated in params.rs).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct CameraParams {
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Degrees around the world y axis; 0 looks down -z.
    pub yaw: f32,
    /// Degrees above the horizon, in (-90, 90).
    pub pitch: f32,
    /// Magnification; 1 fits what `framing` says.
    pub zoom: f32,
    /// What zoom 1 fits: the bounding sphere with a margin, or the model's projection.
    pub framing: Framing,
    /// Vertical field of view of the perspective camera, degrees.
    pub fov_y: f32,
    /// The target the camera looks at and orbits, moved from the bounding sphere's centre
    /// along the view's right (x) and up (y) axes, in bounding-sphere radii.
    pub pan: [f32; 2],
}

impl Default for CameraParams {
    fn default() -> Self {
        CameraParams {
            projection: Projection::Perspective,
            yaw: 0.0,
            pitch: 0.0,
            zoom: 1.0,
            framing: Framing::Sphere,
            fov_y: 35.0,
            pan: [0.0; 2],
        }
    }
}

/// A placed camera for one image size. A point p of the model as its file has it reaches
/// clip space as `proj * view * model_matrix() * p`: the loaders recentre the mesh on its
/// bounding box before f32 (Mesh::origin), and `view` maps the recentred mesh ("world").
/// The model matrix is a translation by -`model_origin`, which f32 cannot hold precisely
/// far from the origin: it is kept, and serialized (as `model`), in f64.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Camera {
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Where world's zero lies in the model's own coordinates (Mesh::origin; zero until
    /// `for_model_at` sets it). Serialized as the model matrix, model to world, in f64.
    #[serde(rename = "model", serialize_with = "translation_columns")]
    pub model_origin: DVec3,
    /// World (the recentred mesh: model coordinates minus `model_origin`) to view.
    #[serde(serialize_with = "mat4_columns")]
    pub view: Mat4,
    /// View to clip (depth 0 at `near`, 1 at `far`).
    #[serde(rename = "projection_matrix", serialize_with = "mat4_columns")]
    pub proj: Mat4,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
    /// Orthographic only: the width (and height) of one pixel in view units.
    pub view_units_per_pixel: Option<f32>,
}

impl Camera {
    /// The height of one pixel in view units at linear depth `depth`, for an image
    /// `height` pixels tall (glsl/include/frame.glsl's pixel_size is the same): curvature
    /// per pixel = curvature per view unit * pixel_size.
    pub fn pixel_size(&self, depth: f32, height: u32) -> f32 {
        let scale = match self.projection {
            Projection::Ortho => 1.0,
            Projection::Perspective => depth,
        };
        2.0 * scale / (self.proj.y_axis.y * height as f32)
    }

    /// The view-space position seen at the centre of pixel (`i`, `j`) (rows downward) of
    /// a `width` x `height` image at linear depth `depth` (the inverse of the G-buffer's
    /// projection; frame.glsl's view_position).
    pub fn view_position(&self, i: u32, j: u32, width: u32, height: u32, depth: f32) -> Vec3 {
        let ndc_x = (i as f32 + 0.5) / width as f32 * 2.0 - 1.0;
        let ndc_y = 1.0 - (j as f32 + 0.5) / height as f32 * 2.0;
        let scale = match self.projection {
            Projection::Ortho => 1.0,
            Projection::Perspective => depth,
        };
        Vec3::new(ndc_x * scale / self.proj.x_axis.x, ndc_y * scale / self.proj.y_axis.y, -depth)
    }
}

impl Camera {
    /// This camera for a mesh whose positions are relative to `origin` in the model's
    /// own coordinates (Mesh::origin).
    pub fn for_model_at(self, origin: DVec3) -> Camera {
        Camera { model_origin: origin, ..self }
    }

    /// Model (the file's coordinates) to world (the recentred mesh `view` maps), in f64.
    pub fn model_matrix(&self) -> DMat4 {
        DMat4::from_translation(-self.model_origin)
    }

    /// Model to view in f64: `view` after `model_matrix` (for points far from the origin,
    /// apply this in f64 rather than composing the matrices in f32).
    pub fn model_view(&self) -> DMat4 {
        self.view.as_dmat4() * self.model_matrix()
    }
}

/// The translation by -`origin` as four columns of four f64 (column-major).
fn translation_columns<S: serde::Serializer>(origin: &DVec3, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&DMat4::from_translation(-*origin).to_cols_array_2d(), s)
}

/// Matrices as four columns of four numbers (column-major, as GLSL stores them).
fn mat4_columns<S: serde::Serializer>(m: &Mat4, s: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&m.to_cols_array_2d(), s)
}

/// The view's right and up axes (as look_at_rh with +y up makes them) weighted by `pan`.
/// `direction` points from the target toward the eye and is never vertical (|pitch| < 90).
pub fn panned(direction: Vec3, pan: [f32; 2]) -> Vec3 {
    let right = Vec3::Y.cross(direction).normalize();
    let up = direction.cross(right);
    right * pan[0] + up * pan[1]
}

/// Room around the bounding sphere at zoom 1.
const MARGIN: f32 = 1.1;

/// The orthographic camera's distance from the bounding sphere's centre, in radii.
pub const ORTHO_DISTANCE: f32 = 4.0;

impl Camera {
    /// A camera framing `bounds` as `params` say.
    pub fn framing(bounds: &BoundingSphere, params: &CameraParams, width: u32, height: u32) -> Camera {
        let r = bounds.radius;
        let aspect = width as f32 / height as f32;
        let direction = params.direction();
        let half_y = (params.fov_y * 0.5).to_radians();
        // Where zoom 1 puts the target (a point at the bounding sphere centre's depth) and
        // how far the eye stands from it: perspective along `direction`, orthographic the
        // view's half height.
        let (target, reach) = match (params.framing, bounds.points.as_deref()) {
            (Framing::Tight, Some(points)) if !points.is_empty() => tight_fit(
                points,
                Vec3::from(bounds.center),
                direction,
                params.projection == Projection::Perspective,
                half_y,
                aspect,
            ),
            _ => {
                let reach = match params.projection {
                    Projection::Perspective => {
                        let half_x = (half_y.tan() * aspect).atan();
                        r * MARGIN / half_y.min(half_x).sin()
                    }
                    // The sphere fits the smaller image dimension.
                    Projection::Ortho => r * MARGIN * if aspect >= 1.0 { 1.0 } else { 1.0 / aspect },
                };
                (Vec3::from(bounds.center), reach)
            }
        };
        // The pan moves the target across the view (perpendicular to `direction`), so the
        // sphere's depth range, and with it near and far, stays the same.
        let center = target + panned(direction, params.pan) * r;
        match params.projection {
            Projection::Perspective => {
                let distance = reach / params.zoom;
                let near = (distance - r).max(distance * 1e-3);
                let far = distance + r;
                let eye = center + direction * distance;
                Camera {
                    projection: params.projection,
                    model_origin: DVec3::ZERO,
                    view: Mat4::look_at_rh(eye, center, Vec3::Y),
                    proj: Mat4::perspective_rh(half_y * 2.0, aspect, near, far),
                    near,
                    far,
                    view_units_per_pixel: None,
                }
            }
            Projection::Ortho => {
                let half_h = reach / params.zoom;
                let half_w = half_h * aspect;
                // Relative depth tests (|z_tap - z| / z, SPEC section 4) depend on where the
                // camera stands even for an orthographic view: stand about where the
                // perspective camera would (3.7 r at zoom 1), not just outside the model.
                let distance = ORTHO_DISTANCE * r;
                let eye = center + direction * distance;
                Camera {
                    projection: params.projection,
                    model_origin: DVec3::ZERO,
                    view: Mat4::look_at_rh(eye, center, Vec3::Y),
                    proj: Mat4::orthographic_rh(
                        -half_w,
                        half_w,
                        -half_h,
                        half_h,
                        distance - r * 1.01,
                        distance + r * 1.01,
                    ),
                    near: distance - r * 1.01,
                    far: distance + r * 1.01,
                    view_units_per_pixel: Some(2.0 * half_h / height as f32),
                }
            }
        }
    }
}

impl CameraParams {
    /// These parameters with the camera moved across the view by (`dx`, `dy`) pixels of a
    /// `width` x `height` image framing `bounds`, measured at the depth of the target (the
    /// sphere's centre): the image of that plane moves by `dx` pixels left and `dy` pixels
    /// down (a camera moved right sees the scene move left). The move is a pan (`pan`, in
    /// radii), so depth range, zoom and orientation stay as they were. `--lod auto`'s bound is
    /// what a quarter-pixel move changes in the image.
    pub fn moved_by_pixels(&self, bounds: &BoundingSphere, width: u32, height: u32, dx: f32, dy: f32) -> CameraParams {
        let pixel = self.pixel_at_target(bounds, width, height);
        let r = bounds.radius.max(f32::MIN_POSITIVE);
        CameraParams { pan: [self.pan[0] + dx * pixel / r, self.pan[1] + dy * pixel / r], ..*self }
    }

    /// The bounding sphere's radius in pixels of a `width` x `height` image, at the depth
    /// of the target: how large the model is drawn (the viewer picks its level of detail by
    /// it).
    pub fn radius_in_pixels(&self, bounds: &BoundingSphere, width: u32, height: u32) -> f32 {
        bounds.radius / self.pixel_at_target(bounds, width, height).max(f32::MIN_POSITIVE)
    }

    /// One pixel's size in view units at the depth of the target.
    fn pixel_at_target(&self, bounds: &BoundingSphere, width: u32, height: u32) -> f32 {
        let camera = Camera::framing(bounds, self, width, height);
        // The target lies on the view axis at the camera's distance (perspective); an
        // orthographic pixel is the same at every depth.
        match camera.view_units_per_pixel {
            Some(s) => s,
            None => camera.pixel_size(camera.view.transform_point3(self.target(bounds)).z.abs(), height),
        }
    }

    /// A point at the depth of the target: the bounding sphere's centre moved by `pan` (the
    /// tight framing's target lies at the same depth, elsewhere across the view).
    fn target(&self, bounds: &BoundingSphere) -> Vec3 {
        Vec3::from(bounds.center) + panned(self.direction(), self.pan) * bounds.radius
    }

    /// The unit vector from the target toward the eye, by yaw and pitch.
    pub fn direction(&self) -> Vec3 {
        let (yaw, pitch) = (self.yaw.to_radians(), self.pitch.to_radians());
        Vec3::new(yaw.sin() * pitch.cos(), pitch.sin(), yaw.cos() * pitch.cos())
    }
}

impl Camera {
    /// The view-space ray through the point (`x`, `y`) of a `width` x `height` image, in
    /// pixels from its top-left corner (rows grow downward; a pixel's centre is at
    /// (i + 0.5, j + 0.5), where the rasterizer samples it): its origin and unit direction.
    /// Orthographic rays start on the plane z = 0 and run along -z; perspective rays
    /// start at the eye.
    pub fn pixel_ray(&self, x: f64, y: f64, width: u32, height: u32) -> (DVec3, DVec3) {
        let ndc_x = 2.0 * x / width as f64 - 1.0;
        // The viewport's negative height (frame.rs): NDC +1 is the top row.
        let ndc_y = 1.0 - 2.0 * y / height as f64;
        let p = self.proj.as_dmat4();
        match self.projection {
            Projection::Ortho => {
                (DVec3::new((ndc_x - p.w_axis.x) / p.x_axis.x, (ndc_y - p.w_axis.y) / p.y_axis.y, 0.0), DVec3::NEG_Z)
            }
            Projection::Perspective => {
                (DVec3::ZERO, DVec3::new(ndc_x / p.x_axis.x, ndc_y / p.y_axis.y, -1.0).normalize())
            }
        }
    }
}

/// The projection of the sub-rectangle of a `width` x `height` image whose top-left pixel
/// is (`x`, `y`) and size `tile_width` x `tile_height` (rows downward), as a projection of
/// its own: `proj` (perspective or orthographic, with row 0 at NDC y = +1 as the G-buffer's
/// flipped viewport has it) followed by the 2D map of that rectangle's NDC onto [-1, 1]^2.
/// The centre of the tile's pixel (i, j) lands where the centre of the image's pixel
/// (x + i, y + j) did, so a tile's G-buffer samples the surface where the whole image's
/// does (an off-centre frustum: tiled rendering, frame.rs).
pub fn sub_frustum(proj: Mat4, width: u32, height: u32, x: u32, y: u32, tile_width: u32, tile_height: u32) -> Mat4 {
    let (w, h) = (width as f64, height as f64);
    let (x0, x1) = (x as f64, (x + tile_width) as f64);
    let (y0, y1) = (y as f64, (y + tile_height) as f64);
    // The tile's NDC centre and half-extent in the image's NDC (y up).
    let (cx, sx) = ((x0 + x1) / w - 1.0, (x1 - x0) / w);
    let (cy, sy) = (1.0 - (y0 + y1) / h, (y1 - y0) / h);
    let to_tile = DMat4::from_cols(
        glam::DVec4::new(1.0 / sx, 0.0, 0.0, 0.0),
        glam::DVec4::new(0.0, 1.0 / sy, 0.0, 0.0),
        glam::DVec4::new(0.0, 0.0, 1.0, 0.0),
        glam::DVec4::new(-cx / sx, -cy / sy, 0.0, 1.0),
    );
    (to_tile * proj.as_dmat4()).as_mat4()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tile's projection puts its pixel centres where the whole image's are, for both
    /// projections; a half-pixel shift (one of the mutations tests/tiles.rs also catches)
    /// would move them by 0.5 pixel.
    #[test]
    fn a_sub_frustum_maps_tile_pixels_onto_the_image_pixels() {
        let (w, h) = (200u32, 120u32);
        for perspective in [true, false] {
            let proj = if perspective {
                Mat4::perspective_rh(0.8, w as f32 / h as f32, 0.5, 10.0)
            } else {
                Mat4::orthographic_rh(-1.5, 1.5, -0.9, 0.9, 0.5, 10.0)
            };
            let (x, y, tw, th) = (37u32, 81u32, 50u32, 30u32);
            let tile = sub_frustum(proj, w, h, x, y, tw, th);
            // The view point on the image pixel (x + i, y + j)'s centre ray at depth 3.
            for (i, j) in [(0u32, 0u32), (tw - 1, th - 1), (7, 20)] {
                let ndc = |px: f32, py: f32, ww: u32, hh: u32| (px / ww as f32 * 2.0 - 1.0, 1.0 - py / hh as f32 * 2.0);
                let (nx, ny) = ndc((x + i) as f32 + 0.5, (y + j) as f32 + 0.5, w, h);
                let scale = if perspective { 3.0 } else { 1.0 };
                let p = Vec3::new(nx * scale / proj.x_axis.x, ny * scale / proj.y_axis.y, -3.0);
                let clip = tile * p.extend(1.0);
                let (tx, ty) = (clip.x / clip.w, clip.y / clip.w);
                let (ex, ey) = ndc(i as f32 + 0.5, j as f32 + 0.5, tw, th);
                assert!(
                    (tx - ex).abs() < 1e-5 && (ty - ey).abs() < 1e-5,
                    "{perspective}: ({tx}, {ty}) vs ({ex}, {ey})"
                );
                // Depth is unchanged.
                let full = proj * p.extend(1.0);
                assert!((clip.z / clip.w - full.z / full.w).abs() < 1e-6);
            }
            // The whole image as its own tile is the projection itself.
            let same = sub_frustum(proj, w, h, 0, 0, w, h);
            assert!(same.abs_diff_eq(proj, 1e-6));
        }
    }

    /// The points of a long box, turned and off-centre, with a sphere around them.
    fn long_box() -> BoundingSphere {
        let turn = glam::Quat::from_euler(glam::EulerRot::YXZ, 0.4, 0.3, 0.2);
        let points: Vec<Vec3> = (0..8u32)
            .map(|i| {
                let corner = Vec3::new(
                    if i & 1 == 0 { -3.0 } else { 3.0 },
                    if i & 2 == 0 { -0.5 } else { 0.5 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                );
                turn * corner + Vec3::new(0.7, -0.3, 0.2)
            })
            .chain([Vec3::new(0.5, 0.0, 0.1)])
            .collect();
        let center = Vec3::new(0.7, -0.3, 0.2);
        let radius = points.iter().map(|p| p.distance(center)).fold(0.0, f32::max);
        BoundingSphere { center: center.to_array(), radius, points: Some(points.into()) }
    }

    /// Tight framing puts every point inside the image and, along the limiting axis, the
    /// outermost points on both edges (NDC -1 and +1), for both projections, wide and tall
    /// images and several sides; the sphere's framing leaves a margin. Catches a sign
    /// flipped in the perspective fit's depth term (min(a + t c): the near corners overflow,
    /// -1.47 at 400x200) and the orthographic width divided by the aspect the wrong way
    /// (the limiting axis spans -0.25..0.25), both seen failing.
    #[test]
    fn tight_framing_touches_the_edges_along_the_limiting_axis() {
        let bounds = long_box();
        let points = bounds.points.clone().unwrap();
        for projection in [Projection::Perspective, Projection::Ortho] {
            for (w, h) in [(400u32, 200u32), (200, 400), (300, 300)] {
                for (yaw, pitch) in [(0.0, 0.0), (35.0, 20.0), (-120.0, -50.0), (90.0, 70.0)] {
                    let tight = CameraParams { projection, yaw, pitch, framing: Framing::Tight, ..Default::default() };
                    let what = format!("{projection:?} {w}x{h} yaw {yaw} pitch {pitch}");
                    let extent = |params: &CameraParams| {
                        let cam = Camera::framing(&bounds, params, w, h);
                        let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
                        for p in points.iter() {
                            let clip = cam.proj * cam.view.transform_point3(*p).extend(1.0);
                            let ndc = [clip.x / clip.w, clip.y / clip.w];
                            let depth = clip.z / clip.w;
                            assert!((0.0..=1.0).contains(&depth), "{what}: depth {depth}");
                            for k in 0..2 {
                                lo[k] = lo[k].min(ndc[k]);
                                hi[k] = hi[k].max(ndc[k]);
                            }
                        }
                        (lo, hi)
                    };
                    let (lo, hi) = extent(&tight);
                    for k in 0..2 {
                        assert!(
                            lo[k] >= -1.0 - 1e-4 && hi[k] <= 1.0 + 1e-4,
                            "{what}: axis {k} spans {} to {}",
                            lo[k],
                            hi[k]
                        );
                    }
                    let limiting = if hi[0] - lo[0] > hi[1] - lo[1] { 0 } else { 1 };
                    assert!(
                        (lo[limiting] + 1.0).abs() < 1e-4 && (hi[limiting] - 1.0).abs() < 1e-4,
                        "{what}: the limiting axis {limiting} spans {} to {}",
                        lo[limiting],
                        hi[limiting]
                    );
                    let (lo, hi) = extent(&CameraParams { framing: Framing::Sphere, ..tight });
                    assert!(hi[limiting] - lo[limiting] < 1.9, "{what}: the sphere's framing has a margin");
                }
            }
        }
    }

    /// A sphere without points (a caller with no mesh) is framed as a sphere under either
    /// framing, and the tight target lies at the sphere centre's depth, which the pan and
    /// pixel-size helpers measure at.
    #[test]
    fn tight_framing_keeps_the_target_depth_and_falls_back_to_the_sphere() {
        let alone = BoundingSphere::new([1.0, 2.0, 3.0], 2.0);
        let tight = CameraParams { framing: Framing::Tight, yaw: 20.0, ..Default::default() };
        let a = Camera::framing(&alone, &tight, 64, 48);
        let b = Camera::framing(&alone, &CameraParams { framing: Framing::Sphere, ..tight }, 64, 48);
        assert_eq!(a.view, b.view);
        let bounds = long_box();
        for projection in [Projection::Perspective, Projection::Ortho] {
            let params = CameraParams { projection, ..tight };
            let cam = Camera::framing(&bounds, &params, 64, 48);
            let centre = cam.view.transform_point3(Vec3::from(bounds.center));
            let target = cam.view.transform_point3(params.target(&bounds));
            assert!((centre.z - target.z).abs() < 1e-4, "{projection:?}: {centre} {target}");
        }
    }

    #[test]
    fn default_view_looks_down_minus_z_at_the_centre() {
        let bounds = BoundingSphere::new([1.0, 2.0, 3.0], 2.0);
        let cam = Camera::framing(&bounds, &CameraParams::default(), 800, 600);
        let c = cam.view.transform_point3(Vec3::new(1.0, 2.0, 3.0));
        assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5 && c.z < 0.0);
        let clip = cam.proj * c.extend(1.0);
        let depth = clip.z / clip.w;
        assert!((0.0..1.0).contains(&depth));
    }

    #[test]
    fn pan_moves_the_target_across_the_view_and_keeps_the_depth_range() {
        let bounds = BoundingSphere::new([1.0, 2.0, 3.0], 2.0);
        for projection in [Projection::Ortho, Projection::Perspective] {
            let base = CameraParams { projection, yaw: 30.0, pitch: 20.0, ..Default::default() };
            let still = Camera::framing(&bounds, &base, 400, 300);
            let cam = Camera::framing(&bounds, &CameraParams { pan: [0.5, -0.25], ..base }, 400, 300);
            // The sphere's centre sits half a radius left of the view axis and a quarter above it.
            let c = cam.view.transform_point3(Vec3::from(bounds.center));
            assert!((c.x + 1.0).abs() < 1e-4 && (c.y - 0.5).abs() < 1e-4, "{projection:?}: {c}");
            let s = still.view.transform_point3(Vec3::from(bounds.center));
            assert!((c.z - s.z).abs() < 1e-4 && cam.near == still.near && cam.far == still.far, "{projection:?}");
        }
    }

    /// A quarter-pixel move moves the image of the target's depth plane by a quarter pixel,
    /// left for a move right and down for a move up (catches a move in radii instead of
    /// pixels, or a flipped sign), for both projections.
    #[test]
    fn a_move_by_pixels_moves_the_target_plane_by_that_many_pixels() {
        let bounds = BoundingSphere::new([1.0, 2.0, 3.0], 2.0);
        let (w, h) = (400u32, 300u32);
        for projection in [Projection::Ortho, Projection::Perspective] {
            let base = CameraParams { projection, yaw: 30.0, pitch: 20.0, zoom: 1.7, ..Default::default() };
            let to_pixels = |params: &CameraParams, p: Vec3| {
                let cam = Camera::framing(&bounds, params, w, h);
                let clip = cam.proj * cam.view.transform_point3(p).extend(1.0);
                ((clip.x / clip.w + 1.0) * 0.5 * w as f32, (1.0 - clip.y / clip.w) * 0.5 * h as f32)
            };
            let centre = Vec3::from(bounds.center);
            let moved = base.moved_by_pixels(&bounds, w, h, 0.25, 0.5);
            let (a, b) = (to_pixels(&base, centre), to_pixels(&moved, centre));
            assert!((b.0 - a.0 + 0.25).abs() < 1e-3, "{projection:?}: x {} -> {}", a.0, b.0);
            assert!((b.1 - a.1 - 0.5).abs() < 1e-3, "{projection:?}: y {} -> {}", a.1, b.1);
        }
    }

    #[test]
    fn the_model_matrix_takes_the_files_coordinates_to_the_recentred_world_in_f64() {
        let origin = DVec3::new(1.0e6 + 0.123456789, -2.5e6, 3.0e-3);
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        let cam = Camera::framing(&bounds, &CameraParams::default(), 64, 48).for_model_at(origin);
        // The file's point origin + p lands where the recentred mesh's p does.
        let p = DVec3::new(0.25, -0.5, 0.75);
        let through_model = cam.model_view().transform_point3(origin + p);
        let recentred = cam.view.as_dmat4().transform_point3(p);
        assert!((through_model - recentred).length() < 1e-9, "{through_model} against {recentred}");
        // frame.json's `model` is that translation, each digit of the offset kept.
        let json = serde_json::to_value(cam).unwrap();
        let translation: Vec<f64> = json["model"][3].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(translation, vec![-origin.x, -origin.y, -origin.z, 1.0]);
        assert_eq!(json["model"][0][0], 1.0);
    }

    #[test]
    fn pixel_size_and_view_position_invert_the_projection() {
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        for projection in [Projection::Ortho, Projection::Perspective] {
            let params = CameraParams { projection, ..Default::default() };
            let cam = Camera::framing(&bounds, &params, 400, 300);
            let depth = 3.5;
            // The centre of pixel (300, 40) projects back onto that pixel centre.
            let p = cam.view_position(300, 40, 400, 300, depth);
            let clip = cam.proj * p.extend(1.0);
            let (x, y) = ((clip.x / clip.w + 1.0) * 200.0, (1.0 - clip.y / clip.w) * 150.0);
            assert!((x - 300.5).abs() < 1e-3 && (y - 40.5).abs() < 1e-3, "{projection:?}: ({x}, {y})");
            // One row down moves pixel_size in view y.
            let below = cam.view_position(300, 41, 400, 300, depth);
            assert!(((p.y - below.y) - cam.pixel_size(depth, 300)).abs() < 1e-5, "{projection:?}");
        }
    }

    #[test]
    fn ortho_pixel_size_matches_the_projection() {
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        let params = CameraParams { projection: Projection::Ortho, ..Default::default() };
        let cam = Camera::framing(&bounds, &params, 400, 200);
        let s = cam.view_units_per_pixel.unwrap();
        // One view unit to the right moves 1/s pixels: NDC x changes by 2/(width) per pixel.
        let ndc = (cam.proj * Vec3::new(1.0, 0.0, -2.0).extend(1.0)).x;
        assert!((ndc * 200.0 - 1.0 / s).abs() < 1e-3);
    }

    #[test]
    fn pixel_rays_land_on_their_pixels_and_pixel_size_matches_the_rays_spacing() {
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        for projection in [Projection::Ortho, Projection::Perspective] {
            let params = CameraParams { projection, ..Default::default() };
            let (w, h) = (320, 240);
            let cam = Camera::framing(&bounds, &params, w, h);
            let (i, j) = (40.5, 200.5); // lower left quadrant: view x < 0, y < 0
            let (o, d) = cam.pixel_ray(i, j, w, h);
            let p = (o + d * 3.0).as_vec3();
            let clip = cam.proj * p.extend(1.0);
            let (nx, ny) = (clip.x / clip.w, clip.y / clip.w);
            assert!(p.x < 0.0 && p.y < 0.0, "{p}");
            assert!(((nx + 1.0) * 0.5 * w as f32 - i as f32).abs() < 1e-3);
            assert!(((1.0 - ny) * 0.5 * h as f32 - j as f32).abs() < 1e-3);
            // Two rays one row apart, at depth z, are pixel_size(z) apart.
            let z = 3.5;
            let at = |y: f64| {
                let (o, d) = cam.pixel_ray(160.5, y, w, h);
                o + d * ((z - -o.z) / -d.z)
            };
            let spacing = (at(100.5) - at(101.5)).length() as f32;
            assert!((spacing / cam.pixel_size(z as f32, h) - 1.0).abs() < 1e-3, "{projection:?}");
        }
    }
}
