//! The per-frame uniform block every pass reads at set 0 (glsl/include/frame.glsl).

use crate::params::RenderParams;
use crate::scene::{Camera, Projection, MAX_LIGHTS};
use glam::{Mat3, Mat4, UVec4, Vec4};

/// std140 mirror of `FrameUniforms` in glsl/include/frame.glsl: vec4 and mat4 only, so
/// the Rust and GLSL layouts agree without padding rules.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniforms {
    pub view: Mat4,
    pub proj: Mat4,
    pub normal_matrix: Mat4,
    pub viewport: Vec4,
    pub projection: Vec4,
    pub ambient: Vec4,
    pub diffuse: Vec4,
    pub specular: Vec4,
    pub background: Vec4,
    pub counts: UVec4,
    pub light_direction: [Vec4; MAX_LIGHTS],
    pub light_color: [Vec4; MAX_LIGHTS],
}

impl FrameUniforms {
    pub fn new(params: &RenderParams, camera: &Camera) -> FrameUniforms {
        let (w, h) = (params.width as f32, params.height as f32);
        let m = &params.material;
        let mut light_direction = [Vec4::ZERO; MAX_LIGHTS];
        let mut light_color = [Vec4::ZERO; MAX_LIGHTS];
        for (i, light) in params.lights.iter().take(MAX_LIGHTS).enumerate() {
            light_direction[i] = glam::Vec3::from(light.direction).extend(0.0);
            light_color[i] = glam::Vec3::from(light.color).extend(0.0);
        }
        let ortho = camera.projection == Projection::Ortho;
        FrameUniforms {
            view: camera.view,
            proj: camera.proj,
            normal_matrix: Mat4::from_mat3(Mat3::from_mat4(camera.view).inverse().transpose()),
            viewport: Vec4::new(w, h, 1.0 / w, 1.0 / h),
            projection: Vec4::new(if ortho { 1.0 } else { 0.0 }, 1.0 / camera.proj.x_axis.x, 1.0 / camera.proj.y_axis.y, 0.0),
            ambient: glam::Vec3::from(m.ambient).extend(0.0),
            diffuse: glam::Vec3::from(m.diffuse).extend(0.0),
            specular: glam::Vec3::from(m.specular).extend(m.shininess),
            background: glam::Vec3::from(params.background).extend(1.0),
            counts: UVec4::new(params.lights.len().min(MAX_LIGHTS) as u32, 0, 0, 0),
            light_direction,
            light_color,
        }
    }
}
