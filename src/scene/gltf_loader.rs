//! Loads `.gltf` and `.glb` files: every triangle primitive of the default scene, node
//! transforms applied, into one `Mesh`. Buffers are resolved here rather than by the gltf
//! crate so that a file can only reach data inside its own folder (or in data URIs), and
//! every accessor is bounds-checked before it is read.

use super::mesh::{area_weighted_normals, unit_or_z, Mesh};
use base64::Engine;
use glam::{Mat4, Vec3};
use gltf::mesh::Mode;
use std::path::{Component, Path, PathBuf};

/// The largest model file or external buffer gbshade reads.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

type LoadResult<T> = Result<T, String>;

pub fn load(path: &Path) -> LoadResult<Mesh> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > MAX_FILE_BYTES {
        return Err(format!("the file is {size} bytes; the limit is {MAX_FILE_BYTES}"));
    }
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    let folder = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    from_bytes(&bytes, Some(&folder))
}

/// Parses glTF JSON or GLB bytes; external buffers are looked up in `folder` (none
/// allowed when it is `None`).
pub fn from_bytes(bytes: &[u8], folder: Option<&Path>) -> LoadResult<Mesh> {
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| format!("not a valid glTF or GLB file: {e}"))?;
    let buffers = gltf
        .buffers()
        .map(|buffer| {
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => gltf
                    .blob
                    .clone()
                    .ok_or_else(|| "buffer refers to a GLB binary chunk that is missing".to_string())?,
                gltf::buffer::Source::Uri(uri) => read_uri(uri, folder)?,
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

    let scene = gltf.default_scene().or_else(|| gltf.scenes().next()).ok_or("the file has no scene")?;
    let mut mesh = Mesh::default();
    for node in scene.nodes() {
        add_node(&node, Mat4::IDENTITY, &buffers, &mut mesh, 0)?;
    }
    if mesh.indices.is_empty() {
        return Err("the scene has no triangles".into());
    }
    Ok(mesh)
}

fn add_node(node: &gltf::Node, parent: Mat4, buffers: &[Vec<u8>], out: &mut Mesh, depth: usize) -> LoadResult<()> {
    if depth > 64 {
        return Err("node hierarchy deeper than 64 levels (a cycle?)".into());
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
    let positions_accessor = primitive.get(&gltf::Semantic::Positions).ok_or("no POSITION attribute")?;
    check_accessor(&positions_accessor, buffers)?;
    if let Some(a) = primitive.get(&gltf::Semantic::Normals) {
        check_accessor(&a, buffers)?;
    }
    if let Some(a) = primitive.indices() {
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
        Some(n) => n.map(|n| unit_or_z(Vec3::from(n))).collect(),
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
    if count > 0 {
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

fn read_uri(uri: &str, folder: Option<&Path>) -> LoadResult<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest.split_once(";base64,").ok_or("data URI is not base64")?;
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
    if size > MAX_FILE_BYTES {
        return Err(format!("buffer {uri:?} is {size} bytes; the limit is {MAX_FILE_BYTES}"));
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
        let dir = std::env::temp_dir();
        for uri in ["/etc/passwd", "../x.bin", "http://example.com/x.bin", "file:///etc/passwd", "a/../../x.bin"] {
            assert!(read_uri(uri, Some(&dir)).unwrap_err().contains("refused"), "{uri}");
        }
    }

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("100%"), "100%");
    }
}
