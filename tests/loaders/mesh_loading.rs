//! Meshes that used to hang the loader or be drawn wrong (issue 19): a fan of a million
//! triangles around one vertex, one triangle repeated, and a cube from an STL (no normals)
//! that must keep its flat faces; a file's own normals are never re-split.

use crate::common;

use gbshade::lod_check;
use gbshade::params::{Limits, RenderParams, Technique};
use gbshade::scene::{self, lod, normals};
use glam::{Mat3, Vec3};
use std::fmt::Write as _;
use std::time::Duration;

/// A cone of `n` triangles around one apex written as ONE polygon of n + 2 corners (the
/// reader fans it from its first corner, the apex), so the apex has valence n.
fn fan_polygon_obj(n: usize) -> String {
    let mut s = String::from("v 0 0 0.5\n");
    for i in 0..=n {
        let a = i as f64 / n as f64 * 6.0;
        writeln!(s, "v {} {} 0", a.cos(), a.sin()).unwrap();
    }
    s.push('f');
    for i in 1..=n + 2 {
        write!(s, " {i}").unwrap();
    }
    s.push('\n');
    s
}

#[test]
fn a_million_triangle_fan_loads_and_renders_without_hanging() {
    let dir = common::output_dir("mesh_loading/fan");
    let path = dir.join("fan.obj");
    std::fs::write(&path, fan_polygon_obj(1_000_000)).unwrap();
    let (send, receive) = std::sync::mpsc::channel();
    let spec = path.to_str().unwrap().to_string();
    std::thread::spawn(move || {
        let params = RenderParams { width: 64, height: 64, ..Default::default() };
        // lod auto too: the simplifier's cost grows with the valence's square, so it keeps
        // this mesh; the default estimator (blend) computes the mesh's curvature on render.
        let mut renderer = common::renderer();
        let loaded = lod_check::load_for_views(
            &mut renderer,
            &spec,
            &Limits::default(),
            params.crease_angle,
            lod::Lod::Auto,
            std::slice::from_ref(&params),
        );
        let result = loaded.map(|(mesh, report)| {
            let out = common::render(&mut renderer, &mesh, &params);
            (mesh.triangle_count(), report, out.color.chunks_exact(4).filter(|p| p[3] > 0).count())
        });
        common::finish(renderer);
        let _ = send.send(result.map_err(|e| e.to_string()));
    });
    // Only a hang fails on time (a generous bound for a shared, unoptimized test build:
    // about 20 s here); before the fix the vertex-cache order alone took minutes.
    let (triangles, report, _) = receive
        .recv_timeout(Duration::from_secs(240))
        .expect("loading and rendering the fan took over 240 s: a cost that grows with the valence?")
        .expect("the fan loads and renders");
    assert_eq!(triangles, 1_000_000);
    assert_eq!(report.dropped, Default::default());
    assert_eq!(report.lod.triangles_after, 1_000_000, "auto keeps a mesh this fanned");
    assert!(report.lod.line().contains("kept unsimplified (a mean corner valence of"), "{}", report.lod.line());
}

#[test]
fn a_fan_refuses_a_triangle_budget_and_keeps_its_triangles_in_any_order() {
    // 3 000 triangles around one vertex: a mean corner valence of about 1 000.
    let text = fan_polygon_obj(3000);
    let mesh = gbshade::scene::obj::from_bytes(text.as_bytes(), &Limits::default()).unwrap();
    assert!(gbshade::scene::mesh::mean_corner_valence(&mesh.indices, mesh.positions.len()) > 900.0);
    let ordered = gbshade::scene::mesh::vertex_cache_order(&mesh, false);
    let sorted = |indices: &[u32]| {
        let mut t: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|t| {
                // Rotated to start at the smallest index: the winding is kept.
                let k = (0..3).min_by_key(|&k| t[k]).unwrap();
                [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
            })
            .collect();
        t.sort();
        t
    };
    assert_eq!(sorted(&ordered.indices), sorted(&mesh.indices));
    let view = lod::View { camera: Default::default(), width: 64, height: 64 };
    let e = lod::apply(&mesh, lod::Lod::Triangles(100), &[view]).unwrap_err().to_string();
    assert!(e.contains("mean valence of") && e.contains("--lod off or auto"), "{e}");
}

#[test]
fn one_triangle_repeated_loads_as_one_and_the_cli_says_what_was_dropped() {
    let dir = common::output_dir("mesh_loading/copies");
    let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n");
    for _ in 0..200_000 {
        text.push_str("f 1 2 3\n");
    }
    text.push_str("f 1 2 4\nf 1 1 2\n");
    let path = dir.join("copies.obj");
    std::fs::write(&path, text).unwrap();
    let (mesh, dropped) =
        scene::load_model_with_crease(path.to_str().unwrap(), &Limits::default(), normals::DEFAULT_CREASE_ANGLE)
            .unwrap();
    assert_eq!(mesh.triangle_count(), 1);
    assert_eq!((dropped.degenerate, dropped.duplicate), (2, 199_999));
    let out = common::gbshade(&[
        "render",
        "--size",
        "64x64",
        "--model",
        path.to_str().unwrap(),
        "--out",
        dir.join("copies.png").to_str().unwrap(),
    ]);
    let stderr = common::stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.contains("dropped 2 degenerate (zero-area) and 199999 duplicate triangles at load"), "{stderr}");
}

