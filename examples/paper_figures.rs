//! The two figures of the paper that `gbshade compare` cannot make, for tools/figures:
//!
//! - `fig5 MODEL OUT.png [--size WxH] [--zoom Z] [--yaw DEG] [--pitch DEG] [--sigma PX]
//!   [--sharpen LAMBDA_N] [--supersample N]`: unsharp masking of the normal map (Fig. 5):
//!   the G-buffer normals n, the blurred normals n_s (renormalized), the scaled
//!   difference lambda_n (n - n_s) (magnified 4 times, shown as 0.5 + 0.5 x), and the sharpened result n'
//!   (eq. 6), from one frame's read-back buffers, each shown as `--style normals` shows a
//!   normal (0.5 + 0.5 n, sRGB-encoded) and filtered down as `--supersample` filters.
//! - `fig6 OUT.png`: the curves of section 5.1, P = sign(k) (lambda_k |k|)^alpha against
//!   |k| for alpha in {0.25, 0.33, 0.5, 1, 2, 3, 4} (lambda_k = 1), and Theta(delta, P)
//!   against delta for several P, each value computed by the shader's own functions
//!   (glsl/include/theta.glsl) through the probe pass, so the plots are what the renderer
//!   computes.
//!
//! - `noisy MODEL OUT.obj [AMPLITUDE]`: MODEL with every vertex moved by a pseudo-random
//!   offset in a cube of half-side AMPLITUDE mean edge lengths (default 0.3), the same
//!   offset for vertices at the same position (no cracks at split vertices), written as
//!   OBJ (positions and triangles; gbshade computes its normals): the noisy scan of Fig. 12.
//!
//! - `stack OUT.png IN.png...`: the montages IN (`gbshade compare`'s, one model each) one
//!   under another, left-aligned on white, for a sheet of several models (the user study's
//!   comparison sheet); OUT.json lists each part's own .json.
//!
//! Each figure writes OUT.json beside the PNG: the parameters, the device and the time taken.
//! `cargo run --release --example paper_figures -- fig6 docs/figures/fig6-curves.png`

use gbshade::bench::charts::{draw_curves_rgb, Curves};
use gbshade::montage::{self, Tile};
use gbshade::params::{NormalMode, RenderParams, Technique};
use gbshade::passes::probe::ProbeFunction;
use gbshade::{output, scene, srgb, supersample, Error, GpuOptions, Renderer, RunOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fig5") if args.len() >= 3 => fig5(&args[1], Path::new(&args[2]), &args[3..]),
        Some("fig6") if args.len() == 2 => fig6(Path::new(&args[1])),
        Some("noisy") if args.len() == 3 || args.len() == 4 => {
            let amplitude = if args.len() == 4 { number("noisy AMPLITUDE", args.get(3)) } else { Ok(0.3) };
            amplitude.and_then(|a| noisy(&args[1], Path::new(&args[2]), a))
        }
        Some("stack") if args.len() >= 3 => {
            let parts: Vec<PathBuf> = args[2..].iter().map(PathBuf::from).collect();
            stack(Path::new(&args[1]), &parts)
        }
        _ => Err(Error::usage(
            "usage: paper_figures fig5 MODEL OUT.png [options] | fig6 OUT.png | noisy MODEL OUT.obj [AMPLITUDE] \
             | stack OUT.png IN.png...",
        )),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("paper_figures: {e}");
            std::process::ExitCode::from(if e.is_usage() { 2 } else { 1 })
        }
    }
}

fn number(flag: &str, text: Option<&String>) -> Result<f32, Error> {
    let text = text.ok_or_else(|| Error::usage(format!("{flag} needs a value")))?;
    gbshade::params::parse_finite(text).map_err(|e| Error::usage(format!("{flag}: {e}")))
}

/// How much Fig. 5's difference panel is magnified to be seen (shown as 0.5 + 0.5 x).
const DIFFERENCE_GAIN: f32 = 4.0;

