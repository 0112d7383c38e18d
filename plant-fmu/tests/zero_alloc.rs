//! The co-simulation hot path of ScaraPlant allocates nothing.
//!
//! A counting `#[global_allocator]` (wrapping `System`) counts, per thread and only while
//! armed, every `alloc`/`alloc_zeroed`/`realloc` and every `dealloc`. The FMU is driven
//! through its real exported C functions (the `fmi2*` shims of `export_cosim!`, as an
//! [`Fmi2Api`] table) in a master-like loop at h = 1 ms: `fmi2SetReal` of the two torques (the
//! paper's motion, so the robot really moves), `fmi2GetReal` of all six outputs, `fmi2DoStep`.
//! The first step, then 2000 such steps must allocate and free nothing. So must the first step
//! at any step size never used before (the plant has no per-h cache): the first step at a
//! given h is not excluded.
//!
//! Excluded, on purpose: instantiation, set-up, initialization and freeing (they allocate the
//! instance), and every failing call (the error message is `format!`ted and logged). The
//! instance is created with `loggingOn = false`: with logging on, the lifecycle calls log and
//! each message is a `CString`.
//!
//! Counting is per thread, so the test harness's own threads and any other test running in
//! parallel cannot disturb the counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};
use std::thread::LocalKey;

use fmi2_conformance::{Fmi2Api, api};
use fmi2_export::ffi::{
    fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2ComponentEnvironment, fmi2OK,
    fmi2Status, fmi2String,
};
use integration_tests::reference::{self, PAPER_MOTION};
use model_description::plant::{PLANT, vr};

// ---------------------------------------------------------------------------------------
// Counting allocator
// ---------------------------------------------------------------------------------------

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
    static FREES: Cell<u64> = const { Cell::new(0) };
}

/// Counts one event on this thread if counting is armed here. `const`-initialised
/// thread-locals without destructors need no allocation and no registration; `try_with`
/// because the allocator may run while the thread's locals are being torn down.
fn note(counter: &'static LocalKey<Cell<u64>>) {
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        let _ = counter.try_with(|c| c.set(c.get() + 1));
    }
}

struct Counting;

// SAFETY: every method forwards its arguments unchanged to `System` and returns its result;
// the counting around it neither allocates nor panics.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(&ALLOCS);
        // SAFETY: our caller upholds `GlobalAlloc::alloc`'s contract, which we pass on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(&ALLOCS);
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(&ALLOCS);
        // SAFETY: `ptr` was allocated by `System` (every allocation goes through here) with
        // `layout`, per our caller's contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(&FREES);
        // SAFETY: as `realloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap events on this thread while armed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Counts {
    /// `alloc`, `alloc_zeroed` and `realloc` calls.
    allocs: u64,
    /// `dealloc` calls.
    frees: u64,
}

const NONE: Counts = Counts {
    allocs: 0,
    frees: 0,
};

/// Disarms on drop, so that a panic inside [`counted`] does not leave counting on.
struct Disarm;

impl Drop for Disarm {
    fn drop(&mut self) {
        ARMED.set(false);
    }
}

/// Runs `f` with counting armed on this thread and returns its result and the counts.
/// `f` should only call the FMU and record into preallocated storage.
fn counted<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    ALLOCS.set(0);
    FREES.set(0);
    let guard = Disarm;
    ARMED.set(true);
    let r = f();
    drop(guard);
    let counts = Counts {
        allocs: ALLOCS.get(),
        frees: FREES.get(),
    };
    (r, counts)
}

// ---------------------------------------------------------------------------------------
// The FMU through its C entry points
// ---------------------------------------------------------------------------------------

