//! No more mesh than the image needs (`--lod`): a dense mesh simplified once after loading
//! by meshoptimizer's edge-collapse simplifier, either to the error the image resolves
//! (`auto`: a fraction of the projected pixel size) or to a triangle budget.
//!
//! The simplifier keeps a subset of the loaded vertices (their positions and normals
//! unchanged: the normals stay the loaded mesh's own) and returns new triangles over
//! them; the unreferenced vertices are dropped and the triangles put in the loader's
//! vertex-cache order. The vertices that define the bounding sphere are locked, so the
//! simplified mesh has the loaded one's bounding sphere and the camera frames it the same
//! way: the two images line up pixel for pixel.

use super::camera::{Camera, CameraParams};
use super::mesh::{mean_corner_valence, vertex_cache_order, BoundingSphere, Mesh, MAX_MEAN_VALENCE};
use crate::error::{Error, Result};
use glam::Vec3;
use std::fmt;

/// What `--lod` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Lod {
    /// Simplify to the error the image resolves: `AUTO_PIXELS` of a pixel at the nearest
    /// point of the bounding sphere.
    Auto,
    /// Draw the mesh as loaded.
    Off,
    /// Simplify to at most this many triangles (1 or more).
    Triangles(u32),
}

impl fmt::Display for Lod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Lod::Auto => f.write_str("auto"),
            Lod::Off => f.write_str("off"),
            Lod::Triangles(n) => write!(f, "{n}"),
        }
    }
}

impl serde::Serialize for Lod {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Lod::Triangles(n) => s.serialize_u32(*n),
            other => s.serialize_str(&other.to_string()),
        }
    }
}

/// The error bound of `auto`, in pixels at the nearest point of the bounding sphere. Half
/// a pixel: the rasterizer samples each pixel at its centre, so a surface moved by less
/// than half a pixel changes which triangle covers a sample only where an edge already
/// passes within half a pixel of it, and the screen-space curvature (a derivative over a
/// kernel of 3 to 15 pixels) cannot tell a surface from one within half a pixel of it
/// except through the normals, which the simplifier weighs too and which decide most of
/// what it keeps (`NORMAL_TOLERANCE`). docs/bench/lod/ measures 0.25, 0.5 and 1 pixel:
/// with the normals weighed, the three differ little in curvature (dragon, 800x600: 1.7,
/// 2.1 and 1.9 % sign flips) and 0.5 px keeps 30 % fewer triangles than 0.25 px.
pub const AUTO_PIXELS: f32 = 0.5;

/// The normal deviation that counts as much as the position bound in the simplifier's
/// error: the loaded normals are attributes weighted bound / NORMAL_TOLERANCE, so a
/// collapse is taken only while (position error / bound)^2 + (normal deviation /
/// NORMAL_TOLERANCE)^2 stays under 1. The curvature differentiates the normal field per
/// pixel, k = tanh(s_k (k_u + k_v)): a normal off by 0.002 between neighbouring pixels
/// moves k by about s_k 0.002 = 0.016 at the default s_k = 8, a sixth of the 0.1 below
/// which the bench stops counting k's sign. Measured on the dragon at 800x600 (auto,
/// 0.5 px): tolerance 0.1 kept 28 106 triangles and flipped k's sign on 9.3 % of the
/// pixels with |k| > 0.1, 0.005 kept 36 852 and flipped 5.5 %, 0.002 kept 55 044 and
/// flipped 2.1 % (docs/bench/lod/).
pub const NORMAL_TOLERANCE: f32 = 0.002;

/// The width (and height) of one pixel, in view units, at the nearest point of the
/// bounding sphere: exact for the orthographic camera (the same at every depth); for the
/// perspective camera 2 z tan(fov_y / 2) / height at the depth z of the near plane, which
/// the camera puts at the sphere's nearest point (or closer, when zoomed into it).
pub fn view_units_per_pixel(camera: &Camera, height: u32) -> f32 {
    match camera.view_units_per_pixel {
        Some(s) => s,
        // proj.y_axis.y = 1 / tan(fov_y / 2).
        None => 2.0 * camera.near / (camera.proj.y_axis.y * height as f32),
    }
}

