//! The tests' validated renderers take turns (tests/common::renderer): two threads asking for
//! one at once never hold one each at the same time, since the validation layer races when
//! one thread makes or destroys a device while another calls into Vulkan
//! (GpuOptions::validation, examples/validation_race.rs). Without the turn both threads hold a
//! renderer at once and this fails.

use crate::common;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

#[test]
fn two_threads_never_hold_a_validated_renderer_at_once() {
    static HELD: AtomicUsize = AtomicUsize::new(0);
    static MOST: AtomicUsize = AtomicUsize::new(0);
    let threads: Vec<_> = (0..2)
        .map(|_| {
            std::thread::spawn(|| {
                let renderer = common::renderer();
                let now = HELD.fetch_add(1, Ordering::SeqCst) + 1;
                MOST.fetch_max(now, Ordering::SeqCst);
                // Long enough that the other thread, unless it waits, makes its own meanwhile.
                std::thread::sleep(Duration::from_millis(300));
                HELD.fetch_sub(1, Ordering::SeqCst);
                common::finish(renderer);
            })
        })
        .collect();
    for thread in threads {
        thread.join().expect("no thread panicked");
    }
    assert_eq!(MOST.load(Ordering::SeqCst), 1, "validated renderers held at once");
}
