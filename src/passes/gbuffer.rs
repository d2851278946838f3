//! Pass 1, the G-buffer: a render pass whose one subpass rasterizes the mesh into a
//! view-space normal + linear depth target (RGBA32F, see `NORMAL_DEPTH_FORMAT`) with a
//! depth attachment for visibility. With `--estimator mesh` a second render pass and
//! pipeline also interpolate the mesh's own curvature (one float per vertex, its own
//! vertex buffer) into `MESH_CURVATURE_FORMAT`; the other estimators do not pay for it.

use super::contract;
use crate::error::Result;
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::recorder::{Recorder, Slot};
use crate::gpu::{descriptors, shaders, sync, Buffer, Gpu, Image, Owned};
use ash::vk;
use std::cell::RefCell;
use std::sync::Arc;

/// 32-bit floats: curvature differentiates the normals, and half floats' 11-bit
/// mantissa would be a visible share of the neighbour-to-neighbour differences.
pub const NORMAL_DEPTH_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// The depth attachment's format.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// The mesh's curvature, one float a pixel (`--estimator mesh`).
pub const MESH_CURVATURE_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// Interleaved vertex: position then normal, both vec3.
pub const VERTEX_STRIDE: u32 = 24;

/// A mesh uploaded for drawing.
pub struct GpuMesh {
    /// Interleaved positions and normals.
    pub vertices: Buffer,
    /// u32 indices.
    pub indices: Buffer,
    /// The mesh's own k1 + k2 per vertex (scene::mesh_curvature), for the mesh and blend
    /// estimators: computed by Renderer::render on first use and again when the smoothing
    /// radius changes (it costs about as much as loading the mesh, so other runs skip it).
    pub curvature: RefCell<Option<MeshCurvature>>,
    /// The mesh as uploaded, kept on the host for that curvature.
    pub source: crate::scene::Mesh,
    /// Indices to draw.
    pub index_count: u32,
    /// For framing the camera.
    pub bounds: crate::scene::BoundingSphere,
    /// Triangles in the mesh.
    pub triangle_count: usize,
}

impl GpuMesh {
    /// Drops the mesh's curvature (values a caller set with Renderer::set_mesh_curvature
    /// stay until then); the next frame that needs it computes it.
    pub fn forget_curvature(&self) {
        self.curvature.replace(None);
    }
}

/// The mesh's curvature per vertex on the GPU, and what it was made from.
pub struct MeshCurvature {
    /// One float per vertex: the vertex buffer of binding 1; shared, so that a recorded
    /// frame that draws it can keep it alive after a new radius replaces it
    /// (Renderer::prepare_variants).
    pub buffer: std::rc::Rc<Buffer>,
    /// The unsmoothed values (so another smoothing radius needs no new Laplacian).
    pub raw: Vec<f32>,
    /// The world-units radius they were smoothed over (NaN: values given by the caller).
    pub radius: f32,
}

/// The G-buffer pass's render pass and pipeline.
pub struct GBufferPass {
    /// Its render pass.
    pub render_pass: Owned<vk::RenderPass>,
    /// The render pass with the mesh's curvature as a second colour attachment.
    pub mesh_render_pass: Owned<vk::RenderPass>,
    layout: Owned<vk::PipelineLayout>,
    pipeline: Owned<vk::Pipeline>,
    mesh_pipeline: Owned<vk::Pipeline>,
}

impl GBufferPass {
    /// The pass's timing scope.
    pub const NAME: &'static str = "gbuffer";