/// An ASCII STL of the unit cube (12 facets, no usable normals: STL's are not read).
fn cube_stl() -> String {
    let corner = |i: u32| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut s = String::from("solid cube\n");
    for q in quads {
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            s.push_str("facet normal 0 0 0\nouter loop\n");
            for v in t {
                let [x, y, z] = corner(v);
                writeln!(s, "vertex {x} {y} {z}").unwrap();
            }
            s.push_str("endloop\nendfacet\n");
        }
    }
    s + "endsolid cube\n"
}

#[test]
fn an_stl_cube_is_drawn_with_flat_faces() {
    let dir = common::output_dir("mesh_loading/cube");
    let path = dir.join("cube.stl");
    std::fs::write(&path, cube_stl()).unwrap();
    let (mesh, _) =
        scene::load_model_with_crease(path.to_str().unwrap(), &Limits::default(), normals::DEFAULT_CREASE_ANGLE)
            .unwrap();
    assert_eq!(mesh.positions.len(), 24, "each corner split into its three faces");
    // Three faces in view; technique none, so the colour is the lighting of the normal.
    let mut params = common::ortho_params(96, 96);
    params.technique = Technique::None;
    params.camera.yaw = 35.0;
    params.camera.pitch = 30.0;
    let mut renderer = common::renderer();
    let out = common::render(&mut renderer, &mesh, &params);
    // The G-buffer's normals are in view space; back to the cube's frame.
    let to_world = Mat3::from_mat4(out.camera.view).inverse();
    let mut faces: Vec<(Vec3, Vec<[u8; 4]>)> = Vec::new();
    for j in 0..out.height {
        for i in 0..out.width {
            let (n, depth) = common::gbuffer_at(&out, i, j);
            if depth <= 0.0 {
                continue;
            }
            let n = (to_world * n).normalize();
            let axis = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z]
                .into_iter()
                .max_by(|a, b| a.dot(n).total_cmp(&b.dot(n)))
                .unwrap();
            // Flat: every covered pixel carries its face's normal (smooth normals lean
            // toward the corners' diagonals, by up to 55 degrees).
            assert!(n.dot(axis) > 0.9999, "pixel ({i}, {j}): normal {n:?}, face {axis:?}");
            match faces.iter_mut().find(|(a, _)| *a == axis) {
                Some((_, colours)) => colours.push(common::color_at(&out, i, j)),
                None => faces.push((axis, vec![common::color_at(&out, i, j)])),
            }
        }
    }
    assert_eq!(faces.len(), 3, "three faces in view");
    for (axis, colours) in &faces {
        assert!(colours.len() > 200, "{axis:?}: {} pixels", colours.len());
        for c in 0..3 {
            let (lo, hi) = colours.iter().fold((255u8, 0u8), |(lo, hi), p| (lo.min(p[c]), hi.max(p[c])));
            // One colour per face (up to a rounding step).
            assert!(hi - lo <= 1, "{axis:?} channel {c}: {lo}..{hi}");
        }
    }
    common::finish(renderer);
}

#[test]
fn a_mesh_with_its_own_normals_is_never_re_split() {
    // The cube as OBJ with one (diagonal, smooth) normal per corner.
    let mut text = String::new();
    for i in 0..8u32 {
        let p = Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32);
        writeln!(text, "v {} {} {}", p.x, p.y, p.z).unwrap();
        let n = (p - Vec3::splat(0.5)).normalize();
        writeln!(text, "vn {} {} {}", n.x, n.y, n.z).unwrap();
    }
    for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
        let c = |k: usize| format!("{0}//{0}", q[k] + 1);
        writeln!(text, "f {} {} {} {}", c(0), c(1), c(2), c(3)).unwrap();
    }
    let mesh = scene::obj::from_bytes_with_crease(text.as_bytes(), &Limits::default(), 10.0).unwrap();
    assert_eq!(mesh.positions.len(), 8);
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        // Recentred on the box: the file's normal is the direction from the centre.
        assert!(n.distance(p.normalize()) < 1e-6, "{p:?}: {n:?}");
    }
    // glTF with NORMAL: the triangle of the common test file, folded into a right angle
    // with a fourth vertex, keeps its vertices and normals.
    let mut b = common::gltf::Builder::default();
    let positions = b.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let normal = Vec3::new(1.0, 1.0, 1.0).normalize().to_array();
    let normals_accessor = b.vec3(&[normal; 4]);
    let indices = b.indices(&[0, 1, 2, 0, 3, 1]);
    let mut json = b.document(
        serde_json::json!([{ "primitives": [{ "attributes": { "POSITION": positions, "NORMAL": normals_accessor }, "indices": indices }] }]),
        serde_json::json!([{ "mesh": 0 }]),
        &[0],
    );
    let bytes = serde_json::to_vec(&json).unwrap();
    let mesh = scene::gltf_loader::from_bytes_with_crease(&bytes, None, &Limits::default(), 10.0).unwrap();
    assert_eq!(mesh.positions.len(), 4);
    assert!(mesh.normals.iter().all(|n| n.distance(Vec3::from(normal)) < 1e-6), "{:?}", mesh.normals);
    // Without NORMAL the fold is split at 10 degrees (and not at 180).
    json["meshes"][0]["primitives"][0]["attributes"].as_object_mut().unwrap().remove("NORMAL");
    let bytes = serde_json::to_vec(&json).unwrap();
    let split = scene::gltf_loader::from_bytes_with_crease(&bytes, None, &Limits::default(), 10.0).unwrap();
    assert_eq!(split.positions.len(), 6);
    let smooth = scene::gltf_loader::from_bytes_with_crease(&bytes, None, &Limits::default(), 180.0).unwrap();
    assert_eq!(smooth.positions.len(), 4);
}
