//! Loads `.gltf` and `.glb` files: every triangle primitive of the default scene, node
//! transforms applied, into one `Mesh`. Buffers are resolved here rather than by the gltf
//! crate so that a file can only reach data inside its own folder (or in data URIs), and
//! every accessor is bounds-checked before it is read.

use super::mesh::{area_weighted_normals, unit_or_z, Mesh};
use crate::params::Limits;
use base64::Engine;
use glam::{Mat4, Vec3};
use gltf::mesh::Mode;
use std::path::{Component, Path, PathBuf};

type LoadResult<T> = Result<T, String>;

pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > limits.max_file_bytes() {
        return Err(format!("the file is {size} bytes; --max-model-size is {} MiB", limits.max_file_mib));
    }
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    // The parent of a bare file name is "", which names no folder: it means ".".
    let folder = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    from_bytes(&bytes, Some(&folder), limits)
}

/// Parses glTF JSON or GLB bytes; external buffers are looked up in `folder` (none
/// allowed when it is `None`). Models over `limits` (triangles, buffer sizes) are refused
/// before any buffer is read.
pub fn from_bytes(bytes: &[u8], folder: Option<&Path>, limits: &Limits) -> LoadResult<Mesh> {
    let max_triangles = limits.max_triangles;
    let gltf = parse(bytes)?;
    let scene = gltf.default_scene().or_else(|| gltf.scenes().next()).ok_or("the file has no scene")?;
    let declared = declared_triangles(&scene)?;
    if declared > max_triangles {
        return Err(format!("{declared} triangles exceed --max-triangles {max_triangles}"));
    }
    let buffers = gltf
        .buffers()
        .map(|buffer| {
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => gltf
                    .blob
                    .clone()
                    .ok_or_else(|| "buffer refers to a GLB binary chunk that is missing".to_string())?,
                gltf::buffer::Source::Uri(uri) => read_uri(uri, folder, limits)?,
            };
            if data.len() < buffer.length() {
                return Err(format!(
                    "buffer {} declares {} bytes but has {}",
                    buffer.index(),
                    buffer.length(),
                    data.len()
                ));
            }
            Ok(data)
        })
        .collect::<LoadResult<Vec<Vec<u8>>>>()?;

    let mut mesh = Mesh::default();
    for node in scene.nodes() {
        add_node(&node, Mat4::IDENTITY, &buffers, &mut mesh, 0)?;
    }
    if mesh.indices.is_empty() {
        return Err("the scene has no triangles".into());
    }
    // Transforms can still carry finite input out of range (a huge scale): what leaves
    // the loader is a mesh the GPU can take.
    mesh.validate()?;
    Ok(mesh)
}

/// Parses and validates the document. The gltf crate trusts two things it should not
/// (both panics found by fuzzing), so they are checked first: a GLB's declared length,
/// and the accessor a primitive's POSITION names, which its validation indexes unchecked.
/// (A third, accessors with count 0, is refused in `check_accessor`.)
fn parse(bytes: &[u8]) -> LoadResult<gltf::Gltf> {
    let invalid = |e: gltf::Error| format!("not a valid glTF or GLB file: {e}");
    // The gltf crate subtracts the header size from the declared length unchecked (an
    // overflow panic in debug builds, found by fuzzing).
    if bytes.starts_with(b"glTF") {
        let declared = bytes.get(8..12).map(|b| u32::from_le_bytes(b.try_into().unwrap()));
        if declared.is_none_or(|length| length < 12) {
            return Err(format!("not a valid glTF or GLB file: the GLB header declares a length of {declared:?} bytes, less than the header itself"));
        }
    }
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    let root = document.into_json();
    let accessors = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let targets = primitive.targets.iter().flatten();
            let target_refs = targets.flat_map(|t| [t.positions, t.normals, t.tangents]).flatten();
            let refs = primitive.attributes.values().copied().chain(primitive.indices).chain(target_refs);
            if let Some(bad) = refs.map(|i| i.value()).find(|&i| i >= accessors) {
                return Err(format!("not a valid glTF or GLB file: mesh {m} primitive {p} names accessor {bad}, but there are {accessors}"));
            }
        }
    }
    let document = gltf::Document::from_json(root).map_err(invalid)?;
    Ok(gltf::Gltf { document, blob })
}

/// The triangles the scene's primitives declare (from index or vertex counts, every
/// instance of a mesh counted), without reading any data.
fn declared_triangles(scene: &gltf::Scene) -> LoadResult<u64> {
    fn visit(node: &gltf::Node, depth: usize, total: &mut u64) -> LoadResult<()> {
        if depth > MAX_NODE_DEPTH {
            return Err(format!("node hierarchy deeper than {MAX_NODE_DEPTH} levels (a cycle?)"));
        }
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                let count = match primitive.indices() {
                    Some(indices) => indices.count(),
                    None => primitive.get(&gltf::Semantic::Positions).map(|a| a.count()).unwrap_or(0),
                } as u64;
                let triangles = match primitive.mode() {
                    Mode::Triangles => count / 3,
                    Mode::TriangleStrip | Mode::TriangleFan => count.saturating_sub(2),
                    _ => 0,
                };
                *total = total.saturating_add(triangles);
            }
        }
        for child in node.children() {
            visit(&child, depth + 1, total)?;
        }
        Ok(())
    }
    let mut total = 0;
    for node in scene.nodes() {
        visit(&node, 0, &mut total)?;
    }
    Ok(total)
}

