//! Evaluates shader functions (glsl/include/theta.glsl, enhance.glsl) on the GPU for
//! tests: the same GLSL the passes run, on inputs chosen by the caller, compared on the CPU.

use crate::error::Result;
use crate::gpu::commands::one_shot;
use crate::gpu::descriptors::{self, Resource};
use crate::gpu::sync;
use crate::gpu::{pipeline, shaders, Buffer, Gpu, MemoryLocation};
use ash::vk;
use std::sync::Arc;

/// The functions probe.comp evaluates (its `probe.function`).
#[derive(Clone, Copy, Debug)]
pub enum ProbeFunction {
    /// x = theta(`delta = in[0]`, `P = in[1]`).
    Theta = 0,
    /// x = curvature_mapping(`k = in[0]`, `lambda_k = in[1]`, `alpha = in[2]`).
    CurvatureMapping = 1,
    /// x = rs_sigma(`g = in[0]`, `delta = in[1]`, `a = in[2]`); y = the clamped delta * sigma.
    RadianceScaling = 2,
    /// x = curvature_measure(`k_sum = in[0]`, `s_k = in[1]`); y = the argument it hands to
    /// tanh, s_k k_sum clamped to +-10.
    CurvatureMeasure = 3,
    /// Inputs in pairs: element 2i = (n, mode), element 2i + 1 = (n_s, lambda_n); output
    /// element 2i holds enhance_normal's n' in xyz (mode 0 none, 1 smooth, 2 sharpen).
    EnhanceNormal = 4,
}

/// Runs `function` on every input (four floats each) and returns the four output floats
/// of each.
pub fn evaluate(gpu: &Arc<Gpu>, function: ProbeFunction, inputs: &[[f32; 4]]) -> Result<Vec<[f32; 4]>> {
    let bytes = (inputs.len().max(1) * 16) as u64;
    let mut input =
        Buffer::new(gpu, "probe.inputs", bytes, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)?;
    let output =
        Buffer::new(gpu, "probe.outputs", bytes, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::GpuToCpu)?;
    input.mapped_mut()[..inputs.len() * 16].copy_from_slice(bytemuck::cast_slice(inputs));
    input.flush()?;

    let set_layout = descriptors::set_layout(
        gpu,
        "probe.buffers",
        &[vk::DescriptorType::STORAGE_BUFFER; 2],
        vk::ShaderStageFlags::COMPUTE,
    )?;
    let layout = descriptors::pipeline_layout(gpu, "probe.layout", &[set_layout.raw()], 8)?;
    let pipeline = pipeline::compute(gpu, "probe.pipeline", &layout, shaders::PROBE_COMP)?;
    let pool = descriptors::pool(gpu, "probe.descriptors", 1, 2)?;
    let set = descriptors::allocate(gpu, &pool, &set_layout, "probe.buffers")?;
    descriptors::write(gpu, set, &[Resource::StorageBuffer(&input), Resource::StorageBuffer(&output)]);

    let constants = [inputs.len() as u32, function as u32];
    let shader_write = sync::Use {
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_STORAGE_WRITE,
        layout: vk::ImageLayout::UNDEFINED,
    };
    one_shot(gpu, "probe", "the shader probe", |cmd| {
        sync::to(gpu, cmd, &[], &[(&output, shader_write)]);
        unsafe {
            let d = &gpu.device;
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw());
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, layout.raw(), 0, &[set], &[]);
            d.cmd_push_constants(cmd, layout.raw(), vk::ShaderStageFlags::ALL, 0, bytemuck::cast_slice(&constants));
            d.cmd_dispatch(cmd, (inputs.len() as u32).div_ceil(64), 1, 1);
        }
        sync::to(gpu, cmd, &[], &[(&output, sync::HOST_READ)]);
    })?;
    output.invalidate()?;
    let values: &[[f32; 4]] = bytemuck::cast_slice(&output.mapped()[..inputs.len() * 16]);
    Ok(values.to_vec())
}
