//! How a pass uses an image or a buffer: the pipeline stage, the memory access and (for
//! images) the layout. Resources remember their last `Use` (gpu::memory); the barriers
//! between two uses are gpu::sync's.

use ash::vk;

pub(crate) type Stage = vk::PipelineStageFlags2;
pub(crate) type Access = vk::AccessFlags2;
pub(crate) type Layout = vk::ImageLayout;

/// One way a pass uses a resource: the stage, the access and (images) the layout it needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Use {
    /// The pipeline stages.
    pub stage: Stage,
    /// The memory accesses.
    pub access: Access,
    /// The image layout (images only).
    pub layout: Layout,
}

/// What a resource's tracker holds (`Image::state`, `Buffer::state`): its last use, and
/// the stages its last write (or layout transition) has been made visible to. A barrier
/// makes a write visible to its destination stages only: a read in another stage needs a
/// barrier of its own even after a read that needed none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tracked {
    /// The last use (reads since the last barrier merged into one).
    pub last: Use,
    /// The stages the last write has been made visible to, accumulated over the barriers
    /// since (ALL_COMMANDS: every stage, or no write to see).
    pub visible: Stage,
}

impl Tracked {
    /// Never used since creation: nothing written, so nothing to make visible.
    pub const NOTHING: Tracked = Tracked { last: Use::NOTHING, visible: Stage::ALL_COMMANDS };

    /// Right after a barrier to `to`: what came before is visible to its stages only.
    pub fn used(to: Use) -> Tracked {
        Tracked { last: to, visible: to.stage }
    }

    /// Whether the last write has been made visible to every one of `stages`.
    pub fn visible_to(&self, stages: Stage) -> bool {
        self.visible.contains(Stage::ALL_COMMANDS) || self.visible.contains(stages)
    }

    /// Whether `next` can follow without another barrier: `covers` of the last use, and
    /// for a read, the last write visible to its stages.
    pub fn covers(&self, next: &Use) -> bool {
        covers(&self.last, next) && (next.writes() || self.visible_to(next.stage))
    }
}

const WRITES: Access = Access::from_raw(
    Access::SHADER_STORAGE_WRITE.as_raw()
        | Access::SHADER_WRITE.as_raw()
        | Access::COLOR_ATTACHMENT_WRITE.as_raw()
        | Access::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | Access::TRANSFER_WRITE.as_raw()
        | Access::HOST_WRITE.as_raw()
        | Access::MEMORY_WRITE.as_raw(),
);

impl Use {
    /// No access since creation or since a discard: the next use needs no barrier for it.
    pub const NOTHING: Use = Use { stage: Stage::NONE, access: Access::NONE, layout: Layout::UNDEFINED };

    /// True when the use writes.
    pub fn writes(&self) -> bool {
        self.access.intersects(WRITES)
    }
}

/// Whether a resource in state `current` is ready for `next` without another barrier: the
/// same layout, and every stage and access of `next` already in `current`'s scope.
pub fn covers(current: &Use, next: &Use) -> bool {
    next.layout == current.layout && current.stage.contains(next.stage) && current.access.contains(next.access)
}

/// A colour attachment, read and written.
pub const COLOR_ATTACHMENT: Use = Use {
    stage: Stage::COLOR_ATTACHMENT_OUTPUT,
    access: Access::from_raw(Access::COLOR_ATTACHMENT_WRITE.as_raw() | Access::COLOR_ATTACHMENT_READ.as_raw()),
    layout: Layout::COLOR_ATTACHMENT_OPTIMAL,
};

/// A depth attachment, tested and written.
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

/// Written as a storage image by a fragment shader.
pub const FRAGMENT_WRITE: Use =
    Use { stage: Stage::FRAGMENT_SHADER, access: Access::SHADER_STORAGE_WRITE, layout: Layout::GENERAL };

/// Read as a storage image by compute and fragment shaders alike.
pub const SHADER_READ: Use = Use {
    stage: Stage::from_raw(Stage::COMPUTE_SHADER.as_raw() | Stage::FRAGMENT_SHADER.as_raw()),
    access: Access::SHADER_STORAGE_READ,
    layout: Layout::GENERAL,
};

/// Any storage-image use, by compute or fragment shaders: where a discarded storage image
/// goes at the start of a frame, whichever pass touches it first (or none).
pub const STORAGE: Use = Use {
    stage: Stage::from_raw(Stage::COMPUTE_SHADER.as_raw() | Stage::FRAGMENT_SHADER.as_raw()),
    access: Access::from_raw(Access::SHADER_STORAGE_READ.as_raw() | Access::SHADER_STORAGE_WRITE.as_raw()),
    layout: Layout::GENERAL,
};

/// Read by vkCmdCopyImageToBuffer.
pub const TRANSFER_READ: Use =
    Use { stage: Stage::COPY, access: Access::TRANSFER_READ, layout: Layout::TRANSFER_SRC_OPTIMAL };

/// Written by a copy.
pub const TRANSFER_WRITE: Use = Use { stage: Stage::COPY, access: Access::TRANSFER_WRITE, layout: Layout::UNDEFINED };

/// Read by vkCmdBlitImage (the colour image on its way to a window).
pub const BLIT_READ: Use =
    Use { stage: Stage::BLIT, access: Access::TRANSFER_READ, layout: Layout::TRANSFER_SRC_OPTIMAL };

/// Written by vkCmdBlitImage (a swapchain image).
pub const BLIT_WRITE: Use =
    Use { stage: Stage::BLIT, access: Access::TRANSFER_WRITE, layout: Layout::TRANSFER_DST_OPTIMAL };

/// Handed to the presentation engine: the layout it needs; the present waits on a
/// semaphore the submission signals, so no stage or access follows.
pub const PRESENT: Use = Use { stage: Stage::NONE, access: Access::NONE, layout: Layout::PRESENT_SRC_KHR };

/// Read by the host after the fence (readback buffers).
pub const HOST_READ: Use = Use { stage: Stage::HOST, access: Access::HOST_READ, layout: Layout::UNDEFINED };

/// Read as vertex attributes.
pub const VERTEX_READ: Use =
    Use { stage: Stage::VERTEX_ATTRIBUTE_INPUT, access: Access::VERTEX_ATTRIBUTE_READ, layout: Layout::UNDEFINED };

/// Read as indices.
pub const INDEX_READ: Use = Use { stage: Stage::INDEX_INPUT, access: Access::INDEX_READ, layout: Layout::UNDEFINED };
