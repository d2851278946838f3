//! Side-by-side figures: tiles in a grid, each with a text label above it, in DejaVu Sans
//! (the font the dejavu crate ships) rasterized with antialiasing by ab_glyph, so no font
//! file or system font is needed. A label that does not fit its tile's width is set
//! smaller, down to `MIN_PX`, then wrapped onto more lines: never clipped.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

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
/// Space left and right of a label inside its cell.
const PAD: u32 = 4;
/// The label size on tiles 300 pixels wide or more, pixels (the font's em).
pub const PREFERRED_PX: f32 = 18.0;
/// The smallest size a label is shrunk to before it is wrapped.
pub const MIN_PX: f32 = 11.0;

fn font() -> FontRef<'static> {
    FontRef::try_from_slice(dejavu::sans::regular()).expect("the dejavu crate ships a valid TrueType font")
}

/// How a label is set: its size and its lines.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelLayout {
    /// Font size, pixels.
    pub px: f32,
    /// The lines, top to bottom.
    pub lines: Vec<String>,
}

/// The advance width of `text` at `px`, with kerning.
pub fn text_width(text: &str, px: f32) -> f32 {
    let font = font();
    let scaled = font.as_scaled(PxScale::from(px));
    let mut width = 0.0;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    width
}

/// The size labels start from on cells `cell_w` wide: PREFERRED_PX from 300 pixels up,
/// smaller on narrower cells (a sixteenth of the width), never below MIN_PX.
fn start_px(cell_w: u32) -> f32 {
    (cell_w as f32 / 16.0).clamp(MIN_PX, PREFERRED_PX)
}

