//! The per-frame uniform block every pass reads at set 0 (glsl/include/frame.glsl).

use crate::params::{self, NormalMode, RenderParams, Technique, ToonOrder};
use crate::scene::{BoundingSphere, Camera, Projection, MAX_LIGHTS};
use glam::{Mat3, Mat4, UVec4, Vec3, Vec4};

/// Bits of `mode.y` (FLAG_* in frame.glsl).
const FLAG_DEPTH_AWARE_BLUR: u32 = 1;
const FLAG_TOON_SCALE_FIRST: u32 = 2;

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
    pub mode: UVec4,
    pub blur: Vec4,
    pub curvature: Vec4,
    pub lobes: Vec4,
    pub radiance_scaling: Vec4,
    pub toon: Vec4,
    pub gooch_cool: Vec4,
    pub gooch_warm: Vec4,
    pub depth_range: Vec4,
    pub derivative_smooth: [Vec4; 4],
    pub derivative_diff: [Vec4; 4],
    pub light_direction: [Vec4; MAX_LIGHTS],
    pub light_color: [Vec4; MAX_LIGHTS],
}

fn taps(values: &[f32]) -> [Vec4; 4] {
    let mut out = [0.0f32; 16];
    out[..values.len()].copy_from_slice(values);
    bytemuck::cast(out)
}

impl FrameUniforms {
    pub fn new(params: &RenderParams, camera: &Camera, bounds: &BoundingSphere) -> FrameUniforms {
        let (w, h) = (params.width as f32, params.height as f32);
        let m = &params.material;
        let e = &params.enhancement;
        let st = &params.style;
        let mut light_direction = [Vec4::ZERO; MAX_LIGHTS];
        let mut light_color = [Vec4::ZERO; MAX_LIGHTS];
        for (i, light) in params.lights.iter().take(MAX_LIGHTS).enumerate() {
            light_direction[i] = Vec3::from(light.direction).extend(0.0);
            light_color[i] = Vec3::from(light.color).extend(0.0);
        }
        let ortho = camera.projection == Projection::Ortho;
        let normal_mode = match params.effective_normal_mode() {
            NormalMode::None => 0,
            NormalMode::Smooth => 1,
            NormalMode::Sharpen => 2,
        };
        let mut flags = 0;
        if e.depth_aware_blur {
            flags |= FLAG_DEPTH_AWARE_BLUR;
        }
        if st.toon_order == ToonOrder::ScaleFirst {
            flags |= FLAG_TOON_SCALE_FIRST;
        }
        let (smooth, diff) = params::derivative_filter(e.kernel);
        let rs = &params.radiance_scaling;
        let nz_exponent =
            if params.technique == Technique::Rs && rs.soften { params::RS_SOFTENED_NZ_EXPONENT } else { 1.0 };
        // The model's depth range: its bounding sphere seen from the camera.
        let centre_depth = -camera.view.transform_point3(Vec3::from(bounds.center)).z;
        FrameUniforms {
            view: camera.view,
            proj: camera.proj,
            normal_matrix: Mat4::from_mat3(Mat3::from_mat4(camera.view).inverse().transpose()),
            viewport: Vec4::new(w, h, 1.0 / w, 1.0 / h),
            projection: Vec4::new(
                if ortho { 1.0 } else { 0.0 },
                1.0 / camera.proj.x_axis.x,
                1.0 / camera.proj.y_axis.y,
                0.0,
            ),
            ambient: Vec3::from(m.ambient).extend(0.0),
            diffuse: Vec3::from(m.diffuse).extend(0.0),
            specular: Vec3::from(m.specular).extend(m.shininess),
            background: Vec4::from(params.background),
            counts: UVec4::new(params.lights.len().min(MAX_LIGHTS) as u32, 0, 0, 0),
            mode: UVec4::new(normal_mode, flags, 0, 0),
            blur: Vec4::new(e.sigma, (3.0 * e.sigma).ceil(), e.sharpen, e.depth_threshold),
            curvature: Vec4::new((e.kernel / 2) as f32, e.curvature_scale, e.nz_min, nz_exponent),
            lobes: Vec4::new(e.diffuse.lambda, e.diffuse.alpha, e.specular.lambda, e.specular.alpha),
            radiance_scaling: Vec4::new(rs.alpha, rs.gamma, 0.0, 0.0),
            toon: Vec4::new(st.toon_levels as f32, st.toon_power, 0.0, 0.0),
            gooch_cool: Vec3::from(st.gooch_cool).extend(st.gooch_alpha),
            gooch_warm: Vec3::from(st.gooch_warm).extend(st.gooch_beta),
            depth_range: Vec4::new((centre_depth - bounds.radius).max(0.0), centre_depth + bounds.radius, 0.0, 0.0),
            derivative_smooth: taps(&smooth),
            derivative_diff: taps(&diff),
            light_direction,
            light_color,
        }
    }
}
