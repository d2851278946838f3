//! Records a frame: the barriers (through gpu/sync.rs), each pass inside its timing scope
//! and debug label, and a listing of what was recorded, pass by pass, with the images it
//! read and wrote and the barriers before it (`gbshade render --print-frame`). The listing
//! is made by the same calls that record the commands, so it cannot drift from them.

use super::sync::{self, Transition, Use};
use super::{Buffer, Gpu, GpuTimer, Image};
use crate::error::{Error, Result};
use ash::vk;
use std::fmt;

/// Whether a pass reads or writes an image it binds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// The pass reads it.
    Read,
    /// The pass writes it.
    Write,
}

/// One named binding of a pass: the GLSL variable it is bound to and what the pass does
/// with it. A pass declares its slots once; the shader's reflection is checked against
/// them at start-up and the images bound to them at every dispatch.
#[derive(Clone, Copy, Debug)]
pub struct Slot {
    /// The GLSL variable.
    pub name: &'static str,
    /// Read or write.
    pub access: Access,
    /// One float channel (r32f) instead of four (rgba32f).
    pub scalar: bool,
}

impl Slot {
    /// An RGBA32F image the pass reads.
    pub const fn read(name: &'static str) -> Slot {
        Slot { name, access: Access::Read, scalar: false }
    }
    /// An RGBA32F image the pass writes.
    pub const fn write(name: &'static str) -> Slot {
        Slot { name, access: Access::Write, scalar: false }
    }
    /// An R32F image the pass reads.
    pub const fn read_scalar(name: &'static str) -> Slot {
        Slot { name, access: Access::Read, scalar: true }
    }
    /// An R32F image the pass writes.
    pub const fn write_scalar(name: &'static str) -> Slot {
        Slot { name, access: Access::Write, scalar: true }
    }
}

/// One step of a recorded frame.
#[derive(Clone, Debug)]
pub struct ListedPass {
    /// The step's name (the timing scope's).
    pub name: String,
    /// "render pass", "compute", "copy", "barrier".
    pub kind: &'static str,
    /// Whether the step has a timing scope of its own.
    pub timed: bool,
    /// A step of the viewer's after the frame (the present, the panel), timed apart.
    pub viewer: bool,
    /// (slot, image) pairs.
    pub reads: Vec<(String, String)>,
    /// (slot, image) pairs written.
    pub writes: Vec<(String, String)>,
    /// The barriers recorded since the previous step.
    pub barriers: Vec<Transition>,
}

/// One render target of a recorded frame, as `--print-frame` lists it.
#[derive(Clone, Debug)]
pub struct ListedTarget {
    /// The target's name.
    pub name: String,
    /// Its format (Vulkan's name).
    pub format: String,
    /// Its image's bytes.
    pub image_bytes: u64,
    /// Its host-visible readback buffer's bytes (0: not read back).
    pub readback_bytes: u64,
    /// Bytes a pixel of the image and its readback buffer; 0 for an unused target's
    /// 1 x 1 stand-in.
    pub bytes_per_pixel: u64,
}

/// The frame as it was recorded.
#[derive(Clone, Debug, Default)]
pub struct FrameListing {
    /// The steps in order.
    pub steps: Vec<ListedPass>,
    /// The targets it rendered into (empty for a recording of one pass alone).
    pub targets: Vec<ListedTarget>,
}

impl FrameListing {
    /// Sets the targets the frame rendered into, and drops from each step's writes the
    /// targets the frame does not use (their 1 x 1 stand-ins, bound to a slot the pass
    /// writes only for the read-back or a view this frame does not have): a step lists
    /// what it really writes.
    pub fn set_targets(&mut self, targets: Vec<ListedTarget>) {
        let unused: Vec<&str> = targets.iter().filter(|t| t.bytes_per_pixel == 0).map(|t| t.name.as_str()).collect();
        for step in &mut self.steps {
            step.writes.retain(|(_, image)| !unused.contains(&image.as_str()));
        }
        self.targets = targets;
    }
}

