//! FMI 2.0 conformance checks through the raw C ABI. Each check runs on fresh instances and
//! asserts the behaviour the FMI 2.0.4 standard requires (or, where the standard leaves a
//! choice, what these FMUs document in the README); messages are matched on stable
//! substrings only.

use fmi2_loader::{CallError, Instance, InstantiateArgs, Library, Log, LogRecord, Status};
use fmu_registry::{controller, plant};
use model_description::{LOG_CATEGORIES, ModelInfo};

use crate::archive::Unpacked;
use crate::uri;

/// A loaded FMU: its unpacked archive, its library and its model info.
#[derive(Debug)]
pub(crate) struct Loaded {
    pub(crate) unpacked: Unpacked,
    pub(crate) lib: Library,
    pub(crate) info: &'static ModelInfo,
}

impl Loaded {
    /// The `file:///…` URI of the unpacked `resources` directory ([`uri::file_uri`]).
    pub(crate) fn resource_uri(&self, authority: &str) -> Result<String, String> {
        let native = self.unpacked.resources();
        let native = native
            .to_str()
            .ok_or_else(|| format!("{} is not UTF-8", native.display()))?;
        uri::file_uri(native, cfg!(windows), authority)
    }
}

/// The plant and the controller.
#[derive(Debug)]
pub(crate) struct Fmus {
    pub(crate) plant: Loaded,
    pub(crate) controller: Loaded,
}

/// A check: its name and the function that runs it.
type Check = (&'static str, fn(&Fmus) -> Result<(), String>);

/// Every check, in the order they run.
pub(crate) const CHECKS: &[Check] = &[
    ("version_and_platform", version_and_platform),
    ("guid_mismatch", guid_mismatch),
    ("illegal_call_sequence", illegal_call_sequence),
    ("nan_input", nan_input),
    ("fmu_state_round_trip", fmu_state_round_trip),
    ("two_instances", two_instances),
    ("logger_callback", logger_callback),
    ("resource_location", resource_location),
];

/// Runs every check, printing `ok   <name>` or `FAIL <name>: <reason>`; the number failed.
pub(crate) fn run_all(fmus: &Fmus) -> usize {
    let mut failed = 0;
    for (name, check) in CHECKS {
        match check(fmus) {
            Ok(()) => println!("ok   {name}"),
            Err(reason) => {
                failed += 1;
                println!("FAIL {name}: {reason}");
            }
        }
    }
    failed
}

const H: f64 = 1e-3;

/// Every output of the plant: angles, rates and arm-tip position.
const PLANT_OUTPUTS: [u32; 6] = [
    plant::vr::THETA1,
    plant::vr::THETA2,
    plant::vr::OMEGA1,
    plant::vr::OMEGA2,
    plant::vr::X,
    plant::vr::Y,
];

/// Instantiates `fmu` as `name` (Co-Simulation, not visible) with its own log and the
/// resource URI of its unpacked archive; `Err` with the log if it returns NULL.
fn instantiate(fmu: &Loaded, name: &str, logging_on: bool) -> Result<Instance, String> {
    let location = fmu.resource_uri("")?;
    let args = InstantiateArgs {
        name,
        guid: fmu.info.guid,
        resource_location: Some(&location),
        visible: false,
        logging_on,
    };
    fmu.lib
        .instantiate(&args)
        .map_err(|e| format!("{}: {e}", fmu.info.model_identifier))
}

/// `Ok` if the call returned `fmi2OK`; otherwise the call, the instance, the status and the
/// log since the call.
fn ok<T>(what: &str, r: Result<T, CallError>) -> Result<T, String> {
    r.map_err(|e| format!("{what}: {e}, expected fmi2OK"))
}

/// `Ok` if the call returned `expected`.
fn expect<T>(
    inst: &Instance,
    what: &str,
    r: Result<T, CallError>,
    expected: Status,
) -> Result<(), String> {
    let got = match &r {
        Ok(_) => Some(Status::Ok),
        Err(e) => e.status(),
    };
    if got == Some(expected) {
        Ok(())
    } else {
        Err(format!(
            "{}: {what} returned {}, expected {expected}; logged:\n{}",
            inst.name(),
            got.map_or_else(|| "no status".to_owned(), |s| s.to_string()),
            inst.log().text_since(0)
        ))
    }
}

/// The first record after the first `from` that satisfies `pred`, or an error naming `what`.
fn find_log(
    log: &Log,
    from: usize,
    what: &str,
    pred: impl Fn(&LogRecord) -> bool,
) -> Result<LogRecord, String> {
    find_in(&log.since(from), what, pred)
}

/// The first of `records` that satisfies `pred`, or an error naming `what`.
fn find_in(
    records: &[LogRecord],
    what: &str,
    pred: impl Fn(&LogRecord) -> bool,
) -> Result<LogRecord, String> {
    records.iter().find(|r| pred(r)).cloned().ok_or_else(|| {
        format!(
            "no logged message {what}; logged:\n{}",
            fmi2_loader::show(records)
        )
    })
}

/// `fmi2SetupExperiment` (no tolerance, start 0, stop 1 s), Enter and
/// ExitInitializationMode, each `fmi2OK`.
fn initialize(inst: &mut Instance) -> Result<(), String> {
    ok("initializing", inst.setup_experiment(None, 0.0, Some(1.0)))?;
    ok("initializing", inst.enter_initialization_mode())?;
    ok("initializing", inst.exit_initialization_mode())
}

/// What a stepped run sets and reads.
#[derive(Debug, Clone, Copy)]
struct Drive<'a> {
    inputs: &'a [u32],
    values: &'a [f64],
    outputs: &'a [u32],
}

