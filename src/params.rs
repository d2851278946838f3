//! Every user parameter in one place: its default, its allowed range, its parsing from
//! text and its validation. Values are validated here, once, where they enter; the passes
//! trust what they receive.

use crate::error::{Error, Result};
use crate::scene::{CameraParams, DirectionalLight, MAX_LIGHTS};
use glam::Vec3;

/// The largest image side gbshade accepts before asking the device (which may allow less).
pub const MAX_IMAGE_SIDE: u32 = 16384;
pub const DEFAULT_WIDTH: u32 = 800;
pub const DEFAULT_HEIGHT: u32 = 600;

/// Surface colours and the Blinn-Phong exponent (SPEC section 6).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Material {
    /// k_a L_a: the ambient term, linear RGB.
    pub ambient: [f32; 3],
    /// k_d, linear RGB.
    pub diffuse: [f32; 3],
    /// k_s, linear RGB.
    pub specular: [f32; 3],
    /// The Blinn-Phong exponent f.
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material { ambient: [0.08; 3], diffuse: [0.72; 3], specular: [0.25; 3], shininess: 40.0 }
    }
}

/// Everything one frame is rendered with.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RenderParams {
    pub width: u32,
    pub height: u32,
    pub camera: CameraParams,
    pub lights: Vec<DirectionalLight>,
    pub material: Material,
    /// Colour of pixels no triangle covers, linear RGB.
    pub background: [f32; 3],
}

impl Default for RenderParams {
    fn default() -> Self {
        RenderParams {
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            camera: CameraParams::default(),
            lights: vec![DirectionalLight::default()],
            material: Material::default(),
            background: [1.0; 3],
        }
    }
}

/// Checks `value` against [min, max], rejecting NaN and infinities; the error names the range.
pub fn check_range(name: &str, value: f32, min: f32, max: f32) -> Result<()> {
    if !value.is_finite() || value < min || value > max {
        return Err(Error::usage(format!("{name} is {value}; allowed: a number from {min} to {max}")));
    }
    Ok(())
}

fn check_color(name: &str, c: [f32; 3]) -> Result<()> {
    for v in c {
        check_range(name, v, 0.0, 1.0)?;
    }
    Ok(())
}

impl RenderParams {
    pub fn validate(&self) -> Result<()> {
        for (name, side) in [("image width", self.width), ("image height", self.height)] {
            if side == 0 || side > MAX_IMAGE_SIDE {
                return Err(Error::usage(format!("{name} is {side}; allowed: 1 to {MAX_IMAGE_SIDE} pixels")));
            }
        }
        let c = &self.camera;
        check_range("--yaw", c.yaw, -3600.0, 3600.0)?;
        check_range("--pitch", c.pitch, -89.0, 89.0)?;
        check_range("--zoom", c.zoom, 0.01, 100.0)?;
        check_range("field of view", c.fov_y, 1.0, 150.0)?;
        if self.lights.is_empty() || self.lights.len() > MAX_LIGHTS {
            return Err(Error::usage(format!("{} lights given; allowed: 1 to {MAX_LIGHTS}", self.lights.len())));
        }
        for light in &self.lights {
            let d = Vec3::from(light.direction);
            if !d.is_finite() || (d.length() - 1.0).abs() > 1e-3 {
                return Err(Error::usage(format!("light direction {:?} is not a unit vector", light.direction)));
            }
            for v in light.color {
                check_range("light colour", v, 0.0, 100.0)?;
            }
        }
        let m = &self.material;
        check_color("--ambient", m.ambient)?;
        check_color("--diffuse", m.diffuse)?;
        check_color("--specular", m.specular)?;
        check_range("--shininess", m.shininess, 1.0, 10000.0)?;
        check_color("--background", self.background)?;
        Ok(())
    }
}

/// Parses "WxH", as in `--size 800x600`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(|| format!("{text:?} is not WIDTHxHEIGHT (for example 800x600)"))?;
    let side = |s: &str| -> Result<u32, String> {
        let v: u32 = s.trim().parse().map_err(|_| format!("{s:?} is not a whole number of pixels"))?;
        if v == 0 || v > MAX_IMAGE_SIDE {
            return Err(format!("{v} pixels; allowed: 1 to {MAX_IMAGE_SIDE}"));
        }
        Ok(v)
    };
    Ok((side(w)?, side(h)?))
}

/// Parses "X,Y,Z" into three finite numbers.
pub fn parse_vec3(text: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("{text:?} is not three numbers X,Y,Z"));
    }
    let mut out = [0.0f32; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p.trim().parse().map_err(|_| format!("{p:?} is not a number"))?;
        if !o.is_finite() {
            return Err(format!("{p:?} is not a finite number"));
        }
    }
    Ok(out)
}

/// Parses a light direction "X,Y,Z" (toward the light, view space) into a unit vector.
pub fn parse_direction(text: &str) -> Result<[f32; 3], String> {
    let v = Vec3::from(parse_vec3(text)?);
    if v.length() < 1e-6 {
        return Err(format!("{text:?} has no direction (it is zero)"));
    }
    Ok(v.normalize().to_array())
}

/// Parses a finite number.
pub fn parse_finite(text: &str) -> Result<f32, String> {
    let v: f32 = text.trim().parse().map_err(|_| format!("{text:?} is not a number"))?;
    if !v.is_finite() {
        return Err(format!("{text:?} is not a finite number"));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        RenderParams::default().validate().unwrap();
    }

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("800x600"), Ok((800, 600)));
        assert!(parse_size("0x600").unwrap_err().contains("allowed"));
        assert!(parse_size("800").is_err());
    }

    #[test]
    fn nan_is_refused() {
        assert!(parse_finite("NaN").is_err());
        assert!(parse_vec3("1,inf,0").is_err());
        let mut p = RenderParams::default();
        p.camera.zoom = f32::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("allowed"));
    }
}