fn fig5(model: &str, out: &Path, options: &[String]) -> Result<(), Error> {
    let started = Instant::now();
    let mut p = RenderParams { width: 400, height: 300, supersample: 2, ..Default::default() };
    p.technique = Technique::Gbs;
    p.enhancement.normal_mode = NormalMode::Sharpen;
    p.enhancement.sigma = 2.0;
    let mut it = options.iter();
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--size" => {
                let text = it.next().ok_or_else(|| Error::usage("--size needs WxH"))?;
                (p.width, p.height) = gbshade::params::parse_size(text).map_err(Error::usage)?;
            }
            "--zoom" => p.camera.zoom = number(flag, it.next())?,
            "--yaw" => p.camera.yaw = number(flag, it.next())?,
            "--pitch" => p.camera.pitch = number(flag, it.next())?,
            "--sigma" => p.enhancement.sigma = number(flag, it.next())?,
            "--sharpen" => p.enhancement.sharpen = number(flag, it.next())?,
            "--supersample" => p.supersample = number(flag, it.next())? as u32,
            other => return Err(Error::usage(format!("fig5: unknown option {other:?}"))),
        }
    }
    p.validate()?;
    let mesh = scene::load_model(model)?;
    let mut renderer = Renderer::new(&GpuOptions::from_env(None))?;
    let gpu_mesh = renderer.upload(&mesh)?;
    let frame =
        renderer.render(&gpu_mesh, &p, &RunOptions { warmup: 0, frames: 1, read_buffers: true, stats: false })?;
    let (n, s) = (frame.normal_depth.as_ref().unwrap(), frame.blurred.as_ref().unwrap());
    let e = frame.enhanced.as_ref().unwrap();
    let lambda = p.enhancement.sharpen;
    let bg = p.background;
    // Each view as linear RGBA at the passes' resolution, then filtered down.
    let view = |f: &dyn Fn(usize) -> [f32; 3]| -> Vec<u8> {
        let linear: Vec<f32> = (0..n.len() / 4)
            .flat_map(|i| {
                if n[4 * i + 3] <= 0.0 {
                    return bg;
                }
                let v = f(i);
                [0.5 + 0.5 * v[0], 0.5 + 0.5 * v[1], 0.5 + 0.5 * v[2], 1.0]
            })
            .collect();
        let small = supersample::filter_down(&linear, frame.buffer_width, frame.buffer_height, p.supersample.max(1));
        srgb::srgb8_from_linear(&small)
    };
    let at = |b: &[f32], i: usize| [b[4 * i], b[4 * i + 1], b[4 * i + 2]];
    let unit = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-12);
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let tiles = [
        ("original normals n", view(&|i| at(n, i))),
        ("smoothed n_s (sigma = 2)", view(&|i| unit(at(s, i)))),
        (
            "lambda_n (n - n_s), lambda_n = 1, x4 to show",
            view(&|i| {
                let (a, b) = (at(n, i), at(s, i));
                let g = DIFFERENCE_GAIN * lambda;
                [g * (a[0] - b[0]), g * (a[1] - b[1]), g * (a[2] - b[2])]
            }),
        ),
        ("result n' (eq. 6)", view(&|i| at(e, i))),
    ];
    let tiles: Vec<Tile> = tiles
        .into_iter()
        .map(|(label, rgba)| Tile {
            label: label.replace("2)", &format!("{})", p.enhancement.sigma)).replace("= 1", &format!("= {lambda}")),
            width: frame.width,
            height: frame.height,
            rgba,
        })
        .collect();
    let (w, h, page) = montage::compose(&tiles, 4);
    output::write_png(out, w, h, &page)?;
    let json = serde_json::json!({
        "figure": "Fig. 5: unsharp masking of the normal map",
        "model": model,
        "triangles": mesh.triangle_count(),
        "device": renderer.device_name(),
        "params": p,
        "timings_ms": frame.timings,
        "wall_seconds": started.elapsed().as_secs_f64(),
    });
    output::write_json(&out.with_extension("json"), &json)?;
    eprintln!("wrote {}", out.display());
    renderer.check_validation()
}

