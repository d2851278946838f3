//! Bytes in, either a valid mesh or an error out, never a panic: the glTF/GLB loader and
//! the mesh validation that guards the GPU upload.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // No folder: external buffers are refused, data URIs and GLB chunks are read.
    let limits = gbshade::params::Limits { max_triangles: 1_000_000, max_gpu_memory_mib: 1024, max_file_mib: 64 };
    if let Ok(mesh) = gbshade::scene::gltf_loader::from_bytes(data, None, &limits) {
        // The loader's output is what the renderer uploads; it must validate.
        mesh.validate().expect("a loaded mesh passes validation");
    }
});