/// Steps `k = from .. from + n` with `t_k = k h`: sets the inputs, `fmi2DoStep(t_k, h)`,
/// reads the outputs; returns their bit patterns after every step.
fn steps(inst: &mut Instance, d: Drive<'_>, from: u32, n: u32) -> Result<Vec<Vec<u64>>, String> {
    let mut out = Vec::with_capacity(n as usize);
    for k in from..from + n {
        ok("setting the inputs", inst.set_real(d.inputs, d.values))?;
        ok(
            &format!("step {k}"),
            inst.do_step(f64::from(k) * H, H, false),
        )?;
        let mut v = vec![0.0; d.outputs.len()];
        ok("reading the outputs", inst.get_real(d.outputs, &mut v))?;
        out.push(v.iter().map(|x| x.to_bits()).collect());
    }
    Ok(out)
}

/// Index and values of the first difference of two recorded runs, if any.
fn same_bits(what: &str, a: &[Vec<u64>], b: &[Vec<u64>]) -> Result<(), String> {
    match a.iter().zip(b).position(|(x, y)| x != y) {
        None if a.len() == b.len() => Ok(()),
        None => Err(format!("{what}: {} rows vs {}", a.len(), b.len())),
        Some(i) => {
            let f = |r: &[u64]| -> Vec<f64> { r.iter().map(|&x| f64::from_bits(x)).collect() };
            Err(format!(
                "{what}: not bit-identical at step {i}: {:?} vs {:?}",
                f(&a[i]),
                f(&b[i])
            ))
        }
    }
}

/// FMI 2.0.4 §2.1.4: `fmi2GetVersion` returns `"2.0"` and `fmi2GetTypesPlatform`
/// `"default"` (the standard types of `fmi2TypesPlatform.h`), for both FMUs.
fn version_and_platform(fmus: &Fmus) -> Result<(), String> {
    for fmu in [&fmus.plant, &fmus.controller] {
        let null = || "(NULL)".to_owned();
        let (v, p) = (
            fmu.lib.version().unwrap_or_else(null),
            fmu.lib.types_platform().unwrap_or_else(null),
        );
        if v != "2.0" || p != "default" {
            return Err(format!(
                "{}: fmi2GetVersion = \"{v}\", fmi2GetTypesPlatform = \"{p}\"; expected \"2.0\" and \"default\"",
                fmu.info.model_identifier
            ));
        }
    }
    Ok(())
}

