//! `gbshade bench --viewer`: the viewer's frame rate against `render`'s, in one run, on
//! one renderer. `render` first: the model's state rendered `frames` times back to back
//! after `warmup` (`Renderer::render_unread`: each frame recorded, submitted and waited
//! for, its timestamps read, no copy to the host); then the viewer (a window at 800x600,
//! present included, fifo) shows it for `warmup` frames and `frames` more, timed from
//! the present of one frame to the present of the next; then, the window closed, render
//! again as before. The viewer is compared with both renders together. Both rates,
//! their ratio and the GPU medians are printed and written to DIR/viewer.csv.

use super::app;
use super::script::Step;
use gbshade::gpu::swapchain::PresentMode;
use gbshade::gpu::Stats;
use gbshade::params::{Limits, RenderParams};
use gbshade::Error;
use std::path::Path;

/// The size the target is set at (800x600 on lavapipe).
pub const SIZE: (u32, u32) = (800, 600);

/// One measured side of the comparison.
pub struct Rate {
    /// "render" or "viewer".
    pub what: &'static str,
    /// Frames measured.
    pub frames: u32,
    /// Their wall seconds.
    pub seconds: f64,
    /// The technique's frame's median GPU milliseconds.
    pub gpu_frame_ms: f64,
    /// The present step's median GPU milliseconds (0 for render).
    pub present_ms: f64,
    /// The panel step's median GPU milliseconds (0 for render, and with the panel hidden).
    pub panel_ms: f64,
}

