//! STL, binary and ASCII. Binary is recognised by its size (84 + 50 bytes per declared
//! triangle), since many binary files also begin with "solid"; anything else beginning
//! with "solid" (in any case) is read as ASCII, keywords in any case (several solids are
//! merged; a loop of more than three vertices is split into a fan). An ASCII file that
//! ends inside a solid, facet or loop is refused as truncated, naming the line.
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
use super::normals::DEFAULT_CREASE_ANGLE;
use super::Limits;
use glam::DVec3;
use std::path::Path;

/// Loads an STL file within `limits`.
pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    load_with_crease(path, limits, DEFAULT_CREASE_ANGLE)
}

/// `load` with the vertex normals the file lacks split at `crease_degrees`
/// (`normals::split_at_crease`).
pub fn load_with_crease(path: &Path, limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    from_bytes_with_crease(&read_file(path, limits)?, limits, crease_degrees)
}

/// The binary header: 80 bytes of anything, then the triangle count (u32, little endian).
const HEADER: usize = 84;
/// Per triangle: the normal and three corners (12 f32), then a 16-bit attribute.
const TRIANGLE: usize = 50;

/// Parses STL bytes.
pub fn from_bytes(bytes: &[u8], limits: &Limits) -> LoadResult<Mesh> {
    from_bytes_with_crease(bytes, limits, DEFAULT_CREASE_ANGLE)
}

/// `from_bytes` with the normals the file lacks split at `crease_degrees`.
pub fn from_bytes_with_crease(bytes: &[u8], limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    let declared = bytes.get(80..84).map(|b| u32::from_le_bytes(b.try_into().unwrap()) as u64);
    let binary_size = declared.map(|n| HEADER as u64 + TRIANGLE as u64 * n);
    if binary_size == Some(bytes.len() as u64) {
        return binary(bytes, declared.unwrap_or(0), limits, crease_degrees);
    }
    if bytes.trim_ascii_start().get(..5).is_some_and(|start| start.eq_ignore_ascii_case(b"solid")) {
        return ascii(bytes, limits, crease_degrees);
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

fn binary(bytes: &[u8], declared: u64, limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    if declared > limits.max_triangles {
        return Err(format!("{declared} triangles exceed --max-triangles {}", limits.max_triangles));
    }
    let mut mesh = Gathered::new(limits, crease_degrees);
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

fn ascii(bytes: &[u8], limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    // The facets, counted before their vertices are gathered.
    let mut facets = 0u64;
    for_each_line(bytes, |_, line| {
        facets += line.split_whitespace().next().is_some_and(|k| k.eq_ignore_ascii_case("facet")) as u64;
        Ok(())
    })?;
    if facets > limits.max_triangles {
        return Err(format!("{facets} facets exceed --max-triangles {}", limits.max_triangles));
    }
    let mut mesh = Gathered::new(limits, crease_degrees);
    let mut welder = Welder::new();
    // Where the open solid, facet and loop began (line numbers), and the loop's corners.
    let (mut solid, mut facet, mut outer): (Option<usize>, Option<usize>, Option<usize>) = (None, None, None);
    let mut corners: Vec<u32> = Vec::new();
    let mut last = 0;
    for_each_line(bytes, |n, line| {
        let mut tokens = line.split_whitespace();
        // Keywords in any case: some CAD exporters write them in upper case.
        let Some(keyword) = tokens.next().map(str::to_ascii_lowercase) else { return Ok(()) };
        last = n;
        match keyword.as_str() {
            "solid" => {
                if let Some(at) = solid {
                    return Err(format!("\"solid\" inside the solid of line {at} (no \"endsolid\")"));
                }
                solid = Some(n);
            }
            "endsolid" => {
                if let Some(at) = facet {
                    return Err(format!("\"endsolid\" inside the facet of line {at}"));
                }
                solid.take().ok_or("\"endsolid\" without \"solid\"")?;
            }
            "facet" => {
                if let Some(at) = facet {
                    return Err(format!("\"facet\" inside the facet of line {at} (no \"endfacet\")"));
                }
                facet = Some(n);
            }
            "endfacet" => {
                if let Some(at) = outer {
                    return Err(format!("\"endfacet\" inside the loop of line {at} (no \"endloop\")"));
                }
                facet.take().ok_or("\"endfacet\" without \"facet\"")?;
            }
            "outer" => {
                if let Some(at) = outer {
                    return Err(format!("\"outer loop\" inside the loop of line {at}"));
                }
                outer = Some(n);
                corners.clear();
            }
            "vertex" => {
                outer.ok_or("a vertex outside \"outer loop\"")?;
                let mut xyz = [0.0; 3];
                for v in &mut xyz {
                    *v = parse_finite(tokens.next().ok_or("a vertex needs three numbers")?)?;
                }
                corners.push(welder.index(&mut mesh.positions, DVec3::from(xyz))?);
            }
            "endloop" => {
                outer.take().ok_or("\"endloop\" without \"outer loop\"")?;
                mesh.add_polygon(&corners)?;
            }
            _ => return Err(format!("unknown STL keyword {:?}", keyword.chars().take(32).collect::<String>())),
        }
        Ok(())
    })?;
    // A file cut short (a download or a copy that stopped) ends inside a facet or a solid:
    // refused, as a truncated binary file is, rather than drawn from the facets before it.
    let open =
        [(outer, "loop"), (facet, "facet"), (solid, "solid")].into_iter().find_map(|(at, what)| Some((at?, what)));
    if let Some((at, what)) = open {
        return Err(format!(
            "line {last}: the file ends inside a {what} (begun on line {at}, no \"end{what}\"; truncated?)"
        ));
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

    const QUAD: &str = "solid q\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\n\
        endfacet\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n";

    #[test]
    fn upper_case_ascii_is_read_as_ascii() {
        let mesh = from_bytes(QUAD.to_ascii_uppercase().as_bytes(), &Limits::default()).unwrap();
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 3]);
        // Mixed case too.
        let mixed = QUAD.replace("solid", "Solid").replace("vertex", "Vertex").replace("outer loop", "OUTER LOOP");
        assert_eq!(from_bytes(mixed.as_bytes(), &Limits::default()).unwrap().indices.len(), 6);
    }

    #[test]
    fn an_ascii_file_cut_short_is_refused_naming_the_line() {
        let lines: Vec<&str> = QUAD.lines().collect();
        // Cut after each line but the last: inside the second facet's loop, between its
        // loop and endfacet, between the facets, and before endsolid.
        for (cut, what, begun) in [(10, "loop", 10), (14, "facet", 9), (8, "solid", 1), (15, "solid", 1)] {
            let text = lines[..cut].join("\n") + "\n";
            let e = from_bytes(text.as_bytes(), &Limits::default()).unwrap_err();
            let expected = format!("line {cut}: the file ends inside a {what} (begun on line {begun}");
            assert!(e.contains(&expected), "cut after line {cut}: {e}");
        }
        // Upper case, cut mid-facet, likewise.
        let upper = QUAD.to_ascii_uppercase();
        let text = upper.lines().take(12).collect::<Vec<_>>().join("\n");
        assert!(from_bytes(text.as_bytes(), &Limits::default())
            .unwrap_err()
            .contains("line 12: the file ends inside a loop"));
    }
}
