//! The Vulkan context: instance, validation messenger, physical device choice, logical
//! device with one graphics+compute queue, and the gpu-allocator instance.
//!
//! Every other GPU object holds an `Arc<Gpu>`, so the device (and the allocator, which is
//! dropped just before it) outlives everything created from it.

use super::api::{self, ApiPath, EnabledFeatures, Vulkan13};
use crate::error::{Error, Result, VkResultExt};
use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to open the GPU.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Pick the first device whose name contains this (case-insensitive).
    pub device: Option<String>,
    /// Enable the Khronos validation layer with synchronization validation.
    ///
    /// One validated GPU per process at a time: the layer Debian 12 ships (1.3.239) looks
    /// its per-instance and per-device state up in a map that creating or destroying an
    /// instance or device rewrites without a lock, so another thread's Vulkan call can read
    /// it half-written (KhronosGroup/Vulkan-ValidationLayers#4391). `cargo run --example
    /// validation_race` shows it: with validation the process dies in the layer (a call
    /// through a null pointer) within seconds, without it runs 60 s clean. The tests take
    /// turns (tests/common).
    pub validation: bool,
    /// Print each validation message to standard error as it arrives (they are collected
    /// either way: `Gpu::validation_messages`).
    pub print_validation: bool,
    /// The instance extensions a window's surface needs (`gbshade view`:
    /// ash_window::enumerate_required_extensions); empty for headless rendering, which then
    /// needs no display. When given, the device must also have VK_KHR_swapchain.
    pub window_extensions: Vec<&'static CStr>,
    /// Open the device as Vulkan 1.2 even where it has 1.3 (`GBSHADE_VULKAN_1_2=1`): the
    /// instance asks for 1.2, so the 1.3 features come from their extensions
    /// (gpu/api.rs), the path RenderDoc 1.24's layer takes on lavapipe, testable without it.
    pub vulkan_1_2: bool,
}

impl GpuOptions {
    /// Options from the environment: `GBSHADE_VALIDATION=1` turns validation on and
    /// `GBSHADE_QUIET_VALIDATION` (set to anything) stops its messages being printed as they
    /// arrive; `GBSHADE_VULKAN_1_2=1` opens the device as Vulkan 1.2 (`vulkan_1_2`).
    pub fn from_env(device: Option<String>) -> Self {
        let on = |name| std::env::var(name).map(|v| !v.is_empty() && v != "0").unwrap_or(false);
        let print_validation = std::env::var_os("GBSHADE_QUIET_VALIDATION").is_none();
        GpuOptions {
            device,
            validation: on("GBSHADE_VALIDATION"),
            print_validation,
            window_extensions: Vec::new(),
            vulkan_1_2: on("GBSHADE_VULKAN_1_2"),
        }
    }
}

/// A physical device as `gbshade devices` lists it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DeviceInfo {
    /// The device's name.
    pub name: String,
    /// Discrete, integrated, virtual, CPU or other.
    pub kind: String,
    /// The Vulkan version it supports.
    pub api_version: String,
    /// The driver's name and version.
    pub driver: String,
    /// Where its 1.3 features come from, when it is usable (gpu/api.rs: "Vulkan 1.3", or
    /// "Vulkan 1.2 with" the extensions).
    pub vulkan: Option<String>,
    /// Why gbshade cannot use it, if it cannot.
    pub unusable: Option<String>,
}

/// Validation-layer messages, collected for the whole life of the instance.
#[derive(Default, Debug)]
pub struct ValidationLog {
    messages: Mutex<Vec<String>>,
    /// Whether each message is printed to standard error as well.
    print: bool,
}

impl ValidationLog {
    /// Every message so far.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().unwrap().clone()
    }
}