impl Rate {
    /// Frames per second.
    pub fn fps(&self) -> f64 {
        if self.seconds > 0.0 {
            self.frames as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// The viewer's rate over its last `frames` frames: the wall time from the present of the
/// frame before them to the present of the last (None when it showed fewer than
/// `frames + 1`).
pub fn last_frames_seconds(ends: &[std::time::Instant], frames: usize) -> Option<f64> {
    let n = ends.len();
    (frames > 0 && n > frames).then(|| (ends[n - 1] - ends[n - 1 - frames]).as_secs_f64())
}

/// Runs both, prints them and writes `out`/viewer.csv.
pub fn run(
    model: &str,
    device: Option<String>,
    frames: u32,
    warmup: u32,
    panel: bool,
    out: &Path,
) -> Result<(), Error> {
    let set = |name: &str| std::env::var_os(name).is_some_and(|v| !v.is_empty());
    if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
        return Err(Error::Device(super::NO_DISPLAY.into()));
    }
    let params = RenderParams { width: SIZE.0, height: SIZE.1, ..Default::default() };
    let options = app::Options {
        model: model.to_string(),
        params: params.clone(),
        limits: Limits::default(),
        device,
        present_mode: PresentMode::Fifo,
        script: vec![(1, Step::Wait(warmup + frames)), (2, Step::Quit)],
        print_frame: None,
        quiet: true,
        panel,
        timing_graph: false,
        timing_frames: 120,
        stats: false,
    };
    let (event_loop, mut renderer) = app::open(options.device.clone())?;
    // render first, then the viewer, then render again: the two renders' mean is what the
    // viewer is compared with, so a machine slowing down or speeding up over the run
    // moves both sides alike.
    let before = {
        let (mesh, _) = gbshade::lod_check::load_for_views(
            &mut renderer,
            model,
            &options.limits,
            params.crease_angle,
            params.lod,
            std::slice::from_ref(&params),
        )?;
        let mesh = renderer.upload(&mesh)?;
        renderer.render_unread(&mesh, &params, warmup)?;
        renderer.render_unread(&mesh, &params, frames)?
    };
    let mut finished = app::run_on(event_loop, renderer, options)?;
    let viewer_seconds = last_frames_seconds(&finished.frame_ends, frames as usize).ok_or_else(|| {
        Error::Device(format!("the viewer showed {} frame(s), fewer than {}", finished.frame_ends.len(), frames + 1))
    })?;
    let tail =
        |v: &[f64]| if v.is_empty() { 0.0 } else { Stats::of(&v[v.len().saturating_sub(frames as usize)..]).median };
    let viewer = Rate {
        what: "viewer",
        frames,
        seconds: viewer_seconds,
        gpu_frame_ms: tail(&finished.frame_ms),
        present_ms: tail(&finished.present_ms),
        panel_ms: tail(&finished.panel_ms),
    };
    // The state the viewer showed last (its size is the window's: a window manager may
    // refuse 800x600), rendered as it was.
    let params = finished.params.clone();
    let renderer = &mut finished.renderer;
    renderer.render_unread(&finished.mesh, &params, warmup)?;
    let after = renderer.render_unread(&finished.mesh, &params, frames)?;
    let gpu_ms: Vec<f64> = before.1.iter().chain(&after.1).copied().collect();
    let render = Rate {
        what: "render",
        frames: 2 * frames,
        seconds: before.0 + after.0,
        gpu_frame_ms: Stats::of(&gpu_ms).median,
        present_ms: 0.0,
        panel_ms: 0.0,
    };
    for (when, (s, _)) in [("before", &before), ("after", &after)] {
        eprintln!("gbshade: bench: render {when} the viewer: {:.2} frames/s", frames as f64 / s);
    }
    let device_name = renderer.device_name().to_string();
    renderer.check_validation()?;

    let ratio = viewer.fps() / render.fps();
    for r in [&render, &viewer] {
        super::super::stdout::println(&format!(
            "{:<6} {:>7.2} frames/s over {} frames ({:.3} s); GPU median: frame {:.3} ms, present {:.3} ms, panel {:.3} ms",
            r.what,
            r.fps(),
            r.frames,
            r.seconds,
            r.gpu_frame_ms,
            r.present_ms,
            r.panel_ms
        ));
    }
    super::super::stdout::println(&format!(
        "viewer/render: {:.1} % (target: at least 90 %) on {device_name} at {}x{}, panel {}",
        100.0 * ratio,
        params.width,
        params.height,
        if panel { "on" } else { "off" }
    ));
    gbshade::output::prepare_dir(out)?;
    let mut csv = String::from("what,model,width,height,device,present_mode,panel,frames,seconds,fps,gpu_frame_ms_median,present_ms_median,panel_ms_median,fps_ratio_viewer_to_render\n");
    for r in [&render, &viewer] {
        csv.push_str(&format!(
            "{},{model},{},{},\"{device_name}\",{},{},{},{:.6},{:.3},{:.4},{:.4},{:.4},{:.4}\n",
            r.what,
            params.width,
            params.height,
            if r.what == "viewer" { "fifo" } else { "" },
            if r.what == "viewer" && panel {
                "on"
            } else if r.what == "viewer" {
                "off"
            } else {
                ""
            },
            r.frames,
            r.seconds,
            r.fps(),
            r.gpu_frame_ms,
            r.present_ms,
            r.panel_ms,
            ratio
        ));
    }
    let path = out.join("viewer.csv");
    std::fs::write(&path, csv).map_err(|e| Error::io(&path, e))?;
    eprintln!("gbshade: bench: wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    #[test]
    fn the_viewer_rate_counts_the_last_frames_between_presents() {
        let t0 = Instant::now();
        let ends: Vec<Instant> = [0, 500, 600, 700, 800].iter().map(|ms| t0 + Duration::from_millis(*ms)).collect();
        // The first frame (pipelines made, window mapped) is left out: 3 frames in 0.3 s.
        assert!((last_frames_seconds(&ends, 3).unwrap() - 0.3).abs() < 1e-9);
        assert!((last_frames_seconds(&ends, 4).unwrap() - 0.8).abs() < 1e-9);
        assert_eq!(last_frames_seconds(&ends, 5), None);
        let r = Rate { what: "viewer", frames: 3, seconds: 0.3, gpu_frame_ms: 0.0, present_ms: 0.0, panel_ms: 0.0 };
        assert!((r.fps() - 10.0).abs() < 1e-9);
    }
}
