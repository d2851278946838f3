//! `Owned<T>`: a named Vulkan handle destroyed when dropped. This is the codebase's one
//! ownership rule: every Vulkan object lives in an RAII wrapper (this one, or `Buffer` and
//! `Image` for objects with memory) that holds an `Arc<Gpu>`, so nothing outlives the device
//! and nothing leaks.

use super::Gpu;
use ash::vk;
use std::sync::Arc;

/// A handle type that can be destroyed with the device alone.
pub trait DeviceObject: vk::Handle + Copy {
    /// # Safety
    /// The handle must have been created from `device` and be unused by the GPU.
    unsafe fn destroy(self, device: &ash::Device);
}

macro_rules! device_object {
    ($($ty:ty => $destroy:ident),* $(,)?) => {
        $(impl DeviceObject for $ty {
            unsafe fn destroy(self, device: &ash::Device) {
                device.$destroy(self, None)
            }
        })*
    };
}

device_object! {
    vk::Pipeline => destroy_pipeline,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::RenderPass => destroy_render_pass,
    vk::Framebuffer => destroy_framebuffer,
    vk::ShaderModule => destroy_shader_module,
    vk::CommandPool => destroy_command_pool,
    vk::Fence => destroy_fence,
    vk::QueryPool => destroy_query_pool,
    vk::ImageView => destroy_image_view,
    vk::Semaphore => destroy_semaphore,
}

/// A Vulkan object destroyed on drop, named for debugging.
pub struct Owned<T: DeviceObject> {
    gpu: Arc<Gpu>,
    raw: T,
}

impl<T: DeviceObject> Owned<T> {
    /// Takes ownership of `raw` and names it `name`.
    pub fn new(gpu: &Arc<Gpu>, raw: T, name: &str) -> Self {
        gpu.set_name(raw, name);
        Owned { gpu: gpu.clone(), raw }
    }

    /// The handle.
    pub fn raw(&self) -> T {
        self.raw
    }
}

impl<T: DeviceObject> Drop for Owned<T> {
    fn drop(&mut self) {
        unsafe { self.raw.destroy(&self.gpu.device) }
    }
}
