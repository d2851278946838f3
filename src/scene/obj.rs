//! Wavefront OBJ: `v` positions, `vn` normals and `f` faces (corners `v`, `v/vt`,
//! `v//vn` or `v/vt/vn`, negative indices counting back from the latest), every object
//! and group merged into one mesh; faces are split into fans. A line ending in a backslash
//! continues on the next (as the specification says), and a UTF-8 byte-order mark at the
//! start is read past. Texture coordinates,
//! materials, groups, smoothing groups, lines, points and free-form geometry are read past.
//!
//! A small reader of our own rather than tobj: it counts the file's triangles before it
//! allocates them (--max-triangles), keeps positions in f64 until they are recentred, and
//! names the line of each error.

use super::gather::{for_each_line, parse_finite, read_file, Gathered, LoadResult};
use super::mesh::Mesh;
use super::normals::DEFAULT_CREASE_ANGLE;
use super::Limits;
use glam::{DVec3, Vec3};
use std::collections::HashMap;
use std::path::Path;

/// Loads an OBJ file within `limits` (material libraries are not read).
pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    load_with_crease(path, limits, DEFAULT_CREASE_ANGLE)
}

/// `load` with the vertex normals the file lacks split at `crease_degrees`
/// (`normals::split_at_crease`).
pub fn load_with_crease(path: &Path, limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    from_bytes_with_crease(&read_file(path, limits)?, limits, crease_degrees)
}

/// Statements that carry nothing gbshade draws; any other unknown statement is an error,
/// so that a file that is not OBJ at all is named as such rather than loading as empty.
const IGNORED: &[&str] = &[
    "vt",
    "vp",
    "o",
    "g",
    "s",
    "usemtl",
    "mtllib",
    "l",
    "p",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "mg",
    "bevel",
    "c_interp",
    "d_interp",
    "lod",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
    "maplib",
    "usemap",
    "call",
    "csh",
];

/// No corner names a normal.
const NO_NORMAL: u32 = u32::MAX;

/// Parses OBJ text.
pub fn from_bytes(bytes: &[u8], limits: &Limits) -> LoadResult<Mesh> {
    from_bytes_with_crease(bytes, limits, DEFAULT_CREASE_ANGLE)
}

/// The UTF-8 byte-order mark some Windows editors write at the start of a text file.
const BYTE_ORDER_MARK: &[u8] = b"\xEF\xBB\xBF";

/// Calls `each` with every statement of OBJ text: its first line's number and its text, the
/// lines ending in a backslash joined with the next (the OBJ specification's line
/// continuation), as `for_each_line` does for lines.
fn for_each_statement(bytes: &[u8], mut each: impl FnMut(usize, &str) -> LoadResult<()>) -> LoadResult<()> {
    let mut pending: Option<(usize, String)> = None;
    let at = |n: usize, e: String| if e.starts_with("line ") { e } else { format!("line {n}: {e}") };
    for_each_line(bytes, |n, line| {
        let continued = line.trim_end().strip_suffix('\\');
        match (&mut pending, continued) {
            (None, None) => each(n, line),
            (None, Some(text)) => {
                pending = Some((n, format!("{text} ")));
                Ok(())
            }
            (Some((_, joined)), Some(text)) => {
                joined.push_str(text);
                joined.push(' ');
                Ok(())
            }
            (Some(_), None) => {
                let (start, mut joined) = pending.take().unwrap_or_default();
                joined.push_str(line);
                each(start, &joined).map_err(|e| at(start, e))
            }
        }
    })?;
    // The file may end on a backslash: what it continued is a statement of its own.
    match pending {
        Some((start, joined)) => each(start, &joined).map_err(|e| at(start, e)),
        None => Ok(()),
    }
}

