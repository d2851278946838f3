//! The analytic scenes: each surface as an implicit function F(p) = 0 with its analytic
//! gradient and Hessian (from which truth.rs takes every curvature), the part of F = 0 that
//! the mesh covers, and its tessellation at two densities with exact normals.
//!
//! The gradient points out of the surface, toward the side a camera sees (out of closed
//! shapes, +z for height fields), so with the curvature of truth.rs a convex cap toward
//! the camera is negative, as the paper's convention wants.

use crate::scene::builtin;
use crate::scene::mesh::{area_weighted_normals, Mesh};
use glam::{DMat3, DVec3, Vec3};
use std::f64::consts::{PI, TAU};

/// A height field z = f(x, y) over [-half, half]^2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Height {
    /// f = (x^2 / a - y^2 / b) / 2: a saddle whose mean curvature keeps one sign over the
    /// patch (1/a - 1/b at the centre), so a relative error is defined everywhere.
    Saddle {
        /// Radius of curvature along x (concave).
        a: f64,
        /// Radius of curvature along y (convex).
        b: f64,
    },
    /// f = amp sin(freq x) sin(freq y): bumps and dimples, both signs.
    Sine {
        /// Amplitude.
        amp: f64,
        /// Angular frequency.
        freq: f64,
    },
}

impl Height {
    /// f, its gradient (f_x, f_y) and Hessian (f_xx, f_xy, f_yy) at (x, y).
    fn eval(&self, x: f64, y: f64) -> (f64, [f64; 2], [f64; 3]) {
        match *self {
            Height::Saddle { a, b } => ((x * x / a - y * y / b) * 0.5, [x / a, -y / b], [1.0 / a, 0.0, -1.0 / b]),
            Height::Sine { amp, freq: w } => {
                let (sx, cx) = (w * x).sin_cos();
                let (sy, cy) = (w * y).sin_cos();
                let w2 = w * w;
                (
                    amp * sx * sy,
                    [amp * w * cx * sy, amp * w * sx * cy],
                    [-amp * w2 * sx * sy, amp * w2 * cx * cy, -amp * w2 * sx * sy],
                )
            }
        }
    }

    /// The largest |f| on the patch.
    fn max_abs(&self, half: f64) -> f64 {
        match *self {
            Height::Saddle { a, b } => half * half * 0.5 * (1.0 / a).max(1.0 / b),
            Height::Sine { amp, .. } => amp,
        }
    }
}

/// An analytic surface, in the model's (world) coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// |p|^2 - r^2.
    Sphere {
        /// Radius.
        r: f64,
    },
    /// sum (p_i / a_i)^2 - 1, poles on y as the UV sphere.
    Ellipsoid {
        /// Semi-axes along x, y, z.
        axes: [f64; 3],
    },
    /// x^2 + z^2 - r^2 for |y| <= height / 2 (the side wall; its flat caps are not part
    /// of the analytic surface, and pixels on them are left out).
    Cylinder {
        /// Radius.
        r: f64,
        /// Length along y.
        height: f64,
    },
    /// (|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2): a torus around the z axis.
    Torus {
        /// Radius of the tube's centre circle.
        major: f64,
        /// Radius of the tube.
        minor: f64,
    },
    /// z - f(x, y) for |x|, |y| <= half.
    HeightField {
        /// f.
        height: Height,
        /// Half the side of the square patch.
        half: f64,
    },
}

/// F, its gradient and its Hessian at a point.
#[derive(Clone, Copy, Debug)]
pub struct Implicit {
    /// F(p).
    pub value: f64,
    /// grad F(p), pointing out of the surface.
    pub gradient: DVec3,
    /// The Hessian of F at p.
    pub hessian: DMat3,
}

