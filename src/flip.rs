//! NVIDIA's FLIP between two 8-bit sRGB images (the `nv-flip` crate, the bindings wgpu's
//! image tests use): a per-pixel perceptual error in [0, 1], summarised by its mean over
//! the image and its percentiles. `--lod auto` holds a simplified mesh to it.
//!
//! FLIP models a viewer at `nv_flip::DEFAULT_PIXELS_PER_DEGREE` (67 pixels a degree: a
//! 0.7 m viewing distance from a 31.6 inch 4K monitor). Plain values in, plain values out.

/// The error map of one comparison, one value a pixel, rows downward.
#[derive(Clone, Debug)]
pub struct ErrorMap {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// FLIP's error per pixel, in [0, 1].
    pub values: Vec<f32>,
}

/// What a comparison's error map adds up to.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct FlipSummary {
    /// The mean over every pixel of the image.
    pub mean: f64,
    /// The 99th percentile (nearest rank over the sorted values).
    pub p99: f64,
    /// The largest value.
    pub max: f64,
}

impl FlipSummary {
    /// No difference at all.
    pub const ZERO: FlipSummary = FlipSummary { mean: 0.0, p99: 0.0, max: 0.0 };

    /// Whether both the mean and the 99th percentile are at most `bound`'s.
    pub fn within(&self, bound: &FlipSummary) -> bool {
        self.mean <= bound.mean && self.p99 <= bound.p99
    }
}

/// The RGB bytes of `rgba` (four bytes a pixel).
fn rgb_of(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
}

/// FLIP's error map between `reference` and `test`, both `width` x `height` 8-bit sRGB
/// with four bytes a pixel (alpha ignored). Errors when the sizes disagree.
pub fn error_map_rgba(reference: &[u8], test: &[u8], width: u32, height: u32) -> Result<ErrorMap, String> {
    let pixels = width as usize * height as usize;
    if pixels == 0 {
        return Err("FLIP needs an image of one pixel or more".into());
    }
    if reference.len() != pixels * 4 || test.len() != pixels * 4 {
        return Err(format!(
            "FLIP compares two {width}x{height} RGBA images ({} bytes each); got {} and {} bytes",
            pixels * 4,
            reference.len(),
            test.len()
        ));
    }
    error_map_rgb(&rgb_of(reference), &rgb_of(test), width, height)
}