    /// Builds the render pass and pipeline after checking the shaders (passes/contract.rs).
    pub fn new(gpu: &Arc<Gpu>, globals: &Owned<vk::DescriptorSetLayout>) -> Result<GBufferPass> {
        contract::check("gbuffer", shaders::GBUFFER_VERT, &[], None)?;
        contract::check("gbuffer", shaders::GBUFFER_FRAG, &[], None)?;
        contract::check("gbuffer", shaders::GBUFFER_MESH_VERT, &[], None)?;
        contract::check("gbuffer", shaders::GBUFFER_MESH_FRAG, &[], None)?;
        let clear = vk::AttachmentLoadOp::CLEAR;
        let render_pass =
            pipeline::render_pass(gpu, "gbuffer.render_pass", &[NORMAL_DEPTH_FORMAT], clear, Some(DEPTH_FORMAT))?;
        let mesh_render_pass = pipeline::render_pass(
            gpu,
            "gbuffer_mesh.render_pass",
            &[NORMAL_DEPTH_FORMAT, MESH_CURVATURE_FORMAT],
            clear,
            Some(DEPTH_FORMAT),
        )?;
        let layout = descriptors::pipeline_layout(gpu, "gbuffer.layout", &[globals.raw()], 0)?;
        let bindings = [
            vk::VertexInputBindingDescription {
                binding: 0,
                stride: VERTEX_STRIDE,
                input_rate: vk::VertexInputRate::VERTEX,
            },
            vk::VertexInputBindingDescription { binding: 1, stride: 4, input_rate: vk::VertexInputRate::VERTEX },
        ];
        let attributes = [
            vk::VertexInputAttributeDescription {
                location: 0,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 0,
            },
            vk::VertexInputAttributeDescription {
                location: 1,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 12,
            },
            vk::VertexInputAttributeDescription { location: 2, binding: 1, format: vk::Format::R32_SFLOAT, offset: 0 },
        ];
        let pipeline = pipeline::graphics(
            gpu,
            &GraphicsDesc {
                name: "gbuffer.pipeline",
                vertex: shaders::GBUFFER_VERT,
                fragment: shaders::GBUFFER_FRAG,
                layout: &layout,
                render_pass: &render_pass,
                vertex_bindings: &bindings[..1],
                vertex_attributes: &attributes[..2],
                depth_test: true,
                fragment_constants: &[],
                color_attachments: 1,
            },
        )?;
        let mesh_pipeline = pipeline::graphics(
            gpu,
            &GraphicsDesc {
                name: "gbuffer_mesh.pipeline",
                vertex: shaders::GBUFFER_MESH_VERT,
                fragment: shaders::GBUFFER_MESH_FRAG,
                layout: &layout,
                render_pass: &mesh_render_pass,
                vertex_bindings: &bindings,
                vertex_attributes: &attributes,
                depth_test: true,
                fragment_constants: &[],
                color_attachments: 2,
            },
        )?;
        Ok(GBufferPass { render_pass, mesh_render_pass, layout, pipeline, mesh_pipeline })
    }

    /// Clears the targets to background (normal 0, depth 0, curvature 0; depth buffer 1)
    /// and draws `mesh` into `normal_depth`, `depth` and, when given, `mesh_curvature` (the
    /// attachments of `framebuffer`, made for the matching render pass).
    pub fn record(
        &self,
        rec: &mut Recorder,
        framebuffer: &Owned<vk::Framebuffer>,
        globals: vk::DescriptorSet,
        mesh: &GpuMesh,
        (normal_depth, depth, mesh_curvature): (&Image, &Image, Option<&Image>),
    ) -> Result<()> {
        let black = vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } };
        let far = vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } };
        let mut bound = vec![
            (Slot::write("normal_depth"), normal_depth, sync::COLOR_ATTACHMENT),
            (Slot::write("depth"), depth, sync::DEPTH_ATTACHMENT),
        ];
        let (render_pass, pipeline, clear) = match mesh_curvature {
            Some(image) => {
                bound.push((Slot::write("mesh_curvature"), image, sync::COLOR_ATTACHMENT));
                (&self.mesh_render_pass, &self.mesh_pipeline, vec![black, black, far])
            }
            None => (&self.render_pass, &self.pipeline, vec![black, far]),
        };
        let gpu = rec.gpu;
        let curvature = mesh.curvature.borrow();
        if mesh_curvature.is_some() && curvature.is_none() {
            return Err(crate::error::Error::Device("the mesh's curvature was not uploaded before the frame".into()));
        }
        rec.pass(Self::NAME, "render pass", &bound, |cmd| {
            pipeline::begin_render_pass(gpu, cmd, render_pass, framebuffer, normal_depth.extent, &clear);
            unsafe {
                let d = &gpu.device;
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw());
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw(), 0, &[globals], &[]);
                d.cmd_bind_vertex_buffers(cmd, 0, &[mesh.vertices.raw], &[0]);
                if let (Some(_), Some(curvature)) = (mesh_curvature, curvature.as_ref()) {
                    d.cmd_bind_vertex_buffers(cmd, 1, &[curvature.buffer.raw], &[0]);
                }
                d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                d.cmd_draw_indexed(cmd, mesh.index_count, 1, 0, 0, 0);
                d.cmd_end_render_pass(cmd);
            }
        })
        .map(drop)
    }
}