/// `from_bytes` with the normals the file lacks split at `crease_degrees`.
pub fn from_bytes_with_crease(bytes: &[u8], limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    let bytes = bytes.strip_prefix(BYTE_ORDER_MARK).unwrap_or(bytes);
    // First pass: the triangles the faces declare, before anything is allocated for them.
    let mut declared = 0u64;
    for_each_statement(bytes, |_, line| {
        let mut tokens = line.split('#').next().unwrap_or_default().split_whitespace();
        if matches!(tokens.next(), Some("f" | "fo")) {
            declared += (tokens.count() as u64).saturating_sub(2);
        }
        Ok(())
    })?;
    if declared > limits.max_triangles {
        return Err(format!("{declared} triangles exceed --max-triangles {}", limits.max_triangles));
    }

    let mut positions: Vec<DVec3> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    // Every face's corners as (position, normal) indices, 0-based, and each face's size.
    let mut corners: Vec<(u32, u32)> = Vec::new();
    let mut faces: Vec<u32> = Vec::new();
    for_each_statement(bytes, |_, line| {
        let line = line.split('#').next().unwrap_or_default();
        let mut tokens = line.split_whitespace();
        let Some(keyword) = tokens.next() else { return Ok(()) };
        match keyword {
            "v" => positions.push(DVec3::from(three(&mut tokens, "v")?)),
            "vn" => normals.push(DVec3::from(three(&mut tokens, "vn")?).as_vec3()),
            "f" | "fo" => {
                let start = corners.len();
                for corner in tokens {
                    let mut parts = corner.split('/');
                    let v = resolve(parts.next().unwrap_or_default(), positions.len(), "vertex")?;
                    let _texture = parts.next();
                    let n = match parts.next() {
                        Some(text) if !text.is_empty() => resolve(text, normals.len(), "normal")?,
                        _ => NO_NORMAL,
                    };
                    if parts.next().is_some() {
                        return Err(format!("face corner {corner:?} has more than three parts (v/vt/vn)"));
                    }
                    corners.push((v, n));
                }
                let size = corners.len() - start;
                if size < 3 {
                    return Err(format!("a face of {size} corners (a face needs at least 3)"));
                }
                faces.push(size as u32);
            }
            other if IGNORED.contains(&other) => {}
            other => return Err(format!("unknown OBJ statement {:?}", other.chars().take(32).collect::<String>())),
        }
        Ok(())
    })?;

    // Positive indices may name vertices defined later in the file: checked once all are read.
    if let Some(&(v, _)) = corners.iter().find(|(v, _)| *v as usize >= positions.len()) {
        return Err(format!("a face names vertex {}, past the {} vertices", v as u64 + 1, positions.len()));
    }
    if let Some(&(_, n)) = corners.iter().find(|(_, n)| *n != NO_NORMAL && *n as usize >= normals.len()) {
        return Err(format!("a face names normal {}, past the {} normals", n as u64 + 1, normals.len()));
    }
    let mut mesh = Gathered::new(limits, crease_degrees);
    let with_normals = !corners.is_empty() && corners.iter().all(|&(_, n)| n != NO_NORMAL);
    let mut polygon = Vec::new();
    if with_normals {
        // OBJ indexes positions and normals apart; the GPU wants one index per vertex, so
        // each distinct (position, normal) pair becomes a vertex.
        let mut pairs: HashMap<(u32, u32), u32> = HashMap::new();
        let mut vertex_normals = Vec::new();
        let mut next = corners.iter();
        for &size in &faces {
            polygon.clear();
            for &(v, n) in next.by_ref().take(size as usize) {
                let index = *pairs.entry((v, n)).or_insert_with(|| {
                    mesh.positions.push(positions[v as usize]);
                    vertex_normals.push(normals[n as usize]);
                    (mesh.positions.len() - 1) as u32
                });
                polygon.push(index);
            }
            mesh.add_polygon(&polygon)?;
        }
        mesh.normals = Some(vertex_normals);
    } else {
        // Some corners without a normal: the file's normals cannot cover every vertex, so
        // all are computed (area-weighted) rather than mixing the two.
        mesh.positions = positions;
        let mut next = corners.iter();
        for &size in &faces {
            polygon.clear();
            polygon.extend(next.by_ref().take(size as usize).map(|&(v, _)| v));
            mesh.add_polygon(&polygon)?;
        }
    }
    mesh.finish()
}