/// FLIP's error map between two `width` x `height` images of three bytes a pixel (sRGB).
pub fn error_map_rgb(reference: &[u8], test: &[u8], width: u32, height: u32) -> Result<ErrorMap, String> {
    let pixels = width as usize * height as usize;
    if pixels == 0 || reference.len() != pixels * 3 || test.len() != pixels * 3 {
        return Err(format!(
            "FLIP compares two {width}x{height} RGB images ({} bytes each); got {} and {} bytes",
            pixels * 3,
            reference.len(),
            test.len()
        ));
    }
    let a = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let b = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let map = nv_flip::flip(a, b, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    Ok(ErrorMap { width, height, values: map.to_vec() })
}

impl ErrorMap {
    /// The mean, 99th percentile and largest value.
    pub fn summary(&self) -> FlipSummary {
        let n = self.values.len();
        if n == 0 {
            return FlipSummary::ZERO;
        }
        let (mean, sorted) = self.mean_and_sorted();
        FlipSummary { mean, p99: percentile(&sorted, 0.99), max: sorted[n - 1] as f64 }
    }

    /// The errors' mean and the errors in ascending order (for `percentile`).
    pub fn mean_and_sorted(&self) -> (f64, Vec<f32>) {
        let mean = self.values.iter().map(|&v| v as f64).sum::<f64>() / self.values.len().max(1) as f64;
        let mut sorted = self.values.clone();
        sorted.sort_by(f32::total_cmp);
        (mean, sorted)
    }

    /// The share of pixels whose error is above `threshold`.
    pub fn share_above(&self, threshold: f32) -> f64 {
        if self.values.is_empty() {
            return 0.0;
        }
        self.values.iter().filter(|&&v| v > threshold).count() as f64 / self.values.len() as f64
    }

    /// The map as an RGB heat map (FLIP's magma colour map: black where nothing changed,
    /// through purple and orange to pale yellow at 1), three bytes a pixel.
    pub fn heat_map_rgb(&self) -> Vec<u8> {
        let map = nv_flip::FlipImageFloat::with_data(self.width, self.height, &self.values);
        map.apply_color_lut(&nv_flip::magma_lut()).to_vec()
    }
}

/// Pixels around the rectangle where two images differ that `summary_of_change` compares
/// too: FLIP's widest filter at 67 pixels a degree reaches about 10 pixels, so beyond this
/// margin both images' neighbourhoods are the same pixels and FLIP's error is exactly 0.
pub const CHANGE_MARGIN: u32 = 40;

/// FLIP's summary over the whole of two `width` x `height` RGBA images, computed on the
/// rectangle where they differ widened by `CHANGE_MARGIN` (every pixel outside it has an
/// error of 0, counted as such in the mean and the percentile): the same figures as
/// `error_map_rgba(..).summary()` at the cost of the part that changed.
pub fn summary_of_change(reference: &[u8], test: &[u8], width: u32, height: u32) -> Result<FlipSummary, String> {
    let pixels = width as usize * height as usize;
    if pixels == 0 || reference.len() != pixels * 4 || test.len() != pixels * 4 {
        return error_map_rgba(reference, test, width, height).map(|m| m.summary());
    }
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0u32, 0u32);
    for y in 0..height {
        let row = y as usize * width as usize * 4;
        for x in 0..width {
            let i = row + x as usize * 4;
            if reference[i..i + 3] != test[i..i + 3] {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    if x0 == u32::MAX {
        return Ok(FlipSummary::ZERO);
    }
    let (x0, y0) = (x0.saturating_sub(CHANGE_MARGIN), y0.saturating_sub(CHANGE_MARGIN));
    let (x1, y1) = ((x1 + CHANGE_MARGIN).min(width - 1), (y1 + CHANGE_MARGIN).min(height - 1));
    let (cw, ch) = (x1 - x0 + 1, y1 - y0 + 1);
    let crop = |img: &[u8]| -> Vec<u8> {
        let mut out = Vec::with_capacity(cw as usize * ch as usize * 3);
        for y in y0..=y1 {
            let row = y as usize * width as usize * 4;
            for x in x0..=x1 {
                let i = row + x as usize * 4;
                out.extend_from_slice(&img[i..i + 3]);
            }
        }
        out
    };
    let map = error_map_rgb(&crop(reference), &crop(test), cw, ch)?;
    let mut sorted = map.values;
    sorted.sort_by(f32::total_cmp);
    let outside = pixels - sorted.len();
    let mean = sorted.iter().map(|&v| v as f64).sum::<f64>() / pixels as f64;
    // The whole image's nearest rank, with `outside` zeros ahead of the crop's values.
    let rank = ((pixels as f64 * 0.99).ceil() as usize).clamp(1, pixels);
    let p99 = if rank <= outside { 0.0 } else { sorted[rank - outside - 1] as f64 };
    Ok(FlipSummary { mean, p99, max: sorted.last().map_or(0.0, |&v| v as f64) })
}

/// The nearest-rank `q` quantile (0 < q <= 1) of ascending `sorted` (not empty).
pub fn percentile(sorted: &[f32], q: f64) -> f64 {
    let n = sorted.len();
    let rank = ((n as f64 * q).ceil() as usize).clamp(1, n);
    sorted[rank - 1] as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(width: u32, height: u32, shift: u32) -> Vec<u8> {
        let mut out = Vec::new();
        for y in 0..height {
            for x in 0..width {
                let v = if ((x + shift) / 4 + y / 4) % 2 == 0 { 230 } else { 20 };
                out.extend_from_slice(&[v, v, v, 255]);
            }
        }
        out
    }

    #[test]
    fn identical_images_differ_by_nothing() {
        let a = checker(32, 24, 0);
        let map = error_map_rgba(&a, &a, 32, 24).unwrap();
        assert_eq!(map.summary(), FlipSummary::ZERO);
        assert_eq!(map.share_above(0.0), 0.0);
    }

    #[test]
    fn a_shift_shows_where_the_edges_moved() {
        // A checkerboard moved by one pixel changes the pixels beside its vertical edges
        // (every fourth column) and none far from them: the map is large there, small
        // elsewhere. (Catches a map compared against itself, or rows and columns swapped.)
        let (a, b) = (checker(32, 24, 0), checker(32, 24, 1));
        let map = error_map_rgba(&a, &b, 32, 24).unwrap();
        let s = map.summary();
        assert!(s.mean > 0.05 && s.p99 > 0.5, "{s:?}");
        let column_mean = |x: u32| (0..24).map(|y| map.values[(y * 32 + x) as usize]).sum::<f32>() / 24.0;
        // Edges of the unshifted board fall between columns 3|4, 7|8, ...; the shifted board's
        // between 2|3, 6|7: column 3 changed value, column 5 lies two pixels from every edge.
        assert!(column_mean(3) > 2.0 * column_mean(5), "{} vs {}", column_mean(3), column_mean(5));
    }

    /// The cropped summary is the whole image's (catches a mean over the crop's pixels
    /// instead of the image's, a percentile that forgets the zeros outside, or a margin
    /// narrower than FLIP's filters).
    #[test]
    fn the_change_alone_gives_the_whole_images_figures() {
        let (w, h) = (160u32, 120u32);
        let disc = |cx: f32, cy: f32| -> Vec<u8> {
            let mut out = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    let d = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt();
                    let v = if d < 20.0 { (200.0 - 4.0 * d) as u8 } else { 30 };
                    out.extend_from_slice(&[v, v / 2, 255 - v, 255]);
                }
            }
            out
        };
        for (a, b) in [(disc(60.0, 50.0), disc(61.0, 50.0)), (disc(20.0, 20.0), disc(21.5, 19.0))] {
            let whole = error_map_rgba(&a, &b, w, h).unwrap().summary();
            let part = summary_of_change(&a, &b, w, h).unwrap();
            assert!((whole.mean - part.mean).abs() < 1e-7, "{whole:?} vs {part:?}");
            assert_eq!((whole.p99, whole.max), (part.p99, part.max), "{whole:?} vs {part:?}");
            assert!(whole.mean > 0.0);
        }
        assert_eq!(summary_of_change(&disc(5.0, 5.0), &disc(5.0, 5.0), w, h).unwrap(), FlipSummary::ZERO);
    }

    #[test]
    fn sizes_must_agree() {
        assert!(error_map_rgba(&[0; 16], &[0; 12], 2, 2).unwrap_err().contains("2x2"));
        assert!(error_map_rgba(&[], &[], 0, 0).is_err());
    }

    #[test]
    fn percentile_is_nearest_rank() {
        let v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[5.0], 0.99), 5.0);
    }
}
