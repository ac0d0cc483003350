//! Zero heap allocations across 10^6 steps, counted by a global allocator.
//!
//! This file needs `unsafe impl GlobalAlloc` (the only unsafe code in the crate; the library
//! itself is `#![forbid(unsafe_code)]`). It forwards to the system allocator and counts.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use luenberger_runtime::{
    InputLimits, LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint, ReducedObserver,
};

struct Counting;

// Per thread: the test harness's own threads allocate while a test runs. A `const` thread-local
// `Cell<usize>` has no destructor, so touching it never allocates.
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// SAFETY: every method forwards to `System` with the caller's arguments unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const STEPS: usize = 1_000_000;

fn two_dof() -> (LinearModel<f64, 4, 2, 2>, [[f64; 2]; 4]) {
    let ts = 1e-3;
    let model = LinearModel {
        a: [[1.0, 0.0, ts, 0.0], [0.0, 1.0, 0.0, ts], [0.0, 0.0, 0.999, 0.0], [0.0, 0.0, 0.0, 0.999]],
        b: [[0.0, 0.0], [0.0, 0.0], [5.0 * ts, 0.0], [0.0, 5.0 * ts]],
        c: [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]],
        d: [[0.0; 2]; 2],
    };
    let l = [[1.2, 0.0], [0.0, 1.2], [380.0, 0.0], [0.0, 380.0]];
    (model, l)
}

#[test]
fn no_allocation_in_one_million_steps() {
    let (model, l) = two_dof();
    let op = OperatingPoint { x: [0.3, -0.1, 0.0, 0.0], u: [1.0, 2.0], y: [0.3, -0.1], drift: [0.0; 4] };
    let mut obs = Observer::<f64, 4, 2, 2>::try_new(ObserverForm::Predictor, &model, &l, &op).unwrap();
    let mut cur = Observer::<f32, 4, 2, 2>::try_new(
        ObserverForm::Current,
        &model_f32(&model),
        &l_f32(&l),
        &op_f32(&op),
    )
    .unwrap();
    let mut ctl = ObserverController::<f64, 4, 2, 2>::try_new(
        obs.clone(),
        &[[10.0, 0.0, 1.0, 0.0], [0.0, 10.0, 0.0, 1.0]],
        &InputLimits { lower: [-1.0, -1.0], upper: [3.0, 3.0] },
    )
    .unwrap();
    let mut red =
        ReducedObserver::<f64, 4, 2, 2, 2>::try_new(&model.a, &model.b, &[[0.0, 0.0], [0.0, 0.0]], &op)
            .unwrap();

    let before = allocations();
    let mut y = [0.3, -0.1];
    let mut acc = 0.0;
    for k in 0..STEPS {
        y[0] = 0.3 + 1e-6 * (k % 100) as f64;
        let u = [1.0, 2.0];
        obs.update(&y, &u);
        acc += obs.estimate()[2];
        cur.update(&[y[0] as f32, y[1] as f32], &[1.0, 2.0]);
        let out = ctl.step(&y);
        acc += out.u[0];
        red.update(&y, &u);
        acc += red.estimate()[3];
    }
    let after = allocations();
    std::hint::black_box(acc);
    assert_eq!(after - before, 0, "allocations during {STEPS} steps");
    // The counter does count: a Vec allocates once.
    let v: Vec<u8> = Vec::with_capacity(16);
    std::hint::black_box(&v);
    assert!(allocations() > after);
}

fn model_f32(m: &LinearModel<f64, 4, 2, 2>) -> LinearModel<f32, 4, 2, 2> {
    LinearModel {
        a: m.a.map(|r| r.map(|v| v as f32)),
        b: m.b.map(|r| r.map(|v| v as f32)),
        c: m.c.map(|r| r.map(|v| v as f32)),
        d: m.d.map(|r| r.map(|v| v as f32)),
    }
}

fn l_f32(l: &[[f64; 2]; 4]) -> [[f32; 2]; 4] {
    l.map(|r| r.map(|v| v as f32))
}

fn op_f32(op: &OperatingPoint<f64, 4, 2, 2>) -> OperatingPoint<f32, 4, 2, 2> {
    OperatingPoint {
        x: op.x.map(|v| v as f32),
        u: op.u.map(|v| v as f32),
        y: op.y.map(|v| v as f32),
        drift: op.drift.map(|v| v as f32),
    }
}

/// The run-time-sized types allocate in `try_new` only: zero allocations across 10^6 steps of
/// each (both forms, the controller, the split step, a rejected measurement and a shape fault).
#[cfg(feature = "alloc")]
#[test]
fn no_allocation_in_one_million_run_time_sized_steps() {
    use luenberger_runtime::{
        DynInputLimits, DynModel, DynObserver, DynObserverController, DynOperatingPoint,
    };
    let (model, l) = two_dof();
    let flat = |m: &[[f64; 4]]| m.iter().flatten().copied().collect::<Vec<_>>();
    let (a, c) = (flat(&model.a), flat(&model.c));
    let b: Vec<f64> = model.b.iter().flatten().copied().collect();
    let d: Vec<f64> = model.d.iter().flatten().copied().collect();
    let lf: Vec<f64> = l.iter().flatten().copied().collect();
    let dm = DynModel { nx: 4, nu: 2, ny: 2, a: &a, b: &b, c: &c, d: &d };
    let op =
        DynOperatingPoint { x: &[0.3, -0.1, 0.0, 0.0], u: &[1.0, 2.0], y: &[0.3, -0.1], drift: &[0.0; 4] };
    let mut pred = DynObserver::try_new(ObserverForm::Predictor, &dm, &lf, Some(&op)).unwrap();
    pred.set_innovation_gate(10.0).unwrap();
    pred.set_measurement_range(&[-5.0, -5.0], &[5.0, 5.0]).unwrap();
    let pred = pred.with_reinit(&[1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let mut pred = pred;
    let mut cur = DynObserver::try_new(ObserverForm::Current, &dm, &lf, Some(&op)).unwrap().cast::<f32>();
    let k = [10.0, 0.0, 1.0, 0.0, 0.0, 10.0, 0.0, 1.0];
    let limits = DynInputLimits { lower: &[-1.0, -1.0], upper: &[3.0, 3.0] };
    let mut ctl = DynObserverController::try_new(pred.clone(), &k, Some(&limits)).unwrap();

    let before = allocations();
    let mut y = [0.3, -0.1];
    let mut acc = 0.0;
    for step in 0..STEPS {
        y[0] = 0.3 + 1e-6 * (step % 100) as f64;
        let u = [1.0, 2.0];
        match step % 50 {
            0 => acc += f64::from(u8::from(pred.update(&[f64::NAN, 0.0], &u).is_accepted())),
            1 => acc += f64::from(u8::from(pred.update(&y[..1], &u).is_accepted())),
            2 => {
                pred.correct(&y);
                pred.predict(&u);
            }
            3 => {
                pred.reinitialize(&y);
            }
            _ => {
                pred.update(&y, &u);
            }
        }
        acc += pred.estimate()[2];
        cur.update(&[y[0] as f32, y[1] as f32], &[1.0, 2.0]);
        acc += f64::from(cur.estimate()[0]);
        let out = ctl.step(&y);
        acc += out.u[0];
    }
    let after = allocations();
    std::hint::black_box(acc);
    assert_eq!(after - before, 0, "allocations during {STEPS} run-time-sized steps");
    assert!(pred.health().rejected > 0 && pred.health().accepted > 0);
}
