//! The per-FMU test scaffolding, written once: what every FMU crate's
//! `tests/call_sequences.rs` and `tests/zero_alloc.rs` and every cargo-fuzz target
//! (`fuzz/fuzz_targets/<target>.rs`) run, with the FMU found in the registry
//! (`fmu_registry::FMUS`) by its cdylib crate.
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
//! A new FMU's two test files can be one line each:
//! `fmi2_conformance::call_sequence_tests!(motor_fmu);` and
//! `fmi2_conformance::zero_alloc_tests!(motor_fmu);` (docs/design/adding-an-fmu.md).

use std::path::PathBuf;

use model_description::{Causality, ModelInfo, VarType};

use crate::alloc_count::{self, Counts, NONE, counted};
use crate::harness::{self, Sequence};
use crate::{Failure, Fmi2Api, Options, run_bytes};

/// The registry entry of the FMU whose cdylib crate is `crate_name` (`plant_fmu`: the
/// package `plant-fmu`); panics if none is registered.
pub fn fmu_by_crate(crate_name: &str) -> &'static fmu_registry::Fmu {
    fmu_registry::FMUS
        .iter()
        .find(|f| f.crate_name() == crate_name)
        .unwrap_or_else(|| {
            panic!("no FMU of crate `{crate_name}` in fmu_registry::FMUS (fmu-registry/src/lib.rs)")
        })
}

/// The committed seed corpus of the fuzz target of `fmu`: `fuzz/corpus/<fuzz_target>/`.
pub fn seed_dir(fmu: &fmu_registry::Fmu) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(fmu.fuzz_target)
}

/// One FMU under test: its C entry points, its registry entry and the oracle's options.
#[derive(Debug, Clone)]
pub struct Target {
    pub api: Fmi2Api,
    pub fmu: &'static fmu_registry::Fmu,
    pub options: Options,
}

impl Target {
    /// `api` (built by [`crate::api!`] from the crate `crate_name`) with that crate's
    /// registry entry.
    pub fn new(api: Fmi2Api, crate_name: &str, options: Options) -> Target {
        Target {
            api,
            fmu: fmu_by_crate(crate_name),
            options,
        }
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.fmu.info
    }

    /// The input decoded and run against the oracle, as the fuzz target does.
    pub fn run_bytes(&self, data: &[u8]) -> Result<(), Box<Failure>> {
        run_bytes(&self.api, self.info(), data, &self.options)
    }

    /// The generic sequences followed by the FMU's `specific` ones.
    pub fn all_sequences(&self, specific: Vec<Sequence>) -> Vec<Sequence> {
        harness::with_generic(self.info(), specific)
    }

    /// The test `regression_sequences`.
    pub fn check_regressions(&self, specific: Vec<Sequence>) {
        harness::check_regressions(
            &self.api,
            self.info(),
            &self.options,
            &self.all_sequences(specific),
        );
    }

    /// The test `fuzz_seeds_are_current` (`UPDATE_FUZZ_SEEDS=1` rewrites the seeds).
    pub fn check_fuzz_seeds(&self, specific: Vec<Sequence>) {
        harness::check_fuzz_seeds(
            &seed_dir(self.fmu),
            &self.all_sequences(specific),
            self.fmu.package,
        );
    }

    /// The test `replay` (`FMI2_REPLAY=<file>`).
    pub fn replay(&self) {
        harness::replay(&self.api, self.info(), &self.options, &seed_dir(self.fmu));
    }

    /// The test `coverage`.
    pub fn check_coverage(&self) {
        harness::check_coverage(&self.api, self.info(), &self.options);
    }
}

