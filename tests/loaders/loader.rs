//! The glTF loader through the library API (and, where the working folder matters, the
//! CLI): what it reads (buffers beside a bare file name, far-from-origin scenes, sparse
//! accessors, morph targets) and what it refuses, each refusal with its own message.

use crate::common;

use common::gltf::{data_uri, glb_chunks, triangle, write_json, Builder};
use gbshade::params::Limits;
use gbshade::scene::gltf_loader::from_bytes;
use gbshade::scene::Mesh;
use glam::{DVec3, Vec3};
use serde_json::{json, Value};
use std::f32::consts::PI;

fn load(json: &Value) -> Result<Mesh, String> {
    from_bytes(&serde_json::to_vec(json).unwrap(), None, &Limits::default())
}

/// Loads `json`, which must be refused with `message`.
#[track_caller]
fn assert_refused(json: &Value, message: &str) {
    match load(json) {
        Ok(_) => panic!("loaded, expected refusal with {message:?}"),
        Err(e) => assert!(e.contains(message), "expected {message:?} in: {e}"),
    }
}

/// World-space position `i` (the loader recentres, recording where on `origin`).
fn world(mesh: &Mesh, i: usize) -> DVec3 {
    mesh.positions[i].as_dvec3() + mesh.origin
}

// ---- 1: buffers beside a bare file name -------------------------------------------------

