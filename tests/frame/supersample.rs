//! `--supersample N`: the passes run at N times the size and the colour is filtered down
//! in linear light. Away from silhouettes the image keeps its look (sigma, the derivative
//! filter and s_k scale with N); at silhouettes the coverage becomes fractional and the
//! edge follows the true outline more closely.

use crate::common;

use gbshade::params::RenderParams;
use gbshade::scene::{builtin, CameraParams, Projection};
use gbshade::srgb::srgb8_to_linear;

fn at(params: &RenderParams, n: u32) -> RenderParams {
    RenderParams { supersample: n, ..params.clone() }
}

#[test]
fn supersampling_keeps_the_interior_and_the_size() {
    let mut renderer = common::renderer();
    let relief = builtin::by_name("relief").unwrap();
    let params = RenderParams { width: 200, height: 150, ..Default::default() };
    let one = common::render(&mut renderer, &relief, &params);
    let two = common::render(&mut renderer, &relief, &at(&params, 2));
    assert_eq!((two.width, two.height, two.color.len()), (200, 150, 200 * 150 * 4));
    assert_eq!((two.buffer_width, two.buffer_height), (400, 300));
    assert_eq!(two.normal_depth.as_ref().unwrap().len(), 400 * 300 * 4, "the float buffers are the passes' size");
    // Pixels whose 9x9 neighbourhood is all surface, with no relative depth jump over 4 % (the curvature pass's threshold).
    let g = one.normal_depth.as_ref().unwrap();
    let (w, h) = (params.width as i32, params.height as i32);
    let depth = |x: i32, y: i32| g[4 * (y * w + x) as usize + 3];
    let mut diffs = Vec::new();
    for y in 4..h - 4 {
        for x in 4..w - 4 {
            let c = depth(x, y);
            let interior =
                c > 0.0 && (-4..=4).all(|dy| (-4..=4).all(|dx| (depth(x + dx, y + dy) - c).abs() < 0.04 * c));
            if !interior {
                continue;
            }
            let k = 4 * (y * w + x) as usize;
            for ch in 0..3 {
                diffs.push((srgb8_to_linear(one.color[k + ch]) - srgb8_to_linear(two.color[k + ch])).abs());
            }
        }
    }
    diffs.sort_by(f32::total_cmp);
    let mean = diffs.iter().sum::<f32>() / diffs.len() as f32;
    let p95 = diffs[diffs.len() * 95 / 100];
    println!(
        "interior: {} channels, mean |N=1 - N=2| {mean:.4}, p95 {p95:.4}, max {:.4}",
        diffs.len(),
        diffs.last().unwrap()
    );
    assert!(diffs.len() > 3 * 5000, "{} interior channels", diffs.len());
    assert!(mean < 0.012 && p95 < 0.045, "N = 2 differs from N = 1 inside: mean {mean}, p95 {p95}");
    common::finish(renderer);
}

/// Each row's covered width (the sum of alpha over the row) of a sphere on a transparent
/// background.
fn row_widths(out: &gbshade::RenderOutput) -> Vec<f32> {
    (0..out.height).map(|y| (0..out.width).map(|x| common::color_at(out, x, y)[3] as f32 / 255.0).sum()).collect()
}

#[test]
fn supersampled_silhouettes_are_fractional_and_closer_to_the_outline() {
    let mut renderer = common::renderer();
    let sphere = builtin::by_name("sphere").unwrap();
    let params = RenderParams {
        width: 96,
        height: 96,
        background: [0.0, 0.0, 0.0, 0.0],
        camera: CameraParams { projection: Projection::Ortho, ..Default::default() },
        ..Default::default()
    };
    let outs: Vec<_> = [1, 2, 4].iter().map(|&n| common::render(&mut renderer, &sphere, &at(&params, n))).collect();
    let partial = |out: &gbshade::RenderOutput| out.color.chunks_exact(4).filter(|p| p[3] > 0 && p[3] < 255).count();
    let levels = |out: &gbshade::RenderOutput| {
        let mut a: Vec<u8> = out.color.chunks_exact(4).map(|p| p[3]).collect();
        a.sort();
        a.dedup();
        a.len()
    };
    println!("partial-coverage pixels: {} {} {}", partial(&outs[0]), partial(&outs[1]), partial(&outs[2]));
    println!("alpha levels: {} {} {}", levels(&outs[0]), levels(&outs[1]), levels(&outs[2]));
    assert_eq!(partial(&outs[0]), 0, "without supersampling coverage is all or nothing");
    assert!(levels(&outs[1]) == 5 && levels(&outs[2]) >= 12, "N = 2 gives quarters, N = 4 sixteenths");
    assert!(partial(&outs[1]) > 150, "the silhouette ring of a 96-pixel disc is fractional");
    // The row widths against those of N = 4 (the closest to the true outline).
    let reference = row_widths(&outs[2]);
    let error = |out: &gbshade::RenderOutput| {
        let rows = row_widths(out);
        (rows.iter().zip(&reference).map(|(a, b)| (a - b) * (a - b)).sum::<f32>() / rows.len() as f32).sqrt()
    };
    let (e1, e2) = (error(&outs[0]), error(&outs[1]));
    println!("rms row-width error against N = 4: N = 1 {e1:.3} px, N = 2 {e2:.3} px");
    assert!(e2 < 0.6 * e1, "N = 2 should follow the outline better: {e2} vs {e1}");
    common::finish(renderer);
}

