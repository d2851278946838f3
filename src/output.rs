//! Files gbshade writes: PNG (8 or 16 bits per channel), OpenEXR, animated PNG, GIF and
//! JSON. Each is written to a temporary name in the same folder and renamed into place,
//! so a failure never leaves a half-written file.

use crate::error::{Error, Result};
use image::{ExtendedColorType, ImageEncoder};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Makes `dir` ready to take output files: the one rule of every command's output paths
/// (images, --dump, --timings-out, bench, accuracy, batch jobs). Missing folders are
/// created, parents included; an existing file in the way, a folder that cannot be created
/// or one that takes no new files is an error naming the path. Run before any GPU work,
/// so a bad output path costs nothing.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    let refused = |path: &Path, kind: std::io::ErrorKind, why: String| Error::io(path, std::io::Error::new(kind, why));
    // The nearest part of the path that exists must be a folder.
    if let Some(existing) = dir.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists()) {
        if !existing.is_dir() {
            return Err(refused(
                existing,
                std::io::ErrorKind::NotADirectory,
                "a file, where an output folder is wanted".into(),
            ));
        }
    }
    if !dir.exists() {
        std::fs::create_dir_all(dir)
            .map_err(|e| refused(dir, e.kind(), format!("cannot create the output folder: {}", plain(&e))))?;
    }
    let probe = dir.join(format!(".gbshade-probe-{}", std::process::id()));
    File::create(&probe).map_err(|e| {
        let why = match e.kind() {
            // Creating a file in a folder that exists reports "no such file" on virtual file
            // systems (/proc, /sys): say what is the matter instead.
            std::io::ErrorKind::NotFound => {
                "the output folder exists but takes no new files (a virtual file system?)".into()
            }
            _ => format!("cannot create files in the output folder: {}", plain(&e)),
        };
        refused(dir, e.kind(), why)
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Makes the folder of the output file `path` ready (`prepare_dir`).
pub fn prepare_file(path: &Path) -> Result<()> {
    prepare_dir(&parent_dir(path))
}

/// An I/O error's own words, without " (os error N)".
fn plain(e: &std::io::Error) -> String {
    let text = e.to_string();
    match text.rfind(" (os error") {
        Some(at) => text[..at].to_string(),
        None => text,
    }
}

/// Checks an output PNG path before any GPU work: a `.png` name (a usage error otherwise)
/// in an existing, writable folder.
pub fn prepare_png(path: &Path) -> Result<()> {
    if path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("png") {
        return Err(Error::usage(format!("--out {path:?}: the output must be a .png file")));
    }
    prepare_file(path)
}

/// The image file an output name asks for, by its extension (in any case).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageKind {
    /// `.png` at 8 bits per channel: the sRGB-encoded colour target as it is.
    Png8,
    /// `.png` with `--png-depth 16`: the linear colour, sRGB-encoded to 16 bits.
    Png16,
    /// `.exr`: linear float RGBA, or a study view's raw values.
    Exr,
    /// `.apng`: an animated PNG of every view (`--turntable`), 8 bits.
    Apng,
    /// `.gif`: an animated GIF of every view (`--turntable`), 256 colours per frame.
    Gif,
}

impl ImageKind {
    /// The kind `path` names; `png_depth` (8 or 16) applies to `.png` only.
    pub fn from_path(path: &Path, png_depth: u8) -> Result<ImageKind> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let kind = match (extension.as_deref(), png_depth) {
            (Some("png"), 8) => ImageKind::Png8,
            (Some("png"), 16) => ImageKind::Png16,
            (Some("png"), d) => return Err(Error::usage(format!("--png-depth is {d}; allowed: 8 or 16"))),
            (Some("exr"), _) => ImageKind::Exr,
            (Some("apng"), _) => ImageKind::Apng,
            (Some("gif"), _) => ImageKind::Gif,
            _ => {
                return Err(Error::usage(format!(
                    "--out {path:?}: the output must be a .png, .exr, .apng or .gif file (or a folder ending in /)"
                )))
            }
        };
        if png_depth != 8 && !matches!(kind, ImageKind::Png16) {
            return Err(Error::usage(format!("--png-depth {png_depth} applies to .png outputs, not {path:?}")));
        }
        Ok(kind)
    }

    /// True for the kinds that hold every view of a turntable in one file.
    pub fn is_animation(self) -> bool {
        matches!(self, ImageKind::Apng | ImageKind::Gif)
    }
}

/// Checks an output image path before any GPU work: a name `ImageKind::from_path`
/// accepts, in an existing, writable folder.
pub fn prepare_image(path: &Path, png_depth: u8) -> Result<ImageKind> {
    let kind = ImageKind::from_path(path, png_depth)?;
    prepare_file(path)?;
    Ok(kind)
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
    let _span = crate::gpu::trace::span(crate::gpu::trace::Track::Output, name.clone());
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
/// Compressed as small as the encoder makes it (best compression, adaptive filters); an
/// image that is opaque everywhere is stored as RGB, without the alpha channel (as
/// `write_png16`: see `png_bytes`).
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let bytes = png_bytes(width, height, rgba).map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
    atomically(path, |file| file.write_all(&bytes).map_err(|e| Error::io(path, e)))
}

