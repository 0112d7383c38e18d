//! The per-FMU test scaffolding, written once: what every FMU crate's
//! `tests/call_sequences.rs` and `tests/zero_alloc.rs` and every cargo-fuzz target
//! (`fuzz/fuzz_targets/<target>.rs`) run. The caller names everything that is the model's: its
//! cdylib crate (whose in-process shims [`crate::api!`] calls), its variable table
//! (`info = &<ModelInfo>`), its fuzz target's name and its numerics rules; this crate knows no
//! model and no registry.
//!
//! - [`call_sequence_tests!`](crate::call_sequence_tests): the proptest test
//!   `random_call_sequences` (random byte strings decoded by [`crate::decode`], `PROPTEST_CASES`
//!   sets the number of cases), `regression_sequences` (the generic sequences of
//!   [`crate::sequences::generic`] then the FMU's own), `fuzz_seeds_are_current` (the committed
//!   seed corpus `fuzz/corpus/<fuzz_target>/` is exactly those sequences; `UPDATE_FUZZ_SEEDS=1`
//!   rewrites it), `replay` (the seeds, and `FMI2_REPLAY=<file>`: `cargo xtask fuzz --replay`)
//!   and `coverage` (`cargo xtask fuzz --coverage`).
//! - [`zero_alloc_tests!`](crate::zero_alloc_tests): the counting `#[global_allocator]`, the
//!   test `the_counter_counts`, the generic test `generic_loop_allocates_nothing` (every Real
//!   input set, every Real output read, `fmi2DoStep`, in a loop that must not touch the heap)
//!   and `fn instantiate(name)` for the FMU's own zero-allocation scenarios.
//! - [`fuzz_calls!`](crate::fuzz_calls): the body of a libFuzzer target.
//!
//! A new FMU's two test files can be one line each (docs/design/adding-an-fmu.md):
//! `fmi2_conformance::call_sequence_tests!(motor_fmu, info = &scara_motor::variables::MOTOR,
//! fuzz_target = "motor_calls");` and
//! `fmi2_conformance::zero_alloc_tests!(motor_fmu, info = &scara_motor::variables::MOTOR);`.

use std::path::PathBuf;

use model_description::{Causality, ModelInfo, VarType};

use crate::alloc_count::{self, NONE, counted};
use crate::harness::{self, Sequence};
use crate::{Failure, Fmi2Api, Options, run_bytes};

/// The committed seed corpus of the fuzz target `fuzz_target`: `fuzz/corpus/<fuzz_target>/`
/// of the workspace (the parent folder of this crate's).
pub fn seed_dir(fuzz_target: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(fuzz_target)
}

/// One FMU under test: its C entry points, its variable table, the package that runs its
/// tests, the seed corpus of its fuzz target and the oracle's options.
#[derive(Debug, Clone)]
pub struct Target {
    /// The FMU's C entry points ([`crate::api!`]).
    pub api: Fmi2Api,
    /// Its variable table (`modelDescription.xml`, the documented interface).
    pub info: &'static ModelInfo,
    /// The package whose `tests/call_sequences.rs` this is (`plant-fmu`), for the hint of the
    /// stale-seeds message.
    pub package: &'static str,
    /// The committed seed corpus of its fuzz target ([`seed_dir`] by default).
    pub seed_dir: PathBuf,
    /// The oracle's options (the FMU's numerics rules).
    pub options: Options,
}

impl Target {
    /// `api` (built by [`crate::api!`] from the FMU's cdylib crate) with its table `info`,
    /// the package `package` and the seeds of the fuzz target `fuzz_target`
    /// (`fuzz/corpus/<fuzz_target>/`).
    pub fn new(
        api: Fmi2Api,
        info: &'static ModelInfo,
        fuzz_target: &str,
        package: &'static str,
        options: Options,
    ) -> Target {
        Target {
            api,
            info,
            package,
            seed_dir: seed_dir(fuzz_target),
            options,
        }
    }

    /// The same target with its seed corpus in `dir` instead (a model without a cargo-fuzz
    /// target of the workspace, such as the shared toy model `fmi2-toy`).
    pub fn with_seed_dir(self, dir: impl Into<PathBuf>) -> Target {
        Target {
            seed_dir: dir.into(),
            ..self
        }
    }

    /// The FMU's variable table.
    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    /// The input decoded and run against the oracle, as the fuzz target does.
    pub fn run_bytes(&self, data: &[u8]) -> Result<(), Box<Failure>> {
        run_bytes(&self.api, self.info, data, &self.options)
    }

