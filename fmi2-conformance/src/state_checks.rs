//! The generic part of an FMU crate's `tests/state_checks.rs`: a serialized FMU state is
//! checked as `fmi2SetReal`/`fmi2SetInteger` check a value. Instantiated per FMU by
//! [`state_check_tests!`](crate::state_check_tests); the FMU's file keeps what is its own (the
//! values it sets, its own part of the payload, its scenarios).
//!
//! Everything goes through the crate's exported C functions ([`Direct`]). The tampered
//! payloads are built from the documented layout (`docs/design/fmi2-export.md` §9: the
//! simulation fields, then every variable `fmi2Set*` can write, inputs and non-calculated
//! parameters, in table order, then the model's own part), not from the code under test;
//! only the framing (header and checksum) is re-done with `fmi2_export::fmu_state::frame`,
//! itself checked to reproduce the FMU's own bytes.

use fmi2_export::CoSimModel;
use fmi2_export::ffi::{fmi2Error, fmi2OK};
use fmi2_export::fmu_state::{frame, variable_offset};
use model_description::{Causality, Initial, ModelInfo, Variability, Variable};

use crate::direct::{Direct, SIM, last_message, payload, payload_but_lifecycle};

/// A value for one variable, as the payload stores it and as Set takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A Real (8 bytes, little-endian IEEE 754).
    Real(f64),
    /// An Integer or Enumeration (4 bytes, little-endian).
    Integer(i32),
}

impl Value {
    /// The value's bytes in the payload.
    pub fn bytes(self) -> Vec<u8> {
        match self {
            Value::Real(x) => x.to_le_bytes().to_vec(),
            Value::Integer(i) => i.to_le_bytes().to_vec(),
        }
    }

    /// The value as the refusal messages print it (`{:?}` for a Real, `{}` for an Integer).
    pub fn shown(self) -> String {
        match self {
            Value::Real(x) => format!("{x:?}"),
            Value::Integer(i) => format!("{i}"),
        }
    }

    fn finite(self) -> bool {
        match self {
            Value::Real(x) => x.is_finite(),
            Value::Integer(_) => true,
        }
    }
}

/// The rule a refusal message states after "rejected: ".
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Rule {
    /// Exactly this text (the message ends with it).
    Is(String),
    /// This text, then more (a variable's description, say).
    StartsWith(String),
}

impl Rule {
    fn check(&self, message: &str, head: &str) {
        match self {
            Rule::Is(why) => assert_eq!(message, format!("{head}{why}")),
            Rule::StartsWith(why) => {
                let prefix = format!("{head}{why}");
                assert!(message.starts_with(&prefix), "{message:?} vs {prefix:?}");
            }
        }
    }
}

/// A value that Set refuses for the variable `name`, and the rule it is refused by.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    /// The variable.
    pub name: &'static str,
    /// A value Set refuses.
    pub value: Value,
    /// The rule, as the Set functions state it after "rejected: ".
    pub rule: Rule,
}

/// A [`Refusal`] of `value` for `name`, by exactly the rule `why`.
pub fn refused(name: &'static str, value: Value, why: &str) -> Refusal {
    Refusal {
        name,
        value,
        rule: Rule::Is(why.into()),
    }
}

/// A [`Refusal`] of `value` for `name`, by a rule that starts with `why`.
pub fn refused_starting(name: &'static str, value: Value, why: &str) -> Refusal {
    Refusal {
        name,
        value,
        rule: Rule::StartsWith(why.into()),
    }
}

/// The part of a refusal message from "rejected:" on: the rule and its bound.
pub fn rule(message: &str) -> &str {
    let i = message
        .find("rejected: ")
        .unwrap_or_else(|| panic!("no rule in {message:?}"));
    &message[i..]
}

/// The variable `name` of `info`.
pub fn variable<'a>(info: &'a ModelInfo, name: &str) -> &'a Variable {
    info.variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{}: no variable {name}", info.model_identifier))
}

/// The offset in the payload of the stored variable `name` of `M`.
pub fn offset<M: CoSimModel>(name: &str) -> usize {
    variable_offset::<M>(name)
        .unwrap_or_else(|| panic!("{}: {name} is not stored", M::INFO.model_identifier))
}

/// `bytes` (a serialized state of `M`) with `x` written at offset `at` of the payload,
/// re-framed.
pub fn with_bytes<M: CoSimModel>(bytes: &[u8], at: usize, x: &[u8]) -> Vec<u8> {
    let mut p = payload(bytes);
    p[at..at + x.len()].copy_from_slice(x);
    frame::<M>(&p)
}

