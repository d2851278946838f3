//! tools/peer-opencv, the numpy + OpenCV peer of the passes after the G-buffer, against
//! gbshade on the same G-buffer: its curvature k must be gbshade's (the peer's numbers in
//! table1.md are only worth comparing if it does the same work). Its first run installs
//! numpy and OpenCV from PyPI into target/peer-venv (about 20 s on 2 cores); later runs
//! reuse it.

use crate::common;

use std::path::Path;
use std::process::Command;

fn read_exr(path: &Path) -> (u32, u32, Vec<f32>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_rgba32f();
    (image.width(), image.height(), image.into_raw())
}

#[test]
fn peer_curvature_matches_gbshade_inside_the_sphere() {
    let dir = common::output_dir("peer_opencv");
    let device = common::test_device();
    let out = common::gbshade(&[
        "render",
        "--model",
        "builtin:sphere",
        "--size",
        "96x72",
        "--device",
        &device,
        "--dump",
        dir.to_str().unwrap(),
        "--out",
        dir.join("gbshade.png").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));

    let k_file = dir.join("peer-k.f32");
    let peer = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/peer-opencv");
    let run = Command::new(&peer)
        .arg(&dir)
        .args(["--runs", "2", "--warmup", "0", "--k-out"])
        .arg(&k_file)
        .arg("--out")
        .arg(dir.join("peer.png"))
        .output()
        .expect("run tools/peer-opencv (python3)");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "the peer failed (it needs python3, python3-venv and PyPI once): {stderr}");
    let report = gbshade::bench::peer::parse_report(&String::from_utf8_lossy(&run.stdout)).unwrap();
    assert_eq!((report.width, report.height, report.runs), (96, 72, 2));

    let (w, h, gbuffer) = read_exr(&dir.join("normal.exr"));
    let (_, _, curvature) = read_exr(&dir.join("curvature.exr"));
    let bytes = std::fs::read(&k_file).unwrap();
    let peer_k: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(peer_k.len(), (w * h) as usize);

    // Interior: every pixel within 6 of it covered (blur radius 3 plus the kernel's 2,
    // plus one), so no tap of either estimator reaches the silhouette, where the two
    // handle discontinuities differently (gbshade by rows, the peer in 2D).
    let covered = |x: i64, y: i64| {
        x >= 0 && y >= 0 && x < w as i64 && y < h as i64 && gbuffer[((y * w as i64 + x) * 4 + 3) as usize] > 0.0
    };
    let mut diffs = Vec::new();
    let mut convex = 0;
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            if !(-6..=6).all(|dy| (-6..=6).all(|dx| covered(x + dx, y + dy))) {
                continue;
            }
            let i = (y * w as i64 + x) as usize;
            let (ours, theirs) = (curvature[i * 4], peer_k[i]);
            assert!(theirs.is_finite(), "NaN from the peer at ({x}, {y})");
            convex += (ours < -0.1) as usize;
            diffs.push((ours - theirs).abs());
        }
    }
    assert!(diffs.len() > 1000, "only {} interior pixels", diffs.len());
    assert!(convex * 10 > diffs.len() * 9, "a sphere is convex: k < -0.1 on most of it");
    diffs.sort_by(f32::total_cmp);
    let (median, worst) = (diffs[diffs.len() / 2], diffs[diffs.len() - 1]);
    // Measured: median 6e-8, worst 1.1e-3 (float32 summation order, and the few interior
    // pixels near the rim where gbshade's relative-depth test drops a tap).
    assert!(median < 1e-5 && worst < 5e-3, "|k_gbshade - k_peer|: median {median}, worst {worst}");
}