    /// The generic sequences followed by the FMU's `specific` ones.
    pub fn all_sequences(&self, specific: Vec<Sequence>) -> Vec<Sequence> {
        harness::with_generic(self.info, specific)
    }

    /// The test `regression_sequences`.
    pub fn check_regressions(&self, specific: Vec<Sequence>) {
        harness::check_regressions(
            &self.api,
            self.info,
            &self.options,
            &self.all_sequences(specific),
        );
    }

    /// The test `fuzz_seeds_are_current` (`UPDATE_FUZZ_SEEDS=1` rewrites the seeds).
    pub fn check_fuzz_seeds(&self, specific: Vec<Sequence>) {
        harness::check_fuzz_seeds(&self.seed_dir, &self.all_sequences(specific), self.package);
    }

    /// The test `replay` (`FMI2_REPLAY=<file>`).
    pub fn replay(&self) {
        harness::replay(&self.api, self.info, &self.options, &self.seed_dir);
    }

    /// The test `coverage`.
    pub fn check_coverage(&self) {
        harness::check_coverage(&self.api, self.info, &self.options);
    }
}

/// The body of a cargo-fuzz target ([`fuzz_calls!`](crate::fuzz_calls)): `data` decoded and
/// run against the oracle on the FMU of the table `info`; any mismatch panics (a crash for
/// libFuzzer, the input saved under `fuzz/artifacts/<target>/`).
pub fn fuzz_one(api: &Fmi2Api, info: &'static ModelInfo, options: &Options, data: &[u8]) {
    if let Err(f) = run_bytes(api, info, data, options) {
        panic!("{f}");
    }
}

/// The Real variables of `info` with causality `c` and their start values (0 without one).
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

/// A value reference that is no variable of `info` (999, or the next free one above it).
pub fn unknown_vr(info: &ModelInfo) -> u32 {
    (999..)
        .find(|vr| info.variables.iter().all(|v| v.value_reference != *vr))
        .expect("a free value reference")
}

/// Not vacuous: the counter sees the FMU's own allocations behind the C ABI (a rejected call
/// formats its error message). This puts the instance into the Error state.
pub fn assert_rejected_call_allocates(fmu: &alloc_count::Fmu, info: &ModelInfo) {
    let (status, counts) = counted(|| fmu.set_real(&[unknown_vr(info)], &[0.0]));
    assert_ne!(status, fmi2_export::ffi::fmi2OK);
    assert!(counts.allocs > 0, "{counts:?}");
}

