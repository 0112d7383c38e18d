//! The FMI 3.0 archives (`target/fmu/fmi3/<id>.fmu`), read as files: each carries the three
//! platforms FMI 3.0 names (`x86_64-linux`, `x86_64-windows`, `aarch64-linux`, FMI 3.0.2
//! §2.5.1.4) as shared libraries of the right machine, each of which exports exactly the 75
//! functions of `fmi3Functions.h` (FMPy and fmusim resolve every one, whatever interface they
//! use); the DLL imports no more than the FMI 2.0 DLL of the same FMU (system DLLs only,
//! `win64.rs`); the model description is FMI 3.0 with the FMI 2.0 archive's GUID as its
//! instantiation token and both interfaces under the same model identifier. Running them is
//! FMPy's (`integration-tests/python/test_fmi3.py`), our master's (`fmi3.rs`) and qemu's
//! (the aarch64 stage of `cargo xtask test`).

use std::io::Read;

use object::{Object, ObjectSymbol};
use scara_master::FmiVersion;
use scara_master::archive::{self, FMUS};

/// The 75 functions of FMI 3.0 (`fmi3Functions.h` of the standard: 61 common, 10 Model
/// Exchange, 3 Co-Simulation, 1 Scheduled Execution), written from the header, not from the
/// front end's table.
const FMI3_FUNCTIONS: [&str; 75] = [
    // Common functions (§2.3).
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    // Model Exchange (§3.2).
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    // Co-Simulation (§4.2).
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    // Scheduled Execution (§5.2).
    "fmi3ActivateModelPartition",
];

/// The FMI 3.0 platform folders and the machine of their binaries.
const PLATFORMS: [(&str, &str, object::Architecture); 3] = [
    ("x86_64-linux", "so", object::Architecture::X86_64),
    ("x86_64-windows", "dll", object::Architecture::X86_64),
    ("aarch64-linux", "so", object::Architecture::Aarch64),
];

fn read_entry(path: &std::path::Path, entry: &str) -> Vec<u8> {
    let file = std::fs::File::open(path).unwrap();
    let mut zip = zip::ZipArchive::new(file).unwrap();
    let mut f = zip.by_name(entry).unwrap_or_else(|e| {
        panic!(
            "{} has no {entry} ({e}): build every platform with `cargo xtask fmu`",
            path.display()
        )
    });
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).unwrap();
    bytes
}

fn fmi3_entry(id: &str, entry: &str) -> Vec<u8> {
    archive::ensure_fmus_version(FmiVersion::V3).unwrap();
    read_entry(&archive::fmu_path_version(id, FmiVersion::V3), entry)
}

/// The exported (defined, global) function names of a shared library, sorted: the dynamic
/// symbols of an ELF file, the export table of a PE file.
fn exports(bytes: &[u8]) -> Vec<String> {
    let file = object::File::parse(bytes).unwrap();
    let mut names: Vec<String> = match file.format() {
        object::BinaryFormat::Pe => file
            .exports()
            .unwrap()
            .iter()
            .map(|e| String::from_utf8_lossy(e.name()).into_owned())
            .collect(),
        _ => file
            .dynamic_symbols()
            .filter(|s| s.is_definition() && s.is_global())
            .filter_map(|s| s.name().ok().map(str::to_owned))
            .collect(),
    };
    names.sort_unstable();
    names.dedup();
    names
}

#[test]
fn every_platform_exports_exactly_the_75_fmi3_functions() {
    let mut want: Vec<String> = FMI3_FUNCTIONS.iter().map(|s| (*s).to_owned()).collect();
    want.sort_unstable();
    want.dedup();
    assert_eq!(want.len(), 75, "distinct names");
    for p in FMUS {
        let id = p.id();
        for (folder, ext, arch) in PLATFORMS {
            let bytes = fmi3_entry(id, &format!("binaries/{folder}/{id}.{ext}"));
            let file = object::File::parse(&*bytes).unwrap();
            assert_eq!(file.architecture(), arch, "{id} {folder}");
            let format = if ext == "dll" {
                object::BinaryFormat::Pe
            } else {
                object::BinaryFormat::Elf
            };
            assert_eq!(file.format(), format, "{id} {folder}");
            assert_eq!(exports(&bytes), want, "{id} {folder}");
        }
    }
}

#[test]
fn the_dll_imports_no_more_than_the_fmi2_dll() {
    archive::ensure_fmus().unwrap();
    let imports = |bytes: &[u8]| {
        let file = object::File::parse(bytes).unwrap();
        let mut libs: Vec<String> = file
            .imports()
            .unwrap()
            .iter()
            .map(|i| String::from_utf8_lossy(i.library()).to_lowercase())
            .collect();
        libs.sort_unstable();
        libs.dedup();
        libs
    };
    for p in FMUS {
        let id = p.id();
        let three = imports(&fmi3_entry(
            id,
            &format!("binaries/x86_64-windows/{id}.dll"),
        ));
        let two = imports(&read_entry(
            &archive::fmu_path(id),
            &format!("binaries/win64/{id}.dll"),
        ));
        let extra: Vec<&String> = three.iter().filter(|l| !two.contains(l)).collect();
        assert!(
            extra.is_empty(),
            "{id}: the FMI 3.0 DLL also imports {extra:?}"
        );
    }
}

#[test]
fn the_model_description_is_fmi3_with_the_fmi2_guid_and_both_interfaces() {
    archive::ensure_fmus_version(FmiVersion::V3).unwrap();
    for p in FMUS {
        let id = p.id();
        // Parsed by the fmi crate's FMI 3.0 schema (fmi-schema), the importer's reading.
        let fmu = scara_master::Fmu::load(archive::fmu_path_version(id, FmiVersion::V3)).unwrap();
        assert_eq!(fmu.fmi_version(), FmiVersion::V3, "{id}");
        let md = fmu
            .model_description3()
            .expect("an FMI 3.0 model description");
        assert_eq!(md.fmi_version, "3.0", "{id}");
        assert_eq!(
            md.instantiation_token, p.info.guid,
            "{id}: the token is the FMI 2.0 GUID"
        );
        let me = md
            .model_exchange
            .as_ref()
            .map(|i| i.model_identifier.as_str());
        let cs = md
            .co_simulation
            .as_ref()
            .map(|i| i.model_identifier.as_str());
        assert_eq!(
            (me, cs),
            (Some(id), Some(id)),
            "{id}: both interfaces, one binary"
        );
        assert!(md.scheduled_execution.is_none(), "{id}");
        // The documentation page is the FMI 2.0 archive's (one README per FMU).
        let page = fmi3_entry(id, "documentation/index.html");
        let two = read_entry(&archive::fmu_path(id), "documentation/index.html");
        assert_eq!(page, two, "{id}");
    }
}