/// One view the mesh is drawn in: the camera and image size decide the pixel size.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// The camera's placement.
    pub camera: CameraParams,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl View {
    /// One pixel in view units at the nearest point of `bounds` (framed by this camera).
    pub fn pixel_size(&self, bounds: &BoundingSphere) -> f32 {
        let camera = Camera::framing(bounds, &self.camera, self.width, self.height);
        view_units_per_pixel(&camera, self.height)
    }
}

/// What the simplification did, for the CLI and the records.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct LodReport {
    /// What was asked for.
    pub lod: String,
    /// Triangles as loaded.
    pub triangles_before: usize,
    /// Triangles drawn.
    pub triangles_after: usize,
    /// One pixel at the nearest point of the bounding sphere, view units (the smallest
    /// over the views).
    pub pixel_size: f32,
    /// The error bound given to the simplifier, pixels (None for a budget, or for `auto`,
    /// which the image bound decides: `check`).
    pub bound_pixels: Option<f32>,
    /// The error the simplifier reports for its result, pixels (position and the weighted
    /// normal deviation together); 0 when the mesh was kept.
    pub error_pixels: f32,
    /// The corners' mean valence when it made `auto` keep the mesh unsimplified (past
    /// `MAX_MEAN_VALENCE`, where the simplifier's cost is no longer linear); None otherwise.
    pub kept_for_valence: Option<f64>,
    /// Why `auto` drew the mesh as loaded, where it did for a reason other than the valence.
    pub kept_reason: Option<String>,
    /// What the check renders of `auto` measured (lod_check); None where nothing was
    /// checked (off, a budget, or a mesh kept without rendering).
    pub check: Option<ImageCheck>,
    /// The triangle budget (`--lod N`) that draws the same mesh: the simplifier's target for
    /// the level `auto` kept; None when it kept none or was not asked.
    pub budget: Option<u32>,
    /// Whether this choice was made earlier in the process for the same model and views
    /// (lod_check's cache) and reused.
    pub cached: bool,
}

/// What one image changed against another of the same view: FLIP's mean over the image
/// and its 99th percentile (crate::flip), and the share of the pixels with |k| > 0.1
/// whose curvature sign flipped.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImageChange {
    /// FLIP's mean.
    pub flip_mean: f64,
    /// FLIP's 99th percentile.
    pub flip_p99: f64,
    /// Share of the signed pixels whose sign of k flipped.
    pub sign_flips: f64,
}

/// What `auto`'s check renders found: the bound (what moving the full mesh's camera by
/// `move_pixels` changes) and what the kept level changes, the worst over the views.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImageCheck {
    /// Views rendered for each candidate.
    pub views: usize,
    /// The camera move of the bound, pixels.
    pub move_pixels: f32,
    /// What that move changes in the full mesh's image.
    pub bound: ImageChange,
    /// What the kept level changes; None when no level held (drawn as loaded).
    pub kept: Option<ImageChange>,
    /// Levels rendered and compared.
    pub candidates: u32,
    /// Of those, the ones over the bound.
    pub rejected: u32,
    /// Seconds the check took (the renders, FLIP and the simplifications).
    pub seconds: f64,
}

impl ImageCheck {
    /// What the check adds to the report's line.
    fn text(&self) -> String {
        let b = &self.bound;
        let bound = format!(
            "a {} px camera move: FLIP {:.4} / p99 {:.3}, k's sign {:.2} %",
            self.move_pixels,
            b.flip_mean,
            b.flip_p99,
            b.sign_flips * 100.0
        );
        match self.kept {
            Some(k) => format!(
                "FLIP {:.4} / p99 {:.3}, k's sign {:.2} %, within {bound}; {} of {} levels over it, {:.1} s",
                k.flip_mean,
                k.flip_p99,
                k.sign_flips * 100.0,
                self.rejected,
                self.candidates,
                self.seconds
            ),
            None => format!("none of {} levels stayed within {bound}; {:.1} s", self.candidates, self.seconds),
        }
    }
}