#[test]
fn supersampling_refuses_what_it_cannot_scale() {
    let mut p = RenderParams { supersample: 4, ..Default::default() };
    p.enhancement.sigma = 5.0;
    let e = p.supersampled().unwrap_err().to_string();
    assert!(e.contains("sigma 20") && e.contains("up to 16"), "{e}");
    p.enhancement.sigma = 1.0;
    let inner = p.supersampled().unwrap();
    assert_eq!((inner.width, inner.height, inner.supersample), (3200, 2400, 1));
    assert_eq!((inner.enhancement.sigma, inner.enhancement.curvature_scale, inner.enhancement.kernel), (4.0, 32.0, 15));
    p.supersample = 5;
    assert!(p.validate().unwrap_err().to_string().contains("--supersample"));
}

#[test]
fn supersampled_silhouettes_take_the_surface_colour_not_a_transparent_background() {
    // A sphere on a transparent red background (alpha 0), N = 2. Each output pixel is its
    // 2 x 2 block of the frame rendered at twice the size (RenderParams::supersampled, read
    // back here as its own frame): alpha the covered share, the colour the mean of the
    // covered samples only. The red of the background must not reach the silhouette, whose
    // pixels would otherwise turn red by up to (1 - alpha) / alpha. Tolerance: one 8-bit
    // code (the reference is rounded on the host, the frame's linear colour on the GPU).
    // Mutations this catches (tried): the colour not weighted by alpha (off by 175 codes);
    // the weighted sum divided by the sample count instead of the covered share (101).
    let mut renderer = common::renderer();
    let sphere = builtin::by_name("sphere").unwrap();
    let params = RenderParams {
        width: 96,
        height: 96,
        background: [1.0, 0.0, 0.0, 0.0],
        camera: CameraParams { projection: Projection::Ortho, ..Default::default() },
        ..Default::default()
    };
    let out = common::render(&mut renderer, &sphere, &at(&params, 2));
    let inner_params = at(&params, 2).supersampled().unwrap();
    let inner = common::render(&mut renderer, &sphere, &inner_params);
    let linear = inner.color_linear.as_ref().expect("the linear colour read back");
    let (w2, n) = (inner.width as usize, 2usize);
    assert_eq!((inner.width, inner.height), (192, 192));
    let (mut partial, mut worst) = (0usize, 0i32);
    for y in 0..out.height as usize {
        for x in 0..out.width as usize {
            let (mut sum, mut covered) = ([0f32; 3], 0usize);
            for dy in 0..n {
                for dx in 0..n {
                    let k = 4 * ((y * n + dy) * w2 + x * n + dx);
                    if linear[k + 3] > 0.5 {
                        covered += 1;
                        for c in 0..3 {
                            sum[c] += linear[k + c].clamp(0.0, 1.0);
                        }
                    }
                }
            }
            let got = common::color_at(&out, x as u32, y as u32);
            let alpha = (covered as f32 / 4.0 * 255.0).round() as i32;
            assert_eq!(got[3] as i32, alpha, "alpha at ({x}, {y})");
            if covered == 0 {
                continue;
            }
            partial += usize::from(covered < 4);
            for c in 0..3 {
                let expected = (common::srgb_encode(sum[c] / covered as f32) * 255.0).round() as i32;
                worst = worst.max((got[c] as i32 - expected).abs());
            }
        }
    }
    println!("{partial} partially covered pixels; worst colour difference {worst} codes");
    assert!(partial > 150, "{partial} partially covered pixels");
    assert!(worst <= 1, "the silhouette's colour is off by {worst} codes from its covered samples' mean");
    common::finish(renderer);
}
