//! What the OBJ, PLY and STL readers share: the file read within the size limit, geometry
//! gathered in f64 with every polygon split into a fan, then checked, given area-weighted
//! normals split at the crease angle when the file has none, and recentred on its bounding box before it becomes
//! f32 (as the glTF loader does), so that scans far from the origin keep their detail.

use super::mesh::{unit_or_z, Mesh, MAX_COORDINATE};
use super::normals::split_at_crease;
use super::Limits;
use glam::{DVec3, Vec3};
use std::path::Path;

/// A reader's result: the message becomes `model PATH: MESSAGE`.
pub type LoadResult<T> = Result<T, String>;

/// Reads `path` whole, refusing a file over `--max-model-size` before reading it.
pub fn read_file(path: &Path, limits: &Limits) -> LoadResult<Vec<u8>> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > limits.max_file_bytes() {
        return Err(format!("the file is {size} bytes; --max-model-size is {} MiB", limits.max_file_mib));
    }
    std::fs::read(path).map_err(|e| e.to_string())
}

/// Positions (f64), optional per-vertex normals and triangles, as a reader finds them.
pub struct Gathered {
    /// Positions, f64, in the file's frame.
    pub positions: Vec<DVec3>,
    /// One per position when the file has them; computed (split at the crease) otherwise.
    pub normals: Option<Vec<Vec3>>,
    indices: Vec<u32>,
    max_triangles: u64,
    crease_degrees: f32,
}

impl Gathered {
    /// Nothing gathered yet; `add_polygon` refuses to go past `limits.max_triangles`, and
    /// `finish` splits the normals it computes at `crease_degrees`.
    pub fn new(limits: &Limits, crease_degrees: f32) -> Self {
        Gathered {
            positions: Vec::new(),
            normals: None,
            indices: Vec::new(),
            max_triangles: limits.max_triangles,
            crease_degrees,
        }
    }

    /// The triangles added so far.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Adds a polygon as a fan around its first corner (a convex polygon's triangulation,
    /// as every reader of these formats does it); fewer than 3 corners is an error. The
    /// corners are checked against the positions in `finish`, once all are read.
    pub fn add_polygon(&mut self, corners: &[u32]) -> LoadResult<()> {
        if corners.len() < 3 {
            return Err(format!("a face of {} corners (a face needs at least 3)", corners.len()));
        }
        let total = self.triangle_count() as u64 + corners.len() as u64 - 2;
        if total > self.max_triangles {
            return Err(format!("more than --max-triangles {} triangles", self.max_triangles));
        }
        for k in 1..corners.len() - 1 {
            self.indices.extend([corners[0], corners[k], corners[k + 1]]);
        }
        Ok(())
    }