impl LodReport {
    /// One line for the CLI: triangles before -> after, and what the check measured.
    pub fn line(&self) -> String {
        let bound = match self.bound_pixels {
            Some(b) => format!("error bound {b} px"),
            None => "any error".to_string(),
        };
        let cached = if self.cached { " (chosen earlier in this run)" } else { "" };
        if let Some(valence) = self.kept_for_valence {
            format!(
                "lod {}: {} triangles kept unsimplified (a mean corner valence of {valence:.0}, a fan around one \
                 vertex: the simplifier's cost would grow with its square)",
                self.lod, self.triangles_before
            )
        } else if self.triangles_after == self.triangles_before {
            let why = match (&self.check, &self.kept_reason) {
                (Some(c), _) => c.text(),
                (None, Some(r)) => r.clone(),
                (None, None) if self.lod == Lod::Auto.to_string() => "too few to simplify".into(),
                (None, None) => format!("{bound}; the image resolves them all"),
            };
            format!("lod {}: {} triangles kept as loaded ({why}){cached}", self.lod, self.triangles_before)
        } else {
            let share = 100.0 * self.triangles_after as f64 / self.triangles_before.max(1) as f64;
            let detail = match &self.check {
                Some(c) => c.text(),
                None => {
                    format!("{bound}, reached {:.3} px; 1 px = {:.3e} view units", self.error_pixels, self.pixel_size)
                }
            };
            format!(
                "lod {}: {} -> {} triangles ({share:.1} %; {detail}){cached}",
                self.lod, self.triangles_before, self.triangles_after
            )
        }
    }
}

/// The vertices whose loss would change `Mesh::bounds`: the smallest and largest on each
/// axis (the box and so the centre) and the farthest from the centre (the radius).
fn bounding_vertices(mesh: &Mesh) -> Vec<bool> {
    let mut lock = vec![false; mesh.positions.len()];
    let mut used = vec![false; mesh.positions.len()];
    for &i in &mesh.indices {
        used[i as usize] = true;
    }
    let used_index = |p: &dyn Fn(Vec3) -> f32, larger: bool| -> Option<usize> {
        (0..mesh.positions.len()).filter(|&i| used[i]).reduce(|a, b| {
            let (va, vb) = (p(mesh.positions[a]), p(mesh.positions[b]));
            if (larger && vb > va) || (!larger && vb < va) {
                b
            } else {
                a
            }
        })
    };
    let bounds = mesh.bounds();
    let center = Vec3::from(bounds.center);
    for axis in 0..3 {
        for larger in [false, true] {
            if let Some(i) = used_index(&|v: Vec3| v[axis], larger) {
                lock[i] = true;
            }
        }
    }
    // One vertex as far from the centre as the farthest, so the radius stays exactly what
    // it was (the kept vertices are a subset, so none lies farther).
    if let Some(i) = used_index(&|v: Vec3| v.distance(center), true) {
        lock[i] = true;
    }
    lock
}

/// The result of one simplification.
pub struct Simplified {
    /// The mesh: the kept vertices, new triangles, vertex-cache order.
    pub mesh: Mesh,
    /// The simplifier's error for it, view units.
    pub error: f32,
}

/// `mesh` simplified by meshoptimizer to at most `max_triangles` triangles (None: no
/// count limit) within `max_error` view units (None: any error), the loaded normals
/// weighed as attributes (see `NORMAL_TOLERANCE`), the bounding vertices locked; unused
/// vertices dropped, triangles in vertex-cache order. A mesh the simplifier leaves as it
/// is comes back unchanged.
pub fn simplify(mesh: &Mesh, max_triangles: Option<usize>, max_error: Option<f32>) -> Simplified {
    simplify_weighted(mesh, max_triangles, max_error, NORMAL_TOLERANCE)
}

