//! Pass 4: multi-scale screen-space curvature (glsl/curvature.comp): the Hessian of the
//! depth slope field D at filter size r, its eigenvalues k_u <= k_v and the direction of
//! k_u, and the signed k = tanh(s_k (k_u + k_v)) attenuated near discontinuities.

use super::compute::ComputePass;
use crate::error::Result;
use crate::gpu::recorder::Slot;
use crate::gpu::{shaders, Gpu, Owned};
use ash::vk;
use std::sync::Arc;

/// normals (n' or n, with depth) -> curvature (k, k_u, k_v, w), direction (u.xy).
pub const SLOTS: &[Slot] = &[Slot::read("normals"), Slot::write("curvature"), Slot::write("direction")];

/// The curvature pass.
pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<ComputePass> {
    ComputePass::new(gpu, "curvature", shaders::CURVATURE_COMP, SLOTS, globals)
}
