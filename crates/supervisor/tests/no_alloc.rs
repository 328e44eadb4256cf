//! The supervisor runs in a 2 ms loop: a tick that changes no mode must not
//! touch the heap. A counting global allocator checks it, counting only
//! allocations made on the test's own thread while it is looking.

#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use bayesteer_supervisor::{Supervisor, SupervisorConfig, Trigger};

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; the
// thread-locals are const-initialised Cells, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    COUNT.with(Cell::get)
}

#[test]
fn ticks_without_a_transition_do_not_allocate() {
    for trigger in ["cov:3", "std:0.05", "relstd:0.03:0.02", "never"] {
        let config = SupervisorConfig {
            trigger: trigger.parse::<Trigger>().unwrap(),
            ..SupervisorConfig::default()
        };
        let mut sup = Supervisor::new(config).unwrap();
        // 30 samples around 0.3 with little spread: clear for every trigger.
        let samples: Vec<f32> = (0..30).map(|i| 0.3 + 0.0001 * (i % 5) as f32).collect();
        let n = allocations(|| {
            for t in 0..10_000 {
                let out = sup.tick(t, t as f64 * 0.05, &samples).unwrap();
                assert!(!out.triggered);
            }
        });
        assert_eq!(n, 0, "{trigger}: {n} allocations in 10000 ticks");
    }
}

#[test]
fn the_counter_sees_allocations() {
    // Guards the test above against a counter that never counts.
    let n = allocations(|| drop(std::hint::black_box(vec![1_u8; 16])));
    assert_eq!(n, 1);
}
