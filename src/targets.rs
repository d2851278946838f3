//! Everything a frame renders into: one table, `TARGETS`, with a row per target (its
//! format, usage, when a frame uses it and when the host reads it back), what
//! `Targets::new` allocates and `Targets::sizes` counts for `--print-frame` and the memory
//! check. The rows are grouped by the technique that uses them (src/techniques/); adding a
//! target is a row here and a field of `Targets`.

use crate::error::Result;
use crate::gpu::{pipeline, Buffer, Gpu, Image, MemoryLocation, Owned};
pub use crate::params::FrameNeeds;
use crate::params::{FramePlan, PostShading};
use crate::passes::gbuffer::{DEPTH_FORMAT, MESH_CURVATURE_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use crate::passes::{poisson, Passes};
use ash::vk;
use std::sync::Arc;

/// One render target: a row of `TARGETS`, what `Targets::new` allocates and
/// `Targets::sizes` counts.
struct Target {
    name: &'static str,
    format: vk::Format,
    usage: vk::ImageUsageFlags,
    /// Whether a frame with these needs uses it. An unused target is a 1 x 1 stand-in,
    /// bound to its pass's slot but never read or written there (the shaders store into
    /// it only under the flags that make it used).
    used: fn(&FrameNeeds) -> bool,
    /// Whether its contents are copied to a host-visible readback buffer (implies used).
    read: fn(&FrameNeeds) -> bool,
}

/// Bytes a pixel of `format` (the formats `TARGETS` uses).
pub fn format_bytes(format: vk::Format) -> u64 {
    match format {
        NORMAL_DEPTH_FORMAT => 16,
        DEPTH_FORMAT | COLOR_FORMAT | MESH_CURVATURE_FORMAT => 4,
        other => unreachable!("no target has format {other:?}"),
    }
}

const FLOAT: vk::ImageUsageFlags =
    vk::ImageUsageFlags::from_raw(vk::ImageUsageFlags::STORAGE.as_raw() | vk::ImageUsageFlags::TRANSFER_SRC.as_raw());
const ATTACHMENT_FLOAT: vk::ImageUsageFlags =
    vk::ImageUsageFlags::from_raw(FLOAT.as_raw() | vk::ImageUsageFlags::COLOR_ATTACHMENT.as_raw());

fn always(_: &FrameNeeds) -> bool {
    true
}
fn never(_: &FrameNeeds) -> bool {
    false
}
fn dumped(n: &FrameNeeds) -> bool {
    n.read_buffers && !n.shown
}
/// The float buffers only the host reads are written: for the readback, a probe, a view
/// of k's terms (which the staged shading reads from the whole curvature buffer), light
/// warping's staged shading (which reads k's terms and direction; fused, it computes
/// them), or the view of n_s (which it reads from `blurred`).
fn stored(n: &FrameNeeds) -> bool {
    dumped(n) || n.probed || n.plan.curvature_terms || (n.plan.light_warping && !n.plan.fused) || n.plan.blurred_normals
}
fn enhanced(n: &FrameNeeds) -> bool {
    n.plan.enhance
}
fn mesh_channel(n: &FrameNeeds) -> bool {
    n.plan.draws_mesh_curvature()
}
fn row_sums(n: &FrameNeeds) -> bool {
    n.plan.curvature && n.plan.estimator.separable()
}
fn curvature_dumped(n: &FrameNeeds) -> bool {
    n.plan.curvature && dumped(n)
}
fn linear_color(n: &FrameNeeds) -> bool {
    n.read_buffers || n.read_linear_color
}
/// Exaggerated shading's blurred scales run (they use the enhancement's blur scratch).
fn exaggerated_blurs(n: &FrameNeeds) -> bool {
    n.plan.blurred_scales() > 0
}
/// Exaggerated shading's blurred scale `i` (1 ..) is used.
fn exaggerated_scale<const I: usize>(n: &FrameNeeds) -> bool {
    I <= n.plan.blurred_scales()
}
/// The post-shading stage runs (the shading writes `radiance`, the composite the colour).
fn post_shading(n: &FrameNeeds) -> bool {
    n.plan.post_shading.is_some()
}
fn unsharp(n: &FrameNeeds) -> bool {
    matches!(n.plan.post_shading, Some(PostShading::Unsharp { .. }))
}
/// --technique gradient runs (its result is the Poisson solver's level 0, not post_radiance).
fn gradient(n: &FrameNeeds) -> bool {
    matches!(n.plan.post_shading, Some(PostShading::Gradient { .. }))
}

/// Every target, in the order of `Targets`' fields: adding one is a row here and a field
/// there.
const TARGETS: [Target; 25] = [
    Target { name: "normal_depth", format: NORMAL_DEPTH_FORMAT, usage: ATTACHMENT_FLOAT, used: always, read: dumped },
    Target {
        name: "depth",
        format: DEPTH_FORMAT,
        usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
        used: always,
        read: never,
    },
    Target {
        name: "mesh_curvature",
        format: MESH_CURVATURE_FORMAT,
        usage: ATTACHMENT_FLOAT,
        used: mesh_channel,
        read: |n| mesh_channel(n) && dumped(n),
    },
    Target {
        name: "partial",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| enhanced(n) || exaggerated_blurs(n),
        read: never,
    },
    Target {
        name: "enhanced",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: enhanced,
        read: |n| enhanced(n) && dumped(n),
    },
    // Written only for the read-back (FLAG_STORE_FOR_READBACK).
    Target {
        name: "blurred",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| (enhanced(n) || exaggerated_blurs(n)) && stored(n),
        read: |n| enhanced(n) && dumped(n),
    },
    Target { name: "curvature_a", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: row_sums, read: never },
    Target { name: "curvature_b", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: row_sums, read: never },
    // k alone, what the staged shading reads (R32F: a quarter of `curvature`).
    Target {
        name: "curvature_k",
        format: CURVATURE_K_FORMAT,
        usage: vk::ImageUsageFlags::STORAGE,
        used: |n| n.plan.curvature && !n.plan.fused,
        read: never,
    },
    // (k, k_u, k_v, w) and the direction: written only for the read-back.
    Target {
        name: "curvature",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.curvature && stored(n),
        read: curvature_dumped,
    },
    Target {
        name: "direction",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.curvature && stored(n),
        read: curvature_dumped,
    },
    Target {
        name: "color_linear",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| linear_color(n) || n.probed,
        read: |n| linear_color(n) && !n.shown,
    },
    Target {
        name: "color",
        format: COLOR_FORMAT,
        usage: vk::ImageUsageFlags::from_raw(
            vk::ImageUsageFlags::COLOR_ATTACHMENT.as_raw() | vk::ImageUsageFlags::TRANSFER_SRC.as_raw(),
        ),
        used: always,
        // Under --supersample the host makes the colour from the linear one.
        read: |n| !n.shown && !n.read_linear_color,
    },
    // Exaggerated shading: the blurred scales n_1 .. n_7 (unit normals, depth) and the light.
    Target { name: "scale_1", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<1>, read: never },
    Target { name: "scale_2", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<2>, read: never },
    Target { name: "scale_3", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<3>, read: never },
    Target { name: "scale_4", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<4>, read: never },
    Target { name: "scale_5", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<5>, read: never },
    Target { name: "scale_6", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<6>, read: never },
    Target { name: "scale_7", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: exaggerated_scale::<7>, read: never },
    Target {
        name: "exaggerated",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| n.plan.exaggerated_scales > 0,
        read: never,
    },
    // The post-shading stage's: the shading's linear radiance (unclamped), the stage's
    // input; read back with the float buffers.
    Target {
        name: "radiance",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: post_shading,
        read: |n| post_shading(n) && dumped(n),
    },
    // 3D unsharp masking's row sums (sum w m L, sum w m).
    Target { name: "unsharp_rows", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: unsharp, read: never },
    // The stage's linear result before the composite's clamp.
    Target {
        name: "post_radiance",
        format: NORMAL_DEPTH_FORMAT,
        usage: FLOAT,
        used: |n| post_shading(n) && !gradient(n),
        read: never,
    },
    // --technique gradient: the amplified field's divergence (rgb) and the foreground (a),
    // the Poisson solver's input. Its levels (passes/poisson.rs Levels: about 85 bytes a
    // pixel over the pyramid) are allocated with the targets but not rows here.
    Target { name: "gradient_divergence", format: NORMAL_DEPTH_FORMAT, usage: FLOAT, used: gradient, read: never },
];

/// The curvature measure k alone, as the staged shading reads it.
pub const CURVATURE_K_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// What one target takes at a frame's size: `--print-frame`'s table and the memory check.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TargetSize {
    /// The target's name.
    pub name: &'static str,
    /// Its format.
    pub format: vk::Format,
    /// Its image's bytes (a 1 x 1 stand-in's when the frame does not use it).
    pub image_bytes: u64,
    /// Its host-visible readback buffer's bytes (0 when it is not read back).
    pub readback_bytes: u64,
    /// Whether the frame uses it (else it is a 1 x 1 stand-in).
    pub used: bool,
}