impl fmt::Display for FrameListing {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let mut number = 0;
        let mut opened = false;
        for step in &self.steps {
            // The barriers before the first pass make each target ready for its first use.
            if number == 0 && !opened && !step.barriers.is_empty() {
                writeln!(f, "   -- before pass 1: each target from its undefined contents to its first use")?;
                opened = true;
            }
            for b in &step.barriers {
                writeln!(
                    f,
                    "      barrier  {:<14} {}  ->  {}",
                    b.resource,
                    sync::describe(&b.from),
                    sync::describe(&b.to)
                )?;
            }
            if step.kind == "barrier" {
                continue;
            }
            let label = if step.timed {
                number += 1;
                format!("{number:>3}.")
            } else {
                "   -".into()
            };
            let list = |v: &[(String, String)]| {
                if v.is_empty() {
                    "-".to_string()
                } else {
                    v.iter()
                        .map(|(slot, image)| if slot == image { image.clone() } else { format!("{image} (as {slot})") })
                        .collect::<Vec<_>>()
                        .join(", ")
                }
            };
            writeln!(
                f,
                "{label} {:<15} {:<12} reads {}; writes {}",
                step.name,
                step.kind,
                list(&step.reads),
                list(&step.writes)
            )?;
        }
        if !self.targets.is_empty() {
            let per_pixel: u64 = self.targets.iter().map(|t| t.bytes_per_pixel).sum();
            let total: u64 = self.targets.iter().map(|t| t.image_bytes + t.readback_bytes).sum();
            writeln!(f, "targets: {per_pixel} bytes a pixel, {total} bytes in all")?;
            for t in &self.targets {
                let what = match (t.bytes_per_pixel, t.readback_bytes) {
                    (0, _) => "unused (1 x 1)".to_string(),
                    (_, 0) => String::new(),
                    (_, r) => format!("+ readback {r}"),
                };
                let line = format!(
                    "      {:<14} {:<20} {:>2} B/px {:>10} bytes {what}",
                    t.name, t.format, t.bytes_per_pixel, t.image_bytes
                );
                writeln!(f, "{}", line.trim_end())?;
            }
        }
        Ok(())
    }
}

/// A frame being recorded into one command buffer.
pub struct Recorder<'a> {
    /// The device.
    pub gpu: &'a Gpu,
    /// The command buffer being recorded.
    pub cmd: vk::CommandBuffer,
    timer: &'a mut GpuTimer,
    pending: Vec<Transition>,
    listing: FrameListing,
    /// Isolating one pass (`Recorder::isolating`): only it is recorded and timed.
    only: Option<&'static str>,
}

