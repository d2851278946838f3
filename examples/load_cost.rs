//! What each load step costs against the triangle count, for a uniform mesh (a wavy grid)
//! and for a single-vertex fan (a cone of T triangles around one apex, valence T): both
//! must grow linearly (or as T log T), whatever the valence. Each mesh is written as OBJ
//! text without normals and read back through the loader's steps:
//!   read   the OBJ reader (parse, fans, normals split at the default crease angle)
//!   clean  degenerate and duplicate triangles dropped
//!   order  vertex-cache order
//!   lod    --lod auto for a 64x64 view
//!   curv   the mesh's curvature (cotangent Laplacian) and its smoothing for a 64x64
//!          blend render: what the first render with the default estimator computes
//! Prints a table and writes docs/bench/load/load.csv and load.png (seconds per million
//! triangles against triangles: flat lines are linear).
//!
//!   cargo run --release --example load_cost -- [MAX_TRIANGLES]

use gbshade::bench::charts::{draw_curves_rgb, Curves};
use gbshade::params::RenderParams;
use gbshade::scene::{clean, lod, mesh, mesh_curvature, obj, Limits};
use std::fmt::Write as _;
use std::time::Instant;

/// A cone of `n` triangles around one apex (valence n), closed.
fn fan(n: usize) -> String {
    let mut s = String::from("v 0 0 0.5\n");
    for i in 0..n {
        let a = i as f64 / n as f64 * std::f64::consts::TAU;
        writeln!(s, "v {} {} 0", a.cos(), a.sin()).unwrap();
    }
    for i in 0..n {
        writeln!(s, "f 1 {} {}", i + 2, (i + 1) % n + 2).unwrap();
    }
    s
}

/// A wavy grid of about `n` triangles (valence 6 inside).
fn grid(n: usize) -> String {
    let cells = ((n as f64 / 2.0).sqrt().round() as usize).max(1);
    let mut s = String::new();
    for j in 0..=cells {
        for i in 0..=cells {
            let (x, y) = (i as f64 / cells as f64, j as f64 / cells as f64);
            writeln!(s, "v {x} {y} {}", 0.05 * (9.0 * x).sin() * (7.0 * y).cos()).unwrap();
        }
    }
    let at = |i: usize, j: usize| j * (cells + 1) + i + 1;
    for j in 0..cells {
        for i in 0..cells {
            writeln!(s, "f {} {} {}", at(i, j), at(i + 1, j), at(i + 1, j + 1)).unwrap();
            writeln!(s, "f {} {} {}", at(i, j), at(i + 1, j + 1), at(i, j + 1)).unwrap();
        }
    }
    s
}

/// Seconds per step for one mesh, and its triangle count.
fn measure(text: &str) -> (usize, [f64; 5]) {
    let mut t = [0.0; 5];
    let mut clock = Instant::now();
    let mut lap = |k: usize| {
        t[k] = clock.elapsed().as_secs_f64();
        clock = Instant::now();
    };
    let mut m = obj::from_bytes(text.as_bytes(), &Limits::default()).expect("the generated OBJ loads");
    lap(0);
    clean::drop_degenerate_and_duplicate(&mut m);
    lap(1);
    let m = mesh::vertex_cache_order(&m, false);
    lap(2);
    let params = RenderParams { width: 64, height: 64, ..Default::default() };
    lod::apply(&m, lod::Lod::Auto, &[lod::View { camera: params.camera, width: 64, height: 64 }]).expect("lod");
    lap(3);
    let raw = mesh_curvature::mean_curvature_sum(&m);
    let radius = params.mesh_smoothing_radius(&m.bounds());
    mesh_curvature::smooth_over(&m, &raw, radius);
    lap(4);
    (m.triangle_count(), t)
}

fn main() {
    let max: usize = std::env::args().nth(1).map(|a| a.parse().expect("MAX_TRIANGLES")).unwrap_or(1_000_000);
    let mut sizes = vec![max];
    while *sizes.last().unwrap() > max / 16 {
        sizes.push(sizes.last().unwrap() / 2);
    }
    sizes.reverse();
    let mut csv = String::from("mesh,triangles,read_s,clean_s,order_s,lod_s,curv_s,total_s\n");
    let mut series = Vec::new();
    println!(
        "{:<5} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>10}",
        "mesh", "triangles", "read", "clean", "order", "lod", "curv", "total", "s/Mtri"
    );
    for (name, make) in [("grid", grid as fn(usize) -> String), ("fan", fan)] {
        let mut points = Vec::new();
        for &n in &sizes {
            let (triangles, t) = measure(&make(n));
            let total: f64 = t.iter().sum();
            println!(
                "{name:<5} {triangles:>9} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {total:>8.3} {:>10.2}",
                t[0],
                t[1],
                t[2],
                t[3],
                t[4],
                total / triangles as f64 * 1e6
            );
            writeln!(csv, "{name},{triangles},{},{},{},{},{},{total}", t[0], t[1], t[2], t[3], t[4]).unwrap();
            points.push((triangles as f64, total / triangles as f64 * 1e6));
        }
        series.push((format!("{name}: all steps"), points));
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bench/load");
    std::fs::create_dir_all(&dir).expect("docs/bench/load");
    std::fs::write(dir.join("load.csv"), csv).expect("load.csv");
    let top = series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).fold(0.0f64, f64::max) * 1.2;
    let curves = Curves {
        title: "Load cost per triangle (flat: linear)",
        x_desc: "triangles",
        y_desc: "seconds per million triangles",
        x: 0.0..max as f64 * 1.05,
        y: 0.0..top.max(1e-3),
        series,
    };
    let size = (800, 480);
    let rgb = draw_curves_rgb(&curves, size).expect("chart");
    let rgba: Vec<u8> = rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    gbshade::output::write_png(&dir.join("load.png"), size.0, size.1, &rgba).expect("load.png");
    println!("wrote {}/load.csv and load.png", dir.display());
}
