//! Shared helpers for the integration tests: a validated lavapipe renderer that fails
//! loudly (never skips) when no device exists, analytic pixel geometry, and image dumps
//! written on mismatch.
#![allow(dead_code)]

pub mod gltf;
pub mod looks;
pub mod trace;
pub mod xvfb;

use gbshade::params::RenderParams;
use gbshade::scene::{CameraParams, Mesh, Projection};
use gbshade::{GpuOptions, RenderOutput, Renderer, RunOptions};
use glam::{Vec2, Vec3};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// The device the tests render on: lavapipe unless GBSHADE_TEST_DEVICE names another.
pub fn test_device() -> String {
    std::env::var("GBSHADE_TEST_DEVICE").unwrap_or_else(|_| "llvmpipe".into())
}

/// A validated renderer and its turn: one at a time per test process (GpuOptions::validation
/// says why: the validation layer races when one thread creates or destroys a device while
/// another calls into Vulkan). It is used as a Renderer; `finish` ends it.
///
/// The tests of one binary share one renderer (`renderer`), made by the first and lent to
/// each in turn, so a binary pays for one device and its pipelines instead of one a test;
/// `fresh_renderer` makes one of the test's own (for what a renderer holds from earlier
/// frames: its pipelines, its targets) and validates its teardown.
pub struct TestRenderer {
    renderer: Option<Renderer>,
    /// Lent from the shared slot (and returned to it), or the test's own.
    shared: bool,
    /// How many validation messages the log held when this test's turn began.
    seen: usize,
    // Dropped after the renderer is returned or destroyed: the next test's turn begins once
    // this one's device is idle or gone.
    turn: MutexGuard<'static, Option<Renderer>>,
}

impl std::ops::Deref for TestRenderer {
    type Target = Renderer;
    fn deref(&self) -> &Renderer {
        self.renderer.as_ref().expect("held until finish")
    }
}

impl std::ops::DerefMut for TestRenderer {
    fn deref_mut(&mut self) -> &mut Renderer {
        self.renderer.as_mut().expect("held until finish")
    }
}

impl Drop for TestRenderer {
    /// A shared renderer goes back to the slot for the next test, unless this test panicked
    /// while holding it (it may have stopped mid-frame): then it is destroyed, and the next
    /// test makes a new one.
    fn drop(&mut self) {
        if let Some(renderer) = self.renderer.take() {
            if self.shared && !std::thread::panicking() {
                *self.turn = Some(renderer);
            }
        }
    }
}

/// The renderer the tests of this process share, in the slot while no test holds it, and
/// whose turn it is to hold a validated renderer.
static TURN: Mutex<Option<Renderer>> = Mutex::new(None);

fn take_turn() -> MutexGuard<'static, Option<Renderer>> {
    // A test that panicked while holding its turn poisons the lock; the turn is still free
    // (and the slot empty: the panicking test's renderer was destroyed, not returned).
    TURN.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn new_renderer() -> Renderer {
    new_renderer_with(GpuOptions::default())
}

fn new_renderer_with(base: GpuOptions) -> Renderer {
    let options = GpuOptions { device: Some(test_device()), validation: true, print_validation: false, ..base };
    Renderer::new(&options).unwrap_or_else(|e| {
        panic!(
            "the tests need a Vulkan device named {:?} with validation layers: {e}\n\
             install them with: apt-get install mesa-vulkan-drivers vulkan-validationlayers libvulkan1",
            test_device()
        )
    })
}

/// The shared renderer's teardown, validated when the test process exits (after the last
/// test): a message there (an object left undestroyed, say) fails the binary, with exit
/// code 101 as a failed test.
extern "C" fn destroy_shared_at_exit() {
    // try_lock: a test still holding its turn at exit (it cannot, libtest has joined every
    // test) must not hang the process.
    let shared = match TURN.try_lock() {
        Ok(mut slot) => slot.take(),
        Err(std::sync::TryLockError::Poisoned(poisoned)) => poisoned.into_inner().take(),
        Err(std::sync::TryLockError::WouldBlock) => None,
    };
    let Some(renderer) = shared else { return };
    let log = renderer.gpu().validation_log().expect("tests run with validation");
    let seen = log.messages().len();
    drop(renderer);
    let messages = log.messages().split_off(seen);
    if !messages.is_empty() {
        eprintln!("the shared renderer's teardown: {} validation message(s):\n{}", messages.len(), messages.join("\n"));
        // SAFETY: ends the process without running the remaining exit handlers.
        unsafe { libc::_exit(101) };
    }
}

