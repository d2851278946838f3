//! Vertex normals for a mesh whose file carries none (STL always, OBJ, PLY and glTF often):
//! area-weighted across the faces around a vertex, but split where two faces meet at more
//! than the crease angle (`--crease-angle`), so a cube or a machined part keeps its flat
//! faces and sharp edges instead of being drawn as a rounded blob.
//!
//! Cost: one sort of the 3 T edge records and a union-find over the 3 T corners, so
//! O(T log T) whatever a vertex's valence (a fan of a million triangles around one vertex
//! costs what a million triangles of a grid cost).

use super::mesh::{area_weighted_normals, unit_or_z};
use glam::{DVec3, Vec3};

/// The default crease angle, degrees: faces meeting at more than this are drawn with a
/// sharp edge. A cube's faces (90) and a part's 45-degree chamfers split below 45, while a
/// drilled hole of 32 facets (11.25 between neighbours) stays round above 12. The scans,
/// loaded without their normals and rendered with the defaults at 800x600 against the
/// unsplit normals (examples/crease_angle.rs), differ by more than 1/255 on this share of
/// pixels: dragon 4.8 / 2.4 / 0.89 / 0.000 % at 10 / 20 / 30 / 40 degrees, bunny 13 / 6.5
/// / 2.6 / 0 %, armadillo 9.6 / 5.0 / 1.1 / 0 % (0 at every angle from 40 to 89). 40 is
/// the smallest of those angles within 0.5 % on all three, keeping the most CAD edges.
pub const DEFAULT_CREASE_ANGLE: f32 = 40.0;

/// The largest crease angle: faces meet at 180 degrees at most, so 180 never splits.
pub const MAX_CREASE_ANGLE: f32 = 180.0;

/// Positions, normals and triangles with the normals split at `crease_degrees`: every
/// corner of a face is joined with the corners of its edge neighbours at the same vertex
/// whose face normal is within the angle, and each group of joined corners becomes one
/// vertex with the area-weighted normal of its faces. A vertex whose corners form one
/// group keeps its index (and so a smooth mesh keeps its vertices and order); each further
/// group is a copy of the position appended at the end. 180 (or more) never splits: the
/// area-weighted normals of `area_weighted_normals`, the vertices unchanged. Zero-area
/// faces join nothing (their corners get a vertex of their own).
pub fn split_at_crease(positions: &[Vec3], indices: &[u32], crease_degrees: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<u32>) {
    if crease_degrees >= MAX_CREASE_ANGLE || crease_degrees.is_nan() {
        return (positions.to_vec(), area_weighted_normals(positions, indices), indices.to_vec());
    }
    let triangles = indices.len() / 3;
    let indices = &indices[..triangles * 3];
    // The face normals (twice the area) in f32 as `area_weighted_normals` sums them, so
    // an unsplit vertex gets its normal to the last bit; their directions in f64.
    let face: Vec<Vec3> = indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| positions[t[k] as usize]);
            let n = (b - a).cross(c - a);
            if n.is_finite() {
                n
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    let unit: Vec<DVec3> = face.iter().map(|n| n.as_dvec3().normalize_or_zero()).collect();
    // A small tolerance so that coplanar faces stay joined at 0 despite rounding.
    let min_cos = (crease_degrees.max(0.0) as f64).to_radians().cos() - 1e-9;

    // Every edge once per face that has it: (lower vertex, upper vertex, face), sorted so
    // the faces around an edge are neighbours in the list.
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(indices.len());
    for (t, tri) in indices.chunks_exact(3).enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a != b {
                edges.push((a.min(b), a.max(b), t as u32));
            }
        }
    }
    edges.sort_unstable();

    let mut groups = UnionFind::new(indices.len());
    let corner = |t: u32, v: u32| -> usize {
        let base = 3 * t as usize;
        base + (0..3).find(|&k| indices[base + k] == v).unwrap_or(0)
    };
    for run in edges.chunk_by(|x, y| (x.0, x.1) == (y.0, y.1)) {
        // Each face with the next around the edge (two on a manifold edge; a
        // non-manifold edge chains its faces in index order).
        for pair in run.windows(2) {
            let (s, t) = (pair[0].2, pair[1].2);
            let (us, ut) = (unit[s as usize], unit[t as usize]);
            if us == DVec3::ZERO || ut == DVec3::ZERO || us.dot(ut) < min_cos {
                continue;
            }
            let (a, b) = (pair[0].0, pair[0].1);
            groups.join(corner(s, a), corner(t, a));
            groups.join(corner(s, b), corner(t, b));
        }
    }

    // A vertex for each group: the first group seen at a vertex keeps its index.
    let mut out_positions = positions.to_vec();
    let mut vertex_of_group = vec![u32::MAX; indices.len()];
    let mut taken = vec![false; positions.len()];
    let mut out_indices = Vec::with_capacity(indices.len());
    for (c, &v) in indices.iter().enumerate() {
        let root = groups.root(c);
        if vertex_of_group[root] == u32::MAX {
            vertex_of_group[root] = if !taken[v as usize] {
                taken[v as usize] = true;
                v
            } else {
                out_positions.push(positions[v as usize]);
                (out_positions.len() - 1) as u32
            };
        }
        out_indices.push(vertex_of_group[root]);
    }
    let mut sums = vec![Vec3::ZERO; out_positions.len()];
    for (c, &v) in out_indices.iter().enumerate() {
        sums[v as usize] += face[c / 3];
    }
    let normals = sums.into_iter().map(unit_or_z).collect();
    (out_positions, normals, out_indices)
}

