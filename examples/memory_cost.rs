//! Time and peak memory of a GBS frame against its pixel count, from 1 to 67 megapixels
//! (square frames 1024^2 to 8192^2), the frame rendered in tiles once its targets no longer
//! fit (Renderer::check_memory, as `gbshade render` does). Per size: the GPU frame
//! time of the measured frame (summed over the tiles), the wall time of the render call (one
//! warm-up and one measured frame, read-back and assembly
//! included), the tiles, the device memory the frame holds at most (the mesh and the
//! largest tile's targets, targets.rs Targets::sizes) and the process's peak resident memory
//! (VmHWM, reset before each size; on lavapipe the "device" memory is host memory too, so
//! it includes it). Prints a table and writes docs/bench/memory/memory.csv, memory.png
//! (MiB against megapixels) and time.png (seconds against megapixels).
//!
//!   cargo run --example memory_cost -- [MODEL] [MAX_MEGAPIXELS]

use gbshade::bench::charts::{draw_curves_rgb, Curves};
use gbshade::frame::{FrameNeeds, Targets};
use gbshade::params::RenderParams;
use gbshade::scene::{self, Limits};
use gbshade::{GpuOptions, Renderer, RunOptions};
use std::fmt::Write as _;
use std::time::Instant;

/// The process's peak resident memory since the last reset, MiB.
fn peak_resident_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb: f64 = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0);
    kb / 1024.0
}

/// Resets the peak resident memory to the current (Linux: clear_refs 5).
fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

fn main() {
    let mut args = std::env::args().skip(1);
    let model = args.next().unwrap_or_else(|| "models/dragon.glb".into());
    let max_mp: f64 = args.next().map(|a| a.parse().expect("MAX_MEGAPIXELS")).unwrap_or(67.0);
    let limits = Limits::default();
    let base = RenderParams::default();
    // As loaded (the level of detail is off by default): the benchmark measures the image.
    let (mesh, _) = scene::load_model_with_crease(&model, &limits, base.crease_angle).expect("the model loads");
    let mut renderer = Renderer::new(&GpuOptions::default()).expect("a GPU");
    let gpu_mesh = renderer.upload(&mesh).expect("upload");
    let mesh_mib = (gpu_mesh.vertices.size + gpu_mesh.indices.size) as f64 / (1u64 << 20) as f64;
    let sides = [1024u32, 1448, 2048, 2896, 4096, 5792, 8192];
    let mut csv = String::from("megapixels,width,height,tiles,tile,gpu_frame_ms,wall_s,device_mib,host_peak_mib\n");
    println!(
        "{} on {}: {} triangles\n{:>7} {:>11} {:>5} {:>11} {:>12} {:>8} {:>10} {:>10}",
        model,
        renderer.device_name(),
        mesh.triangle_count(),
        "MP",
        "size",
        "tiles",
        "tile",
        "GPU frame ms",
        "wall s",
        "device MiB",
        "host MiB"
    );
    let (mut device, mut host, mut gpu_s, mut wall) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for side in sides {
        let megapixels = (side as f64 * side as f64) / 1e6;
        if megapixels > max_mp * 1.01 {
            break;
        }
        let mut params = RenderParams { width: side, height: side, ..Default::default() };
        let tile = renderer.check_memory(&mesh, &params, false, &limits).expect("fits, in tiles if need be");
        if let Some(tile) = tile {
            params.tile = tile;
        }
        // The device memory the frame holds at most: the largest tile's targets.
        let (w, h, needs) = FrameNeeds::for_params(&params, false).unwrap();
        let targets = match tile {
            None => Targets::bytes(w, h, &needs),
            Some(t) => gbshade::tiles::layout(w, h, t, gbshade::frame::tile_halo(&needs.plan), 1)
                .iter()
                .map(|t| Targets::bytes(t.rect.width, t.rect.height, &needs))
                .max()
                .unwrap(),
        };
        let device_mib = mesh_mib + targets as f64 / (1u64 << 20) as f64;
        reset_peak();
        let start = Instant::now();
        let run = RunOptions { warmup: 1, frames: 1, read_buffers: false, stats: false };
        let out = renderer.render(&gpu_mesh, &params, &run).expect("render");
        let wall_s = start.elapsed().as_secs_f64();
        let host_mib = peak_resident_mib();
        let frame_ms = out.timings.frame.median;
        let tiles = out.tiles.len().max(1);
        let tile_text = tile.map(|t| format!("{}x{}", t[0], t[1])).unwrap_or_else(|| "-".into());
        println!(
            "{megapixels:>7.2} {:>11} {tiles:>5} {tile_text:>11} {frame_ms:>12.1} {wall_s:>8.2} {device_mib:>10.0} {host_mib:>10.0}",
            format!("{side}x{side}")
        );
        writeln!(
            csv,
            "{megapixels:.3},{side},{side},{tiles},{tile_text},{frame_ms:.2},{wall_s:.3},{device_mib:.1},{host_mib:.1}"
        )
        .unwrap();
        device.push((megapixels, device_mib));
        host.push((megapixels, host_mib));
        gpu_s.push((megapixels, frame_ms / 1e3));
        wall.push((megapixels, wall_s));
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bench/memory");
    std::fs::create_dir_all(&dir).expect("docs/bench/memory");
    std::fs::write(dir.join("memory.csv"), csv).expect("memory.csv");
    let x_max = device.last().map(|p| p.0).unwrap_or(1.0) * 1.05;
    let top = |s: &[&Vec<(f64, f64)>]| s.iter().flat_map(|v| v.iter().map(|p| p.1)).fold(0.0f64, f64::max) * 1.15;
    let charts = [
        (
            "memory.png",
            Curves {
                title: "Peak memory of a GBS frame (lavapipe; flat once tiled)",
                x_desc: "megapixels",
                y_desc: "MiB",
                x: 0.0..x_max,
                y: 0.0..top(&[&device, &host]),
                series: vec![
                    ("device: mesh + largest tile's targets".into(), device.clone()),
                    ("host: peak resident (includes lavapipe's device memory)".into(), host.clone()),
                ],
            },
        ),
        (
            "time.png",
            Curves {
                title: "Time of a GBS frame (lavapipe; linear)",
                x_desc: "megapixels",
                y_desc: "seconds",
                x: 0.0..x_max,
                y: 0.0..top(&[&gpu_s, &wall]),
                series: vec![("GPU frame (summed over tiles)".into(), gpu_s), ("wall (render call)".into(), wall)],
            },
        ),
    ];
    for (name, curves) in charts {
        let size = (800, 480);
        let rgb = draw_curves_rgb(&curves, size).expect("chart");
        let rgba: Vec<u8> = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
        gbshade::output::write_png(&dir.join(name), size.0, size.1, &rgba).expect("chart png");
    }
    println!("wrote {}/memory.csv, memory.png and time.png", dir.display());
}
