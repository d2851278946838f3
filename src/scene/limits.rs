//! The ceilings on what a run may load and allocate: the loaders check them before reading
//! data, the renderer before uploading.

use crate::checks::check_whole;
use crate::error::Result;

/// Ceilings on what a run may load and allocate, checked before anything is uploaded.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Limits {
    /// The most triangles a model may have (counted before its data is read).
    pub max_triangles: u64,
    /// The most GPU memory, in MiB, the mesh and the frame's targets may take.
    pub max_gpu_memory_mib: u64,
    /// The largest model file, external buffer or decoded data URI, in MiB.
    pub max_file_mib: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_triangles: 20_000_000, max_gpu_memory_mib: 4096, max_file_mib: 2048 }
    }
}

impl Limits {
    /// The most --max-triangles allows: three u32 indices per triangle.
    pub const MAX_TRIANGLES: u64 = u32::MAX as u64 / 3;
    /// The most --max-model-size and --max-gpu-memory allow, MiB (1 TiB).
    pub const MAX_MIB: u64 = 1 << 20;

    /// --max-model-size in bytes.
    pub fn max_file_bytes(&self) -> u64 {
        self.max_file_mib << 20
    }

    /// Checks each limit's range.
    pub fn validate(&self) -> Result<()> {
        check_whole("--max-triangles", self.max_triangles.into(), 1, Self::MAX_TRIANGLES.into())?;
        check_whole("--max-model-size", self.max_file_mib.into(), 1, Self::MAX_MIB.into())?;
        check_whole("--max-gpu-memory", self.max_gpu_memory_mib.into(), 1, Self::MAX_MIB.into())
    }
}
