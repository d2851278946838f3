//! The SPIR-V that build.rs compiled from glsl/, embedded in the binary, and what build.rs
//! reflected from it.

use super::{Gpu, Owned};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
use std::sync::Arc;

macro_rules! spirv {
    ($file:literal) => {
        ($file, include_bytes!(concat!(env!("OUT_DIR"), "/shaders/", $file, ".spv")) as &[u8])
    };
}

/// A shader's file name and SPIR-V bytes.
pub type Spirv = (&'static str, &'static [u8]);

// Every shader under glsl/, named after its file (curvature.comp -> CURVATURE_COMP).
include!(concat!(env!("OUT_DIR"), "/shaders/embedded.rs"));

/// What build.rs reflected from every compiled shader (src/gpu/reflect.rs).
pub mod table {
    use crate::gpu::reflect::{Binding, BindingKind, Block, ShaderInfo};
    use std::borrow::Cow;
    include!(concat!(env!("OUT_DIR"), "/shaders/reflection.rs"));
}

/// The reflection of the embedded shader `name` (e.g. "curvature.comp").
pub fn info(name: &str) -> Result<&'static super::reflect::ShaderInfo> {
    table::SHADERS
        .iter()
        .find(|s| s.file == name)
        .ok_or_else(|| Error::Device(format!("no reflection for shader {name} (build.rs did not compile it)")))
}

/// A shader module for one embedded shader; drop it once its pipelines exist.
pub fn module(gpu: &Arc<Gpu>, (name, bytes): Spirv) -> Result<Owned<vk::ShaderModule>> {
    let words = ash::util::read_spv(&mut std::io::Cursor::new(bytes))
        .map_err(|e| Error::Device(format!("embedded SPIR-V {name} is corrupt: {e}")))?;
    let info = vk::ShaderModuleCreateInfo::default().code(&words);
    let raw = unsafe { gpu.device.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
    Ok(Owned::new(gpu, raw, name))
}