impl<'a> Recorder<'a> {
    /// Starts recording into `cmd`, timed by `timer`.
    pub fn new(gpu: &'a Gpu, cmd: vk::CommandBuffer, timer: &'a mut GpuTimer) -> Recorder<'a> {
        timer.reset(cmd);
        Recorder { gpu, cmd, timer, pending: Vec::new(), listing: FrameListing::default(), only: None }
    }

    /// A recorder that records the frame's barriers but of its passes only `pass`, after an
    /// empty marker scope (a pass is timed from the previous scope's end, gpu/timing.rs), and
    /// no untimed steps: the pass alone, on the inputs an earlier full frame left. The
    /// targets keep their contents (`discard` keeps them instead) and end in the layouts
    /// they started in (`restore`), so the command buffer can be submitted repeatedly.
    pub fn isolating(
        gpu: &'a Gpu,
        cmd: vk::CommandBuffer,
        timer: &'a mut GpuTimer,
        pass: &'static str,
    ) -> Recorder<'a> {
        let mut rec = Recorder::new(gpu, cmd, timer);
        rec.only = Some(pass);
        rec
    }

    /// Discards the images' contents and puts each in the layout of its first use
    /// (sync::discard). Isolating a pass, keeps them instead (sync::keep).
    pub fn discard(&mut self, images: &[(&Image, Use)]) {
        let log = match self.only {
            None => sync::discard(self.gpu, self.cmd, images),
            Some(_) => sync::keep(self.gpu, self.cmd, images),
        };
        self.pending.extend(log);
    }

    /// Isolating a pass: puts every image back in the layout it started the recording in
    /// (`starts` is what `discard` was given). Otherwise nothing.
    pub fn restore(&mut self, images: &[(&Image, vk::ImageLayout)]) {
        if self.only.is_some() {
            let back: Vec<(&Image, Use)> =
                images.iter().map(|&(image, layout)| (image, sync::anything(layout))).collect();
            self.to(&back);
        }
    }

    /// Moves images (and buffers) to their next use (sync::to).
    pub fn to(&mut self, images: &[(&Image, Use)]) {
        let log = sync::to(self.gpu, self.cmd, images, &[]);
        self.pending.extend(log);
    }

    /// Records the barriers that bring `buffers` to their uses.
    pub fn buffers_to(&mut self, buffers: &[(&Buffer, Use)]) {
        let log = sync::to(self.gpu, self.cmd, &[], buffers);
        self.pending.extend(log);
    }

    /// Records a timed, labelled pass. `bound` pairs each declared slot with its image and
    /// the use the pass makes of it; every image must already be in a state that covers
    /// that use, or the frame is missing a barrier, which is an error here rather than a
    /// race on the GPU. None when an isolating recorder leaves the pass out.
    pub fn pass<R>(
        &mut self,
        name: &'static str,
        kind: &'static str,
        bound: &[(Slot, &Image, Use)],
        record: impl FnOnce(vk::CommandBuffer) -> R,
    ) -> Result<Option<R>> {
        self.pass_of(name, kind, false, bound, record)
    }

    /// Records a step of the viewer's after the frame (the present), timed in a scope of
    /// its own that the frame's time does not count (GpuTimer::viewer_scope) and listed
    /// like a pass.
    pub fn viewer_pass<R>(
        &mut self,
        name: &'static str,
        kind: &'static str,
        bound: &[(Slot, &Image, Use)],
        record: impl FnOnce(vk::CommandBuffer) -> R,
    ) -> Result<Option<R>> {
        self.pass_of(name, kind, true, bound, record)
    }

    fn pass_of<R>(
        &mut self,
        name: &'static str,
        kind: &'static str,
        viewer: bool,
        bound: &[(Slot, &Image, Use)],
        record: impl FnOnce(vk::CommandBuffer) -> R,
    ) -> Result<Option<R>> {
        for (slot, image, expected) in bound {
            if !image.state.get().covers(expected) {
                return Err(Error::Device(format!(
                    "frame.rs: {name} {} slot {} but image {} was last moved to {} (a barrier is missing)",
                    if slot.access == Access::Read { "reads" } else { "writes" },
                    slot.name,
                    image.name,
                    sync::describe(&image.state.get().last)
                )));
            }
        }
        let cmd = self.cmd;
        match self.only {
            Some(only) if only != name => return Ok(None),
            Some(_) => self.timer.scope(cmd, "start", || ()),
            None => {}
        }
        self.list(name, kind, true, viewer, bound);
        Ok(Some(match viewer {
            false => self.timer.scope(cmd, name, || record(cmd)),
            true => self.timer.viewer_scope(cmd, name, || record(cmd)),
        }))
    }

    /// Records an untimed step (the readback copies) in a debug region of its name, and lists it.
    pub fn untimed<R>(
        &mut self,
        name: &'static str,
        kind: &'static str,
        bound: &[(Slot, &Image, Use)],
        record: impl FnOnce(vk::CommandBuffer) -> R,
    ) -> Option<R> {
        if self.only.is_some() {
            return None;
        }
        self.list(name, kind, false, false, bound);
        let cmd = self.cmd;
        Some(super::labels::region(self.gpu, cmd, name, || record(cmd)))
    }

    fn list(&mut self, name: &str, kind: &'static str, timed: bool, viewer: bool, bound: &[(Slot, &Image, Use)]) {
        let pick = |access| {
            bound
                .iter()
                .filter(|(slot, ..)| slot.access == access)
                .map(|(slot, image, _)| (slot.name.to_string(), image.name.clone()))
                .collect()
        };
        self.listing.steps.push(ListedPass {
            name: name.to_string(),
            kind,
            timed,
            viewer,
            reads: pick(Access::Read),
            writes: pick(Access::Write),
            barriers: std::mem::take(&mut self.pending),
        });
    }

    /// The listing, with any barriers recorded after the last step.
    pub fn finish(mut self) -> FrameListing {
        if !self.pending.is_empty() {
            let barriers = std::mem::take(&mut self.pending);
            self.listing.steps.push(ListedPass {
                name: "end of frame".into(),
                kind: "barrier",
                timed: false,
                viewer: false,
                reads: vec![],
                writes: vec![],
                barriers,
            });
        }
        self.listing
    }
}
