//! Zero allocation per `fmi3DoStep` and per Model Exchange integrator step, through the FMU's
//! exported `fmi3*` functions: the loops of a master (preallocated buffers, the suite's raw
//! calls, which allocate nothing) counted by [`crate::alloc_count`]'s allocator, which the
//! test binary installs ([`fmi3_zero_alloc_tests!`](crate::fmi3_zero_alloc_tests)).

use std::ffi::CString;

use super::types::fmi3Instance;
use model_description::{Causality, ModelInfo, VarType};

use super::raw::{self, Simple};
use super::{Fmi3Api, Fmi3MeApi};
use crate::alloc_count::{NONE, counted};

/// The Float64 variables of `info` with causality `c` and their start values (0 without).
fn reals(info: &ModelInfo, c: Causality) -> (Vec<u32>, Vec<f64>) {
    info.variables
        .iter()
        .filter(|v| v.causality == c)
        .filter_map(|v| match v.ty {
            VarType::Real { start, .. } => Some((v.value_reference, start.unwrap_or(0.0))),
            _ => None,
        })
        .unzip()
}

fn instantiate(api: &Fmi3Api, info: &ModelInfo, me: bool) -> fmi3Instance {
    let token = CString::new(info.guid).unwrap();
    let a = raw::Inst {
        name: Some(c"zero_alloc"),
        token: Some(&token),
        resource: None,
        logging_on: false,
        null_logger: false,
    };
    let h = if me {
        raw::instantiate_me(api, a)
    } else {
        raw::instantiate_cs(api, a, false, false, false)
    };
    assert!(!h.is_null(), "instantiation failed: {:?}", raw::take_log());
    h
}

fn init(api: &Fmi3Api, h: fmi3Instance) {
    assert_eq!(raw::enter_initialization_mode(api, h, None, 0.0, None), 0);
    assert_eq!(raw::simple(api, h, Simple::ExitInitializationMode), 0);
}

/// The test `fmi3_step_loop_allocates_nothing`: a Co-Simulation instance initialized at 0,
/// then `fmi3SetFloat64` of every Float64 input (its start value), `fmi3DoStep` of 1 ms
/// (its four out-arguments checked), `fmi3GetFloat64` of every Float64 output: the first
/// step, then 2000 steps, then the first step at four other sizes each touch no heap; the
/// outputs stay finite; a rejected call does allocate (the counter works behind the C ABI).
pub fn assert_cs_loop_allocates_nothing(api: &Fmi3Api, info: &ModelInfo) {
    let (inputs, values) = reals(info, Causality::Input);
    let (outputs, _) = reals(info, Causality::Output);
    let mut out = vec![0.0; outputs.len()];
    let h = instantiate(api, info, false);
    init(api, h);
    let step = |t: f64, dt: f64, out: &mut [f64]| -> bool {
        let n = inputs.len();
        let set = raw::set(api.set_float64, h, Some(&inputs), n, Some(&values), n);
        let (s, o) = raw::do_step(api, h, t, dt, false, false);
        let m = outputs.len();
        let get = raw::get(api.get_float64, h, Some(&outputs), m, Some(out), m);
        set == 0
            && s == 0
            && get == 0
            && !o.event_handling_needed
            && !o.terminate_simulation
            && !o.early_return
            && o.last_successful_time == t + dt
    };
    let (ok, c) = counted(|| step(0.0, 1e-3, &mut out));
    assert!(ok, "the first step failed: {:?}", raw::take_log());
    assert_eq!(
        c, NONE,
        "the first fmi3DoStep (with Set/Get) touched the heap"
    );
    let mut t = 1e-3;
    let (ok, c) = counted(|| {
        (1..=2000).all(|_| {
            let ok = step(t, 1e-3, &mut out);
            t += 1e-3;
            ok
        })
    });
    assert!(ok, "a step failed: {:?}", raw::take_log());
    assert_eq!(
        c, NONE,
        "2000 steps of fmi3SetFloat64/fmi3DoStep/fmi3GetFloat64 touched the heap"
    );
    for dt in [2e-3, 5e-4, 1e-2, 1e-4] {
        let (ok, c) = counted(|| step(t, dt, &mut out));
        assert!(ok, "a step of {dt} failed: {:?}", raw::take_log());
        assert_eq!(c, NONE, "the first step of {dt} touched the heap");
        t += dt;
    }
    assert!(out.iter().all(|v| v.is_finite()), "outputs {out:?}");
    // The counter works behind the C ABI: a refused call formats and logs a message.
    let (s, c) = counted(|| raw::do_step(api, h, -1.0, 1e-3, false, false).0);
    assert_eq!(s, 3);
    assert_ne!(
        c.allocs, 0,
        "a refused fmi3DoStep allocates its message: the counter is blind"
    );
    raw::free_instance(api, h);
    raw::take_log();
}

