//! The default background: a shape's silhouette stands out against it in every lighting
//! style, its lit edges (near white) and its unlit ones (near the ambient term) alike.
//! Measured as the CIE L* difference between each silhouette pixel (a covered pixel next
//! to an uncovered one) and the background.

use crate::common;

use gbshade::params::{RenderParams, Style};
use gbshade::scene::builtin;
use gbshade::srgb::srgb8_to_linear;

fn lightness(rgb: [f32; 3]) -> f32 {
    let y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
    if y > 216.0 / 24389.0 {
        116.0 * y.cbrt() - 16.0
    } else {
        y * 24389.0 / 27.0
    }
}

/// The |L*| differences between each silhouette pixel and `background`.
fn silhouette_contrast(out: &gbshade::RenderOutput, background: [f32; 3]) -> Vec<f32> {
    let g = out.normal_depth.as_ref().unwrap();
    let (w, h) = (out.width as i32, out.height as i32);
    let covered = |x: i32, y: i32| x >= 0 && y >= 0 && x < w && y < h && g[4 * (y * w + x) as usize + 3] > 0.0;
    let l_bg = lightness(background);
    let mut out_l = Vec::new();
    for y in 0..h {
        for x in 0..w {
            if covered(x, y) && [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| !covered(x + dx, y + dy)) {
                let c = common::color_at(out, x as u32, y as u32);
                let rgb = [srgb8_to_linear(c[0]), srgb8_to_linear(c[1]), srgb8_to_linear(c[2])];
                out_l.push((lightness(rgb) - l_bg).abs());
            }
        }
    }
    out_l
}

/// The share of silhouette pixels of `styles` on two models whose lightness is within
/// 10 L* of `background` (about where an edge stops reading).
fn lost_share(renderer: &mut gbshade::Renderer, background: [f32; 3], styles: &[Style]) -> f32 {
    let (mut lost, mut all) = (0usize, 0usize);
    for model in ["relief", "sphere"] {
        let mesh = builtin::by_name(model).unwrap();
        for &style in styles {
            let mut p = RenderParams {
                width: 160,
                height: 120,
                background: [background[0], background[1], background[2], 1.0],
                ..Default::default()
            };
            p.style.style = style;
            let out = common::render(renderer, &mesh, &p);
            let c = silhouette_contrast(&out, background);
            lost += c.iter().filter(|&&d| d < 10.0).count();
            all += c.len();
        }
    }
    lost as f32 / all as f32
}

/// Measured (160x120, relief and sphere), lost against the default / against white:
/// Blinn-Phong 9.3 % / 4.2 %, toon 0.0 % / 6.0 %, Gooch 4.6 % / 20.1 %; all three pooled
/// 4.6 % / 10.1 %. Gooch's default light comes from the side (params::default_lights), so
/// its silhouette away from the light takes the full cool tone (L* 48.6, the background
/// 49.5): pooled, grey beat white 4.2 to 1 under the frontal light and 2.2 to 1 now. Each
/// style is held on its own, so one style's loss cannot hide behind another's.
#[test]
fn the_default_background_keeps_every_styles_silhouette_visible() {
    let mut renderer = common::renderer();
    let default = RenderParams::default().background;
    assert_eq!(default[3], 1.0, "opaque");
    let grey = [default[0], default[1], default[2]];
    let styles = [Style::Phong, Style::Toon, Style::Gooch];
    for style in styles {
        let ours = lost_share(&mut renderer, grey, &[style]);
        let white = lost_share(&mut renderer, [1.0; 3], &[style]);
        println!(
            "{style:?}: {:.1} % of the silhouette lost against the default, {:.1} % against white",
            100.0 * ours,
            100.0 * white
        );
        assert!(
            ours < 0.10,
            "{style:?}: {:.1} % of the silhouette is lost against the default background",
            100.0 * ours
        );
    }
    let ours = lost_share(&mut renderer, grey, &styles);
    let white = lost_share(&mut renderer, [1.0; 3], &styles);
    println!(
        "silhouette pixels within 10 L* of the background: default {default:?} {:.1} %, white {:.1} %",
        100.0 * ours,
        100.0 * white
    );
    assert!(ours < 0.05, "{:.1} % of the silhouette is lost against the default background", 100.0 * ours);
    assert!(ours < white / 2.0, "the default should beat white ({ours} vs {white})");
    common::finish(renderer);
}
