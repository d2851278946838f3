//! Every style and study view against its formula (SPEC section 6), on the orthographic
//! sphere and on a bump-and-dimple height field, with Geometry-based Shading on the
//! unenhanced normals so that the read-back k drives a CPU evaluation of the same pixel:
//! toon in both orders with its hard highlight, Gooch in both tone orders, the normals,
//! enhanced-normals, depth and curvature views. Plus Gooch's convention (warm and light
//! toward the light) and the curvature colour scale's chroma.

#![allow(clippy::excessive_precision)] // Ottosson's published Oklab matrices, as the shader has them

use crate::common;

use gbshade::params::{GoochOrder, Material, NormalMode, RenderParams, Style, Technique, ToonOrder};
use gbshade::scene::{builtin, DirectionalLight, Mesh};
use gbshade::RenderOutput;
use glam::{Vec2, Vec3};

const SIZE: u32 = 160;

/// A bump and a dimple on a 2 x 2 square: both signs of curvature.
fn bump_and_dimple() -> Mesh {
    builtin::heightfield(1.0, 256, |q: Vec2| {
        let g = |c: Vec2| (-(q - c).length_squared() / 0.06).exp();
        0.2 * g(Vec2::new(-0.4, 0.1)) - 0.2 * g(Vec2::new(0.45, -0.1))
    })
}

fn scenes() -> Vec<(&'static str, Mesh)> {
    vec![("sphere", builtin::by_name("sphere").unwrap()), ("bump", bump_and_dimple())]
}

/// GBS on the unenhanced normals, two coloured lights, lobes with different lambda and
/// alpha, a visible specular lobe.
fn base_params(style: Style) -> RenderParams {
    let mut p = common::estimator_params(SIZE, SIZE, 5);
    p.style.style = style;
    p.material = Material {
        ambient: [0.06, 0.05, 0.04],
        diffuse: [0.7, 0.55, 0.4],
        specular: [0.3, 0.3, 0.35],
        shininess: 12.0,
    };
    p.lights = vec![
        DirectionalLight { direction: Vec3::new(-0.4, 0.6, 1.0).normalize().to_array(), color: [0.9, 0.9, 0.8] },
        DirectionalLight { direction: Vec3::new(0.7, -0.2, 0.6).normalize().to_array(), color: [0.3, 0.35, 0.5] },
    ];
    p.enhancement.curvature_scale = 20.0;
    p.enhancement.diffuse.lambda = 1.5;
    p.enhancement.diffuse.alpha = 0.6;
    p.enhancement.specular.lambda = 3.0;
    p.enhancement.specular.alpha = 1.4;
    p
}

fn theta(delta: f32, p: f32) -> f32 {
    let delta = delta.clamp(0.0, 1.0);
    if p == 0.0 || delta == 0.0 {
        return delta;
    }
    delta / (p.clamp(-80.0, 80.0).exp() * (1.0 - delta) + delta)
}

fn mapping(k: f32, lambda: f32, alpha: f32) -> f32 {
    let m = lambda * k.abs();
    if m > 0.0 {
        k.signum() * m.powf(alpha)
    } else {
        0.0
    }
}

/// What a CPU evaluation of one pixel could not decide: a quantization that lands within
/// `EDGE` of a band border, where float rounding on either side picks the band.
const EDGE: f32 = 2e-3;

/// The toon colour of SPEC eq. 13 with the hard highlight, or None on a band border.
fn toon_cpu(p: &RenderParams, n: Vec3, k: f32) -> Option<Vec3> {
    let e = &p.enhancement;
    let (pd, ps) = (mapping(k, e.diffuse.lambda, e.diffuse.alpha), mapping(k, e.specular.lambda, e.specular.alpha));
    let levels = p.style.toon_levels as f32;
    let near_edge = |x: f32| (x - x.round()).abs() > 0.5 - EDGE;
    let quantize = |x: f32| {
        let a = 0.5 + levels * x.powf(p.style.toon_power);
        (!near_edge(a - 0.5)).then(|| a.floor() / levels)
    };
    let highlight = |x: f32| ((x - 0.5).abs() > EDGE).then(|| (0.5 + x).floor());
    let scale_first = p.style.toon_order == ToonOrder::ScaleFirst;
    let m = &p.material;
    let mut c = Vec3::from(m.ambient);
    for light in &p.lights {
        let l = Vec3::from(light.direction);
        let rho_d = n.dot(l).max(0.0);
        let h = (l + Vec3::Z).normalize();
        let rho_s = if rho_d > 0.0 { n.dot(h).max(0.0).powf(m.shininess) } else { 0.0 };
        let (dd, ds) = if scale_first {
            (quantize(theta(rho_d, pd))?, highlight(theta(rho_s, ps))?)
        } else {
            (theta(quantize(rho_d)?, pd), theta(highlight(rho_s)?, ps))
        };
        let lc = Vec3::from(light.color);
        c += lc * (Vec3::from(m.diffuse) * dd + Vec3::from(m.specular) * ds);
    }
    Some(c)
}

