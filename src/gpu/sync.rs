//! Barriers on synchronization2, from tracked state. Every image and buffer remembers how
//! it was last used (`Image::state`, `Buffer::state`); a transition names only where the
//! resource goes next (`to`), and the barrier's source is that remembered use. A
//! transition that needs no barrier (a read after a read in the same layout, or the first
//! use after a discard) emits nothing, so a skipped pass costs nothing either.

pub use super::access::{
    covers, Tracked, Use, BLIT_READ, BLIT_WRITE, COLOR_ATTACHMENT, COMPUTE_READ, COMPUTE_WRITE, DEPTH_ATTACHMENT,
    FRAGMENT_READ, FRAGMENT_WRITE, HOST_READ, INDEX_READ, PRESENT, SHADER_READ, STORAGE, TRANSFER_READ, TRANSFER_WRITE,
    VERTEX_READ,
};
use super::access::{Access, Layout, Stage};
use super::context::Gpu;
use super::memory::{Buffer, Image};
use ash::vk;

/// One barrier that was recorded: the resource's name and its uses before and after.
#[derive(Clone, Debug)]
pub struct Transition {
    /// The resource's name.
    pub resource: String,
    /// Its use before the barrier.
    pub from: Use,
    /// Its use after.
    pub to: Use,
}

/// One step of the tracker: a resource in `state` moves to `next`. The barrier's source
/// use when it needs one, and the state after. A read in the same layout after reads
/// needs one only where the last write was not made visible to its stages yet: from the
/// stages it was made visible to (the barrier chains after the one that made it
/// available), and from then on visible to `next`'s stages as well.
fn step(state: Tracked, next: Use) -> (Option<Use>, Tracked) {
    if let Some(from) = needs(state.last, next) {
        return (Some(from), Tracked::used(next));
    }
    let last = merged(state.last, next);
    if next.writes() || state.visible_to(next.stage) {
        return (None, Tracked { last, ..state });
    }
    let from = Use { stage: state.last.stage | state.visible, access: Access::NONE, layout: state.last.layout };
    (Some(from), Tracked { last, visible: state.visible | next.stage })
}

/// What the next use of a resource currently in `current` needs: None when nothing, or the
/// barrier's source use.
fn needs(current: Use, next: Use) -> Option<Use> {
    let layout_change = next.layout != current.layout;
    let after_write = current.writes();
    let write_after_access = next.writes() && current.stage != Stage::NONE;
    (layout_change || after_write || write_after_access).then_some(current)
}

/// The state after a use that needed no barrier: reads accumulate, so a later write waits
/// for all of them.
fn merged(current: Use, next: Use) -> Use {
    if current.stage == Stage::NONE {
        return next;
    }
    Use { stage: current.stage | next.stage, access: current.access | next.access, layout: current.layout }
}

/// Moves each image to its next use, from the use it last had, in one barrier (none if no
/// image needs one). Returns the transitions it recorded.
pub fn to(gpu: &Gpu, cmd: vk::CommandBuffer, images: &[(&Image, Use)], buffers: &[(&Buffer, Use)]) -> Vec<Transition> {
    let mut image_barriers = Vec::new();
    let mut buffer_barriers = Vec::new();
    let mut log = Vec::new();
    for &(image, next) in images {
        let (barrier, after) = step(image.state.get(), next);
        if let Some(from) = barrier {
            image_barriers.push(image_barrier(image, from, next));
            log.push(Transition { resource: image.name.clone(), from, to: next });
        }
        image.state.set(after);
    }
    for &(buffer, next) in buffers {
        // Buffers have no layout.
        let current = buffer.state.get();
        let (barrier, after) = step(Tracked { last: Use { layout: next.layout, ..current.last }, ..current }, next);
        if let Some(from) = barrier {
            buffer_barriers.push(buffer_barrier(buffer, from, next));
            log.push(Transition { resource: buffer.name.clone(), from, to: next });
        }
        buffer.state.set(after);
    }
    record(gpu, cmd, &image_barriers, &buffer_barriers);
    log
}

/// Discards each image's contents (old layout UNDEFINED) once all earlier work on the queue
/// is done with it, and puts it in the layout of `first`, visible to `first`'s stages and
/// accesses: the start of a frame, whose targets hold nothing the frame needs. The source
/// is every earlier command (ALL_COMMANDS), so no earlier use needs naming, whichever
/// frame, or recording, came before. Afterwards the image counts as unused.
pub fn discard(gpu: &Gpu, cmd: vk::CommandBuffer, images: &[(&Image, Use)]) -> Vec<Transition> {
    let before = Use { stage: Stage::ALL_COMMANDS, access: Access::NONE, layout: Layout::UNDEFINED };
    let barriers: Vec<_> = images.iter().map(|&(image, first)| image_barrier(image, before, first)).collect();
    record(gpu, cmd, &barriers, &[]);
    images
        .iter()
        .map(|&(image, first)| {
            image.state.set(Tracked { last: Use { layout: first.layout, ..Use::NOTHING }, ..Tracked::used(first) });
            Transition { resource: image.name.clone(), from: before, to: first }
        })
        .collect()
}

