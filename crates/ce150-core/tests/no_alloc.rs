//! No step function allocates: a counting global allocator around the controller (f64, f32,
//! I8F24, every preset), observer, plant and closed-loop steps.
// A global allocator can only be written with `unsafe`; this file is the one place needing it.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ce150_core::{
    ClosedLoop, Controller, ControllerConfig, DisturbanceObserver, I8F24, ObserverConfig, Params,
    Plant, Preset, Scalar,
};

struct Counting;

thread_local! {
    /// Allocations made by this thread. Per thread, because the test harness's other threads
    /// may allocate while a step runs here (a global count failed once on a loaded machine);
    /// `const`-initialised, so reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down has no slot left, and is not counted.
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations `f` makes on this thread.
fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn controller<S: Scalar>(p: Preset) -> usize {
    let cfg = ControllerConfig::preset(p, &Params::default());
    let ctl = Controller::<S>::new(&cfg, 1e-3).unwrap();
    let mut s = ctl.init([S::ZERO; 2], [S::ZERO; 2]);
    allocations_in(|| {
        for k in 0..5000 {
            let q = S::from_f64(if k % 97 == 0 {
                f64::NAN
            } else {
                0.001 * k as f64
            });
            std::hint::black_box(ctl.step(&mut s, [q, q], [S::ONE, S::ZERO]));
        }
    })
}

#[test]
fn no_step_function_allocates() {
    for p in Preset::ALL {
        assert_eq!(controller::<f64>(p), 0, "{p:?} f64");
        assert_eq!(controller::<f32>(p), 0, "{p:?} f32");
        assert_eq!(controller::<I8F24>(p), 0, "{p:?} I8F24");
    }
    let dob =
        DisturbanceObserver::<f64>::new(&ObserverConfig { l1: 25.0, l2: 10.0 }, 1e-3).unwrap();
    let mut s = dob.rest_state(0.0);
    assert_eq!(
        allocations_in(|| {
            for k in 0..5000 {
                std::hint::black_box(dob.step(&mut s, k as f64 * 1e-4, 0.5));
            }
        }),
        0
    );
    let plant = Plant::<f64>::new(Params::default()).unwrap();
    let ctl = Controller::<f64>::new(
        &ControllerConfig::preset(Preset::ActuatorAware, &Params::default()),
        1e-3,
    )
    .unwrap();
    let lp = ClosedLoop::new(plant, ctl, 1e-3, 4, true).unwrap();
    let mut st = lp.start(plant.trimmed_state(0.0, 0.0), [0.56, 0.03]);
    assert_eq!(
        allocations_in(|| {
            for _ in 0..5000 {
                std::hint::black_box(lp.step(&mut st, [0.2, 0.5], |q| q, |t| [t.sin(), 0.0]));
            }
        }),
        0,
        "closed loop"
    );
    // The counter does count: a Vec allocates, and exactly once.
    assert_eq!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 10]))),
        1
    );
}
