//! The loader draws the triangles in meshoptimizer's vertex-cache order: the same
//! triangles (each with its vertices and winding) as stored, in an order that reuses
//! vertices sooner. No GPU needed.

use gbshade::scene::{self, Limits, Mesh};

/// Each triangle rotated to start at its smallest index (rotation keeps the winding), sorted.
fn triangles(mesh: &Mesh) -> Vec<[u32; 3]> {
    let mut out: Vec<[u32; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let r = (0..3).min_by_key(|&i| t[i]).unwrap();
            [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
        })
        .collect();
    out.sort();
    out
}

fn acmr(mesh: &Mesh) -> f32 {
    meshopt::analyze_vertex_cache(&mesh.indices, mesh.positions.len(), 16, 0, 0).acmr
}

#[test]
fn loaded_meshes_are_the_stored_triangles_in_vertex_cache_order() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/load_model");
    let mut specs: Vec<String> = ["builtin:relief", "builtin:torus", "builtin:sphere"].map(String::from).to_vec();
    // A glTF seed of the fuzz corpus, through the file loader.
    specs.push(dir.join("triangle.glb").to_string_lossy().into_owned());
    for spec in &specs {
        let stored = match scene::load_model_in_stored_order(spec, &Limits::default()) {
            Ok(m) => m,
            Err(e) if !spec.starts_with("builtin:") => panic!("{spec}: {e} (the corpus seed moved?)"),
            Err(e) => panic!("{spec}: {e}"),
        };
        let loaded = scene::load_model(spec).unwrap();
        assert_eq!(loaded.positions, stored.positions, "{spec}: the vertices stay");
        assert_eq!(loaded.normals, stored.normals, "{spec}");
        assert_eq!(triangles(&loaded), triangles(&stored), "{spec}: the same triangles, windings kept");
        loaded.validate().unwrap();
        if stored.triangle_count() > 1000 {
            assert!(acmr(&loaded) < acmr(&stored), "{spec}: ACMR {} -> {}", acmr(&stored), acmr(&loaded));
        }
    }
}
