//! `--capture FILE.rdc`: one frame captured through RenderDoc's in-app API (the
//! `renderdoc` crate, API 1.4.1), when gbshade runs under RenderDoc (`renderdoccmd capture`
//! or qrenderdoc's Launch Application). The API is found only in a process RenderDoc has
//! already loaded itself into; elsewhere `FrameCapture::new` says so.

use super::Gpu;
use crate::error::{Error, Result};
use renderdoc::{RenderDoc, V141};
use std::ffi::c_void;
use std::path::{Path, PathBuf};

/// RenderDoc's API, and the file the one frame goes to.
pub struct FrameCapture {
    api: RenderDoc<V141>,
    file: PathBuf,
}

impl FrameCapture {
    /// The API, when gbshade runs under RenderDoc; an error that says how to run it there
    /// otherwise. Captures will be written where `file` names.
    pub fn new(file: &Path) -> Result<FrameCapture> {
        let mut api = RenderDoc::<V141>::new().map_err(|e| {
            Error::usage(format!(
                "--capture {} needs gbshade to run under RenderDoc ({e}: its library is not loaded in this process); run `renderdoccmd capture gbshade render --capture {}` with the same options, or launch it from qrenderdoc",
                file.display(),
                file.display()
            ))
        })?;
        // RenderDoc names a capture TEMPLATE_frameN.rdc; `record` moves it to `file`.
        let template = file.with_extension("");
        api.set_capture_file_path_template(template);
        Ok(FrameCapture { api, file: file.to_path_buf() })
    }

    /// Runs `frame` between RenderDoc's start and end of a frame capture on `gpu`'s
    /// instance, and moves the capture to the file asked for. Returns the frame's result
    /// and the capture's path.
    pub fn record<R>(&mut self, gpu: &Gpu, frame: impl FnOnce() -> Result<R>) -> Result<(R, PathBuf)> {
        // RENDERDOC_DEVICEPOINTER_FROM_VKINSTANCE: the dispatch table pointer the instance
        // handle points to. No window: the frame is headless.
        let handle = ash::vk::Handle::as_raw(gpu.instance.handle()) as *const *const c_void;
        // SAFETY: a valid VkInstance is a pointer to its dispatchable object, whose first
        // word is the loader's dispatch table.
        let device = unsafe { *handle };
        let before = self.api.get_num_captures();
        self.api.start_frame_capture(device, std::ptr::null());
        let result = frame();
        self.api.end_frame_capture(device, std::ptr::null());
        let result = result?;
        let count = self.api.get_num_captures();
        if count != before + 1 {
            return Err(Error::Output(format!(
                "RenderDoc made {} captures of the frame instead of one (its log: renderdoccmd's output, or /tmp/RenderDoc/)",
                count - before
            )));
        }
        let (written, _) = self
            .api
            .get_capture(count - 1)
            .ok_or_else(|| Error::Output("RenderDoc does not say where it wrote the capture".into()))?;
        if written != self.file {
            std::fs::rename(&written, &self.file).map_err(|e| {
                Error::Output(format!(
                    "cannot move RenderDoc's capture {} to {}: {e}",
                    written.display(),
                    self.file.display()
                ))
            })?;
        }
        Ok((result, self.file.clone()))
    }
}
