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

/// SPIR-V's ImageFormat Rgba32f: the targets the passes bind are RGBA32F...
const RGBA32F: u32 = 1;
/// ...but for the scalar slots' R32F (SPIR-V ImageFormat R32f).
const R32F: u32 = 3;

/// Checks `shader` (of pass `pass`) against `slots`, and a compute shader's local size
/// against `local_size`, the one its dispatch assumes.
pub fn check(pass: &str, shader: Spirv, slots: &[Slot], local_size: Option<[u32; 3]>) -> Result<()> {
    let file = shader.0;
    let info = shaders::info(file)?;
    let wrong = |what: String| Err(Error::Device(format!("shader {file} does not match the {pass} pass: {what}")));
    if local_size.is_some() && info.local_size != local_size {
        return wrong(format!("local size {:?}, the dispatch assumes {:?}", info.local_size, local_size));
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

    /// The local sizes the row and column dispatches assume (passes::compute::Invocation),
    /// as the plain values `check` takes.
    const ROWS: Option<[u32; 3]> = Some([8, 8, 1]);
    const COLUMNS: Option<[u32; 3]> = Some([64, 1, 1]);

    #[test]
    fn a_wrong_slot_list_names_the_shader_and_binding() {
        let slots = [Slot::read("normal_depth"), Slot::write("partial")];
        check("blur_h", shaders::BLUR_H_COMP, &slots, ROWS).unwrap();
        let swapped = [Slot::read("partial"), Slot::write("normal_depth")];
        let e = check("blur_h", shaders::BLUR_H_COMP, &swapped, ROWS).unwrap_err().to_string();
        assert!(e.contains("blur_h.comp") && e.contains("binding 0") && e.contains("\"normal_depth\""), "{e}");
        let access = [Slot::read("normal_depth"), Slot::read("partial")];
        let e = check("blur_h", shaders::BLUR_H_COMP, &access, ROWS).unwrap_err().to_string();
        assert!(e.contains("binding 1") && e.contains("readonly"), "{e}");
        let e = check("blur_h", shaders::BLUR_H_COMP, &slots[..1], ROWS).unwrap_err().to_string();
        assert!(e.contains("set 1 has bindings"), "{e}");
    }

    #[test]
    fn a_local_size_other_than_the_dispatch_assumes_is_refused() {
        let slots = [Slot::read("normal_depth"), Slot::write("partial")];
        let e = check("blur_h", shaders::BLUR_H_COMP, &slots, COLUMNS).unwrap_err().to_string();
        assert!(e.contains("local size Some([8, 8, 1])") && e.contains("[64, 1, 1]"), "{e}");
        let vertical =
            [Slot::read("normal_depth"), Slot::read("partial"), Slot::write("enhanced"), Slot::write("blurred")];
        check("blur_v+enhance", shaders::BLUR_V_ENHANCE_COMP, &vertical, COLUMNS).unwrap();
        assert!(check("blur_v+enhance", shaders::BLUR_V_ENHANCE_COMP, &vertical, ROWS).is_err());
    }
}