/// What the rest of the code needs to know about the chosen device.
#[derive(Clone, Debug)]
pub struct DeviceProperties {
    /// The device's name.
    pub name: String,
    /// The driver's name and version.
    pub driver: String,
    /// Where the 1.3 features come from: the core or the extensions (gpu/api.rs).
    pub api_path: ApiPath,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period: f32,
    /// Bits of a timestamp that are valid.
    pub timestamp_valid_bits: u32,
    /// The largest image side the device allows.
    pub max_image_dimension_2d: u32,
    /// The most invocations in one workgroup.
    pub max_compute_work_group_invocations: u32,
    /// Whether the pipelineStatisticsQuery feature is on (enabled whenever the device has
    /// it): the timer's per-pass counters (`--stats`, gpu/timing.rs) need it.
    pub pipeline_statistics: bool,
}

/// The instance, device, queue and allocator, shared by everything.
pub struct Gpu {
    _entry: ash::Entry,
    /// The Vulkan instance.
    pub instance: ash::Instance,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Present when VK_EXT_debug_utils is: object names and command-buffer labels.
    pub debug: Option<ash::ext::debug_utils::Device>,
    /// VK_KHR_push_descriptor: images bound per dispatch.
    pub push_descriptor: ash::khr::push_descriptor::Device,
    /// The 1.3 entry points the frame calls (barriers, timestamps, submit, dynamic
    /// rendering), from the core or the extensions (gpu/api.rs): never `device`'s own.
    pub vk13: Vulkan13,
    /// The physical device chosen.
    pub physical_device: vk::PhysicalDevice,
    /// The logical device.
    pub device: ash::Device,
    /// The one queue: graphics, compute and transfer.
    pub queue: vk::Queue,
    /// The queue's family index.
    pub queue_family: u32,
    /// What the code needs to know of the device.
    pub properties: DeviceProperties,
    /// The memory allocator (dropped before the device). Shared: the viewer's panel
    /// renderer (egui-ash-renderer) allocates from it too, and is dropped before the `Gpu`.
    pub allocator: ManuallyDrop<Arc<Mutex<Allocator>>>,
    /// VK_KHR_surface and VK_KHR_swapchain, when a window was asked for (GpuOptions::window_extensions).
    pub presentation: Option<Presentation>,
    /// VK_KHR_calibrated_timestamps or VK_EXT_calibrated_timestamps, enabled when the device
    /// offers one with a DEVICE and a CLOCK_MONOTONIC(_RAW) domain: `Gpu::calibrate`
    /// (gpu/calibration.rs) puts the GPU's timestamps on the CPU's clock for the trace.
    pub calibrated_timestamps: Option<super::calibration::CalibratedTimestamps>,
    /// Also the messenger's user data: the Arc keeps the log where the pointer says until
    /// the messenger is destroyed in `drop`.
    validation: Option<Arc<ValidationLog>>,
}

/// The loaders a window's swapchain needs (gpu/swapchain.rs).
pub struct Presentation {
    /// VK_KHR_surface.
    pub surface: ash::khr::surface::Instance,
    /// VK_KHR_swapchain.
    pub swapchain: ash::khr::swapchain::Device,
}

unsafe extern "system" fn validation_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let log = &*(user as *const ValidationLog);
    let message = if data.is_null() || (*data).p_message.is_null() {
        String::from("(no message)")
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    let line = format!("[{severity:?}] {message}");
    if log.print {
        crate::error::eprint_line(&format!("gbshade: warning: validation: {line}"));
    }
    log.messages.lock().unwrap().push(line);
    vk::FALSE
}

fn load_entry() -> Result<ash::Entry> {
    unsafe { ash::Entry::load() }
        .map_err(|e| Error::NoDriver(format!("cannot load the Vulkan loader (libvulkan.so.1): {e}")))
}