impl Surface {
    /// F, grad F and Hess F at `p`.
    pub fn implicit(&self, p: DVec3) -> Implicit {
        let diag = |d: DVec3| DMat3::from_diagonal(d);
        match *self {
            Surface::Sphere { r } => {
                Implicit { value: p.length_squared() - r * r, gradient: 2.0 * p, hessian: diag(DVec3::splat(2.0)) }
            }
            Surface::Ellipsoid { axes } => {
                let inv2 = DVec3::from(axes).powf(-2.0);
                Implicit {
                    value: (p * p * inv2).element_sum() - 1.0,
                    gradient: 2.0 * p * inv2,
                    hessian: diag(2.0 * inv2),
                }
            }
            Surface::Cylinder { r, .. } => Implicit {
                value: p.x * p.x + p.z * p.z - r * r,
                gradient: DVec3::new(2.0 * p.x, 0.0, 2.0 * p.z),
                hessian: diag(DVec3::new(2.0, 0.0, 2.0)),
            },
            Surface::Torus { major, minor } => {
                let q = p.length_squared() + major * major - minor * minor;
                let m2 = 4.0 * major * major;
                let planar = DVec3::new(p.x, p.y, 0.0);
                let outer = DMat3::from_cols(p * p.x, p * p.y, p * p.z);
                Implicit {
                    value: q * q - m2 * planar.length_squared(),
                    gradient: 4.0 * q * p - 2.0 * m2 * planar,
                    hessian: diag(DVec3::splat(4.0 * q)) + outer * 8.0 - diag(DVec3::new(2.0 * m2, 2.0 * m2, 0.0)),
                }
            }
            Surface::HeightField { height, .. } => {
                let (f, [fx, fy], [fxx, fxy, fyy]) = height.eval(p.x, p.y);
                Implicit {
                    value: p.z - f,
                    gradient: DVec3::new(-fx, -fy, 1.0),
                    hessian: DMat3::from_cols(DVec3::new(-fxx, -fxy, 0.0), DVec3::new(-fxy, -fyy, 0.0), DVec3::ZERO),
                }
            }
        }
    }

    /// Whether a point of F = 0 belongs to the part the mesh covers.
    pub fn in_domain(&self, p: DVec3) -> bool {
        match *self {
            Surface::Cylinder { height, .. } => p.y.abs() <= height * 0.5,
            Surface::HeightField { half, .. } => p.x.abs() <= half && p.y.abs() <= half,
            _ => true,
        }
    }

    /// A sphere (centre, radius) that holds the covered part of the surface.
    pub fn bound(&self) -> (DVec3, f64) {
        match *self {
            Surface::Sphere { r } => (DVec3::ZERO, r),
            Surface::Ellipsoid { axes } => (DVec3::ZERO, axes.iter().cloned().fold(0.0, f64::max)),
            Surface::Cylinder { r, height } => (DVec3::ZERO, (r * r + height * height * 0.25).sqrt()),
            Surface::Torus { major, minor } => (DVec3::ZERO, major + minor),
            Surface::HeightField { height, half } => {
                (DVec3::ZERO, (2.0 * half * half + height.max_abs(half).powi(2)).sqrt())
            }
        }
    }

    /// The smallest radius of curvature or feature size: ray marching steps at most a
    /// fraction of it so it cannot step over a part of the surface.
    pub fn feature_size(&self) -> f64 {
        match *self {
            Surface::Sphere { r } => r,
            Surface::Ellipsoid { axes } => axes.iter().cloned().fold(f64::INFINITY, f64::min),
            Surface::Cylinder { r, .. } => r,
            Surface::Torus { minor, .. } => minor,
            Surface::HeightField { height: Height::Saddle { a, b }, .. } => a.min(b),
            Surface::HeightField { height: Height::Sine { freq, amp }, .. } => (PI / freq).min(amp * 4.0),
        }
    }

    /// The tessellation with `cells` quads along its longer parameter (and in proportion
    /// along the other), exact normals.
    pub fn mesh(&self, cells: u32) -> Mesh {
        let f32v = |v: DVec3| v.as_vec3();
        match *self {
            Surface::Sphere { r } => builtin::sphere(r as f32, cells, cells / 2),
            Surface::Ellipsoid { axes } => {
                let a = DVec3::from(axes);
                builtin::grid(cells, cells / 2, |u, v| {
                    let (theta, phi) = (v as f64 * PI, u as f64 * TAU);
                    let d = DVec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
                    let p = d * a;
                    (f32v(p), f32v(p / (a * a)))
                })
            }
            Surface::Cylinder { r, height } => builtin::cylinder(r as f32, height as f32, cells),
            Surface::Torus { major, minor } => builtin::torus(major as f32, minor as f32, cells, cells / 4),
            Surface::HeightField { height, half } => builtin::grid(cells, cells, |u, v| {
                let (x, y) = ((u as f64 * 2.0 - 1.0) * half, (v as f64 * 2.0 - 1.0) * half);
                let (f, [fx, fy], _) = height.eval(x, y);
                (f32v(DVec3::new(x, y, f)), f32v(DVec3::new(-fx, -fy, 1.0)))
            }),
        }
    }
}

