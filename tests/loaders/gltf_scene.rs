//! A glTF file written by the test, with node transforms and no normals, renders where the
//! transforms put it with the normals they imply.

use crate::common;

use base64::Engine;
use gbshade::scene::{self, Mesh};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4Swizzles};

/// A unit square in the xy plane facing +z (no normals), used by two nodes: one moved
/// left, one moved right and turned 40 degrees about y inside a scaled parent.
fn write_gltf(dir: &std::path::Path) -> std::path::PathBuf {
    let positions: [f32; 12] = [-0.5, -0.5, 0.0, 0.5, -0.5, 0.0, 0.5, 0.5, 0.0, -0.5, 0.5, 0.0];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes: Vec<u8> = bytemuck::cast_slice(&positions).to_vec();
    bytes.extend_from_slice(bytemuck::cast_slice(&indices));
    let uri =
        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes));
    let (rot, _) = (Quat::from_rotation_y(40f32.to_radians()), ());
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [
            { "mesh": 0, "translation": [-1.2, 0.0, 0.0] },
            { "scale": [1.5, 1.5, 1.5], "children": [2] },
            { "mesh": 0, "translation": [0.8, 0.1, 0.0], "rotation": [rot.x, rot.y, rot.z, rot.w] }
        ],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "buffers": [{ "byteLength": bytes.len(), "uri": uri }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.0] },
            { "bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    let path = dir.join("two_squares.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(&json).unwrap()).unwrap();
    path
}

/// The two squares' world transforms, as glTF composes them (parent * T * R * S).
fn node_transforms() -> [Mat4; 2] {
    let left = Mat4::from_translation(Vec3::new(-1.2, 0.0, 0.0));
    let right = Mat4::from_scale(Vec3::splat(1.5))
        * Mat4::from_rotation_translation(Quat::from_rotation_y(40f32.to_radians()), Vec3::new(0.8, 0.1, 0.0));
    [left, right]
}

#[test]
fn loader_applies_transforms_and_computes_normals() {
    let dir = common::output_dir("gltf_loader");
    let mesh: Mesh = scene::load_model(write_gltf(&dir).to_str().unwrap()).unwrap();
    assert_eq!(mesh.triangle_count(), 4);
    let [left, right] = node_transforms();
    let corner = Vec3::new(0.5, 0.5, 0.0);
    // The loader recentres the scene; `origin` says where its zero was.
    let world = |i: usize| mesh.positions[i] + mesh.origin.as_vec3();
    assert!(world(2).distance(left.transform_point3(corner)) < 1e-5);
    assert!(world(6).distance(right.transform_point3(corner)) < 1e-5);
    let turned = Quat::from_rotation_y(40f32.to_radians()) * Vec3::Z;
    for k in 0..4 {
        assert!(mesh.normals[k].distance(Vec3::Z) < 1e-5);
        assert!(mesh.normals[4 + k].distance(turned) < 1e-5);
    }
}

#[test]
fn transformed_squares_render_where_their_nodes_put_them() {
    let dir = common::output_dir("gltf_render");
    let mesh = scene::load_model(write_gltf(&dir).to_str().unwrap()).unwrap();
    let mut renderer = common::renderer();
    let (w, h) = (320, 160);
    let out = common::render(&mut renderer, &mesh, &common::ortho_params(w, h));
    let view_proj = out.camera.proj * out.camera.view;
    let to_pixel = |p: Vec3| {
        let clip = view_proj * p.extend(1.0);
        let ndc = clip.xy() / clip.w;
        Vec2::new((ndc.x + 1.0) * 0.5 * w as f32, (1.0 - ndc.y) * 0.5 * h as f32)
    };
    let corners =
        [Vec3::new(-0.5, -0.5, 0.0), Vec3::new(0.5, -0.5, 0.0), Vec3::new(0.5, 0.5, 0.0), Vec3::new(-0.5, 0.5, 0.0)];
    let quads: Vec<([Vec2; 4], Vec3)> = node_transforms()
        .iter()
        .map(|t| {
            let normal = (out.camera.view * t.transform_vector3(Vec3::Z).extend(0.0)).xyz().normalize();
            // The mesh's positions are relative to its origin (the loader recentres).
            (corners.map(|c| to_pixel(t.transform_point3(c) - mesh.origin.as_vec3())), normal)
        })
        .collect();
    // Signed distance (pixels) from p to the inside of a convex quad; > 0 inside.
    let inside = |q: &[Vec2; 4], p: Vec2| -> f32 {
        (0..4)
            .map(|k| {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                let edge = (b - a).normalize();
                let d = edge.perp_dot(p - a);
                // The winding on screen is counter-clockwise in y-up terms, clockwise in rows.
                -d
            })
            .fold(f32::MAX, f32::min)
    };
    let (mut covered_checked, mut background_checked) = (0, 0);
    for j in 0..h {
        for i in 0..w {
            let p = Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
            let (n, depth) = common::gbuffer_at(&out, i, j);
            let distances: Vec<f32> = quads.iter().map(|(q, _)| inside(q, p)).collect();
            if let Some(k) = distances.iter().position(|&d| d > 1.0) {
                let expected = quads[k].1;
                assert!(depth > 0.0, "pixel ({i}, {j}) should show square {k}");
                let angle = n.dot(expected).clamp(-1.0, 1.0).acos().to_degrees();
                assert!(angle < 0.1, "pixel ({i}, {j}): normal {n}, expected {expected}");
                covered_checked += 1;
            } else if distances.iter().all(|&d| d < -1.0) {
                assert_eq!(depth, 0.0, "pixel ({i}, {j}) should be background");
                background_checked += 1;
            }
        }
    }
    assert!(
        covered_checked > 2000 && background_checked > 10_000,
        "{covered_checked} covered, {background_checked} background"
    );
    common::finish(renderer);
}
