//! `gbshade view` in a real window under a real X server: the tests start Xvfb on a free
//! display themselves (tools/setup-debian installs it, with xdotool for input and x11-apps
//! for xwd, the X server's own window capture), and fail, never skip, without them. Every
//! run has validation and synchronization validation on (GBSHADE_VALIDATION=1): the viewer
//! exits 1 on any message, so exit 0 means none. Every wait has a generous timeout that
//! only catches a hang.

mod common;

use common::xvfb::{Xvfb, SETUP};

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Long enough for a validated lavapipe start and a few frames on a loaded 2-core machine.
const HANG: Duration = Duration::from_secs(180);

/// A running `gbshade view`: its standard output and error as lines, as they come.
struct Viewer {
    child: Child,
    stdout: mpsc::Receiver<String>,
    stderr: mpsc::Receiver<String>,
    err_text: std::sync::Arc<std::sync::Mutex<String>>,
}

fn lines(
    stream: impl Read + Send + 'static,
    keep: Option<std::sync::Arc<std::sync::Mutex<String>>>,
) -> mpsc::Receiver<String> {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            if let Some(k) = &keep {
                k.lock().unwrap().push_str(&format!("{line}\n"));
            }
            let _ = send.send(line);
        }
    });
    receive
}

impl Viewer {
    fn start(x: &Xvfb, args: &[&str]) -> Viewer {
        let mut child = x
            .command(env!("CARGO_BIN_EXE_gbshade"))
            .arg("view")
            .args(args)
            .args(["--device", &common::test_device()])
            .env("GBSHADE_VALIDATION", "1")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start gbshade view");
        let err_text = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let stdout = lines(child.stdout.take().unwrap(), None);
        let stderr = lines(child.stderr.take().unwrap(), Some(err_text.clone()));
        Viewer { child, stdout, stderr, err_text }
    }

    /// The window's X id, once the first frame is shown.
    fn window(&self) -> String {
        let deadline = Instant::now() + HANG;
        while let Ok(line) = self.stderr.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
            if let Some(rest) = line.strip_prefix("gbshade: view: window ") {
                return rest.split_whitespace().next().unwrap().to_string();
            }
        }
        panic!("the viewer showed no window; stderr:\n{}", self.err_text.lock().unwrap());
    }

    fn next_stdout(&self) -> String {
        self.stdout
            .recv_timeout(HANG)
            .unwrap_or_else(|_| panic!("no output; stderr:\n{}", self.err_text.lock().unwrap()))
    }

    /// Waits for the viewer to end and returns its standard error.
    fn finish(mut self) -> (Option<i32>, String) {
        let deadline = Instant::now() + HANG;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                std::thread::sleep(Duration::from_millis(200)); // the reader threads drain
                return (status.code(), self.err_text.lock().unwrap().clone());
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the viewer did not end; stderr:\n{}", self.err_text.lock().unwrap());
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The viewer ended cleanly: exit 0 (so no validation message), nothing leaked.
fn assert_clean((code, stderr): &(Option<i32>, String)) {
    assert_eq!(*code, Some(0), "stderr:\n{stderr}");
    assert!(!stderr.contains("leaked") && !stderr.contains("validation:"), "stderr:\n{stderr}");
}

/// RGB rows of an image file.
fn png_rgb(path: &Path) -> (u32, u32, Vec<u8>) {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    (image.width(), image.height(), image.into_raw())
}

/// `gbshade render` of the words a viewer printed (its `gbshade render` command), to `out`.
fn render_printed(command: &str, out: &Path) -> (u32, u32, Vec<u8>) {
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(&words[..2], ["gbshade", "render"], "{command}");
    let result = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(&words[1..])
        .args(["--device", &common::test_device(), "--out"])
        .arg(out)
        .env("GBSHADE_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(result.status.success(), "{command}: {}", common::stderr(&result));
    png_rgb(out)
}

/// The window as the X server holds it (xwd, ZPixmap at 24 or 32 bits per pixel), RGB rows.
fn capture(x: &Xvfb, window: &str) -> (u32, u32, Vec<u8>) {
    let out =
        x.command("xwd").args(["-silent", "-id", window]).output().unwrap_or_else(|e| panic!("xwd: {e}: {SETUP}"));
    assert!(out.status.success(), "xwd: {}", String::from_utf8_lossy(&out.stderr));
    let d = out.stdout;
    let field = |i: usize| u32::from_be_bytes(d[4 * i..4 * i + 4].try_into().unwrap());
    let (header, width, height, byte_order) = (field(0) as usize, field(4), field(5), field(7));
    let (bits, line, ncolors) = (field(11) as usize, field(12) as usize, field(19) as usize);
    let masks = [field(14), field(15), field(16)];
    assert!(bits == 32 || bits == 24, "xwd: {bits} bits per pixel");
    let pixels = &d[header + 12 * ncolors..];
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for j in 0..height as usize {
        for i in 0..width as usize {
            let at = j * line + i * bits / 8;
            let mut b = [0u8; 4];
            b[..bits / 8].copy_from_slice(&pixels[at..at + bits / 8]);
            let v = if byte_order == 0 { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) >> (32 - bits) };
            for m in masks {
                rgb.push(((v & m) >> m.trailing_zeros()) as u8);
            }
        }
    }
    (width, height, rgb)
}

/// The largest channel difference of two images of one size (None when the sizes differ).
fn max_difference(a: &(u32, u32, Vec<u8>), b: &(u32, u32, Vec<u8>)) -> Option<u8> {
    ((a.0, a.1) == (b.0, b.1)).then(|| a.2.iter().zip(&b.2).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0))
}