/// Deeper node hierarchies are refused (glTF forbids cycles; this bounds the recursion).
const MAX_NODE_DEPTH: usize = 64;

fn add_node(node: &gltf::Node, parent: Mat4, buffers: &[Vec<u8>], out: &mut Mesh, depth: usize) -> LoadResult<()> {
    if depth > MAX_NODE_DEPTH {
        return Err(format!("node hierarchy deeper than {MAX_NODE_DEPTH} levels (a cycle?)"));
    }
    let transform = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if !transform.is_finite() {
        return Err(format!("node {} has a non-finite transform", node.index()));
    }
    if let Some(gltf_mesh) = node.mesh() {
        for primitive in gltf_mesh.primitives() {
            let part = read_primitive(&primitive, buffers)
                .map_err(|e| format!("mesh {} primitive {}: {e}", gltf_mesh.index(), primitive.index()))?;
            out.append_transformed(&part, transform);
        }
    }
    for child in node.children() {
        add_node(&child, transform, buffers, out, depth + 1)?;
    }
    Ok(())
}

fn read_primitive(primitive: &gltf::Primitive, buffers: &[Vec<u8>]) -> LoadResult<Mesh> {
    use gltf::accessor::{DataType, Dimensions};
    let positions_accessor = primitive.get(&gltf::Semantic::Positions).ok_or("no POSITION attribute")?;
    check_type("POSITION", &positions_accessor, Dimensions::Vec3, &[DataType::F32])?;
    check_accessor(&positions_accessor, buffers)?;
    if let Some(a) = primitive.get(&gltf::Semantic::Normals) {
        check_type("NORMAL", &a, Dimensions::Vec3, &[DataType::F32])?;
        check_accessor(&a, buffers)?;
    }
    if let Some(a) = primitive.indices() {
        check_type("indices", &a, Dimensions::Scalar, &[DataType::U8, DataType::U16, DataType::U32])?;
        check_accessor(&a, buffers)?;
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    let positions: Vec<Vec3> = reader.read_positions().ok_or("POSITION cannot be read")?.map(Vec3::from).collect();
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(format!("position {i} is not finite"));
    }
    let count = positions.len() as u32;
    let raw: Vec<u32> = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None => (0..count).collect(),
    };
    if let Some((i, &v)) = raw.iter().enumerate().find(|(_, &v)| v >= count) {
        return Err(format!("index {i} is {v}, past the {count} vertices"));
    }
    let indices = triangles(primitive.mode(), &raw)?;
    let normals = match reader.read_normals() {
        Some(n) => {
            let normals: Vec<Vec3> = n.map(Vec3::from).collect();
            if let Some(i) = normals.iter().position(|n| !n.is_finite()) {
                return Err(format!("normal {i} is not finite"));
            }
            normals.into_iter().map(unit_or_z).collect()
        }
        None => area_weighted_normals(&positions, &indices),
    };
    if normals.len() != positions.len() {
        return Err(format!("{} normals for {} positions", normals.len(), positions.len()));
    }
    Ok(Mesh { positions, normals, indices })
}

/// Triangle lists, strips and fans as a triangle list; other modes are refused.
fn triangles(mode: Mode, raw: &[u32]) -> LoadResult<Vec<u32>> {
    match mode {
        Mode::Triangles => Ok(raw[..raw.len() - raw.len() % 3].to_vec()),
        Mode::TriangleStrip => Ok((2..raw.len())
            .flat_map(|i| if i % 2 == 0 { [raw[i - 2], raw[i - 1], raw[i]] } else { [raw[i - 1], raw[i - 2], raw[i]] })
            .collect()),
        Mode::TriangleFan => Ok((2..raw.len()).flat_map(|i| [raw[0], raw[i - 1], raw[i]]).collect()),
        other => Err(format!(
            "primitive mode {other:?} is not triangles; gbshade renders triangle lists, strips and fans only"
        )),
    }
}

/// Refuses an attribute whose element type is not the one gbshade reads; quantized
/// attributes (KHR_mesh_quantization) are named as such.
fn check_type(
    semantic: &str,
    accessor: &gltf::Accessor,
    dimensions: gltf::accessor::Dimensions,
    types: &[gltf::accessor::DataType],
) -> LoadResult<()> {
    let (dims, ty) = (accessor.dimensions(), accessor.data_type());
    if dims != dimensions {
        return Err(format!("{semantic} accessor {} is {dims:?}; gbshade reads {dimensions:?}", accessor.index()));
    }
    if !types.contains(&ty) {
        let quantized = semantic != "indices" && ty != gltf::accessor::DataType::F32;
        let hint = if quantized { " (quantized attributes, KHR_mesh_quantization, are not supported)" } else { "" };
        return Err(format!(
            "{semantic} accessor {} has component type {ty:?}; gbshade reads {types:?}{hint}",
            accessor.index()
        ));
    }
    if semantic != "indices" && accessor.normalized() {
        return Err(format!(
            "{semantic} accessor {} is normalized integer data, which gbshade does not read",
            accessor.index()
        ));
    }
    Ok(())
}

