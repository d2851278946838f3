//! The OBJ, PLY and STL readers: the same surface from each format loads as the same mesh,
//! far models keep their detail, and bad input of every kind is a clear error (through the
//! library, and through the CLI with exit code 1 and no panic). Every fuzz corpus file of
//! these readers is replayed: an error or a valid mesh.

use crate::common;

use gbshade::params::Limits;
use gbshade::scene::{obj, ply, stl, Mesh};
use glam::{DVec3, Vec3};
use std::path::Path;

/// A unit quad in z = 0 facing +z, two triangles, in each format.
const QUAD_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const QUAD_PLY: &str =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
    element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
const QUAD_STL: &str = "solid q\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\n\
    endfacet\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n";

fn limits() -> Limits {
    Limits::default()
}

/// The world-space corners of each triangle, for comparing meshes indexed differently.
fn triangles(mesh: &Mesh) -> Vec<[DVec3; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| mesh.positions[t[k] as usize].as_dvec3() + mesh.origin))
        .collect()
}

/// A binary PLY of `vertices` and `faces` (u8-counted i32 lists), either endianness.
fn binary_ply(big: bool, vertices: &[[f32; 3]], faces: &[&[i32]]) -> Vec<u8> {
    let format = if big { "binary_big_endian" } else { "binary_little_endian" };
    let mut out = format!(
        "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    let f32_bytes = |v: f32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
    let i32_bytes = |v: i32| if big { v.to_be_bytes() } else { v.to_le_bytes() };
    for v in vertices {
        v.iter().for_each(|&c| out.extend(f32_bytes(c)));
    }
    for f in faces {
        out.push(f.len() as u8);
        f.iter().for_each(|&i| out.extend(i32_bytes(i)));
    }
    out
}

/// A binary STL of `triangles`.
fn binary_stl(triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out.extend((triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend([0u8; 12]);
        t.iter().flatten().for_each(|c| out.extend(c.to_le_bytes()));
        out.extend([0u8; 2]);
    }
    out
}

const QUAD: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

#[track_caller]
fn refused(result: Result<Mesh, String>, message: &str) {
    match result {
        Ok(_) => panic!("loaded; expected an error with {message:?}"),
        Err(e) => assert!(e.contains(message), "expected {message:?} in: {e}"),
    }
}

#[test]
fn the_same_quad_loads_alike_from_every_format() {
    let reference = triangles(&obj::from_bytes(QUAD_OBJ.as_bytes(), &limits()).unwrap());
    let stl_triangles = [[QUAD[0], QUAD[1], QUAD[2]], [QUAD[0], QUAD[2], QUAD[3]]];
    let loaded = [
        ("ply ascii", ply::from_bytes(QUAD_PLY.as_bytes(), &limits())),
        ("ply little", ply::from_bytes(&binary_ply(false, &QUAD, &[&[0, 1, 2, 3]]), &limits())),
        ("ply big", ply::from_bytes(&binary_ply(true, &QUAD, &[&[0, 1, 2, 3]]), &limits())),
        ("stl ascii", stl::from_bytes(QUAD_STL.as_bytes(), &limits())),
        ("stl binary", stl::from_bytes(&binary_stl(&stl_triangles), &limits())),
    ];
    for (what, mesh) in loaded {
        let mesh = mesh.unwrap_or_else(|e| panic!("{what}: {e}"));
        mesh.validate().unwrap();
        assert_eq!(triangles(&mesh), reference, "{what}");
        // No normals in any of these files: computed, area-weighted, facing +z; STL's
        // corners welded into 4 shared vertices.
        assert!(mesh.normals.iter().all(|n| n.distance(Vec3::Z) < 1e-6), "{what}: {:?}", mesh.normals);
        assert_eq!(mesh.positions.len(), 4, "{what}");
    }
}

#[test]
fn normals_in_the_file_are_used_and_made_unit() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n";
    let mesh = obj::from_bytes(text.as_bytes(), &limits()).unwrap();
    assert!(mesh.normals.iter().all(|&n| n == Vec3::Z));
    let ply_text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n\
        property float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar uint vertex_index\n\
        end_header\n0 0 0 0 1 0\n1 0 0 0 1 0\n0 1 0 0 1 0\n3 0 1 2\n";
    let mesh = ply::from_bytes(ply_text.as_bytes(), &limits()).unwrap();
    assert!(mesh.normals.iter().all(|&n| n == Vec3::Y), "the file's normals, not computed ones: {:?}", mesh.normals);
}

#[test]
fn models_far_from_the_origin_keep_their_detail() {
    // At 1e7 an f32 steps by 1: converting before recentring would collapse this triangle.
    let text =
        "v 10000000 -10000000 10000000\nv 10000000.25 -10000000 10000000\nv 10000000 -9999999.875 10000000\nf 1 2 3\n";
    let mesh = obj::from_bytes(text.as_bytes(), &limits()).unwrap();
    assert_eq!(mesh.positions[1] - mesh.positions[0], Vec3::new(0.25, 0.0, 0.0));
    assert_eq!(mesh.positions[2] - mesh.positions[0], Vec3::new(0.0, 0.125, 0.0));
    assert!((mesh.origin - DVec3::new(1e7 + 0.125, -1e7 + 0.0625, 1e7)).length() < 1e-9, "{}", mesh.origin);
    let far = "solid f\nfacet normal 0 0 1\nouter loop\nvertex 1e30 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid\n";
    refused(stl::from_bytes(far.as_bytes(), &limits()), "past the 1e18");
}

#[test]
fn truncated_binaries_are_refused() {
    let whole = binary_ply(false, &QUAD, &[&[0, 1, 2, 3]]);
    refused(ply::from_bytes(&whole[..whole.len() - 20], &limits()), "header declares items needing at least");
    refused(ply::from_bytes(&whole[..whole.len() - 5], &limits()), "face 0 of 1: the file ends early");
    // Long enough for the fixed sizes, but the face list runs out.
    let mut short_list = binary_ply(true, &QUAD, &[&[0, 1, 2]]);
    let n = short_list.len();
    short_list[n - 13] = 4;
    refused(ply::from_bytes(&short_list, &limits()), "face 0 of 1: the file ends early");
    let stl_bytes = binary_stl(&[[QUAD[0], QUAD[1], QUAD[2]]; 2]);
    refused(stl::from_bytes(&stl_bytes[..stl_bytes.len() - 1], &limits()), "declaring 2 triangles has 184 bytes");
    refused(stl::from_bytes(b"abc", &limits()), "shorter than a binary STL's 84-byte header");
    refused(
        stl::from_bytes(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", &limits()),
        "ends inside a loop",
    );
}

#[test]
fn indices_past_the_vertices_are_refused() {
    refused(obj::from_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", &limits()), "names vertex 4, past the 3 vertices");
    refused(obj::from_bytes(b"v 0 0 0\nvn 0 0 1\nf 1//2 1//1 1//1\n", &limits()), "names normal 2, past the 1 normals");
    refused(
        ply::from_bytes(&binary_ply(false, &QUAD, &[&[0, 1, 4]]), &limits()),
        "names vertex 4, past the 4 vertices",
    );
    refused(ply::from_bytes(&binary_ply(false, &QUAD, &[&[0, -1, 2]]), &limits()), "vertex index -1 is outside");
}

#[test]
fn non_finite_coordinates_are_refused() {
    refused(obj::from_bytes(b"v 0 0 nan\n", &limits()), "line 1: v: \"nan\" is not a finite number");
    refused(obj::from_bytes(b"v 0 0 0\nvn inf 0 0\n", &limits()), "line 2: vn: \"inf\" is not a finite number");
    let mut nan = QUAD;
    nan[2][1] = f32::NAN;
    refused(ply::from_bytes(&binary_ply(false, &nan, &[&[0, 1, 2, 3]]), &limits()), "vertex 2 is not finite");
    refused(ply::from_bytes(QUAD_PLY.replace("1 1 0", "1 NaN 0").as_bytes(), &limits()), "vertex 2 is not finite");
    refused(stl::from_bytes(&binary_stl(&[[nan[0], nan[1], nan[2]]]), &limits()), "triangle 0 corner 2 is not finite");
    refused(
        stl::from_bytes(QUAD_STL.replace("vertex 1 1 0", "vertex 1 inf 0").as_bytes(), &limits()),
        "not a finite number",
    );
}

#[test]
fn huge_declared_counts_are_refused_before_allocating() {
    let huge = QUAD_PLY.replace("element vertex 4", "element vertex 4000000000");
    refused(ply::from_bytes(huge.as_bytes(), &limits()), "header declares items needing at least");
    let faces = QUAD_PLY.replace("element face 1", "element face 99999999");
    refused(ply::from_bytes(faces.as_bytes(), &limits()), "99999999 faces exceed --max-triangles 20000000");
    let list = QUAD_PLY.replace("4 0 1 2 3", "4000000000 0 1 2 3").replace("uchar int", "uint int");
    refused(ply::from_bytes(list.as_bytes(), &limits()), "face 0 of 1: more than --max-triangles");
    // One triangle allowed: a quad (two) is refused, counted before its faces are read.
    let one = Limits { max_triangles: 1, ..Default::default() };
    refused(obj::from_bytes(QUAD_OBJ.as_bytes(), &one), "2 triangles exceed --max-triangles 1");
    refused(ply::from_bytes(QUAD_PLY.as_bytes(), &one), "face 0 of 1: more than --max-triangles 1");
    refused(stl::from_bytes(QUAD_STL.as_bytes(), &one), "2 facets exceed --max-triangles 1");
    let two = binary_stl(&[[QUAD[0], QUAD[1], QUAD[2]]; 2]);
    refused(stl::from_bytes(&two, &one), "2 triangles exceed --max-triangles 1");
}

#[test]
fn an_element_of_no_properties_is_read_past_whatever_its_count() {
    // Found by fuzzing: such an element takes no bytes, so its count, 11111111111111 here,
    // passed the size check and the reader looped over it for hours.
    let text = QUAD_PLY.replace("element face 1", "element empty 11111111111111\nelement face 1");
    let mesh = ply::from_bytes(text.as_bytes(), &limits()).unwrap();
    assert_eq!(mesh.triangle_count(), 2);
}

#[test]
fn malformed_headers_and_statements_are_refused() {
    refused(
        ply::from_bytes(QUAD_PLY.replace("float x", "float128 x").as_bytes(), &limits()),
        "unknown PLY property type \"float128\"",
    );
    refused(ply::from_bytes(QUAD_PLY.replace("uchar int", "float int").as_bytes(), &limits()), "not an integer type");
    refused(
        ply::from_bytes(QUAD_PLY.replace("uchar int", "uchar float").as_bytes(), &limits()),
        "both must be integer types",
    );
    refused(ply::from_bytes(QUAD_PLY.replace("ascii 1.0", "ascii 2.0").as_bytes(), &limits()), "PLY version \"2.0\"");
    refused(ply::from_bytes(QUAD_PLY.replace("end_header\n", "").as_bytes(), &limits()), "");
    refused(ply::from_bytes(QUAD_PLY.replace("property float y\n", "").as_bytes(), &limits()), "no scalar x, y and z");
    let points = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
    refused(ply::from_bytes(points.as_bytes(), &limits()), "no face element (a point cloud?)");
    refused(ply::from_bytes(b"solid x\n", &limits()), "not a PLY file");
    refused(obj::from_bytes(b"v 0 0 0\nf 1 1\n", &limits()), "line 2: a face of 2 corners");
    refused(obj::from_bytes(b"v 0 0 0\nbogus 1\n", &limits()), "line 2: unknown OBJ statement \"bogus\"");
    refused(obj::from_bytes(b"v 0 0 0\n\xff\n", &limits()), "line 2 is not UTF-8 text");
    refused(obj::from_bytes(b"# nothing\nv 0 0 0\n", &limits()), "the file has no triangles");
    refused(stl::from_bytes(b"solid x\nvertex 0 0 0\n", &limits()), "a vertex outside \"outer loop\"");
}

#[test]
fn a_file_over_the_size_limit_is_refused_before_it_is_read() {
    let dir = common::output_dir("formats/size");
    let path = dir.join("big.obj");
    let mut text = String::from(QUAD_OBJ);
    text.push_str(&"# padding\n".repeat(120_000));
    std::fs::write(&path, text).unwrap();
    let one_mib = Limits { max_file_mib: 1, ..Default::default() };
    refused(obj::load(&path, &one_mib), "--max-model-size is 1 MiB");
    assert!(obj::load(&path, &limits()).is_ok());
}

#[test]
fn the_cli_renders_each_format_and_refuses_bad_files_with_exit_1() {
    let dir = common::output_dir("formats/cli");
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        path.to_str().unwrap().to_string()
    };
    let good = [
        write("a.obj", QUAD_OBJ.as_bytes()),
        write("b.ply", &binary_ply(true, &QUAD, &[&[0, 1, 2, 3]])),
        write("c.STL", QUAD_STL.as_bytes()),
    ];
    let out_dir = format!("{}/", dir.join("images").display());
    let mut args = vec!["render", "--size", "32x24", "--out", &out_dir];
    args.extend(good.iter().map(String::as_str));
    let out = common::gbshade(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    for name in ["a.png", "b.png", "c.png"] {
        let image = image::open(dir.join("images").join(name)).unwrap().to_rgba8();
        // The quad fills the middle of the frame: not the white background there.
        assert_ne!(image.get_pixel(16, 12).0, [255, 255, 255, 255], "{name}");
    }
    for (name, bytes, message) in [
        ("nan.obj", &b"v 0 0 nan\n"[..], "line 1: v: \"nan\" is not a finite number"),
        ("short.ply", &binary_ply(false, &QUAD, &[&[0, 1, 2, 3]])[..200], "header declares items"),
        ("short.stl", &binary_stl(&[[QUAD[0], QUAD[1], QUAD[2]]])[..120], "declaring 1 triangles"),
    ] {
        let path = write(name, bytes);
        let out = common::gbshade(&["render", "--size", "32x24", "--model", &path, "--out", &format!("{path}.png")]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(stderr.contains(message) && stderr.contains(&format!("model {path}")), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let out = common::gbshade(&["render", "--model", "model.3ds"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected a .gltf, .glb, .obj, .ply or .stl file"));
}

/// Replays one reader's fuzz corpus; returns how many files loaded.
fn replay(target: &str, load: fn(&[u8], &Limits) -> Result<Mesh, String>) -> usize {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    // The fuzz targets' limits.
    let limits = Limits { max_triangles: 1_000_000, max_gpu_memory_mib: 1024, max_file_mib: 64 };
    let mut files: Vec<_> = std::fs::read_dir(&corpus).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    let mut loaded = 0;
    for path in &files {
        if let Ok(mesh) = load(&std::fs::read(path).unwrap(), &limits) {
            mesh.validate().unwrap_or_else(|e| panic!("{}: loaded but invalid: {e}", path.display()));
            loaded += 1;
        }
    }
    loaded
}

#[test]
fn every_fuzz_corpus_file_is_an_error_or_a_valid_mesh() {
    assert!(replay("load_obj", obj::from_bytes) >= 3, "the OBJ seeds load");
    assert!(replay("load_ply", ply::from_bytes) >= 4, "the PLY seeds load");
    assert!(replay("load_stl", stl::from_bytes) >= 3, "the STL seeds load");
}