/// FMI 2.0.4 §2.1.5 (`fmi2Instantiate`: "fmuGUID … is used to check that the modelDescription
/// file is compatible with the C code of the FMU"; NULL "if the instantiation failed", with
/// the reason reported through the logger): for both FMUs, a wrong GUID gives NULL and an
/// `fmi2Error` message that mentions "GUID".
fn guid_mismatch(fmus: &Fmus) -> Result<(), String> {
    for fmu in [&fmus.plant, &fmus.controller] {
        let location = fmu.resource_uri("")?;
        let args = InstantiateArgs {
            name: "wrong guid",
            guid: "{00000000-0000-0000-0000-000000000000}",
            resource_location: Some(&location),
            visible: false,
            logging_on: true,
        };
        let err = match fmu.lib.instantiate(&args) {
            Ok(inst) => {
                drop(inst);
                return Err(format!(
                    "{}: fmi2Instantiate with a wrong GUID returned an instance",
                    fmu.info.model_identifier
                ));
            }
            Err(e) => e,
        };
        find_in(err.log(), "with fmi2Error mentioning \"GUID\"", |r| {
            r.status == Status::Error && r.message.contains("GUID")
        })
        .map_err(|e| format!("{}: {e}", fmu.info.model_identifier))?;
    }
    Ok(())
}

/// FMI 2.0.4 §4.2.4 (the Co-Simulation state machine): `fmi2DoStep` is not allowed in state
/// Instantiated; the FMU returns `fmi2Error` and logs an "illegal call sequence" message
/// (§2.1.5: errors are reported through the logger). After `fmi2Error` the slave is in
/// state Error, where `fmi2EnterInitializationMode` is not allowed (`fmi2Error` again) but
/// `fmi2FreeInstance` is (it is called on drop, and logs "fmi2FreeInstance").
fn illegal_call_sequence(fmus: &Fmus) -> Result<(), String> {
    let mut inst = instantiate(&fmus.plant, "plant", true)?;
    let log = inst.log().clone();
    let from = log.len();
    let s = inst.do_step(0.0, H, false);
    expect(
        &inst,
        "fmi2DoStep right after fmi2Instantiate",
        s,
        Status::Error,
    )?;
    find_log(
        &log,
        from,
        "with fmi2Error and \"illegal call sequence\"",
        |r| r.status == Status::Error && r.message.contains("illegal call sequence"),
    )?;
    let s = inst.enter_initialization_mode();
    expect(
        &inst,
        "fmi2EnterInitializationMode in the Error state",
        s,
        Status::Error,
    )?;
    let from = log.len();
    drop(inst);
    find_log(&log, from, "from fmi2FreeInstance", |r| {
        r.message.contains("fmi2FreeInstance")
    })?;
    Ok(())
}

/// FMI 2.0.4 §2.1.7 (`fmi2SetReal` on an input) with the FMUs' documented rejection of
/// non-finite Reals: after initialization, `tau1 = NaN` returns `fmi2Error` with an
/// `fmi2Error` message naming `tau1`; nothing of the rejected call is stored, so
/// `fmi2GetReal(tau1)` (allowed in the Error state, §4.2.4) returns `fmi2OK` and the value set
/// before, bit for bit.
fn nan_input(fmus: &Fmus) -> Result<(), String> {
    let mut inst = instantiate(&fmus.plant, "plant", true)?;
    initialize(&mut inst)?;
    let tau1 = [plant::vr::TAU1];
    let before = 0.125;
    ok("tau1 = 0.125", inst.set_real(&tau1, &[before]))?;
    let from = inst.log().len();
    let s = inst.set_real(&tau1, &[f64::NAN]);
    expect(&inst, "fmi2SetReal(tau1 = NaN)", s, Status::Error)?;
    find_log(inst.log(), from, "with fmi2Error naming tau1", |r| {
        r.status == Status::Error && r.message.contains("tau1")
    })?;
    let mut v = [f64::NAN];
    ok(
        "reading tau1 after the rejected NaN",
        inst.get_real(&tau1, &mut v),
    )?;
    if v[0].to_bits() != before.to_bits() {
        return Err(format!(
            "fmi2GetReal(tau1) after the rejected NaN gives {:?}, expected {before:?}",
            v[0]
        ));
    }
    Ok(())
}

