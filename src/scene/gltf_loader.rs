//! Loads `.gltf` and `.glb` files: every triangle primitive of the default scene, node
//! transforms and default morph target weights applied, into one `Mesh`. Buffers are
//! resolved here rather than by the gltf crate so that a file can only reach data inside
//! its own folder (or in data URIs), and every accessor is bounds-checked as it is read
//! (`accessor.rs`). Transforms are composed and applied in f64, and the scene recentred
//! before it becomes f32, so that models far from the origin keep their detail.

use super::accessor::{self, VEC3_F32};
use super::mesh::{unit_or_z, Mesh};
use super::normals::{split_at_crease, DEFAULT_CREASE_ANGLE};
use super::Limits;
use base64::Engine;
use glam::{DMat3, DMat4, DVec3, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use std::path::{Component, Path, PathBuf};

type LoadResult<T> = Result<T, String>;

/// Loads a .gltf or .glb file within `limits`.
pub fn load(path: &Path, limits: &Limits) -> LoadResult<Mesh> {
    load_with_crease(path, limits, DEFAULT_CREASE_ANGLE)
}

/// `load` with the normals of primitives that have none split at `crease_degrees`
/// (`normals::split_at_crease`).
pub fn load_with_crease(path: &Path, limits: &Limits, crease_degrees: f32) -> LoadResult<Mesh> {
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
    from_bytes_with_crease(&bytes, Some(&folder), limits, crease_degrees)
}

/// Parses glTF JSON or GLB bytes; external buffers are looked up in `folder` (none
/// allowed when it is `None`). Models over `limits` (triangles, buffer sizes) are refused
/// before any buffer is read.
pub fn from_bytes(bytes: &[u8], folder: Option<&Path>, limits: &Limits) -> LoadResult<Mesh> {
    from_bytes_with_crease(bytes, folder, limits, DEFAULT_CREASE_ANGLE)
}

/// `from_bytes` with the normals of primitives that have none split at `crease_degrees`.
pub fn from_bytes_with_crease(
    bytes: &[u8],
    folder: Option<&Path>,
    limits: &Limits,
    crease_degrees: f32,
) -> LoadResult<Mesh> {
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

    let mut world = World::default();
    let reading = Reading { buffers: &buffers, max_bytes: limits.max_file_bytes(), crease_degrees };
    for node in scene.nodes() {
        add_node(&node, DMat4::IDENTITY, &reading, &mut world, 0)?;
    }
    if world.indices.is_empty() {
        return Err("the scene has no triangles".into());
    }
    let mesh = world.recentred();
    // Transforms can still carry finite input out of range (a huge scale): what leaves
    // the loader is a mesh the GPU can take.
    mesh.validate()?;
    Ok(mesh)
}

/// Parses and validates the document. The gltf crate trusts two things it should not
/// (both panics found by fuzzing), so they are checked first: a GLB's declared length,
/// and the accessor a primitive's POSITION names, which its validation indexes unchecked.
/// (A third, accessors with count 0, is refused in `accessor::read`.)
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
    if !bytes.starts_with(b"glTF") && bytes.trim_ascii_start().first() != Some(&b'{') {
        // The JSON parser's own message ("expected ident at line 1 column 2") says
        // nothing about what the file is.
        let head = &bytes[..bytes.len().min(512)];
        let looks = match std::str::from_utf8(head) {
            _ if bytes.is_empty() => "it is empty",
            Ok(text) if !text.contains('\0') => "it looks like text",
            Err(e) if e.valid_up_to() + 4 > head.len() && !head.contains(&0) => "it looks like text",
            _ => "it looks like binary data",
        };
        return Err(format!(
            "not a valid glTF or GLB file: it does not start with a JSON object or the binary glTF magic \"glTF\" ({looks})"
        ));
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

/// The buffers every accessor reads from, and the most bytes a view-less accessor may
/// allocate (`--max-model-size`, as for a buffer).
struct Reading<'a> {
    buffers: &'a [Vec<u8>],
    max_bytes: u64,
    /// Where the normals of a primitive without its own are split.
    crease_degrees: f32,
}

impl Reading<'_> {
    fn vec3(&self, accessor: &gltf::Accessor) -> LoadResult<Vec<Vec3>> {
        Ok(accessor::read(accessor, &VEC3_F32, self.buffers, self.max_bytes)?.into_iter().map(Vec3::from).collect())
    }
}

