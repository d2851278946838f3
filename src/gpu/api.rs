//! The Vulkan 1.3 features gbshade uses, from the core of a 1.3 device or from the
//! extensions that carry them on a 1.2 one (RenderDoc 1.24's layer reports Vulkan 1.2 on
//! lavapipe): synchronization2 (the barriers, the timestamps, the submit), dynamic
//! rendering (the viewer's panel) and maintenance4. Which path a device takes is chosen
//! once, at device creation; the frame calls the few entry points through `Vulkan13`, so
//! there is one recording code for both.

use ash::vk;
use std::ffi::CStr;

/// The extensions a Vulkan 1.2 device needs in place of the 1.3 core.
pub const EXTENSIONS_1_2: [&CStr; 3] =
    [ash::khr::synchronization2::NAME, ash::khr::dynamic_rendering::NAME, ash::khr::maintenance4::NAME];

/// Where a device's 1.3 features come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum ApiPath {
    /// Vulkan 1.3's core.
    Core13,
    /// Vulkan 1.2 with the extensions of `EXTENSIONS_1_2`.
    Extensions12,
}

impl ApiPath {
    /// What `--timings`, `gbshade devices` and frame.json say of it.
    pub fn describe(self) -> String {
        match self {
            ApiPath::Core13 => "Vulkan 1.3".into(),
            ApiPath::Extensions12 => format!(
                "Vulkan 1.2 with {}",
                EXTENSIONS_1_2.iter().map(|e| e.to_string_lossy()).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// The path a device can take, or what it lacks. `api_version` is what the device reports,
/// `ceiling` the instance's version (an application that asks for 1.2 gets 1.2 of a 1.3
/// device), `extensions` the device's extensions.
pub fn choose_path(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    api_version: u32,
    ceiling: u32,
    extensions: &[&CStr],
) -> Result<ApiPath, String> {
    let version = api_version.min(ceiling);
    let version_name = format!("{}.{}", vk::api_version_major(version), vk::api_version_minor(version));
    if version >= vk::API_VERSION_1_3 {
        let mut v13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut features = vk::PhysicalDeviceFeatures2::default().push_next(&mut v13);
        unsafe { instance.get_physical_device_features2(physical, &mut features) };
        let lacking = [
            ("synchronization2", v13.synchronization2),
            ("dynamicRendering", v13.dynamic_rendering),
            ("maintenance4", v13.maintenance4),
        ];
        return match lacking.iter().filter(|(_, on)| *on == vk::FALSE).map(|(n, _)| *n).collect::<Vec<_>>() {
            missing if missing.is_empty() => Ok(ApiPath::Core13),
            missing => Err(format!("Vulkan 1.3 without the {} feature(s)", missing.join(", "))),
        };
    }
    if version < vk::API_VERSION_1_2 {
        return Err(format!(
            "supports Vulkan {version_name} but gbshade needs 1.3, or 1.2 with {}",
            list(&EXTENSIONS_1_2)
        ));
    }
    let absent: Vec<&CStr> = EXTENSIONS_1_2.iter().copied().filter(|e| !extensions.contains(e)).collect();
    if !absent.is_empty() {
        return Err(format!(
            "supports Vulkan {version_name} but lacks {} (gbshade needs 1.3, or 1.2 with {})",
            list(&absent),
            list(&EXTENSIONS_1_2)
        ));
    }
    let mut sync2 = vk::PhysicalDeviceSynchronization2Features::default();
    let mut rendering = vk::PhysicalDeviceDynamicRenderingFeatures::default();
    let mut maintenance4 = vk::PhysicalDeviceMaintenance4Features::default();
    let mut features = vk::PhysicalDeviceFeatures2::default()
        .push_next(&mut sync2)
        .push_next(&mut rendering)
        .push_next(&mut maintenance4);
    unsafe { instance.get_physical_device_features2(physical, &mut features) };
    let lacking = [
        ("synchronization2", sync2.synchronization2),
        ("dynamicRendering", rendering.dynamic_rendering),
        ("maintenance4", maintenance4.maintenance4),
    ];
    match lacking.iter().filter(|(_, on)| *on == vk::FALSE).map(|(n, _)| *n).collect::<Vec<_>>() {
        missing if missing.is_empty() => Ok(ApiPath::Extensions12),
        missing => Err(format!("Vulkan {version_name}: its extensions lack the {} feature(s)", missing.join(", "))),
    }
}

fn list(names: &[&CStr]) -> String {
    names.iter().map(|e| e.to_string_lossy()).collect::<Vec<_>>().join(", ")
}

/// The feature structs to chain into vkCreateDevice for a path.
#[derive(Default)]
pub struct EnabledFeatures {
    v13: vk::PhysicalDeviceVulkan13Features<'static>,
    sync2: vk::PhysicalDeviceSynchronization2Features<'static>,
    rendering: vk::PhysicalDeviceDynamicRenderingFeatures<'static>,
    maintenance4: vk::PhysicalDeviceMaintenance4Features<'static>,
}

impl EnabledFeatures {
    /// Chains the path's features into `info` and adds its extensions to `extensions`.
    pub fn chain<'a>(
        &'a mut self,
        path: ApiPath,
        info: vk::DeviceCreateInfo<'a>,
        extensions: &mut Vec<*const std::ffi::c_char>,
    ) -> vk::DeviceCreateInfo<'a> {
        match path {
            ApiPath::Core13 => {
                self.v13 = self.v13.synchronization2(true).maintenance4(true).dynamic_rendering(true);
                info.push_next(&mut self.v13)
            }
            ApiPath::Extensions12 => {
                extensions.extend(EXTENSIONS_1_2.iter().map(|e| e.as_ptr()));
                self.sync2 = self.sync2.synchronization2(true);
                self.rendering = self.rendering.dynamic_rendering(true);
                self.maintenance4 = self.maintenance4.maintenance4(true);
                info.push_next(&mut self.sync2).push_next(&mut self.rendering).push_next(&mut self.maintenance4)
            }
        }
    }
}

/// The 1.3 entry points the frame calls, from the core or from the KHR extensions.
pub struct Vulkan13 {
    /// The path they came from.
    pub path: ApiPath,
    pipeline_barrier2: vk::PFN_vkCmdPipelineBarrier2,
    write_timestamp2: vk::PFN_vkCmdWriteTimestamp2,
    queue_submit2: vk::PFN_vkQueueSubmit2,
    begin_rendering: vk::PFN_vkCmdBeginRendering,
    end_rendering: vk::PFN_vkCmdEndRendering,
}

impl Vulkan13 {
    /// Loads the entry points of `path` for `device`.
    pub fn new(instance: &ash::Instance, device: &ash::Device, path: ApiPath) -> Vulkan13 {
        match path {
            ApiPath::Core13 => {
                let f = device.fp_v1_3();
                Vulkan13 {
                    path,
                    pipeline_barrier2: f.cmd_pipeline_barrier2,
                    write_timestamp2: f.cmd_write_timestamp2,
                    queue_submit2: f.queue_submit2,
                    begin_rendering: f.cmd_begin_rendering,
                    end_rendering: f.cmd_end_rendering,
                }
            }
            ApiPath::Extensions12 => {
                let sync2 = ash::khr::synchronization2::Device::new(instance, device);
                let rendering = ash::khr::dynamic_rendering::Device::new(instance, device);
                let (s, r) = (sync2.fp(), rendering.fp());
                Vulkan13 {
                    path,
                    pipeline_barrier2: s.cmd_pipeline_barrier2_khr,
                    write_timestamp2: s.cmd_write_timestamp2_khr,
                    queue_submit2: s.queue_submit2_khr,
                    begin_rendering: r.cmd_begin_rendering_khr,
                    end_rendering: r.cmd_end_rendering_khr,
                }
            }
        }
    }

    /// vkCmdPipelineBarrier2 (or its KHR form).
    ///
    /// # Safety
    /// As ash's `Device::cmd_pipeline_barrier2`.
    pub unsafe fn cmd_pipeline_barrier2(&self, cmd: vk::CommandBuffer, info: &vk::DependencyInfo<'_>) {
        (self.pipeline_barrier2)(cmd, info)
    }

    /// vkCmdWriteTimestamp2 (or its KHR form).
    ///
    /// # Safety
    /// As ash's `Device::cmd_write_timestamp2`.
    pub unsafe fn cmd_write_timestamp2(
        &self,
        cmd: vk::CommandBuffer,
        stage: vk::PipelineStageFlags2,
        pool: vk::QueryPool,
        query: u32,
    ) {
        (self.write_timestamp2)(cmd, stage, pool, query)
    }

    /// vkQueueSubmit2 (or its KHR form).
    ///
    /// # Safety
    /// As ash's `Device::queue_submit2`.
    pub unsafe fn queue_submit2(
        &self,
        queue: vk::Queue,
        submits: &[vk::SubmitInfo2<'_>],
        fence: vk::Fence,
    ) -> ash::prelude::VkResult<()> {
        (self.queue_submit2)(queue, submits.len() as u32, submits.as_ptr(), fence).result()
    }

    /// vkCmdBeginRendering (or its KHR form).
    ///
    /// # Safety
    /// As ash's `Device::cmd_begin_rendering`.
    pub unsafe fn cmd_begin_rendering(&self, cmd: vk::CommandBuffer, info: &vk::RenderingInfo<'_>) {
        (self.begin_rendering)(cmd, info)
    }

    /// vkCmdEndRendering (or its KHR form).
    ///
    /// # Safety
    /// As ash's `Device::cmd_end_rendering`.
    pub unsafe fn cmd_end_rendering(&self, cmd: vk::CommandBuffer) {
        (self.end_rendering)(cmd)
    }
}
