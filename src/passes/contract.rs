//! Checks, at start-up, that a shader declares what its pass binds: the frame uniforms at
//! set 0 binding 0 (with the Rust block's size), and at set 1 one RGBA32F (or, for a
//! scalar slot, R32F) storage image per declared slot, in order, with the slot's name and access (readonly for reads, writeonly
//! for writes), and for compute shaders the dispatch shape's local size. The facts come
//! from build.rs's reflection of the compiled SPIR-V (gpu/reflect.rs).

use crate::error::{Error, Result};
use crate::gpu::recorder::{Access, Slot};
use crate::gpu::reflect::BindingKind;
use crate::gpu::shaders::{self, Spirv};
use crate::passes::FrameUniforms;
use crate::shader_constants::LOCAL_SIZE;

/// SPIR-V's ImageFormat Rgba32f: the targets the passes bind are RGBA32F...
const RGBA32F: u32 = 1;
/// ...but for the scalar slots' R32F (SPIR-V ImageFormat R32f).
const R32F: u32 = 3;

/// Checks `shader` (of pass `pass`) against `slots`; `compute` also checks the local size.
pub fn check(pass: &str, shader: Spirv, slots: &[Slot], compute: bool) -> Result<()> {
    let file = shader.0;
    let info = shaders::info(file)?;
    let wrong = |what: String| Err(Error::Device(format!("shader {file} does not match the {pass} pass: {what}")));
    if compute && info.local_size != Some([LOCAL_SIZE, LOCAL_SIZE, 1]) {
        return wrong(format!(
            "local size {:?}, the dispatch assumes [{LOCAL_SIZE}, {LOCAL_SIZE}, 1]",
            info.local_size
        ));
    }
    for b in info.bindings.iter().filter(|b| b.set == 0) {
        let block = info.uniform_blocks.iter().find(|u| u.name == "FrameUniforms");
        let size = block.map(|u| u.size as usize);
        if b.binding != 0 || b.kind != BindingKind::UniformBuffer || size != Some(std::mem::size_of::<FrameUniforms>())
        {
            return wrong(format!(
                "set 0 binding {} is {:?} {:?} of {size:?} bytes; expected the FrameUniforms block of {} bytes at binding 0",
                b.binding,
                b.kind,
                b.name,
                std::mem::size_of::<FrameUniforms>()
            ));
        }
    }
    let images: Vec<_> = info.bindings.iter().filter(|b| b.set == 1).collect();
    if images.len() != slots.len() {
        let names: Vec<&str> = images.iter().map(|b| b.name.as_ref()).collect();
        let declared: Vec<&str> = slots.iter().map(|s| s.name).collect();
        return wrong(format!("set 1 has bindings {names:?}; the pass declares slots {declared:?}"));
    }
    for (i, (b, slot)) in images.iter().zip(slots).enumerate() {
        let expected = BindingKind::StorageImage {
            format: if slot.scalar { R32F } else { RGBA32F },
            readable: slot.access == Access::Read,
            writable: slot.access == Access::Write,
        };
        if b.binding != i as u32 || b.name != slot.name || b.kind != expected {
            return wrong(format!(
                "set 1 binding {} is {:?} {:?}; slot {i} is {:?} ({:?}, an {} {} image)",
                b.binding,
                b.name,
                b.kind,
                slot.name,
                slot.access,
                if slot.scalar { "r32f" } else { "rgba32f" },
                if slot.access == Access::Read { "readonly" } else { "writeonly" }
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shaders;

    #[test]
    fn a_wrong_slot_list_names_the_shader_and_binding() {
        let slots = [Slot::read("normal_depth"), Slot::write("partial")];
        check("blur_h", shaders::BLUR_H_COMP, &slots, true).unwrap();
        let swapped = [Slot::read("partial"), Slot::write("normal_depth")];
        let e = check("blur_h", shaders::BLUR_H_COMP, &swapped, true).unwrap_err().to_string();
        assert!(e.contains("blur_h.comp") && e.contains("binding 0") && e.contains("\"normal_depth\""), "{e}");
        let access = [Slot::read("normal_depth"), Slot::read("partial")];
        let e = check("blur_h", shaders::BLUR_H_COMP, &access, true).unwrap_err().to_string();
        assert!(e.contains("binding 1") && e.contains("readonly"), "{e}");
        let e = check("blur_h", shaders::BLUR_H_COMP, &slots[..1], true).unwrap_err().to_string();
        assert!(e.contains("set 1 has bindings"), "{e}");
    }
}