#[test]
fn a_bare_model_name_reads_its_buffer_from_the_working_folder() {
    let dir = common::output_dir("loader/bare_name");
    let (mut json, bytes) = triangle();
    std::fs::write(dir.join("scene.bin"), &bytes).unwrap();
    json["buffers"][0]["uri"] = json!("scene.bin");
    write_json(&dir, "scene.gltf", &json);
    let out = common::gbshade_in(&dir, &["render", "--size", "32x24", "--model", "scene.gltf", "--out", "scene.png"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

// ---- 2: far from the origin -------------------------------------------------------------

/// A bumpy sphere (radius 4, bumps of 0.25, 96 x 48 segments, no normals) under one node
/// translated by `translation`. At 1e7 an f32 holds whole units only, so baking the node
/// into f32 positions collapses this detail onto a 1-unit grid.
fn bumpy_sphere(translation: [f64; 3]) -> Value {
    let (segments, rings) = (96u32, 48u32);
    let mut positions = Vec::new();
    for j in 0..=rings {
        let theta = PI * j as f32 / rings as f32;
        for i in 0..=segments {
            let phi = 2.0 * PI * i as f32 / segments as f32;
            let r = 4.0 + 0.25 * (7.0 * theta).sin() * (9.0 * phi).sin();
            positions.push([r * theta.sin() * phi.cos(), r * theta.cos(), r * theta.sin() * phi.sin()]);
        }
    }
    let mut indices = Vec::new();
    for j in 0..rings {
        for i in 0..segments {
            let a = j * (segments + 1) + i;
            let b = a + segments + 1;
            indices.extend([a, a + 1, b, a + 1, b + 1, b]);
        }
    }
    let mut builder = Builder::default();
    let position = builder.vec3(&positions);
    let index = builder.indices(&indices);
    builder.document(
        json!([{ "primitives": [{ "attributes": { "POSITION": position }, "indices": index }] }]),
        json!([{ "mesh": 0, "translation": translation }]),
        &[0],
    )
}

#[test]
fn a_model_far_from_the_origin_renders_as_at_the_origin() {
    let near = load(&bumpy_sphere([0.0; 3])).unwrap();
    let far = load(&bumpy_sphere([1e7, -1e7, 1e7])).unwrap();
    let mut renderer = common::renderer();
    let params = common::ortho_params(192, 192);
    let expected = common::render(&mut renderer, &near, &params);
    let actual = common::render(&mut renderer, &far, &params);
    let max_difference = actual.color.iter().zip(&expected.color).map(|(a, e)| a.abs_diff(*e)).max().unwrap();
    println!("max colour difference, 1e7 against the origin: {max_difference}/255");
    // 1/255: one step of the 8-bit target, for rounding in positions that differ in
    // their last f32 bits after recentring.
    if max_difference > 1 {
        let dir = common::dump_mismatch("loader/far_from_origin", 192, 192, &actual.color, &expected.color);
        panic!("max colour difference {max_difference}/255 at 1e7; images in {}", dir.display());
    }
    common::finish(renderer);
}

#[test]
fn mirroring_far_from_the_origin_keeps_normals_and_winding() {
    // The valid triangle faces +z; a node mirrors x and stretches y, far away.
    let (mut json, _) = triangle();
    json["nodes"] = json!([{ "mesh": 0, "translation": [3e6, 0.0, -2e7], "scale": [-1.0, 2.0, 1.0] }]);
    let mesh = load(&json).unwrap();
    assert_eq!(mesh.indices, vec![0, 2, 1], "a mirroring node flips the winding");
    assert!((world(&mesh, 1) - DVec3::new(3e6 - 1.0, 0.0, -2e7)).length() < 1e-6, "{}", world(&mesh, 1));
    assert!((world(&mesh, 2) - DVec3::new(3e6, 2.0, -2e7)).length() < 1e-6, "{}", world(&mesh, 2));
    for n in &mesh.normals {
        assert!(n.distance(Vec3::Z) < 1e-6, "inverse transpose keeps the normal on z: {n}");
    }
    // Sheared by a rotation (45 degrees about y) inside a stretch along x, the triangle's
    // plane turns; its normals must stay perpendicular (the matrix itself would tilt them).
    json["nodes"] = json!([
        { "scale": [3.0, 1.0, 1.0], "translation": [1e7, 0.0, 0.0], "children": [1] },
        { "mesh": 0, "rotation": [0.0, 0.3826834, 0.0, 0.9238795] }
    ]);
    json["scenes"][0]["nodes"] = json!([0]);
    let mesh = load(&json).unwrap();
    let edge = |a: usize, b: usize| (world(&mesh, b) - world(&mesh, a)).as_vec3();
    for n in &mesh.normals {
        assert!(n.dot(edge(0, 1)).abs() < 1e-5 && n.dot(edge(0, 2)).abs() < 1e-5, "{n}");
        assert!(n.dot(edge(0, 1).cross(edge(0, 2))) > 0.0, "the normal faces the front side");
    }
}

// ---- 3: sparse accessors ----------------------------------------------------------------

/// A 4 x 3 grid of positions in z = 0 (two triangles per cell); sparse accessor 0 lifts
/// vertices 5, 6 and 10 to z = 1 (as Khronos's SimpleSparseAccessor lifts a few of its
/// grid's vertices). `index_type` is the sparse indices' component type.
fn sparse_grid(index_type: u32) -> (Value, Vec<[f32; 3]>) {
    let grid: Vec<[f32; 3]> = (0..12).map(|k| [(k % 4) as f32, (k / 4) as f32, 0.0]).collect();
    let lifted = [5u32, 6, 10];
    let mut builder = Builder::default();
    let base = builder.view(bytemuck::cast_slice(&grid));
    let index_bytes: Vec<u8> = match index_type {
        5121 => lifted.iter().map(|&i| i as u8).collect(),
        5123 => lifted.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
        _ => lifted.iter().flat_map(|&i| i.to_le_bytes()).collect(),
    };
    let sparse_indices = builder.view(&index_bytes);
    let values: Vec<[f32; 3]> = lifted.iter().map(|&i| [grid[i as usize][0], grid[i as usize][1], 1.0]).collect();
    let sparse_values = builder.view(bytemuck::cast_slice(&values));
    builder.accessor(json!({
        "bufferView": base, "componentType": 5126, "count": 12, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [3.0, 2.0, 1.0],
        "sparse": {
            "count": 3,
            "indices": { "bufferView": sparse_indices, "componentType": index_type },
            "values": { "bufferView": sparse_values }
        }
    }));
    let cells: Vec<u32> = (0..2u32)
        .flat_map(|j| (0..3u32).map(move |i| j * 4 + i))
        .flat_map(|a| [a, a + 1, a + 5, a, a + 5, a + 4])
        .collect();
    let index = builder.indices(&cells);
    let json = builder.document(
        json!([{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": index }] }]),
        json!([{ "mesh": 0 }]),
        &[0],
    );
    let mut expected = grid;
    for &i in &lifted {
        expected[i as usize][2] = 1.0;
    }
    (json, expected)
}

#[test]
fn sparse_accessors_replace_their_listed_elements() {
    for index_type in [5121, 5123, 5125] {
        let (json, expected) = sparse_grid(index_type);
        let mesh = load(&json).unwrap_or_else(|e| panic!("component type {index_type}: {e}"));
        for (i, p) in expected.iter().enumerate() {
            assert!((world(&mesh, i) - Vec3::from(*p).as_dvec3()).length() < 1e-6, "{index_type}: vertex {i}");
        }
    }
    // Without a buffer view the base is zeros: only the listed vertices move off (0, 0, 0).
    let (mut json, _) = sparse_grid(5123);
    json["accessors"][0].as_object_mut().unwrap().remove("bufferView");
    let mesh = load(&json).unwrap();
    assert_eq!(world(&mesh, 5), DVec3::new(1.0, 1.0, 1.0));
    assert_eq!(world(&mesh, 10), DVec3::new(2.0, 2.0, 1.0));
    assert_eq!(world(&mesh, 0), DVec3::ZERO);
}

#[test]
fn bad_sparse_accessors_are_refused() {
    let (json, _) = sparse_grid(5123);
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut j = json.clone();
        f(&mut j);
        j
    };
    // Sparse indices [5, 6, 10] as u16; byte 4 holds the third. 12 is past the 12 vertices.
    let mut past_count = json.clone();
    let mut builder_bytes = base64_payload(&json);
    let at = json["bufferViews"][1]["byteOffset"].as_u64().unwrap() as usize + 4;
    builder_bytes[at..at + 2].copy_from_slice(&12u16.to_le_bytes());
    past_count["buffers"][0]["uri"] = json!(data_uri(&builder_bytes));
    assert_refused(&past_count, "sparse index 2 is 12, past the accessor's 12 elements");
    assert_refused(
        &edit(&|j| j["bufferViews"][2]["byteLength"] = json!(4000)),
        "buffer view 2 runs past the end of its buffer",
    );
    assert_refused(
        &edit(&|j| j["accessors"][0]["sparse"]["values"]["byteOffset"] = json!(4)),
        "its values read past the end of buffer view 2",
    );
    assert_refused(
        &edit(&|j| j["accessors"][0]["sparse"]["indices"]["byteOffset"] = json!(4)),
        "its indices read past the end of buffer view 1",
    );
    assert_refused(&edit(&|j| j["accessors"][0]["sparse"]["count"] = json!(13)), "replaces 13 elements of 12");
    assert_refused(&edit(&|j| j["accessors"][0]["sparse"]["count"] = json!(0)), "replaces 0 elements of 12");
    // A view-less sparse accessor has no data to bound its count: the size limit does.
    let mut huge = edit(&|j| j["accessors"][0]["count"] = json!(1u64 << 40));
    huge["accessors"][0].as_object_mut().unwrap().remove("bufferView");
    huge["meshes"][0]["primitives"][0].as_object_mut().unwrap().remove("indices");
    let limits = Limits { max_triangles: u64::MAX, ..Default::default() };
    let e = from_bytes(&serde_json::to_vec(&huge).unwrap(), None, &limits).unwrap_err();
    assert!(e.contains("without a buffer view, more than --max-model-size allows"), "{e}");
}

/// The bytes of a document's data URI buffer.
fn base64_payload(json: &Value) -> Vec<u8> {
    use base64::Engine;
    let uri = json["buffers"][0]["uri"].as_str().unwrap();
    base64::engine::general_purpose::STANDARD.decode(uri.split_once(";base64,").unwrap().1).unwrap()
}

// ---- 4: morph targets -------------------------------------------------------------------

/// A unit quad facing +z with one morph target: positions move by (0, 0, 2) at vertex 2
/// and (0.5, 0, 0) elsewhere, normals tilt by (1, 0, 0) everywhere.
fn morphed_quad() -> Value {
    let mut b = Builder::default();
    let positions = b.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    let normals = b.vec3(&[[0.0, 0.0, 1.0]; 4]);
    let indices = b.indices(&[0, 1, 2, 0, 2, 3]);
    let dp = b.vec3(&[[0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.0, 2.0], [0.5, 0.0, 0.0]]);
    let dn = b.vec3(&[[1.0, 0.0, 0.0]; 4]);
    b.document(
        json!([{
            "primitives": [{
                "attributes": { "POSITION": positions, "NORMAL": normals },
                "indices": indices,
                "targets": [{ "POSITION": dp, "NORMAL": dn }]
            }],
            "weights": [0.5]
        }]),
        json!([{ "mesh": 0 }]),
        &[0],
    )
}

#[test]
fn default_morph_weights_displace_positions_and_normals() {
    let mesh = load(&morphed_quad()).unwrap();
    let expected = [[0.25, 0.0, 0.0], [1.25, 0.0, 0.0], [1.0, 1.0, 1.0], [0.25, 1.0, 0.0]];
    for (i, p) in expected.iter().enumerate() {
        assert!((world(&mesh, i) - DVec3::from(*p)).length() < 1e-6, "vertex {i}: {}", world(&mesh, i));
    }
    let tilted = Vec3::new(0.5, 0.0, 1.0).normalize();
    assert!(mesh.normals.iter().all(|n| n.distance(tilted) < 1e-6), "{:?}", mesh.normals);

    // A node's weights override the mesh's.
    let mut json = morphed_quad();
    json["nodes"][0]["weights"] = json!([1.0]);
    let mesh = load(&json).unwrap();
    assert!((world(&mesh, 2) - DVec3::new(1.0, 1.0, 2.0)).length() < 1e-6, "{}", world(&mesh, 2));
    let mut json = morphed_quad();
    json["nodes"][0]["weights"] = json!([0.0]);
    let mesh = load(&json).unwrap();
    assert!((world(&mesh, 2) - DVec3::new(1.0, 1.0, 0.0)).length() < 1e-6, "{}", world(&mesh, 2));
}

#[test]
fn bad_morph_targets_are_refused() {
    let edit = |f: &dyn Fn(&mut Value)| {
        let mut j = morphed_quad();
        f(&mut j);
        j
    };
    assert_refused(&edit(&|j| j["accessors"][3]["type"] = json!("VEC2")), "morph target 0 POSITION accessor 3 is Vec2");
    assert_refused(
        &edit(&|j| j["accessors"][4]["componentType"] = json!(5122)),
        "morph target 0 NORMAL accessor 4 has component type I16",
    );
    assert_refused(&edit(&|j| j["accessors"][3]["count"] = json!(3)), "morph target 0 POSITION has 3 elements for 4");
    assert_refused(
        &edit(&|j| j["accessors"][3]["count"] = json!(40)),
        "accessor 3 reads past the end of buffer view 3",
    );
    assert_refused(&edit(&|j| j["meshes"][0]["weights"] = json!([0.5, 0.5])), "2 weights for 1 morph targets");
    assert_refused(&edit(&|j| j["nodes"][0]["weights"] = json!([3e38])), "morphed position 2 is not finite");
    // A target weighted zero (or with no weights at all, which means zero) is not read,
    // but its accessors' types are checked all the same.
    for weights in [Some(json!([0.0])), None] {
        let zero = |j: &mut Value| match &weights {
            Some(w) => j["meshes"][0]["weights"] = w.clone(),
            None => drop(j["meshes"][0].as_object_mut().unwrap().remove("weights")),
        };
        assert_refused(
            &edit(&|j| {
                zero(j);
                j["accessors"][3]["type"] = json!("VEC2")
            }),
            "morph target 0 POSITION accessor 3 is Vec2",
        );
        assert_refused(
            &edit(&|j| {
                zero(j);
                j["accessors"][4]["componentType"] = json!(5122)
            }),
            "morph target 0 NORMAL accessor 4 has component type I16",
        );
        let mut fine = morphed_quad();
        zero(&mut fine);
        assert!(load(&fine).is_ok(), "{weights:?}");
    }
}

// ---- 6: what the suite lacked -----------------------------------------------------------

#[test]
fn every_fuzz_corpus_file_is_an_error_or_a_valid_mesh() {
    let corpus = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/load_model");
    // The fuzz target's limits.
    let limits = Limits { max_triangles: 1_000_000, max_gpu_memory_mib: 1024, max_file_mib: 64 };
    let mut files: Vec<_> = std::fs::read_dir(&corpus).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 7, "{} files in {}", files.len(), corpus.display());
    let mut loaded = 0;
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        if let Ok(mesh) = from_bytes(&bytes, None, &limits) {
            mesh.validate().unwrap_or_else(|e| panic!("{}: loaded but invalid: {e}", path.display()));
            loaded += 1;
        }
    }
    assert!(loaded >= 4, "the four seed models load; {loaded} did");
}

#[test]
fn an_index_past_its_own_primitive_is_refused_before_normals_are_computed() {
    // No normals, so without its own index check the loader would compute them from an
    // index past the positions (a panic in area_weighted_normals).
    let (mut json, _) = triangle();
    json["meshes"][0]["primitives"][0]["attributes"] = json!({ "POSITION": 0 });
    let mut bytes = base64_payload(&json);
    bytes[72..78].copy_from_slice(bytemuck::cast_slice(&[0u16, 1, 7]));
    json["buffers"][0]["uri"] = json!(data_uri(&bytes));
    assert_refused(&json, "mesh 0 primitive 0: index 2 is 7, past the 3 vertices");
}

#[test]
fn an_index_into_another_primitives_vertices_is_refused() {
    // Two primitives of three vertices (with normals, so nothing is computed from the
    // indices). Index 4 of the first primitive is past its own vertices but, once the
    // primitives are merged, names vertex 1 of the second: the merged mesh validates, so
    // only the loader's per-primitive check can refuse it.
    let mut b = Builder::default();
    let first = b.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let second = b.vec3(&[[2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [2.0, 1.0, 0.0]]);
    let normals = b.vec3(&[[0.0, 0.0, 1.0]; 3]);
    let first_indices = b.indices(&[0, 1, 4]);
    let second_indices = b.indices(&[0, 1, 2]);
    let json = b.document(
        json!([{ "primitives": [
            { "attributes": { "POSITION": first, "NORMAL": normals }, "indices": first_indices },
            { "attributes": { "POSITION": second, "NORMAL": normals }, "indices": second_indices }
        ] }]),
        json!([{ "mesh": 0 }]),
        &[0],
    );
    assert_refused(&json, "mesh 0 primitive 0: index 2 is 4, past the 3 vertices");
}

#[test]
fn float_attributes_flagged_normalized_are_refused() {
    let (mut json, _) = triangle();
    json["accessors"][1]["normalized"] = json!(true);
    assert_refused(&json, "NORMAL accessor 1 is normalized integer data");
}

#[test]
fn node_hierarchies_past_the_depth_limit_are_refused() {
    let (mut json, _) = triangle();
    // 70 nested nodes, the mesh on the deepest.
    let nodes: Vec<Value> =
        (0..70).map(|k| if k == 69 { json!({ "mesh": 0 }) } else { json!({ "children": [k + 1] }) }).collect();
    json["nodes"] = json!(nodes);
    assert_refused(&json, "node hierarchy deeper than 64 levels");
    // A node that is its own child is the same, found the same way.
    json["nodes"] = json!([{ "mesh": 0, "children": [0] }]);
    assert_refused(&json, "node hierarchy deeper than 64 levels");
}

#[test]
fn a_scale_of_1e38_is_refused() {
    let (mut json, _) = triangle();
    json["nodes"][0]["scale"] = json!([1e38, 1e38, 1e38]);
    assert_refused(&json, "units from the origin, past the 1e18");
}

#[test]
fn a_glb_without_its_binary_chunk_is_refused() {
    let (mut json, bytes) = triangle();
    json["buffers"][0] = json!({ "byteLength": bytes.len() });
    let file = glb_chunks(&json, None);
    let e = from_bytes(&file, None, &Limits::default()).unwrap_err();
    assert!(e.contains("buffer refers to a GLB binary chunk that is missing"), "{e}");
}