/// The first call of a master's step that did not return fmi2OK: (point `k`, function,
/// status); `None` if all did.
pub type StepFailure = Option<(usize, &'static str, fmi2_export::ffi::fmi2Status)>;

/// The zero-allocation loop of a master, the first half: `step(k, t, h)` (one communication
/// point: set the inputs, read the outputs, `fmi2DoStep(t, h)`) at the first point `k = 0`,
/// counted on its own (nothing after initialization is excluded), then at the points
/// `k = 1..=steps` (`t = k h`) in one counted run: each must succeed and allocate and free
/// nothing. `what` names the FMU in the messages.
pub fn assert_loop_allocates_nothing(
    what: &str,
    h: f64,
    steps: usize,
    mut step: impl FnMut(usize, f64, f64) -> StepFailure,
) {
    let (failure, counts) = counted(|| step(0, 0.0, h));
    assert_eq!(failure, None, "{what}: the first step failed");
    assert_eq!(
        counts, NONE,
        "{what}: the first step at h = {h} touched the heap"
    );
    let (failure, counts) = counted(|| (1..=steps).find_map(|k| step(k, k as f64 * h, h)));
    assert_eq!(failure, None, "{what}: a call failed");
    assert_eq!(
        counts, NONE,
        "{what}: {steps} steps of SetReal/GetReal/DoStep at h = {h} touched the heap"
    );
}

/// The second half: from `t`, one step at each of the step sizes `hs` in turn (each the
/// first step at a size the loop has not used, or has evicted), each counted on its own:
/// each must succeed and allocate nothing. `step` gets the points `k = first, first + 1, …`.
/// Returns the time after the last step.
pub fn assert_new_step_sizes_allocate_nothing(
    what: &str,
    first: usize,
    mut t: f64,
    hs: &[f64],
    mut step: impl FnMut(usize, f64, f64) -> StepFailure,
) -> f64 {
    for (i, &h) in hs.iter().enumerate() {
        let (failure, counts) = counted(|| step(first + i, t, h));
        assert_eq!(failure, None, "{what}: a call failed at h = {h}");
        assert_eq!(
            counts, NONE,
            "{what}: the first step at h = {h} touched the heap"
        );
        t += h;
    }
    t
}

/// The test `generic_loop_allocates_nothing`: a fresh instance (logging off) initialized at
/// t = 0, then a master-like loop at h = 1 ms of `fmi2SetReal` of every Real input (its start
/// value), `fmi2GetReal` of every Real output and `fmi2DoStep`: the first step, then 2000
/// steps, then the first step at each of four other step sizes must allocate and free
/// nothing ([`assert_loop_allocates_nothing`], [`assert_new_step_sizes_allocate_nothing`]);
/// the outputs stay finite; a rejected call does allocate (the counter works behind the C
/// ABI).
pub fn assert_generic_loop_allocates_nothing(api: Fmi2Api, info: &ModelInfo) {
    const H: f64 = 1e-3;
    const STEPS: usize = 2000;
    let (inputs, values) = reals(info, Causality::Input);
    let (outputs, _) = reals(info, Causality::Output);
    let mut out = vec![0.0; outputs.len()];
    let fmu = alloc_count::Fmu::instantiate(api, info.guid, c"zero_alloc_generic");
    fmu.initialize(0.0);
    let ok = fmi2_export::ffi::fmi2OK;
    let mut step = |k: usize, t: f64, h: f64| -> StepFailure {
        if !inputs.is_empty() {
            let s = fmu.set_real(&inputs, &values);
            if s != ok {
                return Some((k, "fmi2SetReal", s));
            }
        }
        if !outputs.is_empty() {
            let s = fmu.get_real(&outputs, &mut out);
            if s != ok {
                return Some((k, "fmi2GetReal", s));
            }
        }
        let s = fmu.do_step(t, h);
        (s != ok).then_some((k, "fmi2DoStep", s))
    };
    let what = info.model_identifier;
    assert_loop_allocates_nothing(what, H, STEPS, &mut step);
    let t = (STEPS + 1) as f64 * H;
    assert_new_step_sizes_allocate_nothing(what, 0, t, &[5e-4, 2e-3, 1e-3, 7.5e-4], &mut step);
    assert_eq!(fmu.get_real(&outputs, &mut out), ok);
    assert!(
        out.iter().all(|x| x.is_finite()),
        "{}: outputs {out:?}",
        info.model_identifier
    );
    assert_rejected_call_allocates(&fmu, info);
}

/// The Model Exchange loop of an ME master allocates nothing after initialization: the event
/// iteration at every time event (`fmi2EnterEventMode`, `fmi2NewDiscreteStates` until no new
/// discrete states are needed, `fmi2EnterContinuousTimeMode`) and between events, with every
/// continuous Real input set and every Real output read, explicit Euler steps of 1 ms (not
/// past the next time event) through `fmi2GetDerivatives`, `fmi2SetTime`,
/// `fmi2SetContinuousStates` and `fmi2CompletedIntegratorStep`, 2000 of them; the states stay
/// finite and the outputs are finite at the end.
pub fn assert_me_loop_allocates_nothing(api: Fmi2Api, me: crate::Fmi2MeApi, info: &ModelInfo) {
    const H: f64 = 1e-3;
    const STEPS: usize = 2000;
    let ok = fmi2_export::ffi::fmi2OK;
    let n = info.number_of_states();
    // Between events only continuous inputs may be set (§3.2.3).
    let (inputs, values): (Vec<u32>, Vec<f64>) = info
        .variables
        .iter()
        .filter(|v| {
            v.causality == Causality::Input
                && v.variability == model_description::Variability::Continuous
        })
        .filter_map(|v| match v.ty {
            VarType::Real { start, .. } => Some((v.value_reference, start.unwrap_or(0.0))),
            _ => None,
        })
        .unzip();
    let (outputs, _) = reals(info, Causality::Output);
    let mut out = vec![0.0; outputs.len()];
    let mut x = vec![0.0; n];
    let mut dx = vec![0.0; n];
    let mut event = fmi2_loader::fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let fmu = alloc_count::Fmu::instantiate_me(api, me, info.guid, c"zero_alloc_me");
    fmu.initialize(0.0);
    let mut events = 0usize;
    // The event iteration at the current time, then Continuous-Time Mode.
    let iterate = |event: &mut fmi2_loader::fmi2EventInfo, k: usize| -> StepFailure {
        for _ in 0..100 {
            let s = fmu.new_discrete_states(event);
            if s != ok {
                return Some((k, "fmi2NewDiscreteStates", s));
            }
            if event.newDiscreteStatesNeeded == 0 {
                break;
            }
        }
        let s = fmu.enter_continuous_time_mode();
        (s != ok).then_some((k, "fmi2EnterContinuousTimeMode", s))
    };
    let mut run = || -> StepFailure {
        let mut t = 0.0f64;
        if let Some(f) = iterate(&mut event, 0) {
            return Some(f);
        }
        let mut next = (event.nextEventTimeDefined != 0).then_some(event.nextEventTime);
        let s = fmu.get_continuous_states(&mut x);
        if s != ok {
            return Some((0, "fmi2GetContinuousStates", s));
        }
        for k in 1..=STEPS {
            if !inputs.is_empty() {
                let s = fmu.set_real(&inputs, &values);
                if s != ok {
                    return Some((k, "fmi2SetReal", s));
                }
            }
            if !outputs.is_empty() {
                let s = fmu.get_real(&outputs, &mut out);
                if s != ok {
                    return Some((k, "fmi2GetReal", s));
                }
            }
            let s = fmu.get_derivatives(&mut dx);
            if s != ok {
                return Some((k, "fmi2GetDerivatives", s));
            }
            // Explicit Euler up to the next time event at most.
            let end = next.map_or(t + H, |te| te.min(t + H));
            for (x, d) in x.iter_mut().zip(&dx) {
                *x += (end - t) * d;
            }
            t = end;
            let s = fmu.set_time(t);
            if s != ok {
                return Some((k, "fmi2SetTime", s));
            }
            let s = fmu.set_continuous_states(&x);
            if s != ok {
                return Some((k, "fmi2SetContinuousStates", s));
            }
            let (s, enter) = fmu.completed_integrator_step();
            if s != ok {
                return Some((k, "fmi2CompletedIntegratorStep", s));
            }
            if enter || next.is_some_and(|te| t >= te) {
                events += 1;
                let s = fmu.enter_event_mode();
                if s != ok {
                    return Some((k, "fmi2EnterEventMode", s));
                }
                if let Some(f) = iterate(&mut event, k) {
                    return Some(f);
                }
                next = (event.nextEventTimeDefined != 0).then_some(event.nextEventTime);
            }
        }
        None
    };
    let (failure, counts) = counted(&mut run);
    let what = info.model_identifier;
    assert_eq!(failure, None, "{what}: an ME call failed");
    assert_eq!(
        counts, NONE,
        "{what}: the ME loop (SetTime, SetContinuousStates, GetDerivatives, \
         CompletedIntegratorStep, {events} event iterations) touched the heap"
    );
    assert!(x.iter().all(|v| v.is_finite()), "{what}: states {x:?}");
    assert_eq!(fmu.get_real(&outputs, &mut out), ok);
    assert!(out.iter().all(|v| v.is_finite()), "{what}: outputs {out:?}");
}

/// `$e`, or `$default` when no `$e` is given (for the optional arguments of the macros).
#[doc(hidden)]
#[macro_export]
macro_rules! __or_default {
    (() $default:expr) => {
        $default
    };
    (($e:expr) $default:expr) => {
        $e
    };
}

/// An FMU crate's `tests/call_sequences.rs`: FMI 2.0 call-sequence fuzzing of the FMU through
/// its exported C functions, every answer checked by the oracle (see [`crate::scaffold`]).
///
/// ```ignore
/// fmi2_conformance::call_sequence_tests!(plant_fmu,
///     info = &scara_plant::variables::PLANT, fuzz_target = "plant_calls",
///     options = Options { rules: &rules::PlantRules, ..Options::default() },   // optional
///     sequences = plant_sequences(),                                           // optional
/// );
/// ```
///
/// With the cdylib crate whose in-process shims are called, its variable table
/// (`&'static ModelInfo`) and the name of its cargo-fuzz target (the seeds are
/// `fuzz/corpus/<fuzz_target>/`); `model_exchange = true` for an FMU whose table says
/// `model_exchange: true` (required then: its 10 ME shims, [`crate::me_api!`], go into
/// [`Options::model_exchange`], and the sequences run on ME instances too); optionally
/// `options = <expr>` (default
/// [`Options::default`], strict), `sequences = <expr>` (a `Vec<Sequence>`: the FMU's own
/// regression sequences, also seeds of its fuzz target) and `seed_dir = <expr>` (the seeds
/// elsewhere than `fuzz/corpus/<fuzz_target>/`, for a model without a workspace fuzz target),
/// in this order. The crate needs `proptest` as a dev-dependency.
///
/// Defines the tests `random_call_sequences`, `regression_sequences`,
/// `fuzz_seeds_are_current`, `replay` and `coverage`, and the function
/// `fmi2_target() -> fmi2_conformance::scaffold::Target`.
#[macro_export]
macro_rules! call_sequence_tests {
    (
        $krate:ident,
        info = $info:expr,
        fuzz_target = $fuzz_target:expr
        $(, model_exchange = $me:literal)?
        $(, options = $options:expr)?
        $(, sequences = $sequences:expr)?
        $(, seed_dir = $seed_dir:expr)?
        $(,)?
    ) => {
        /// The FMU under test: its C entry points (with `model_exchange = true` its Model
        /// Exchange ones too), its table, its seeds and the oracle's options.
        #[allow(dead_code)]
        fn fmi2_target() -> $crate::scaffold::Target {
            #[allow(unused_mut)]
            let mut options: $crate::Options =
                $crate::__or_default!(($($options)?) $crate::Options::default());
            $(
                const _: () = assert!($me, "write `model_exchange = true` or leave it out");
                options.model_exchange = ::core::option::Option::Some($crate::me_api!($krate));
            )?
            let target = $crate::scaffold::Target::new(
                $crate::api!($krate),
                $info,
                $fuzz_target,
                ::core::env!("CARGO_PKG_NAME"),
                options,
            );
            $( let target = target.with_seed_dir($seed_dir); )?
            target
        }

        /// The FMU's own regression sequences.
        fn fmi2_specific_sequences() -> ::std::vec::Vec<$crate::harness::Sequence> {
            $crate::__or_default!(($($sequences)?) ::std::vec::Vec::new())
        }

        ::proptest::proptest! {
            // 256 cases by default (PROPTEST_CASES overrides); failures are not persisted: the
            // regression sequences are the committed record.
            #![proptest_config(::proptest::test_runner::Config {
                failure_persistence: ::core::option::Option::None,
                ..::proptest::test_runner::Config::default()
            })]

            /// Random byte strings, decoded into call sequences as the fuzz target does.
            #[test]
            fn random_call_sequences(
                data in ::proptest::collection::vec(::proptest::prelude::any::<u8>(), 0..1024)
            ) {
                if let ::core::result::Result::Err(f) = fmi2_target().run_bytes(&data) {
                    ::proptest::prop_assert!(false, "{}", f);
                }
            }
        }

        /// The generic regression sequences, then the FMU's own: each passes the oracle and
        /// its expected answers appear in order.
        #[test]
        fn regression_sequences() {
            fmi2_target().check_regressions(fmi2_specific_sequences());
        }

        /// The committed seed corpus of the fuzz target is exactly the regression sequences
        /// (`UPDATE_FUZZ_SEEDS=1` rewrites it).
        #[test]
        fn fuzz_seeds_are_current() {
            fmi2_target().check_fuzz_seeds(fmi2_specific_sequences());
        }

        /// The committed seeds, decoded as the fuzz target decodes its input, pass the
        /// oracle; with `FMI2_REPLAY=<file>` also that fuzz artifact, its decoded calls and
        /// trace printed: `cargo xtask fuzz --replay fuzz/artifacts/<target>/<file>`.
        #[test]
        fn replay() {
            fmi2_target().replay();
        }

        /// Over 300 pseudo-random sequences every function is called and answers (other than
        /// with an error, where it can) and the oracle agrees; `cargo xtask fuzz --coverage`
        /// prints the histogram of the answers.
        #[test]
        fn coverage() {
            fmi2_target().check_coverage();
        }
    };
}

