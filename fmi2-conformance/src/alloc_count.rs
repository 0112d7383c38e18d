//! Support for the zero-allocation tests of the FMU crates: a counting global allocator and
//! an FMU instance driven through the crate's exported C functions (an [`Fmi2Api`] built by
//! [`crate::api!`]), called through the importer's raw escape hatch (`fmi2-loader`), which
//! allocates nothing per call; the allocator is the module's only `unsafe` code.
//!
//! The allocator counts, per thread and only while armed by [`counted`], every
//! `alloc`/`alloc_zeroed`/`realloc` and every `dealloc`, so the test harness's own threads
//! and other tests running in parallel cannot disturb the counts. A test binary installs it
//! with `#[global_allocator] static GLOBAL: Counting = Counting;` and should call
//! [`assert_counter_counts`] once, so that it cannot pass vacuously.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString};
use std::thread::LocalKey;

use fmi2_export::ffi::{fmi2CoSimulation, fmi2Integer, fmi2OK, fmi2Status};
use fmi2_loader::raw::{Call, Callbacks, Environment, Instantiate};
use fmi2_loader::{Instance, Library};

use crate::Fmi2Api;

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

/// A `GlobalAlloc` that forwards to `System` and counts on the calling thread while
/// [`counted`] runs. Install it in a test binary with
/// `#[global_allocator] static GLOBAL: Counting = Counting;`.
#[derive(Debug)]
pub struct Counting;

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

/// Heap events on this thread while armed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    /// `alloc`, `alloc_zeroed` and `realloc` calls.
    pub allocs: u64,
    /// `dealloc` calls.
    pub frees: u64,
}

pub const NONE: Counts = Counts {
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
pub fn counted<R>(f: impl FnOnce() -> R) -> (R, Counts) {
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

/// Checks that the counter counts (one `alloc`; `alloc` + `realloc`; one free; nothing for
/// pure arithmetic). Panics otherwise. Only meaningful with [`Counting`] installed.
pub fn assert_counter_counts() {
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

/// A live instance of the FMU behind an [`Fmi2Api`]; freed on drop (the importer's
/// `Instance`).
#[derive(Debug)]
pub struct Fmu {
    inst: Instance,
}

impl Fmu {
    /// `fmi2Instantiate` (Co-Simulation, `guid`, no resources, logging off; the importer's C
    /// logger into the thread's log, only reached on failing calls).
    pub fn instantiate(api: Fmi2Api, guid: &str, name: &CStr) -> Fmu {
        let guid = CString::new(guid).expect("GUID without NUL");
        let inst = Library::in_process(api, "the FMU crate under test")
            .raw_instantiate(&Instantiate {
                name: Some(name),
                fmu_type: fmi2CoSimulation,
                guid: Some(&guid),
                resource_location: None,
                // canNotUseMemoryManagementFunctions: no memory functions.
                callbacks: Callbacks::Struct {
                    logger: true,
                    memory: false,
                    environment: Environment::Thread,
                },
                visible: false,
                logging_on: false,
            })
            .expect("fmi2Instantiate failed");
        Fmu { inst }
    }

    /// [`Fmu::instantiate`] with `fmi2ModelExchange`, for an FMU with the Model Exchange
    /// functions `me`.
    pub fn instantiate_me(api: Fmi2Api, me: crate::Fmi2MeApi, guid: &str, name: &CStr) -> Fmu {
        let guid = CString::new(guid).expect("GUID without NUL");
        let inst = Library::in_process_with_me(api, Some(me), "the FMU crate under test")
            .raw_instantiate(&Instantiate {
                name: Some(name),
                fmu_type: fmi2_export::ffi::fmi2ModelExchange,
                guid: Some(&guid),
                resource_location: None,
                callbacks: Callbacks::Struct {
                    logger: true,
                    memory: false,
                    environment: Environment::Thread,
                },
                visible: false,
                logging_on: false,
            })
            .expect("fmi2Instantiate(fmi2ModelExchange) failed");
        Fmu { inst }
    }

    /// Model Exchange: `fmi2SetTime`.
    pub fn set_time(&self, t: f64) -> fmi2Status {
        self.inst.raw(Call::SetTime { t }).to_raw()
    }

    /// Model Exchange: `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&self, x: &[f64]) -> fmi2Status {
        self.inst
            .raw(Call::SetContinuousStates {
                x: Some(x),
                nx: x.len(),
            })
            .to_raw()
    }

    /// Model Exchange: `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&self, x: &mut [f64]) -> fmi2Status {
        let nx = x.len();
        self.inst
            .raw(Call::GetContinuousStates { x: Some(x), nx })
            .to_raw()
    }

    /// Model Exchange: `fmi2GetDerivatives`.
    pub fn get_derivatives(&self, dx: &mut [f64]) -> fmi2Status {
        let nx = dx.len();
        self.inst
            .raw(Call::GetDerivatives { dx: Some(dx), nx })
            .to_raw()
    }

    /// Model Exchange: `fmi2CompletedIntegratorStep(true, …)`; the status and
    /// `enterEventMode`.
    pub fn completed_integrator_step(&self) -> (fmi2Status, bool) {
        let (mut enter, mut terminate) = (0, 0);
        let s = self.inst.raw(Call::CompletedIntegratorStep {
            no_set_prior: true,
            enter_event_mode: Some(&mut enter),
            terminate: Some(&mut terminate),
        });
        (s.to_raw(), enter != 0)
    }

    /// Model Exchange: `fmi2EnterEventMode`.
    pub fn enter_event_mode(&self) -> fmi2Status {
        self.inst.raw(Call::EnterEventMode).to_raw()
    }

    /// Model Exchange: `fmi2NewDiscreteStates` into `info`.
    pub fn new_discrete_states(&self, info: &mut fmi2_loader::fmi2EventInfo) -> fmi2Status {
        self.inst
            .raw(Call::NewDiscreteStates { info: Some(info) })
            .to_raw()
    }

    /// Model Exchange: `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&self) -> fmi2Status {
        self.inst.raw(Call::EnterContinuousTimeMode).to_raw()
    }

    /// `fmi2SetupExperiment` (no tolerance, no stop time), `fmi2EnterInitializationMode`,
    /// `fmi2ExitInitializationMode`.
    pub fn initialize(&self, start: f64) {
        let s = self.inst.raw(Call::SetupExperiment {
            tolerance_defined: false,
            tolerance: 0.0,
            start,
            stop_defined: false,
            stop: 0.0,
        });
        assert_eq!(s.to_raw(), fmi2OK, "fmi2SetupExperiment");
        let s = self.inst.raw(Call::EnterInitializationMode);
        assert_eq!(s.to_raw(), fmi2OK, "fmi2EnterInitializationMode");
        let s = self.inst.raw(Call::ExitInitializationMode);
        assert_eq!(s.to_raw(), fmi2OK, "fmi2ExitInitializationMode");
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        self.inst
            .raw(Call::SetReal {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(values),
            })
            .to_raw()
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[fmi2Integer]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        self.inst
            .raw(Call::SetInteger {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(values),
            })
            .to_raw()
    }

    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len());
        self.inst
            .raw(Call::GetReal {
                vr: Some(vrs),
                nvr: vrs.len(),
                value: Some(out),
            })
            .to_raw()
    }

    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        self.inst
            .raw(Call::DoStep {
                t,
                h,
                no_set_prior: true,
            })
            .to_raw()
    }
}