fn message_count(renderer: &Renderer) -> usize {
    renderer.gpu().validation_log().expect("tests run with validation").messages().len()
}

/// The shared renderer on the test device with validation (and synchronization validation)
/// on, once no other test of this process holds it; made by the first test that asks. Its
/// messages are collected for `finish`, not printed.
pub fn renderer() -> TestRenderer {
    let mut turn = take_turn();
    let renderer = turn.take().unwrap_or_else(|| {
        let renderer = new_renderer();
        // After the device is made, so that it runs before the layers' own exit handlers.
        static AT_EXIT: std::sync::Once = std::sync::Once::new();
        // SAFETY: atexit with a function that takes nothing and does not unwind out (it
        // ends the process with _exit instead of panicking).
        AT_EXIT.call_once(|| assert_eq!(unsafe { libc::atexit(destroy_shared_at_exit) }, 0, "atexit"));
        renderer
    });
    let seen = message_count(&renderer);
    TestRenderer { renderer: Some(renderer), shared: true, seen, turn }
}

/// A renderer of the test's own, made now (not shared), for a test that needs one with
/// nothing of earlier tests in it; `finish` destroys it and validates the teardown too.
pub fn fresh_renderer() -> TestRenderer {
    let turn = take_turn();
    TestRenderer { renderer: Some(new_renderer()), shared: false, seen: 0, turn }
}

/// As `fresh_renderer`, on a device opened with `options` (the test device and validation
/// are set over them): `GpuOptions { vulkan_1_2: true, .. }` for the Vulkan 1.2 path.
pub fn fresh_renderer_with(options: GpuOptions) -> TestRenderer {
    let turn = take_turn();
    TestRenderer { renderer: Some(new_renderer_with(options)), shared: false, seen: 0, turn }
}

/// Fails on any validation message since the test's turn began. A renderer of the test's
/// own is destroyed first (so teardown is validated too); the shared one goes back to the
/// slot, unless it had messages (then it is destroyed, and the next test makes a new one).
pub fn finish(mut renderer: TestRenderer) {
    let held = renderer.renderer.take().expect("held until finish");
    let log = held.gpu().validation_log().expect("tests run with validation");
    let clean = log.messages().len() == renderer.seen;
    if renderer.shared && clean {
        renderer.renderer = Some(held);
    } else {
        drop(held);
    }
    let messages = log.messages().split_off(renderer.seen);
    drop(renderer);
    assert!(messages.is_empty(), "{} validation message(s):\n{}", messages.len(), messages.join("\n"));
}

/// Renders `mesh` once with `params`, reading the G-buffer back too.
pub fn render(renderer: &mut Renderer, mesh: &Mesh, params: &RenderParams) -> RenderOutput {
    let gpu_mesh = renderer.upload(mesh).expect("upload");
    renderer.render(&gpu_mesh, params, &RunOptions { read_buffers: true, ..Default::default() }).expect("render")
}

pub fn ortho_params(width: u32, height: u32) -> RenderParams {
    RenderParams {
        width,
        height,
        camera: CameraParams { projection: Projection::Ortho, ..Default::default() },
        ..Default::default()
    }
}

/// View-space (x, y) of the centre of pixel (i, j) under an orthographic camera whose view
/// axis passes through the image centre; rows grow downward, view y upward.
pub fn ortho_pixel_xy(out: &RenderOutput, i: u32, j: u32) -> Vec2 {
    let s = out.camera.view_units_per_pixel.expect("orthographic");
    Vec2::new((i as f32 + 0.5 - out.width as f32 / 2.0) * s, (out.height as f32 / 2.0 - j as f32 - 0.5) * s)
}