fn fig6(out: &Path) -> Result<(), Error> {
    let started = Instant::now();
    let renderer = Renderer::new(&GpuOptions::from_env(None))?;
    let steps = 200;
    let ks: Vec<f32> = (0..=steps).map(|i| i as f32 / steps as f32).collect();
    let alphas = [0.25f32, 0.33, 0.5, 1.0, 2.0, 3.0, 4.0];
    let mut power = Vec::new();
    for &alpha in &alphas {
        let inputs: Vec<[f32; 4]> = ks.iter().map(|&k| [k, 1.0, alpha, 0.0]).collect();
        let values = renderer.probe(ProbeFunction::CurvatureMapping, &inputs)?;
        let line = ks.iter().zip(&values).map(|(&k, v)| (k as f64, v[0] as f64)).collect();
        power.push((format!("alpha = {alpha}"), line));
    }
    let ps = [-4.0f32, -2.0, -1.0, 0.0, 1.0, 2.0, 4.0];
    let mut theta = Vec::new();
    for &p in &ps {
        let inputs: Vec<[f32; 4]> = ks.iter().map(|&d| [d, p, 0.0, 0.0]).collect();
        let values = renderer.probe(ProbeFunction::Theta, &inputs)?;
        let line = ks.iter().zip(&values).map(|(&d, v)| (d as f64, v[0] as f64)).collect();
        let side = if p < 0.0 {
            " (convex: brighter)"
        } else if p > 0.0 {
            " (concave: darker)"
        } else {
            ""
        };
        theta.push((format!("P = {p}{side}"), line));
    }
    let size = (560, 420);
    let charts = [
        (
            "P = sign(k) (lambda_k |k|)^alpha, lambda_k = 1",
            Curves {
                title: "curvature mapping (eq. 8, signed)",
                x_desc: "|k|",
                y_desc: "|P|",
                x: 0.0..1.0,
                y: 0.0..1.0,
                series: power,
            },
        ),
        (
            "Theta(delta, P) = delta / (e^P (1 - delta) + delta)",
            Curves {
                title: "reflectance scaling (eq. 9)",
                x_desc: "delta",
                y_desc: "Theta",
                x: 0.0..1.0,
                y: 0.0..1.0,
                series: theta,
            },
        ),
    ];
    let mut tiles = Vec::new();
    for (label, curves) in &charts {
        let rgb = draw_curves_rgb(curves, size)?;
        let rgba = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        tiles.push(Tile { label: label.to_string(), width: size.0, height: size.1, rgba });
    }
    let (w, h, page) = montage::compose(&tiles, 2);
    output::write_png(out, w, h, &page)?;
    let json = serde_json::json!({
        "figure": "Fig. 6: the curvature mapping and the reflectance scaling, evaluated by the shader's functions (probe pass)",
        "device": renderer.device_name(),
        "alphas": alphas,
        "lambda_k": 1.0,
        "P": ps,
        "samples_per_curve": steps + 1,
        "wall_seconds": started.elapsed().as_secs_f64(),
    });
    output::write_json(&PathBuf::from(out).with_extension("json"), &json)?;
    eprintln!("wrote {}", out.display());
    renderer.check_validation()
}

/// A pseudo-random number in [-1, 1] from `bits` and `salt` (a splitmix64 step).
fn hash_unit(bits: u64, salt: u64) -> f32 {
    let mut z = bits.wrapping_add(salt.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 40) as f32 / (1u64 << 23) as f32 - 1.0
}

fn noisy(model: &str, out: &Path, amplitude: f32) -> Result<(), Error> {
    use std::io::Write;
    let mesh = scene::load_model(model)?;
    let p = &mesh.positions;
    let edges: f64 = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]];
            (a.distance(b) + b.distance(c) + c.distance(a)) as f64
        })
        .sum();
    let mean_edge = (edges / (mesh.indices.len() as f64).max(1.0)) as f32;
    let step = amplitude * mean_edge;
    let mut text = String::with_capacity(p.len() * 40 + mesh.indices.len() * 12);
    text.push_str(&format!(
        "# {model} with pseudo-random offsets of up to {amplitude} mean edge lengths ({step} units) per axis\n"
    ));
    for v in p {
        let key = (v.x.to_bits() as u64) ^ ((v.y.to_bits() as u64) << 21) ^ ((v.z.to_bits() as u64) << 42);
        let d = [hash_unit(key, 1), hash_unit(key, 2), hash_unit(key, 3)];
        text.push_str(&format!("v {} {} {}\n", v.x + step * d[0], v.y + step * d[1], v.z + step * d[2]));
    }
    for t in mesh.indices.chunks_exact(3) {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let mut file = std::fs::File::create(out).map_err(|e| Error::io(out, e))?;
    file.write_all(text.as_bytes()).map_err(|e| Error::io(out, e))?;
    eprintln!("wrote {} ({} triangles, offsets up to {step} units)", out.display(), mesh.triangle_count());
    Ok(())
}

/// Stacks the montages `parts` into one page, each below the last, left-aligned on white.
fn stack(out: &Path, parts: &[PathBuf]) -> Result<(), Error> {
    let mut images = Vec::new();
    for part in parts {
        let image = image::open(part).map_err(|e| Error::Output(format!("{}: {e}", part.display())))?.to_rgba8();
        images.push(image);
    }
    let width = images.iter().map(|i| i.width()).max().unwrap_or(1);
    let height: u32 = images.iter().map(|i| i.height()).sum();
    let mut page = vec![255u8; width as usize * height as usize * 4];
    let mut y0 = 0usize;
    for image in &images {
        let row_bytes = image.width() as usize * 4;
        for (y, row) in image.as_raw().chunks_exact(row_bytes).enumerate() {
            let at = ((y0 + y) * width as usize) * 4;
            page[at..at + row_bytes].copy_from_slice(row);
        }
        y0 += image.height() as usize;
    }
    output::write_png(out, width, height, &page)?;
    let mut listed = Vec::new();
    for part in parts {
        let json = std::fs::read_to_string(part.with_extension("json"))
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .unwrap_or(serde_json::Value::Null);
        listed.push(serde_json::json!({ "part": part.display().to_string(), "json": json }));
    }
    output::write_json(&out.with_extension("json"), &serde_json::json!({ "stacked": listed }))?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
