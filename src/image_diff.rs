//! Two 8-bit images compared, for `gbshade diff` and `gbshade check`: FLIP's error map
//! (flip.rs) and its mean and percentiles, the share of pixels whose error is above a
//! threshold, and the largest difference of any channel, alpha included, in 1/255. Plain
//! values in, plain values out; reading the PNGs is the caller's (`read_png`).

use crate::error::{Error, Result};
use crate::flip::{self, ErrorMap};
use std::path::Path;

/// Pixels whose FLIP error is above this are counted in `Comparison::share_above` unless
/// the caller asks for another threshold: a difference a viewer sees at a glance.
pub const DEFAULT_THRESHOLD: f32 = 0.1;

/// An 8-bit RGBA image as read from a PNG.
pub struct Rgba8 {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Four bytes a pixel, rows downward.
    pub pixels: Vec<u8>,
}

/// What a comparison of two images found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Comparison {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// FLIP's mean over every pixel.
    pub mean: f64,
    /// FLIP's median (nearest rank).
    pub p50: f64,
    /// FLIP's 95th percentile.
    pub p95: f64,
    /// FLIP's 99th percentile.
    pub p99: f64,
    /// FLIP's largest value.
    pub max: f64,
    /// The threshold `share_above` counts against.
    pub threshold: f32,
    /// The share of pixels whose FLIP error is above `threshold`, in [0, 1].
    pub share_above: f64,
    /// The largest difference of any channel (R, G, B or A) at any pixel, in 1/255.
    pub max_channel_difference: u8,
    /// FLIP's error map (not serialized).
    #[serde(skip)]
    pub map: ErrorMap,
}

/// Reads a PNG (any bit depth or colour type) as 8-bit RGBA.
pub fn read_png(path: &Path) -> Result<Rgba8> {
    let image = image::ImageReader::open(path)
        .map_err(|e| Error::io(path, e))?
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(|e| Error::Output(format!("{}: not an image gbshade can read: {e}", path.display())))?;
    let rgba = image.to_rgba8();
    Ok(Rgba8 { width: rgba.width(), height: rgba.height(), pixels: rgba.into_raw() })
}

/// Compares `reference` with `test`. Images of different sizes are refused (a usage
/// error naming both sizes): FLIP compares pixel with pixel.
pub fn compare(reference: &Rgba8, test: &Rgba8, threshold: f32) -> Result<Comparison> {
    if (reference.width, reference.height) != (test.width, test.height) {
        return Err(Error::usage(format!(
            "the images differ in size: {}x{} and {}x{}; diff compares images of one size",
            reference.width, reference.height, test.width, test.height
        )));
    }
    let map = flip::error_map_rgba(&reference.pixels, &test.pixels, reference.width, reference.height)
        .map_err(Error::usage)?;
    let (mean, sorted) = map.mean_and_sorted();
    let max_channel_difference =
        reference.pixels.iter().zip(&test.pixels).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    Ok(Comparison {
        width: reference.width,
        height: reference.height,
        mean,
        p50: flip::percentile(&sorted, 0.50),
        p95: flip::percentile(&sorted, 0.95),
        p99: flip::percentile(&sorted, 0.99),
        max: flip::percentile(&sorted, 1.0),
        threshold,
        share_above: map.share_above(threshold),
        max_channel_difference,
        map,
    })
}

impl Comparison {
    /// FLIP's heat map of the comparison as RGBA (opaque), for a PNG.
    pub fn heat_map_rgba(&self) -> Vec<u8> {
        self.map.heat_map_rgb().chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect()
    }

    /// The figures on one line each, for a terminal.
    pub fn text(&self) -> String {
        format!(
            "{}x{} pixels\nFLIP mean {:.6}  p50 {:.6}  p95 {:.6}  p99 {:.6}  max {:.6}\n\
             pixels with FLIP above {}: {:.4} %\nlargest channel difference: {}/255\n",
            self.width,
            self.height,
            self.mean,
            self.p50,
            self.p95,
            self.p99,
            self.max,
            self.threshold,
            100.0 * self.share_above,
            self.max_channel_difference
        )
    }

