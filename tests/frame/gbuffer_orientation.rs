//! G-buffer normals face the eye however a triangle is wound: back faces of open meshes
//! are flipped, and triangles wound against their neighbours (as scans have) are not.

use crate::common;

use gbshade::params::Technique;
use gbshade::scene::builtin;

fn covered_normals_face_the_camera(out: &gbshade::RenderOutput) -> usize {
    let mut covered = 0;
    for j in 0..out.height {
        for i in 0..out.width {
            let (n, depth) = common::gbuffer_at(out, i, j);
            if depth > 0.0 {
                assert!(n.z > 0.999, "pixel ({i}, {j}): normal {n} does not face the camera");
                covered += 1;
            }
        }
    }
    covered
}

#[test]
fn inverted_triangles_and_back_faces_still_face_the_eye() {
    let mut renderer = common::renderer();
    let mut params = common::ortho_params(96, 96);
    params.technique = Technique::None;

    // Every third triangle of a plane wound the other way, normals unchanged.
    let mut plane = builtin::plane(1.0, 16);
    for (t, tri) in plane.indices.chunks_exact_mut(3).enumerate() {
        if t % 3 == 0 {
            tri.swap(1, 2);
        }
    }
    let out = common::render(&mut renderer, &plane, &params);
    let covered = covered_normals_face_the_camera(&out);
    assert!(covered > 3000, "{covered} pixels covered");

    // The plane seen from behind: its back face, normals flipped toward the eye.
    params.camera.yaw = 180.0;
    let out = common::render(&mut renderer, &builtin::plane(1.0, 16), &params);
    let covered = covered_normals_face_the_camera(&out);
    assert!(covered > 3000, "{covered} pixels covered");
    common::finish(renderer);
}
