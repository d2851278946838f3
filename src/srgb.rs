//! Between linear light and sRGB codes: the transfer function (IEC 61966-2-1) the colour
//! target applies when it stores 8 bits, and the host-side encodes and decodes that match
//! it (8-bit and 16-bit PNG, supersampling, EXR from an 8-bit frame).

/// The sRGB transfer function (IEC 61966-2-1), linear [0, 1] to encoded [0, 1]; the
/// colour target applies the same one when it stores 8 bits.
pub fn srgb_encode(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The linear value an 8-bit sRGB code stands for (the inverse transfer function).
pub fn srgb8_to_linear(code: u8) -> f32 {
    let c = code as f64 / 255.0;
    (if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }) as f32
}

/// Linear RGBA from the 8-bit sRGB colour target (alpha is stored linearly, as the
/// target stores it). Exact for each code, but no finer than the 8-bit image: the stop-gap
/// until the frame reads back its colour before the 8-bit encode.
pub fn linear_from_srgb8(rgba: &[u8]) -> Vec<f32> {
    let table: Vec<f32> = (0..=255).map(srgb8_to_linear).collect();
    rgba.chunks_exact(4)
        .flat_map(|p| [table[p[0] as usize], table[p[1] as usize], table[p[2] as usize], p[3] as f32 / 255.0])
        .collect()
}

/// 16-bit RGBA from linear RGBA: colour clamped to [0, 1] and sRGB-encoded as the 8-bit
/// target encodes it, alpha stored linearly; each rounded to the nearest of 65535 steps.
pub fn srgb16_from_linear(rgba: &[f32]) -> Vec<u16> {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 65535.0).round() as u16;
    rgba.chunks_exact(4)
        .flat_map(|p| [q(srgb_encode(p[0])), q(srgb_encode(p[1])), q(srgb_encode(p[2])), q(p[3])])
        .collect()
}

/// 8-bit RGBA from linear RGBA: colour sRGB-encoded, alpha stored linearly, each rounded
/// to the nearest code (as the RGBA8 sRGB colour target stores them).
pub fn srgb8_from_linear(linear: &[f32]) -> Vec<u8> {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    linear
        .chunks_exact(4)
        .flat_map(|p| [q(srgb_encode(p[0])), q(srgb_encode(p[1])), q(srgb_encode(p[2])), q(p[3])])
        .collect()
}