/// The PNG file `write_png` writes, in memory (`render --out -` sends it to standard output).
///
/// Both depths store the alpha channel only when some pixel is not opaque (a `--background`
/// with alpha below 1): an opaque image is RGB, a quarter smaller, and shows the same in
/// every viewer; a transparent one keeps its alpha. So an 8-bit and a 16-bit PNG of one
/// frame have the same channels.
pub fn png_bytes(width: u32, height: u32, rgba: &[u8]) -> Result<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let opaque = rgba.chunks_exact(4).all(|p| p[3] == 255);
    let rgb: Vec<u8>;
    let (pixels, color) = if opaque {
        rgb = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        (&rgb[..], ExtendedColorType::Rgb8)
    } else {
        (rgba, ExtendedColorType::Rgba8)
    };
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive)
        .write_image(pixels, width, height, color)
        .map_err(|e| Error::Output(format!("PNG encoding failed: {e}")))?;
    Ok(bytes)
}

/// RGBA16 pixels, rows top to bottom; RGB when every pixel is opaque (as `write_png`).
pub fn write_png16(path: &Path, width: u32, height: u32, rgba: &[u16]) -> Result<()> {
    let bytes = png16_bytes(width, height, rgba).map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
    atomically(path, |file| file.write_all(&bytes).map_err(|e| Error::io(path, e)))
}

/// The PNG file `write_png16` writes, in memory.
pub fn png16_bytes(width: u32, height: u32, rgba: &[u16]) -> Result<Vec<u8>> {
    let opaque = rgba.chunks_exact(4).all(|p| p[3] == u16::MAX);
    let rgb: Vec<u16>;
    let (pixels, color) = if opaque {
        rgb = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
        (&rgb[..], ExtendedColorType::Rgb16)
    } else {
        (rgba, ExtendedColorType::Rgba16)
    };
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(bytemuck::cast_slice(pixels), width, height, color)
        .map_err(|e| Error::Output(format!("PNG encoding failed: {e}")))?;
    Ok(bytes)
}

/// RGBA8 frames (each rows top to bottom, all `width` x `height`) as an animated PNG that
/// loops forever, `delay_ms` per frame. (The image crate decodes APNG but does not encode
/// it; the png crate it uses does.)
pub fn write_apng(path: &Path, width: u32, height: u32, frames: &[Vec<u8>], delay_ms: u16) -> Result<()> {
    let failed = |e: png::EncodingError| Error::Output(format!("{}: APNG encoding failed: {e}", path.display()));
    atomically(path, |file| {
        let mut encoder = png::Encoder::new(BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(frames.len() as u32, 0).map_err(failed)?;
        encoder.set_frame_delay(delay_ms, 1000).map_err(failed)?;
        let mut writer = encoder.write_header().map_err(failed)?;
        for frame in frames {
            writer.write_image_data(frame).map_err(failed)?;
        }
        writer.finish().map_err(failed)
    })
}

/// RGBA8 frames as an animated GIF that loops forever, `delay_ms` per frame (GIF counts in
/// hundredths of a second). Each frame is quantized to its own 256 colours.
pub fn write_gif(path: &Path, width: u32, height: u32, frames: &[Vec<u8>], delay_ms: u16) -> Result<()> {
    let failed = |e: image::ImageError| Error::Output(format!("{}: GIF encoding failed: {e}", path.display()));
    atomically(path, |file| {
        let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(file), 10);
        encoder.set_repeat(image::codecs::gif::Repeat::Infinite).map_err(failed)?;
        for frame in frames {
            let buffer = image::RgbaImage::from_raw(width, height, frame.clone())
                .ok_or_else(|| Error::Output(format!("{}: a frame has the wrong size", path.display())))?;
            let delay = image::Delay::from_numer_denom_ms(delay_ms as u32, 1);
            encoder.encode_frame(image::Frame::from_parts(buffer, 0, 0, delay)).map_err(failed)?;
        }
        Ok(())
    })
}