/// `simplify` with the normal deviation that counts as much as the position bound at
/// `normal_tolerance` instead of `NORMAL_TOLERANCE` (examples/lod_probe measures several).
pub fn simplify_weighted(
    mesh: &Mesh,
    max_triangles: Option<usize>,
    max_error: Option<f32>,
    normal_tolerance: f32,
) -> Simplified {
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let scale = meshopt::simplify_scale_decoder(&positions).max(f32::MIN_POSITIVE);
    // The attribute weight is in the simplifier's relative units: a normal deviation of
    // NORMAL_TOLERANCE counts as the bound (or, with no bound, as 1 % of the extent).
    let bound_relative = max_error.map(|e| e / scale).unwrap_or(0.01);
    let weight = bound_relative / normal_tolerance;
    let normals: Vec<f32> = mesh.normals.iter().flat_map(|n| n.to_array()).collect();
    let lock = bounding_vertices(mesh);
    let target = max_triangles.map(|t| t.min(mesh.triangle_count()) * 3).unwrap_or(0);
    let run = |options: meshopt::SimplifyOptions, error: &mut f32| {
        meshopt::simplify_with_attributes_and_locks_decoder(
            &mesh.indices,
            &positions,
            &normals,
            &[weight; 3],
            3 * std::mem::size_of::<f32>(),
            &lock,
            target,
            max_error.unwrap_or(f32::MAX),
            meshopt::SimplifyOptions::ErrorAbsolute | options,
            Some(error),
        )
    };
    let mut error = 0.0f32;
    let mut indices = run(meshopt::SimplifyOptions::None, &mut error);
    if max_triangles.is_some_and(|t| indices.len() / 3 > t) {
        // Short of a budget: let collapses cross the seams where vertices share a position
        // (texture or normal seams of the file), which the first pass keeps.
        indices = run(meshopt::SimplifyOptions::Permissive, &mut error);
    }
    if indices.len() == mesh.indices.len() {
        return Simplified { mesh: mesh.clone(), error: 0.0 };
    }
    // Drop the unused vertices, keeping the others in their loaded order.
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    for &i in &indices {
        remap[i as usize] = 0;
    }
    let (mut kept_positions, mut kept_normals) = (Vec::new(), Vec::new());
    for (old, slot) in remap.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = kept_positions.len() as u32;
            kept_positions.push(mesh.positions[old]);
            kept_normals.push(mesh.normals[old]);
        }
    }
    let indices = indices.iter().map(|&i| remap[i as usize]).collect();
    let simplified = Mesh { positions: kept_positions, normals: kept_normals, indices, origin: mesh.origin };
    Simplified { mesh: vertex_cache_order(&simplified, false), error }
}

/// `mesh` as `lod` asks, for drawing in every one of `views` (the smallest pixel of them
/// sets `auto`'s bound), and what was done: for `auto`, the simplifier's candidate,
/// unchecked (`lod_check::apply`, the CLI's path, renders it against the image bound and
/// backs it off).
pub fn apply(mesh: &Mesh, lod: Lod, views: &[View]) -> Result<(Mesh, LodReport)> {
    apply_with_pixels(mesh, lod, views, AUTO_PIXELS)
}

/// `apply` with `auto`'s bound at `auto_pixels` pixels instead of `AUTO_PIXELS` (the LOD
/// bench measures several).
pub fn apply_with_pixels(mesh: &Mesh, lod: Lod, views: &[View], auto_pixels: f32) -> Result<(Mesh, LodReport)> {
    let pixel = smallest_pixel(&mesh.bounds(), views);
    let before = mesh.triangle_count();
    // meshoptimizer's simplifier looks edges up by a scan of their vertex's neighbours, so
    // its cost grows with the square of the valence (a fan of 160 000 triangles around one
    // vertex: 23 s); such a mesh is drawn as loaded (auto) or refused a budget.
    let valence = mean_corner_valence(&mesh.indices, mesh.positions.len());
    let too_fanned = valence > MAX_MEAN_VALENCE;
    let (simplified, bound_pixels) = match lod {
        Lod::Off => (Simplified { mesh: mesh.clone(), error: 0.0 }, None),
        Lod::Auto if too_fanned => (Simplified { mesh: mesh.clone(), error: 0.0 }, Some(auto_pixels)),
        Lod::Triangles(n) if too_fanned => {
            return Err(Error::usage(format!(
                "--lod {n}: this mesh's corners have a mean valence of {valence:.0} (a fan around one vertex), past \
                 the {MAX_MEAN_VALENCE} up to which the simplifier's cost stays linear; give --lod off or auto"
            )))
        }
        Lod::Auto => (simplify(mesh, None, Some(auto_pixels * pixel)), Some(auto_pixels)),
        Lod::Triangles(0) => return Err(Error::usage("--lod 0: a triangle budget is 1 or more")),
        Lod::Triangles(n) => {
            let s = simplify(mesh, Some(n as usize), None);
            if s.mesh.triangle_count() > n as usize {
                return Err(Error::usage(format!(
                    "--lod {n}: the simplifier stops at {} triangles on this mesh (it keeps its topology and \
                     bounding sphere); give a larger budget, or auto",
                    s.mesh.triangle_count()
                )));
            }
            (s, None)
        }
    };
    simplified.mesh.validate().map_err(|m| Error::model("the simplified mesh", m))?;
    let report = LodReport {
        lod: lod.to_string(),
        triangles_before: before,
        triangles_after: simplified.mesh.triangle_count(),
        pixel_size: pixel,
        bound_pixels,
        error_pixels: simplified.error / pixel,
        kept_for_valence: (too_fanned && lod == Lod::Auto).then_some(valence),
        kept_reason: None,
        check: None,
        budget: None,
        cached: false,
    };
    Ok((simplified.mesh, report))
}