/// Whether `fmi2Set*` can write the variable `v` in some state (FMI 2.0.4 §4.2, the table
/// of the Set functions): an input; a parameter; any other non-constant variable with
/// `initial = "exact"` or `"approx"` (before initialization); never a calculated parameter or
/// the independent variable. These are the variables an FMU state carries.
pub fn settable_somewhere(v: &Variable) -> bool {
    match v.causality {
        Causality::Input => true,
        Causality::CalculatedParameter | Causality::Independent => false,
        _ if v.variability == Variability::Constant => false,
        Causality::Parameter => true,
        _ => matches!(v.initial, Some(Initial::Exact | Initial::Approx)),
    }
}

/// The test `the_variables_follow_the_simulation_fields`: by the documented layout, the
/// first variable of the table `fmi2Set*` can write ([`settable_somewhere`]) is stored right
/// after the simulation fields, and no variable it cannot write (a calculated output, a
/// calculated local, a calculated parameter) is stored.
pub fn assert_variables_follow_the_simulation_fields<M: CoSimModel>() {
    let info = M::INFO;
    let first = info
        .variables
        .iter()
        .find(|v| settable_somewhere(v))
        .expect("a settable variable");
    assert_eq!(
        variable_offset::<M>(first.name),
        Some(SIM),
        "{}: {} is the first settable variable",
        info.model_identifier,
        first.name
    );
    for v in info.variables.iter().filter(|v| !settable_somewhere(v)) {
        assert_eq!(
            variable_offset::<M>(v.name),
            None,
            "{}: {} is not settable",
            info.model_identifier,
            v.name
        );
    }
}

