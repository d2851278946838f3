//! Side-by-side figures: tiles in a grid, each with a text label above it, drawn with an
//! 8x8 bitmap font (font8x8) so no font file is needed.

use font8x8::UnicodeFonts;

/// One labelled image, RGBA8 rows top to bottom.
pub struct Tile {
    /// The label drawn over the tile.
    pub label: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA8 pixels, rows top to bottom.
    pub rgba: Vec<u8>,
}

const GAP: u32 = 6;
const TEXT_SCALE: u32 = 2;
const LABEL_HEIGHT: u32 = 8 * TEXT_SCALE + 10;

/// Lays `tiles` out in rows of `columns` on a white page and returns (width, height, RGBA8).
/// Tiles may differ in size; each cell takes the largest.
pub fn compose(tiles: &[Tile], columns: usize) -> (u32, u32, Vec<u8>) {
    let columns = columns.clamp(1, tiles.len().max(1));
    let rows = tiles.len().div_ceil(columns);
    let cell_w = tiles.iter().map(|t| t.width).max().unwrap_or(1);
    let cell_h = tiles.iter().map(|t| t.height).max().unwrap_or(1) + LABEL_HEIGHT;
    let width = GAP + columns as u32 * (cell_w + GAP);
    let height = GAP + rows as u32 * (cell_h + GAP);
    let mut page = vec![255u8; (width * height * 4) as usize];
    for (n, tile) in tiles.iter().enumerate() {
        let x0 = GAP + (n % columns) as u32 * (cell_w + GAP);
        let y0 = GAP + (n / columns) as u32 * (cell_h + GAP);
        draw_text(&mut page, width, x0 + 2, y0 + 4, &tile.label, cell_w.saturating_sub(4));
        for y in 0..tile.height {
            let src = (y * tile.width * 4) as usize;
            let dst = (((y0 + LABEL_HEIGHT + y) * width + x0) * 4) as usize;
            page[dst..dst + (tile.width * 4) as usize]
                .copy_from_slice(&tile.rgba[src..src + (tile.width * 4) as usize]);
        }
    }
    (width, height, page)
}

/// Draws `text` in black at (x, y), clipped to `max_width` pixels.
fn draw_text(page: &mut [u8], page_width: u32, x: u32, y: u32, text: &str, max_width: u32) {
    for (c, ch) in text.chars().enumerate() {
        let gx = x + c as u32 * 8 * TEXT_SCALE;
        if gx + 8 * TEXT_SCALE > x + max_width {
            break;
        }
        let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                for dy in 0..TEXT_SCALE {
                    for dx in 0..TEXT_SCALE {
                        let px = gx + col * TEXT_SCALE + dx;
                        let py = y + row as u32 * TEXT_SCALE + dy;
                        let k = ((py * page_width + px) * 4) as usize;
                        page[k..k + 3].copy_from_slice(&[0, 0, 0]);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_land_in_their_cells_under_their_labels() {
        let red = Tile { label: "A".into(), width: 40, height: 3, rgba: [255, 0, 0, 255].repeat(120) };
        let blue = Tile { label: "B".into(), width: 40, height: 3, rgba: [0, 0, 255, 255].repeat(120) };
        let (w, h, page) = compose(&[red, blue], 2);
        assert_eq!((w, h), (GAP + 2 * (40 + GAP), GAP + 3 + LABEL_HEIGHT + GAP));
        let at = |x: u32, y: u32| &page[((y * w + x) * 4) as usize..((y * w + x) * 4 + 3) as usize];
        assert_eq!(at(GAP, GAP + LABEL_HEIGHT), &[255, 0, 0]);
        assert_eq!(at(2 * GAP + 40, GAP + LABEL_HEIGHT), &[0, 0, 255]);
        // Some label pixels are black.
        assert!(page.chunks_exact(4).any(|p| p[..3] == [0, 0, 0]));
    }
}