/// One pixel in view units at the nearest point of `bounds`, the smallest over `views`
/// (the radius when there is none): what the reports measure errors in.
pub fn smallest_pixel(bounds: &BoundingSphere, views: &[View]) -> f32 {
    let pixel = views.iter().map(|v| v.pixel_size(bounds)).fold(f32::INFINITY, f32::min);
    if pixel.is_finite() && pixel > 0.0 {
        pixel
    } else {
        bounds.radius
    }
}

/// `--lod`'s value from text: auto, off, or a whole number of triangles, 1 or more.
pub fn parse(text: &str) -> std::result::Result<Lod, String> {
    match text.trim() {
        "auto" => Ok(Lod::Auto),
        "off" => Ok(Lod::Off),
        t => match t.parse::<i128>() {
            Ok(n) if (1..=u32::MAX as i128).contains(&n) => Ok(Lod::Triangles(n as u32)),
            Ok(n) => Err(format!("{n} triangles; allowed: auto, off, or a triangle budget from 1 to {}", u32::MAX)),
            Err(_) => Err(format!("{t:?} is not auto, off or a whole number of triangles")),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bounding_sphere_survives_simplification() {
        let mesh = crate::scene::builtin::by_name("torus").expect("builtin torus");
        let s = simplify(&mesh, Some(mesh.triangle_count() / 8), None);
        assert!(s.mesh.triangle_count() <= mesh.triangle_count() / 8);
        let (a, b) = (mesh.bounds(), s.mesh.bounds());
        assert_eq!((a.center, a.radius), (b.center, b.radius));
        assert!(s.mesh.positions.len() < mesh.positions.len(), "unused vertices dropped");
    }

    #[test]
    fn perspective_pixels_grow_with_the_near_distance() {
        let bounds = BoundingSphere::new([0.0; 3], 1.0);
        let view = |zoom: f32| View { camera: CameraParams { zoom, ..Default::default() }, width: 800, height: 600 };
        let camera = Camera::framing(&bounds, &view(1.0).camera, 800, 600);
        // A point on the near plane one pixel up from the centre projects one pixel up.
        let s = view(1.0).pixel_size(&bounds);
        let p = Vec3::new(0.0, s, -camera.near);
        let clip = camera.proj * p.extend(1.0);
        assert!((clip.y / clip.w * 300.0 - 1.0).abs() < 1e-3);
        assert!(view(2.0).pixel_size(&bounds) < s);
    }

    #[test]
    fn parse_takes_the_three_forms_and_says_why_not() {
        assert_eq!(parse("auto"), Ok(Lod::Auto));
        assert_eq!(parse("off"), Ok(Lod::Off));
        assert_eq!(parse("5000"), Ok(Lod::Triangles(5000)));
        assert!(parse("0").unwrap_err().contains("from 1"));
        assert!(parse("-3").unwrap_err().contains("from 1"));
        assert!(parse("foo").unwrap_err().contains("not auto, off"));
    }
}
