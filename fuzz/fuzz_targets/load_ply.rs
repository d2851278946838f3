//! Bytes in, either a valid mesh or an error out, never a panic: the PLY reader and the
//! mesh validation that guards the GPU upload.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // The same limits as load_model's (tests/loaders/formats.rs replays the corpus with them).
    let limits = gbshade::params::Limits { max_triangles: 1_000_000, max_gpu_memory_mib: 1024, max_file_mib: 64 };
    if let Ok(mesh) = gbshade::scene::ply::from_bytes(data, &limits) {
        mesh.validate().expect("a loaded mesh passes validation");
    }
});
