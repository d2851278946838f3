//! A command buffer with its pool and fence: record, submit, wait with a timeout.

use super::{Gpu, Owned};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
use std::sync::Arc;

/// How long any fence wait may take before the run ends with an error instead of hanging.
pub const FENCE_TIMEOUT_S: u64 = 120;

/// One command buffer, its pool and fence.
pub struct Commands {
    gpu: Arc<Gpu>,
    _pool: Owned<vk::CommandPool>,
    /// The command buffer.
    pub cmd: vk::CommandBuffer,
    fence: Owned<vk::Fence>,
}

impl Commands {
    /// A resettable command buffer named `name`.
    pub fn new(gpu: &Arc<Gpu>, name: &str) -> Result<Commands> {
        // RESET_COMMAND_BUFFER: the same buffer is re-recorded for every render call.
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let pool = unsafe { gpu.device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        let pool = Owned::new(gpu, pool, &format!("{name}.pool"));
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool.raw())
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let cmd = unsafe { gpu.device.allocate_command_buffers(&alloc) }.vk("vkAllocateCommandBuffers")?[0];
        gpu.set_name(cmd, name);
        let fence = unsafe { gpu.device.create_fence(&vk::FenceCreateInfo::default(), None) }.vk("vkCreateFence")?;
        let fence = Owned::new(gpu, fence, &format!("{name}.fence"));
        Ok(Commands { gpu: gpu.clone(), _pool: pool, cmd, fence })
    }

    /// Resets the command buffer and begins recording.
    pub fn begin(&self) -> Result<vk::CommandBuffer> {
        unsafe {
            self.gpu
                .device
                .reset_command_buffer(self.cmd, vk::CommandBufferResetFlags::empty())
                .vk("vkResetCommandBuffer")?;
            self.gpu
                .device
                .begin_command_buffer(self.cmd, &vk::CommandBufferBeginInfo::default())
                .vk("vkBeginCommandBuffer")?;
        }
        Ok(self.cmd)
    }

    /// Ends recording.
    pub fn end(&self) -> Result<()> {
        unsafe { self.gpu.device.end_command_buffer(self.cmd) }.vk("vkEndCommandBuffer")
    }

    /// Submits the recorded buffer and waits for it, at most `FENCE_TIMEOUT_S`.
    pub fn submit_and_wait(&self, what: &'static str) -> Result<()> {
        self.submit_and_wait_on(what, None, None)
    }

    /// As `submit_and_wait`, the submission first waiting for `wait` (a semaphore and the
    /// stages that wait for it) and signalling `signal` when done: a frame presented to a
    /// window waits for its swapchain image and signals the present (gpu/swapchain.rs).
    pub fn submit_and_wait_on(
        &self,
        what: &'static str,
        wait: Option<(vk::Semaphore, vk::PipelineStageFlags2)>,
        signal: Option<vk::Semaphore>,
    ) -> Result<()> {
        let buffers = [vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd)];
        let waits: Vec<_> =
            wait.iter().map(|&(s, stage)| vk::SemaphoreSubmitInfo::default().semaphore(s).stage_mask(stage)).collect();
        let signals: Vec<_> = signal
            .iter()
            .map(|&s| vk::SemaphoreSubmitInfo::default().semaphore(s).stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS))
            .collect();
        let submit = [vk::SubmitInfo2::default()
            .command_buffer_infos(&buffers)
            .wait_semaphore_infos(&waits)
            .signal_semaphore_infos(&signals)];
        let fences = [self.fence.raw()];
        // The trace's CPU spans of every submission (src/gpu/trace.rs): the submit, then the wait.
        use super::trace::{span, Track};
        unsafe {
            let submitting = span(Track::Submit, what);
            self.gpu.device.reset_fences(&fences).vk("vkResetFences")?;
            self.gpu.vk13.queue_submit2(self.gpu.queue, &submit, self.fence.raw()).vk("vkQueueSubmit2")?;
            drop(submitting);
            let _waiting = span(Track::Wait, what);
            match self.gpu.device.wait_for_fences(&fences, true, FENCE_TIMEOUT_S * 1_000_000_000) {
                Ok(()) => Ok(()),
                Err(vk::Result::TIMEOUT) => Err(Error::Timeout { what, seconds: FENCE_TIMEOUT_S }),
                Err(e) => Err(e).vk("vkWaitForFences"),
            }
        }
    }
}

/// Records `record` into a command buffer of its own, submits it and waits for it: the
/// set-up work outside frames (uploads, shader probes).
pub fn one_shot(gpu: &Arc<Gpu>, name: &str, what: &'static str, record: impl FnOnce(vk::CommandBuffer)) -> Result<()> {
    let commands = Commands::new(gpu, name)?;
    let cmd = commands.begin()?;
    record(cmd);
    commands.end()?;
    commands.submit_and_wait(what)
}

/// Records a copy of the whole of `image` (in TRANSFER_SRC_OPTIMAL) into `buffer`, tightly
/// packed: the frame's readback, the Poisson solver's residual sums and its solution.
pub fn copy_image_to_buffer(gpu: &Gpu, cmd: vk::CommandBuffer, image: &super::Image, buffer: &super::Buffer) {
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(image.aspect).layer_count(1))
        .image_extent(vk::Extent3D { width: image.extent.width, height: image.extent.height, depth: 1 });
    unsafe {
        gpu.device.cmd_copy_image_to_buffer(
            cmd,
            image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw,
            &[region],
        )
    };
}
