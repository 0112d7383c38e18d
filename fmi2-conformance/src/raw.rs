//! The driver's raw calls into the FMU's C entry points, through the importer's escape hatch
//! (`fmi2_loader::raw`) over the [`Fmi2Api`] of the FMU crate under test (its in-process
//! shims, `api!`). No `unsafe` here: the arguments are described as data (a pointer is `None`
//! for NULL or a slice at least as long as its count, a string `None` or a `CStr`, an FMU
//! state the bare `fmi2FMUstate` value) and executed inside `fmi2-loader`, whose `call.rs`
//! holds the safety argument, written once. It relies, as this driver always did, on the FMU
//! looking an `fmi2FMUstate` value up in its registry of live states before any use (design
//! §9; `fmi2-export/src/exports.rs` `own_state`), so foreign or freed state values are passed
//! only when [`crate::Options`] says the FMU does this.
//!
//! An instance handle is NULL or an [`Instance`], which only [`instantiate`] creates and
//! [`free_instance`] consumes, so a freed handle cannot be passed.

use std::ffi::CStr;

use fmi2_export::ffi::{fmi2FMUstate, fmi2Status};
pub(crate) use fmi2_loader::Instance;
pub(crate) use fmi2_loader::Library;
pub(crate) use fmi2_loader::raw::{Call, Callbacks, Environment};

use crate::Fmi2Api;

/// What the in-process functions are called in messages of the importer.
const IN_PROCESS: &str = "the FMU crate under test (in-process shims)";

/// The library of the in-process tables `api` and, for an FMU with Model Exchange, `me`
/// (the Model Exchange calls of [`Call`] need it).
pub(crate) fn library(api: &Fmi2Api, me: Option<fmi2_loader::Fmi2MeApi>) -> Library {
    Library::in_process_with_me(*api, me, IN_PROCESS)
}

/// `call` on the handle `i` (NULL for `None`), through `api`; its status.
pub(crate) fn call(api: &Library, i: Option<&Instance>, call: Call<'_>) -> fmi2Status {
    match i {
        // The instance's own library: the table it was instantiated with, which is `api`.
        Some(i) => i.raw(call),
        None => api.raw(None, call),
    }
    .to_raw()
}

/// `fmi2GetTypesPlatform`: the returned string, if non-NULL.
pub(crate) fn types_platform(api: &Library) -> Option<String> {
    api.types_platform()
}

/// `fmi2GetVersion`: the returned string, if non-NULL.
pub(crate) fn version(api: &Library) -> Option<String> {
    api.version()
}

/// `fmi2SetDebugLogging`. `cats`: NULL with count `n`, or a list of NULL-or-strings.
pub(crate) fn set_debug_logging(
    api: &Library,
    i: Option<&Instance>,
    on: bool,
    cats: Result<&[Option<&CStr>], usize>,
) -> fmi2Status {
    let c = match cats {
        Ok(list) => Call::SetDebugLogging {
            on,
            n: list.len(),
            categories: Some(list),
        },
        Err(n) => Call::SetDebugLogging {
            on,
            n,
            categories: None,
        },
    };
    call(api, i, c)
}

/// `fmi2Instantiate`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn instantiate(
    api: &Library,
    name: Option<&CStr>,
    fmu_type: u32,
    guid: Option<&CStr>,
    resource: Option<&CStr>,
    callbacks: Callbacks,
    visible: bool,
    logging_on: bool,
) -> Option<Instance> {
    api.raw_instantiate(&fmi2_loader::raw::Instantiate {
        name,
        fmu_type,
        guid,
        resource_location: resource,
        callbacks,
        visible,
        logging_on,
    })
}

/// `fmi2FreeInstance` (None: NULL).
pub(crate) fn free_instance(api: &Library, i: Option<Instance>) {
    match i {
        // Dropping the importer's instance is its `fmi2FreeInstance`.
        Some(i) => drop(i),
        None => api.raw_free_null_instance(),
    }
}

pub(crate) fn setup_experiment(
    api: &Library,
    i: Option<&Instance>,
    tol: Option<f64>,
    tol_value: f64,
    start: f64,
    stop: Option<f64>,
    stop_value: f64,
) -> fmi2Status {
    call(
        api,
        i,
        Call::SetupExperiment {
            tolerance_defined: tol.is_some(),
            tolerance: tol.unwrap_or(tol_value),
            start,
            stop_defined: stop.is_some(),
            stop: stop.unwrap_or(stop_value),
        },
    )
}

/// `fmi2SetFMUstate`.
pub(crate) fn set_fmu_state(api: &Library, i: Option<&Instance>, s: fmi2FMUstate) -> fmi2Status {
    call(api, i, Call::SetFmuState { state: s })
}

/// `fmi2SerializedFMUstateSize`.
pub(crate) fn serialized_size(
    api: &Library,
    i: Option<&Instance>,
    s: fmi2FMUstate,
    size: Option<&mut usize>,
) -> fmi2Status {
    call(api, i, Call::SerializedFmuStateSize { state: s, size })
}

/// `fmi2SerializeFMUstate`: `buf` NULL or at least `size` bytes.
pub(crate) fn serialize(
    api: &Library,
    i: Option<&Instance>,
    s: fmi2FMUstate,
    buf: Option<&mut [u8]>,
    size: usize,
) -> fmi2Status {
    call(
        api,
        i,
        Call::SerializeFmuState {
            state: s,
            buffer: buf,
            size,
        },
    )
}

/// `fmi2DeSerializeFMUstate`: `bytes` NULL or at least `size` bytes.
pub(crate) fn deserialize(
    api: &Library,
    i: Option<&Instance>,
    bytes: Option<&[u8]>,
    size: usize,
    slot: Option<&mut fmi2FMUstate>,
) -> fmi2Status {
    call(api, i, Call::DeSerializeFmuState { bytes, size, slot })
}

/// The three unsupported derivative functions, with valid one-element arrays (the counts
/// are 1).
pub(crate) fn derivatives(api: &Library, which: u8, i: Option<&Instance>) -> fmi2Status {
    let vr = [0u32];
    let order = [1i32];
    let x = [0.0f64];
    let mut y = [0.0f64];
    let c = match which {
        0 => Call::GetDirectionalDerivative {
            unknowns: Some(&vr),
            n_unknown: 1,
            knowns: Some(&vr),
            n_known: 1,
            dv_known: Some(&x),
            dv_unknown: Some(&mut y),
        },
        1 => Call::SetRealInputDerivatives {
            vr: Some(&vr),
            nvr: 1,
            order: Some(&order),
            value: Some(&x),
        },
        _ => Call::GetRealOutputDerivatives {
            vr: Some(&vr),
            nvr: 1,
            order: Some(&order),
            value: Some(&mut y),
        },
    };
    call(api, i, c)
}

/// `fmi2DoStep`.
pub(crate) fn do_step(
    api: &Library,
    i: Option<&Instance>,
    t: f64,
    h: f64,
    no_set_prior: bool,
) -> fmi2Status {
    call(api, i, Call::DoStep { t, h, no_set_prior })
}