/// Sets `label` to fit `width` pixels: one line at the starting size if it fits, else one
/// line shrunk to fit (not below MIN_PX), else lines wrapped at spaces at MIN_PX (a word
/// wider than the line is broken between characters).
pub fn layout(label: &str, width: u32, start: f32) -> LabelLayout {
    let width = width.max(1) as f32;
    let full = text_width(label, start);
    if full <= width {
        return LabelLayout { px: start, lines: vec![label.to_string()] };
    }
    let shrunk = (start * width / full).floor();
    if shrunk >= MIN_PX && text_width(label, shrunk) <= width {
        return LabelLayout { px: shrunk, lines: vec![label.to_string()] };
    }
    let px = MIN_PX;
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in label.split_whitespace() {
        let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if text_width(&candidate, px) <= width {
            line = candidate;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        // The word alone, broken between characters where it is wider than the line.
        for c in word.chars() {
            let candidate = format!("{line}{c}");
            if !line.is_empty() && text_width(&candidate, px) > width {
                lines.push(std::mem::take(&mut line));
                line.push(c);
            } else {
                line = candidate;
            }
        }
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    LabelLayout { px, lines }
}

/// The height of one line at `px`: the font's ascent, descent and line gap.
fn line_height(px: f32) -> f32 {
    font().as_scaled(PxScale::from(px)).height().ceil()
}

/// The label strip's height for `layouts`: the tallest of them, plus a margin.
fn label_height(layouts: &[LabelLayout]) -> u32 {
    let tallest = layouts.iter().map(|l| line_height(l.px) * l.lines.len() as f32).fold(0.0, f32::max);
    tallest.ceil() as u32 + 8
}

/// Lays `tiles` out in rows of `columns` on a white page and returns (width, height, RGBA8).
/// Tiles may differ in size; each cell takes the largest.
pub fn compose(tiles: &[Tile], columns: usize) -> (u32, u32, Vec<u8>) {
    let columns = columns.clamp(1, tiles.len().max(1));
    let rows = tiles.len().div_ceil(columns);
    let cell_w = tiles.iter().map(|t| t.width).max().unwrap_or(1);
    let text_w = cell_w.saturating_sub(2 * PAD).max(1);
    let layouts: Vec<LabelLayout> = tiles.iter().map(|t| layout(&t.label, text_w, start_px(cell_w))).collect();
    let label_h = label_height(&layouts);
    let cell_h = tiles.iter().map(|t| t.height).max().unwrap_or(1) + label_h;
    let width = GAP + columns as u32 * (cell_w + GAP);
    let height = GAP + rows as u32 * (cell_h + GAP);
    let mut page = vec![255u8; (width * height * 4) as usize];
    for (n, (tile, layout)) in tiles.iter().zip(&layouts).enumerate() {
        let x0 = GAP + (n % columns) as u32 * (cell_w + GAP);
        let y0 = GAP + (n / columns) as u32 * (cell_h + GAP);
        let area = (x0 + PAD, y0 + 4, text_w, label_h - 4);
        draw_label(&mut page, width, layout, area);
        for y in 0..tile.height {
            let src = (y * tile.width * 4) as usize;
            let dst = (((y0 + label_h + y) * width + x0) * 4) as usize;
            page[dst..dst + (tile.width * 4) as usize]
                .copy_from_slice(&tile.rgba[src..src + (tile.width * 4) as usize]);
        }
    }
    (width, height, page)
}

/// Draws `layout` in near-black at the top left of `area` (x, y, width, height), each
/// glyph's coverage blended over the page; nothing outside `area` is touched.
fn draw_label(page: &mut [u8], page_width: u32, layout: &LabelLayout, area: (u32, u32, u32, u32)) {
    let font = font();
    let scale = PxScale::from(layout.px);
    let scaled = font.as_scaled(scale);
    let (ax, ay, aw, ah) = area;
    const INK: [f32; 3] = [20.0, 20.0, 20.0];
    for (row, line) in layout.lines.iter().enumerate() {
        let baseline = ay as f32 + row as f32 * scaled.height() + scaled.ascent();
        let mut x = ax as f32;
        let mut previous = None;
        for c in line.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                x += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, ab_glyph::point(x, baseline));
            x += scaled.h_advance(id);
            previous = Some(id);
            let Some(outline) = font.outline_glyph(glyph) else { continue };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let px = bounds.min.x as i64 + gx as i64;
                let py = bounds.min.y as i64 + gy as i64;
                let inside = px >= ax as i64 && py >= ay as i64 && px < (ax + aw) as i64 && py < (ay + ah) as i64;
                if !inside {
                    return;
                }
                let k = ((py as u32 * page_width + px as u32) * 4) as usize;
                let a = coverage.clamp(0.0, 1.0);
                for (ch, ink) in INK.iter().enumerate() {
                    let v = page[k + ch] as f32;
                    page[k + ch] = (v + (ink - v) * a).round() as u8;
                }
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label_area_ink(page: &[u8], w: u32, x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
        let mut n = 0;
        for y in y0..y1 {
            for x in x0..x1 {
                n += (page[((y * w + x) * 4) as usize] < 128) as usize;
            }
        }
        n
    }

    #[test]
    fn tiles_land_in_their_cells_under_their_labels() {
        let red = Tile { label: "A".into(), width: 40, height: 3, rgba: [255, 0, 0, 255].repeat(120) };
        let blue = Tile { label: "B".into(), width: 40, height: 3, rgba: [0, 0, 255, 255].repeat(120) };
        let (w, h, page) = compose(&[red, blue], 2);
        let label_h = h - 2 * GAP - 3;
        assert_eq!(w, GAP + 2 * (40 + GAP));
        let at = |x: u32, y: u32| &page[((y * w + x) * 4) as usize..((y * w + x) * 4 + 3) as usize];
        assert_eq!(at(GAP, GAP + label_h), &[255, 0, 0]);
        assert_eq!(at(2 * GAP + 40, GAP + label_h), &[0, 0, 255]);
        // Dark, antialiased label pixels: some near-black, some in between.
        assert!(page.chunks_exact(4).any(|p| p[0] < 40));
        assert!(page.chunks_exact(4).any(|p| p[0] > 60 && p[0] < 200 && p[0] == p[2]));
    }

    #[test]
    fn long_labels_shrink_then_wrap_and_lose_no_character() {
        let label = "GBS, scale first, sharpened normals (lambda_n = 2)";
        // Wide: one line at the preferred size.
        assert_eq!(layout(label, 2000, PREFERRED_PX), LabelLayout { px: PREFERRED_PX, lines: vec![label.into()] });
        // A little narrow: one line, smaller.
        let width = (text_width(label, PREFERRED_PX) * 0.8) as u32;
        let l = layout(label, width, PREFERRED_PX);
        assert!(l.lines.len() == 1 && l.px < PREFERRED_PX && l.px >= MIN_PX, "{l:?}");
        // Narrow: wrapped at MIN_PX; every line fits and the words are all there.
        for width in [120, 60, 12] {
            let l = layout(label, width, PREFERRED_PX);
            assert!(l.lines.len() > 1 && l.px == MIN_PX, "{width}: {l:?}");
            for line in &l.lines {
                assert!(text_width(line, l.px) <= width as f32 || line.chars().count() == 1, "{width}: {line:?}");
            }
            let joined: String = l.lines.concat();
            assert_eq!(joined.replace(' ', ""), label.replace(' ', ""), "{width}: {l:?}");
        }
    }

    #[test]
    fn a_long_label_on_a_small_tile_is_drawn_whole_inside_its_strip() {
        let label = "Blinn-Phong, GBS, kernel 5 (a long label)";
        let tile = Tile { label: label.into(), width: 80, height: 10, rgba: [128, 128, 128, 255].repeat(800) };
        let (w, h, page) = compose(&[tile], 1);
        let label_h = h - 2 * GAP - 10;
        let l = layout(label, 80 - 2 * PAD, start_px(80));
        assert!(l.lines.len() >= 3, "{l:?}");
        assert!(label_h as f32 >= l.lines.len() as f32 * line_height(l.px), "the strip holds every line");
        // Ink on every line's band, and none in the gaps around the cell.
        let line_h = line_height(l.px) as u32;
        for row in 0..l.lines.len() as u32 {
            let y = GAP + 4 + row * line_h;
            assert!(label_area_ink(&page, w, GAP, GAP + 80, y, y + line_h) > 5, "line {row} is not drawn");
        }
        assert_eq!(label_area_ink(&page, w, 0, GAP, 0, h), 0);
        assert_eq!(label_area_ink(&page, w, GAP + 80, w, 0, h), 0);
    }
}
