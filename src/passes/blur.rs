//! Passes 2 and 3: the separable normal blur and the normal enhancement, fused into two
//! dispatches (glsl/blur_h.comp, glsl/blur_v_enhance.comp). Fusing the enhancement into
//! the vertical half saves a full-image pass, which on lavapipe costs about as much as the
//! blur itself (its cost is per invocation, not per tap).

use super::compute::{ComputePass, Invocation};
use crate::error::Result;
use crate::gpu::recorder::Slot;
use crate::gpu::{shaders, Gpu, Owned};
use ash::vk;
use std::sync::Arc;

/// normal_depth -> partial: the horizontal sums (sum w m (n - n_c), sum w m).
pub const HORIZONTAL: &[Slot] = &[Slot::read("normal_depth"), Slot::write("partial")];

/// normal_depth, partial -> enhanced (n', depth): the vertical sums, n_s, then eq. 5 or 6;
/// with FLAG_STORE_FOR_READBACK also blurred (n_s, depth).
pub const VERTICAL_AND_ENHANCE: &[Slot] =
    &[Slot::read("normal_depth"), Slot::read("partial"), Slot::write("enhanced"), Slot::write("blurred")];

/// The horizontal blur pass.
pub fn horizontal(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<ComputePass> {
    ComputePass::new(gpu, "blur_h", shaders::BLUR_H_COMP, Invocation::RowStrip, HORIZONTAL, globals)
}

/// The vertical blur fused with the enhancement.
pub fn vertical_and_enhance(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<ComputePass> {
    ComputePass::new(
        gpu,
        "blur_v+enhance",
        shaders::BLUR_V_ENHANCE_COMP,
        Invocation::ColumnStrip,
        VERTICAL_AND_ENHANCE,
        globals,
    )
}