/// Refuses accessors whose bytes lie outside their view or buffer, so reading cannot panic.
fn check_accessor(accessor: &gltf::Accessor, buffers: &[Vec<u8>]) -> LoadResult<()> {
    if accessor.sparse().is_some() {
        return Err(format!("accessor {} is sparse, which gbshade does not read", accessor.index()));
    }
    let view = accessor.view().ok_or_else(|| format!("accessor {} has no buffer view", accessor.index()))?;
    let buffer_len = buffers[view.buffer().index()].len();
    if view.offset().checked_add(view.length()).is_none_or(|end| end > buffer_len) {
        return Err(format!("buffer view {} runs past the end of its buffer", view.index()));
    }
    let element = accessor.size();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!("buffer view {} has stride {stride} below the element size {element}", view.index()));
    }
    let count = accessor.count();
    // The gltf crate computes count - 1 unchecked (an overflow panic, found by fuzzing);
    // glTF requires count >= 1 anyway.
    if count == 0 {
        return Err(format!("accessor {} has count 0; glTF requires at least 1", accessor.index()));
    }
    {
        let end = (count - 1)
            .checked_mul(stride)
            .and_then(|v| v.checked_add(accessor.offset()))
            .and_then(|v| v.checked_add(element));
        if end.is_none_or(|end| end > view.length()) {
            return Err(format!("accessor {} reads past the end of buffer view {}", accessor.index(), view.index()));
        }
    }
    Ok(())
}

fn read_uri(uri: &str, folder: Option<&Path>, limits: &Limits) -> LoadResult<Vec<u8>> {
    let max = limits.max_file_bytes();
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest.split_once(";base64,").ok_or("data URI is not base64")?;
        if payload.len() as u64 / 4 * 3 > max {
            return Err(format!("a data URI holds more than --max-model-size {} MiB", limits.max_file_mib));
        }
        return base64::engine::general_purpose::STANDARD.decode(payload).map_err(|e| format!("data URI: {e}"));
    }
    let folder = folder.ok_or_else(|| format!("buffer URI {uri:?} needs a folder to read from"))?;
    if uri.contains(':') || uri.starts_with('/') || uri.starts_with('\\') {
        return Err(format!(
            "buffer URI {uri:?} is refused: only relative paths inside the model's folder or data URIs are read"
        ));
    }
    let relative = PathBuf::from(percent_decode(uri));
    if relative.components().any(|c| !matches!(c, Component::Normal(_) | Component::CurDir)) {
        return Err(format!("buffer URI {uri:?} is refused: it leaves the model's folder"));
    }
    let base = folder.canonicalize().map_err(|e| format!("{}: {e}", folder.display()))?;
    let path = base.join(&relative).canonicalize().map_err(|e| format!("buffer {uri:?}: {e}"))?;
    if !path.starts_with(&base) {
        return Err(format!("buffer URI {uri:?} is refused: it resolves (through a link) outside the model's folder"));
    }
    let size = std::fs::metadata(&path).map_err(|e| format!("buffer {uri:?}: {e}"))?.len();
    if size > max {
        return Err(format!("buffer {uri:?} is {size} bytes; --max-model-size is {} MiB", limits.max_file_mib));
    }
    std::fs::read(&path).map_err(|e| format!("buffer {uri:?}: {e}"))
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_become_lists() {
        assert_eq!(triangles(Mode::TriangleStrip, &[0, 1, 2, 3]).unwrap(), vec![0, 1, 2, 2, 1, 3]);
        assert_eq!(triangles(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(), vec![0, 1, 2, 0, 2, 3]);
        assert!(triangles(Mode::Lines, &[0, 1]).is_err());
    }

    #[test]
    fn escaping_uris_are_refused() {
        let outside = std::env::temp_dir().join(format!("gbshade-outside-{}", std::process::id()));
        let inside = std::env::temp_dir().join(format!("gbshade-inside-{}", std::process::id()));
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::create_dir_all(&inside).unwrap();
        std::fs::write(outside.join("secret.bin"), [0u8; 16]).unwrap();
        let link = inside.join("link.bin");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(outside.join("secret.bin"), &link).unwrap();
        assert!(read_uri("link.bin", Some(&inside), &Limits::default())
            .unwrap_err()
            .contains("outside the model's folder"));
        let dir = std::env::temp_dir();
        for uri in ["/etc/passwd", "../x.bin", "http://example.com/x.bin", "file:///etc/passwd", "a/../../x.bin"] {
            assert!(read_uri(uri, Some(&dir), &Limits::default()).unwrap_err().contains("refused"), "{uri}");
        }
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("100%"), "100%");
    }
}
