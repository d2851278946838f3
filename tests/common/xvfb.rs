//! An X server of the test's own (Xvfb on a free display), for the tests that open a
//! window: tests/window.rs and README's `gbshade view` recipe (tests/cli/readme.rs).

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub const SETUP: &str = "run tools/setup-debian (it installs xvfb, xdotool and x11-apps)";

/// An X server on a display of its own, killed when dropped (a failing test included).
pub struct Xvfb {
    pub child: Child,
    pub display: String,
}

impl Xvfb {
    pub fn start() -> Xvfb {
        for n in 70..170u32 {
            if display_in_use(n) {
                continue;
            }
            let display = format!(":{n}");
            let child = Command::new("Xvfb")
                .args([&display, "-screen", "0", "1024x768x24", "-nolisten", "tcp"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn();
            let mut child = match child {
                Ok(c) => c,
                Err(e) => panic!("cannot start Xvfb ({e}): {SETUP}"),
            };
            let socket = format!("/tmp/.X11-unix/X{n}");
            let started = Instant::now();
            while started.elapsed() < Duration::from_secs(20) {
                if let Ok(Some(_)) = child.try_wait() {
                    break; // another server took the display first: try the next
                }
                // Ours only when the lock names our server: two tests may try one display
                // at once, and the loser must not take the winner's socket for its own.
                let owner = std::fs::read_to_string(format!("/tmp/.X{n}-lock")).unwrap_or_default();
                if Path::new(&socket).exists() && owner.trim().parse::<u32>().ok() == Some(child.id()) {
                    return Xvfb { child, display };
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        panic!("no free X display for Xvfb in :70 to :169");
    }

    pub fn command(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        // Only this X server: winit would take a Wayland compositor the test runs beside.
        c.env("DISPLAY", &self.display).env_remove("WAYLAND_DISPLAY");
        c
    }
}

/// A display is in use when its lock file names a live process. A lock left by a server
/// that was killed outright (SIGKILL leaves it behind) names a dead one: Xvfb removes such
/// a stale lock itself when it starts, so the display is tried.
fn display_in_use(n: u32) -> bool {
    match std::fs::read_to_string(format!("/tmp/.X{n}-lock")) {
        Ok(owner) => match owner.trim().parse::<u32>() {
            Ok(pid) => Path::new(&format!("/proc/{pid}")).exists(),
            Err(_) => true, // being written by a server starting now
        },
        Err(_) => false,
    }
}

impl Drop for Xvfb {
    /// SIGTERM first, so the server removes its lock and socket (SIGKILL would leave them
    /// for every later run to step over); SIGKILL only if it has not ended in 10 s.
    fn drop(&mut self) {
        // SAFETY: kill(2) on our own child's pid, which we have not waited for yet.
        unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM) };
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