/// Disjoint sets of corners (path halving, union by size): near-constant time per call.
struct UnionFind {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind { parent: (0..n as u32).collect(), size: vec![1; n] }
    }

    fn root(&mut self, mut i: usize) -> usize {
        while self.parent[i] as usize != i {
            let up = self.parent[self.parent[i] as usize];
            self.parent[i] = up;
            i = up as usize;
        }
        i
    }

    fn join(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.root(a), self.root(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a as u32;
        self.size[a] += self.size[b];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube of 8 shared vertices and 12 triangles (outward winding).
    fn cube() -> (Vec<Vec3>, Vec<u32>) {
        let p = (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32)).collect();
        #[rustfmt::skip]
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let indices = quads.iter().flat_map(|q| [q[0], q[1], q[2], q[0], q[2], q[3]]).collect();
        (p, indices)
    }

    #[test]
    fn a_cube_splits_into_flat_faces_below_ninety_degrees() {
        let (p, i) = cube();
        let (positions, normals, indices) = split_at_crease(&p, &i, 40.0);
        // Each corner vertex is split into the three faces meeting there: 24 vertices.
        assert_eq!(positions.len(), 24);
        for tri in indices.chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| positions[tri[k] as usize]);
            let face = (b - a).cross(c - a).normalize();
            for k in 0..3 {
                assert!(normals[tri[k] as usize].distance(face) < 1e-6, "{:?} vs {face:?}", normals[tri[k] as usize]);
            }
        }
        // Above ninety degrees (and at 180) it stays one smooth vertex per corner.
        assert_eq!(split_at_crease(&p, &i, 91.0).0.len(), 8);
        let (_, smooth, _) = split_at_crease(&p, &i, 180.0);
        assert_eq!(smooth, area_weighted_normals(&p, &i));
    }

    #[test]
    fn a_fine_cylinder_stays_smooth_and_keeps_its_vertex_numbers() {
        // A band of 32 facets: neighbours meet at 11.25 degrees.
        let n = 32u32;
        let mut p = Vec::new();
        for k in 0..n {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            p.push(Vec3::new(a.cos(), a.sin(), 0.0));
            p.push(Vec3::new(a.cos(), a.sin(), 1.0));
        }
        let mut i = Vec::new();
        for k in 0..n {
            let (a, b, c, d) = (2 * k, 2 * k + 1, 2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1);
            i.extend([a, c, d, a, d, b]);
        }
        let (positions, normals, indices) = split_at_crease(&p, &i, 20.0);
        assert_eq!(positions.len(), p.len());
        assert_eq!(indices, i);
        assert_eq!(normals, area_weighted_normals(&p, &i));
        assert_eq!(split_at_crease(&p, &i, 10.0).0.len(), 4 * n as usize);
    }

    #[test]
    fn a_split_cube_keeps_a_sane_mesh_curvature() {
        // mesh_curvature welds the split corners by position: every corner stays convex
        // (negative) and close to its value on the unsplit cube.
        let (p, i) = cube();
        let mesh = |(positions, normals, indices): (Vec<Vec3>, Vec<Vec3>, Vec<u32>)| crate::scene::Mesh {
            positions,
            normals,
            indices,
            ..Default::default()
        };
        let split = mesh(split_at_crease(&p, &i, 40.0));
        let smooth = mesh(split_at_crease(&p, &i, 180.0));
        let (ks, k0) = (
            crate::scene::mesh_curvature::mean_curvature_sum(&split),
            crate::scene::mesh_curvature::mean_curvature_sum(&smooth),
        );
        for (v, position) in split.positions.iter().enumerate() {
            let at = smooth.positions.iter().position(|q| q == position).unwrap();
            assert!(
                ks[v] < 0.0 && (ks[v] - k0[at]).abs() <= 0.25 * k0[at].abs(),
                "{position:?}: {} vs {}",
                ks[v],
                k0[at]
            );
        }
    }
}
