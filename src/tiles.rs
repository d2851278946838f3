//! Tiled rendering: where each tile of a frame lies (its core, the pixels it contributes,
//! and its rectangle, the core grown by the halo the techniques read, techniques::tile_halo,
//! and clipped to the frame), whether a planned frame needs tiles and how large they can be
//! in a memory budget (`tile_for`), and the whole frame assembled on the host from the
//! tiles' cores and times (`Whole`). The renderer (renderer.rs) draws each rectangle with
//! the sub-frustum of the whole camera (scene::camera::sub_frustum).

use crate::error::{Error, Result};
use crate::gpu::timing::FrameTimes;
use crate::gpu::TimingReport;
use crate::params::{FrameNeeds, Planned, PostShading};
use crate::targets::Targets;
use crate::techniques;

/// A rectangle of pixels, rows downward.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
}

/// One tile of a frame, in the passes' pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Tile {
    /// The pixels this tile contributes to the image.
    pub core: Rect,
    /// What it renders: the core and the halo around it, within the frame.
    pub rect: Rect,
}

/// The tiles of a `width` x `height` frame (the passes' pixels) with cores of `core` pixels
/// (the last column and row of tiles smaller where the size does not divide) and a halo of
/// `halo` pixels, row by row. `align`: every rectangle's origin and the halo are multiples
/// of it (`--supersample` N, so each tile filters down by itself); `core` must be too.
pub fn layout(width: u32, height: u32, core: [u32; 2], halo: u32, align: u32) -> Vec<Tile> {
    let align = align.max(1);
    let halo = halo.div_ceil(align) * align;
    let (cw, ch) = (core[0].max(1), core[1].max(1));
    let mut tiles = Vec::new();
    for y in (0..height).step_by(ch as usize) {
        for x in (0..width).step_by(cw as usize) {
            let core = Rect { x, y, width: cw.min(width - x), height: ch.min(height - y) };
            let (x0, y0) = (x.saturating_sub(halo), y.saturating_sub(halo));
            let (x1, y1) = ((x + core.width + halo).min(width), (y + core.height + halo).min(height));
            tiles.push(Tile { core, rect: Rect { x: x0, y: y0, width: x1 - x0, height: y1 - y0 } });
        }
    }
    tiles
}

/// The largest square-ish core (output pixels, a multiple of 64 where it can be) whose
/// tiles of `bytes_per_pixel` bytes (the passes' pixels, `n` x `n` a output pixel), with
/// their halo, fit in `budget` bytes; None when even a 64 x 64 core does not.
pub fn core_that_fits(bytes_per_pixel: u64, n: u32, halo: u32, budget: u64) -> Option<[u32; 2]> {
    let fits = |side: u32| {
        let inner = (side * n + 2 * halo) as u64;
        inner * inner * bytes_per_pixel <= budget
    };
    if !fits(64) {
        return None;
    }
    let mut side = 64;
    while side < 16384 && fits(side * 2) {
        side *= 2;
    }
    // Refine between side and 2 side by steps of 64.
    while side + 64 <= 16384 && fits(side + 64) {
        side += 64;
    }
    Some([side, side])
}

/// Copies `tile`'s core from `piece` (the tile's rectangle `from`, `channels` values a
/// pixel, scaled down by `n`: the rectangles are in the passes' pixels, the piece and the
/// image in pixels `n` times larger) into `image`, `image_width` pixels wide.
pub fn place<T: Copy>(image: &mut [T], image_width: u32, piece: &[T], tile: &Tile, channels: usize, n: u32) {
    let n = n.max(1);
    let (core, from) = (tile.core, tile.rect);
    let piece_width = (from.width / n) as usize;
    let (dx, dy) = (((core.x - from.x) / n) as usize, ((core.y - from.y) / n) as usize);
    let (cw, ch) = ((core.width / n) as usize, (core.height / n) as usize);
    for row in 0..ch {
        let src = ((dy + row) * piece_width + dx) * channels;
        let dst = (((core.y / n) as usize + row) * image_width as usize + (core.x / n) as usize) * channels;
        image[dst..dst + cw * channels].copy_from_slice(&piece[src..src + cw * channels]);
    }
}