/// The G-buffer texel at (i, j): (normal, linear depth).
pub fn gbuffer_at(out: &RenderOutput, i: u32, j: u32) -> (Vec3, f32) {
    let g = out.normal_depth.as_ref().expect("G-buffer read back");
    let k = 4 * (j * out.width + i) as usize;
    (Vec3::new(g[k], g[k + 1], g[k + 2]), g[k + 3])
}

pub fn color_at(out: &RenderOutput, i: u32, j: u32) -> [u8; 4] {
    let k = 4 * (j * out.width + i) as usize;
    out.color[k..k + 4].try_into().unwrap()
}

/// The sRGB transfer function, as the RGBA8_SRGB target encodes linear values.
pub fn srgb_encode(linear: f32) -> f32 {
    gbshade::srgb::srgb_encode(linear)
}

/// A finished command's standard error, as text.
pub fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts the exit code and that standard error contains `message`.
pub fn assert_exit(out: &std::process::Output, code: i32, message: &str) {
    assert_eq!(out.status.code(), Some(code), "stderr: {}", stderr(out));
    assert!(stderr(out).contains(message), "expected {message:?} in stderr: {}", stderr(out));
}

/// Where failing tests leave their images: target/test-output/NAME.
pub fn output_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("test-output").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the actual image, the expected one and their amplified difference for a failing
/// comparison, and returns the folder.
pub fn dump_mismatch(name: &str, width: u32, height: u32, actual: &[u8], expected: &[u8]) -> PathBuf {
    let dir = output_dir(name);
    let diff: Vec<u8> = actual
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .flat_map(|(a, e)| {
            let d = |k: usize| (a[k].abs_diff(e[k]) as u32 * 16).min(255) as u8;
            [d(0), d(1), d(2), 255]
        })
        .collect();
    gbshade::output::write_png(&dir.join("actual.png"), width, height, actual).unwrap();
    gbshade::output::write_png(&dir.join("expected.png"), width, height, expected).unwrap();
    gbshade::output::write_png(&dir.join("difference_x16.png"), width, height, &diff).unwrap();
    dir
}

/// The curvature texel at (i, j): (k, k_u, k_v, w), k_u and k_v per pixel.
pub fn curvature_at(out: &RenderOutput, i: u32, j: u32) -> [f32; 4] {
    let c = out.curvature.as_ref().expect("curvature pass ran and was read back");
    let k = 4 * (j * out.width + i) as usize;
    [c[k], c[k + 1], c[k + 2], c[k + 3]]
}

/// The direction of k_u at (i, j), view x and y.
pub fn direction_at(out: &RenderOutput, i: u32, j: u32) -> Vec2 {
    let d = out.direction.as_ref().expect("curvature pass ran and was read back");
    let k = 4 * (j * out.width + i) as usize;
    Vec2::new(d[k], d[k + 1])
}

/// Orthographic, Geometry-based Shading on the unenhanced normals (n' = n) with the
/// paper's estimator (hessian): the estimator alone, as the curvature tests want it
/// (tests/techniques/estimators.rs sets the others).
pub fn estimator_params(width: u32, height: u32, kernel: u32) -> RenderParams {
    let mut params = ortho_params(width, height);
    params.technique = gbshade::params::Technique::Gbs;
    params.enhancement.normal_mode = gbshade::params::NormalMode::None;
    params.enhancement.kernel = kernel;
    params.enhancement.estimator = gbshade::params::Estimator::Hessian;
    params
}

/// Mean and standard deviation.
pub fn mean_std(values: &[f32]) -> (f32, f32) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().map(|&v| v as f64).sum::<f64>() / n;
    let var = values.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n;
    (mean as f32, var.sqrt() as f32)
}

/// A deterministic pseudo-random number in [-1, 1] for index i (a hash, no state).
pub fn hash_noise(i: u32, salt: u32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ salt.wrapping_mul(0x85EB_CA6B);
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    (x as f32 / u32::MAX as f32) * 2.0 - 1.0
}

/// Runs the gbshade binary with validation on (any message makes it exit 1).
pub fn gbshade(args: &[&str]) -> std::process::Output {
    gbshade_in(std::path::Path::new("."), args)
}

/// Runs the gbshade binary as `gbshade`, from the folder `dir`.
pub fn gbshade_in(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .current_dir(dir)
        .args(args)
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .output()
        .expect("run gbshade")
}