/// The first three numbers after a `v` or `vn` (a `v` may carry a weight or a colour after
/// them, which is not read).
fn three<'a>(tokens: &mut impl Iterator<Item = &'a str>, what: &str) -> LoadResult<[f64; 3]> {
    let mut out = [0.0; 3];
    for o in &mut out {
        let token = tokens.next().ok_or_else(|| format!("{what} needs three numbers"))?;
        *o = parse_finite(token).map_err(|e| format!("{what}: {e}"))?;
    }
    Ok(out)
}

/// An OBJ index (1-based, or negative counting back from the `count` read so far) as a
/// 0-based index.
fn resolve(text: &str, count: usize, what: &str) -> LoadResult<u32> {
    let i: i64 = text.parse().map_err(|_| format!("{what} index {text:?} is not a whole number"))?;
    let index = match i {
        0 => return Err(format!("{what} index 0 (OBJ indices start at 1)")),
        i if i > 0 => i - 1,
        i => {
            let back = count as i64 + i;
            if back < 0 {
                return Err(format!("{what} index {i} reaches back past the {count} defined so far"));
            }
            back
        }
    };
    u32::try_from(index).ok().filter(|&i| i != NO_NORMAL).ok_or_else(|| format!("{what} index {i} is too large"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> LoadResult<Mesh> {
        from_bytes(text.as_bytes(), &Limits::default())
    }

    #[test]
    fn a_quad_becomes_two_triangles_with_computed_normals() {
        let mesh = load("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 3]);
        assert!(mesh.normals.iter().all(|n| n.distance(Vec3::Z) < 1e-6));
    }

    #[test]
    fn negative_indices_count_back_and_normals_pair_with_positions() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nf -3//1 -2//1 -1//2\n";
        let mesh = load(text).unwrap();
        assert_eq!(mesh.positions.len(), 3);
        assert_eq!(mesh.normals[2], Vec3::NEG_Z);
    }

    #[test]
    fn bad_indices_are_refused_with_their_line() {
        assert!(load("v 0 0 0\nf 1 2 3\n").unwrap_err().contains("past the 1 vertices"));
        assert!(load("v 0 0 0\nf 0 1 1\n").unwrap_err().contains("line 2: vertex index 0"));
        assert!(load("v 0 0 0\nf -2 1 1\n").unwrap_err().contains("reaches back past"));
        assert!(load("v 0 nan 0\n").unwrap_err().contains("line 1: v: \"nan\" is not a finite number"));
        assert!(load("PK\u{3}\u{4}").unwrap_err().contains("unknown OBJ statement"));
    }

    #[test]
    fn a_byte_order_mark_is_read_past() {
        let mesh = load("\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!(mesh.indices, vec![0, 1, 2]);
        // Only at the start: elsewhere it is not OBJ.
        assert!(load("v 0 0 0\n\u{feff}v 1 0 0\n").unwrap_err().contains("line 2: unknown OBJ statement"));
    }

    #[test]
    fn a_trailing_backslash_continues_the_line() {
        let text = "v 0 0 0\nv 1 \\\n 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 \\\n3 \\\n  4\n";
        let mesh = load(text).unwrap();
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.triangle_count(), 2, "{:?}", mesh.indices);
        assert_eq!(mesh.positions[1] - mesh.positions[0], Vec3::X);
        // An error in a continued statement names its first line; one after it, its own.
        assert!(load("v 0 0 0\nv 1 \\\nx 0\n").unwrap_err().starts_with("line 2: v: \"x\" is not a number"));
        assert!(load("v 0 \\\n0 0\nbad\n").unwrap_err().starts_with("line 3: unknown OBJ statement"));
        // A file that ends on a backslash keeps what it continued.
        assert_eq!(load("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 \\").unwrap().triangle_count(), 1);
    }
}
