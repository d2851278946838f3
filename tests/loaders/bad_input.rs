//! Bad input is a clear error, never a crash: each malformed model, refused URI, limit and
//! bad output path below is fed to the CLI, which must exit 1 (2 for usage errors) with a
//! message naming the problem. Models are refused before any GPU work.

use crate::common;

use common::gbshade;
use common::gltf::{data_uri, glb, triangle, write_json};

use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Renders `model` (tiny image) and returns (exit code, stderr).
fn render(model: &Path, extra: &[&str]) -> (Option<i32>, String) {
    let out_png = model.with_extension("png");
    let mut args =
        vec!["render", "--size", "32x24", "--model", model.to_str().unwrap(), "--out", out_png.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = gbshade(&args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn assert_refused(model: &Path, message: &str) {
    let (code, stderr) = render(model, &[]);
    assert_eq!(code, Some(1), "{}: expected exit 1, stderr: {stderr}", model.display());
    assert!(stderr.contains(message), "{}: expected {message:?} in: {stderr}", model.display());
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn dir(name: &str) -> PathBuf {
    let d = common::output_dir(&format!("bad_input/{name}"));
    d
}

/// Applies `edit` to the valid triangle and writes it as NAME.gltf.
fn variant(dir: &Path, name: &str, edit: impl FnOnce(&mut Value)) -> PathBuf {
    let (mut json, _) = triangle();
    edit(&mut json);
    write_json(dir, &format!("{name}.gltf"), &json)
}

#[test]
fn the_valid_triangle_renders() {
    let d = dir("valid");
    let (json, bytes) = triangle();
    let path = write_json(&d, "triangle.gltf", &json);
    let (code, stderr) = render(&path, &[]);
    assert_eq!(code, Some(0), "{stderr}");
    // The same as GLB, its buffer in the binary chunk.
    let mut glb_json = json.clone();
    glb_json["buffers"][0] = json!({ "byteLength": bytes.len() });
    let path = d.join("triangle.glb");
    std::fs::write(&path, glb(&glb_json, &bytes)).unwrap();
    let (code, stderr) = render(&path, &[]);
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn u8_and_u32_indices_load_like_u16() {
    let d = dir("index_types");
    let reference = gbshade::scene::load_model(write_json(&d, "u16.gltf", &triangle().0).to_str().unwrap()).unwrap();
    for (component_type, bytes) in [(5121u32, vec![0u8, 1, 2, 0]), (5125, bytemuck::cast_slice(&[0u32, 1, 2]).to_vec())]
    {
        let (mut json, mut buffer) = triangle();
        buffer.truncate(72);
        buffer.extend_from_slice(&bytes);
        json["buffers"][0] = json!({ "byteLength": buffer.len(), "uri": data_uri(&buffer) });
        json["bufferViews"][2]["byteLength"] = json!(bytes.len());
        json["accessors"][2]["componentType"] = json!(component_type);
        let path = write_json(&d, &format!("indices_{component_type}.gltf"), &json);
        let mesh = gbshade::scene::load_model(path.to_str().unwrap()).unwrap();
        assert_eq!(mesh.indices, reference.indices, "component type {component_type}");
        assert_eq!(mesh.positions, reference.positions);
    }
}

#[test]
fn malformed_containers_are_refused() {
    let d = dir("containers");
    let path = d.join("broken.gltf");
    std::fs::write(&path, b"{ \"asset\": { \"version\": \"2.0\" }, \"meshes\": [").unwrap();
    assert_refused(&path, "not a valid glTF or GLB file");

    let (json, bytes) = triangle();
    let mut glb_json = json.clone();
    glb_json["buffers"][0] = json!({ "byteLength": bytes.len() });
    let whole = glb(&glb_json, &bytes);
    let path = d.join("truncated.glb");
    std::fs::write(&path, &whole[..whole.len() - 40]).unwrap();
    assert_refused(&path, "not a valid glTF or GLB file");

    let mut wrong_magic = whole.clone();
    wrong_magic[..4].copy_from_slice(b"glTf");
    let path = d.join("magic.glb");
    std::fs::write(&path, &wrong_magic).unwrap();
    assert_refused(&path, "not a valid glTF or GLB file");

    let mut version1 = whole.clone();
    version1[4..8].copy_from_slice(&1u32.to_le_bytes());
    let path = d.join("version1.glb");
    std::fs::write(&path, &version1).unwrap();
    assert_refused(&path, "not a valid glTF or GLB file");

    // Found by fuzzing: a declared length below the header's 12 bytes.
    let mut short_length = whole.clone();
    short_length[8..12].copy_from_slice(&4u32.to_le_bytes());
    let path = d.join("short_length.glb");
    std::fs::write(&path, &short_length).unwrap();
    assert_refused(&path, "less than the header itself");

    let path = d.join("empty.glb");
    std::fs::write(&path, b"").unwrap();
    assert_refused(&path, "not a valid glTF or GLB file");
}

#[test]
fn bad_buffers_and_accessors_are_refused() {
    let d = dir("accessors");
    assert_refused(
        &variant(&d, "short_buffer", |j| j["buffers"][0]["byteLength"] = json!(4000)),
        "declares 4000 bytes but has 80",
    );
    assert_refused(&variant(&d, "missing_buffer", |j| j["buffers"][0]["uri"] = json!("nowhere.bin")), "nowhere.bin");
    assert_refused(
        &variant(&d, "view_past_buffer", |j| j["bufferViews"][1]["byteLength"] = json!(400)),
        "runs past the end of its buffer",
    );
    assert_refused(
        &variant(&d, "offset_past_view", |j| j["accessors"][0]["byteOffset"] = json!(24)),
        "reads past the end of buffer view",
    );
    assert_refused(
        &variant(&d, "stride_past_view", |j| j["bufferViews"][0]["byteStride"] = json!(32)),
        "reads past the end of buffer view",
    );
    assert_refused(
        &variant(&d, "count_past_view", |j| j["accessors"][2]["count"] = json!(30)),
        "reads past the end of buffer view",
    );
    assert_refused(
        &variant(&d, "positions_vec2", |j| j["accessors"][0]["type"] = json!("VEC2")),
        "POSITION accessor 0 is Vec2",
    );
    assert_refused(
        &variant(&d, "quantized_positions", |j| j["accessors"][0]["componentType"] = json!(5123)),
        "KHR_mesh_quantization",
    );
    assert_refused(
        &variant(&d, "float_indices", |j| j["accessors"][2]["componentType"] = json!(5126)),
        "indices accessor 2 has component type F32",
    );
    // Sparse accessors are read now; tests/loaders/loader.rs refuses the bad ones.
    assert_refused(
        &variant(&d, "no_view", |j| {
            j["accessors"][0].as_object_mut().unwrap().remove("bufferView").map(|_| ()).unwrap()
        }),
        "accessors[0].bufferView: Missing data",
    );
}

#[test]
fn bad_geometry_is_refused_or_tolerated() {
    let d = dir("geometry");
    let (mut json, mut bytes) = triangle();
    // Index 3 on 3 vertices.
    bytes[72..74].copy_from_slice(&3u16.to_le_bytes());
    json["buffers"][0]["uri"] = json!(data_uri(&bytes));
    assert_refused(&write_json(&d, "index_past_end.gltf", &json), "index 0 is 3, past the 3 vertices");

    let (mut json, mut bytes) = triangle();
    bytes[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
    json["buffers"][0]["uri"] = json!(data_uri(&bytes));
    assert_refused(&write_json(&d, "nan_position.gltf", &json), "position 0 is not finite");

    let (mut json, mut bytes) = triangle();
    bytes[40..44].copy_from_slice(&f32::INFINITY.to_le_bytes());
    json["buffers"][0]["uri"] = json!(data_uri(&bytes));
    assert_refused(&write_json(&d, "inf_normal.gltf", &json), "normal 0 is not finite");

    assert_refused(
        &variant(&d, "points", |j| j["meshes"][0]["primitives"][0]["mode"] = json!(0)),
        "Points is not triangles",
    );
    assert_refused(
        &variant(&d, "lines", |j| j["meshes"][0]["primitives"][0]["mode"] = json!(1)),
        "Lines is not triangles",
    );
    assert_refused(&variant(&d, "empty_scene", |j| j["scenes"][0]["nodes"] = json!([])), "no triangles");
    assert_refused(&variant(&d, "empty_mesh", |j| j["meshes"][0]["primitives"] = json!([])), "no triangles");
    assert_refused(
        &variant(&d, "no_scene", |j| {
            j.as_object_mut().unwrap().remove("scene");
            j["scenes"] = json!([]);
        }),
        "no scene",
    );

    // A strip and a fan of three vertices are one triangle each, and render.
    for (mode, name) in [(5, "strip"), (6, "fan")] {
        let path = variant(&d, name, |j| j["meshes"][0]["primitives"][0]["mode"] = json!(mode));
        let (code, stderr) = render(&path, &[]);
        assert_eq!(code, Some(0), "{name}: {stderr}");
    }
    // A zero-area triangle (all three vertices equal) next to a good one, with no normals:
    // tolerated, every normal a unit vector.
    let positions: [f32; 18] =
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 2.0, 2.0, 0.0, 2.0, 2.0, 0.0, 2.0, 2.0, 0.0];
    let bytes: Vec<u8> = bytemuck::cast_slice(&positions).to_vec();
    let json = json!({
        "asset": { "version": "2.0" }, "scenes": [{ "nodes": [0] }], "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "buffers": [{ "byteLength": bytes.len(), "uri": data_uri(&bytes) }],
        "bufferViews": [{ "buffer": 0, "byteLength": bytes.len() }],
        "accessors": [{ "bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [2.0, 2.0, 0.0] }]
    });
    let path = write_json(&d, "degenerate.gltf", &json);
    let mesh = gbshade::scene::load_model(path.to_str().unwrap()).unwrap();
    assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
    let (code, stderr) = render(&path, &[]);
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn buffer_uris_outside_the_model_folder_are_refused() {
    let d = dir("uris");
    let outside = common::output_dir("bad_input_outside");
    std::fs::write(outside.join("secret.bin"), [0u8; 80]).unwrap();
    for (name, uri) in [
        ("absolute", outside.join("secret.bin").to_str().unwrap().to_string()),
        ("dotdot", "../bad_input_outside/secret.bin".to_string()),
        ("http", "http://example.com/secret.bin".to_string()),
        ("file", format!("file://{}", outside.join("secret.bin").display())),
    ] {
        assert_refused(&variant(&d, name, |j| j["buffers"][0]["uri"] = json!(uri)), "refused");
    }
    let link = d.join("link.bin");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(outside.join("secret.bin"), &link).unwrap();
    assert_refused(
        &variant(&d, "symlink", |j| j["buffers"][0]["uri"] = json!("link.bin")),
        "outside the model's folder",
    );
    // A relative buffer inside the folder is fine.
    let (json, bytes) = triangle();
    std::fs::write(d.join("triangle.bin"), &bytes).unwrap();
    let mut external = json.clone();
    external["buffers"][0]["uri"] = json!("triangle.bin");
    let (code, stderr) = render(&write_json(&d, "external.gltf", &external), &[]);
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn limits_are_checked_before_upload() {
    let d = dir("limits");
    let (json, _) = triangle();
    let path = write_json(&d, "triangle.gltf", &json);
    let (code, stderr) = render(&path, &["--max-triangles", "0"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--max-triangles is 0"), "{stderr}");
    let (code, stderr) = render(Path::new("builtin:relief"), &["--max-triangles", "1000"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("307200 triangles exceed --max-triangles 1000"), "{stderr}");
    // The glTF path counts before reading: two instances of the triangle exceed 1.
    let path = variant(&d, "two", |j| {
        j["nodes"] = json!([{ "children": [1, 2] }, { "mesh": 0 }, { "mesh": 0, "translation": [2.0, 0.0, 0.0] }]);
    });
    let (code, stderr) = render(&path, &["--max-triangles", "1"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("2 triangles exceed --max-triangles 1"), "{stderr}");
    // File and data URI sizes: a 1.5 MiB data URI over a 1 MiB limit, and the file itself.
    // The triangle's own data first (a mesh of only zero-area triangles is refused), then zeros.
    let mut big = triangle().1;
    big.resize(3 << 19, 0);
    let path = variant(&d, "big_data_uri", |j| {
        j["buffers"][0]["uri"] = json!(data_uri(&big));
        j["buffers"][0]["byteLength"] = json!(big.len());
    });
    let (code, stderr) = render(&path, &["--max-model-size", "4"]);
    assert_eq!(code, Some(0), "within the limit: {stderr}");
    let (code, stderr) = render(&path, &["--max-model-size", "1"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("is 2097") && stderr.contains("--max-model-size is 1 MiB"),
        "the file (2 MiB of base64) is refused first: {stderr}"
    );
    // GPU memory: 4096x4096 targets need far more than 64 MiB (without --tile the frame
    // would render in tiles that fit; one tile of the whole frame does not).
    let out = gbshade(&[
        "render",
        "--size",
        "4096x4096",
        "--tile",
        "4096x4096",
        "--max-gpu-memory",
        "64",
        "--out",
        d.join("big.png").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--max-gpu-memory is 64 MiB"), "{stderr}");
    // Tiles past the device's limit are usage errors (without --tile the frame renders in
    // tiles that fit, in minutes).
    let out = gbshade(&[
        "render",
        "--size",
        "16384x16384",
        "--tile",
        "16384x16384",
        "--out",
        d.join("huge.png").to_str().unwrap(),
        "--max-gpu-memory",
        "1000000",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(1) || out.status.code() == Some(2), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

// Output paths (missing folders made, refused ones named): tests/cli/cli_outputs.rs.

#[test]
fn out_of_memory_is_an_error_not_a_panic() {
    let renderer = common::renderer();
    let result = gbshade::gpu::Buffer::new(
        renderer.gpu(),
        "huge",
        1 << 50,
        ash::vk::BufferUsageFlags::STORAGE_BUFFER,
        gbshade::gpu::MemoryLocation::GpuOnly,
    );
    match result {
        Err(gbshade::Error::Memory(message)) => assert!(message.contains("huge"), "{message}"),
        Err(other) => panic!("expected a memory error, got {other}"),
        Ok(_) => panic!("a 1 PiB buffer was allocated"),
    }
    // The buffer handle created before the failed allocation is destroyed: no validation
    // message about leaked objects.
    common::finish(renderer);
}

#[test]
fn a_text_file_named_gltf_and_a_directory_are_named_as_such() {
    let d = dir("not_models");
    let path = d.join("notes.gltf");
    std::fs::write(&path, "hello, this is not JSON\n").unwrap();
    assert_refused(
        &path,
        "not a valid glTF or GLB file: it does not start with a JSON object or the binary glTF magic \"glTF\" (it looks like text)",
    );
    let path = d.join("noise.glb");
    std::fs::write(&path, [0x89u8, 0, 0xff, 0xfe, 7, 0, 0, 0]).unwrap();
    assert_refused(&path, "(it looks like binary data)");
    let folder = d.join("models.glb");
    std::fs::create_dir_all(&folder).unwrap();
    let (code, stderr) = render(&folder, &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("is a directory; give a model file (.gltf, .glb, .obj, .ply, .stl) or builtin:NAME"),
        "{stderr}"
    );
    assert!(stderr.starts_with("gbshade: error: "), "{stderr}");
}

#[test]
fn an_ascii_stl_cut_mid_facet_is_refused_naming_the_line() {
    let d = dir("truncated_stl");
    let path = d.join("cut.stl");
    let facet = "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n";
    // Upper case, as some CAD exporters write it, and cut inside the second facet's loop.
    let text = format!("solid part\n{facet}{}", &facet[..60]).to_ascii_uppercase();
    std::fs::write(&path, &text).unwrap();
    assert_refused(&path, "line 12: the file ends inside a loop (begun on line 10");
}
