//! Stanford PLY, ASCII and binary (little and big endian): the `vertex` element's x, y, z
//! (and nx, ny, nz when all three are there), the `face` element's `vertex_indices` (or
//! `vertex_index`) lists split into fans. Every other element and property is read past,
//! whatever its type, so colours, confidences and edges do not stop a scan from loading.
//!
//! A small reader of our own rather than ply-rs: the header's counts are checked against
//! --max-triangles and against what the bytes after the header can hold before anything
//! is allocated, list lengths are checked before their items are read, and positions stay
//! in f64 until they are recentred.

use super::gather::{read_file, Gathered, LoadResult};
use super::mesh::Mesh;
use super::normals::DEFAULT_CREASE_ANGLE;
use super::Limits;
use glam::{DVec3, Vec3};
use std::path::Path;

/// Loads a PLY file within `limits`.
pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    load_with_crease(path, limits, DEFAULT_CREASE_ANGLE)
}

/// `load` with the vertex normals the file lacks split at `crease_degrees`
/// (`normals::split_at_crease`).
pub fn load_with_crease(path: &Path, limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    from_bytes_with_crease(&read_file(path, limits)?, limits, crease_degrees)
}

/// A property's scalar type, by either of its PLY names.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug)]
enum Property {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<(String, Property)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Format {
    Ascii,
    Little,
    Big,
}

/// Parses PLY bytes.
pub fn from_bytes(bytes: &[u8], limits: &Limits) -> LoadResult<Mesh> {
    from_bytes_with_crease(bytes, limits, DEFAULT_CREASE_ANGLE)
}

/// `from_bytes` with the normals the file lacks split at `crease_degrees`.
pub fn from_bytes_with_crease(bytes: &[u8], limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
    let (format, elements, body_start) = header(bytes)?;
    let body = &bytes[body_start..];
    check_counts(format, &elements, body.len(), limits)?;

    let mut reader = match format {
        Format::Ascii => Body::Ascii(body.split(u8::is_ascii_whitespace).filter(|t| !t.is_empty())),
        Format::Little | Format::Big => Body::Binary { bytes: body, at: 0, big: format == Format::Big },
    };
    let mut mesh = Gathered::new(limits, crease_degrees);
    let mut normals: Option<Vec<Vec3>> = None;
    let mut polygon = Vec::new();
    for element in &elements {
        let find =
            |name: &str| element.properties.iter().position(|(n, p)| n == name && matches!(p, Property::Scalar(_)));
        let role = match element.name.as_str() {
            "vertex" => {
                let [x, y, z] = ["x", "y", "z"].map(find);
                let (Some(x), Some(y), Some(z)) = (x, y, z) else {
                    return Err("the vertex element has no scalar x, y and z properties".into());
                };
                let normal = match ["nx", "ny", "nz"].map(find) {
                    [Some(a), Some(b), Some(c)] => Some([a, b, c]),
                    _ => None,
                };
                mesh.positions.reserve(element.count as usize);
                if normal.is_some() {
                    normals = Some(Vec::with_capacity(element.count as usize));
                }
                Role::Vertex { position: [x, y, z], normal }
            }
            "face" => {
                let list = element.properties.iter().position(|(n, p)| {
                    (n == "vertex_indices" || n == "vertex_index") && matches!(p, Property::List { .. })
                });
                let list = list.ok_or("the face element has no vertex_indices list")?;
                if let Property::List { count, item } = element.properties[list].1 {
                    if !count.is_integer() || !item.is_integer() {
                        return Err(format!(
                            "vertex_indices is a list of {item:?} counted by {count:?}; both must be integer types"
                        ));
                    }
                }
                Role::Face { list }
            }
            _ => Role::Skip,
        };
        // Items of no properties take no bytes, so no byte count bounds how many there are:
        // there is nothing to read, and counting to a declared 10^13 would hang (fuzzing).
        if element.properties.is_empty() {
            continue;
        }
        let mut values = vec![0.0f64; element.properties.len()];
        for i in 0..element.count {
            let context = |e: String| format!("{} {i} of {}: {e}", element.name, element.count);
            polygon.clear();
            for (k, (_, property)) in element.properties.iter().enumerate() {
                match *property {
                    Property::Scalar(ty) => values[k] = reader.value(ty).map_err(context)?,
                    Property::List { count, item } => {
                        let n = reader.value(count).map_err(context)?;
                        if n < 0.0 || n.fract() != 0.0 {
                            return Err(context(format!("a list of {n} items")));
                        }
                        let is_corners = matches!(role, Role::Face { list } if list == k);
                        if is_corners && mesh.triangle_count() as f64 + n - 2.0 > limits.max_triangles as f64 {
                            return Err(context(format!(
                                "more than --max-triangles {} triangles",
                                limits.max_triangles
                            )));
                        }
                        for _ in 0..n as u64 {
                            let v = reader.value(item).map_err(context)?;
                            if is_corners {
                                if v < 0.0 || v > u32::MAX as f64 {
                                    return Err(context(format!("vertex index {v} is outside 0 to {}", u32::MAX)));
                                }
                                polygon.push(v as u32);
                            }
                        }
                    }
                }
            }
            match role {
                Role::Vertex { position, normal } => {
                    mesh.positions.push(DVec3::from(position.map(|k| values[k])));
                    if let (Some(normal), Some(normals)) = (normal, normals.as_mut()) {
                        normals.push(DVec3::from(normal.map(|k| values[k])).as_vec3());
                    }
                }
                Role::Face { .. } => mesh.add_polygon(&polygon).map_err(context)?,
                Role::Skip => {}
            }
        }
    }
    if !elements.iter().any(|e| e.name == "face") {
        return Err("the file has no face element (a point cloud?): nothing to draw".into());
    }
    mesh.normals = normals;
    mesh.finish()
}

/// What one element's items are for.
#[derive(Clone, Copy)]
enum Role {
    Vertex { position: [usize; 3], normal: Option<[usize; 3]> },
    Face { list: usize },
    Skip,
}

/// The format, the elements and where the body starts.
fn header(bytes: &[u8]) -> LoadResult<(Format, Vec<Element>, usize)> {
    if !bytes.starts_with(b"ply\n") && !bytes.starts_with(b"ply\r\n") {
        return Err("not a PLY file: it does not start with \"ply\"".into());
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut at = 0;
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        at += raw.len() + 1;
        let line = std::str::from_utf8(raw.strip_suffix(b"\r").unwrap_or(raw))
            .map_err(|_| format!("header line {} is not text", n + 1))?;
        let err = |m: String| format!("header line {}: {m}", n + 1);
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.as_slice() {
            [] | ["ply"] | ["comment", ..] | ["obj_info", ..] => {}
            ["format", kind, version] => {
                if *version != "1.0" {
                    return Err(err(format!("PLY version {version:?}; gbshade reads 1.0")));
                }
                format = Some(match *kind {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Little,
                    "binary_big_endian" => Format::Big,
                    other => return Err(err(format!("unknown PLY format {other:?}"))),
                });
            }
            ["element", name, count] => {
                let count = count.parse().map_err(|_| err(format!("element count {count:?} is not a whole number")))?;
                if elements.iter().any(|e| e.name == *name) && matches!(*name, "vertex" | "face") {
                    return Err(err(format!("a second {name} element")));
                }
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            ["property", "list", count, item, name] => {
                let element = elements.last_mut().ok_or_else(|| err("a property before any element".into()))?;
                let count = Scalar::parse(count).ok_or_else(|| err(format!("unknown PLY property type {count:?}")))?;
                let item = Scalar::parse(item).ok_or_else(|| err(format!("unknown PLY property type {item:?}")))?;
                if !count.is_integer() {
                    return Err(err(format!("list {name:?} is counted by {count:?}, not an integer type")));
                }
                element.properties.push((name.to_string(), Property::List { count, item }));
            }
            ["property", ty, name] => {
                let element = elements.last_mut().ok_or_else(|| err("a property before any element".into()))?;
                let ty = Scalar::parse(ty).ok_or_else(|| err(format!("unknown PLY property type {ty:?}")))?;
                element.properties.push((name.to_string(), Property::Scalar(ty)));
            }
            ["end_header"] => {
                let format = format.ok_or("the header has no format line")?;
                return Ok((format, elements, at.min(bytes.len())));
            }
            _ => return Err(err(format!("unexpected {:?}", line.chars().take(40).collect::<String>()))),
        }
    }
    Err("the header has no end_header line".into())
}

/// Refuses, before any allocation, counts the body cannot hold (each item takes at least
/// its fixed bytes in binary, a character and a separator per property in ASCII) and face
/// counts over --max-triangles (each face is at least one triangle).
fn check_counts(format: Format, elements: &[Element], body: usize, limits: &Limits) -> LoadResult<()> {
    let mut needed = 0u64;
    for e in elements {
        if e.name == "face" && e.count > limits.max_triangles {
            return Err(format!("{} faces exceed --max-triangles {}", e.count, limits.max_triangles));
        }
        if e.name == "vertex" && e.count > u32::MAX as u64 {
            return Err(format!("{} vertices are more than u32 indices address", e.count));
        }
        let item: u64 = e
            .properties
            .iter()
            .map(|(_, p)| match (format, p) {
                (Format::Ascii, _) => 2,
                (_, Property::Scalar(ty)) => ty.size() as u64,
                (_, Property::List { count, .. }) => count.size() as u64,
            })
            .sum();
        needed = needed.saturating_add(item.saturating_mul(e.count));
    }
    // The last ASCII value needs no separator after it.
    let needed = if format == Format::Ascii { needed.saturating_sub(1) } else { needed };
    if needed > body as u64 {
        return Err(format!(
            "the header declares items needing at least {needed} bytes, but {body} follow it (truncated, or counts too large)"
        ));
    }
    Ok(())
}

/// The body, as ASCII tokens or binary bytes.
enum Body<'a, T: Iterator<Item = &'a [u8]>> {
    Ascii(T),
    Binary { bytes: &'a [u8], at: usize, big: bool },
}

impl<'a, T: Iterator<Item = &'a [u8]>> Body<'a, T> {
    /// The next value of type `ty`, as f64 (which holds every PLY integer exactly).
    fn value(&mut self, ty: Scalar) -> LoadResult<f64> {
        match self {
            Body::Ascii(tokens) => {
                let token = tokens.next().ok_or("the file ends early")?;
                let text = std::str::from_utf8(token).map_err(|_| "a value is not text".to_string())?;
                if ty.is_integer() {
                    let v: i64 = text.parse().map_err(|_| format!("{text:?} is not a whole number ({ty:?})"))?;
                    Ok(v as f64)
                } else {
                    text.parse().map_err(|_| format!("{text:?} is not a number"))
                }
            }
            Body::Binary { bytes, at, big } => {
                let size = ty.size();
                let raw = bytes.get(*at..*at + size).ok_or("the file ends early")?;
                *at += size;
                let mut b = [0u8; 8];
                b[..size].copy_from_slice(raw);
                if *big {
                    b[..size].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => b[0] as i8 as f64,
                    Scalar::U8 => b[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(b),
                })
            }
        }
    }
}

/// Writes `mesh` as binary little-endian PLY with each vertex's `quality` (MeshLab's name
/// for a per-vertex scalar, which it can colour by): positions (the model's own, its
/// `origin` added back), normals, quality, faces. The real-scan comparison writes the mesh's own curvature this way for other tools
/// (tools/check-mesh-curvature compares it with libigl's).
pub fn write_with_quality(path: &Path, mesh: &Mesh, quality: &[f32]) -> crate::error::Result<()> {
    assert_eq!(quality.len(), mesh.positions.len(), "one quality per vertex");
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by gbshade: quality = k1 + k2 per world unit (negative convex)\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n\
         property float nz\nproperty float quality\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangle_count()
    );
    let mut bytes = header.into_bytes();
    for ((p, n), q) in mesh.positions.iter().zip(&mesh.normals).zip(quality) {
        // The model's own coordinates (as frame.json's matrices map them), not the recentred.
        let p = (p.as_dvec3() + mesh.origin).as_vec3();
        for v in [p.x, p.y, p.z, n.x, n.y, n.z, *q] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    for tri in mesh.indices.chunks_exact(3) {
        bytes.push(3);
        for &i in tri {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
    }
    std::fs::write(path, bytes).map_err(|e| crate::error::Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The positions written are the model's own: a mesh recentred on load (as the glTF
    /// loader does, `Mesh::origin`) is written where its file had it. Mutation caught: the
    /// origin not added back (`accuracy --scans --ply` wrote the recentred positions).
    #[test]
    fn a_written_mesh_reads_back_with_its_quality_skipped() {
        let mut mesh = from_bytes(QUAD.as_bytes(), &Limits::default()).unwrap();
        mesh.origin = glam::DVec3::new(1000.0, -5.0, 2.5);
        let path = std::env::temp_dir().join(format!("gbshade-ply-{}.ply", std::process::id()));
        write_with_quality(&path, &mesh, &vec![-2.0; mesh.positions.len()]).unwrap();
        let back = load(&path, &Limits::default()).unwrap();
        std::fs::remove_file(&path).ok();
        assert_eq!(back.indices, mesh.indices);
        let own = |m: &crate::scene::Mesh| -> Vec<glam::DVec3> {
            m.positions.iter().map(|p| p.as_dvec3() + m.origin).collect()
        };
        assert_eq!(own(&back), own(&mesh));
    }

    const QUAD: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

    #[test]
    fn an_ascii_quad_loads_as_two_triangles() {
        let mesh = from_bytes(QUAD.as_bytes(), &Limits::default()).unwrap();
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 3]);
        assert!(mesh.normals.iter().all(|n| n.distance(Vec3::Z) < 1e-6));
    }

    #[test]
    fn declared_counts_the_body_cannot_hold_are_refused_before_reading() {
        let huge = QUAD.replace("element vertex 4", "element vertex 4000000000");
        let e = from_bytes(huge.as_bytes(), &Limits::default()).unwrap_err();
        assert!(e.contains("declares items needing at least"), "{e}");
        let many_faces = QUAD.replace("element face 1", "element face 30000000");
        let e = from_bytes(many_faces.as_bytes(), &Limits::default()).unwrap_err();
        assert!(e.contains("30000000 faces exceed --max-triangles"), "{e}");
    }
}