/// An FMU crate's `tests/zero_alloc.rs`: the counting `#[global_allocator]`
/// ([`crate::alloc_count::Counting`]), the tests `the_counter_counts` and
/// `generic_loop_allocates_nothing`
/// ([`assert_generic_loop_allocates_nothing`](crate::scaffold::assert_generic_loop_allocates_nothing)),
/// and `fn instantiate(name: &CStr) -> fmi2_conformance::alloc_count::Fmu` (a fresh instance
/// of the FMU, logging off) for the file's own scenarios:
/// `fmi2_conformance::zero_alloc_tests!(plant_fmu, info = &scara_plant::variables::PLANT);`
/// (the cdylib crate whose shims are called and the FMU's variable table). With
/// `, model_exchange = true` also the test `model_exchange_loop_allocates_nothing`
/// ([`assert_me_loop_allocates_nothing`](crate::scaffold::assert_me_loop_allocates_nothing)).
#[macro_export]
macro_rules! zero_alloc_tests {
    ($krate:ident, info = $info:expr, model_exchange = true $(,)?) => {
        $crate::zero_alloc_tests!($krate, info = $info);

        #[test]
        fn model_exchange_loop_allocates_nothing() {
            $crate::scaffold::assert_me_loop_allocates_nothing(
                $crate::api!($krate),
                $crate::me_api!($krate),
                fmi2_info(),
            );
        }
    };
    ($krate:ident, info = $info:expr $(,)?) => {
        #[global_allocator]
        static GLOBAL: $crate::alloc_count::Counting = $crate::alloc_count::Counting;

        /// The variable table of the FMU under test.
        #[allow(dead_code)]
        fn fmi2_info() -> &'static $crate::__ModelInfo {
            $info
        }

        /// A fresh instance of the FMU under test (logging off).
        #[allow(dead_code)]
        fn instantiate(name: &::core::ffi::CStr) -> $crate::alloc_count::Fmu {
            $crate::alloc_count::Fmu::instantiate($crate::api!($krate), fmi2_info().guid, name)
        }

        #[test]
        fn the_counter_counts() {
            $crate::alloc_count::assert_counter_counts();
        }

        #[test]
        fn generic_loop_allocates_nothing() {
            $crate::scaffold::assert_generic_loop_allocates_nothing(
                $crate::api!($krate),
                fmi2_info(),
            );
        }
    };
}