/// The scene as it is gathered: world positions in f64, so that a node far from the
/// origin loses nothing before `recentred` brings the whole scene back to it.
#[derive(Default)]
struct World {
    positions: Vec<DVec3>,
    normals: Vec<Vec3>,
    indices: Vec<u32>,
}

impl World {
    /// Appends `part` transformed by `transform` (normals by its inverse transpose). A
    /// mirroring transform flips the winding so front faces stay front faces.
    fn append(&mut self, part: &Mesh, transform: DMat4) -> LoadResult<()> {
        let base = self.positions.len();
        u32::try_from(base + part.positions.len())
            .map_err(|_| "the scene has more vertices than u32 indices address")?;
        let linear = DMat3::from_mat4(transform);
        let normal_matrix = linear.inverse().transpose();
        self.positions.extend(part.positions.iter().map(|p| transform.transform_point3(p.as_dvec3())));
        self.normals.extend(part.normals.iter().map(|n| unit_or_z((normal_matrix * n.as_dvec3()).as_vec3())));
        let (base, mirrored) = (base as u32, linear.determinant() < 0.0);
        for tri in part.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0] + base, tri[1] + base, tri[2] + base];
            self.indices.extend(if mirrored { [a, c, b] } else { [a, b, c] });
        }
        Ok(())
    }

    /// The mesh relative to the centre of the scene's bounding box, in f32.
    fn recentred(self) -> Mesh {
        let (lo, hi) = self
            .positions
            .iter()
            .fold((DVec3::splat(f64::MAX), DVec3::splat(f64::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let origin = (lo + hi) * 0.5;
        Mesh {
            positions: self.positions.iter().map(|&p| (p - origin).as_vec3()).collect(),
            normals: self.normals,
            indices: self.indices,
            origin,
        }
    }
}

fn add_node(node: &gltf::Node, parent: DMat4, reading: &Reading, out: &mut World, depth: usize) -> LoadResult<()> {
    if depth > MAX_NODE_DEPTH {
        return Err(format!("node hierarchy deeper than {MAX_NODE_DEPTH} levels (a cycle?)"));
    }
    // The gltf crate gives the node's own matrix in f32; composing in f64 keeps a far
    // parent's translation from swallowing a near child's detail.
    let local = node.transform().matrix().map(|column| column.map(f64::from));
    let transform = parent * DMat4::from_cols_array_2d(&local);
    if !transform.is_finite() {
        return Err(format!("node {} has a non-finite transform", node.index()));
    }
    if let Some(gltf_mesh) = node.mesh() {
        // A node's weights override its mesh's (glTF 2.0, 3.7.2.2); none means all zero.
        let weights = node.weights().or(gltf_mesh.weights()).unwrap_or(&[]);
        for primitive in gltf_mesh.primitives() {
            let part = read_primitive(&primitive, weights, reading)
                .map_err(|e| format!("mesh {} primitive {}: {e}", gltf_mesh.index(), primitive.index()))?;
            out.append(&part, transform)?;
        }
    }
    for child in node.children() {
        add_node(&child, transform, reading, out, depth + 1)?;
    }
    Ok(())
}

fn read_primitive(primitive: &gltf::Primitive, weights: &[f32], reading: &Reading) -> LoadResult<Mesh> {
    let positions_accessor = primitive.get(&gltf::Semantic::Positions).ok_or("no POSITION attribute")?;
    check_type("POSITION", &positions_accessor, Dimensions::Vec3, &[DataType::F32])?;
    let mut positions = reading.vec3(&positions_accessor)?;
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(format!("position {i} is not finite"));
    }
    let normals_accessor = primitive.get(&gltf::Semantic::Normals);
    let mut normals = match &normals_accessor {
        Some(a) => {
            check_type("NORMAL", a, Dimensions::Vec3, &[DataType::F32])?;
            let normals = reading.vec3(a)?;
            if let Some(i) = normals.iter().position(|n| !n.is_finite()) {
                return Err(format!("normal {i} is not finite"));
            }
            if normals.len() != positions.len() {
                return Err(format!("{} normals for {} positions", normals.len(), positions.len()));
            }
            Some(normals)
        }
        None => None,
    };
    morph(primitive, weights, reading, &mut positions, normals.as_mut())?;
    let count = positions.len() as u32;
    let raw: Vec<u32> = match primitive.indices() {
        Some(a) => {
            check_type("indices", &a, Dimensions::Scalar, &[DataType::U8, DataType::U16, DataType::U32])?;
            accessor::read(&a, &accessor::unsigned(a.data_type().size()), reading.buffers, reading.max_bytes)?
        }
        None => (0..count).collect(),
    };
    if let Some((i, &v)) = raw.iter().enumerate().find(|(_, &v)| v >= count) {
        return Err(format!("index {i} is {v}, past the {count} vertices"));
    }
    let indices = triangles(primitive.mode(), &raw)?;
    let (positions, normals, indices) = match normals {
        Some(normals) => (positions, normals.into_iter().map(unit_or_z).collect(), indices),
        None => split_at_crease(&positions, &indices, reading.crease_degrees),
    };
    Ok(Mesh { positions, normals, indices, ..Default::default() })
}

/// Applies the morph targets with non-zero `weights` to `positions` and, when the file
/// has them, `normals` (which the caller normalizes). Targets weighted zero contribute
/// nothing and are not read, but their accessors' types are checked as the others are. Tangent targets are ignored: gbshade reads no tangents.
fn morph(
    primitive: &gltf::Primitive,
    weights: &[f32],
    reading: &Reading,
    positions: &mut [Vec3],
    mut normals: Option<&mut Vec<Vec3>>,
) -> LoadResult<()> {
    let targets = primitive.morph_targets().len();
    if targets == 0 {
        return Ok(());
    }
    if !weights.is_empty() && weights.len() != targets {
        return Err(format!("{} weights for {targets} morph targets", weights.len()));
    }
    if let Some(w) = weights.iter().find(|w| !w.is_finite()) {
        return Err(format!("morph weight {w} is not finite"));
    }
    let count = positions.len();
    let read = |semantic: &str, k: usize, accessor: &gltf::Accessor| -> LoadResult<Vec<Vec3>> {
        let what = format!("morph target {k} {semantic}");
        check_type(&what, accessor, Dimensions::Vec3, &[DataType::F32])?;
        let deltas = reading.vec3(accessor)?;
        if deltas.len() != count {
            return Err(format!("{what} has {} elements for {count} vertices", deltas.len()));
        }
        Ok(deltas)
    };
    for (k, target) in primitive.morph_targets().enumerate() {
        // No weights means all zero.
        let weight = weights.get(k).copied().unwrap_or(0.0);
        if weight == 0.0 {
            // Not read, but a target of the wrong type is a broken file all the same
            // (another weight, an animation, would read it).
            let typed = [("POSITION", target.positions()), ("NORMAL", target.normals())];
            for (semantic, accessor) in typed.iter().filter_map(|(s, a)| Some((s, a.as_ref()?))) {
                check_type(&format!("morph target {k} {semantic}"), accessor, Dimensions::Vec3, &[DataType::F32])?;
            }
            continue;
        }
        if let Some(a) = target.positions() {
            for (p, d) in positions.iter_mut().zip(read("POSITION", k, &a)?) {
                *p += weight * d;
            }
        }
        if let (Some(normals), Some(a)) = (normals.as_deref_mut(), target.normals()) {
            for (n, d) in normals.iter_mut().zip(read("NORMAL", k, &a)?) {
                *n += weight * d;
            }
        }
    }
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(format!("morphed position {i} is not finite"));
    }
    if let Some(i) = normals.and_then(|n| n.iter().position(|n| !n.is_finite())) {
        return Err(format!("morphed normal {i} is not finite"));
    }
    Ok(())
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
