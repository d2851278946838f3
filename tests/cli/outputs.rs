//! The image files `render` writes besides the 8-bit PNG, read back and compared with it:
//! 16-bit PNG and EXR colour (within the 8-bit image's rounding), the study views' raw
//! values in EXR (equal to the buffers --dump writes), and turntables as numbered files,
//! animated PNG and GIF (each view equal to a render at that yaw).

use crate::common;

use common::gbshade;
use gbshade::srgb;
use image::AnimationDecoder;
use std::path::Path;

fn run(args: &[&str]) {
    let out = gbshade(args);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn the_stop_gap_linear_colour_round_trips_every_8_bit_code() {
    // Until the frame reads back its colour before the 8-bit encode, the float outputs
    // decode the sRGB bytes: each code must come back as exactly itself at 16 bits.
    let codes: Vec<u8> = (0..=255u8).flat_map(|c| [c, 255 - c, c / 2, c]).collect();
    let sixteen = srgb::srgb16_from_linear(&srgb::linear_from_srgb8(&codes));
    for (c8, c16) in codes.iter().zip(&sixteen) {
        assert_eq!(*c16, *c8 as u16 * 257, "code {c8}");
    }
    // And the encoding is the sRGB curve: linear 0.5 encodes to 0.73536, 48192 of 65535.
    assert_eq!(srgb::srgb16_from_linear(&[0.5, 0.0, 1.0, 0.5])[..], [48192, 0, 65535, 32768]);
}

#[test]
fn sixteen_bit_png_and_exr_agree_with_the_8_bit_image() {
    let dir = common::output_dir("outputs/depths");
    let (png8, png16, exr) = (dir.join("c8.png"), dir.join("c16.png"), dir.join("c.exr"));
    let base = ["render", "--size", "48x36", "--model", "builtin:torus", "--background", "0.2,0.3,0.4,0"];
    run(&[&base[..], &["--out", s(&png8)]].concat());
    run(&[&base[..], &["--out", s(&png16), "--png-depth", "16"]].concat());
    run(&[&base[..], &["--out", s(&exr)]].concat());
    let eight = image::open(&png8).unwrap().to_rgba8();
    let sixteen = image::open(&png16).unwrap();
    assert_eq!(sixteen.color(), image::ColorType::Rgba16, "a 16-bit file, not 8 bits widened on reading");
    let sixteen = sixteen.to_rgba16();
    let float = image::open(&exr).unwrap().to_rgba32f();
    let (mut covered, mut worst) = (0, 0f32);
    for ((p8, p16), pf) in eight.pixels().zip(sixteen.pixels()).zip(float.pixels()) {
        for c in 0..4 {
            // The 16-bit and float colours are the shading's linear colour, exactly encoded;
            // the 8-bit target is the device's sRGB encoding of the same value, whose
            // rounding is not exact (Vulkan allows the sRGB encode an error of up to one
            // step; lavapipe's measured worst is printed): one step.
            let from16 = p16.0[c] as f32 / 257.0;
            worst = worst.max((from16 - p8.0[c] as f32).abs());
            assert!((from16 - p8.0[c] as f32).abs() <= 1.0, "16-bit {p16:?} vs 8-bit {p8:?}");
            let encoded = if c == 3 { pf.0[c] } else { srgb::srgb_encode(pf.0[c]) };
            assert!((encoded * 255.0 - p8.0[c] as f32).abs() <= 1.0, "EXR {pf:?} vs 8-bit {p8:?}");
        }
        covered += (p8.0[3] == 255) as u32;
    }
    assert!(covered > 100, "the torus covers part of the frame ({covered} pixels)");
    eprintln!("16-bit against the 8-bit target: worst {worst} of a step");
    // The float colour is the shading's own, finer than the 8-bit image: most covered
    // pixels fall between 8-bit codes (a colour decoded from the 8-bit image would sit on
    // them), and the background is the given 0.2 itself, not its 8-bit rounding.
    let between = float
        .pixels()
        .filter(|p| p.0[3] == 1.0)
        .filter(|p| (0..3).any(|c| ((srgb::srgb_encode(p.0[c]) * 255.0).fract() - 0.5).abs() < 0.45))
        .count();
    assert!(between * 2 > covered as usize, "{between} of {covered} covered pixels between 8-bit codes");
    let corner = float.get_pixel(0, 0).0;
    assert!((corner[0] - 0.2).abs() < 1e-6 && corner[3] == 0.0, "{corner:?}");
}

#[test]
fn study_views_write_their_raw_values_to_exr() {
    let dir = common::output_dir("outputs/raw");
    for (style, dumped, channels) in [
        ("curvature", "curvature.exr", 0..4),
        ("normals", "normal.exr", 0..4),
        ("enhanced-normals", "enhanced_normal.exr", 0..4),
        ("depth", "normal.exr", 0..0),
    ] {
        let exr = dir.join(format!("{style}.exr"));
        let dump = dir.join(format!("{style}-dump"));
        run(&["render", "--size", "40x30", "--style", style, "--out", s(&exr), "--dump", s(&dump)]);
        let raw = image::open(&exr).unwrap().to_rgba32f();
        let buffer = image::open(dump.join(dumped)).unwrap().to_rgba32f();
        let mut nonzero = 0;
        for (r, b) in raw.pixels().zip(buffer.pixels()) {
            for c in channels.clone() {
                assert_eq!(r.0[c], b.0[c], "{style} channel {c}");
            }
            if style == "depth" {
                // Depth in R, G and B; coverage in A.
                assert!(r.0[0] == b.0[3] && r.0[1] == b.0[3] && r.0[3] == (b.0[3] > 0.0) as u32 as f32);
            }
            nonzero += (r.0[0] != 0.0) as u32;
        }
        assert!(nonzero > 0, "{style}: raw values, not an empty image");
    }
    // The curvature EXR is k itself: signed, in [-1, 1], not the colour scale's [0, 1] RGB.
    let k = image::open(dir.join("curvature.exr")).unwrap().to_rgba32f();
    assert!(k.pixels().any(|p| p.0[0] < 0.0) && k.pixels().all(|p| (-1.0..=1.0).contains(&p.0[0])));
}

#[test]
fn turntables_are_numbered_views_or_one_animation() {
    let dir = common::output_dir("outputs/turntable");
    let base = ["render", "--size", "40x30", "--model", "builtin:torus", "--yaw", "10", "--turntable", "4"];
    run(&[&base[..], &["--out", s(&dir.join("t.png"))]].concat());
    run(&[&base[..], &["--out", s(&dir.join("t.apng"))]].concat());
    run(&[&base[..], &["--out", s(&dir.join("t.gif")), "--frame-ms", "50"]].concat());
    // View 1 is yaw 10 + 90: the same image as rendering that yaw alone.
    run(&[
        "render",
        "--size",
        "40x30",
        "--model",
        "builtin:torus",
        "--yaw",
        "100",
        "--out",
        s(&dir.join("yaw100.png")),
    ]);
    let view = |name: &str| image::open(dir.join(name)).unwrap().to_rgba8();
    assert_eq!(view("t-001.png"), view("yaw100.png"));
    assert_ne!(view("t-000.png"), view("t-001.png"));
    assert!(!dir.join("t-004.png").exists());
    let apng =
        image::codecs::png::PngDecoder::new(std::io::BufReader::new(std::fs::File::open(dir.join("t.apng")).unwrap()))
            .unwrap()
            .apng()
            .unwrap();
    let frames = apng.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 4);
    for (k, frame) in frames.iter().enumerate() {
        assert_eq!(frame.buffer(), &view(&format!("t-00{k}.png")), "APNG frame {k}");
    }
    let gif =
        image::codecs::gif::GifDecoder::new(std::io::BufReader::new(std::fs::File::open(dir.join("t.gif")).unwrap()))
            .unwrap();
    let frames = gif.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 4);
    assert_eq!(frames[0].delay().numer_denom_ms(), (50, 1));
}