/// The whole body of a cargo-fuzz target for the FMU of the cdylib crate `krate` (the only
/// FMU crate the target may link: they all export the same `fmi2*` symbols) with the
/// variable table `info`:
///
/// ```ignore
/// #![no_main]
/// fmi2_conformance::fuzz_calls!(plant_fmu, info = &scara_plant::variables::PLANT);
/// ```
///
/// Optionally `fuzz_calls!(krate, info = <expr>, model_exchange = true, options = <expr>)`
/// (`model_exchange = true` for an ME FMU, as in its `call_sequence_tests!`; the options
/// default to [`Options::default`]: they must match those of the crate's
/// `call_sequence_tests!`), and last `fmi3 = <the FMU's FMI 3.0 cdylib crate>`: an input
/// whose first byte is [`crate::fmi3::FUZZ_TAG`] is then an FMI 3.0 call sequence (the rest
/// decoded by [`crate::fmi3::decode`] and run by [`crate::fmi3::run_bytes`] on that crate's
/// `fmi3*` shims, with its Model Exchange functions if `model_exchange = true`), every
/// other input the FMI 2.0 one as before: one target, one time budget, both versions.
/// The fuzz crate needs `libfuzzer-sys`.
#[macro_export]
macro_rules! fuzz_calls {
    ($krate:ident, info = $info:expr, model_exchange = true $(, options = $options:expr)? $(, fmi3 = $k3:ident)? $(,)?) => {
        ::libfuzzer_sys::fuzz_target!(|data: &[u8]| {
            $(
                if let ::core::option::Option::Some(rest) = $crate::fmi3::fuzz_split(data) {
                    let options = $crate::fmi3::Options {
                        model_exchange: ::core::option::Option::Some($crate::fmi3_me_api!($k3)),
                    };
                    $crate::fmi3::fuzz_one(&$crate::fmi3_api!($k3), $info, &options, rest);
                    return;
                }
            )?
            let options = $crate::Options {
                model_exchange: ::core::option::Option::Some($crate::me_api!($krate)),
                ..$crate::__or_default!(($($options)?) $crate::Options::default())
            };
            $crate::scaffold::fuzz_one(&$crate::api!($krate), $info, &options, data);
        });
    };
    ($krate:ident, info = $info:expr $(, options = $options:expr)? $(, fmi3 = $k3:ident)? $(,)?) => {
        ::libfuzzer_sys::fuzz_target!(|data: &[u8]| {
            $(
                if let ::core::option::Option::Some(rest) = $crate::fmi3::fuzz_split(data) {
                    let options = $crate::fmi3::Options::default();
                    $crate::fmi3::fuzz_one(&$crate::fmi3_api!($k3), $info, &options, rest);
                    return;
                }
            )?
            $crate::scaffold::fuzz_one(
                &$crate::api!($krate),
                $info,
                &$crate::__or_default!(($($options)?) $crate::Options::default()),
                data,
            );
        });
    };
}