    /// Which of the bounds the comparison exceeds, each as "FLIP mean 0.02 > 0.01".
    pub fn exceeded(&self, max_mean: Option<f64>, max_p99: Option<f64>) -> Vec<String> {
        let mut over = Vec::new();
        if let Some(bound) = max_mean.filter(|&b| self.mean > b) {
            over.push(format!("FLIP mean {:.6} > {bound} (--max-mean)", self.mean));
        }
        if let Some(bound) = max_p99.filter(|&b| self.p99 > b) {
            over.push(format!("FLIP p99 {:.6} > {bound} (--max-p99)", self.p99));
        }
        over
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 4]) -> Rgba8 {
        let pixels = (0..height).flat_map(|y| (0..width).map(move |x| (x, y))).flat_map(|(x, y)| f(x, y)).collect();
        Rgba8 { width, height, pixels }
    }

    /// Identical images: every figure 0 (catches a comparison of the reference with a
    /// blank image, or the channel difference counting from 0 instead of between images).
    #[test]
    fn identical_images_give_zero() {
        let a = image(40, 30, |x, y| [(x * 6) as u8, (y * 8) as u8, 90, 255]);
        let c = compare(&a, &a, DEFAULT_THRESHOLD).unwrap();
        assert_eq!((c.mean, c.p99, c.max, c.share_above, c.max_channel_difference), (0.0, 0.0, 0.0, 0.0, 0));
        assert!(c.exceeded(Some(0.0), Some(0.0)).is_empty());
    }

    /// One pixel's red off by 7 and one alpha off by 9: the largest channel difference is
    /// the alpha's 9 (catches alpha left out, or the first channel's difference alone).
    #[test]
    fn the_largest_channel_difference_counts_every_channel() {
        let a = image(8, 8, |_, _| [100, 100, 100, 200]);
        let mut b = image(8, 8, |_, _| [100, 100, 100, 200]);
        b.pixels[0] = 107;
        b.pixels[4 * 9 + 3] = 209;
        let c = compare(&a, &b, DEFAULT_THRESHOLD).unwrap();
        assert_eq!(c.max_channel_difference, 9);
        assert!(c.max > 0.0, "the red difference shows in FLIP");
    }

    /// A bound is reported only when exceeded, each by name (catches `>=` for `>` on an
    /// equal figure, and the two bounds swapped).
    #[test]
    fn bounds_name_what_they_exceed() {
        let a = image(16, 16, |x, _| if x < 8 { [0, 0, 0, 255] } else { [255, 255, 255, 255] });
        let b = image(16, 16, |x, _| if x < 9 { [0, 0, 0, 255] } else { [255, 255, 255, 255] });
        let c = compare(&a, &b, DEFAULT_THRESHOLD).unwrap();
        assert!(c.mean > 0.0 && c.p99 > c.mean, "{c:?}");
        assert!(c.exceeded(Some(c.mean), Some(c.p99)).is_empty());
        let over = c.exceeded(Some(c.mean / 2.0), None);
        assert!(over.len() == 1 && over[0].contains("mean") && over[0].contains("--max-mean"), "{over:?}");
        let over = c.exceeded(None, Some(c.p99 / 2.0));
        assert!(over.len() == 1 && over[0].contains("p99") && over[0].contains("--max-p99"), "{over:?}");
    }

    /// Images of two sizes are refused with both sizes named.
    #[test]
    fn sizes_must_agree() {
        let e = compare(&image(4, 3, |_, _| [0; 4]), &image(3, 4, |_, _| [0; 4]), 0.1).unwrap_err();
        assert!(e.is_usage() && e.to_string().contains("4x3 and 3x4"), "{e}");
    }
}
