//! gbshade in RenderDoc (Debian's renderdoccmd 1.24 and python3-renderdoc; docs/renderdoc.md):
//! `renderdoccmd capture` runs `gbshade render --capture` on lavapipe, headless (no
//! display: the frame has no window), RenderDoc's Python module opens and replays the
//! capture, and its debug regions are the steps `--print-frame` lists, in order, under
//! their names, each holding that step's commands; every target is a named resource.

use crate::common;

use std::path::Path;
use std::process::{Command, Output};

const SETUP: &str = "run tools/setup-debian (it installs renderdoccmd and python3-renderdoc)";

/// Runs `renderdoccmd capture -w` on gbshade with `args` (validation on, as every test's
/// gbshade; RenderDoc's layer and the validation layer both in the chain).
fn under_renderdoc(dir: &Path, args: &[&str]) -> Output {
    let out = Command::new("renderdoccmd")
        .current_dir(dir)
        .args(["capture", "-w", env!("CARGO_BIN_EXE_gbshade")])
        .args(args)
        .env("GBSHADE_VALIDATION", "1")
        .env("GBSHADE_QUIET_VALIDATION", "1")
        .env_remove("DISPLAY")
        .output()
        .unwrap_or_else(|e| panic!("cannot run renderdoccmd ({e}): {SETUP}"));
    assert!(
        out.status.success(),
        "renderdoccmd capture gbshade {args:?}: {}\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        common::stderr(&out)
    );
    out
}

/// The steps of a `--print-frame` listing ("  1. gbuffer ...", "   - readback ..."), in
/// order, and the targets it lists under "targets:".
fn listed(text: &str) -> (Vec<String>, Vec<String>) {
    let mut steps = Vec::new();
    let mut targets = Vec::new();
    let mut in_targets = false;
    for line in text.lines() {
        if line.starts_with("targets: ") {
            in_targets = true;
            continue;
        }
        let mut words = line.split_whitespace();
        let (Some(first), Some(second)) = (words.next(), words.next()) else { continue };
        if in_targets {
            targets.push(first.to_string());
        } else if first == "-" || (first.ends_with('.') && first[..first.len() - 1].parse::<u32>().is_ok()) {
            steps.push(second.to_string());
        }
    }
    (steps, targets)
}

/// Catches (the readback label dropped was run once and seen to fail): a step's debug
/// label dropped (gpu/timing.rs's scope, or the untimed steps' in gpu/recorder.rs: the
/// readback region is missing) or misnamed (a label built from anything but the step's
/// name), a region that ends before its commands (it holds only its end label), a target's
/// image or buffer left unnamed (Gpu::set_name skipped in gpu/memory.rs), and `--capture`
/// writing anywhere but FILE (the capture is not there).
#[test]
fn a_renderdoc_capture_shows_each_step_print_frame_lists_as_a_named_region() {
    let dir = common::output_dir("renderdoc-capture");
    std::fs::create_dir_all(&dir).unwrap();
    let rdc = dir.join("frame.rdc");
    let _ = std::fs::remove_file(&rdc);
    let rdc_arg = rdc.to_string_lossy().into_owned();
    // Staged: each pass of GBS its own region; 32x24 shows every pass.
    let args = [
        "render",
        "--model",
        "builtin:torus",
        "--size",
        "32x24",
        "--lod",
        "off",
        "--passes",
        "staged",
        "--print-frame",
    ];
    let out = under_renderdoc(&dir, &[&args[..], &["--out", "frame.png", "--capture", &rdc_arg]].concat());
    let stderr = common::stderr(&out);
    assert!(stderr.contains(&format!("wrote {} (RenderDoc capture of the frame)", rdc.display())), "{stderr}");
    assert!(rdc.is_file(), "no capture at {}", rdc.display());
    let (steps, targets) = listed(&String::from_utf8_lossy(&out.stdout));
    assert!(steps.len() >= 7 && steps.contains(&"readback".to_string()), "the listing's steps: {steps:?}");
    assert!(targets.contains(&"normal_depth".to_string()), "the listing's targets: {targets:?}");

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/renderdoc_actions.py");
    let replay = Command::new("/usr/bin/python3")
        .arg(&script)
        .arg(&rdc)
        .env_remove("DISPLAY")
        .output()
        .unwrap_or_else(|e| panic!("cannot run /usr/bin/python3 ({e}): {SETUP}"));
    assert!(
        replay.status.success(),
        "RenderDoc's Python module on the capture: {}\n{}",
        replay.status,
        common::stderr(&replay)
    );
    let report: serde_json::Value = serde_json::from_slice(&replay.stdout).expect("the script prints JSON");
    let regions = report["regions"].as_array().expect("regions");
    let names: Vec<&str> = regions.iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(names, steps, "the capture's debug regions against --print-frame's steps");
    for region in regions {
        let children: Vec<&str> = region["children"].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
        let commands = children.iter().filter(|c| !c.starts_with("vkCmdEndDebugUtilsLabel")).count();
        assert!(commands > 0, "region {} holds no command: {children:?}", region["name"]);
    }
    let resources: Vec<&str> = report["resources"].as_array().unwrap().iter().map(|r| r.as_str().unwrap()).collect();
    let unnamed: Vec<&String> = targets.iter().filter(|t| !resources.contains(&t.as_str())).collect();
    assert!(unnamed.is_empty(), "targets without a resource of their name in the capture: {unnamed:?}");
    assert!(resources.contains(&"color.readback"), "the readback buffer is named: {resources:?}");
}

/// RenderDoc 1.24's layer makes lavapipe a Vulkan 1.2 device; gbshade takes the
/// extensions' path and says so. Catches: the 1.2 path removed or its extensions not
/// found through the layer (the device is listed unusable), and `gbshade devices` not
/// saying which path a device takes.
#[test]
fn under_renderdoc_gbshade_takes_the_vulkan_1_2_path_and_says_so() {
    let out = under_renderdoc(Path::new("."), &["devices"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.to_lowercase().contains(&common::test_device().to_lowercase()));
    let line = line.unwrap_or_else(|| panic!("no test device in {text}"));
    assert!(
        line.contains("Vulkan 1.2.0 with VK_KHR_synchronization2, VK_KHR_dynamic_rendering, VK_KHR_maintenance4")
            && line.ends_with("usable"),
        "{line}"
    );
}

/// Outside RenderDoc, `--capture` is an error before any GPU work, and no image is
/// written: the user asked for a capture, and a render without it would pass a script's
/// check silently. Catches: `--capture` ignored outside RenderDoc (FrameCapture::new not
/// failing), or checked only after the render.
#[test]
fn capture_outside_renderdoc_is_an_error_before_rendering() {
    let dir = common::output_dir("renderdoc-outside");
    std::fs::create_dir_all(&dir).unwrap();
    let _ = std::fs::remove_file(dir.join("never.png"));
    let args = ["render", "--model", "builtin:torus", "--size", "16x12", "--out", "never.png", "--capture", "x.rdc"];
    let out = common::gbshade_in(&dir, &args);
    common::assert_exit(&out, 2, "gbshade: error: --capture x.rdc needs gbshade to run under RenderDoc");
    assert!(!dir.join("never.png").exists() && !dir.join("x.rdc").exists());
}