/// Gooch's tone (eq. 14 in the chosen order) plus the scaled specular lobe.
fn gooch_cpu(p: &RenderParams, n: Vec3, k: f32) -> Vec3 {
    let e = &p.enhancement;
    let st = &p.style;
    let (pd, ps) = (mapping(k, e.diffuse.lambda, e.diffuse.alpha), mapping(k, e.specular.lambda, e.specular.alpha));
    let kd = Vec3::from(p.material.diffuse);
    let cool = Vec3::from(st.gooch_cool) + st.gooch_alpha * kd;
    let warm = Vec3::from(st.gooch_warm) + st.gooch_beta * kd;
    let (lit, unlit) = if st.gooch_order == GoochOrder::WarmLit { (warm, cool) } else { (cool, warm) };
    let (mut tone, mut highlight) = (Vec3::ZERO, Vec3::ZERO);
    for light in &p.lights {
        let l = Vec3::from(light.direction);
        let t = theta(0.5 * (1.0 + n.dot(l)), pd);
        tone += t * lit + (1.0 - t) * unlit;
        let h = (l + Vec3::Z).normalize();
        let rho_s = if n.dot(l) > 0.0 { n.dot(h).max(0.0).powf(p.material.shininess) } else { 0.0 };
        highlight += Vec3::from(light.color) * Vec3::from(p.material.specular) * theta(rho_s, ps);
    }
    tone / p.lights.len() as f32 + highlight
}

fn to_bytes(linear: Vec3) -> [u8; 3] {
    linear.to_array().map(|c| (common::srgb_encode(c) * 255.0).round() as u8)
}

/// Compares every covered pixel (n_z >= 0.1, away from the noisy rim) with `expected`,
/// skipping pixels it returns None for, and returns (worst difference, pixels checked).
/// Tolerance 2/255: the target rounds to 8 bits (half a step), and the CPU and GPU
/// evaluate pow, exp and normalize in float32 with different rounding.
fn compare(name: &str, out: &RenderOutput, expected: impl Fn(Vec3, f32, u32, u32) -> Option<[u8; 3]>) -> (u8, usize) {
    let mut reference = out.color.clone();
    let (mut worst, mut checked) = (0u8, 0usize);
    for j in 0..out.height {
        for i in 0..out.width {
            let (n, depth) = common::gbuffer_at(out, i, j);
            if depth <= 0.0 || n.z < 0.1 {
                continue;
            }
            let k = out.curvature.as_ref().map(|_| common::curvature_at(out, i, j)[0]).unwrap_or(0.0);
            let Some(bytes) = expected(n, k, i, j) else { continue };
            let at = 4 * (j * out.width + i) as usize;
            for ch in 0..3 {
                reference[at + ch] = bytes[ch];
                worst = worst.max(bytes[ch].abs_diff(out.color[at + ch]));
            }
            checked += 1;
        }
    }
    if worst > 2 {
        let dir = common::dump_mismatch(name, out.width, out.height, &out.color, &reference);
        panic!("{name}: differs from its formula by up to {worst}/255 (images in {})", dir.display());
    }
    eprintln!("{name}: worst {worst}/255 over {checked} pixels");
    (worst, checked)
}

