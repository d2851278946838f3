//! Hostile but valid parameters: every value at the edge of its range, on every built-in
//! model. No dumped buffer may hold a NaN or an infinity, and no covered pixel may be darker
//! than what the style guarantees (the ambient term for Blinn-Phong and toon, whose lobes
//! are sums of non-negative terms; the darker of the two tones for Gooch). A NaN anywhere
//! upstream reaches the colour target as 0 (black), so the colour bound catches it too.

use crate::common;

use gbshade::params::{NormalMode, RenderParams, Style, Technique, MAX_SIGMA};
use gbshade::scene::builtin;
use glam::Vec3;

fn hostile(technique: Technique, mode: NormalMode, style: Style) -> RenderParams {
    let mut p = RenderParams { width: 120, height: 90, technique, ..Default::default() };
    let e = &mut p.enhancement;
    e.normal_mode = mode;
    e.curvature_scale = 1000.0;
    e.nz_min = 0.001;
    e.sigma = MAX_SIGMA;
    e.sharpen = 20.0;
    e.depth_aware_blur = false;
    e.depth_threshold = 1.0;
    e.kernel = 15;
    for lobe in [&mut e.diffuse, &mut e.specular] {
        lobe.lambda = 1000.0;
        lobe.alpha = 0.05;
    }
    p.radiance_scaling.gamma = 100.0;
    p.radiance_scaling.alpha = 0.01;
    p.material.shininess = 10000.0;
    p.style.style = style;
    p.style.toon_levels = 64;
    p.style.toon_power = 0.01;
    p.validate().expect("hostile but valid");
    p
}

/// The darkest linear colour a covered pixel of this style can have, per channel.
fn floor_of(p: &RenderParams) -> Vec3 {
    match p.style.style {
        Style::Gooch => {
            let (st, kd) = (&p.style, Vec3::from(p.material.diffuse));
            let cool = Vec3::from(st.gooch_cool) + st.gooch_alpha * kd;
            let warm = Vec3::from(st.gooch_warm) + st.gooch_beta * kd;
            cool.min(warm)
        }
        _ => Vec3::from(p.material.ambient),
    }
}

#[test]
fn extreme_parameters_give_finite_buffers_and_no_dark_pixels() {
    let mut renderer = common::renderer();
    let mut renders = 0;
    for (name, _) in builtin::NAMES {
        let mesh = builtin::by_name(name).unwrap();
        let cases = [
            (Technique::Gbs, NormalMode::Smooth),
            (Technique::Gbs, NormalMode::Sharpen),
            (Technique::Rs, NormalMode::None),
            (Technique::Normal, NormalMode::Sharpen),
        ];
        for (technique, mode) in cases {
            for style in [Style::Phong, Style::Toon, Style::Gooch, Style::Curvature] {
                let p = hostile(technique, mode, style);
                let out = common::render(&mut renderer, &mesh, &p);
                let what = format!("{name} {technique:?} {mode:?} {style:?}");
                let buffers = [
                    ("normal_depth", &out.normal_depth),
                    ("enhanced", &out.enhanced),
                    ("blurred", &out.blurred),
                    ("curvature", &out.curvature),
                    ("direction", &out.direction),
                ];
                for (buffer, values) in buffers {
                    if let Some(values) = values {
                        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                            panic!("{what}: {buffer}[{i}] = {}", values[i]);
                        }
                    }
                }
                assert!(out.blurred.is_some() == (technique != Technique::Rs), "{what}: n_s read back");
                if style == Style::Curvature {
                    renders += 1;
                    continue;
                }
                // One step below the floor's 8-bit value: the target's rounding.
                let floor = floor_of(&p).to_array().map(|c| (common::srgb_encode(c) * 255.0).round() as i32 - 1);
                for j in 0..out.height {
                    for i in 0..out.width {
                        if common::gbuffer_at(&out, i, j).1 <= 0.0 {
                            continue;
                        }
                        let c = common::color_at(&out, i, j);
                        assert!(
                            (0..3).all(|ch| c[ch] as i32 >= floor[ch]),
                            "{what}: pixel ({i}, {j}) is {c:?}, below the style's floor {floor:?}"
                        );
                    }
                }
                renders += 1;
            }
        }
    }
    assert_eq!(renders, builtin::NAMES.len() * 16);
    common::finish(renderer);
}