/// FMI 2.0.4 §2.1.8 (getting, setting and serializing the FMU state; both FMUs declare
/// `canGetAndSetFMUstate` and `canSerializeFMUstate`): after 50 steps of 1 ms,
/// `fmi2GetFMUstate` and its serialization; 50 more steps are recorded; `fmi2SetFMUstate` back
/// and the same 50 steps give bit-identical outputs; so does a state made by
/// `fmi2DeSerializeFMUstate` from the bytes; both states are freed with `fmi2OK`; and
/// the bytes with one byte flipped are refused by `fmi2DeSerializeFMUstate` with `fmi2Error`.
/// The plant is driven with constant torques, the controller with constant measured angles.
fn fmu_state_round_trip(fmus: &Fmus) -> Result<(), String> {
    let controller_outputs = [
        controller::vr::TAU1,
        controller::vr::TAU2,
        controller::vr::THETA1_REF_FILTERED,
        controller::vr::THETA2_REF_FILTERED,
    ];
    let cases = [
        (
            &fmus.plant,
            Drive {
                inputs: &[plant::vr::TAU1, plant::vr::TAU2],
                values: &[0.05, -0.02],
                outputs: &PLANT_OUTPUTS,
            },
        ),
        (
            &fmus.controller,
            Drive {
                inputs: &[controller::vr::THETA1, controller::vr::THETA2],
                values: &[0.1, -0.05],
                outputs: &controller_outputs,
            },
        ),
    ];
    for (fmu, drive) in cases {
        state_round_trip(fmu, drive).map_err(|e| format!("{}: {e}", fmu.info.model_identifier))?;
    }
    Ok(())
}

fn state_round_trip(fmu: &Loaded, drive: Drive<'_>) -> Result<(), String> {
    let mut inst = instantiate(fmu, "state", true)?;
    initialize(&mut inst)?;
    steps(&mut inst, drive, 0, 50)?;
    let state = ok("saving the state", inst.get_fmu_state())?;
    let bytes = ok("serializing the state", inst.serialize_fmu_state(&state))?;
    let reference = steps(&mut inst, drive, 50, 50)?;

    ok("restoring the state", inst.set_fmu_state(&state))?;
    same_bits(
        "after fmi2SetFMUstate",
        &reference,
        &steps(&mut inst, drive, 50, 50)?,
    )?;

    let restored = ok("deserializing", inst.deserialize_fmu_state(&bytes))?;
    ok(
        "restoring the deserialized state",
        inst.set_fmu_state(&restored),
    )?;
    same_bits(
        "after fmi2DeSerializeFMUstate + fmi2SetFMUstate",
        &reference,
        &steps(&mut inst, drive, 50, 50)?,
    )?;

    ok("freeing the state", inst.free_fmu_state(state))?;
    ok(
        "freeing the deserialized state",
        inst.free_fmu_state(restored),
    )?;

    if bytes.is_empty() {
        return Err("the serialized state is empty".to_owned());
    }
    let mut corrupted = bytes;
    let i = corrupted.len() / 2;
    corrupted[i] ^= 0xff;
    let s = inst.deserialize_fmu_state(&corrupted);
    expect(
        &inst,
        &format!("fmi2DeSerializeFMUstate with byte {i} flipped"),
        s,
        Status::Error,
    )
}

/// FMI 2.0.4 §2.1.5 (`canBeInstantiatedOnlyOncePerProcess = false`: several instances of
/// one FMU may exist at the same time and are independent): two plants with different
/// torques, initialized and stepped interleaved (200 steps of 1 ms), give outputs
/// bit-identical to each run alone.
fn two_instances(fmus: &Fmus) -> Result<(), String> {
    let inputs = [plant::vr::TAU1, plant::vr::TAU2];
    let a = Drive {
        inputs: &inputs,
        values: &[0.1, 0.0],
        outputs: &PLANT_OUTPUTS,
    };
    let b = Drive {
        values: &[-0.05, 0.08],
        ..a
    };
    const N: u32 = 200;
    let alone = |name: &str, d: Drive<'_>| -> Result<Vec<Vec<u64>>, String> {
        let mut inst = instantiate(&fmus.plant, name, false)?;
        initialize(&mut inst)?;
        steps(&mut inst, d, 0, N)
    };
    let alone_a = alone("plant A", a)?;
    let alone_b = alone("plant B", b)?;
    let mut ia = instantiate(&fmus.plant, "plant A", false)?;
    let mut ib = instantiate(&fmus.plant, "plant B", false)?;
    initialize(&mut ia)?;
    initialize(&mut ib)?;
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    for k in 0..N {
        ra.extend(steps(&mut ia, a, k, 1)?);
        rb.extend(steps(&mut ib, b, k, 1)?);
    }
    if alone_a == alone_b {
        return Err("the two torque cases gave the same outputs".to_owned());
    }
    same_bits("plant A interleaved vs alone", &alone_a, &ra)?;
    same_bits("plant B interleaved vs alone", &alone_b, &rb)
}