#[test]
fn toon_in_both_orders_matches_eq_13_with_its_highlight() {
    let mut renderer = common::renderer();
    for (scene, mesh) in scenes() {
        for order in [ToonOrder::QuantizeFirst, ToonOrder::ScaleFirst] {
            let mut p = base_params(Style::Toon);
            p.style.toon_order = order;
            p.style.toon_levels = 3;
            p.style.toon_power = 0.8;
            let out = common::render(&mut renderer, &mesh, &p);
            let (_, checked) =
                compare(&format!("toon_{scene}_{order:?}"), &out, |n, k, _, _| toon_cpu(&p, n, k).map(to_bytes));
            assert!(checked > 8000, "{scene}: only {checked} pixels checked");
            // The highlight is there: some pixels carry the specular colour on top.
            let lit = out.color.chunks_exact(4).filter(|c| c[2] > 200).count();
            assert!(lit > 20, "{scene} {order:?}: no hard highlight ({lit} pixels)");
        }
        // Without --toon-specular the highlight is gone and the formula loses that lobe.
        let mut p = base_params(Style::Toon);
        p.style.toon_specular = false;
        let out = common::render(&mut renderer, &mesh, &p);
        let no_spec = RenderParams { material: Material { specular: [0.0; 3], ..p.material }, ..p.clone() };
        compare(&format!("toon_{scene}_no_specular"), &out, |n, k, _, _| toon_cpu(&no_spec, n, k).map(to_bytes));
    }
    common::finish(renderer);
}

#[test]
fn gooch_in_both_orders_matches_its_formula() {
    let mut renderer = common::renderer();
    for (scene, mesh) in scenes() {
        for order in [GoochOrder::WarmLit, GoochOrder::Eq14AsPrinted] {
            let mut p = base_params(Style::Gooch);
            p.style.gooch_order = order;
            let out = common::render(&mut renderer, &mesh, &p);
            let (_, checked) =
                compare(&format!("gooch_{scene}_{order:?}"), &out, |n, k, _, _| Some(to_bytes(gooch_cpu(&p, n, k))));
            assert!(checked > 8000, "{scene}: only {checked} pixels checked");
        }
    }
    common::finish(renderer);
}