    /// The checked mesh: indices inside the positions, finite values, coordinates within
    /// what f32 squares can hold after recentring, unit normals.
    pub fn finish(self) -> LoadResult<Mesh> {
        if self.indices.is_empty() {
            return Err("the file has no triangles".into());
        }
        let count = u32::try_from(self.positions.len()).map_err(|_| "more vertices than u32 indices address")?;
        if let Some((i, &v)) = self.indices.iter().enumerate().find(|(_, &v)| v >= count) {
            return Err(format!("triangle {} names vertex {v}, past the {count} vertices", i / 3));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("vertex {i} is not finite"));
        }
        let (lo, hi) = self
            .positions
            .iter()
            .fold((DVec3::splat(f64::MAX), DVec3::splat(f64::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let origin = (lo + hi) * 0.5;
        if let Some(i) = self.positions.iter().position(|&p| (p - origin).abs().max_element() > MAX_COORDINATE as f64) {
            return Err(format!(
                "vertex {i} lies {:e} units from the model's centre, past the {MAX_COORDINATE:e} whose squares f32 can hold",
                (self.positions[i] - origin).abs().max_element()
            ));
        }
        let positions: Vec<Vec3> = self.positions.iter().map(|&p| (p - origin).as_vec3()).collect();
        let (positions, normals, indices) = match self.normals {
            Some(normals) => {
                if normals.len() != positions.len() {
                    return Err(format!("{} normals for {} vertices", normals.len(), positions.len()));
                }
                if let Some(i) = normals.iter().position(|n| !n.is_finite()) {
                    return Err(format!("normal {i} is not finite"));
                }
                (positions, normals.into_iter().map(unit_or_z).collect(), self.indices)
            }
            None => split_at_crease(&positions, &self.indices, self.crease_degrees),
        };
        let mesh = Mesh { positions, normals, indices, origin };
        mesh.validate()?;
        Ok(mesh)
    }
}

/// Merges vertices with bit-identical positions (-0 and +0 alike), for formats that store
/// every triangle's corners apart (STL): without it, each triangle would get its own flat
/// normal and the surface would shade faceted. Returns the index of `p`.
#[derive(Default)]
pub struct Welder {
    seen: std::collections::HashMap<[u64; 3], u32>,
}

impl Welder {
    /// An empty welder.
    pub fn new() -> Self {
        Self::default()
    }

    /// The index of `p` in `positions`, appending it when it is new.
    pub fn index(&mut self, positions: &mut Vec<DVec3>, p: DVec3) -> LoadResult<u32> {
        let key = [p.x, p.y, p.z].map(|c| (c + 0.0).to_bits());
        if let Some(&i) = self.seen.get(&key) {
            return Ok(i);
        }
        let i = u32::try_from(positions.len()).map_err(|_| "more vertices than u32 indices address")?;
        positions.push(p);
        self.seen.insert(key, i);
        Ok(i)
    }
}

/// Parses a finite number (Rust's parser also takes "nan" and "inf", which are refused).
pub fn parse_finite(token: &str) -> LoadResult<f64> {
    let v: f64 = token.parse().map_err(|_| format!("{token:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{token:?} is not a finite number"));
    }
    Ok(v)
}

/// Calls `each` with every line of `bytes` (1-based number, text without the line end),
/// refusing a line that is not UTF-8 with its number.
pub fn for_each_line(bytes: &[u8], mut each: impl FnMut(usize, &str) -> LoadResult<()>) -> LoadResult<()> {
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let line = std::str::from_utf8(raw).map_err(|_| format!("line {} is not UTF-8 text", n + 1))?;
        each(n + 1, line).map_err(|e| if e.starts_with("line ") { e } else { format!("line {}: {e}", n + 1) })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_become_fans_and_the_limit_counts_their_triangles() {
        let limits = Limits { max_triangles: 3, ..Default::default() };
        let mut g = Gathered::new(&limits, 180.0);
        g.add_polygon(&[0, 1, 2, 3, 4]).unwrap();
        assert_eq!(g.indices, vec![0, 1, 2, 0, 2, 3, 0, 3, 4]);
        assert!(g.add_polygon(&[0, 1, 2]).unwrap_err().contains("--max-triangles 3"));
        assert!(g.add_polygon(&[0, 1]).unwrap_err().contains("2 corners"));
    }

    #[test]
    fn far_models_are_recentred_in_f64() {
        let mut g = Gathered::new(&Limits::default(), 180.0);
        let base = DVec3::new(1e7, -1e7, 3e6);
        g.positions = vec![base, base + DVec3::new(0.25, 0.0, 0.0), base + DVec3::new(0.0, 0.125, 0.0)];
        g.add_polygon(&[0, 1, 2]).unwrap();
        let mesh = g.finish().unwrap();
        // 0.25 and 0.125 are lost in f32 at 1e7 (a step of 1); recentred they survive.
        assert_eq!(mesh.positions[1] - mesh.positions[0], Vec3::new(0.25, 0.0, 0.0));
        assert_eq!(mesh.positions[2] - mesh.positions[0], Vec3::new(0.0, 0.125, 0.0));
        assert!(mesh.normals.iter().all(|n| n.distance(Vec3::Z) < 1e-6));
    }

    #[test]
    fn welding_merges_signed_zeros_and_keeps_distinct_points() {
        let (mut w, mut p) = (Welder::new(), Vec::new());
        assert_eq!(w.index(&mut p, DVec3::new(0.0, 1.0, 2.0)).unwrap(), 0);
        assert_eq!(w.index(&mut p, DVec3::new(-0.0, 1.0, 2.0)).unwrap(), 0);
        assert_eq!(w.index(&mut p, DVec3::new(0.0, 1.0, 2.5)).unwrap(), 1);
    }
}
