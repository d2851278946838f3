//! Debug regions in a command buffer (VK_EXT_debug_utils labels): every step of the frame
//! is one, named as `--print-frame` names it, so that RenderDoc and validation messages
//! show the frame pass by pass. Without the extension (`Gpu::debug` is None) nothing is
//! recorded and no name is built.

use super::Gpu;
use ash::vk;
use std::ffi::CString;

/// Records `record` inside a labelled region `name` of `cmd`.
pub fn region<R>(gpu: &Gpu, cmd: vk::CommandBuffer, name: &str, record: impl FnOnce() -> R) -> R {
    let Some(debug) = &gpu.debug else { return record() };
    let label = CString::new(name).unwrap_or_default();
    // SAFETY: `cmd` is recording; the label's name outlives the call.
    unsafe { debug.cmd_begin_debug_utils_label(cmd, &vk::DebugUtilsLabelEXT::default().label_name(&label)) };
    let result = record();
    // SAFETY: ends the region begun above, in the same command buffer.
    unsafe { debug.cmd_end_debug_utils_label(cmd) };
    result
}
