//! Directional lights, given in view space (they stay put as the camera orbits).

use glam::Vec3;

/// The most lights a frame takes (the size of the uniform array in glsl/include/frame.glsl).
pub const MAX_LIGHTS: usize = crate::shader_constants::MAX_LIGHTS as usize;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
/// A light at infinity.
pub struct DirectionalLight {
    /// Unit direction toward the light, in view space (x right, y up, +z toward the eye).
    pub direction: [f32; 3],
    /// Linear RGB radiance.
    pub color: [f32; 3],
}

impl DirectionalLight {
    /// A white light toward `direction`.
    pub fn white(direction: Vec3) -> Self {
        DirectionalLight { direction: direction.normalize().to_array(), color: [1.0; 3] }
    }
}

impl Default for DirectionalLight {
    /// Upper left, in front: the key light of the paper's figures.
    fn default() -> Self {
        DirectionalLight::white(Vec3::new(-0.4, 0.6, 1.0))
    }
}
