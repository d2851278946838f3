//! STL, binary and ASCII. Binary is recognised by its size (84 + 50 bytes per declared
//! triangle), since many binary files also begin with "solid"; anything else beginning
//! with "solid" is read as ASCII (several solids are merged; a loop of more than three
//! vertices is split into a fan).
//!
//! STL stores each triangle's corners apart and a facet normal that writers often leave
//! zero or get wrong, so corners with bit-identical positions are welded into one vertex
//! and the vertex normals are computed, area-weighted, from the triangles around it (as
//! mesh viewers do on import); the facet normals are not read.
//!
//! A small reader of our own rather than stl_io: the declared triangle count is checked
//! against --max-triangles and against the file's size before anything is allocated, and
//! positions stay in f64 until they are recentred.

use super::gather::{for_each_line, parse_finite, read_file, Gathered, LoadResult, Welder};
use super::mesh::Mesh;
use super::Limits;
use glam::DVec3;
use std::path::Path;

/// Loads an STL file within `limits`.
pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    from_bytes(&read_file(path, limits)?, limits)
}

/// The binary header: 80 bytes of anything, then the triangle count (u32, little endian).
const HEADER: usize = 84;
/// Per triangle: the normal and three corners (12 f32), then a 16-bit attribute.
const TRIANGLE: usize = 50;

/// Parses STL bytes.
pub fn from_bytes(bytes: &[u8], limits: &Limits) -> LoadResult<Mesh> {
    let declared = bytes.get(80..84).map(|b| u32::from_le_bytes(b.try_into().unwrap()) as u64);
    let binary_size = declared.map(|n| HEADER as u64 + TRIANGLE as u64 * n);
    if binary_size == Some(bytes.len() as u64) {
        return binary(bytes, declared.unwrap_or(0), limits);
    }
    if bytes.trim_ascii_start().starts_with(b"solid") {
        return ascii(bytes, limits);
    }
    match (declared, binary_size) {
        (Some(n), Some(size)) => Err(format!(
            "a binary STL declaring {n} triangles has {size} bytes, but the file has {} (truncated or not STL)",
            bytes.len()
        )),
        _ => Err(format!(
            "{} bytes: shorter than a binary STL's 84-byte header, and not ASCII STL (which starts with \"solid\")",
            bytes.len()
        )),
    }
}

fn binary(bytes: &[u8], declared: u64, limits: &Limits) -> LoadResult<Mesh> {
    if declared > limits.max_triangles {
        return Err(format!("{declared} triangles exceed --max-triangles {}", limits.max_triangles));
    }
    let mut mesh = Gathered::new(limits);
    let mut welder = Welder::new();
    for (t, record) in bytes[HEADER..].chunks_exact(TRIANGLE).enumerate() {
        let mut corners = [0u32; 3];
        for (c, corner) in corners.iter_mut().enumerate() {
            // Skip the facet normal (12 bytes); each corner is three f32.
            let at = 12 + 12 * c;
            let f = |k: usize| f32::from_le_bytes(record[at + 4 * k..at + 4 * k + 4].try_into().unwrap()) as f64;
            let p = DVec3::new(f(0), f(1), f(2));
            if !p.is_finite() {
                return Err(format!("triangle {t} corner {c} is not finite ({p})"));
            }
            *corner = welder.index(&mut mesh.positions, p)?;
        }
        mesh.add_polygon(&corners)?;
    }
    mesh.finish()
}

fn ascii(bytes: &[u8], limits: &Limits) -> LoadResult<Mesh> {
    // The facets, counted before their vertices are gathered.
    let mut facets = 0u64;
    for_each_line(bytes, |_, line| {
        facets += (line.split_whitespace().next() == Some("facet")) as u64;
        Ok(())
    })?;
    if facets > limits.max_triangles {
        return Err(format!("{facets} facets exceed --max-triangles {}", limits.max_triangles));
    }
    let mut mesh = Gathered::new(limits);
    let mut welder = Welder::new();
    let mut loop_corners: Option<Vec<u32>> = None;
    for_each_line(bytes, |_, line| {
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            None | Some("solid" | "endsolid" | "facet" | "endfacet") => {}
            Some("outer") => {
                if loop_corners.is_some() {
                    return Err("\"outer loop\" inside another loop".into());
                }
                loop_corners = Some(Vec::new());
            }
            Some("vertex") => {
                let corners = loop_corners.as_mut().ok_or("a vertex outside \"outer loop\"")?;
                let mut xyz = [0.0; 3];
                for v in &mut xyz {
                    *v = parse_finite(tokens.next().ok_or("a vertex needs three numbers")?)?;
                }
                corners.push(welder.index(&mut mesh.positions, DVec3::from(xyz))?);
            }
            Some("endloop") => {
                let corners = loop_corners.take().ok_or("\"endloop\" without \"outer loop\"")?;
                mesh.add_polygon(&corners)?;
            }
            Some(other) => return Err(format!("unknown STL keyword {:?}", other.chars().take(32).collect::<String>())),
        }
        Ok(())
    })?;
    if loop_corners.is_some() {
        return Err("the file ends inside a loop".into());
    }
    mesh.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut out = vec![0u8; 80];
        out.extend((triangles.len() as u32).to_le_bytes());
        for t in triangles {
            out.extend([0u8; 12]);
            for c in t {
                out.extend(c.iter().flat_map(|v| v.to_le_bytes()));
            }
            out.extend([0u8; 2]);
        }
        out
    }

    #[test]
    fn binary_corners_are_welded() {
        let quad =
            [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]], [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]];
        let mut bytes = binary_stl(&quad);
        // A binary file may begin with "solid" too: its size says it is binary.
        bytes[..5].copy_from_slice(b"solid");
        let mesh = from_bytes(&bytes, &Limits::default()).unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 3]);
    }

    #[test]
    fn a_truncated_binary_file_is_refused() {
        let bytes = binary_stl(&[[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]);
        let e = from_bytes(&bytes[..100], &Limits::default()).unwrap_err();
        assert!(e.contains("declaring 1 triangles has 134 bytes, but the file has 100"), "{e}");
    }
}