/// FMI 2.0.4 §2.1.5 (`fmi2CallbackLogger`: instance name, status, category, printf-style
/// message; categories from `<LogCategories>`; `fmi2SetDebugLogging`): for both FMUs, with
/// `loggingOn = fmi2True` `fmi2Instantiate` logs at least one `fmi2OK` message under a
/// category of [`LOG_CATEGORIES`] with the instance name passed in; an instance named
/// `plant 100%` (`controller 100%`) appears with the `%` intact (the FMU escapes it as `%%` in the format, the C
/// logger's `vsnprintf` turns it back) in both the name and the message; a valid category
/// is accepted by `fmi2SetDebugLogging`, an unknown one refused with `fmi2Error` and a
/// message naming it.
fn logger_callback(fmus: &Fmus) -> Result<(), String> {
    for fmu in [&fmus.plant, &fmus.controller] {
        logger_case(fmu).map_err(|e| format!("{}: {e}", fmu.info.model_identifier))?;
    }
    Ok(())
}

fn logger_case(fmu: &Loaded) -> Result<(), String> {
    let base = if fmu.info.guid == plant::PLANT.guid {
        "plant"
    } else {
        "controller"
    };
    let mut inst = instantiate(fmu, base, true)?;
    find_log(
        inst.log(),
        0,
        &format!("from fmi2Instantiate with fmi2OK, a declared category and instance \"{base}\""),
        |r| {
            r.status == Status::Ok
                && r.instance == base
                && LOG_CATEGORIES.iter().any(|(c, _)| *c == r.category)
        },
    )?;
    ok(
        "a valid category",
        inst.set_debug_logging(true, &[LOG_CATEGORIES[0].0]),
    )?;
    let from = inst.log().len();
    let s = inst.set_debug_logging(true, &["noSuchCategory"]);
    expect(
        &inst,
        "fmi2SetDebugLogging(\"noSuchCategory\")",
        s,
        Status::Error,
    )?;
    find_log(
        inst.log(),
        from,
        "with fmi2Error naming noSuchCategory",
        |r| r.status == Status::Error && r.message.contains("noSuchCategory"),
    )?;
    drop(inst);

    let name = format!("{base} 100%");
    let inst = instantiate(fmu, &name, true)?;
    let quoted = format!("\"{name}\"");
    find_log(
        inst.log(),
        0,
        &format!("with instance name {quoted} and {quoted} in the message"),
        |r| r.instance == name && r.message.contains(&quoted) && !r.message.contains("%%"),
    )?;
    Ok(())
}

/// FMI 2.0.4 §2.1.5 (`fmuResourceLocation`: "URI according to the IETF RFC 3986 syntax" of
/// the unzipped `resources` directory): the URI of the unpacked `resources` directory, whose
/// path has a space and an `é` (percent-encoded as `%20` and `%C3%A9`), as `file:///…` and as
/// `file://localhost/…`, is decoded by the FMU to exactly the native path: its "created
/// (resources: …)" message ends with `(resources: <path>)` (on Windows `C:\…` with
/// backslashes), for both FMUs.
fn resource_location(fmus: &Fmus) -> Result<(), String> {
    for fmu in [&fmus.plant, &fmus.controller] {
        let native = fmu.unpacked.resources();
        let native = native
            .to_str()
            .ok_or_else(|| format!("{} is not UTF-8", native.display()))?
            .to_owned();
        for authority in ["", "localhost"] {
            let location = fmu.resource_uri(authority)?;
            if !(location.contains("%20") && location.contains("%C3%A9")) {
                return Err(format!("{location} does not percent-encode ' ' and 'é'"));
            }
            let args = InstantiateArgs {
                name: "resources",
                guid: fmu.info.guid,
                resource_location: Some(&location),
                visible: false,
                logging_on: true,
            };
            let inst = fmu
                .lib
                .instantiate(&args)
                .map_err(|e| format!("with {location}: {e}"))?;
            let expected = format!("(resources: {native})");
            find_log(
                inst.log(),
                0,
                &format!("ending in {expected} for {location}"),
                |r| {
                    r.message.contains(" created for ")
                        && r.message.contains(" (resources: ")
                        && r.message.ends_with(&expected)
                },
            )
            .map_err(|e| format!("{}: {e}", fmu.info.model_identifier))?;
        }
    }
    Ok(())
}