/// What each channel of a study view's EXR holds (`raw_view`), for the README and frame.json.
pub const RAW_VIEWS: &[(&str, &str)] = &[
    ("normals", "RGB: view-space unit normal n (x right, y up, z toward the eye); A: linear depth, 0 where no surface"),
    ("enhanced-normals", "RGB: enhanced normal n' (n when no enhancement ran); A: linear depth"),
    ("curvature", "R: k = tanh(s_k (k_u + k_v)) * w, k < 0 convex; G: k_u; B: k_v (per pixel, before tanh); A: w"),
    ("depth", "RGB: linear depth (-z_view, view units), 0 where no surface; A: 1 on a surface, 0 elsewhere"),
    ("curvature-u", "RGB: k_u (per pixel, before tanh); A: w"),
    ("curvature-v", "RGB: k_v (per pixel, before tanh); A: w"),
    ("curvature-weight", "RGB: w, the discontinuity weight of k; A: 1 on a surface, 0 elsewhere"),
    ("blurred-normals", "RGB: blurred normal n_s (not renormalized); A: linear depth"),
    (
        "mesh-curvature",
        "RGB: the mesh's own k1 + k2 per view unit, as the G-buffer draws it; A: 1 on a surface, 0 elsewhere",
    ),
];

/// The raw values a study view shows, as RGBA32F, from a frame rendered with
/// `read_buffers`: None for the lighting styles (whose EXR is the linear colour) or when
/// the buffer was not read back.
pub fn raw_view(style: crate::params::Style, output: &crate::renderer::RenderOutput) -> Option<Vec<f32>> {
    use crate::params::Style;
    match style {
        Style::Normals => output.normal_depth.clone(),
        Style::EnhancedNormals => output.enhanced.clone(),
        Style::Curvature => output.curvature.clone(),
        Style::Depth => output
            .normal_depth
            .as_ref()
            .map(|g| g.chunks_exact(4).flat_map(|t| [t[3], t[3], t[3], if t[3] > 0.0 { 1.0 } else { 0.0 }]).collect()),
        Style::CurvatureU | Style::CurvatureV | Style::CurvatureWeight => {
            let (normals, curvature) = (output.normal_depth.as_ref()?, output.curvature.as_ref()?);
            let channel = match style {
                Style::CurvatureU => 1,
                Style::CurvatureV => 2,
                _ => 3,
            };
            Some(
                normals
                    .chunks_exact(4)
                    .zip(curvature.chunks_exact(4))
                    .flat_map(|(g, c)| {
                        let v = c[channel];
                        let a = if channel == 3 {
                            if g[3] > 0.0 {
                                1.0
                            } else {
                                0.0
                            }
                        } else {
                            c[3]
                        };
                        [v, v, v, a]
                    })
                    .collect(),
            )
        }
        Style::BlurredNormals => output.blurred.clone(),
        Style::MeshCurvature => {
            let (normals, mesh) = (output.normal_depth.as_ref()?, output.mesh_curvature.as_ref()?);
            let covered = |g: &[f32]| if g[3] > 0.0 { 1.0 } else { 0.0 };
            Some(normals.chunks_exact(4).zip(mesh).flat_map(|(g, &m)| [m, m, m, covered(g)]).collect())
        }
        Style::Phong | Style::Toon | Style::Gooch => None,
    }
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

/// Pretty-printed JSON with a final newline.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    atomically(path, |file| {
        let mut text = serde_json::to_string_pretty(value).map_err(|e| Error::Output(e.to_string()))?;
        text.push('\n');
        file.write_all(text.as_bytes()).map_err(|e| Error::io(path, e))
    })
}

/// How frame.json's camera matrices map the model (its "matrices" text).
pub const CAMERA_MATRICES: &str = "Column-major 4x4 matrices (four columns of four). A point p of the model, in the coordinates its file has, reaches clip space as projection_matrix * view * model * (p, 1): model (f64) translates by the offset the loader recentred the mesh by (minus its bounding box's centre, so that f32 keeps a model far from the origin precise), view (f32) maps the recentred mesh to view space (x right, y up, looking down -z; linear depth = -z), projection_matrix maps view space to Vulkan clip space (depth 0 at near, 1 at far; NDC y up, +1 the top row). Far from the origin apply model in f64 before view: composed in f32 the offset loses its precision";

/// The contents of `frame.json`: everything needed to interpret the dumped buffers and
/// to reproduce the frame, the device and where its 1.3 features came from (`vulkan`:
/// gpu::api::ApiPath::describe), with the level of detail drawn (`lod`: what was loaded, what
/// was kept and what the check measured; null where the caller has none).
pub fn frame_report(
    model: &str,
    params: &crate::params::RenderParams,
    output: &crate::renderer::RenderOutput,
    device: &str,
    vulkan: &str,
    lod: Option<&crate::scene::lod::LodReport>,
) -> serde_json::Value {
    let mut camera = serde_json::json!(output.camera);
    camera["matrices"] = CAMERA_MATRICES.into();
    // The lights drawn with, the style's default ones included (RenderParams::lights is
    // empty for those).
    let mut params_json = serde_json::json!(params);
    params_json["lights"] = serde_json::json!(params.lights_in_use());
    serde_json::json!({
        "image": { "width": output.width, "height": output.height },
        "buffers_size": { "width": output.buffer_width, "height": output.buffer_height },
        "model": model,
        "camera": camera,
        "params": params_json,
        "device": device,
        "vulkan": vulkan,
        "passes_run": output.plan,
        "lod": lod,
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
