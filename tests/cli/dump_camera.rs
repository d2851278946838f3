//! frame.json's camera maps the model as its file has it: projecting the file's own
//! vertices with the dumped matrices (in f64, on the CPU) lands each visible vertex on a
//! covered pixel whose linear depth (normal.exr's alpha) is the vertex's projected depth,
//! for a model far from the origin (the loader recentres it before f32) and one near it,
//! perspective and orthographic.

use crate::common;

use glam::{DMat4, DVec3, DVec4};
use std::path::Path;

/// The ellipsoid's semi-axes: not a sphere, so a wrong rotation or axis shows.
const AXES: DVec3 = DVec3::new(1.0, 0.7, 0.5);

/// A latitude-longitude ellipsoid centred at `centre`: its vertices (as written) and
/// their outward unit normals.
fn write_ellipsoid_obj(path: &Path, centre: DVec3) -> Vec<(DVec3, DVec3)> {
    let (rings, segments) = (40u32, 80u32);
    let mut vertices = Vec::new();
    let mut obj = String::new();
    let mut push = |unit: DVec3, obj: &mut String| {
        let p = centre + unit * AXES;
        let n = (unit / AXES).normalize();
        *obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        vertices.push((p, n));
    };
    push(DVec3::Y, &mut obj);
    for i in 1..rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..segments {
            let phi = std::f64::consts::TAU * j as f64 / segments as f64;
            push(DVec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin()), &mut obj);
        }
    }
    push(DVec3::NEG_Y, &mut obj);
    // 1-based indices; counter-clockwise seen from outside.
    let ring = |i: u32, j: u32| 2 + (i - 1) * segments + j % segments;
    let last = 2 + (rings - 1) * segments;
    for j in 0..segments {
        obj += &format!("f 1 {} {}\n", ring(1, j), ring(1, j + 1));
        obj += &format!("f {last} {} {}\n", ring(rings - 1, j + 1), ring(rings - 1, j));
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1));
            obj += &format!("f {a} {c} {b}\nf {b} {c} {d}\n");
        }
    }
    std::fs::write(path, obj).unwrap();
    vertices
}

fn matrix(json: &serde_json::Value) -> DMat4 {
    let columns: Vec<f64> = json
        .as_array()
        .expect("four columns")
        .iter()
        .flat_map(|c| c.as_array().unwrap().clone())
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(columns.len(), 16, "{json}");
    DMat4::from_cols_slice(&columns)
}

/// Renders `centre`'s ellipsoid through the CLI with `camera` and returns the share of
/// its camera-facing vertices that land on a covered pixel at their projected depth, and
/// how many faced the camera.
fn share_on_their_depth(name: &str, centre: DVec3, camera: &str) -> (f64, usize) {
    let dir = common::output_dir(&format!("dump_camera_{name}_{camera}"));
    let model = dir.join("ellipsoid.obj");
    let vertices = write_ellipsoid_obj(&model, centre);
    let (width, height) = (128u32, 96u32);
    let out = common::gbshade(&[
        "render",
        "-q",
        "--model",
        model.to_str().unwrap(),
        "--size",
        &format!("{width}x{height}"),
        "--camera",
        camera,
        "--yaw",
        "35",
        "--pitch",
        "20",
        "--device",
        &common::test_device(),
        "--out",
        dir.join("image.png").to_str().unwrap(),
        "--dump",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", common::stderr(&out));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("frame.json")).unwrap()).unwrap();
    let cam = &json["camera"];
    let (model_matrix, view, projection) =
        (matrix(&cam["model"]), matrix(&cam["view"]), matrix(&cam["projection_matrix"]));
    let exr = image::open(dir.join("normal.exr")).unwrap().into_rgba32f();
    assert_eq!(exr.dimensions(), (width, height));
    let ortho = camera == "ortho";

    let (mut facing, mut right) = (0usize, 0usize);
    for &(p, n) in &vertices {
        let v = view * model_matrix * DVec4::new(p.x, p.y, p.z, 1.0);
        let clip = projection * v;
        let (x, y) = ((clip.x / clip.w + 1.0) * 0.5 * width as f64, (1.0 - clip.y / clip.w) * 0.5 * height as f64);
        let depth = -v.z;
        // The view is rigid: normals turn with its upper 3x3.
        let n_view = view.transform_vector3(n);
        let to_eye = if ortho { DVec3::Z } else { -v.truncate().normalize() };
        // Well inside the silhouette (a depth slope of at most about 1 across a pixel) and on
        // the image; the ellipsoid is convex, so nothing hides a vertex that faces the eye.
        if n_view.dot(to_eye) < 0.7 || x < 1.0 || y < 1.0 || x >= width as f64 - 1.0 || y >= height as f64 - 1.0 {
            if n_view.dot(to_eye) >= 0.7 {
                facing += 1; // faces the eye but off the image: counts as wrong
            }
            continue;
        }
        facing += 1;
        let stored = exr.get_pixel(x as u32, y as u32).0[3] as f64;
        // The pixel's centre lies within 0.71 pixel of the vertex: at slope <= 1 its depth
        // differs by under a pixel's size (plus the flat triangles' sagitta, far less).
        let pixel = if ortho {
            2.0 / (projection.y_axis.y * height as f64)
        } else {
            2.0 * depth / (projection.y_axis.y * height as f64)
        };
        if stored > 0.0 && (stored - depth).abs() < 2.0 * pixel {
            right += 1;
        }
    }
    (right as f64 / facing.max(1) as f64, facing)
}

#[test]
fn dumped_matrices_project_the_files_vertices_onto_their_depth() {
    // Far from the origin (f32 keeps 1/16 of a unit at 1e6: the offset must be f64), and
    // near it but off centre (so the recentring moves it: a model matrix left out, or
    // with the offset's sign flipped, shows here too).
    let cases = [
        ("far", DVec3::new(1.0e6, -2.0e6, 0.5e6) + DVec3::new(0.3, 0.1, -0.2)),
        ("near", DVec3::new(0.25, -0.15, 0.1)),
    ];
    for (name, centre) in cases {
        for camera in ["perspective", "ortho"] {
            let (share, facing) = share_on_their_depth(name, centre, camera);
            eprintln!("{name} {camera}: {:.2} % of {facing} facing vertices on their depth", 100.0 * share);
            assert!(facing > 200, "{name} {camera}: only {facing} vertices face the camera");
            // Measured: every facing vertex (100 %); with the camera's model matrix left
            // out 0 % far from the origin and 12 % (perspective) to 18 % (ortho) near it;
            // with the offset's sign flipped 0 %.
            assert!(share > 0.99, "{name} {camera}: {:.1} % of {facing} facing vertices on their depth", 100.0 * share);
        }
    }
}