/// An image and, for those read back, its host-visible copy.
pub struct Target2d {
    /// The image the passes use (1 x 1 when the frame does not use it).
    pub image: Image,
    /// Its host-visible copy, for targets read back.
    pub readback: Option<Buffer>,
}

/// Everything a frame renders into, for one image size and one `FrameNeeds`.
pub struct Targets {
    /// The image size.
    pub extent: vk::Extent2D,
    /// What they were allocated for.
    pub needs: FrameNeeds,
    /// G-buffer: view-space normal in xyz, linear depth in w; (0, 0, 0, 0) is background.
    pub normal_depth: Target2d,
    /// Depth attachment of the G-buffer pass (D32).
    pub depth: Target2d,
    /// The mesh's own k1 + k2 per view unit, interpolated (R32F; drawn for `--estimator
    /// mesh` and `blend` only).
    pub mesh_curvature: Target2d,
    /// Horizontal blur sums (sum w m (n - n_c), sum w m).
    pub partial: Target2d,
    /// Enhanced normal n' in xyz, linear depth in w.
    pub enhanced: Target2d,
    /// Blurred normal n_s in xyz, linear depth in w; written only when the float buffers
    /// are read back (FLAG_STORE_FOR_READBACK).
    pub blurred: Target2d,
    /// curvature_h's row sums: (sum diff v dD, sum smooth v dD) and (sum diff v, sum smooth v, D).
    pub curvature_a: Target2d,
    /// The second row sums: (sum diff v, sum smooth v, D).
    pub curvature_b: Target2d,
    /// k alone (R32F), what the staged layout's shading reads.
    pub curvature_k: Target2d,
    /// k, k_u, k_v (per pixel, before tanh), w; written only when the float buffers are
    /// read back (FLAG_STORE_FOR_READBACK).
    pub curvature: Target2d,
    /// Unit direction of k_u in view x, y; written only when the float buffers are read
    /// back (FLAG_STORE_FOR_READBACK: the shading does not read it).
    pub direction: Target2d,
    /// The shading's linear colour before the 8-bit sRGB encoding (stored only when read back).
    pub color_linear: Target2d,
    /// The colour target (RGBA8 sRGB).
    pub color: Target2d,
    /// Exaggerated shading's blurred scales n_1 .. n_7 (unit normal, depth).
    pub scales: [Target2d; 7],
    /// Exaggerated shading's light: (sum over the lights of L E, 1).
    pub exaggerated: Target2d,
    /// The post-shading stage's input: the shading's linear radiance, unclamped.
    pub radiance: Target2d,
    /// 3D unsharp masking's row sums of the radiance's depth-aware Gaussian.
    pub unsharp_rows: Target2d,
    /// The post-shading stage's linear result, what the composite clamps into the colour.
    pub post_radiance: Target2d,
    /// --technique gradient: the amplified gradient field's divergence, the solver's input.
    pub gradient_divergence: Target2d,
    /// --technique gradient: the Poisson solver's levels (their residual readback included).
    pub poisson: Option<poisson::Levels>,
    /// The G-buffer pass's framebuffer (normal_depth, depth).
    pub gbuffer_framebuffer: Owned<vk::Framebuffer>,
    /// Only when the mesh's curvature is drawn (its attachment is full size then).
    pub gbuffer_mesh_framebuffer: Option<Owned<vk::Framebuffer>>,
    /// The fullscreen passes' framebuffer (color).
    pub shade_framebuffer: Owned<vk::Framebuffer>,
}

