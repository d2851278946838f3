//! `--supersample N`: the frame renders at N times the width and height
//! (RenderParams::supersampled) and its linear colour is filtered down here, on the host,
//! to the requested size, then encoded to 8-bit sRGB as the colour target would (crate::srgb).

/// Box-filters linear RGBA (`width` x `height`, both multiples of `n`) down by `n` each
/// way: each output pixel is the mean of its n x n block in linear light, the colour
/// clamped to [0, 1] first (what the 8-bit target shows of each sample) and weighted by
/// alpha (premultiplied), so a transparent background does not darken the silhouette.
pub fn filter_down(linear: &[f32], width: u32, height: u32, n: u32) -> Vec<f32> {
    let n = n.max(1) as usize;
    let (w, h) = (width as usize / n, height as usize / n);
    let mut out = vec![0.0f32; w * h * 4];
    let samples = (n * n) as f32;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0.0f32; 4];
            for dy in 0..n {
                let row = (y * n + dy) * width as usize;
                for dx in 0..n {
                    let p = &linear[(row + x * n + dx) * 4..][..4];
                    let a = p[3].clamp(0.0, 1.0);
                    for c in 0..3 {
                        sum[c] += p[c].clamp(0.0, 1.0) * a;
                    }
                    sum[3] += a;
                }
            }
            let o = &mut out[(y * w + x) * 4..][..4];
            for c in 0..3 {
                o[c] = if sum[3] > 0.0 { sum[c] / sum[3] } else { 0.0 };
            }
            o[3] = sum[3] / samples;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::srgb::srgb8_from_linear;

    #[test]
    fn blocks_average_in_linear_light_weighted_by_alpha() {
        // One 2x2 block: black and white samples average to linear 0.5 (sRGB code 188, not
        // the 128 an average of the codes would give).
        let block = [[0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]];
        let linear: Vec<f32> = block.iter().flatten().copied().collect();
        let out = filter_down(&linear, 2, 2, 2);
        assert_eq!(out, vec![0.5, 0.5, 0.5, 1.0]);
        assert_eq!(srgb8_from_linear(&out), vec![188, 188, 188, 255]);
        // Half the block transparent (a background with alpha 0): the colour is the opaque
        // samples' colour and the alpha is their share; out-of-range colour is clamped.
        let edge = [[0.3, 0.6, 2.0, 1.0], [0.3, 0.6, 2.0, 1.0], [1.0, 1.0, 1.0, 0.0], [1.0, 1.0, 1.0, 0.0]];
        let linear: Vec<f32> = edge.iter().flatten().copied().collect();
        let out = filter_down(&linear, 2, 2, 2);
        assert!(
            (out[0] - 0.3).abs() < 1e-6 && (out[1] - 0.6).abs() < 1e-6 && out[2] == 1.0 && out[3] == 0.5,
            "{out:?}"
        );
    }

    #[test]
    fn each_output_pixel_reads_its_own_block() {
        // 4x2 image, n = 2: the left block is 0.2, the right 0.8.
        let mut linear = Vec::new();
        for _y in 0..2 {
            for x in 0..4 {
                let v = if x < 2 { 0.2 } else { 0.8 };
                linear.extend([v, v, v, 1.0]);
            }
        }
        let out = filter_down(&linear, 4, 2, 2);
        assert_eq!(out.len(), 8);
        assert!((out[0] - 0.2).abs() < 1e-6 && (out[4] - 0.8).abs() < 1e-6, "{out:?}");
    }
}
