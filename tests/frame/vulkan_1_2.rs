//! The Vulkan 1.2 path (src/gpu/api.rs), the one RenderDoc 1.24's layer takes on lavapipe,
//! tested without RenderDoc: `GpuOptions::vulkan_1_2` makes the instance ask for 1.2, so
//! lavapipe is a 1.2 device to gbshade and to the validation layer, and the 1.3 features
//! come from VK_KHR_synchronization2, VK_KHR_dynamic_rendering and VK_KHR_maintenance4.
//! The frame (its barriers, timestamps and submits through `Vulkan13`) must render the same
//! bits as on the 1.3 core, with no validation message.

use crate::common;

use gbshade::gpu::api::ApiPath;
use gbshade::params::{PassLayout, RenderParams};
use gbshade::scene::builtin;
use gbshade::GpuOptions;

/// Catches (each run once and seen to fail): the 1.2 path calling a core 1.3 entry point
/// (Vulkan13::new taking `device.fp_v1_3()`'s vkCmdPipelineBarrier2 for Extensions12: a
/// 1.2 instance's loader has no such function, and ash panics "Unable to load
/// cmd_pipeline_barrier2"), and the path choice ignoring the instance's 1.2
/// (`api_version.min(ceiling)` dropped in api::choose_path: the path is Core13).
#[test]
fn the_vulkan_1_2_path_renders_the_same_bits_as_the_1_3_core() {
    let mesh = builtin::by_name("torus").unwrap();
    // Staged: every pass its own, so more barriers and timestamps go through the wrapper.
    let params = RenderParams { width: 48, height: 36, passes: PassLayout::Staged, ..Default::default() };

    let mut core = common::renderer();
    assert_eq!(core.gpu().properties.api_path, ApiPath::Core13, "lavapipe is a Vulkan 1.3 device");
    let expected = common::render(&mut core, &mesh, &params);
    common::finish(core);

    let mut extensions = common::fresh_renderer_with(GpuOptions { vulkan_1_2: true, ..GpuOptions::default() });
    assert_eq!(extensions.gpu().properties.api_path, ApiPath::Extensions12);
    assert!(extensions.vulkan().starts_with("Vulkan 1.2 with VK_KHR_synchronization2"), "{}", extensions.vulkan());
    let out = common::render(&mut extensions, &mesh, &params);
    common::finish(extensions);

    assert_eq!(out.listing.steps.len(), expected.listing.steps.len());
    assert!(out.color.iter().any(|&c| c != out.color[0]), "an image with something in it");
    assert!(out.color == expected.color, "the colour differs between the two paths");
    let bits = |v: &Option<Vec<f32>>| v.as_ref().expect("read back").iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&out.curvature), bits(&expected.curvature), "the curvature differs between the two paths");
}
