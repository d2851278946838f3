//! Descriptor set layouts, pools and writes, in the few shapes the passes use.

use super::{Buffer, Gpu, Image, Owned};
use crate::error::{Result, VkResultExt};
use ash::vk;
use std::sync::Arc;

/// A set layout whose binding i is `bindings[i]`, visible to `stages`.
pub fn set_layout(
    gpu: &Arc<Gpu>,
    name: &str,
    bindings: &[vk::DescriptorType],
    stages: vk::ShaderStageFlags,
) -> Result<Owned<vk::DescriptorSetLayout>> {
    layout_with_flags(gpu, name, bindings, stages, vk::DescriptorSetLayoutCreateFlags::empty())
}

/// A push-descriptor set layout of `count` storage images (binding i = image i), visible
/// to `stages`: the images a pass binds per dispatch with `push_images`.
pub fn push_layout(
    gpu: &Arc<Gpu>,
    name: &str,
    count: usize,
    stages: vk::ShaderStageFlags,
) -> Result<Owned<vk::DescriptorSetLayout>> {
    let bindings = vec![vk::DescriptorType::STORAGE_IMAGE; count];
    layout_with_flags(gpu, name, &bindings, stages, vk::DescriptorSetLayoutCreateFlags::PUSH_DESCRIPTOR_KHR)
}

/// Binds `images` (in GENERAL layout) to bindings 0.. of push-descriptor set `set`.
pub fn push_images(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    bind_point: vk::PipelineBindPoint,
    layout: &Owned<vk::PipelineLayout>,
    set: u32,
    images: &[&Image],
) {
    let infos: Vec<[vk::DescriptorImageInfo; 1]> = images
        .iter()
        .map(|i| {
            [vk::DescriptorImageInfo {
                sampler: vk::Sampler::null(),
                image_view: i.view,
                image_layout: vk::ImageLayout::GENERAL,
            }]
        })
        .collect();
    let writes: Vec<_> = infos
        .iter()
        .enumerate()
        .map(|(i, info)| {
            vk::WriteDescriptorSet::default()
                .dst_binding(i as u32)
                .descriptor_type(vk::DescriptorType::STORAGE_IMAGE)
                .image_info(info)
        })
        .collect();
    unsafe { gpu.push_descriptor.cmd_push_descriptor_set(cmd, bind_point, layout.raw(), set, &writes) };
}

fn layout_with_flags(
    gpu: &Arc<Gpu>,
    name: &str,
    bindings: &[vk::DescriptorType],
    stages: vk::ShaderStageFlags,
    flags: vk::DescriptorSetLayoutCreateFlags,
) -> Result<Owned<vk::DescriptorSetLayout>> {
    let bindings: Vec<_> = bindings
        .iter()
        .enumerate()
        .map(|(i, &ty)| {
            vk::DescriptorSetLayoutBinding::default()
                .binding(i as u32)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        })
        .collect();
    let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings).flags(flags);
    let raw = unsafe { gpu.device.create_descriptor_set_layout(&info, None) }.vk("vkCreateDescriptorSetLayout")?;
    Ok(Owned::new(gpu, raw, name))
}

/// A pool with room for `sets` sets of up to `per_set` descriptors of each type used.
pub fn pool(gpu: &Arc<Gpu>, name: &str, sets: u32, per_set: u32) -> Result<Owned<vk::DescriptorPool>> {
    let sizes = [
        vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: sets * per_set },
        vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_IMAGE, descriptor_count: sets * per_set },
        vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: sets * per_set },
    ];
    let info = vk::DescriptorPoolCreateInfo::default().max_sets(sets).pool_sizes(&sizes);
    let raw = unsafe { gpu.device.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
    Ok(Owned::new(gpu, raw, name))
}

/// Allocates one set of `layout` from `pool`.
pub fn allocate(
    gpu: &Gpu,
    pool: &Owned<vk::DescriptorPool>,
    layout: &Owned<vk::DescriptorSetLayout>,
    name: &str,
) -> Result<vk::DescriptorSet> {
    let layouts = [layout.raw()];
    let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool.raw()).set_layouts(&layouts);
    let set = unsafe { gpu.device.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
    gpu.set_name(set, name);
    Ok(set)
}

/// What one binding of a set points at.
pub enum Resource<'a> {
    /// A uniform buffer.
    Uniform(&'a Buffer),
    /// A storage buffer.
    StorageBuffer(&'a Buffer),
}

/// Points binding i of `set` at `resources[i]`.
pub fn write(gpu: &Gpu, set: vk::DescriptorSet, resources: &[Resource]) {
    let buffers: Vec<[vk::DescriptorBufferInfo; 1]> = resources
        .iter()
        .map(|r| match r {
            Resource::Uniform(b) | Resource::StorageBuffer(b) => {
                [vk::DescriptorBufferInfo { buffer: b.raw, offset: 0, range: vk::WHOLE_SIZE }]
            }
        })
        .collect();
    let writes: Vec<_> = resources
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let w = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(i as u32);
            match r {
                Resource::Uniform(_) => w.descriptor_type(vk::DescriptorType::UNIFORM_BUFFER).buffer_info(&buffers[i]),
                Resource::StorageBuffer(_) => {
                    w.descriptor_type(vk::DescriptorType::STORAGE_BUFFER).buffer_info(&buffers[i])
                }
            }
        })
        .collect();
    unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
}

/// A pipeline layout over the given set layouts (set i = `sets[i]`) and, if
/// `push_constant_bytes` > 0, one push-constant range for every stage.
pub fn pipeline_layout(
    gpu: &Arc<Gpu>,
    name: &str,
    sets: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
) -> Result<Owned<vk::PipelineLayout>> {
    let ranges =
        [vk::PushConstantRange { stage_flags: vk::ShaderStageFlags::ALL, offset: 0, size: push_constant_bytes }];
    let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(sets);
    if push_constant_bytes > 0 {
        info = info.push_constant_ranges(&ranges);
    }
    let raw = unsafe { gpu.device.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
    Ok(Owned::new(gpu, raw, name))
}
