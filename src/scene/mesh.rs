//! A triangle mesh as the G-buffer pass draws it: world-space positions, unit normals and
//! u32 indices, three per triangle. Nothing reaches the GPU without `validate`.

use glam::{DVec3, Mat3, Mat4, Vec3};

#[derive(Clone, Debug, Default)]
/// A validated triangle mesh.
pub struct Mesh {
    /// Relative to `origin`.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per position.
    pub normals: Vec<Vec3>,
    /// Three per triangle.
    pub indices: Vec<u32>,
    /// Where the positions' zero lies in the model's own coordinates. The glTF loader
    /// recentres each scene on its bounding box (in f64) so that a model far from the
    /// origin keeps its detail in f32; the camera frames the bounding sphere, so this
    /// changes nothing on screen. Zero for the builtin meshes.
    pub origin: DVec3,
}

/// The largest coordinate `validate` lets through: squared distances (the bounding
/// sphere, lengths in the shaders) must stay finite in f32, whose largest value is 3.4e38.
pub const MAX_COORDINATE: f32 = 1e18;

/// The smallest-effort bounding sphere: the box centre and the farthest vertex from it;
/// and the vertices themselves, which tight framing fits (camera.rs).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BoundingSphere {
    /// The centre.
    pub center: [f32; 3],
    /// The radius.
    pub radius: f32,
    /// The mesh's positions (shared, not copied, by every clone), for `Framing::Tight`;
    /// None for a sphere given alone, which tight framing then frames as a sphere.
    #[serde(skip)]
    pub points: Option<std::sync::Arc<[Vec3]>>,
}

impl BoundingSphere {
    /// A sphere alone, without the points of a mesh.
    pub fn new(center: [f32; 3], radius: f32) -> BoundingSphere {
        BoundingSphere { center, radius, points: None }
    }
}

impl Mesh {
    /// Triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Checks what the GPU relies on: whole triangles, indices inside the vertex buffer,
    /// finite positions, unit normals, at least one triangle.
    pub fn validate(&self) -> Result<(), String> {
        if self.indices.is_empty() {
            return Err("the mesh has no triangles".into());
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(format!("{} indices is not a whole number of triangles", self.indices.len()));
        }
        if self.normals.len() != self.positions.len() {
            return Err(format!("{} normals for {} positions", self.normals.len(), self.positions.len()));
        }
        if self.positions.len() > u32::MAX as usize {
            return Err("more vertices than u32 indices can address".into());
        }
        let count = self.positions.len() as u32;
        if let Some((i, &index)) = self.indices.iter().enumerate().find(|(_, &v)| v >= count) {
            return Err(format!("index {i} is {index}, past the {count} vertices"));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("position {i} is not finite"));
        }
        if let Some(i) = self.positions.iter().position(|p| p.abs().max_element() > MAX_COORDINATE) {
            return Err(format!(
                "position {i} lies {:e} units from the origin, past the {MAX_COORDINATE:e} whose squares f32 can hold (a huge scale?)",
                self.positions[i].abs().max_element()
            ));
        }
        if let Some(i) = self.normals.iter().position(|n| !n.is_finite() || (n.length() - 1.0).abs() > 1e-3) {
            return Err(format!("normal {i} is not a unit vector"));
        }
        Ok(())
    }

    /// The bounding sphere.
    pub fn bounds(&self) -> BoundingSphere {
        let (lo, hi) = self
            .positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let center = if self.positions.is_empty() { Vec3::ZERO } else { (lo + hi) * 0.5 };
        let radius = self.positions.iter().map(|p| p.distance(center)).fold(0.0f32, f32::max);
        BoundingSphere {
            center: center.to_array(),
            radius: if radius > 0.0 { radius } else { 1.0 },
            points: Some(self.positions.as_slice().into()),
        }
    }

    /// Appends `other` transformed by `transform` (normals by its inverse transpose).
    /// A mirroring transform flips the winding so front faces stay front faces.
    pub fn append_transformed(&mut self, other: &Mesh, transform: Mat4) {
        let base = self.positions.len() as u32;
        let normal_matrix = Mat3::from_mat4(transform).inverse().transpose();
        self.positions.extend(other.positions.iter().map(|&p| transform.transform_point3(p)));
        self.normals.extend(other.normals.iter().map(|&n| unit_or_z(normal_matrix * n)));
        let mirrored = Mat3::from_mat4(transform).determinant() < 0.0;
        for tri in other.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0] + base, tri[1] + base, tri[2] + base];
            if mirrored {
                self.indices.extend([a, c, b]);
            } else {
                self.indices.extend([a, b, c]);
            }
        }
    }
}

/// `v` normalized; (0, 0, 1) where it has no direction, so degenerate input still yields
/// a unit normal.
pub fn unit_or_z(v: Vec3) -> Vec3 {
    let n = v.normalize_or_zero();
    if n == Vec3::ZERO {
        Vec3::Z
    } else {
        n
    }
}