/// A deterministic value in [-1, 1] for a position (a hash of its bits, so vertices that
/// coincide, as on a UV grid's seam, get the same value).
fn hash_position(p: Vec3) -> f64 {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    for c in p.to_array() {
        // -0.0 and 0.0 hash alike.
        let bits = if c == 0.0 { 0 } else { c.to_bits() } as u64;
        x = (x ^ bits).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 31;
    }
    x = x.wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
}

/// `mesh` with every vertex moved along its normal by `amplitude` times a value uniform
/// in [-1, 1] (the same for vertices at the same place), normals recomputed from the
/// displaced triangles and shared by coincident vertices (no seam).
pub fn displaced(mesh: &Mesh, amplitude: f64) -> Mesh {
    let positions: Vec<Vec3> = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .map(|(&p, &n)| p + n * (amplitude * hash_position(p)) as f32)
        .collect();
    // Weld coincident vertices (by their undisplaced position) for the normals.
    let mut slot = std::collections::HashMap::new();
    let mut welded = Vec::with_capacity(positions.len());
    let mut unique = Vec::new();
    for (p, &d) in mesh.positions.iter().zip(&positions) {
        let key = p.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let next = unique.len() as u32;
        let k = *slot.entry(key).or_insert_with(|| {
            unique.push(d);
            next
        });
        welded.push(k);
    }
    let indices: Vec<u32> = mesh.indices.iter().map(|&i| welded[i as usize]).collect();
    let normals = area_weighted_normals(&unique, &indices);
    Mesh {
        normals: welded.iter().map(|&k| normals[k as usize]).collect(),
        positions,
        indices: mesh.indices.clone(),
        origin: mesh.origin,
    }
}

/// One analytic scene: a surface, its mesh densities, and noise.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Its name in the results.
    pub name: &'static str,
    /// The surface.
    pub surface: Surface,
    /// Cells of the fine tessellation at an image 600 pixels high (triangles about a
    /// pixel wide; `cells` scales it with the image).
    pub fine: u32,
    /// Cells of the coarse tessellation (triangles several pixels wide: faceting).
    pub coarse: u32,
    /// |k1 + k2| (per view unit) below which a pixel's sign and relative error are not
    /// counted: a tenth of the scene's typical curvature sum.
    pub threshold: f64,
}

impl Scene {
    /// The cells of a tessellation for an image `height` pixels high: the fine one in
    /// proportion to the image (no more triangles than it resolves), the coarse one fixed.
    pub fn cells(&self, density: Density, height: u32) -> u32 {
        match density {
            Density::Fine => ((self.fine as f64 * height as f64 / 600.0 / 8.0).round() as u32).max(4) * 8,
            Density::Coarse => self.coarse,
        }
    }

    /// The mesh with `cells` (`Scene::cells`), displaced by `noise` (a fraction of the
    /// feature size).
    pub fn mesh(&self, cells: u32, noise: f64) -> Mesh {
        let mesh = self.surface.mesh(cells);
        if noise > 0.0 {
            displaced(&mesh, noise * self.surface.feature_size())
        } else {
            mesh
        }
    }
}

/// Which tessellation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Density {
    /// Sub-pixel triangles.
    Fine,
    /// Faceted.
    Coarse,
}

