//! The one error type of the library. `Usage` errors are the caller's (exit code 2 in the
//! CLI); everything else is an environment, input or device failure (exit code 1).

use ash::vk;
use std::path::PathBuf;

/// The library's result.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
/// Every error gbshade reports.
pub enum Error {
    /// A parameter or argument outside what is allowed; the message names what is allowed.
    #[error("{0}")]
    Usage(String),
    /// No Vulkan loader or driver could be used.
    #[error("no usable Vulkan driver: {0}\n  (on Debian, the software driver lavapipe comes with: apt-get install mesa-vulkan-drivers libvulkan1)")]
    NoDriver(String),
    /// A device exists but lacks what gbshade needs, or the requested one is not there.
    #[error("{0}")]
    Device(String),
    /// A Vulkan call failed.
    #[error("Vulkan: {call} failed: {result}")]
    Vulkan {
        /// The Vulkan function.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },
    /// GPU memory could not be allocated.
    #[error("GPU memory: {0}")]
    Memory(String),
    /// The GPU did not signal a fence in time: a hang or a lost device.
    #[error("the GPU did not finish {what} within {seconds} s (hung or lost device)")]
    Timeout {
        /// What was being waited for.
        what: &'static str,
        /// The timeout.
        seconds: u64,
    },
    /// A model file could not be read or is not valid.
    #[error("model {path}: {message}")]
    Model {
        /// The model as given (path or builtin:NAME).
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        #[source]
        /// What went wrong.
        source: std::io::Error,
    },
    /// An output could not be encoded.
    #[error("{0}")]
    Output(String),
    /// Images differ beyond their bounds (`gbshade diff --max-mean/--max-p99`), or `gbshade
    /// check` found a regression or a missing reference: exit code 3 in the CLI.
    #[error("{0}")]
    Differs(String),
}

impl Error {
    /// A usage error.
    pub fn usage(message: impl Into<String>) -> Self {
        Error::Usage(message.into())
    }

    /// A model error.
    pub fn model(path: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Model { path: path.into(), message: message.into() }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }

    /// True for errors the caller made (the CLI exits with 2 for these).
    pub fn is_usage(&self) -> bool {
        matches!(self, Error::Usage(_))
    }

    /// True when images differ beyond their bounds (the CLI exits with 3 for these).
    pub fn is_difference(&self) -> bool {
        matches!(self, Error::Differs(_))
    }
}

/// Attaches the name of the Vulkan call to a `vk::Result`.
pub trait VkResultExt<T> {
    /// Names the failed call.
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| match result {
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY | vk::Result::ERROR_OUT_OF_HOST_MEMORY => {
                Error::Memory(format!("{call} failed: {result}"))
            }
            _ => Error::Vulkan { call, result },
        })
    }
}

/// Writes `text` to standard error as `eprint!` does, but a closed or broken standard error
/// (`2>&-`, a pipe whose reader has gone) is ignored where `eprint!` would panic: progress
/// lines, notes and warnings never end a run.
pub fn eprint_text(text: &str) {
    use std::io::Write;
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// `eprint_text` of `line` and a newline (`eprintln!` that cannot panic).
pub fn eprint_line(line: &str) {
    eprint_text(&format!("{line}\n"));
}