/// The same triangles in meshoptimizer's vertex-cache order (Forsyth-style: triangles that
/// share vertices drawn close together, so a post-transform cache shades each vertex fewer
/// times); with `overdraw_and_fetch` also reordered front-to-back-ish within cache-friendly
/// clusters (threshold 1.05) and the vertices renumbered in first-use order (sequential
/// fetches). Each triangle keeps its winding (meshoptimizer rotates, never flips, a triangle).
///
/// meshoptimizer's scoring optimizer revisits every triangle around each vertex in its
/// cache after each triangle it emits, so its cost grows with the square of the valence
/// (a fan of 160 000 triangles around one vertex: 63 s). Where the corners' mean valence
/// passes `MAX_MEAN_VALENCE` the linear FIFO optimizer (Tipsify, cache of 16) orders the
/// triangles instead, so the cost stays linear in the triangles whatever the valence.
pub fn vertex_cache_order(mesh: &Mesh, overdraw_and_fetch: bool) -> Mesh {
    let vertex_count = mesh.positions.len();
    let mut indices = if mean_corner_valence(&mesh.indices, vertex_count) <= MAX_MEAN_VALENCE {
        meshopt::optimize_vertex_cache(&mesh.indices, vertex_count)
    } else {
        meshopt::optimize_vertex_cache_fifo(&mesh.indices, vertex_count, 16)
    };
    if !overdraw_and_fetch {
        return Mesh { indices, ..mesh.clone() };
    }
    let positions: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    meshopt::optimize_overdraw_in_place_decoder(&mut indices, &positions, 1.05);
    // remap[old] = new, or u32::MAX for a vertex no triangle uses (dropped).
    let remap = meshopt::optimize_vertex_fetch_remap(&indices, vertex_count);
    let kept = remap.iter().filter(|&&r| r != u32::MAX).count();
    let (mut new_positions, mut new_normals) = (vec![Vec3::ZERO; kept], vec![Vec3::ZERO; kept]);
    for (old, &new) in remap.iter().enumerate() {
        if new != u32::MAX {
            new_positions[new as usize] = mesh.positions[old];
            new_normals[new as usize] = mesh.normals[old];
        }
    }
    for i in &mut indices {
        *i = remap[*i as usize];
    }
    Mesh { positions: new_positions, normals: new_normals, indices, origin: mesh.origin }
}

/// The mean valence seen from a corner above which `vertex_cache_order` uses the linear
/// optimizer and `lod` keeps the mesh (meshoptimizer's scoring optimizer and simplifier
/// cost about this much per triangle): a closed mesh of even triangles has 6, a UV sphere's poles raise it by
/// 2 segments^2 / 3 T (0.7 for the builtin sphere), and a fan of T triangles around one
/// vertex has about T / 3.
pub const MAX_MEAN_VALENCE: f64 = 64.0;

/// The mean over the corners of their vertex's valence (the triangles at it):
/// sum(valence^2) / 3 T. Indices past `vertex_count` are not counted.
pub fn mean_corner_valence(indices: &[u32], vertex_count: usize) -> f64 {
    let mut valence = vec![0u64; vertex_count];
    for &i in indices {
        if let Some(v) = valence.get_mut(i as usize) {
            *v += 1;
        }
    }
    let squares: f64 = valence.iter().map(|&v| (v * v) as f64).sum();
    squares / indices.len().max(1) as f64
}

/// Area-weighted vertex normals: each triangle adds its unnormalized cross product (twice
/// its area times its normal) to its three vertices. Zero-area triangles add nothing.
pub fn area_weighted_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        if n.is_finite() {
            sums[a] += n;
            sums[b] += n;
            sums[c] += n;
        }
    }
    sums.into_iter().map(unit_or_z).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_weighting_favours_the_larger_triangle() {
        // Two triangles share vertex 0: a large one in the xy plane, a small one in xz.
        let positions = vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 0.0, -0.1)];
        let indices = vec![0, 1, 2, 0, 3, 1];
        let n = area_weighted_normals(&positions, &indices);
        let expected = (Vec3::new(0.0, 0.0, 4.0) + Vec3::new(0.0, -0.2, 0.0)).normalize();
        assert!(n[0].distance(expected) < 1e-6, "{:?}", n[0]);
        assert!(n[2].distance(Vec3::Z) < 1e-6);
    }

    #[test]
    fn degenerate_triangles_give_unit_normals() {
        let positions = vec![Vec3::ZERO, Vec3::ZERO, Vec3::X];
        let n = area_weighted_normals(&positions, &[0, 1, 2]);
        assert!(n.iter().all(|v| (v.length() - 1.0).abs() < 1e-6));
    }

    #[test]
    fn validation_rejects_out_of_range_indices() {
        let mesh = Mesh {
            positions: vec![Vec3::ZERO; 3],
            normals: vec![Vec3::Z; 3],
            indices: vec![0, 1, 3],
            ..Default::default()
        };
        assert!(mesh.validate().unwrap_err().contains("past the 3 vertices"));
    }

    #[test]
    fn mirroring_flips_the_winding() {
        let tri = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::Z; 3],
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        let mut out = Mesh::default();
        out.append_transformed(&tri, Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        assert_eq!(out.indices, vec![0, 2, 1]);
        assert!(out.normals[0].distance(Vec3::Z) < 1e-6);
    }
}