fn xdotool(x: &Xvfb, args: &[&str]) {
    let out = x.command("xdotool").args(args).output().unwrap_or_else(|e| panic!("xdotool: {e}: {SETUP}"));
    assert!(out.status.success(), "xdotool {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// Captures the window until it matches `expected` within 1/255 (a frame may still be on
/// its way), for at most a generous while; returns the last difference.
fn window_matches(x: &Xvfb, window: &str, expected: &(u32, u32, Vec<u8>)) -> Option<u8> {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let diff = max_difference(&capture(x, window), expected);
        if diff.is_some_and(|d| d <= 1) || Instant::now() > deadline {
            return diff;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn dir(name: &str) -> PathBuf {
    let d = common::output_dir(name);
    for entry in std::fs::read_dir(&d).unwrap().flatten() {
        let _ = std::fs::remove_file(entry.path());
    }
    d
}

#[test]
fn a_scripted_screenshot_is_the_render_of_the_printed_command() {
    let x = Xvfb::start();
    let out = dir("view-script");
    let script = out.join("script.txt");
    let shot = out.join("shot.png");
    std::fs::write(
        &script,
        format!(
            "# a view no flag gave\nset style toon\nset kernel 7\norbit 40 -20\npan 0.25 -0.1\nzoom 1.4\nwait 2\nprint-command\nscreenshot {}\nquit\n",
            shot.display()
        ),
    )
    .unwrap();
    let args = ["builtin:torus", "--size", "200x150", "--print-frame", "--script", script.to_str().unwrap()];
    let viewer = Viewer::start(&x, &args);
    // --print-frame lists the frame with its present step, numbered after the shading.
    let mut listing = Vec::new();
    let command = loop {
        let line = viewer.next_stdout();
        if line.starts_with("gbshade render") {
            break line;
        }
        listing.push(line);
    };
    let steps: Vec<&String> = listing.iter().filter(|l| !l.trim_start().starts_with("barrier")).collect();
    let present = steps.iter().position(|l| l.contains("present") && l.contains("blit")).expect("a present step");
    assert!(
        steps[present].contains("reads color; writes swapchain.") && steps[present - 1].contains("shade"),
        "{listing:#?}"
    );
    assert_clean(&viewer.finish());
    for flag in
        ["--style toon", "--kernel 7", "--yaw -40", "--pitch -20", "--zoom 1.4", "--pan 0.25,-0.1", "--size 200x150"]
    {
        assert!(command.contains(flag), "{flag} missing from {command}");
    }
    let expected = render_printed(&command, &out.join("render.png"));
    let diff = max_difference(&png_rgb(&shot), &expected);
    assert!(diff.is_some_and(|d| d <= 1), "screenshot against render: {diff:?}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("shot.frame.json")).unwrap()).unwrap();
    assert_eq!(report["params"]["style"]["style"], "toon", "{report}");
}

#[test]
fn the_window_shows_the_render_and_real_input_changes_it() {
    let x = Xvfb::start();
    let out = dir("view-window");
    let viewer = Viewer::start(&x, &["builtin:relief", "--size", "240x180", "--style", "gooch", "--panel", "off"]);
    let window = viewer.window();
    // What the X server shows is `gbshade render` of the starting flags.
    let start = render_printed("gbshade render builtin:relief --size 240x180 --style gooch", &out.join("start.png"));
    let diff = window_matches(&x, &window, &start);
    assert!(diff.is_some_and(|d| d <= 1), "the window against render at the start: {diff:?}");

    // A drag with the left button orbits; key 1 picks the first style (phong); C prints.
    // XTEST input (not XSendEvent, which clients may ignore), to the focused window: with
    // no window manager, nothing focuses it but us.
    xdotool(&x, &["windowfocus", "--sync", &window]);
    xdotool(&x, &["mousemove", "--window", &window, "60", "90"]);
    xdotool(&x, &["mousedown", "1"]);
    xdotool(&x, &["mousemove", "--window", &window, "120", "110"]);
    xdotool(&x, &["mouseup", "1"]);
    xdotool(&x, &["key", "1"]);
    xdotool(&x, &["key", "c"]);
    let command = viewer.next_stdout();
    assert!(command.contains("--yaw -30") && command.contains("--pitch 10"), "the drag did not orbit: {command}");
    assert!(!command.contains("--style"), "key 1 did not pick phong: {command}");
    let after = render_printed(&command, &out.join("after.png"));
    assert!(max_difference(&after, &start).is_some_and(|d| d > 16), "the view did not change");
    let diff = window_matches(&x, &window, &after);
    assert!(diff.is_some_and(|d| d <= 1), "the window against render of the printed command: {diff:?}");
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

#[test]
fn resizing_ten_times_leaks_nothing_and_validates_clean() {
    let x = Xvfb::start();
    let out = dir("view-resize");
    let script = out.join("resize.txt");
    let sizes = [(320, 240), (200, 300), (640, 120), (97, 61), (300, 300)];
    let mut text = String::new();
    for k in 0..10 {
        let (w, h) = sizes[k % sizes.len()];
        text.push_str(&format!("resize {w} {h}\nwait 1\n"));
    }
    text.push_str("print-command\nquit\n");
    std::fs::write(&script, text).unwrap();
    let viewer = Viewer::start(&x, &["builtin:sphere", "--size", "160x120", "--script", script.to_str().unwrap()]);
    let command = viewer.next_stdout();
    let finished = viewer.finish();
    assert_clean(&finished);
    assert!(command.contains("--size 300x300"), "the last resize is the view's size: {command}");
    let frames: u32 = finished
        .1
        .lines()
        .find_map(|l| l.strip_prefix("gbshade: view: ")?.split(" frame(s)").next()?.parse().ok())
        .unwrap_or_else(|| panic!("no summary: {}", finished.1));
    assert!(frames >= 11, "a frame after each resize: {frames}");
}

/// A rect in pixels: x, y, width, height.
type Rect = [f32; 4];

/// The panel's rect and its widgets' from `print-panel`'s lines.
fn read_panel(viewer: &Viewer) -> (Rect, Vec<(String, Rect)>) {
    let numbers = |words: &[&str]| -> Rect {
        let v: Vec<f32> = words.iter().map(|w| w.parse().unwrap()).collect();
        [v[0], v[1], v[2], v[3]]
    };
    let mut panel = None;
    let mut widgets = Vec::new();
    loop {
        let line = viewer.next_stdout();
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["panel", "end"] => break,
            ["panel", "none"] => panic!("no panel shown"),
            ["panel", rest @ ..] => panel = Some(numbers(rest)),
            ["widget", name, rest @ ..] => widgets.push((name.to_string(), numbers(rest))),
            _ => {}
        }
    }
    (panel.expect("a panel line"), widgets)
}

/// A capture `a` of the window against `b`, an image of the 3D view (a render at its
/// size, which lies at the window's top left, beside the panel): the largest channel
/// difference over the view, and the contrast inside the panel's `rect` of `a` (its
/// largest channel value less its smallest: text on the panel's fill when it is drawn).
fn difference_around(a: &(u32, u32, Vec<u8>), b: &(u32, u32, Vec<u8>), rect: Rect) -> (u8, u8) {
    assert!(a.0 >= b.0 && a.1 == b.1, "the view {}x{} in a window {}x{}", b.0, b.1, a.0, a.1);
    let outside = max_difference(&crop(a, (0, 0, b.0, b.1)), b).unwrap();
    let x0 = (rect[0].max(0.0) as u32).min(a.0);
    let w = ((rect[0] + rect[2]) as u32).min(a.0) - x0;
    let (y0, h) = (rect[1].max(0.0) as u32, (rect[3] as u32).min(a.1));
    let panel = crop(a, (x0, y0, w, h.min(a.1 - y0)));
    let inside = panel.2.iter().max().unwrap_or(&0) - panel.2.iter().min().unwrap_or(&0);
    (outside, inside)
}

/// Captures until `ok` holds of the capture, for at most a generous while; the last capture.
fn capture_until(x: &Xvfb, window: &str, ok: impl Fn(&(u32, u32, Vec<u8>)) -> bool) -> (u32, u32, Vec<u8>) {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let c = capture(x, window);
        if ok(&c) || Instant::now() > deadline {
            return c;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
fn the_panel_covers_its_rect_only_and_a_click_on_it_changes_the_view() {
    let x = Xvfb::start();
    let out = dir("view-panel");
    let script = out.join("panel.txt");
    std::fs::write(&script, "wait 2\nprint-panel\n").unwrap();
    // Tall enough that the Camera rows are in view below the timing.
    let args = ["builtin:relief", "--size", "640x720", "--script", script.to_str().unwrap()];
    let viewer = Viewer::start(&x, &args);
    let window = viewer.window();
    let (rect, widgets) = read_panel(&viewer);
    assert!(rect[2] > 100.0 && rect[0] >= 640.0 && rect[3] >= 719.0, "a column right of the view: {rect:?}");
    let render = render_printed("gbshade render builtin:relief --size 640x720", &out.join("render.png"));
    // Beside the panel the window is the render (1/255: the tolerance of the window test);
    // inside it, the panel's widgets.
    let shown = capture_until(&x, &window, |c| difference_around(c, &render, rect).0 <= 1);
    let (outside, inside) = difference_around(&shown, &render, rect);
    assert!(outside <= 1, "outside the panel against render: {outside}");
    assert!(inside > 64, "the panel is drawn: {inside}");
    // The widgets in view, from the table's rows (table::describe has every row).
    for flag in ["--camera", "--yaw", "--zoom"] {
        assert!(widgets.iter().any(|(n, _)| n == flag), "no widget for {flag}: {widgets:?}");
    }
    // F1 hides the panel: then the whole window is the view, render at the window's size.
    xdotool(&x, &["windowfocus", "--sync", &window]);
    xdotool(&x, &["key", "F1"]);
    let width = shown.0;
    let whole = render_printed(&format!("gbshade render builtin:relief --size {width}x720"), &out.join("whole.png"));
    let diff = window_matches(&x, &window, &whole);
    assert!(diff.is_some_and(|d| d <= 1), "the window without the panel against render: {diff:?}");
    xdotool(&x, &["key", "F1"]);
    capture_until(&x, &window, |c| difference_around(c, &render, rect).0 <= 1);
    // A click on the zoom slider's rail (its left part; the number box is at its right)
    // sets the zoom: the view outside the panel changes, and C prints the new --zoom.
    let zoom = widgets.iter().find(|(n, _)| n == "--zoom").unwrap().1;
    let (cx, cy) = (zoom[0] + zoom[2] * 0.2, zoom[1] + zoom[3] / 2.0);
    xdotool(&x, &["mousemove", "--window", &window, &format!("{}", cx as i32), &format!("{}", cy as i32)]);
    // Held until the view changes: a slider takes the value where it is pressed, in a
    // frame that sees the button down (a press and a release in one frame is a click,
    // which a slider does not sense).
    xdotool(&x, &["mousedown", "1"]);
    let changed = capture_until(&x, &window, |c| difference_around(c, &render, rect).0 > 16);
    xdotool(&x, &["mouseup", "1"]);
    assert!(difference_around(&changed, &render, rect).0 > 16, "the click on --zoom did not change the view");
    // C reaches the viewer though the slider has the focus (only a text field keeps the
    // keys).
    xdotool(&x, &["key", "c"]);
    let command = viewer.next_stdout();
    assert!(command.contains("--zoom "), "the slider set no zoom: {command}");
    let after = render_printed(&command, &out.join("after.png"));
    // The pointer stays put until the release was drawn (a release and a move in one
    // frame would drag the slider to where the pointer went): the slider's tooltip, which
    // reaches out of the panel, shows once it was. Then away onto the view, no button down.
    capture_until(&x, &window, |c| difference_around(c, &after, rect).0 > 16);
    xdotool(&x, &["mousemove", "--window", &window, "20", "20"]);
    let shown = capture_until(&x, &window, |c| difference_around(c, &after, rect).0 <= 1);
    let (outside, _) = difference_around(&shown, &after, rect);
    assert!(outside <= 1, "outside the panel against render of the printed command {command}: {outside}");
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

/// The pass names of a `timings_ms`-shaped list ([name, stats] pairs) or of
/// `--timings-out`'s `stats.passes` ({name, ms} objects).
fn pass_names(list: &serde_json::Value) -> Vec<String> {
    let name = |p: &serde_json::Value| p.get(0).or_else(|| p.get("name")).and_then(|n| n.as_str()).map(str::to_string);
    list.as_array().expect("a list of passes").iter().map(|p| name(p).expect("a pass name")).collect()
}

#[test]
fn the_live_timing_lists_the_passes_render_times_and_the_viewers_apart() {
    let x = Xvfb::start();
    let out = dir("view-timing");
    let script = out.join("timing.txt");
    std::fs::write(&script, "wait 4\nprint-timings\nset technique none\nwait 4\nprint-timings\nquit\n").unwrap();
    let args = ["builtin:torus", "--size", "160x120", "--script", script.to_str().unwrap()];
    let viewer = Viewer::start(&x, &args);
    let states = [viewer.next_stdout(), viewer.next_stdout()];
    assert_clean(&viewer.finish());
    let mut lists = Vec::new();
    for (state, flags) in states.iter().zip([&[][..], &["--technique", "none"][..]]) {
        let live: serde_json::Value = serde_json::from_str(state).unwrap_or_else(|e| panic!("{e}: {state}"));
        let path = out.join("render.json");
        let result = Command::new(env!("CARGO_BIN_EXE_gbshade"))
            .args(["render", "builtin:torus", "--size", "160x120", "--frames", "2", "--warmup", "0"])
            .args(flags)
            .args(["--device", &common::test_device(), "--out"])
            .arg(out.join("render.png"))
            .arg("--timings-out")
            .arg(&path)
            .output()
            .unwrap();
        assert!(result.status.success(), "{}", common::stderr(&result));
        let render: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let (ours, theirs) = (pass_names(&live["timings_ms"]["passes"]), pass_names(&render["stats"]["passes"]));
        assert_eq!(ours, theirs, "{flags:?}: the viewer's passes against render's");
        assert_eq!(pass_names(&live["viewer_ms"]), ["present", "panel"], "{state}");
        assert!(live["timings_ms"]["frames"].as_u64().unwrap() >= 4, "{state}");
        assert!(!ours.iter().any(|n| n == "present" || n == "panel"), "{ours:?}");
        lists.push(ours);
    }
    assert_ne!(lists[0], lists[1], "--technique none runs fewer passes");
}

/// `view --stats`: print-timings gives the last frame's pipeline statistics per pass, and
/// for the technique's passes they are `render --stats`'s of the same state exactly (the
/// same passes at the same size do the same work); the viewer's own steps are counted
/// after them. Catches: the viewer's frames not counting (`set_window_stats` not reaching
/// the recorded frame: no `counters`), counters taken from another frame or state than
/// the one shown (tried: the viewer's frame recorded without `stats: self.window_stats`:
/// no `counters` in the JSON).
#[test]
fn view_stats_prints_the_counters_render_stats_gives() {
    let x = Xvfb::start();
    let out = dir("view-stats");
    let script = out.join("stats.txt");
    std::fs::write(&script, "wait 2\nprint-timings\nquit\n").unwrap();
    let args = ["builtin:torus", "--size", "160x120", "--stats", "--script", script.to_str().unwrap()];
    let viewer = Viewer::start(&x, &args);
    let state = viewer.next_stdout();
    assert_clean(&viewer.finish());
    let live: serde_json::Value = serde_json::from_str(&state).unwrap_or_else(|e| panic!("{e}: {state}"));
    let path = out.join("render.json");
    let result = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(["render", "builtin:torus", "--size", "160x120", "--stats", "--device", &common::test_device()])
        .arg("--out")
        .arg(out.join("render.png"))
        .arg("--timings-out")
        .arg(&path)
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", common::stderr(&result));
    let render: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let counters = live["counters"].as_array().unwrap_or_else(|| panic!("no counters: {state}"));
    let passes = render["stats"]["passes"].as_array().unwrap();
    assert_eq!(pass_names(&live["counters"])[passes.len()..], ["present", "panel"], "{state}");
    for (ours, theirs) in counters.iter().zip(passes) {
        let mut ours = ours.clone();
        let name = ours.as_object_mut().and_then(|o| o.remove("name"));
        assert_eq!(name.as_ref(), Some(&theirs["name"]), "the same passes in order: {state}");
        assert_eq!(ours, theirs["counters"], "{name:?}: the viewer's counts against render's");
    }
}

#[test]
fn with_the_panel_shown_an_idle_window_draws_nothing() {
    // The frames a window shows when it is left alone for `idle` after its script, then
    // focused and quit: the start-up and the focus and key events draw a few (7 to 11
    // measured with the panel beside the view, varying with the server's events), an idle
    // loop draws none. So the count must not grow with the idle time: a loop that redraws
    // anyway would show a frame every few hundred milliseconds, 20 or more in 6 s.
    // Caught: a request_redraw at the end of every frame.
    let x = Xvfb::start();
    let out = dir("view-idle");
    let script = out.join("idle.txt");
    std::fs::write(&script, "wait 3\nprint-command\n").unwrap();
    let frames_after = |idle: Duration| -> u32 {
        let viewer = Viewer::start(&x, &["builtin:sphere", "--size", "320x240", "--script", script.to_str().unwrap()]);
        let window = viewer.window();
        viewer.next_stdout();
        std::thread::sleep(idle);
        xdotool(&x, &["windowfocus", "--sync", &window]);
        xdotool(&x, &["key", "q"]);
        let finished = viewer.finish();
        assert_clean(&finished);
        finished
            .1
            .lines()
            .find_map(|l| l.strip_prefix("gbshade: view: ")?.split(" frame(s)").next()?.parse().ok())
            .unwrap_or_else(|| panic!("no summary: {}", finished.1))
    };
    let (brief, long) = (frames_after(Duration::from_millis(300)), frames_after(Duration::from_secs(6)));
    assert!(long <= brief + 4, "idle for 6 s the window drew {long} frames, for 0.3 s {brief}");
}

#[test]
fn without_a_display_view_says_what_to_do() {
    let out = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(["view", "builtin:sphere"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    common::assert_exit(
        &out,
        1,
        "gbshade: error: gbshade view needs a display: set DISPLAY or WAYLAND_DISPLAY, or run it under xvfb-run",
    );
}

#[test]
fn a_bad_script_line_is_named() {
    let out = dir("view-bad-script");
    let script = out.join("bad.txt");
    std::fs::write(&script, "wait 1\n\norbit 10\n").unwrap();
    let result = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(["view", "--script", script.to_str().unwrap()])
        .output()
        .unwrap();
    common::assert_exit(&result, 2, "line 3: orbit takes 2 argument(s), got 1");
}

/// The probe line's values by target: "probe (x, y): name = (a, b, ...), name = (...)".
fn probe_values(line: &str, x: u32, y: u32) -> Vec<(String, Vec<f32>)> {
    let rest = line.strip_prefix(&format!("probe ({x}, {y}): ")).unwrap_or_else(|| panic!("not a probe: {line}"));
    rest.trim_end_matches(')')
        .split("), ")
        .map(|item| {
            let (name, values) = item.split_once(" = (").unwrap_or_else(|| panic!("{item} in {line}"));
            (name.to_string(), values.split(", ").map(|v| v.parse().unwrap()).collect())
        })
        .collect()
}

/// RGBA32F texel (x, y) of an EXR file --dump wrote.
fn exr_texel(path: &Path, x: u32, y: u32) -> Vec<f32> {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba32f();
    image.get_pixel(x, y).0.to_vec()
}

/// The window's title, as the X server holds it.
fn title(x: &Xvfb, window: &str) -> String {
    let out = x.command("xdotool").args(["getwindowname", window]).output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

#[test]
fn the_inspector_shows_a_view_the_probe_reads_the_dump_and_a_bad_load_keeps_the_model() {
    let x = Xvfb::start();
    let out = dir("view-inspect");
    let script = out.join("inspect.txt");
    let missing = out.join("no-such-model.glb");
    std::fs::write(
        &script,
        format!(
            "orbit 25 10\nshow curvature\nwait 1\nprint-command\nprobe 55 75\nload {}\nprint-command\n",
            missing.display()
        ),
    )
    .unwrap();
    let viewer = Viewer::start(
        &x,
        &["builtin:torus", "--size", "200x150", "--panel", "off", "--script", script.to_str().unwrap()],
    );
    let window = viewer.window();
    let command = viewer.next_stdout();
    assert!(command.contains("--style curvature"), "show curvature is its view: {command}");
    let probe = probe_values(&viewer.next_stdout(), 55, 75);
    let after_load = viewer.next_stdout();
    assert_eq!(after_load, command, "the model that failed to load did not replace the one shown");

    // The window is `gbshade render` of the printed command: the view and its colour map.
    let words: Vec<&str> = command.split_whitespace().collect();
    let dump = out.join("dump");
    let result = Command::new(env!("CARGO_BIN_EXE_gbshade"))
        .args(&words[1..])
        .args(["--device", &common::test_device(), "--dump"])
        .arg(&dump)
        .arg("--out")
        .arg(out.join("curvature.png"))
        .env("GBSHADE_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(result.status.success(), "{command}: {}", common::stderr(&result));
    let diff = window_matches(&x, &window, &png_rgb(&out.join("curvature.png")));
    assert!(diff.is_some_and(|d| d <= 1), "the curvature view against render --style curvature: {diff:?}");

    // The probe's one-pixel values are --dump's EXR values at that pixel, exactly.
    let names: Vec<&str> = probe.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["normal_depth", "enhanced", "blurred", "curvature", "direction", "mesh_curvature", "color_linear", "color"]
    );
    assert!(probe[0].1[3] > 0.0, "pixel (55, 75) is on the torus: {probe:?}");
    for (target, file) in [
        ("normal_depth", "normal.exr"),
        ("enhanced", "enhanced_normal.exr"),
        ("blurred", "blurred_normal.exr"),
        ("curvature", "curvature.exr"),
    ] {
        let probed = &probe.iter().find(|(n, _)| n == target).unwrap().1;
        assert_eq!(probed, &exr_texel(&dump.join(file), 55, 75), "{target} against {file}");
    }

    // The failed load: said on stderr and in the title, the previous model kept.
    let stderr = viewer.err_text.lock().unwrap().clone();
    assert!(stderr.contains("gbshade: error: ") && stderr.contains("still showing builtin:torus"), "{stderr}");
    let shown = title(&x, &window);
    assert!(shown.contains("showing curvature") && shown.contains("still showing builtin:torus"), "title: {shown}");

    // Real keys: B shows the next target (k_u after k), C prints it.
    xdotool(&x, &["windowfocus", "--sync", &window]);
    xdotool(&x, &["key", "b"]);
    xdotool(&x, &["key", "c"]);
    let term = viewer.next_stdout();
    assert!(term.contains("--style curvature-u"), "B after curvature shows k_u: {term}");
    let diff = window_matches(&x, &window, &render_printed(&term, &out.join("curvature-u.png")));
    assert!(diff.is_some_and(|d| d <= 1), "the k_u view against render: {diff:?}");
    // P: the probe follows the cursor, into the title.
    xdotool(&x, &["key", "p"]);
    xdotool(&x, &["mousemove", "--window", &window, "90", "70"]);
    let deadline = Instant::now() + HANG;
    while !title(&x, &window).contains("probe (90, 70): normal_depth = (") {
        assert!(Instant::now() < deadline, "no probe in the title: {}", title(&x, &window));
        std::thread::sleep(Duration::from_millis(200));
    }
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

#[test]
fn a_good_load_replaces_the_model_and_a_bad_one_does_not_end_the_script() {
    let x = Xvfb::start();
    let out = dir("view-load");
    let script = out.join("load.txt");
    let broken = out.join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(
        &script,
        format!("load {}\nwait 1\nload builtin:sphere\nwait 1\nprint-command\nquit\n", broken.display()),
    )
    .unwrap();
    let viewer = Viewer::start(&x, &["builtin:torus", "--size", "120x90", "--script", script.to_str().unwrap()]);
    let command = viewer.next_stdout();
    let finished = viewer.finish();
    assert_clean(&finished);
    assert!(command.starts_with("gbshade render builtin:sphere "), "{command}");
    assert!(
        finished.1.contains(&format!("{}", broken.display())) && finished.1.contains("still showing builtin:torus")
    );
    assert!(finished.1.contains("gbshade: view: shows builtin:sphere"), "{}", finished.1);
}

/// The viewer's level of detail follows the zoom: auto chooses at the starting view (the
/// relief at 160x120: a quarter of its triangles), the model zoomed to a twentieth of its
/// size draws a coarser level (an eighth) and zoomed to four times its size the mesh as
/// loaded, each announced on stderr and each carried by the printed command as
/// the `--lod` that draws it (a budget, then off). Catches a level never switched (no line),
/// the size rule applied the wrong way round (the zoomed-out level finer than the zoomed-in
/// one), and a printed command that leaves the level out (render's own auto would choose
/// again).
#[test]
fn the_viewers_level_of_detail_follows_the_zoom() {
    let x = Xvfb::start();
    let out = dir("view-lod");
    let script = out.join("lod.txt");
    std::fs::write(&script, "wait 2\nzoom 0.05\nwait 2\nprint-command\nzoom 80\nwait 2\nprint-command\nquit\n")
        .unwrap();
    let viewer = Viewer::start(&x, &["builtin:relief", "--size", "160x120", "--script", script.to_str().unwrap()]);
    let (smaller, larger) = (viewer.next_stdout(), viewer.next_stdout());
    let finished = viewer.finish();
    assert_clean(&finished);
    let drawn: Vec<u64> = finished
        .1
        .lines()
        .filter_map(|l| l.strip_prefix("gbshade: view: level of detail "))
        .map(|l| l.split(": ").nth(1).and_then(|t| t.split(' ').next()).unwrap().parse().unwrap())
        .collect();
    assert_eq!(drawn.len(), 2, "a level line at each zoom:\n{}", finished.1);
    assert!(drawn[0] < drawn[1] && drawn[1] == 307_200, "{drawn:?}:\n{}", finished.1);
    let budget: u64 = smaller.split("--lod ").nth(1).and_then(|t| t.split(' ').next()).unwrap().parse().unwrap();
    assert!(budget >= drawn[0] && budget < 307_200, "{smaller}");
    assert!(larger.contains("--lod off"), "{larger}");
}

/// CPU seconds (user + system) the process has used, from /proc/PID/stat.
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // Fields after the command name (which is in parentheses and may hold spaces): utime
    // and stime are the 14th and 15th fields of the line, the 12th and 13th after ")".
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / unsafe { libc::sysconf(libc::_SC_CLK_TCK) } as f64
}

#[test]
fn a_hidden_window_uses_no_cpu_beyond_its_event_loop() {
    // Without a window manager Xvfb cannot iconify a window; unmapping it is what
    // minimizing does to it as the client sees it (no exposure, nothing to draw). The
    // bound is no timing threshold: an idle viewer wakes 4 times a second to look for
    // Ctrl-C and uses well under 1 % of a core; a redraw or busy loop uses a whole core
    // (lavapipe renders on the CPU). 20 % of one core over 2 s only catches that.
    let x = Xvfb::start();
    let viewer = Viewer::start(&x, &["builtin:relief", "--size", "160x120"]);
    let window = viewer.window();
    xdotool(&x, &["windowunmap", "--sync", &window]);
    std::thread::sleep(Duration::from_millis(500)); // the unmap's events handled
    let pid = viewer.child.id();
    let (cpu, wall) = (cpu_seconds(pid), Instant::now());
    std::thread::sleep(Duration::from_secs(2));
    let share = (cpu_seconds(pid) - cpu) / wall.elapsed().as_secs_f64();
    assert!(share < 0.2, "a hidden window used {:.0} % of a core", share * 100.0);
    // Shown again, it still answers: C prints, Q ends it cleanly.
    xdotool(&x, &["windowmap", "--sync", &window]);
    xdotool(&x, &["windowfocus", "--sync", &window]);
    xdotool(&x, &["key", "c"]);
    assert!(viewer.next_stdout().starts_with("gbshade render builtin:relief"));
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

#[test]
fn the_viewer_benchmark_measures_both_rates_in_one_run() {
    let x = Xvfb::start();
    let out = dir("view-bench");
    let result = x
        .command(env!("CARGO_BIN_EXE_gbshade"))
        .args(["bench", "--viewer", "--model", "builtin:sphere", "--frames", "3", "--warmup", "1", "--out"])
        .arg(&out)
        .args(["--device", &common::test_device()])
        .env("GBSHADE_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(result.status.success(), "{}", common::stderr(&result));
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("viewer/render: ") && stdout.contains("at 800x600, panel on"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("viewer.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            // The device's name is quoted (it holds a comma); the other fields are plain.
            let (head, rest) = l.split_once(",\"").unwrap();
            let (_, tail) = rest.split_once("\",").unwrap();
            head.split(',').chain(tail.split(',')).map(String::from).collect()
        })
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    let column = |row: &Vec<String>, name: &str| -> f64 {
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        // The device's column is dropped from the row: the columns after it move left by one.
        let i = header.iter().position(|h| *h == name).unwrap();
        let device = header.iter().position(|h| *h == "device").unwrap();
        row[if i > device { i - 1 } else { i }].parse().unwrap()
    };
    let (render, viewer) = (&rows[0], &rows[1]);
    assert_eq!((render[0].as_str(), viewer[0].as_str()), ("render", "viewer"));
    assert_eq!((column(render, "frames"), column(viewer, "frames")), (6.0, 3.0), "render before and after the viewer");
    assert!(column(render, "fps") > 0.0 && column(viewer, "fps") > 0.0, "{csv}");
    assert!(column(viewer, "present_ms_median") > 0.0 && column(render, "present_ms_median") == 0.0, "{csv}");
    // The panel is shown by default (the case) and its step timed apart.
    assert!(column(viewer, "panel_ms_median") > 0.0 && column(render, "panel_ms_median") == 0.0, "{csv}");
    let ratio = column(viewer, "fps_ratio_viewer_to_render");
    let expected = column(viewer, "frames") / column(viewer, "seconds") / (6.0 / column(render, "seconds"));
    assert!((ratio - expected).abs() < 1e-3, "the ratio is viewer over render: {ratio} against {expected}");
}

#[test]
fn the_panel_shows_the_probe_once_there_is_one() {
    // Mutation caught: the panel's Probe section not drawn (or drawn before any probe).
    let x = Xvfb::start();
    let out = dir("view-panel-probe");
    let script = out.join("probe.txt");
    std::fs::write(&script, "wait 1\nprint-panel\nprobe 120 150\nwait 1\nprint-panel\nquit\n").unwrap();
    let viewer = Viewer::start(&x, &["builtin:sphere", "--size", "640x480", "--script", script.to_str().unwrap()]);
    let (_, before) = read_panel(&viewer);
    let probe = viewer.next_stdout();
    assert!(probe.starts_with("probe (120, 150): normal_depth = "), "{probe}");
    let (_, after) = read_panel(&viewer);
    let names = |w: &[(String, Rect)]| w.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert!(!names(&before).contains(&"probe".to_string()), "no probe yet: {:?}", names(&before));
    assert!(names(&after).contains(&"probe".to_string()), "the probe's section: {:?}", names(&after));
    assert_clean(&viewer.finish());
}

#[test]
fn a_window_frame_that_fits_only_in_tiles_is_refused_with_a_message() {
    // 640x480 GBS needs about 28 MiB of targets; render tiles it under a 20 MiB budget
    // (tests/frame/tiles.rs), the window cannot. Mutation caught: the viewer checking the default
    // parameters' fit while ignoring that it fits only in tiles (it then opens and renders
    // past the budget).
    let x = Xvfb::start();
    let out = dir("view-memory");
    let script = out.join("quit.txt");
    std::fs::write(&script, "wait 1\nquit\n").unwrap(); // ends a viewer that wrongly opened
    let result = x
        .command(env!("CARGO_BIN_EXE_gbshade"))
        .args(["view", "builtin:sphere", "--size", "640x480", "--max-gpu-memory", "20", "--script"])
        .arg(&script)
        .args(["--device", &common::test_device()])
        .env("GBSHADE_VALIDATION", "1")
        .output()
        .unwrap();
    let stderr = common::stderr(&result);
    assert_eq!(result.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("does not fit the GPU's memory in one piece, and the window does not render in tiles"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// The rows of `image` inside the rect (x, y, w, h), RGB.
fn crop(image: &(u32, u32, Vec<u8>), (x, y, w, h): (u32, u32, u32, u32)) -> (u32, u32, Vec<u8>) {
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    for j in y..y + h {
        let at = 3 * (j * image.0 + x) as usize;
        rgb.extend_from_slice(&image.2[at..at + 3 * w as usize]);
    }
    (w, h, rgb)
}

/// `command` (a printed `gbshade render` line) at another size, showing `view`.
fn at_size(command: &str, size: &str, w: u32, h: u32, view: &str) -> String {
    let mut words: Vec<String> = command
        .replace(&format!("--size {size}"), &format!("--size {w}x{h}"))
        .split_whitespace()
        .map(String::from)
        .collect();
    if let Some(i) = words.iter().position(|w| w == "--style") {
        words.drain(i..i + 2);
    }
    if view != "color" {
        words.extend(["--style".to_string(), view.to_string()]);
    }
    words.join(" ")
}

#[test]
fn the_thumbnails_show_each_view_a_click_opens_one_and_show_names_the_new_views() {
    // Mutations caught: a cell drawn from another view's render (the labels shifted by
    // one), a thumbnail at a size other than its cell's, a click that opens nothing, the
    // views of n_s and of the mesh's curvature not stored or drawn for the window.
    let x = Xvfb::start();
    let out = dir("view-thumbnails");
    let script = out.join("thumbnails.txt");
    let steps = [
        "thumbnails on",
        "wait 2",
        "print-thumbnails",
        "print-command",
        "wait-input", // the click on a thumbnail
        "wait-input", // the key C
        "show blurred",
        "wait 1",
        "print-command",
        "wait-input", // a key
        "show mesh_curvature",
        "wait 1",
        "print-command",
    ];
    std::fs::write(&script, steps.join("\n")).unwrap();
    let viewer = Viewer::start(
        &x,
        &[
            "builtin:torus",
            "--size",
            "400x300",
            "--normal-mode",
            "sharpen",
            "--sharpen",
            "2",
            "--panel",
            "off",
            "--script",
            script.to_str().unwrap(),
        ],
    );
    let window = viewer.window();
    let mut cells = Vec::new();
    loop {
        let line = viewer.next_stdout();
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["thumbnails", "end"] => break,
            ["thumbnail", name, rest @ ..] => {
                let v: Vec<u32> = rest.iter().map(|w| w.parse().unwrap()).collect();
                cells.push((name.to_string(), (v[0], v[1], v[2], v[3])));
            }
            _ => panic!("not a thumbnail: {line}"),
        }
    }
    let command = viewer.next_stdout();
    // Every target the frame (GBS, sharpened normals, blend) writes, in B's order.
    let names: Vec<&str> = cells.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "color",
            "normals",
            "enhanced-normals",
            "blurred-normals",
            "curvature",
            "curvature-u",
            "curvature-v",
            "curvature-weight",
            "mesh-curvature",
            "depth"
        ]
    );
    // Each cell's image is `gbshade render --style VIEW` at its size, within 1/255 (the
    // window test's tolerance: egui draws the image's sRGB codes as a texture, pixel for
    // pixel, onto the sRGB window). The labels lie under the images, outside these rects.
    let expected: Vec<_> = cells
        .iter()
        .map(|(name, (_, _, w, h))| {
            render_printed(&at_size(&command, "400x300", *w, *h, name), &out.join(format!("{name}.png")))
        })
        .collect();
    let worst = |c: &(u32, u32, Vec<u8>)| -> Vec<u8> {
        cells.iter().zip(&expected).map(|((_, rect), e)| max_difference(&crop(c, *rect), e).unwrap()).collect()
    };
    let shown = capture_until(&x, &window, |c| worst(c).iter().all(|d| *d <= 1));
    for ((name, rect), d) in cells.iter().zip(worst(&shown)) {
        assert!(d <= 1, "the {name} thumbnail at {rect:?} against render --style {name}: {d}/255");
    }
    // The cells differ from each other by more than the tolerance: each shows its own
    // view (under smooth normals n' = normalize(n_s) would be within 3/255 of n_s here:
    // sharpened, n' is far from it).
    for (i, a) in expected.iter().enumerate() {
        for (j, b) in expected.iter().enumerate().skip(i + 1) {
            let d = max_difference(a, b).unwrap();
            assert!(d > 4, "{} and {} show the same image: {d}/255", names[i], names[j]);
        }
    }

    // A click on the curvature thumbnail opens it full-window; C prints it.
    let (_, (cx, cy, cw, ch)) = cells.iter().find(|(n, _)| n == "curvature").unwrap().clone();
    let full = render_printed(&at_size(&command, "400x300", 400, 300, "curvature"), &out.join("curvature-full.png"));
    xdotool(&x, &["windowfocus", "--sync", &window]);
    xdotool(&x, &["mousemove", "--window", &window, &(cx + cw / 2).to_string(), &(cy + ch / 2).to_string()]);
    xdotool(&x, &["click", "1"]);
    let diff = window_matches(&x, &window, &full);
    assert!(diff.is_some_and(|d| d <= 1), "the clicked thumbnail full-window against render: {diff:?}");
    xdotool(&x, &["key", "c"]);
    let opened = viewer.next_stdout();
    assert!(opened.contains("--style curvature"), "{opened}");

    // `show blurred` and `show mesh_curvature` (the frame's names) open the new views,
    // which the window stores and draws for themselves: render --style of the command.
    for (view, key) in [("blurred-normals", Some("x")), ("mesh-curvature", None)] {
        let shown = viewer.next_stdout();
        assert!(shown.contains(&format!("--style {view}")), "{shown}");
        let diff = window_matches(&x, &window, &render_printed(&shown, &out.join(format!("{view}-full.png"))));
        assert!(diff.is_some_and(|d| d <= 1), "show {view} against render: {diff:?}");
        if let Some(key) = key {
            xdotool(&x, &["key", key]);
        }
    }
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

/// The centre of the widget called `name` in a `read_panel` list, as xdotool's words.
fn centre_of(widgets: &[(String, Rect)], name: &str) -> [String; 2] {
    let r = widgets.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no {name} in {widgets:?}")).1;
    [((r[0] + r[2] / 2.0) as i32).to_string(), ((r[1] + r[3] / 2.0) as i32).to_string()]
}

/// A real click (press and release) at window pixel `at`.
fn click_at(x: &Xvfb, window: &str, at: &[String; 2]) {
    xdotool(x, &["mousemove", "--window", window, &at[0], &at[1]]);
    xdotool(x, &["click", "1"]);
}

#[test]
fn real_clicks_pick_a_technique_from_its_combo_box_and_a_drag_on_a_light_pad_turns_the_light() {
    // Mutations caught: a combo box entry that picks nothing (the chosen name dropped), a
    // light pad that ignores drags (only clicks), the pad's y not flipped (up on screen is
    // +y in view space).
    let x = Xvfb::start();
    let out = dir("view-widgets");
    let script = out.join("widgets.txt");
    let steps = [
        "wait 2",
        "print-panel",
        "wait-input", // the click that opens --technique's combo box
        "wait 3",
        "print-panel",
        "wait-input", // the click on an entry
        "wait 1",
        "print-command",
        "print-panel", // the timing's table is shorter without the enhancement's passes
        // Fold Technique, Camera and the live timing (bottom up: the higher headings stay
        // put), so the Lights heading comes into view.
        // Each click is answered (print-panel) before the next is sent: a release before
        // the script waits for it again would not count.
        "wait-input",
        "wait 1",
        "print-panel",
        "wait-input",
        "wait 1",
        "print-panel",
        "wait-input",
        "wait 2",
        "print-panel",
        "wait-input", // the click that unfolds Lights
        "wait 2",
        "print-panel",
        "wait-input", // the drag's release on light 1's pad
        "wait 1",
        "print-command",
    ];
    std::fs::write(&script, steps.join("\n")).unwrap();
    let viewer = Viewer::start(&x, &["builtin:relief", "--size", "640x720", "--script", script.to_str().unwrap()]);
    let window = viewer.window();
    let (rect, widgets) = read_panel(&viewer);
    xdotool(&x, &["windowfocus", "--sync", &window]);

    // The combo box opens on a real click and lists the techniques; a click on one picks it.
    click_at(&x, &window, &centre_of(&widgets, "--technique"));
    let (_, open) = read_panel(&viewer);
    let entries: Vec<&str> = open.iter().filter_map(|(n, _)| n.strip_prefix("--technique=")).collect();
    assert!(entries.contains(&"none") && entries.contains(&"gbs") && entries.contains(&"rs"), "{open:?}");
    click_at(&x, &window, &centre_of(&open, "--technique=none"));
    let command = viewer.next_stdout();
    assert!(command.contains("--technique none"), "the click on none picked nothing: {command}");
    let picked = render_printed(&command, &out.join("none.png"));
    let start = render_printed("gbshade render builtin:relief --size 640x720", &out.join("start.png"));
    assert!(difference_around(&picked, &start, rect).0 > 16, "--technique none looks like gbs");
    let shown = capture_until(&x, &window, |c| difference_around(c, &picked, rect).0 <= 1);
    let (outside, _) = difference_around(&shown, &picked, rect);
    assert!(outside <= 1, "outside the panel against render of {command}: {outside}/255");

    // Fold the sections above Lights, bottom up, then unfold Lights.
    let mut folded = read_panel(&viewer).1;
    for heading in ["heading:Technique", "heading:Camera", "heading:live-timing"] {
        click_at(&x, &window, &centre_of(&folded, heading));
        folded = read_panel(&viewer).1;
    }
    click_at(&x, &window, &centre_of(&folded, "heading:Lights"));
    let (_, lights) = read_panel(&viewer);
    let pad = lights.iter().find(|(n, _)| n == "light-1").unwrap_or_else(|| panic!("no pad: {lights:?}")).1;

    // A drag on the pad: pressed right of its centre (a press alone moves nothing on a
    // widget that also senses clicks), then one motion to the upper left, held until the
    // view changed (the motion's frame sets the light where the pointer is), released.
    let (cx, cy, radius) = (pad[0] + pad[2] / 2.0, pad[1] + pad[3] / 2.0, pad[2] / 2.0 - 2.0);
    let (bx, by) = ((cx - 0.5 * radius) as i32, (cy - 0.4 * radius) as i32);
    xdotool(
        &x,
        &["mousemove", "--window", &window, &((cx + 0.3 * radius) as i32).to_string(), &(cy as i32).to_string()],
    );
    xdotool(&x, &["mousedown", "1"]);
    xdotool(&x, &["mousemove", "--window", &window, &bx.to_string(), &by.to_string()]);
    let turned = capture_until(&x, &window, |c| difference_around(c, &picked, rect).0 > 16);
    xdotool(&x, &["mouseup", "1"]);
    assert!(difference_around(&turned, &picked, rect).0 > 16, "the drag did not turn the light");
    let command = viewer.next_stdout();
    let light = command.split("--light ").nth(1).unwrap_or_else(|| panic!("no --light in {command}"));
    let direction: Vec<f32> = light.split(':').next().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    // Where the pointer was, as a point of the unit disc (y up), within a pixel's worth.
    let (ex, ey) = ((bx as f32 + 0.5 - cx) / radius, -(by as f32 + 0.5 - cy) / radius);
    let tolerance = 1.5 / radius;
    assert!(
        (direction[0] - ex).abs() < tolerance && (direction[1] - ey).abs() < tolerance && direction[2] > 0.0,
        "the light points {direction:?}, the drag ended at ({ex}, {ey})"
    );
    let dragged = render_printed(&command, &out.join("dragged.png"));
    let shown = capture_until(&x, &window, |c| difference_around(c, &dragged, rect).0 <= 1);
    let (outside, _) = difference_around(&shown, &dragged, rect);
    assert!(outside <= 1, "outside the panel against render of {command}: {outside}/255");
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}

/// `view --trace`: every frame shown is in the file, each checked as a render's (its
/// passes tile it and lie within its own submit-to-wait span on the calibrated clock), with
/// the viewer's `present` and `panel` steps on the GPU track after the frame, marked as
/// the viewer's and inside the same span.
///
/// Mutations this catches (tried by hand, each failed this test): the trace not written
/// when the viewer ends (no file), and `render_to_window_with` not adding its frames (the
/// file said "no GPU frame was traced").
#[test]
fn a_viewer_trace_holds_every_frame_shown_with_the_viewers_steps_after_it() {
    let x = Xvfb::start();
    let out = dir("view-trace");
    let (script, trace) = (out.join("trace.txt"), out.join("view-trace.json"));
    let _ = std::fs::remove_file(&trace);
    std::fs::write(&script, "wait 3\nquit\n").unwrap();
    // --lod off: auto's check frames (rendered at load, never shown) are in the trace too.
    let args = [
        "builtin:sphere",
        "--lod",
        "off",
        "--size",
        "96x72",
        "--script",
        script.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ];
    assert_clean(&Viewer::start(&x, &args).finish());
    let t = common::trace::Trace::read(&trace);
    let frames = t.frames();
    assert!(frames.len() >= 3, "{} frames", frames.len());
    let waits = t.on("CPU: wait (fence)");
    for f in &frames {
        let steps: Vec<&common::trace::Slice> = t
            .on("GPU")
            .into_iter()
            .filter(|s| s.args["submission"] == f.submission && !s.args["viewer"].is_null())
            .collect();
        let names: Vec<&str> = steps.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["present", "panel"], "frame {}", f.submission);
        let wait = waits.iter().find(|w| w.args["submission"] == f.submission).expect("its wait");
        let slack = t.deviation_us() + 1.5e-3;
        assert!(steps[0].ts >= f.slice.end - 1.5e-3, "the present follows the frame");
        assert!(steps[1].end <= wait.end + slack, "the panel's step ends before the wait does");
    }
}

/// The centre (x, y) of the pixels of `image` inside `rect` (x, y, w, h) that differ from
/// the background (the image's top-left pixel) by more than 8/255 on some channel.
fn model_centre(image: &(u32, u32, Vec<u8>), (x0, y0, w, h): (u32, u32, u32, u32)) -> (f64, f64) {
    let background = &image.2[..3];
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = &image.2[3 * (y * image.0 + x) as usize..][..3];
            if p.iter().zip(background).any(|(a, b)| a.abs_diff(*b) > 8) {
                (sx, sy, n) = (sx + x as f64 + 0.5, sy + y as f64 + 0.5, n + 1.0);
            }
        }
    }
    assert!(n > 100.0, "no model in {:?}", (x0, y0, w, h));
    (sx / n, sy / n)
}

/// The 3D view is the part of the window beside the panel: `--size` is its size (the
/// window is wider by the panel's column), the model is framed and centred in it and it is
/// `gbshade render` of the printed command there, pixel for pixel; a drag that starts on
/// the panel (the pointer just moved there, no frame drawn since) leaves the camera alone
/// while one in the view orbits; F1 gives the view the whole window and F1 again the panel
/// its column back.
///
/// Mutations it is built to catch (not yet run: this session's build took 26 minutes, so
/// no mutant was built; the lead's report says so): the blit into the whole window
/// instead of the area (frame.rs's `blit` given `to.extent`: the model's centre at the
/// window's centre); the frame at the window's size (view_area ignoring the panel: the
/// model centred behind the panel); the press on the panel starting a camera drag
/// (input.rs's `in_view` check dropped: the drag printed a --yaw); F1 not giving the view
/// the whole window (view_area's `panel` true regardless: --size stays 200x150).
#[test]
fn the_model_is_framed_beside_the_panel_a_drag_on_the_panel_moves_nothing_and_f1_toggles() {
    let x = Xvfb::start();
    let out = dir("view-area");
    let script = out.join("area.txt");
    std::fs::write(&script, "wait 2\nprint-panel\nprint-command\n").unwrap();
    let viewer = Viewer::start(&x, &["builtin:sphere", "--size", "200x150", "--script", script.to_str().unwrap()]);
    let window = viewer.window();
    let (rect, _) = read_panel(&viewer);
    let command = viewer.next_stdout();
    assert!(command.contains("--size 200x150"), "--size is the view's: {command}");
    let whole = capture(&x, &window);
    assert!(whole.0 >= 200 + 300 && whole.1 == 150, "the window is wider by the panel: {}x{}", whole.0, whole.1);
    assert!(rect[0] >= 200.0 && rect[0] + rect[2] <= whole.0 as f32, "the panel beside the view: {rect:?}");
    let view = (0, 0, 200, 150);
    let render = render_printed(&command, &out.join("start.png"));
    let shown = capture_until(&x, &window, |c| max_difference(&crop(c, view), &render).is_some_and(|d| d <= 1));
    let diff = max_difference(&crop(&shown, view), &render);
    assert!(diff.is_some_and(|d| d <= 1), "the view against render of {command}: {diff:?}");
    let (cx, cy) = model_centre(&shown, view);
    assert!((cx - 100.0).abs() < 1.0 && (cy - 75.0).abs() < 1.0, "the model's centre at ({cx}, {cy})");

    // A drag that starts on the panel (its lower left, the pointer arriving from the view
    // just before the press) and ends in the view: the panel's, not the camera's.
    xdotool(&x, &["windowfocus", "--sync", &window]);
    let on_panel = ((rect[0] + 20.0) as i32).to_string();
    xdotool(&x, &["mousemove", "--window", &window, "150", "140"]);
    xdotool(&x, &["mousemove", "--window", &window, &on_panel, "140"]);
    xdotool(&x, &["mousedown", "1"]);
    xdotool(&x, &["mousemove", "--window", &window, "120", "120"]);
    xdotool(&x, &["mousemove", "--window", &window, "60", "100"]);
    xdotool(&x, &["mouseup", "1"]);
    xdotool(&x, &["mousemove", "--window", &window, "100", "75"]);
    xdotool(&x, &["key", "c"]);
    let after = viewer.next_stdout();
    assert!(!after.contains("--yaw") && !after.contains("--pitch"), "a drag on the panel turned the camera: {after}");
    // The same drag in the view orbits.
    xdotool(&x, &["mousemove", "--window", &window, "60", "75"]);
    xdotool(&x, &["mousedown", "1"]);
    xdotool(&x, &["mousemove", "--window", &window, "100", "75"]);
    xdotool(&x, &["mouseup", "1"]);
    xdotool(&x, &["key", "c"]);
    let orbited = viewer.next_stdout();
    assert!(orbited.contains("--yaw -20"), "a drag in the view orbits: {orbited}");

    // F1: the whole window is the view, framed and centred there; F1 again: the column.
    xdotool(&x, &["key", "F1"]);
    xdotool(&x, &["key", "c"]);
    let full = viewer.next_stdout();
    let size = format!("--size {}x150", whole.0);
    assert!(full.contains(&size), "without the panel the view is the window: {full}");
    let expected = render_printed(&full, &out.join("full.png"));
    let diff = window_matches(&x, &window, &expected);
    assert!(diff.is_some_and(|d| d <= 1), "the whole window against render of {full}: {diff:?}");
    xdotool(&x, &["key", "F1"]);
    xdotool(&x, &["key", "c"]);
    let back = viewer.next_stdout();
    assert!(back.contains("--size 200x150"), "F1 again gives the panel its column: {back}");
    let expected = render_printed(&back, &out.join("back.png"));
    let shown = capture_until(&x, &window, |c| max_difference(&crop(c, view), &expected).is_some_and(|d| d <= 1));
    let diff = max_difference(&crop(&shown, view), &expected);
    assert!(diff.is_some_and(|d| d <= 1), "the view after F1 twice against render of {back}: {diff:?}");
    xdotool(&x, &["key", "q"]);
    assert_clean(&viewer.finish());
}