/// The test `untampered_state_round_trips_bit_identically`: the state of an instance after
/// `running` re-framed is the FMU's own bytes (so a re-framed payload is well-formed exactly
/// when the FMU's would be), and restores in a new instance (`fmu`), which re-serializes it
/// bit-identically. Returns the bytes.
pub fn assert_round_trip<M: CoSimModel>(
    fmu: impl Fn() -> Direct<'static>,
    running: impl Fn(&Direct<'_>),
) -> Vec<u8> {
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    assert_eq!(frame::<M>(&payload(&bytes)), bytes);
    let b = fmu();
    assert_eq!(b.restore(&bytes), (fmi2OK, true), "{}", last_message());
    assert_eq!(
        b.serialize(),
        bytes,
        "restored state re-serializes bit-identically"
    );
    bytes
}

/// The test `a_state_with_a_value_set_refuses_is_refused_by_the_same_rule`: for each
/// refusal, the state of an instance after `running` with the value written at the
/// variable's documented offset is refused by `fmi2DeSerializeFMUstate` (on an instance
/// after `running`) with `fmi2Error` and the message "invalid serialized FMU state: `name` =
/// `value` (vr …) rejected: `rule`" (a non-finite number is refused earlier, as unreadable:
/// the message names the variable), nothing is stored; and the Set function refuses the
/// same value, on a new instance, by the same rule.
pub fn assert_refused_by_the_same_rule<M: CoSimModel>(
    fmu: impl Fn() -> Direct<'static>,
    running: impl Fn(&Direct<'_>),
    refusals: &[Refusal],
) {
    assert!(!refusals.is_empty(), "no refusals");
    let a = fmu();
    running(&a);
    let bytes = a.serialize();
    for Refusal {
        name,
        value,
        rule: why,
    } in refusals
    {
        let (name, value) = (*name, *value);
        let r = variable(M::INFO, name).value_reference;
        let shown = value.shown();
        // The restore path, on an instance after `running`.
        let b = fmu();
        running(&b);
        let before = b.serialize();
        let tampered = with_bytes::<M>(&bytes, offset::<M>(name), &value.bytes());
        let (status, written) = b.restore(&tampered);
        let restore_msg = last_message();
        assert_eq!(status, fmi2Error, "{name} = {shown}: {restore_msg}");
        assert!(!written, "{name} = {shown}: a rejected state was written");
        if value.finite() {
            why.check(
                &restore_msg,
                &format!(
                    "fmi2DeSerializeFMUstate: invalid serialized FMU state: {name} = {shown} \
                     (vr {r}) rejected: "
                ),
            );
        } else {
            // Non-finite numbers are refused earlier, as unreadable ("… is not finite").
            assert!(restore_msg.contains(name), "{restore_msg}");
        }
        // Nothing was stored: the instance's state is unchanged but for its lifecycle state
        // (the first payload byte), now Error as after any fmi2Error.
        assert_eq!(
            payload_but_lifecycle(&b.serialize()),
            payload_but_lifecycle(&before)
        );

        // The Set path refuses the same value by the same rule.
        let c = fmu();
        let (status, func) = match value {
            Value::Real(x) => (c.set_real(&[r], &[x]), "fmi2SetReal"),
            Value::Integer(i) => (c.set_integer(&[r], &[i]), "fmi2SetInteger"),
        };
        let set_msg = last_message();
        assert_eq!(status, fmi2Error, "{set_msg}");
        why.check(
            &set_msg,
            &format!("{func}: '{name}' (vr {r}) = {shown} rejected: "),
        );
        if value.finite() {
            assert_eq!(rule(&restore_msg), rule(&set_msg));
        }
    }
}

/// The lifecycle byte of the payload in Event Mode and Continuous-Time Mode
/// (`fmi2_export::state::State` discriminants, design §9).
const EVENT_MODE: u8 = 8;
const CONTINUOUS_TIME_MODE: u8 = 9;

/// The FMU state covers Model Exchange: an ME instance's state is got, set, serialized and
/// restored bit-identically in Event Mode (after initialization) and in Continuous-Time
/// Mode (after a SetTime, SetContinuousStates and CompletedIntegratorStep), with its
/// interface (payload byte 0: `fmi2ModelExchange` = 0) and lifecycle state; a restored
/// instance continues with the same states and bit-identical derivatives, and keeps the time
/// of the last completed step (SetTime before it is refused); `fmi2SetFMUstate` of a state
/// taken in Continuous-Time Mode brings the instance back there. A serialized ME state is
/// refused by a Co-Simulation instance, and a CS state by an ME instance, with the documented
/// message.
pub fn assert_model_exchange_states<M: CoSimModel>(
    cs: impl Fn() -> Direct<'static>,
    me: impl Fn() -> Direct<'static>,
) {
    let n = M::INFO.number_of_states();
    let a = me();
    a.enter_initialization();
    a.exit_initialization();
    let em = a.serialize();
    assert_eq!(payload(&em)[0], 0, "the interface byte of an ME state");
    assert_eq!(payload(&em)[1], EVENT_MODE, "after ExitInitializationMode");
    let b = me();
    assert_eq!(b.restore(&em), (fmi2OK, true), "{}", last_message());
    assert_eq!(
        b.serialize(),
        em,
        "an Event Mode state re-serializes bit-identically"
    );
    // Restored in Event Mode: the event iteration goes on there.
    let info = b.new_discrete_states();
    assert!(info.newDiscreteStatesNeeded == 0 || info.newDiscreteStatesNeeded == 1);

    // Into Continuous-Time Mode, one explicit Euler step of 1 ms.
    a.new_discrete_states();
    a.enter_continuous_time_mode();
    let x0 = a.continuous_states(n);
    let dx0 = a.derivatives(n);
    let h = 1e-3;
    assert_eq!(a.set_time(h), fmi2OK, "{}", last_message());
    let x1: Vec<f64> = x0.iter().zip(&dx0).map(|(x, d)| x + h * d).collect();
    assert_eq!(a.set_continuous_states(&x1), fmi2OK, "{}", last_message());
    a.completed_integrator_step();
    let ct = a.serialize();
    assert_eq!(payload(&ct)[0], 0);
    assert_eq!(
        payload(&ct)[1],
        CONTINUOUS_TIME_MODE,
        "after EnterContinuousTimeMode"
    );
    let c = me();
    assert_eq!(c.restore(&ct), (fmi2OK, true), "{}", last_message());
    assert_eq!(
        c.serialize(),
        ct,
        "a Continuous-Time Mode state re-serializes bit-identically"
    );
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    assert_eq!(
        bits(c.continuous_states(n)),
        bits(x1.clone()),
        "the restored states"
    );
    assert_eq!(
        bits(c.derivatives(n)),
        bits(a.derivatives(n)),
        "the restored derivatives"
    );
    // The restored time floor: SetTime before the completed step is refused, after it works
    // and both instances go on identically.
    assert_eq!(
        c.set_time(h / 2.0),
        fmi2Error,
        "SetTime before the last completed step"
    );
    assert!(last_message().contains("must not go back"));
    let d = me();
    assert_eq!(d.restore(&ct), (fmi2OK, true), "{}", last_message());
    for inst in [&a, &d] {
        assert_eq!(inst.set_time(2.0 * h), fmi2OK, "{}", last_message());
        assert_eq!(
            inst.set_continuous_states(&x1),
            fmi2OK,
            "{}",
            last_message()
        );
    }
    assert_eq!(
        bits(d.derivatives(n)),
        bits(a.derivatives(n)),
        "continued after restore"
    );

    // In memory: fmi2GetFMUstate in Continuous-Time Mode, move on, fmi2SetFMUstate back.
    let saved = a.get_fmu_state();
    a.completed_integrator_step();
    a.enter_event_mode();
    assert_eq!(a.set_fmu_state(saved), fmi2OK, "{}", last_message());
    // Back in Continuous-Time Mode at t = 2 h with the states x1.
    assert_eq!(a.set_continuous_states(&x1), fmi2OK, "{}", last_message());
    assert_eq!(bits(a.continuous_states(n)), bits(x1));
    a.free_fmu_state(saved);

    // The other interface refuses the state.
    let detail =
        |from: &str, to: &str| format!("it was taken from a {from} instance, this one is {to}");
    for bytes in [&em, &ct] {
        let co = cs();
        co.assert_refuses_state(bytes, "an ME state into a CS instance");
    }
    let co = cs();
    co.enter_initialization();
    co.exit_initialization();
    let cs_bytes = co.serialize();
    let m = me();
    m.assert_refuses_state(&cs_bytes, "a CS state into an ME instance");
    let co = cs();
    let (status, _) = co.restore(&ct);
    assert_eq!(status, fmi2Error);
    let message = last_message();
    assert!(
        message.contains(&detail("Model Exchange", "Co-Simulation")),
        "{message}"
    );
    let (status, _) = m.restore(&cs_bytes);
    assert_eq!(status, fmi2Error);
    let message = last_message();
    assert!(
        message.contains(&detail("Co-Simulation", "Model Exchange")),
        "{message}"
    );
}

/// An FMU crate's `tests/state_checks.rs`, the generic part (see [`crate::state_checks`]):
///
/// ```ignore
/// fmi2_conformance::state_check_tests!(plant_fmu,
///     model = scara_plant::model::ScaraPlant, running = running,
///     refusals = plant_refusals(),
/// );
/// ```
///
/// With the cdylib crate whose shims are called, the model type (its table is
/// `CoSimModel::INFO`), a `fn(&Direct<'_>)` that sets up, initializes and runs an instance
/// (a state with every part set) and the `Vec<Refusal>` of values Set refuses. Defines
/// `static API: Fmi2Api`, `fn fmu() -> Direct<'static>` (a new instance, logging on),
/// `fn initialized() -> Direct<'static>` (initialized at 0 with the start values),
/// `fn with_bytes(bytes, at, x) -> Vec<u8>` ([`with_bytes`]) and the tests
/// `the_variables_follow_the_simulation_fields`,
/// `untampered_state_round_trips_bit_identically` and
/// `a_state_with_a_value_set_refuses_is_refused_by_the_same_rule`. With a last argument
/// `model_exchange = true` (an ME FMU) also `static ME_API: Fmi2MeApi`,
/// `fn fmu_me() -> Direct<'static>` (an ME instance) and the test
/// `model_exchange_states_round_trip_and_the_other_interface_refuses_them`
/// ([`assert_model_exchange_states`]).
#[macro_export]
macro_rules! state_check_tests {
    (
        $krate:ident,
        model = $model:ty,
        running = $running:expr,
        refusals = $refusals:expr,
        model_exchange = true
        $(,)?
    ) => {
        $crate::state_check_tests!(
            $krate,
            model = $model,
            running = $running,
            refusals = $refusals
        );

        static ME_API: $crate::Fmi2MeApi = $crate::me_api!($krate);

        #[allow(dead_code)]
        fn fmu_me() -> $crate::direct::Direct<'static> {
            $crate::direct::Direct::new_me(
                &API,
                ME_API,
                "state_checks_me",
                <$model as $crate::__CoSimModel>::INFO.guid,
            )
        }

        #[test]
        fn model_exchange_states_round_trip_and_the_other_interface_refuses_them() {
            $crate::state_checks::assert_model_exchange_states::<$model>(fmu, fmu_me);
        }
    };
    (
        $krate:ident,
        model = $model:ty,
        running = $running:expr,
        refusals = $refusals:expr
        $(,)?
    ) => {
        /// The crate's exported C functions.
        static API: $crate::Fmi2Api = $crate::api!($krate);

        /// A new instance (logging on).
        fn fmu() -> $crate::direct::Direct<'static> {
            $crate::direct::Direct::new(
                &API,
                "state_checks",
                <$model as $crate::__CoSimModel>::INFO.guid,
            )
        }

        /// A new instance, initialized at 0 with the start values.
        #[allow(dead_code)]
        fn initialized() -> $crate::direct::Direct<'static> {
            let f = fmu();
            f.enter_initialization();
            f.exit_initialization();
            f
        }

        /// `bytes` with `x` at offset `at` of the payload, re-framed.
        #[allow(dead_code)]
        fn with_bytes(bytes: &[u8], at: usize, x: &[u8]) -> ::std::vec::Vec<u8> {
            $crate::state_checks::with_bytes::<$model>(bytes, at, x)
        }

        #[test]
        fn the_variables_follow_the_simulation_fields() {
            $crate::state_checks::assert_variables_follow_the_simulation_fields::<$model>();
        }

        #[test]
        fn untampered_state_round_trips_bit_identically() {
            $crate::state_checks::assert_round_trip::<$model>(fmu, $running);
        }

        #[test]
        fn a_state_with_a_value_set_refuses_is_refused_by_the_same_rule() {
            $crate::state_checks::assert_refused_by_the_same_rule::<$model>(
                fmu, $running, &$refusals,
            );
        }
    };
}
