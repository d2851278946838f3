//! Barrier helpers on synchronization2. A barrier is written as "from this use to that
//! use", each use naming its pipeline stage, access and image layout, so that every
//! barrier in `frame.rs` reads as one line of intent.

use super::{Buffer, Gpu, Image};
use ash::vk;

type Stage = vk::PipelineStageFlags2;
type Access = vk::AccessFlags2;
type Layout = vk::ImageLayout;

/// One way a pass uses an image: the stage, the access and the layout it needs.
#[derive(Clone, Copy, Debug)]
pub struct Use {
    pub stage: Stage,
    pub access: Access,
    pub layout: Layout,
}

impl Use {
    /// The previous frame's last use, in `stage`, whose contents are not kept: the
    /// barrier waits for that work (a write-after-read needs only an execution
    /// dependency) and the layout becomes UNDEFINED, so the old contents are discarded.
    pub const fn discard_after(stage: Stage) -> Use {
        Use { stage, access: Access::NONE, layout: Layout::UNDEFINED }
    }
}

pub const COLOR_ATTACHMENT: Use = Use {
    stage: Stage::COLOR_ATTACHMENT_OUTPUT,
    access: Access::from_raw(Access::COLOR_ATTACHMENT_WRITE.as_raw() | Access::COLOR_ATTACHMENT_READ.as_raw()),
    layout: Layout::COLOR_ATTACHMENT_OPTIMAL,
};

pub const DEPTH_ATTACHMENT: Use = Use {
    stage: Stage::from_raw(Stage::EARLY_FRAGMENT_TESTS.as_raw() | Stage::LATE_FRAGMENT_TESTS.as_raw()),
    access: Access::from_raw(
        Access::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw() | Access::DEPTH_STENCIL_ATTACHMENT_READ.as_raw(),
    ),
    layout: Layout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
};

/// Read as a storage image by a compute shader.
pub const COMPUTE_READ: Use =
    Use { stage: Stage::COMPUTE_SHADER, access: Access::SHADER_STORAGE_READ, layout: Layout::GENERAL };

/// Written as a storage image by a compute shader.
pub const COMPUTE_WRITE: Use =
    Use { stage: Stage::COMPUTE_SHADER, access: Access::SHADER_STORAGE_WRITE, layout: Layout::GENERAL };

/// Read as a storage image by a fragment shader.
pub const FRAGMENT_READ: Use =
    Use { stage: Stage::FRAGMENT_SHADER, access: Access::SHADER_STORAGE_READ, layout: Layout::GENERAL };

/// Read by vkCmdCopyImageToBuffer.
pub const TRANSFER_READ: Use =
    Use { stage: Stage::COPY, access: Access::TRANSFER_READ, layout: Layout::TRANSFER_SRC_OPTIMAL };

/// Written by a copy (readback buffers).
pub const TRANSFER_WRITE: Use = Use { stage: Stage::COPY, access: Access::TRANSFER_WRITE, layout: Layout::UNDEFINED };

/// Read by the host after the fence (readback buffers).
pub const HOST_READ: Use = Use { stage: Stage::HOST, access: Access::HOST_READ, layout: Layout::UNDEFINED };

pub fn image(image: &Image, from: Use, to: Use) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access)
        .old_layout(from.layout)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access)
        .new_layout(to.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image.raw)
        .subresource_range(Image::range(image.aspect))
}

pub fn buffer(buffer: &Buffer, from: Use, to: Use) -> vk::BufferMemoryBarrier2<'static> {
    vk::BufferMemoryBarrier2::default()
        .src_stage_mask(from.stage)
        .src_access_mask(from.access)
        .dst_stage_mask(to.stage)
        .dst_access_mask(to.access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer.raw)
        .offset(0)
        .size(vk::WHOLE_SIZE)
}

/// Records one vkCmdPipelineBarrier2 with the given image and buffer barriers.
pub fn barrier(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    images: &[vk::ImageMemoryBarrier2],
    buffers: &[vk::BufferMemoryBarrier2],
) {
    let info = vk::DependencyInfo::default().image_memory_barriers(images).buffer_memory_barriers(buffers);
    unsafe { gpu.device.cmd_pipeline_barrier2(cmd, &info) };
}