/// The test `fmi3_me_loop_allocates_nothing`: a Model Exchange instance initialized at 0, its
/// event iteration, then 2000 explicit-Euler steps of 1 ms of `fmi3SetTime`,
/// `fmi3SetContinuousStates`, `fmi3GetContinuousStateDerivatives`,
/// `fmi3CompletedIntegratorStep` and `fmi3GetFloat64` of the outputs, with the time events
/// the FMU announces handled in place (`fmi3EnterEventMode`, `fmi3UpdateDiscreteStates`,
/// `fmi3EnterContinuousTimeMode`): none of it touches the heap.
pub fn assert_me_loop_allocates_nothing(api: &Fmi3Api, me: &Fmi3MeApi, info: &ModelInfo) {
    let n = info.number_of_states();
    let (outputs, _) = reals(info, Causality::Output);
    let mut out = vec![0.0; outputs.len()];
    let (mut x, mut dx) = (vec![0.0; n], vec![0.0; n]);
    let h = instantiate(api, info, true);
    init(api, h);
    let mut next: Option<f64> = None;
    let mut events = 0usize;
    let iterate = |next: &mut Option<f64>| -> bool {
        for _ in 0..100 {
            let (s, o) = raw::update_discrete_states(api, h, false);
            if s != 0 {
                return false;
            }
            *next = o.next_event_time_defined.then_some(o.next_event_time);
            if !o.discrete_states_need_update {
                return raw::enter_continuous_time_mode(me, h) == 0;
            }
        }
        false
    };
    let (ok, c) = counted(|| iterate(&mut next));
    assert!(
        ok,
        "the event iteration at the start failed: {:?}",
        raw::take_log()
    );
    assert_eq!(c, NONE, "the initial event iteration touched the heap");
    assert_eq!(raw::get_vec(me, h, 2, Some(&mut x), n), 0);
    let dt = 1e-3;
    let (ok, c) = counted(|| {
        let mut t = 0.0;
        for _ in 0..2000 {
            if raw::get_vec(me, h, 0, Some(&mut dx), n) != 0 {
                return false;
            }
            for (xi, di) in x.iter_mut().zip(&dx) {
                *xi += dt * di;
            }
            t += dt;
            if raw::set_time(me, h, t) != 0 || raw::set_continuous_states(me, h, Some(&x), n) != 0 {
                return false;
            }
            let (s, enter, term) = raw::completed_integrator_step(me, h, true, false);
            if s != 0 || term {
                return false;
            }
            let m = outputs.len();
            if raw::get(api.get_float64, h, Some(&outputs), m, Some(&mut out), m) != 0 {
                return false;
            }
            if enter || next.is_some_and(|te| t >= te - 1e-9 * te.abs().max(1.0)) {
                events += 1;
                if raw::simple(api, h, Simple::EnterEventMode) != 0 || !iterate(&mut next) {
                    return false;
                }
                if raw::get_vec(me, h, 2, Some(&mut x), n) != 0 {
                    return false;
                }
            }
        }
        true
    });
    assert!(ok, "the ME loop failed: {:?}", raw::take_log());
    assert_eq!(
        c, NONE,
        "the ME loop (SetTime, SetContinuousStates, GetContinuousStateDerivatives, \
         CompletedIntegratorStep, GetFloat64, {events} event iterations) touched the heap"
    );
    assert!(
        x.iter().chain(&out).all(|v| v.is_finite()),
        "states {x:?}, outputs {out:?}"
    );
    raw::free_instance(api, h);
    raw::take_log();
}