fn luminance(c: [u8; 4]) -> f32 {
    let lin = |b: u8| {
        let s = b as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
}

/// Gooch's intent (SPEC section 6): warm toward the light, cool away. On the sphere lit from
/// the upper left, a pixel toward the light is warmer (R - B larger) and lighter than the
/// opposite one, by default; eq. 14 as printed reverses both (which this also checks, so
/// the option keeps its meaning). And GBS brightens a convex bump in Gooch as it does in
/// Blinn-Phong.
#[test]
fn gooch_is_warm_and_light_toward_the_light_and_gbs_brightens_convex() {
    let mut renderer = common::renderer();
    let sphere = builtin::by_name("sphere").unwrap();
    let mut p = common::ortho_params(SIZE, SIZE);
    p.technique = Technique::None;
    p.style.style = Style::Gooch;
    p.material.specular = [0.0; 3];
    p.lights = vec![DirectionalLight::white(Vec3::new(-1.0, 1.0, 0.6))];
    let (toward, away) = ((SIZE / 2 - 40, SIZE / 2 - 40), (SIZE / 2 + 40, SIZE / 2 + 40));
    for order in [GoochOrder::WarmLit, GoochOrder::Eq14AsPrinted] {
        p.style.gooch_order = order;
        let out = common::render(&mut renderer, &sphere, &p);
        let (a, b) = (common::color_at(&out, toward.0, toward.1), common::color_at(&out, away.0, away.1));
        let warmth = |c: [u8; 4]| c[0] as i32 - c[2] as i32;
        eprintln!("{order:?}: toward the light {a:?}, away {b:?}");
        let warm_lit = warmth(a) > warmth(b) && luminance(a) > luminance(b);
        let cool_lit = warmth(a) < warmth(b) && luminance(a) < luminance(b);
        match order {
            GoochOrder::WarmLit => assert!(warm_lit, "default Gooch: lit {a:?} is not warmer and lighter than {b:?}"),
            GoochOrder::Eq14AsPrinted => assert!(cool_lit, "eq. 14 as printed: lit {a:?} vs unlit {b:?}"),
        }
    }

    let bump = builtin::heightfield(1.0, 256, |q: Vec2| 0.15 * (-q.length_squared() / 0.09).exp());
    for style in [Style::Phong, Style::Gooch] {
        let mut gbs = common::estimator_params(128, 128, 5);
        gbs.style.style = style;
        gbs.material.specular = [0.0; 3];
        gbs.lights = vec![DirectionalLight::white(Vec3::new(0.3, 0.4, 1.0))];
        let original = RenderParams { technique: Technique::None, ..gbs.clone() };
        let (e, o) = (common::render(&mut renderer, &bump, &gbs), common::render(&mut renderer, &bump, &original));
        let (after, before) = (common::color_at(&e, 64, 64), common::color_at(&o, 64, 64));
        eprintln!("{style:?}: bump top {before:?} -> {after:?}");
        assert!(luminance(after) > luminance(before), "{style:?}: GBS did not brighten the convex bump");
    }
    common::finish(renderer);
}

/// A study view's stored byte is the shown value itself (the shader decodes sRGB before the
/// target encodes it): within 1/255 of round(255 v), the round trip's rounding.
fn assert_view(name: &str, out: &RenderOutput, value: impl Fn(u32, u32) -> Option<Vec3>) {
    let mut worst = 0u8;
    let mut checked = 0;
    for j in 0..out.height {
        for i in 0..out.width {
            let Some(v) = value(i, j) else { continue };
            let c = common::color_at(out, i, j);
            for ch in 0..3 {
                let expected = (v[ch].clamp(0.0, 1.0) * 255.0).round() as u8;
                worst = worst.max(expected.abs_diff(c[ch]));
            }
            checked += 1;
        }
    }
    eprintln!("{name}: worst {worst}/255 over {checked} pixels");
    assert!(checked > 5000, "{name}: {checked} pixels");
    assert!(worst <= 1, "{name}: the view differs from its formula by {worst}/255");
}

#[test]
fn normal_and_depth_views_show_their_buffers() {
    let mut renderer = common::renderer();
    for (scene, mesh) in scenes() {
        let covered = |out: &RenderOutput, i, j| common::gbuffer_at(out, i, j).1 > 0.0;
        let mut p = base_params(Style::Normals);
        let out = common::render(&mut renderer, &mesh, &p);
        assert_view(&format!("normals_{scene}"), &out, |i, j| {
            covered(&out, i, j).then(|| common::gbuffer_at(&out, i, j).0 * 0.5 + 0.5)
        });

        p.style.style = Style::EnhancedNormals;
        p.enhancement.normal_mode = NormalMode::Sharpen;
        p.enhancement.sharpen = 2.0;
        let out = common::render(&mut renderer, &mesh, &p);
        let enhanced = out.enhanced.as_ref().unwrap();
        let differs = enhanced.chunks_exact(4).zip(out.normal_depth.as_ref().unwrap().chunks_exact(4));
        assert!(differs.filter(|(e, n)| e[3] > 0.0 && e[..3] != n[..3]).count() > 1000, "sharpening changed nothing");
        assert_view(&format!("enhanced_normals_{scene}"), &out, |i, j| {
            let at = 4 * (j * out.width + i) as usize;
            covered(&out, i, j).then(|| Vec3::from_slice(&enhanced[at..at + 3]) * 0.5 + 0.5)
        });

        // Depth: near white to far black over the bounding sphere's depth range.
        p.style.style = Style::Depth;
        let out = common::render(&mut renderer, &mesh, &p);
        let bounds = mesh.bounds();
        let centre = -out.camera.view.transform_point3(Vec3::from(bounds.center)).z;
        let (near, far) = ((centre - bounds.radius).max(0.0), centre + bounds.radius);
        assert_view(&format!("depth_{scene}"), &out, |i, j| {
            let (_, d) = common::gbuffer_at(&out, i, j);
            (d > 0.0).then(|| Vec3::splat(1.0 - ((d - near) / (far - near)).clamp(0.0, 1.0)))
        });
    }
    common::finish(renderer);
}

/// OkLCh blend of glsl/include/shading.glsl, on the CPU: linear sRGB <-> Oklab (Ottosson).
fn to_oklab(c: Vec3) -> Vec3 {
    let l = 0.4122214708 * c.x + 0.5363325363 * c.y + 0.0514459929 * c.z;
    let m = 0.2119034982 * c.x + 0.6806995451 * c.y + 0.1073969566 * c.z;
    let s = 0.0883024619 * c.x + 0.2817188376 * c.y + 0.6299787005 * c.z;
    let (l, m, s) = (l.cbrt(), m.cbrt(), s.cbrt());
    Vec3::new(
        0.2104542553 * l + 0.7936177850 * m - 0.0040720468 * s,
        1.9779984951 * l - 2.4285922050 * m + 0.4505937099 * s,
        0.0259040371 * l + 0.7827717662 * m - 0.8086757660 * s,
    )
}

fn from_oklab(lab: Vec3) -> Vec3 {
    let l = lab.x + 0.3963377774 * lab.y + 0.2158037573 * lab.z;
    let m = lab.x - 0.1055613458 * lab.y - 0.0638541728 * lab.z;
    let s = lab.x - 0.0894841775 * lab.y - 1.2914855480 * lab.z;
    let (l, m, s) = (l * l * l, m * m * m, s * s * s);
    Vec3::new(
        4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s,
        -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s,
        -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s,
    )
}

fn curvature_color_cpu(k: f32) -> Vec3 {
    let (convex, planar, concave) =
        (Vec3::new(0.010, 0.051, 0.890), Vec3::new(1.0, 0.830, 0.051), Vec3::new(0.787, 0.010, 0.007));
    let (to, t) = if k < 0.0 { (convex, (-k).min(1.0)) } else { (concave, k.min(1.0)) };
    let lch = |c: Vec3| {
        let lab = to_oklab(c);
        Vec3::new(lab.x, lab.y.hypot(lab.z), lab.z.atan2(lab.y))
    };
    let (p, q) = (lch(planar), lch(to));
    let pi = std::f32::consts::PI;
    let mut dh = q.z - p.z;
    dh -= 2.0 * pi * ((dh + pi) / (2.0 * pi)).floor();
    let (l, c, h) = (p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.z + t * dh);
    from_oklab(Vec3::new(l, c * h.cos(), c * h.sin())).clamp(Vec3::ZERO, Vec3::ONE)
}

/// The curvature view: the OkLCh blend of the paper's colours, per pixel from the read-back
/// k (2/255: cube roots and trigonometry in float32 on both sides); and it keeps its chroma
/// across the scale (a linear RGB blend of yellow and blue is grey at half strength, with
/// (max - min) / max = 0.13; every shown colour here stays above 0.5).
#[test]
fn the_curvature_view_blends_through_hue() {
    let mut renderer = common::renderer();
    let mut seen = (0, 0);
    for (scene, mesh) in scenes() {
        let p = base_params(Style::Curvature);
        let out = common::render(&mut renderer, &mesh, &p);
        compare(&format!("curvature_view_{scene}"), &out, |_, k, _, _| Some(to_bytes(curvature_color_cpu(k))));
        for j in 0..out.height {
            for i in 0..out.width {
                let (_, d) = common::gbuffer_at(&out, i, j);
                let k = common::curvature_at(&out, i, j)[0];
                if d <= 0.0 || k.abs() < 0.25 {
                    continue;
                }
                let c = common::color_at(&out, i, j);
                let (max, min) = (c[..3].iter().max().copied().unwrap(), c[..3].iter().min().copied().unwrap());
                let saturation = (max - min) as f32 / max.max(1) as f32;
                assert!(saturation > 0.5, "{scene}: k = {k} shows {c:?}, a greyish colour (saturation {saturation})");
                if k < 0.0 {
                    seen.0 += 1
                } else {
                    seen.1 += 1
                }
            }
        }
    }
    assert!(seen.0 > 1000 && seen.1 > 200, "pixels with |k| >= 0.25: {} convex, {} concave", seen.0, seen.1);
    common::finish(renderer);
}

/// The views of k's terms (the buffer inspector's k_u, k_v and w): k_u and k_v on k's
/// colour scale as tanh(s_k term), w from black to white, per pixel from the read-back
/// curvature, in both layouts (the fused pass computes the terms where it shades).
#[test]
fn the_curvature_term_views_show_k_u_k_v_and_w() {
    let mut renderer = common::renderer();
    for (scene, mesh) in scenes() {
        for layout in [gbshade::params::PassLayout::Fused, gbshade::params::PassLayout::Staged] {
            for (style, term) in [(Style::CurvatureU, 1), (Style::CurvatureV, 2), (Style::CurvatureWeight, 3)] {
                let mut p = base_params(style);
                p.passes = layout;
                let out = common::render(&mut renderer, &mesh, &p);
                let s_k = p.enhancement.curvature_scale;
                let name = format!("{style:?}_{layout:?}_{scene}");
                if term == 3 {
                    assert_view(&name, &out, |i, j| {
                        let w = common::curvature_at(&out, i, j)[3];
                        (common::gbuffer_at(&out, i, j).1 > 0.0).then(|| Vec3::splat(w))
                    });
                } else {
                    let (_, checked) = compare(&name, &out, |_, _, i, j| {
                        let t = common::curvature_at(&out, i, j)[term];
                        Some(to_bytes(curvature_color_cpu((s_k * t).tanh())))
                    });
                    assert!(checked > 5000, "{name}: {checked} pixels");
                }
            }
        }
    }
    common::finish(renderer);
}

/// How many bytes of two images differ.
fn bytes_apart(a: &[u8], b: &[u8]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

/// The colour of a frame that reads no float buffer back.
fn unread_color(renderer: &mut gbshade::Renderer, mesh: &Mesh, p: &RenderParams) -> Vec<u8> {
    let gpu_mesh = renderer.upload(mesh).expect("upload");
    renderer.render(&gpu_mesh, p, &gbshade::RunOptions::default()).expect("render").color
}

/// The buffer inspector's views of n_s and of the mesh's curvature, each against its
/// read-back buffer through the view's colour map, in both layouts: n_s as stored (not
/// renormalized) like the normals (1/255, assert_view's round trip); the mesh's k1 + k2
/// per pixel on k's scale, tanh(s_k m pixel_size) (2/255, compare's tolerance: tanh and
/// the OkLCh blend in float32 on both sides), drawn for an estimator that does not read it
/// (hessian) as well as for mesh and blend.
#[test]
fn the_views_of_n_s_and_of_the_mesh_curvature_show_their_buffers() {
    use gbshade::params::{Estimator, PassLayout};
    let mut renderer = common::renderer();
    for (scene, mesh) in scenes() {
        for layout in [PassLayout::Fused, PassLayout::Staged] {
            let mut p = base_params(Style::BlurredNormals);
            p.passes = layout;
            p.enhancement.normal_mode = NormalMode::Sharpen;
            p.enhancement.sharpen = 2.0;
            p.enhancement.sigma = 3.0;
            let out = common::render(&mut renderer, &mesh, &p);
            let blurred = out.blurred.as_ref().expect("n_s read back");
            let (normals, enhanced) = (out.normal_depth.as_ref().unwrap(), out.enhanced.as_ref().unwrap());
            // n_s is neither n nor n': the view shows a buffer of its own.
            let apart = |other: &[f32]| {
                let far = blurred.chunks_exact(4).zip(other.chunks_exact(4));
                far.filter(|(b, o)| b[3] > 0.0 && (Vec3::from_slice(b) - Vec3::from_slice(o)).length() > 0.02).count()
            };
            assert!(apart(normals) > 500 && apart(enhanced) > 500, "{scene}: n_s is n or n'");
            // A frame that reads nothing back (the window's, render's PNG) stores n_s for
            // its view all the same: the same image.
            let differ = bytes_apart(&unread_color(&mut renderer, &mesh, &p), &out.color);
            assert_eq!(differ, 0, "{scene} {layout:?}: {differ} bytes differ where n_s is not read back");
            assert_view(&format!("blurred_normals_{layout:?}_{scene}"), &out, |i, j| {
                let at = 4 * (j * out.width + i) as usize;
                (common::gbuffer_at(&out, i, j).1 > 0.0).then(|| Vec3::from_slice(&blurred[at..at + 3]) * 0.5 + 0.5)
            });

            for estimator in [Estimator::Hessian, Estimator::Mesh, Estimator::Blend] {
                let mut p = base_params(Style::MeshCurvature);
                p.passes = layout;
                p.enhancement.estimator = estimator;
                let out = common::render(&mut renderer, &mesh, &p);
                let m = out.mesh_curvature.as_ref().expect("the mesh's curvature read back");
                let differ = bytes_apart(&unread_color(&mut renderer, &mesh, &p), &out.color);
                assert_eq!(differ, 0, "{scene} {layout:?} {estimator:?}: {differ} bytes differ unread");
                let s_k = p.enhancement.curvature_scale;
                let name = format!("mesh_curvature_{estimator:?}_{layout:?}_{scene}");
                let curved = std::cell::Cell::new(0);
                let (_, checked) = compare(&name, &out, |_, _, i, j| {
                    let (_, depth) = common::gbuffer_at(&out, i, j);
                    let k = (s_k * m[(j * out.width + i) as usize] * out.camera.pixel_size(depth, out.height)).tanh();
                    curved.set(curved.get() + (k.abs() > 0.1) as usize);
                    Some(to_bytes(curvature_color_cpu(k)))
                });
                let curved = curved.get();
                assert!(checked > 5000 && curved > 1000, "{name}: {checked} pixels, {curved} curved");
            }
        }
    }
    common::finish(renderer);
}