// fmi-sys's C variadic logger (vsnprintf, then the `log` crate), linked in through
// `fmi2-conformance`, which uses it too. Only reached on failing calls here.
unsafe extern "C" {
    fn callback_logger_handler(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
}

/// A live ScaraPlant instance; freed on drop.
struct Fmu {
    api: Fmi2Api,
    c: fmi2Component,
}

impl Fmu {
    /// `fmi2Instantiate` (Co-Simulation, the plant's GUID, no resources, logging off).
    fn instantiate(name: &CStr) -> Fmu {
        let api = api!(plant_fmu);
        let guid = CString::new(PLANT.guid).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: Some(callback_logger_handler),
            // canNotUseMemoryManagementFunctions: never called, not required.
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        };
        // SAFETY: the strings are NUL-terminated and outlive the call, the resource location
        // may be NULL, `callbacks` is a valid struct (the FMU copies it) whose logger is a C
        // variadic function of the FMI signature.
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                null(),
                &callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed");
        Fmu { api, c }
    }

    /// `fmi2SetupExperiment` (no tolerance, no stop time), `fmi2EnterInitializationMode`,
    /// `fmi2ExitInitializationMode`.
    fn initialize(&self, start: f64) {
        // SAFETY (these three calls): `self.c` is a live handle from `fmi2Instantiate`, freed
        // only in `drop`; the other arguments are scalars.
        let s = unsafe { (self.api.setup_experiment)(self.c, 0, 0.0, start, 0, 0.0) };
        assert_eq!(s, fmi2OK, "fmi2SetupExperiment");
        // SAFETY: as above.
        let s = unsafe { (self.api.enter_initialization_mode)(self.c) };
        assert_eq!(s, fmi2OK, "fmi2EnterInitializationMode");
        // SAFETY: as above.
        let s = unsafe { (self.api.exit_initialization_mode)(self.c) };
        assert_eq!(s, fmi2OK, "fmi2ExitInitializationMode");
    }

    fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: live handle (see `initialize`); both arrays hold `vrs.len()` elements.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len());
        // SAFETY: live handle; `vrs` readable and `out` writable for `vrs.len()` elements.
        unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }

    fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: live handle; scalars.
        unsafe { (self.api.do_step)(self.c, t, h, 1) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the live handle from `fmi2Instantiate`; never used again.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

// ---------------------------------------------------------------------------------------
// The test
// ---------------------------------------------------------------------------------------

const H: f64 = 1e-3;
const STEPS: usize = 2000;
const INPUTS: [u32; 2] = [vr::TAU1, vr::TAU2];
const OUTPUTS: [u32; 6] = [vr::THETA1, vr::THETA2, vr::OMEGA1, vr::OMEGA2, vr::X, vr::Y];

/// The first call of the loop that did not return fmi2OK: (step, function, status).
type Failure = Option<(usize, &'static str, fmi2Status)>;

/// One master step at `t`: set the torques, read the outputs, step.
fn master_step(fmu: &Fmu, k: usize, t: f64, h: f64, tau: [f64; 2], out: &mut [f64; 6]) -> Failure {
    let s = fmu.set_real(&INPUTS, &tau);
    if s != fmi2OK {
        return Some((k, "fmi2SetReal", s));
    }
    let s = fmu.get_real(&OUTPUTS, out);
    if s != fmi2OK {
        return Some((k, "fmi2GetReal", s));
    }
    let s = fmu.do_step(t, h);
    if s != fmi2OK {
        return Some((k, "fmi2DoStep", s));
    }
    None
}

#[test]
fn the_counter_counts() {
    let (v, counts) = counted(|| std::hint::black_box(vec![1u8; 16]));
    assert_eq!(counts.allocs, 1, "{counts:?}");
    drop(v);
    let (v, counts) = counted(|| {
        let mut v: Vec<u64> = Vec::with_capacity(1);
        v.extend([1, 2, 3]);
        std::hint::black_box(v)
    });
    assert_eq!(
        counts,
        Counts {
            allocs: 2,
            frees: 0
        },
        "alloc + realloc"
    );
    let ((), counts) = counted(|| drop(v));
    assert_eq!(
        counts,
        Counts {
            allocs: 0,
            frees: 1
        }
    );
    let (_, counts) = counted(|| std::hint::black_box(1.0f64).sin());
    assert_eq!(counts, NONE);
}

#[test]
fn coupled_loop_allocates_nothing() {
    let p = reference::Params::default();
    let tau: Vec<[f64; 2]> = (0..=STEPS)
        .map(|k| PAPER_MOTION.torque(&p, k as f64 * H))
        .collect();
    let fmu = Fmu::instantiate(c"zero_alloc_plant");
    fmu.initialize(0.0);
    let mut out = [0.0; 6];

    // The very first step is counted on its own: nothing after initialization is excluded.
    let (failure, counts) = counted(|| master_step(&fmu, 0, 0.0, H, tau[0], &mut out));
    assert_eq!(failure, None, "the first step failed");
    assert_eq!(counts, NONE, "the first step at h = {H} touched the heap");

    let mut max_theta1: f64 = 0.0;
    let (failure, counts) = counted(|| {
        for (k, &tau_k) in tau.iter().enumerate().skip(1) {
            let t = k as f64 * H;
            if let Some(f) = master_step(&fmu, k, t, H, tau_k, &mut out) {
                return Some(f);
            }
            max_theta1 = max_theta1.max(out[0].abs());
        }
        None
    });
    assert_eq!(failure, None, "a call failed");
    assert_eq!(
        counts, NONE,
        "{STEPS} steps of SetReal/GetReal/DoStep at h = {H} touched the heap"
    );

    // The loop drove the real model: the state after STEPS + 1 steps is the held-torque
    // reference solution's, and the robot moved (to about 30 deg).
    let t_end = (STEPS + 1) as f64 * H;
    assert_eq!(fmu.get_real(&OUTPUTS, &mut out), fmi2OK);
    let expected = *reference::simulate_held(&p, &PAPER_MOTION, [0.0; 4], H, STEPS + 1)
        .last()
        .unwrap();
    for i in 0..4 {
        assert!(
            (out[i] - expected[i]).abs() <= 1e-6 * (1.0 + expected[i].abs()),
            "output {i} = {} at t = {t_end}, reference {}",
            out[i],
            expected[i]
        );
    }
    assert!(
        max_theta1 > 25f64.to_radians(),
        "theta1 only reached {max_theta1}"
    );
    let (x, y) = (
        2.0 * p.l1 * out[0].sin() + 2.0 * p.l2 * out[1].sin(),
        2.0 * p.l1 * out[0].cos() + 2.0 * p.l2 * out[1].cos(),
    );
    assert!((out[4] - x).abs() < 1e-12 && (out[5] - y).abs() < 1e-12);

    // A step size never used before allocates nothing either: the first step at a new h is
    // not special for the plant (no per-h cache).
    let mut t = t_end;
    for h in [5e-4, 2e-3, 1e-3, 7.5e-4] {
        let (failure, counts) = counted(|| master_step(&fmu, 0, t, h, [0.01, -0.005], &mut out));
        assert_eq!(failure, None, "a call failed at h = {h}");
        assert_eq!(counts, NONE, "the first step at h = {h} touched the heap");
        t += h;
    }

    // Not vacuous: the counter sees the FMU's own allocations behind the C ABI (a rejected
    // call formats its error message). This puts the instance into the Error state.
    let (status, counts) = counted(|| fmu.set_real(&[999], &[0.0]));
    assert_ne!(status, fmi2OK);
    assert!(counts.allocs > 0, "{counts:?}");
}
