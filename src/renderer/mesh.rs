//! The mesh's own curvature per vertex (scene::mesh_curvature) on the GPU, as the mesh and
//! blend estimators read it.

use super::Renderer;
use crate::error::{Error, Result};
use crate::gpu::sync;
use crate::gpu::upload::{self, Upload};
use crate::gpu::Buffer;
use crate::passes::gbuffer::{self, MeshCurvature};
use crate::passes::GpuMesh;
use crate::scene::mesh_curvature;
use ash::vk;

impl Renderer {
    /// Makes sure `gpu_mesh` has the mesh's own curvature per vertex (scene::mesh_curvature)
    /// as the mesh and blend estimators read it: smoothed along the surface over `radius`
    /// (RenderParams::mesh_smoothing_radius of the parameters as asked). Computed on first use
    /// and again when the radius changes; values a caller set are kept.
    pub(super) fn ensure_mesh_curvature(&self, gpu_mesh: &GpuMesh, radius: f32) -> Result<()> {
        let raw = match gpu_mesh.curvature.take() {
            Some(c) if c.radius == radius || c.radius.is_nan() => {
                gpu_mesh.curvature.replace(Some(c));
                return Ok(());
            }
            Some(c) => c.raw,
            None => mesh_curvature::mean_curvature_sum(&gpu_mesh.source),
        };
        let smoothed = mesh_curvature::smooth_over(&gpu_mesh.source, &raw, radius);
        let buffer = self.upload_curvature(gpu_mesh, &smoothed)?;
        gpu_mesh.curvature.replace(Some(MeshCurvature { buffer: std::rc::Rc::new(buffer), raw, radius }));
        Ok(())
    }

    /// Uploads `curvature` (one value per vertex, per world unit) as `gpu_mesh`'s curvature
    /// for the mesh and blend estimators, kept until GpuMesh::forget_curvature (the
    /// real-scan comparison draws its smoothed ground truth through the same channel).
    pub fn set_mesh_curvature(&self, gpu_mesh: &GpuMesh, curvature: &[f32]) -> Result<()> {
        let buffer = self.upload_curvature(gpu_mesh, curvature)?;
        gpu_mesh.curvature.replace(Some(MeshCurvature {
            buffer: std::rc::Rc::new(buffer),
            raw: Vec::new(),
            radius: f32::NAN,
        }));
        Ok(())
    }

    fn upload_curvature(&self, gpu_mesh: &GpuMesh, curvature: &[f32]) -> Result<Buffer> {
        let vertices = gpu_mesh.vertices.size / gbuffer::VERTEX_STRIDE as u64;
        if curvature.len() as u64 != vertices {
            return Err(Error::usage(format!(
                "{} curvature values for a mesh of {vertices} vertices",
                curvature.len()
            )));
        }
        let upload = Upload {
            name: "mesh.curvature",
            bytes: bytemuck::cast_slice(curvature),
            usage: vk::BufferUsageFlags::VERTEX_BUFFER,
            first_use: sync::VERTEX_READ,
        };
        upload::device_local(&self.gpu, &[upload])?.pop().ok_or(Error::Device("upload".into()))
    }
}
