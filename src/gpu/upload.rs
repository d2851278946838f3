//! Device-local buffers filled from host data: one staging buffer, one copy per buffer, one
//! submission, and each buffer moved to its first use before the fence.

use super::commands::one_shot;
use super::sync::{self, Use};
use super::{Buffer, Gpu, MemoryLocation};
use crate::error::Result;
use ash::vk;
use std::sync::Arc;

/// One buffer to make: its name, contents, usage and the use it is read with afterwards.
pub struct Upload<'a> {
    /// The buffer's debug name.
    pub name: &'a str,
    /// The bytes to upload.
    pub bytes: &'a [u8],
    /// How the buffer is used.
    pub usage: vk::BufferUsageFlags,
    /// Its first use, for the barrier after the copy.
    pub first_use: Use,
}

/// Makes a device-local buffer per upload, holding its bytes.
pub fn device_local(gpu: &Arc<Gpu>, uploads: &[Upload]) -> Result<Vec<Buffer>> {
    let total: usize = uploads.iter().map(|u| u.bytes.len()).sum();
    let mut staging =
        Buffer::new(gpu, "staging", total as u64, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
    let mut offsets = Vec::with_capacity(uploads.len());
    let mut at = 0;
    for u in uploads {
        staging.mapped_mut()[at..at + u.bytes.len()].copy_from_slice(u.bytes);
        offsets.push(at as u64);
        at += u.bytes.len();
    }
    staging.flush()?;
    let buffers = uploads
        .iter()
        .map(|u| {
            let usage = u.usage | vk::BufferUsageFlags::TRANSFER_DST;
            Buffer::new(gpu, u.name, u.bytes.len() as u64, usage, MemoryLocation::GpuOnly)
        })
        .collect::<Result<Vec<_>>>()?;
    one_shot(gpu, "upload", "the upload", |cmd| {
        let moves: Vec<_> = buffers.iter().map(|b| (b, sync::TRANSFER_WRITE)).collect();
        sync::to(gpu, cmd, &[], &moves);
        for ((u, buffer), &offset) in uploads.iter().zip(&buffers).zip(&offsets) {
            let region = vk::BufferCopy { src_offset: offset, dst_offset: 0, size: u.bytes.len() as u64 };
            unsafe { gpu.device.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]) };
        }
        let firsts: Vec<_> = buffers.iter().zip(uploads).map(|(b, u)| (b, u.first_use)).collect();
        sync::to(gpu, cmd, &[], &firsts);
    })?;
    // The fence waited for the copies: later submissions need no barrier for them.
    for b in &buffers {
        sync::forget(b);
    }
    Ok(buffers)
}