/// The tile size (output pixels) the frame `planned` renders with: `--tile` when given;
/// else none when the whole frame's targets and `other` bytes fit `budget`, else the
/// largest core whose tiles fit (an error when not even 64 x 64 does).
pub fn tile_for(planned: &Planned, other: u64, budget: u64) -> Result<Option<[u32; 2]>> {
    let (tile, needs) = (planned.outer.tile, &planned.needs);
    if tile != [0, 0] {
        return Ok(Some(tile));
    }
    if Targets::bytes(planned.inner.width, planned.inner.height, needs) + other <= budget {
        return Ok(None);
    }
    if matches!(needs.plan.post_shading, Some(PostShading::Gradient { .. })) {
        return Err(Error::Memory(format!(
            "the frame does not fit in {:.0} MiB of GPU memory, and {}",
            budget as f64 / (1u64 << 20) as f64,
            crate::params::GRADIENT_UNTILED
        )));
    }
    let room = budget.saturating_sub(other + Targets::bytes(0, 0, needs));
    let halo = techniques::tile_halo(&needs.plan);
    match core_that_fits(Targets::bytes_per_pixel(needs), planned.n, halo, room) {
        Some(core) => Ok(Some(core)),
        None => Err(Error::Memory(format!(
            "not even 64x64 tiles of this frame fit in {:.0} MiB of GPU memory",
            budget as f64 / (1u64 << 20) as f64
        ))),
    }
}

/// The bytes the targets of a `width` x `height` frame (the passes' pixels) with `needs`
/// take, or those of its largest tile when it renders in tiles of `tile` output pixels.
pub fn largest_bytes(width: u32, height: u32, n: u32, needs: &FrameNeeds, tile: Option<[u32; 2]>) -> u64 {
    match tile {
        None => Targets::bytes(width, height, needs),
        Some(core) => layout(width, height, [core[0] * n, core[1] * n], techniques::tile_halo(&needs.plan), n)
            .iter()
            .map(|t| Targets::bytes(t.rect.width, t.rect.height, needs))
            .max()
            .unwrap_or(0),
    }
}

/// One tile of a tiled frame and its GPU times.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TileTimes {
    /// Where it lies, in the passes' pixels.
    pub tile: Tile,
    /// Its passes' and its frame's GPU milliseconds over the measured frames.
    pub timings: TimingReport,
}

/// Channels of each float buffer a tiled frame assembles (`Whole::floats`), and whether it
/// is at the output's size (filtered down by N) rather than the passes': the linear
/// colour, the G-buffer, n', n_s, the curvature, its direction, the mesh's curvature and
/// the post-shading stage's radiance.
const FLOATS: [(usize, bool); 8] =
    [(4, true), (4, false), (4, false), (4, false), (4, false), (4, false), (1, false), (4, false)];

/// A tiled frame being assembled on the host: each tile's core copied into images of the
/// whole frame (the colour, 4 bytes an output pixel; the float buffers the tiles read
/// back, each made on the first tile that has it), the tiles' times summed.
pub struct Whole {
    /// RGBA8 of the whole output image.
    pub color: Vec<u8>,
    /// The float buffers, in `FLOATS`' order.
    pub floats: [Option<Vec<f32>>; 8],
    /// Each measured frame's times summed over the tiles (no one frame's timestamps: each
    /// tile's are in the trace).
    pub summed: Vec<FrameTimes>,
    /// Each measured frame's wall milliseconds summed over the tiles.
    pub wall_ms: Vec<f64>,
    /// Each tile's own times.
    pub tiles: Vec<TileTimes>,
    outer: [u32; 2],
    inner: [u32; 2],
    n: u32,
}

impl Whole {
    /// An empty frame of `outer` output pixels, rendered at `inner` (N = `n` times as many
    /// each way), `frames` measured frames a tile.
    pub fn new(outer: [u32; 2], inner: [u32; 2], n: u32, frames: u32) -> Whole {
        Whole {
            color: vec![0u8; outer[0] as usize * outer[1] as usize * 4],
            floats: Default::default(),
            summed: Vec::new(),
            wall_ms: vec![0.0; frames as usize],
            tiles: Vec::new(),
            outer,
            inner,
            n,
        }
    }

