//! Buffers and images with their memory from gpu-allocator, freed on drop.

use super::access::Tracked;
use super::{Gpu, Owned};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
pub use gpu_allocator::MemoryLocation;
use std::cell::Cell;
use std::sync::Arc;

fn allocate(
    gpu: &Gpu,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation> {
    gpu.allocator
        .lock()
        .unwrap()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|e| Error::Memory(format!("cannot allocate {} bytes for {name}: {e}", requirements.size)))
}

/// Says which object a memory error was for.
fn named(error: Error, name: &str) -> Error {
    match error {
        Error::Memory(message) => Error::Memory(format!("{name}: {message}")),
        other => other,
    }
}

/// A buffer and its memory, freed on drop.
pub struct Buffer {
    gpu: Arc<Gpu>,
    /// The Vulkan handle.
    pub raw: vk::Buffer,
    /// Its size in bytes.
    pub size: vk::DeviceSize,
    /// Its debug name.
    pub name: String,
    /// How the buffer was last used in recorded commands (gpu/sync.rs).
    pub state: Cell<Tracked>,
    allocation: Option<Allocation>,
}

impl Buffer {
    /// A buffer of `size` bytes for `usage`, in `location`.
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        size: vk::DeviceSize,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        let info =
            vk::BufferCreateInfo::default().size(size.max(4)).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        let raw = unsafe { gpu.device.create_buffer(&info, None) }.vk("vkCreateBuffer").map_err(|e| named(e, name))?;
        // Owned by `buffer` from here, so an allocation failure still destroys it.
        let mut buffer = Buffer {
            gpu: gpu.clone(),
            raw,
            size,
            name: name.into(),
            state: Cell::new(Tracked::NOTHING),
            allocation: None,
        };
        gpu.set_name(raw, name);
        let requirements = unsafe { gpu.device.get_buffer_memory_requirements(raw) };
        let allocation = allocate(gpu, name, requirements, location, true)?;
        unsafe { gpu.device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) }
            .vk("vkBindBufferMemory")?;
        buffer.allocation = Some(allocation);
        Ok(buffer)
    }

    /// The mapped bytes of a host-visible buffer.
    pub fn mapped(&self) -> &[u8] {
        let slice = self.allocation.as_ref().and_then(|a| a.mapped_slice()).expect("buffer is not host visible");
        &slice[..self.size as usize]
    }

    /// The mapped bytes, for writing (host-visible buffers).
    pub fn mapped_mut(&mut self) -> &mut [u8] {
        let size = self.size as usize;
        let slice = self.allocation.as_mut().and_then(|a| a.mapped_slice_mut()).expect("buffer is not host visible");
        &mut slice[..size]
    }

    /// Makes host writes visible to the device on memory that is not host-coherent.
    pub fn flush(&self) -> Result<()> {
        self.invalidate_or_flush(true)
    }

    /// Makes device writes visible to the host on memory that is not host-coherent.
    pub fn invalidate(&self) -> Result<()> {
        self.invalidate_or_flush(false)
    }

    fn invalidate_or_flush(&self, flush: bool) -> Result<()> {
        let Some(allocation) = &self.allocation else {
            return Ok(());
        };
        let coherent = allocation.memory_properties().contains(vk::MemoryPropertyFlags::HOST_COHERENT);
        if coherent {
            return Ok(());
        }
        let range =
            [vk::MappedMemoryRange::default().memory(unsafe { allocation.memory() }).offset(0).size(vk::WHOLE_SIZE)];
        // gpu-allocator maps whole blocks, so flushing the block is valid and simple.
        unsafe {
            if flush {
                self.gpu.device.flush_mapped_memory_ranges(&range).vk("vkFlushMappedMemoryRanges")
            } else {
                self.gpu.device.invalidate_mapped_memory_ranges(&range).vk("vkInvalidateMappedMemoryRanges")
            }
        }
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_buffer(self.raw, None) };
        if let Some(allocation) = self.allocation.take() {
            let _ = self.gpu.allocator.lock().unwrap().free(allocation);
        }
    }
}

/// A 2D image with one mip level and one view of the whole of it.
pub struct Image {
    gpu: Arc<Gpu>,
    /// The Vulkan handle.
    pub raw: vk::Image,
    /// The view of the whole image.
    pub view: vk::ImageView,
    _view: Option<Owned<vk::ImageView>>,
    /// Its format.
    pub format: vk::Format,
    /// Its size.
    pub extent: vk::Extent2D,
    /// Colour or depth.
    pub aspect: vk::ImageAspectFlags,
    /// Its debug name.
    pub name: String,
    /// How the image was last used in recorded commands, layout included (gpu/sync.rs).
    pub state: Cell<Tracked>,
    allocation: Option<Allocation>,
    /// Created here (destroyed on drop), not borrowed.
    owned: bool,
}

impl Image {
    /// A device-local 2D image with a view.
    pub fn new_2d(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = unsafe { gpu.device.create_image(&info, None) }.vk("vkCreateImage").map_err(|e| named(e, name))?;
        let mut image = Image {
            gpu: gpu.clone(),
            raw,
            view: vk::ImageView::null(),
            _view: None,
            format,
            extent,
            aspect,
            name: name.into(),
            state: Cell::new(Tracked::NOTHING),
            allocation: None,
            owned: true,
        };
        gpu.set_name(raw, name);
        let requirements = unsafe { gpu.device.get_image_memory_requirements(raw) };
        let allocation = allocate(gpu, name, requirements, MemoryLocation::GpuOnly, false)?;
        unsafe { gpu.device.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
            .vk("vkBindImageMemory")?;
        image.allocation = Some(allocation);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(Self::range(aspect));
        let view = unsafe { gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        image.view = view;
        image._view = Some(Owned::new(gpu, view, &format!("{name}.view")));
        Ok(image)
    }

    /// An image someone else owns (a swapchain's): tracked like ours (its `state`), named,
    /// with no view, and not destroyed on drop.
    pub fn borrowed(gpu: &Arc<Gpu>, raw: vk::Image, format: vk::Format, extent: vk::Extent2D, name: &str) -> Image {
        gpu.set_name(raw, name);
        Image {
            gpu: gpu.clone(),
            raw,
            view: vk::ImageView::null(),
            _view: None,
            format,
            extent,
            aspect: vk::ImageAspectFlags::COLOR,
            name: name.into(),
            state: Cell::new(Tracked::NOTHING),
            allocation: None,
            owned: false,
        }
    }

    /// Gives a borrowed image a view of the whole of it (ours: destroyed with this
    /// `Image`), to draw into it (a swapchain image under the viewer's panel).
    pub fn with_view(mut self) -> Result<Image> {
        let view_info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(self.format)
            .subresource_range(Self::range(self.aspect));
        let view = unsafe { self.gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        self.view = view;
        self._view = Some(Owned::new(&self.gpu, view, &format!("{}.view", self.name)));
        Ok(self)
    }

    /// The whole of one mip level and layer.
    pub fn range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        self._view = None;
        // A borrowed image (Image::borrowed) is its owner's to destroy.
        if self.owned {
            unsafe { self.gpu.device.destroy_image(self.raw, None) };
        }
        if let Some(allocation) = self.allocation.take() {
            let _ = self.gpu.allocator.lock().unwrap().free(allocation);
        }
    }
}