/// The body of a cargo-fuzz target ([`fuzz_calls!`](crate::fuzz_calls)): `data` decoded and
/// run against the oracle on the FMU of the crate `crate_name`; any mismatch panics (a crash
/// for libFuzzer, the input saved under `fuzz/artifacts/<target>/`).
pub fn fuzz_one(api: &Fmi2Api, crate_name: &str, options: &Options, data: &[u8]) {
    if let Err(f) = run_bytes(api, fmu_by_crate(crate_name).info, data, options) {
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

/// The test `generic_loop_allocates_nothing`: a fresh instance (logging off) initialized at
/// t = 0, then a master-like loop at h = 1 ms of `fmi2SetReal` of every Real input (its start
/// value), `fmi2GetReal` of every Real output and `fmi2DoStep`: the first step, then 2000
/// steps, then the first step at each of four other step sizes must allocate and free
/// nothing; the outputs stay finite; a rejected call does allocate (the counter works behind
/// the C ABI).
pub fn assert_generic_loop_allocates_nothing(api: Fmi2Api, crate_name: &str) {
    const H: f64 = 1e-3;
    const STEPS: usize = 2000;
    let info = fmu_by_crate(crate_name).info;
    let (inputs, values) = reals(info, Causality::Input);
    let (outputs, _) = reals(info, Causality::Output);
    let mut out = vec![0.0; outputs.len()];
    let fmu = alloc_count::Fmu::instantiate(api, info.guid, c"zero_alloc_generic");
    fmu.initialize(0.0);
    let ok = fmi2_export::ffi::fmi2OK;
    let mut step = |t: f64, h: f64| -> Option<&'static str> {
        if !inputs.is_empty() && fmu.set_real(&inputs, &values) != ok {
            return Some("fmi2SetReal");
        }
        if !outputs.is_empty() && fmu.get_real(&outputs, &mut out) != ok {
            return Some("fmi2GetReal");
        }
        (fmu.do_step(t, h) != ok).then_some("fmi2DoStep")
    };
    let check = |what: &str, (failure, counts): (Option<&str>, Counts)| {
        assert_eq!(
            failure, None,
            "{}: {what}: a call failed",
            info.model_identifier
        );
        assert_eq!(
            counts, NONE,
            "{}: {what} touched the heap",
            info.model_identifier
        );
    };
    check("the first step", counted(|| step(0.0, H)));
    let result = counted(|| (1..=STEPS).find_map(|k| step(k as f64 * H, H)));
    check(&format!("{STEPS} steps at h = {H}"), result);
    let mut t = (STEPS + 1) as f64 * H;
    for h in [5e-4, 2e-3, 1e-3, 7.5e-4] {
        check(
            &format!("the first step at h = {h}"),
            counted(|| step(t, h)),
        );
        t += h;
    }
    assert_eq!(fmu.get_real(&outputs, &mut out), ok);
    assert!(
        out.iter().all(|x| x.is_finite()),
        "{}: outputs {out:?}",
        info.model_identifier
    );
    assert_rejected_call_allocates(&fmu, info);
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
/// `fmi2_conformance::call_sequence_tests!(plant_fmu, sequences = plant_sequences());` with
/// the cdylib crate (its registry entry gives the variable table and the fuzz target), and
/// optionally `options = <expr>` (default [`Options::default`], strict) and
/// `sequences = <expr>` (a `Vec<Sequence>`: the FMU's own regression sequences, also seeds
/// of its fuzz target). The crate needs `proptest` as a dev-dependency.
///
/// Defines the tests `random_call_sequences`, `regression_sequences`,
/// `fuzz_seeds_are_current`, `replay` and `coverage`, and the function
/// `fmi2_target() -> fmi2_conformance::scaffold::Target`.
#[macro_export]
macro_rules! call_sequence_tests {
    ($krate:ident $(, options = $options:expr)? $(, sequences = $sequences:expr)? $(,)?) => {
        /// The FMU under test: its C entry points, registry entry and the oracle's options.
        fn fmi2_target() -> $crate::scaffold::Target {
            $crate::scaffold::Target::new(
                $crate::api!($krate),
                ::core::stringify!($krate),
                $crate::__or_default!(($($options)?) $crate::Options::default()),
            )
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
/// and `fn instantiate(name: &CStr) -> fmi2_conformance::alloc_count::Fmu` (the FMU of the
/// registry entry of the crate, logging off) for the file's own scenarios:
/// `fmi2_conformance::zero_alloc_tests!(plant_fmu);`.
#[macro_export]
macro_rules! zero_alloc_tests {
    ($krate:ident $(,)?) => {
        #[global_allocator]
        static GLOBAL: $crate::alloc_count::Counting = $crate::alloc_count::Counting;

        /// A fresh instance of the FMU under test (logging off).
        #[allow(dead_code)]
        fn instantiate(name: &::core::ffi::CStr) -> $crate::alloc_count::Fmu {
            $crate::alloc_count::Fmu::instantiate(
                $crate::api!($krate),
                $crate::scaffold::fmu_by_crate(::core::stringify!($krate))
                    .info
                    .guid,
                name,
            )
        }

        #[test]
        fn the_counter_counts() {
            $crate::alloc_count::assert_counter_counts();
        }

        #[test]
        fn generic_loop_allocates_nothing() {
            $crate::scaffold::assert_generic_loop_allocates_nothing(
                $crate::api!($krate),
                ::core::stringify!($krate),
            );
        }
    };
}

/// The whole body of a cargo-fuzz target for the FMU of the cdylib crate `krate` (the only
/// FMU crate the target may link: they all export the same `fmi2*` symbols):
///
/// ```ignore
/// #![no_main]
/// fmi2_conformance::fuzz_calls!(plant_fmu);
/// ```
///
/// Optionally `fuzz_calls!(krate, options = <expr>)` (default [`Options::default`]: it must
/// match the options of the crate's `call_sequence_tests!`). The fuzz crate needs
/// `libfuzzer-sys`.
#[macro_export]
macro_rules! fuzz_calls {
    ($krate:ident $(, options = $options:expr)? $(,)?) => {
        ::libfuzzer_sys::fuzz_target!(|data: &[u8]| {
            $crate::scaffold::fuzz_one(
                &$crate::api!($krate),
                ::core::stringify!($krate),
                &$crate::__or_default!(($($options)?) $crate::Options::default()),
                data,
            );
        });
    };
}
