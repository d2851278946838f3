//! The values of every target at one pixel (`Renderer::probe_pixel`, the viewer's probe
//! under the cursor and its `probe X Y` step): the frame copies a 1x1 region of each
//! target it wrote into one small host-visible buffer (frame.rs's probe step), one slot of
//! `SLOT_BYTES` a target, instead of reading whole images back.

use crate::passes::gbuffer::{MESH_CURVATURE_FORMAT, NORMAL_DEPTH_FORMAT};
use crate::passes::shade::COLOR_FORMAT;
use ash::vk;

/// Bytes of the probe buffer per target: one RGBA32F texel (the largest format probed),
/// which keeps every slot's offset a multiple of each format's texel size.
pub const SLOT_BYTES: u64 = 16;
/// Targets a probe can read at most (frame::probed_targets lists at most 8).
pub const MAX_SLOTS: u64 = 12;

/// One target's value at the probed pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetValue {
    /// The target's name (targets.rs's TARGETS): normal_depth, enhanced, blurred, curvature,
    /// direction, mesh_curvature, color_linear, color.
    pub target: &'static str,
    /// Its channels as stored: 4 floats for RGBA32F, 1 for R32F, and for the RGBA8 sRGB
    /// colour the 4 codes 0 to 255 (as floats).
    pub channels: Vec<f32>,
}

/// Every target the frame wrote, at one pixel of the passes' resolution.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelValues {
    /// The pixel, from the top left, at the passes' resolution (N times the image's under
    /// `--supersample N`).
    pub pixel: (u32, u32),
    /// The targets in frame order (frame::probed_targets).
    pub values: Vec<TargetValue>,
}

impl PixelValues {
    /// The value of `target`, if the frame wrote it.
    pub fn get(&self, target: &str) -> Option<&[f32]> {
        self.values.iter().find(|v| v.target == target).map(|v| v.channels.as_slice())
    }

    /// One line a target: "normal_depth = (x, y, z, w)", floats printed exactly (the
    /// shortest text that reads back as the same f32).
    pub fn lines(&self) -> Vec<String> {
        self.values.iter().map(|v| format!("{} = ({})", v.target, join(&v.channels))).collect()
    }
}

impl std::fmt::Display for PixelValues {
    /// "probe (x, y): normal_depth = (...), enhanced = (...), ..."
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "probe ({}, {}): {}", self.pixel.0, self.pixel.1, self.lines().join(", "))
    }
}

fn join(channels: &[f32]) -> String {
    channels.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", ")
}

/// Decodes one slot of the probe buffer holding a texel of `format`.
pub fn decode(format: vk::Format, slot: &[u8]) -> Vec<f32> {
    let floats = |n: usize| bytemuck::pod_read_unaligned::<[f32; 4]>(&slot[..16])[..n].to_vec();
    match format {
        NORMAL_DEPTH_FORMAT => floats(4),
        MESH_CURVATURE_FORMAT => floats(1),
        COLOR_FORMAT => slot[..4].iter().map(|&b| b as f32).collect(),
        other => unreachable!("no probed target has format {other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_decode_by_format_and_print_exactly() {
        let mut slot = [0u8; 16];
        slot.copy_from_slice(bytemuck::cast_slice(&[0.1f32, -2.5, 1e-7, 3.0]));
        assert_eq!(decode(NORMAL_DEPTH_FORMAT, &slot), [0.1, -2.5, 1e-7, 3.0]);
        assert_eq!(decode(MESH_CURVATURE_FORMAT, &slot), [0.1]);
        let colour = [12u8, 200, 255, 0, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9, 9];
        assert_eq!(decode(COLOR_FORMAT, &colour), [12.0, 200.0, 255.0, 0.0]);
        let probe = PixelValues {
            pixel: (3, 4),
            values: vec![
                TargetValue { target: "normal_depth", channels: vec![0.1, -2.5, 1e-7, 3.0] },
                TargetValue { target: "mesh_curvature", channels: vec![0.25] },
            ],
        };
        assert_eq!(
            probe.to_string(),
            "probe (3, 4): normal_depth = (0.1, -2.5, 0.0000001, 3), mesh_curvature = (0.25)"
        );
        assert_eq!(probe.get("mesh_curvature"), Some(&[0.25f32][..]));
        assert_eq!(probe.get("blurred"), None);
    }
}
