//! Files gbshade writes: PNG, OpenEXR and JSON. Each is written to a temporary name in
//! the same folder and renamed into place, so a failure never leaves a half-written file.

use crate::error::{Error, Result};
use image::{ExtendedColorType, ImageEncoder};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Fails unless `dir` is an existing folder a file can be written in; with `create`, a
/// missing `dir` is made first (its parent must exist). Run before any GPU work, so a bad
/// output path costs nothing.
pub fn prepare_dir(dir: &Path, create: bool) -> Result<()> {
    if !dir.exists() {
        let parent = parent_dir(dir);
        if !create || !parent.is_dir() {
            return Err(Error::io(
                dir,
                std::io::Error::new(std::io::ErrorKind::NotFound, "the output folder does not exist"),
            ));
        }
        std::fs::create_dir(dir).map_err(|e| Error::io(dir, e))?;
    }
    if !dir.is_dir() {
        return Err(Error::io(dir, std::io::Error::other("not a folder")));
    }
    let probe = dir.join(format!(".gbshade-probe-{}", std::process::id()));
    File::create(&probe).map_err(|e| {
        Error::io(dir, std::io::Error::new(e.kind(), format!("cannot write in the output folder: {e}")))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks an output PNG path before any GPU work: a `.png` name (a usage error otherwise)
/// in an existing, writable folder.
pub fn prepare_png(path: &Path) -> Result<()> {
    if path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("png") {
        return Err(Error::usage(format!("--out {path:?}: the output must be a .png file")));
    }
    prepare_dir(&parent_dir(path), false)
}

/// The folder a file will be written into ("." for a bare file name).
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes through `write` into a temporary file next to `path`, then renames it.
fn atomically(path: &Path, write: impl FnOnce(&mut File) -> Result<()>) -> Result<()> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = parent_dir(path).join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut file = File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        write(&mut file)?;
        file.sync_all().map_err(|e| Error::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// RGBA8 pixels, rows top to bottom.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    atomically(path, |file| {
        let encoder = image::codecs::png::PngEncoder::new(BufWriter::new(file));
        encoder
            .write_image(rgba, width, height, ExtendedColorType::Rgba8)
            .map_err(|e| Error::Output(format!("{}: PNG encoding failed: {e}", path.display())))
    })
}

/// RGBA32F pixels (channels R, G, B, A), rows top to bottom.
pub fn write_exr(path: &Path, width: u32, height: u32, rgba: &[f32]) -> Result<()> {
    atomically(path, |file| {
        let encoder = image::codecs::openexr::OpenExrEncoder::new(file);
        encoder
            .write_image(bytemuck::cast_slice(rgba), width, height, ExtendedColorType::Rgba32F)
            .map_err(|e| Error::Output(format!("{}: OpenEXR encoding failed: {e}", path.display())))
    })
}

pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    atomically(path, |file| {
        let mut text = serde_json::to_string_pretty(value).map_err(|e| Error::Output(e.to_string()))?;
        text.push('\n');
        file.write_all(text.as_bytes()).map_err(|e| Error::io(path, e))
    })
}

/// The contents of `frame.json`: everything needed to interpret the dumped buffers and
/// to reproduce the frame.
pub fn frame_report(
    model: &str,
    params: &crate::RenderParams,
    output: &crate::RenderOutput,
    device: &str,
) -> serde_json::Value {
    serde_json::json!({
        "image": { "width": output.width, "height": output.height },
        "model": model,
        "camera": output.camera,
        "params": params,
        "device": device,
        "passes_run": output.plan,
        "timings_ms": output.timings,
        "buffers": {
            "normal.exr": "RGB: view-space unit normal (x right, y up, z toward the eye); A: linear depth (-z_view), 0 where no surface",
            "enhanced_normal.exr": "RGB: enhanced normal n' (the G-buffer normal when no enhancement ran); A: linear depth",
            "blurred_normal.exr": "RGB: the blurred normal n_s (not renormalized: |n_s| <= 1); A: linear depth. Only when the enhancement passes ran",
            "sharpen_difference.exr": "RGB: the scaled difference lambda_n (n - n_s) of eq. 6 (the paper's Fig. 5), with lambda_n = --sharpen; A: linear depth. Only when the enhancement passes ran",
            "curvature.exr": "R: k = tanh(s_k (k_u + k_v)) * w, k < 0 convex; G: k_u, B: k_v (per pixel, before tanh, k_u <= k_v); A: w, the discontinuity weight. Absent when the curvature pass did not run",
        },
    })
}

/// The scaled difference lambda_n (n - n_s) of eq. 6 per pixel (RGB), depth in A, from the
/// G-buffer and the blurred normals (both RGBA32F); background stays 0.
pub fn sharpen_difference(normal_depth: &[f32], blurred: &[f32], lambda_n: f32) -> Vec<f32> {
    normal_depth
        .chunks_exact(4)
        .zip(blurred.chunks_exact(4))
        .flat_map(|(n, s)| {
            if n[3] <= 0.0 {
                return [0.0; 4];
            }
            [lambda_n * (n[0] - s[0]), lambda_n * (n[1] - s[1]), lambda_n * (n[2] - s[2]), n[3]]
        })
        .collect()
}