    /// Adds one rendered tile: its colour, its float buffers (in `FLOATS`' order), its
    /// measured frames' times and wall milliseconds, and its report.
    pub fn add(
        &mut self,
        tile: &Tile,
        color: &[u8],
        floats: [&Option<Vec<f32>>; 8],
        frame_times: &[FrameTimes],
        wall_ms: &[f64],
        timings: &TimingReport,
    ) {
        let n = self.n;
        place(&mut self.color, self.outer[0], color, tile, 4, n);
        for ((whole, part), (channels, output)) in self.floats.iter_mut().zip(floats).zip(FLOATS) {
            if let Some(part) = part {
                let ([width, height], scale) = if output { (self.outer, n) } else { (self.inner, 1) };
                let whole = whole.get_or_insert_with(|| vec![0.0; width as usize * height as usize * channels]);
                place(whole, width, part, tile, channels, scale);
            }
        }
        if self.summed.is_empty() {
            self.summed = frame_times.iter().map(|f| FrameTimes { ticks: None, ..f.clone() }).collect();
        } else {
            for (sum, frame) in self.summed.iter_mut().zip(frame_times) {
                sum.frame_ms += frame.frame_ms;
                for (s, p) in sum.passes.iter_mut().zip(&frame.passes) {
                    s.ms += p.ms;
                    // --stats: the tiles' work, halos included.
                    if let (Some(total), Some(tile)) = (s.counters.as_mut(), p.counters) {
                        *total += tile;
                    }
                }
            }
        }
        for (sum, ms) in self.wall_ms.iter_mut().zip(wall_ms) {
            *sum += ms;
        }
        self.tiles.push(TileTimes { tile: *tile, timings: timings.clone() });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_frame_once_with_their_halo_inside_it() {
        let (w, h) = (203, 151);
        let tiles = layout(w, h, [70, 50], 6, 1);
        assert_eq!(tiles.len(), 3 * 4);
        let mut covered = vec![0u8; (w * h) as usize];
        for t in &tiles {
            for y in t.core.y..t.core.y + t.core.height {
                for x in t.core.x..t.core.x + t.core.width {
                    covered[(y * w + x) as usize] += 1;
                }
            }
            // The halo is 6 wide wherever the frame leaves room for it.
            assert_eq!(t.rect.x, t.core.x.saturating_sub(6));
            assert_eq!(t.rect.x + t.rect.width, (t.core.x + t.core.width + 6).min(w));
            assert_eq!(t.rect.y + t.rect.height, (t.core.y + t.core.height + 6).min(h));
        }
        assert!(covered.iter().all(|&c| c == 1));
        // Aligned for --supersample 2: origins and halo even.
        for t in layout(200, 100, [60, 40], 5, 2) {
            assert!(t.rect.x % 2 == 0 && t.rect.y % 2 == 0 && t.rect.width % 2 == 0);
            assert!(t.core.x - t.rect.x == 6 || t.rect.x == 0);
        }
    }

    #[test]
    fn place_copies_the_core_only() {
        let tile =
            Tile { core: Rect { x: 2, y: 1, width: 2, height: 1 }, rect: Rect { x: 1, y: 0, width: 4, height: 3 } };
        let piece: Vec<u32> = (0..12).collect();
        let mut image = vec![99u32; 6 * 3];
        place(&mut image, 6, &piece, &tile, 1, 1);
        // Piece row 1, columns 1 and 2 (values 5, 6) land at image (2, 1) and (3, 1).
        assert_eq!(&image[6..12], &[99, 99, 5, 6, 99, 99]);
        assert_eq!(image.iter().filter(|&&v| v != 99).count(), 2);
    }

    #[test]
    fn the_core_that_fits_fits() {
        let core = core_that_fits(96, 1, 8, 256 << 20).unwrap();
        let side = (core[0] + 16) as u64;
        assert!(side * side * 96 <= 256 << 20 && (side + 64) * (side + 64) * 96 > 256 << 20);
        assert_eq!(core_that_fits(96, 1, 8, 1000), None);
    }
}
