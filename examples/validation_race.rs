//! Why the tests hold one validated renderer at a time (tests/common, GpuOptions::validation).
//!
//! Two threads each keep a device and create and destroy a fence in a loop; a third creates
//! and destroys whole GPUs (instance and device) in a loop. Every call is legal Vulkan: no
//! object is shared between threads. With the validation layer on, the layer's map from
//! dispatchable handles to its state is rewritten by the third thread while the first two
//! read it (KhronosGroup/Vulkan-ValidationLayers#4391, in 1.3.239, Debian 12's), and the
//! process dies by SIGSEGV inside libVkLayer_khronos_validation.so; without it, it runs to
//! the end.
//!
//! ```text
//! cargo run --release --example validation_race -- on 90    # crashes (3 to 13 s on lavapipe)
//! cargo run --release --example validation_race -- off 90   # runs to the end
//! ```

use ash::vk;
use gbshade::gpu::context::Gpu;
use gbshade::GpuOptions;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn main() {
    let mut args = std::env::args().skip(1);
    let validation = match args.next().as_deref() {
        Some("on") | None => true,
        Some("off") => false,
        Some(other) => {
            eprintln!("usage: validation_race [on|off] [SECONDS] (not {other:?})");
            std::process::exit(2);
        }
    };
    let seconds: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(60);
    let options = GpuOptions {
        device: std::env::var("GBSHADE_DEVICE").ok(),
        validation,
        print_validation: true,
        ..GpuOptions::default()
    };
    let stop = Arc::new(AtomicBool::new(false));
    let calls = Arc::new(AtomicU64::new(0));
    let created = Arc::new(AtomicU64::new(0));
    let mut threads = Vec::new();
    for _ in 0..2 {
        let (stop, calls, options) = (stop.clone(), calls.clone(), options.clone());
        threads.push(std::thread::spawn(move || {
            let gpu = Gpu::new(&options).expect("open the GPU");
            while !stop.load(Ordering::Relaxed) {
                let fence = unsafe { gpu.device.create_fence(&vk::FenceCreateInfo::default(), None) }.expect("fence");
                unsafe { gpu.device.destroy_fence(fence, None) };
                calls.fetch_add(2, Ordering::Relaxed);
            }
        }));
    }
    {
        let (stop, created, options) = (stop.clone(), created.clone(), options.clone());
        threads.push(std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                drop(Gpu::new(&options).expect("open the GPU"));
                created.fetch_add(1, Ordering::Relaxed);
            }
        }));
    }
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(seconds) {
        std::thread::sleep(Duration::from_secs(1));
        eprintln!(
            "{:3} s: {} GPUs created and destroyed, {} calls beside them (validation {})",
            start.elapsed().as_secs(),
            created.load(Ordering::Relaxed),
            calls.load(Ordering::Relaxed),
            if validation { "on" } else { "off" }
        );
    }
    stop.store(true, Ordering::Relaxed);
    for thread in threads {
        thread.join().expect("no thread panicked");
    }
    println!("no crash in {seconds} s");
}