/// Every analytic scene.
pub fn all() -> Vec<Scene> {
    vec![
        Scene { name: "sphere", surface: Surface::Sphere { r: 1.0 }, fine: 512, coarse: 48, threshold: 0.2 },
        Scene {
            name: "ellipsoid",
            surface: Surface::Ellipsoid { axes: [1.3, 0.9, 0.6] },
            fine: 512,
            coarse: 48,
            threshold: 0.25,
        },
        Scene {
            name: "cylinder",
            surface: Surface::Cylinder { r: 1.0, height: 3.0 },
            fine: 1024,
            coarse: 48,
            threshold: 0.1,
        },
        Scene {
            name: "torus",
            surface: Surface::Torus { major: 1.0, minor: 0.4 },
            fine: 1024,
            coarse: 64,
            threshold: 0.3,
        },
        Scene {
            name: "saddle",
            surface: Surface::HeightField { height: Height::Saddle { a: 1.0, b: 2.5 }, half: 1.0 },
            fine: 256,
            coarse: 24,
            threshold: 0.05,
        },
        Scene {
            name: "sine",
            surface: Surface::HeightField { height: Height::Sine { amp: 0.08, freq: TAU }, half: 1.0 },
            fine: 384,
            coarse: 48,
            threshold: 0.5,
        },
    ]
}

/// The scene called `name`.
pub fn by_name(name: &str) -> Option<Scene> {
    all().into_iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// grad F and Hess F against central differences of F and of grad F.
    #[test]
    fn gradients_and_hessians_match_finite_differences() {
        let points = [DVec3::new(0.3, -0.5, 0.7), DVec3::new(-0.8, 0.2, 0.35), DVec3::new(0.1, 0.9, -0.4)];
        for scene in all() {
            let s = scene.surface;
            for &p in &points {
                let h = 1e-5;
                let at = |d: DVec3| s.implicit(p + d);
                let here = at(DVec3::ZERO);
                for axis in 0..3 {
                    let mut e = DVec3::ZERO;
                    e[axis] = h;
                    let (a, b) = (at(e), at(-e));
                    let dv = (a.value - b.value) / (2.0 * h);
                    let scale = here.gradient.length().max(1.0);
                    assert!((dv - here.gradient[axis]).abs() < 1e-6 * scale, "{}: dF/dx{axis}", scene.name);
                    let dg = (a.gradient - b.gradient) / (2.0 * h);
                    let col = here.hessian.col(axis);
                    assert!((dg - col).length() < 1e-5 * scale, "{}: Hessian column {axis}: {dg} vs {col}", scene.name);
                }
            }
        }
    }

    #[test]
    fn meshes_lie_on_their_surfaces_with_outward_normals() {
        for scene in all() {
            let mesh = scene.mesh(scene.coarse, 0.0);
            mesh.validate().unwrap();
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let p = p.as_dvec3();
                let f = scene.surface.implicit(p);
                let on_cap = matches!(scene.surface, Surface::Cylinder { .. }) && n.y.abs() > 0.5;
                if on_cap {
                    continue;
                }
                // F is not a distance: scale by the gradient (first-order distance).
                assert!(f.value.abs() / f.gradient.length() < 1e-5, "{}: {p} is off the surface", scene.name);
                assert!(f.gradient.normalize().dot(n.as_dvec3()) > 0.999, "{}: normal at {p}", scene.name);
            }
        }
    }

    #[test]
    fn displacement_moves_by_at_most_the_amplitude_and_keeps_seams_closed() {
        let scene = by_name("sphere").unwrap();
        let mesh = scene.mesh(scene.coarse, 0.0);
        let noisy = scene.mesh(scene.coarse, 0.01);
        let mut moved = 0.0f32;
        for (a, b) in mesh.positions.iter().zip(&noisy.positions) {
            moved = moved.max(a.distance(*b));
        }
        assert!(moved <= 0.01 + 1e-6 && moved > 0.005, "moved {moved}");
        // Vertices that coincided still coincide, with the same normal.
        for i in 0..mesh.positions.len() {
            for j in [i + scene.coarse as usize] {
                if j < mesh.positions.len() && mesh.positions[i] == mesh.positions[j] {
                    assert_eq!(noisy.positions[i], noisy.positions[j]);
                    assert_eq!(noisy.normals[i], noisy.normals[j]);
                }
            }
        }
    }
}