fn create_instance(
    entry: &ash::Entry,
    validation: bool,
    debug_utils: bool,
    window: &[&'static CStr],
    api_version: u32,
) -> Result<ash::Instance> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"gbshade")
        .application_version(1)
        .engine_name(c"gbshade")
        .api_version(api_version);
    let layers = if validation { vec![VALIDATION_LAYER.as_ptr()] } else { vec![] };
    let mut extensions = if debug_utils { vec![ash::ext::debug_utils::NAME.as_ptr()] } else { vec![] };
    extensions.extend(window.iter().map(|e| e.as_ptr()));
    let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&extensions);
    if validation {
        info = info.push_next(&mut features);
    }
    unsafe { entry.create_instance(&info, None) }.map_err(|e| match e {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER => Error::NoDriver("no Vulkan driver (ICD) is installed".into()),
        vk::Result::ERROR_LAYER_NOT_PRESENT => Error::NoDriver(
            "validation was requested but VK_LAYER_KHRONOS_validation is not installed (apt-get install vulkan-validationlayers)".into(),
        ),
        vk::Result::ERROR_EXTENSION_NOT_PRESENT if !window.is_empty() => Error::Device(format!(
            "the Vulkan loader cannot make window surfaces (needs {}); gbshade render works without them",
            window.iter().map(|e| e.to_string_lossy()).collect::<Vec<_>>().join(", ")
        )),
        other => Error::Vulkan { call: "vkCreateInstance", result: other },
    })
}

fn has_instance_extension(entry: &ash::Entry, name: &CStr) -> bool {
    unsafe { entry.enumerate_instance_extension_properties(None) }
        .map(|exts| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name)))
        .unwrap_or(false)
}

fn has_layer(entry: &ash::Entry, name: &CStr) -> bool {
    unsafe { entry.enumerate_instance_layer_properties() }
        .map(|layers| layers.iter().any(|l| l.layer_name_as_c_str() == Ok(name)))
        .unwrap_or(false)
}

fn kind_name(kind: vk::PhysicalDeviceType) -> &'static str {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
        vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
        vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
        vk::PhysicalDeviceType::CPU => "CPU",
        _ => "other",
    }
}

/// Lower is preferred: a discrete GPU first, software rasterizers last.
fn kind_rank(kind: vk::PhysicalDeviceType) -> u32 {
    match kind {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 3,
        _ => 4,
    }
}

struct Candidate {
    physical: vk::PhysicalDevice,
    info: DeviceInfo,
    kind: vk::PhysicalDeviceType,
    queue_family: Option<u32>,
    path: Option<ApiPath>,
}

fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

/// The instance's Vulkan version: 1.3, or 1.2 when GpuOptions::vulkan_1_2 asks.
fn instance_version(vulkan_1_2: bool) -> u32 {
    if vulkan_1_2 {
        vk::API_VERSION_1_2
    } else {
        vk::API_VERSION_1_3
    }
}

fn candidates(instance: &ash::Instance, ceiling: u32) -> Result<Vec<Candidate>> {
    let physicals = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let mut out = Vec::new();
    for physical in physicals {
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        unsafe { instance.get_physical_device_properties2(physical, &mut props2) };
        let props = props2.properties;
        let name = props.device_name_as_c_str().unwrap_or(c"?").to_string_lossy().into_owned();
        let driver_name = driver.driver_info_as_c_str().unwrap_or(c"").to_string_lossy().into_owned();
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let queue_family = families
            .iter()
            .position(|f| {
                f.queue_flags.contains(vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE) && f.timestamp_valid_bits > 0
            })
            .map(|i| i as u32);
        let fragment_stores =
            unsafe { instance.get_physical_device_features(physical) }.fragment_stores_and_atomics == vk::TRUE;
        let extension_list = unsafe { instance.enumerate_device_extension_properties(physical) }.unwrap_or_default();
        let extensions: Vec<&CStr> = extension_list.iter().filter_map(|e| e.extension_name_as_c_str().ok()).collect();
        let push_descriptors = extensions.contains(&ash::khr::push_descriptor::NAME);
        let path = api::choose_path(instance, physical, props.api_version, ceiling, &extensions);
        let unusable = if let Err(lacking) = &path {
            Some(lacking.clone())
        } else if queue_family.is_none() {
            Some("no queue family with graphics, compute and timestamps".into())
        } else if props.limits.timestamp_compute_and_graphics == vk::FALSE {
            Some("no timestamp queries on graphics and compute queues".into())
        } else if !fragment_stores {
            Some("lacks the fragmentStoresAndAtomics feature".into())
        } else if !push_descriptors {
            Some("lacks VK_KHR_push_descriptor".into())
        } else {
            None
        };
        out.push(Candidate {
            physical,
            kind: props.device_type,
            queue_family,
            path: path.as_ref().ok().copied().filter(|_| unusable.is_none()),
            info: DeviceInfo {
                name,
                kind: kind_name(props.device_type).into(),
                api_version: version_string(props.api_version),
                driver: driver_name,
                vulkan: path.ok().filter(|_| unusable.is_none()).map(|p| p.describe()),
                unusable,
            },
        });
    }
    Ok(out)
}