/// Like `discard`, but keeps each image's contents and layout (an image never used yet is
/// discarded all the same: it has none): for recording one pass on the inputs an earlier
/// frame left. The source is every earlier command and all its writes.
pub fn keep(gpu: &Gpu, cmd: vk::CommandBuffer, images: &[(&Image, Use)]) -> Vec<Transition> {
    let mut barriers = Vec::new();
    let mut log = Vec::new();
    for &(image, first) in images {
        let layout = image.state.get().last.layout;
        let before = Use { stage: Stage::ALL_COMMANDS, access: Access::MEMORY_WRITE, layout };
        let after = if layout == Layout::UNDEFINED { first } else { anything(layout) };
        barriers.push(image_barrier(image, before, after));
        log.push(Transition { resource: image.name.clone(), from: before, to: after });
        image.state.set(Tracked { last: Use { layout: after.layout, ..Use::NOTHING }, ..Tracked::used(after) });
    }
    record(gpu, cmd, &barriers, &[]);
    log
}

/// Any access by any command, in `layout`.
pub fn anything(layout: Layout) -> Use {
    Use {
        stage: Stage::ALL_COMMANDS,
        access: Access::from_raw(Access::MEMORY_READ.as_raw() | Access::MEMORY_WRITE.as_raw()),
        layout,
    }
}

/// Forgets a buffer's last use: the host finished with it (after the fence of the
/// submission that used it) before the next submission, which orders everything after it.
pub fn forget(buffer: &Buffer) {
    buffer.state.set(Tracked::NOTHING);
}

fn image_barrier(image: &Image, from: Use, to: Use) -> vk::ImageMemoryBarrier2<'static> {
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

fn buffer_barrier(buffer: &Buffer, from: Use, to: Use) -> vk::BufferMemoryBarrier2<'static> {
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

fn record(gpu: &Gpu, cmd: vk::CommandBuffer, images: &[vk::ImageMemoryBarrier2], buffers: &[vk::BufferMemoryBarrier2]) {
    if images.is_empty() && buffers.is_empty() {
        return;
    }
    let info = vk::DependencyInfo::default().image_memory_barriers(images).buffer_memory_barriers(buffers);
    unsafe { gpu.vk13.cmd_pipeline_barrier2(cmd, &info) };
}

/// A readable name for a use, for frame listings: "COMPUTE_SHADER SHADER_STORAGE_READ GENERAL".
pub fn describe(u: &Use) -> String {
    let flags = |text: String| if text.is_empty() { "NONE".to_string() } else { text.replace(" | ", "|") };
    format!("{} / {} / {:?}", flags(format!("{:?}", u.stage)), flags(format!("{:?}", u.access)), u.layout)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_after_reads_need_no_barrier_and_accumulate() {
        assert_eq!(needs(COMPUTE_READ, FRAGMENT_READ), None);
        let both = merged(COMPUTE_READ, FRAGMENT_READ);
        assert_eq!(both.stage, Stage::COMPUTE_SHADER | Stage::FRAGMENT_SHADER);
        // A write after both reads waits for both.
        assert_eq!(needs(both, COMPUTE_WRITE), Some(both));
        assert!(covers(&both, &SHADER_READ) && !covers(&both, &COMPUTE_WRITE));
    }

    #[test]
    fn writes_layouts_and_fresh_resources() {
        assert_eq!(needs(COMPUTE_WRITE, COMPUTE_READ), Some(COMPUTE_WRITE), "read after write");
        assert_eq!(needs(COMPUTE_WRITE, COMPUTE_WRITE), Some(COMPUTE_WRITE), "write after write");
        assert_eq!(needs(SHADER_READ, TRANSFER_READ), Some(SHADER_READ), "layout change");
        let fresh = Use { layout: Layout::GENERAL, ..Use::NOTHING };
        assert_eq!(needs(fresh, COMPUTE_WRITE), None, "first use after a discard");
        assert_eq!(needs(fresh, FRAGMENT_READ), None);
    }

    /// The uses in order, each with whether the tracker records a barrier before it.
    fn barriers(start: Tracked, uses: &[Use]) -> Vec<bool> {
        let mut state = start;
        uses.iter()
            .map(|&next| {
                let (barrier, after) = step(state, next);
                state = after;
                barrier.is_some()
            })
            .collect()
    }

    #[test]
    fn a_write_made_visible_to_one_stage_gets_a_barrier_for_a_read_in_another() {
        // Written by a compute shader, read by the next one (the barrier makes the write
        // visible to compute shaders only), then by a fragment shader: that read needs a
        // barrier of its own (synchronization validation: READ_AFTER_WRITE), and once it
        // has had one, reads in either stage need none.
        let written = Tracked::used(COMPUTE_WRITE);
        let uses = [COMPUTE_READ, FRAGMENT_READ, COMPUTE_READ, FRAGMENT_READ];
        assert_eq!(barriers(written, &uses), [true, true, false, false]);
        // Made visible to both stages at once: neither read needs another.
        assert_eq!(barriers(written, &[SHADER_READ, FRAGMENT_READ, COMPUTE_READ]), [true, false, false]);
        // A write after the reads still waits for all of them.
        assert_eq!(barriers(written, &[COMPUTE_READ, FRAGMENT_READ, COMPUTE_WRITE]), [true, true, true]);
    }
}
