//! Triangles that draw nothing, dropped once at load: degenerate ones (a corner repeated,
//! or three corners on one line: zero area) and exact duplicates (the same three corner
//! positions in the same winding as an earlier triangle). Neither covers a pixel the
//! others do not, and a file of one triangle repeated gives its three vertices a valence
//! in the hundreds of thousands, which every step after the load pays for.

use super::mesh::Mesh;
use std::collections::HashSet;

/// How many triangles the load dropped, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Dropped {
    /// A repeated corner, or zero area.
    pub degenerate: usize,
    /// The same corner positions, in the same winding, as an earlier triangle.
    pub duplicate: usize,
}

impl Dropped {
    /// The CLI's line ("dropped 2 degenerate and 5 duplicate triangles"), or None when
    /// nothing was dropped.
    pub fn line(&self) -> Option<String> {
        if self.degenerate == 0 && self.duplicate == 0 {
            return None;
        }
        Some(format!(
            "dropped {} degenerate (zero-area) and {} duplicate triangles at load",
            self.degenerate, self.duplicate
        ))
    }
}

/// Drops `mesh`'s degenerate and duplicate triangles in place (the vertices stay), the
/// others keeping their order; returns the counts. O(T) expected (one hash set).
pub fn drop_degenerate_and_duplicate(mesh: &mut Mesh) -> Dropped {
    let mut dropped = Dropped::default();
    let mut seen: HashSet<[[u32; 3]; 3]> = HashSet::with_capacity(mesh.triangle_count());
    let mut kept = Vec::with_capacity(mesh.indices.len());
    for tri in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]];
        let p = [a, b, c].map(|i| mesh.positions[i as usize]);
        let cross = (p[1].as_dvec3() - p[0].as_dvec3()).cross(p[2].as_dvec3() - p[0].as_dvec3());
        if a == b || b == c || a == c || cross == glam::DVec3::ZERO {
            dropped.degenerate += 1;
            continue;
        }
        // The corners by position (+0 and -0 alike), rotated to start at the smallest, so
        // a triangle listed from another corner is the same key; the winding is kept.
        let key = p.map(|v| v.to_array().map(|x| (x + 0.0).to_bits()));
        let first = (0..3).min_by_key(|&k| key[k]).unwrap_or(0);
        let key = [key[first], key[(first + 1) % 3], key[(first + 2) % 3]];
        if !seen.insert(key) {
            dropped.duplicate += 1;
            continue;
        }
        kept.extend([a, b, c]);
    }
    mesh.indices = kept;
    dropped
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn degenerate_and_repeated_triangles_go_and_the_rest_keep_their_order() {
        let mut mesh = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X * 2.0, Vec3::X],
            normals: vec![Vec3::Z; 5],
            #[rustfmt::skip]
            indices: vec![
                0, 1, 2, // kept
                0, 0, 1, // a repeated corner
                0, 1, 3, // on one line
                1, 2, 0, // the first from another corner
                4, 2, 0, // the first again through a vertex at the same position
                0, 2, 1, // the first's opposite winding: kept
                1, 3, 2, // kept
            ],
            ..Default::default()
        };
        let dropped = drop_degenerate_and_duplicate(&mut mesh);
        assert_eq!(dropped, Dropped { degenerate: 2, duplicate: 2 });
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 1, 1, 3, 2]);
        assert!(dropped.line().unwrap().contains("2 degenerate (zero-area) and 2 duplicate"));
        assert_eq!(Dropped::default().line(), None);
    }
}
