//! The Vulkan backend: everything that talks to ash, in small modules with one job each.

pub mod access;
pub mod api;
pub mod calibration;
pub mod capture;
pub mod commands;
pub mod context;
pub mod descriptors;
pub mod graph;
pub mod labels;
pub mod memory;
pub mod object;
pub mod pipeline;
pub mod recorder;
pub mod reflect;
pub mod shaders;
pub mod swapchain;
pub mod sync;
pub mod timing;
pub mod trace;
pub mod upload;

pub use calibration::Calibration;
pub use commands::Commands;
pub use context::{list_devices, DeviceInfo, Gpu, GpuOptions, ValidationLog};
pub use memory::{Buffer, Image, MemoryLocation};
pub use object::Owned;
pub use timing::{GpuTimer, PassCounters, Stats, TimingReport};