impl Targets {
    /// What each target takes for a `width` x `height` frame with `needs`, in `TARGETS`'
    /// order: what `Targets::new` allocates.
    /// The Poisson solver's levels (--technique gradient) come last: not a row of
    /// `TARGETS` (a pyramid, not one image of the frame's size), but counted the same way.
    pub fn sizes(width: u32, height: u32, needs: &FrameNeeds) -> Vec<TargetSize> {
        let pixels = width as u64 * height as u64;
        let mut sizes: Vec<TargetSize> = TARGETS
            .iter()
            .map(|t| {
                let used = (t.used)(needs);
                let per_pixel = format_bytes(t.format);
                TargetSize {
                    name: t.name,
                    format: t.format,
                    image_bytes: per_pixel * if used { pixels } else { 1 },
                    readback_bytes: if (t.read)(needs) { per_pixel * pixels } else { 0 },
                    used,
                }
            })
            .collect();
        if let Some(PostShading::Gradient { cycles }) = needs.plan.post_shading {
            let extent = vk::Extent2D { width, height };
            let image_bytes = if pixels == 0 { 0 } else { poisson::Levels::bytes(extent, cycles) };
            sizes.push(TargetSize {
                name: "poisson_levels",
                format: poisson::FORMAT,
                image_bytes,
                readback_bytes: 0,
                used: true,
            });
        }
        sizes
    }