/// Lists the Vulkan devices this machine has, usable or not.
pub fn list_devices() -> Result<Vec<DeviceInfo>> {
    let entry = load_entry()?;
    let ceiling = instance_version(GpuOptions::from_env(None).vulkan_1_2);
    let instance = create_instance(&entry, false, false, &[], ceiling)?;
    let result = candidates(&instance, ceiling).map(|c| c.into_iter().map(|c| c.info).collect());
    unsafe { instance.destroy_instance(None) };
    result
}

fn choose(candidates: Vec<Candidate>, wanted: Option<&str>) -> Result<Candidate> {
    let listing = || {
        candidates
            .iter()
            .map(|c| {
                format!(
                    "  {} ({}){}",
                    c.info.name,
                    c.info.kind,
                    c.info.unusable.as_ref().map(|u| format!(": {u}")).unwrap_or_default()
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    if candidates.is_empty() {
        return Err(Error::NoDriver("the Vulkan loader found no physical device".into()));
    }
    let matching: Vec<usize> = match wanted {
        Some(w) => {
            let w = w.to_lowercase();
            let m: Vec<usize> =
                (0..candidates.len()).filter(|&i| candidates[i].info.name.to_lowercase().contains(&w)).collect();
            if m.is_empty() {
                return Err(Error::Device(format!(
                    "no Vulkan device matches --device {wanted:?}; the devices are:\n{}",
                    listing(),
                    wanted = wanted.unwrap()
                )));
            }
            m
        }
        None => (0..candidates.len()).collect(),
    };
    let best = matching
        .iter()
        .copied()
        .filter(|&i| candidates[i].info.unusable.is_none())
        .min_by_key(|&i| kind_rank(candidates[i].kind));
    match best {
        Some(i) => Ok(candidates.into_iter().nth(i).unwrap()),
        None => Err(Error::Device(format!(
            "no usable Vulkan device; the devices are:\n{}\n  (gbshade needs Vulkan 1.3, or 1.2 with {}, and VK_KHR_push_descriptor; Mesa's lavapipe has them: apt-get install mesa-vulkan-drivers)",
            listing(),
            api::EXTENSIONS_1_2.iter().map(|e| e.to_string_lossy()).collect::<Vec<_>>().join(", ")
        ))),
    }
}

impl Gpu {
    /// Opens the device `options` names (see GpuOptions).
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>> {
        let entry = load_entry()?;
        if options.validation && !has_layer(&entry, VALIDATION_LAYER) {
            return Err(Error::NoDriver(
                "validation was requested (GBSHADE_VALIDATION or a test) but VK_LAYER_KHRONOS_validation is not installed (apt-get install vulkan-validationlayers)".into(),
            ));
        }
        let debug_utils = has_instance_extension(&entry, ash::ext::debug_utils::NAME);
        let window = &options.window_extensions;
        let ceiling = instance_version(options.vulkan_1_2);
        let instance = create_instance(&entry, options.validation, debug_utils, window, ceiling)?;
        // From here on, `partial` destroys what exists if a later step fails.
        let mut partial = PartialGpu { _log: None, instance: Some(instance.clone()), messenger: None, device: None };

        let (validation, messenger) = if options.validation && debug_utils {
            let log = Arc::new(ValidationLog { print: options.print_validation, ..ValidationLog::default() });
            let loader = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(
                    vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
                )
                .message_type(
                    vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                        | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                        | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
                )
                .pfn_user_callback(Some(validation_callback))
                .user_data(Arc::as_ptr(&log) as *mut c_void);
            let handle =
                unsafe { loader.create_debug_utils_messenger(&info, None) }.vk("vkCreateDebugUtilsMessengerEXT")?;
            partial.messenger = Some((loader.clone(), handle));
            partial._log = Some(log.clone());
            (Some(log), Some((loader, handle)))
        } else if options.validation {
            return Err(Error::NoDriver("validation needs VK_EXT_debug_utils, which this loader lacks".into()));
        } else {
            (None, None)
        };

        let chosen = choose(candidates(&instance, ceiling)?, options.device.as_deref())?;
        let api_path = chosen.path.expect("usable devices have a path");
        let physical_device = chosen.physical;
        let queue_family = chosen.queue_family.expect("usable devices have a queue family");
        let props = unsafe { instance.get_physical_device_properties(physical_device) };
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical_device) };

        let priorities = [1.0];
        let queue_info =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        // Synchronization2: every barrier, timestamp and submit. Dynamic rendering: the
        // viewer's panel draws into the window's image without a render pass and
        // framebuffers per swapchain image. Maintenance4. From the core or their extensions
        // (api::EnabledFeatures::chain).
        let mut enabled = EnabledFeatures::default();
        // Push descriptors: each dispatch binds its images by slot (gpu/descriptors.rs), so no
        // descriptor set per combination of images is kept.
        let mut extensions = vec![ash::khr::push_descriptor::NAME.as_ptr()];
        if !window.is_empty() {
            let has_swapchain = unsafe { instance.enumerate_device_extension_properties(physical_device) }
                .map(|exts| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(ash::khr::swapchain::NAME)))
                .unwrap_or(false);
            if !has_swapchain {
                return Err(Error::Device(format!(
                    "{} cannot present to a window (no VK_KHR_swapchain); gbshade render works without one",
                    chosen.info.name
                )));
            }
            extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        // Calibrated timestamps only where offered: without them the trace places each GPU
        // frame at the end of its fence wait instead (src/gpu/trace.rs).
        let calibrated = super::calibration::choose(&entry, &instance, physical_device);
        if let Some((name, _)) = calibrated {
            extensions.push(name.as_ptr());
        }
        // Fragment stores: the fused shading pass stores k for the read-back. Pipeline
        // statistics queries, where the device has them: the per-pass counters of --stats.
        let available = unsafe { instance.get_physical_device_features(physical_device) };
        let pipeline_statistics = available.pipeline_statistics_query == vk::TRUE;
        let features = vk::PhysicalDeviceFeatures::default()
            .fragment_stores_and_atomics(true)
            .pipeline_statistics_query(pipeline_statistics);
        let info = vk::DeviceCreateInfo::default().queue_create_infos(&queue_info).enabled_features(&features);
        let info = enabled.chain(api_path, info, &mut extensions);
        let info = info.enabled_extension_names(&extensions);
        let device = unsafe { instance.create_device(physical_device, &info, None) }.vk("vkCreateDevice")?;
        partial.device = Some(device.clone());
        let queue = unsafe { device.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| Error::Memory(format!("cannot create the allocator: {e}")))?;

        let debug = debug_utils.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        let push_descriptor = ash::khr::push_descriptor::Device::new(&instance, &device);
        let vk13 = Vulkan13::new(&instance, &device, api_path);
        let presentation = (!window.is_empty()).then(|| Presentation {
            surface: ash::khr::surface::Instance::new(&entry, &instance),
            swapchain: ash::khr::swapchain::Device::new(&instance, &device),
        });
        let calibrated_timestamps = calibrated
            .map(|(name, domain)| super::calibration::CalibratedTimestamps::new(&instance, &device, name, domain));
        std::mem::forget(partial);
        let gpu = Gpu {
            _entry: entry,
            instance,
            messenger,
            debug,
            push_descriptor,
            vk13,
            physical_device,
            device,
            queue,
            queue_family,
            properties: DeviceProperties {
                name: chosen.info.name,
                driver: chosen.info.driver,
                api_path,
                timestamp_period: props.limits.timestamp_period,
                timestamp_valid_bits: families[queue_family as usize].timestamp_valid_bits,
                max_image_dimension_2d: props.limits.max_image_dimension2_d,
                max_compute_work_group_invocations: props.limits.max_compute_work_group_invocations,
                pipeline_statistics,
            },
            allocator: ManuallyDrop::new(Arc::new(Mutex::new(allocator))),
            presentation,
            calibrated_timestamps,
            validation,
        };
        gpu.set_name(gpu.queue, "queue");
        Ok(Arc::new(gpu))
    }

    /// A surface for a window (gpu/swapchain.rs destroys it), on a Gpu opened with
    /// GpuOptions::window_extensions.
    pub fn create_surface(
        &self,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> Result<vk::SurfaceKHR> {
        if self.presentation.is_none() {
            return Err(Error::Device("this device was opened without window surfaces".into()));
        }
        unsafe { ash_window::create_surface(&self._entry, &self.instance, display, window, None) }
            .vk("vkCreate*SurfaceKHR")
    }

    /// The validation messages so far (empty when validation is off).
    pub fn validation_messages(&self) -> Vec<String> {
        self.validation.as_ref().map(|v| v.messages()).unwrap_or_default()
    }

    /// The log itself, to read after the device is gone (teardown messages land here).
    pub fn validation_log(&self) -> Option<Arc<ValidationLog>> {
        self.validation.clone()
    }

    /// Names a Vulkan object for debuggers and validation messages.
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(debug) = &self.debug {
            let name = CString::new(name).unwrap_or_default();
            let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
            // Naming is a debugging aid; a failure must not stop rendering.
            let _ = unsafe { debug.set_debug_utils_object_name(&info) };
        }
    }

    /// The size of the largest device-local memory heap, in bytes.
    pub fn largest_device_heap(&self) -> u64 {
        let props = unsafe { self.instance.get_physical_device_memory_properties(self.physical_device) };
        props.memory_heaps[..props.memory_heap_count as usize]
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0)
    }

    /// Whether `format` supports all of `features` with optimal tiling.
    pub fn supports_format(&self, format: vk::Format, features: vk::FormatFeatureFlags) -> bool {
        let props = unsafe { self.instance.get_physical_device_format_properties(self.physical_device, format) };
        props.optimal_tiling_features.contains(features)
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        unsafe {
            let _ = self.device.device_wait_idle();
            let allocator = ManuallyDrop::take(&mut self.allocator);
            let report = allocator.lock().unwrap().generate_report();
            let shared = Arc::strong_count(&allocator) > 1;
            if !report.allocations.is_empty() || shared {
                let message = match shared {
                    true => "the GPU allocator is still shared at teardown (leaked)".to_string(),
                    false => format!("{} GPU allocation(s) leaked at teardown", report.allocations.len()),
                };
                crate::error::eprint_line(&format!("gbshade: warning: {message}"));
                if let Some(log) = &self.validation {
                    log.messages.lock().unwrap().push(message);
                }
            }
            drop(allocator);
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.messenger.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// Destroys a partly built context when `Gpu::new` fails half way.
struct PartialGpu {
    /// Keeps the messenger's user data alive while the messenger is destroyed.
    _log: Option<Arc<ValidationLog>>,
    instance: Option<ash::Instance>,
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    device: Option<ash::Device>,
}

impl Drop for PartialGpu {
    fn drop(&mut self) {
        unsafe {
            if let Some(device) = self.device.take() {
                device.destroy_device(None);
            }
            if let Some((loader, messenger)) = self.messenger.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            if let Some(instance) = self.instance.take() {
                instance.destroy_instance(None);
            }
        }
    }
}

impl Gpu {
    /// A calibration pair taken now (gpu/calibration.rs), or None when the device has no
    /// calibrated timestamps (`Gpu::calibrated_timestamps`).
    pub fn calibrate(&self) -> Result<Option<super::calibration::Calibration>> {
        let Some(calibrated) = &self.calibrated_timestamps else { return Ok(None) };
        let p = &self.properties;
        calibrated.calibrate(p.timestamp_period, p.timestamp_valid_bits).map(Some)
    }
}