    /// The bytes a frame's targets and readback buffers take at this size.
    pub fn bytes(width: u32, height: u32, needs: &FrameNeeds) -> u64 {
        Self::sizes(width, height, needs).iter().map(|s| s.image_bytes + s.readback_bytes).sum()
    }

    /// The bytes a pixel of the used targets and readback buffers (the 1 x 1 stand-ins
    /// apart): what `bytes` grows by per pixel.
    /// (Measured over a 1024 x 1024 frame: the Poisson solver's pyramid grows by about
    /// 4/3 of its finest level a pixel, not by a whole number of bytes.)
    pub fn bytes_per_pixel(needs: &FrameNeeds) -> u64 {
        const SIDE: u32 = 1024;
        (Self::bytes(SIDE, SIDE, needs) - Self::bytes(0, 0, needs)).div_ceil(SIDE as u64 * SIDE as u64)
    }

    /// Allocates every target for `extent` and `needs` (the unused ones 1 x 1).
    pub fn new(gpu: &Arc<Gpu>, passes: &Passes, extent: vk::Extent2D, needs: FrameNeeds) -> Result<Targets> {
        let pixels = extent.width as u64 * extent.height as u64;
        let make = |t: &Target| -> Result<Target2d> {
            let aspect =
                if t.format == DEPTH_FORMAT { vk::ImageAspectFlags::DEPTH } else { vk::ImageAspectFlags::COLOR };
            let size = if (t.used)(&needs) { extent } else { vk::Extent2D { width: 1, height: 1 } };
            let image = Image::new_2d(gpu, t.name, size, t.format, t.usage, aspect)?;
            let readback = if (t.read)(&needs) {
                let name = format!("{}.readback", t.name);
                let bytes = pixels * format_bytes(t.format);
                Some(Buffer::new(gpu, &name, bytes, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?)
            } else {
                None
            };
            Ok(Target2d { image, readback })
        };
        let [normal_depth, depth, mesh_curvature, partial, enhanced, blurred, curvature_a, curvature_b, curvature_k, curvature, direction, color_linear, color, s1, s2, s3, s4, s5, s6, s7, exaggerated, radiance, unsharp_rows, post_radiance, gradient_divergence] =
            &TARGETS;
        let (normal_depth, depth, mesh_curvature) = (make(normal_depth)?, make(depth)?, make(mesh_curvature)?);
        let color = make(color)?;
        let gbuffer_framebuffer = pipeline::framebuffer(
            gpu,
            "gbuffer.framebuffer",
            &passes.gbuffer.render_pass,
            &[normal_depth.image.view, depth.image.view],
            extent,
        )?;
        let gbuffer_mesh_framebuffer = if needs.plan.draws_mesh_curvature() {
            Some(pipeline::framebuffer(
                gpu,
                "gbuffer_mesh.framebuffer",
                &passes.gbuffer.mesh_render_pass,
                &[normal_depth.image.view, mesh_curvature.image.view, depth.image.view],
                extent,
            )?)
        } else {
            None
        };
        let shade_framebuffer =
            pipeline::framebuffer(gpu, "shade.framebuffer", &passes.shade.render_pass, &[color.image.view], extent)?;
        Ok(Targets {
            extent,
            needs,
            normal_depth,
            depth,
            mesh_curvature,
            partial: make(partial)?,
            enhanced: make(enhanced)?,
            blurred: make(blurred)?,
            curvature_a: make(curvature_a)?,
            curvature_b: make(curvature_b)?,
            curvature_k: make(curvature_k)?,
            curvature: make(curvature)?,
            direction: make(direction)?,
            color_linear: make(color_linear)?,
            color,
            scales: [make(s1)?, make(s2)?, make(s3)?, make(s4)?, make(s5)?, make(s6)?, make(s7)?],
            exaggerated: make(exaggerated)?,
            radiance: make(radiance)?,
            unsharp_rows: make(unsharp_rows)?,
            post_radiance: make(post_radiance)?,
            gradient_divergence: make(gradient_divergence)?,
            poisson: match needs.plan.post_shading {
                Some(PostShading::Gradient { cycles }) => Some(poisson::Levels::new(gpu, extent, cycles)?),
                _ => None,
            },
            gbuffer_framebuffer,
            gbuffer_mesh_framebuffer,
            shade_framebuffer,
        })
    }

    /// What `--print-frame` lists of these targets.
    pub fn listed(&self) -> Vec<crate::gpu::recorder::ListedTarget> {
        let pixels = self.extent.width as u64 * self.extent.height as u64;
        Self::sizes(self.extent.width, self.extent.height, &self.needs)
            .into_iter()
            .map(|s| crate::gpu::recorder::ListedTarget {
                name: s.name.to_string(),
                format: format!("{:?}", s.format),
                image_bytes: s.image_bytes,
                readback_bytes: s.readback_bytes,
                bytes_per_pixel: if s.used { (s.image_bytes + s.readback_bytes) / pixels.max(1) } else { 0 },
            })
            .collect()
    }

    /// The targets a frame with `needs` copies to the host (TARGETS' `read`), in
    /// `TARGETS`' order; an error when one was allocated without its buffer.
    pub fn read_back(&self, needs: &FrameNeeds) -> Result<Vec<&Target2d>> {
        let mut copies = Vec::new();
        for (row, target) in TARGETS.iter().zip(self.all()) {
            if (row.read)(needs) {
                if target.readback.is_none() {
                    let what = format!("{} is read back but its targets were allocated without a buffer", row.name);
                    return Err(crate::error::Error::Device(what));
                }
                copies.push(target);
            }
        }
        Ok(copies)
    }

    /// Every target, in `TARGETS`' order.
    fn all(&self) -> Vec<&Target2d> {
        let mut all = vec![
            &self.normal_depth,
            &self.depth,
            &self.mesh_curvature,
            &self.partial,
            &self.enhanced,
            &self.blurred,
            &self.curvature_a,
            &self.curvature_b,
            &self.curvature_k,
            &self.curvature,
            &self.direction,
            &self.color_linear,
            &self.color,
        ];
        all.extend(&self.scales);
        all.push(&self.exaggerated);
        all.extend([&self.radiance, &self.unsharp_rows, &self.post_radiance, &self.gradient_divergence]);
        all
    }
}

/// The targets a frame of `plan` wrote that a probe reads (with FLAG_STORE_FOR_READBACK,
/// as for `--dump`), in frame order: the G-buffer, n' and n_s where the enhancement ran,
/// k and its direction where the curvature ran, the mesh's curvature where it was drawn,
/// the post-shading stage's radiance and result where it ran, the linear colour and the
/// colour.
pub fn probed_targets<'t>(t: &'t Targets, plan: &FramePlan) -> Vec<&'t Target2d> {
    let mut out = vec![&t.normal_depth];
    if plan.enhance {
        out.extend([&t.enhanced, &t.blurred]);
    }
    if plan.curvature {
        out.extend([&t.curvature, &t.direction]);
    }
    if plan.draws_mesh_curvature() {
        out.push(&t.mesh_curvature);
    }
    match plan.post_shading {
        // --technique gradient's result is the solver's, which the composite reads.
        Some(PostShading::Gradient { .. }) => out.extend([&t.radiance, &t.gradient_divergence]),
        Some(_) => out.extend([&t.radiance, &t.post_radiance]),
        None => {}
    }
    out.extend([&t.color_linear, &t.color]);
    out
}

/// The name of a target, as `TARGETS` spell it.
pub fn target_name(t: &Target2d) -> &'static str {
    image_name(&t.image)
}

/// The name of a target (they are named after `TARGETS`, which are 'static).
pub fn image_name(image: &Image) -> &'static str {
    TARGETS.iter().find(|t| t.name == image.name).map(|t| t.name).unwrap_or("image")
}

/// The names of every target, in `TARGETS`' order.
pub fn target_names() -> impl Iterator<Item = &'static str> {
    TARGETS.iter().map(|t| t.name)
}
