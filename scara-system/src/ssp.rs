//! The SSP 1.0 writer: `target/ssp/ScaraRobot.ssp` and `target/ssp/ScaraTrajectory.ssp`, the
//! coupled systems as archives, written by `cargo xtask fmu` ([`write()`]) after the `.fmu`
//! archives. Each is one [`System`] ([`ROBOT`](crate::ROBOT), [`TRAJECTORY`](crate::TRAJECTORY)): components, connections,
//! parameter sets.
//!
//! The same writer, given [`FmiVersion::Fmi3`], writes `target/ssp/fmi3/ScaraRobot.ssp` around
//! the FMI 3.0 archives of `target/fmu/fmi3/` ([`FmiVersion::systems`]): the same
//! `SystemStructure.ssd` and `.ssv` bytes (SSP 1.0 names an FMU by its archive, whatever its
//! FMI version: `type="application/x-fmu-sharedlibrary"`; the connector types `ssc:Real` and
//! `ssc:Integer` stand for FMI 3.0's `Float64` and `Int32` as for FMI 2.0's Real and Integer,
//! and the independent variable `time` of FMI 3.0 gets no connector), only the resources
//! differ. The version is checked, not assumed: each resource's `modelDescription.xml` must be
//! the one the version's writer renders from the tables ([`check_resource`]), so an FMI 2.0
//! archive in an FMI 3.0 SSP, or a stale one, is an error.
//!
//! ```text
//! ScaraRobot.ssp                       zip (deflate), reproducible: sorted entries, fixed times
//! ├── SystemStructure.ssd              components, connectors, connections, units, experiment
//! └── resources/
//!     ├── ScaraController.fmu          byte for byte target/fmu/ScaraController.fmu
//!     ├── ScaraPlant.fmu               byte for byte target/fmu/ScaraPlant.fmu
//!     ├── jacobi.ssv                   (not bound) controller: master_algorithm = 2 (pinned)
//!     ├── pid.ssv                      (not bound) controller: mode = 2 (PID)
//!     └── uncompensated.ssv            (not bound) controller: master_delay = 0
//!
//! ScaraTrajectory.ssp                  the same loop, plus trajectory.theta1_ref/theta2_ref
//! ├── SystemStructure.ssd              -> controller.theta1_ref/theta2_ref
//! └── resources/
//!     ├── ScaraController.fmu, ScaraPlant.fmu, ScaraTrajectory.fmu
//!     ├── default_controller.ssv       reference = 2 (external)
//!     ├── default_plant.ssv            theta1_start = 0, theta2_start = pi/2 (the path's start)
//!     ├── default_trajectory.ssv       path = 2 (line), theta1_start = 0, theta2_start = pi/2
//!     └── circle.ssv                   (not bound) all of default's values, but path = 3
//! ```
//!
//! Why the loop carries `tau_time`: the [crate] documentation.
//!
//! Everything in the `.ssd` comes from the `model-description` tables: a connector per output
//! and per connected input of each FMU (name, kind, `ssc:Real`/`ssc:Integer`/`ssc:Boolean`,
//! unit; an input nothing drives has none: `connector_variables`) plus a
//! `kind="parameter"` connector per parameter some set gives a value, the `ssd:Units` of those
//! connectors (SI exponents, factor and offset from the FMUs' [`ModelInfo::units`], which must
//! agree on every unit they share), and `ssd:DefaultExperiment` from the FMUs' default
//! experiment (which must agree). The fixed step is written twice more, for the engines that
//! read it from an annotation: the OSP annotation `osp:Algorithm/osp:FixedStepAlgorithm
//! baseStepSize` on `ssd:DefaultExperiment` (libcosim), and OMSimulator's annotation on
//! `ssd:System` (`write_omsimulator_annotation`: without it OMSimulator cannot tell which
//! kind of system to make and refuses the archive); Ecos and FMPy take the step from their
//! caller. A connection, connector or parameter binding that names a variable the tables do
//! not have, or a value out of the variable's range, is an error, not a silent omission.
//!
//! Parameter sets: a bound set (`ssd:ParameterBinding source="resources/<set>.ssv"` on each
//! component it sets, names relative to the component; one `resources/<set>_<component>.ssv`
//! per component when it sets several, all named `<set>`) is applied by a tool that applies
//! every binding of a component, as SSP does; ScaraTrajectory's `default` is one (the
//! external reference, the start pose and the path are what that system is). ScaraRobot has
//! none: its FMUs' start values are the paper's case. The alternatives (`jacobi`, `pid`,
//! `uncompensated`; `circle`) are shipped as system-level parameter sets (names prefixed with
//! the component, `controller.mode`, as FMPy's `simulate_ssp` and a binding on `ssd:System`
//! expect), unbound, for the engine to apply on request; every set is complete (it names
//! every value it needs). libcosim applies the bound sets by itself, Ecos only the one named
//! in `init(parameter_set=...)`, FMPy's `simulate_ssp` none of the `.ssd`'s, only the
//! `ParameterSet` its caller passes (`integration-tests/python/engines.py` shows how each
//! engine takes the other sets).

use std::io::{self, Cursor, Read, Write};
use std::{
    collections::BTreeSet,
    fs,
    path::{Path, PathBuf},
};

use model_description::write::{Attrs, Xml, document, element, empty};
use model_description::{BaseType, Causality, ModelInfo, Unit, VarType, Variable, write};
use zip::{CompressionMethod, DateTime, ZipWriter, write::SimpleFileOptions};

use crate::{Component, ParameterSet, System, Value};
#[cfg(test)]
use crate::{ROBOT, SYSTEMS, TRAJECTORY};

const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// libcosim matches the literal prefix `osp:`, so the prefix is fixed too.
const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// OMSimulator's namespace, as its exporter declares it (`src/OMSimulatorLib/Snapshot.cpp`:195,
/// `xmlns:oms`) and `schema/oms.xsd` targets. Its importer (pugixml, no namespaces) matches
/// the literal prefix `oms:`, so the prefix is fixed too.
const NS_OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// OMSimulator's fixed-step master of a weakly coupled (co-simulation) system.
const OMS_FIXED_STEP_MASTER: &str = "oms-ma";
/// The `relativeTolerance` OMSimulator's `oms:FixedStepMaster` requires (`schema/oms.xsd`):
/// its own default (`relativeTolerance = 1e-4`, `src/OMSimulatorLib/System.h`:223). It hands
/// it to each FMU's `fmi2SetupExperiment` (`ComponentFMUCS.cpp`:677-679), which our FMUs
/// check and keep but do not compute with (their steps do not depend on a tolerance).
const OMS_RELATIVE_TOLERANCE: f64 = 1e-4;
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// One written archive: its path, size and entry names (sorted, as in the archive).
#[derive(Debug, Clone)]
pub struct Written {
    pub path: PathBuf,
    pub bytes: usize,
    pub entries: Vec<String>,
}

/// The FMI version of the `.fmu` archives an SSP holds as its resources.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0: `target/fmu/<id>.fmu` into `target/ssp/<system>.ssp`.
    Fmi2,
    /// FMI 3.0: `target/fmu/fmi3/<id>.fmu` into `target/ssp/fmi3/<system>.ssp`.
    Fmi3,
}

impl FmiVersion {
    /// Both versions, FMI 2.0 first.
    pub const ALL: [FmiVersion; 2] = [FmiVersion::Fmi2, FmiVersion::Fmi3];

    /// The `fmiVersion` attribute of the archives' `modelDescription.xml`.
    pub fn fmi_version(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "2.0",
            FmiVersion::Fmi3 => "3.0",
        }
    }

    /// The folder of this version's archives under `target/fmu` and `target/ssp`: none for
    /// FMI 2.0 (the archives as they always were), `fmi3` for FMI 3.0.
    pub fn folder(self) -> Option<&'static str> {
        match self {
            FmiVersion::Fmi2 => None,
            FmiVersion::Fmi3 => Some("fmi3"),
        }
    }

    /// `dir`, or its [`folder`](Self::folder) for this version: `target/ssp` →
    /// `target/ssp/fmi3`.
    pub fn dir(self, dir: &Path) -> PathBuf {
        match self.folder() {
            Some(f) => dir.join(f),
            None => dir.to_path_buf(),
        }
    }

    /// The systems written for this version: every system of [`SYSTEMS`](crate::SYSTEMS) for
    /// FMI 2.0; [`ROBOT`](crate::ROBOT) for FMI 3.0, the system issue 29 names
    /// (`target/ssp/fmi3/ScaraRobot.ssp`).
    pub fn systems(self) -> &'static [&'static System] {
        match self {
            FmiVersion::Fmi2 => crate::SYSTEMS,
            FmiVersion::Fmi3 => &[&crate::ROBOT],
        }
    }

    /// The `modelDescription.xml` this version's archive of `info` carries: the writer
    /// `cargo xtask fmu` packs (FMI 2.0 `model_description::write`, FMI 3.0
    /// `model_description::fmi3`), with the registry's generation tool.
    pub fn model_description_xml(self, info: &ModelInfo) -> String {
        let tool = fmu_registry::GENERATION_TOOL;
        match self {
            FmiVersion::Fmi2 => write::model_description_xml(info, tool),
            FmiVersion::Fmi3 => model_description::fmi3::model_description_xml(info, tool),
        }
    }
}

/// Refuses an `.fmu` archive (`bytes`, read from `path`) that is not `version`'s archive of
/// `info`: its `modelDescription.xml` must be the one [`FmiVersion::model_description_xml`]
/// renders (so the FMI version, the GUID or instantiation token, every variable and the
/// model identifier are those of the tables the `.ssd` was written from). The error names the
/// `fmiVersion` found.
pub fn check_resource(
    version: FmiVersion,
    info: &ModelInfo,
    path: &Path,
    bytes: &[u8],
) -> Result<(), String> {
    let at = path.display();
    let mut zip = zip::ZipArchive::new(Cursor::new(bytes))
        .map_err(|e| format!("{at} is not a zip archive: {e}"))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| format!("{at}: no modelDescription.xml ({e})"))?
        .read_to_string(&mut xml)
        .map_err(|e| format!("{at}: modelDescription.xml: {e}"))?;
    if xml == version.model_description_xml(info) {
        return Ok(());
    }
    let found = xml
        .split_once("fmiVersion=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map_or("none", |(v, _)| v);
    Err(format!(
        "{at}: its modelDescription.xml (fmiVersion \"{found}\") is not the FMI {} model \
         description of {} the tables render: rebuild the archives (`cargo xtask fmu`)",
        version.fmi_version(),
        info.model_identifier
    ))
}

/// The SSP archive of `system` (checked first, [`System::check`]): `SystemStructure.ssd`,
/// the `version` `.fmu` archives of its components read from `fmu_dir` (byte for byte,
/// each checked by [`check_resource`]), and the `.ssv` of every parameter set, zipped by
/// [`reproducible_zip`]. The `.ssd` and `.ssv` do not depend on `version`.
pub fn archive(
    system: &System,
    fmu_dir: &Path,
    version: FmiVersion,
) -> Result<(Vec<u8>, Vec<String>), String> {
    system.check().map_err(|e| e.to_string())?;
    let mut entries = vec![(
        "SystemStructure.ssd".to_owned(),
        system_structure_ssd(system).into_bytes(),
    )];
    for c in system.components {
        let path = fmu_dir.join(format!("{}.fmu", c.info().model_identifier));
        let bytes = fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        check_resource(version, c.info(), &path, &bytes)?;
        entries.push((fmu_resource(c.info()), bytes));
    }
    for set in system.parameter_sets {
        for (resource, component) in ssv_files(set) {
            entries.push((resource, ssv(set, component).into_bytes()));
        }
    }
    let mut names: Vec<String> = entries.iter().map(|(n, _)| n.clone()).collect();
    names.sort();
    Ok((reproducible_zip(entries)?, names))
}

/// Writes `<out_dir>/<system>.ssp` ([`archive`]) from the `version` `.fmu` archives in
/// `fmu_dir`, through a temporary file in `out_dir`, renamed when complete.
pub fn write(
    system: &System,
    fmu_dir: &Path,
    out_dir: &Path,
    version: FmiVersion,
) -> Result<Written, String> {
    let (bytes, entries) = archive(system, fmu_dir, version)?;
    let name = system.name;
    let io = |e: io::Error| format!("{}: {e}", out_dir.display());
    fs::create_dir_all(out_dir).map_err(io)?;
    let path = out_dir.join(format!("{name}.ssp"));
    let tmp = out_dir.join(format!(".{name}.ssp.tmp"));
    fs::write(&tmp, &bytes).map_err(io)?;
    fs::rename(&tmp, &path).map_err(io)?;
    Ok(Written {
        path,
        bytes: bytes.len(),
        entries,
    })
}

/// A reproducible zip of `entries` (the `.ssp` and, through `cargo xtask fmu`, the `.fmu`
/// archives): sorted by name, deflate level 6, every time stamp the zip epoch
/// (1980-01-01 00:00), Unix mode 0644; a name with `\\`, or starting with `/` or `.`, is
/// refused.
pub fn reproducible_zip(mut entries: Vec<(String, Vec<u8>)>) -> Result<Vec<u8>, String> {
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(6))
        .last_modified_time(DateTime::default())
        .system(zip::System::Unix)
        .unix_permissions(0o644);
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    let err = |e: zip::result::ZipError| e.to_string();
    for (name, contents) in &entries {
        if name.contains('\\') || name.starts_with(['/', '.']) {
            return Err(format!("bad archive entry name `{name}`"));
        }
        zip.start_file(name.as_str(), options).map_err(err)?;
        zip.write_all(contents).map_err(|e| e.to_string())?;
    }
    Ok(zip.finish().map_err(err)?.into_inner())
}

fn fmu_resource(info: &ModelInfo) -> String {
    format!("resources/{}.fmu", info.model_identifier)
}

/// The components a set gives values to, in order of first use.
fn set_components(set: &ParameterSet) -> Vec<&'static str> {
    let mut list: Vec<&'static str> = Vec::new();
    for p in set.values {
        if !list.contains(&p.component) {
            list.push(p.component);
        }
    }
    list
}

/// The `.ssv` files of a set: `(resource, Some(component))` per component of a bound set
/// (names relative to it; `resources/<set>.ssv` if it sets one component, else
/// `resources/<set>_<component>.ssv`), `(resources/<set>.ssv, None)` for a system-level one.
fn ssv_files(set: &ParameterSet) -> Vec<(String, Option<&'static str>)> {
    let components = set_components(set);
    if !set.bound {
        return vec![(format!("resources/{}.ssv", set.name), None)];
    }
    if components.len() == 1 {
        return vec![(format!("resources/{}.ssv", set.name), Some(components[0]))];
    }
    components
        .into_iter()
        .map(|c| (format!("resources/{}_{c}.ssv", set.name), Some(c)))
        .collect()
}

/// The resource of the bound `.ssv` of `set` for `component`, if the set sets it.
fn ssv_resource(set: &ParameterSet, component: &str) -> Option<String> {
    ssv_files(set)
        .into_iter()
        .find(|(_, c)| *c == Some(component))
        .map(|(r, _)| r)
}

/// The parameters some set of `system` gives a value on `component` (bound or not: each gets a
/// `kind="parameter"` connector), in table order.
fn bound_parameters(system: &System, component: &Component) -> Vec<&'static Variable> {
    let names: BTreeSet<&str> = system
        .parameter_sets
        .iter()
        .flat_map(|s| s.values.iter())
        .filter(|p| p.component == component.name)
        .map(|p| p.variable)
        .collect();
    component
        .info()
        .variables
        .iter()
        .filter(|v| names.contains(v.name))
        .collect()
}

/// The variables that get a connector: the outputs and the inputs a connection drives, in
/// table order, then the parameters some set gives a value ([`bound_parameters`]).
///
/// An input nothing drives (ScaraRobot's controller `theta1_ref`, `theta2_ref`: its reference
/// is internal) has no connector. FMPy's runner sets every input connector at every step, and
/// FMPy 0.3.32 wires one that no connection ends at to the source of the input before it
/// (`fmpy/ssp/ssd.py`, `get_connections`: `start_p` is left from the previous input): the
/// controller would be handed plant `theta2` as its reference, and warn that `reference = 1`
/// ignores it. Without a connector the input keeps its start value in every engine.
fn connector_variables(system: &System, component: &Component) -> Vec<&'static Variable> {
    let driven = |v: &Variable| {
        system
            .connections
            .iter()
            .any(|c| c.to.component == component.name && c.to.variable == v.name)
    };
    let mut list: Vec<&Variable> = component
        .info()
        .variables
        .iter()
        .filter(|v| match v.causality {
            Causality::Output => true,
            Causality::Input => driven(v),
            _ => false,
        })
        .collect();
    list.extend(bound_parameters(system, component));
    list
}

fn connector_kind(c: Causality) -> &'static str {
    match c {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::CalculatedParameter => "calculatedParameter",
        _ => "parameter",
    }
}

/// `ssc:Real unit=...`, `ssc:Integer` or `ssc:Boolean` (an FMI enumeration is accessed as an
/// Integer, and libcosim rejects `ssc:Enumeration`).
fn write_type(w: &mut Xml, ty: &VarType) -> io::Result<()> {
    match (ty.base_type(), ty) {
        (BaseType::Real, VarType::Real { unit, .. }) => {
            let attrs: Attrs = unit.iter().map(|u| ("unit", (*u).to_owned())).collect();
            empty(w, "ssc:Real", &attrs)
        }
        (BaseType::Boolean, _) => empty(w, "ssc:Boolean", &Vec::new()),
        (BaseType::String, _) => empty(w, "ssc:String", &Vec::new()),
        _ => empty(w, "ssc:Integer", &Vec::new()),
    }
}

/// The union of the components' [`ModelInfo::units`], each name once, in component order; a
/// unit that two FMUs define differently is an error (the `.ssd` has one definition per name).
pub(crate) fn system_units(system: &System) -> Result<Vec<&'static Unit>, String> {
    let mut units: Vec<&'static Unit> = Vec::new();
    for c in system.components {
        for u in c.info().units {
            match units.iter().find(|x| x.name == u.name) {
                None => units.push(u),
                Some(x) if *x == u => {}
                Some(x) => {
                    return Err(format!(
                        "{}.ssd: the FMUs define unit `{}` differently ({x:?} and, in \
                         {}, {u:?})",
                        system.name,
                        u.name,
                        c.info().model_name
                    ));
                }
            }
        }
    }
    Ok(units)
}

/// The units of every connector, in [`system_units`] order. Call [`check`] first.
fn used_units(system: &System) -> Vec<&'static Unit> {
    let used: BTreeSet<&str> = system
        .components
        .iter()
        .flat_map(|c| connector_variables(system, c))
        .filter_map(|v| match v.ty {
            VarType::Real { unit, .. } => unit,
            _ => None,
        })
        .collect();
    system_units(system)
        .unwrap_or_default()
        .into_iter()
        .filter(|u| used.contains(u.name))
        .collect()
}

/// `SystemStructure.ssd`. Call [`check`] first.
fn system_structure_ssd(system: &System) -> String {
    let info = system.components[0].info();
    let ex = info.default_experiment;
    document(|w| {
        let root: Attrs = vec![
            ("xmlns:ssd", NS_SSD.to_owned()),
            ("xmlns:ssc", NS_SSC.to_owned()),
            ("xmlns:osp", NS_OSP.to_owned()),
            ("xmlns:oms", NS_OMS.to_owned()),
            ("name", system.name.to_owned()),
            ("version", "1.0".to_owned()),
            ("generationTool", fmu_registry::GENERATION_TOOL.to_owned()),
        ];
        element(w, "ssd:SystemStructureDescription", &root, |w| {
            let attrs: Attrs = vec![
                ("name", system.name.to_owned()),
                ("description", system.description.to_owned()),
            ];
            element(w, "ssd:System", &attrs, |w| {
                element(w, "ssd:Elements", &Vec::new(), |w| {
                    for c in system.components {
                        write_component(w, system, c)?;
                    }
                    Ok(())
                })?;
                element(w, "ssd:Connections", &Vec::new(), |w| {
                    for c in system.connections {
                        let attrs: Attrs = vec![
                            ("startElement", c.from.component.to_owned()),
                            ("startConnector", c.from.variable.to_owned()),
                            ("endElement", c.to.component.to_owned()),
                            ("endConnector", c.to.variable.to_owned()),
                        ];
                        empty(w, "ssd:Connection", &attrs)?;
                    }
                    Ok(())
                })?;
                write_omsimulator_annotation(w, ex.step_size)
            })?;
            element(w, "ssd:Units", &Vec::new(), |w| {
                for u in used_units(system) {
                    element(w, "ssc:Unit", &vec![("name", u.name.to_owned())], |w| {
                        // SSC's BaseUnit has FMI's attributes (kg m s A K mol cd rad factor
                        // offset) with the same defaults.
                        empty(w, "ssc:BaseUnit", &write::base_unit_attrs(&u.base))
                    })?;
                }
                Ok(())
            })?;
            let experiment: Attrs = vec![
                ("startTime", write::format_f64(ex.start_time)),
                ("stopTime", write::format_f64(ex.stop_time)),
            ];
            element(w, "ssd:DefaultExperiment", &experiment, |w| {
                element(w, "ssd:Annotations", &Vec::new(), |w| {
                    let annotation: Attrs = vec![("type", "com.opensimulationplatform".into())];
                    element(w, "ssc:Annotation", &annotation, |w| {
                        element(w, "osp:Algorithm", &Vec::new(), |w| {
                            let step: Attrs =
                                vec![("baseStepSize", write::format_f64(ex.step_size))];
                            empty(w, "osp:FixedStepAlgorithm", &step)
                        })
                    })
                })
            })
        })
    })
}

/// OMSimulator's annotation of `ssd:System` (the last child, as SSP 1.0 places
/// `ssd:Annotations` in a system): a weakly coupled system with a fixed-step master of step
/// `step`,
///
/// ```xml
/// <ssd:Annotations>
///   <ssc:Annotation type="org.openmodelica">
///     <oms:Annotations>
///       <oms:SimulationInformation>
///         <oms:FixedStepMaster description="oms-ma" stepSize="0.001" relativeTolerance="0.0001"/>
///       </oms:SimulationInformation>
///     </oms:Annotations>
///   </ssc:Annotation>
/// </ssd:Annotations>
/// ```
///
/// as OMSimulator reads it (OpenModelica/OMSimulator at commit 2940ef11c231 of 2026-08-20,
/// `src/OMSimulatorLib/`, line numbers of that commit):
/// - `Model.cpp`:893-899, `Model::importFromSnapshot`: the type of each `ssd:System` comes
///   from `getSystemType`, and when `addSystem` with that type fails: "Unable to add System";
///   `Model.cpp`:965-1014, `getSystemType`: starts from `oms_system_none` and, for an SSP 1.0
///   or 2.0 file, looks only in the system's `ssd:Annotations` at its *first* `ssc:Annotation`
///   (pugixml's `child`): if its `type` is `org.openmodelica` (`ssd/Tags.cpp`:38,
///   `annotation_type`), each `oms:SimulationInformation` child of its `oms:Annotations`
///   (`Tags.cpp`:64-68) gives the type through `getSystemTypeHelper` (`Model.cpp`:1016-1037: a
///   weakly coupled system, `oms_system_wc`, unless it names a solver of a strongly coupled
///   one). With no such annotation the type stays `none`, and `System.cpp`:96-143,
///   `System::NewSystem`, answers it with `logError_InternalError` ("internal error",
///   `Logging.h`:105): the refusal an archive without it meets;
/// - `SystemWC.cpp`:131-175, `SystemWC::importFromSSD_SimulationInformation` (called from
///   `System::importFromSnapshot`, `System.cpp`:957-990, for the same annotation):
///   `oms:FixedStepMaster`'s `description` is the solver's name (`setSolverMethod`,
///   `SystemWC.cpp`:91-101: `oms-ma`, the fixed-step master; another name is an error),
///   `stepSize` its step, `relativeTolerance` its tolerance; the exporter writes the same
///   (`SystemWC::exportToSSD_SimulationInformation`, `SystemWC.cpp`:105-129);
/// - `schema/oms.xsd`: `SimulationInformation` may hold one `FixedStepMaster`, whose
///   `description`, `stepSize` and `relativeTolerance` are required, the two numbers of type
///   `xs:decimal` (no exponent: [`decimal`]).
///
/// The start and stop times OMSimulator takes from `ssd:DefaultExperiment`
/// (`Model.cpp`:918-922). It is the system's only annotation, so it is the first.
fn write_omsimulator_annotation(w: &mut Xml, step: f64) -> io::Result<()> {
    element(w, "ssd:Annotations", &Vec::new(), |w| {
        let annotation: Attrs = vec![("type", "org.openmodelica".into())];
        element(w, "ssc:Annotation", &annotation, |w| {
            element(w, "oms:Annotations", &Vec::new(), |w| {
                element(w, "oms:SimulationInformation", &Vec::new(), |w| {
                    let master: Attrs = vec![
                        ("description", OMS_FIXED_STEP_MASTER.to_owned()),
                        ("stepSize", decimal(step)),
                        ("relativeTolerance", decimal(OMS_RELATIVE_TOLERANCE)),
                    ];
                    empty(w, "oms:FixedStepMaster", &master)
                })
            })
        })
    })
}

/// `x` as an `xs:decimal` (digits and at most one point, no exponent): Rust's `Display` of a
/// finite `f64`, the shortest decimal that reads back as `x`, never uses an exponent
/// (`1e-7` is `0.0000001`). [`check`] refuses a non-finite step.
fn decimal(x: f64) -> String {
    format!("{x}")
}

fn write_component(w: &mut Xml, system: &System, c: &Component) -> io::Result<()> {
    let attrs: Attrs = vec![
        ("name", c.name.to_owned()),
        ("type", FMU_TYPE.to_owned()),
        ("source", fmu_resource(c.info())),
    ];
    element(w, "ssd:Component", &attrs, |w| {
        element(w, "ssd:Connectors", &Vec::new(), |w| {
            for v in connector_variables(system, c) {
                let mut attrs: Attrs = vec![
                    ("name", v.name.to_owned()),
                    ("kind", connector_kind(v.causality).to_owned()),
                ];
                if !v.description.is_empty() {
                    attrs.push(("description", v.description.to_owned()));
                }
                element(w, "ssd:Connector", &attrs, |w| write_type(w, &v.ty))?;
            }
            Ok(())
        })?;
        let bindings: Vec<(&ParameterSet, String)> = system
            .parameter_sets
            .iter()
            .filter(|s| s.bound)
            .filter_map(|s| Some((s, ssv_resource(s, c.name)?)))
            .collect();
        if bindings.is_empty() {
            return Ok(());
        }
        element(w, "ssd:ParameterBindings", &Vec::new(), |w| {
            for (set, source) in bindings {
                let attrs: Attrs = vec![
                    ("description", set.description.to_owned()),
                    ("source", source),
                ];
                empty(w, "ssd:ParameterBinding", &attrs)?;
            }
            Ok(())
        })
    })
}

/// One `.ssv`: `ssv:ParameterSet name=<set>` with the values under their variable names:
/// for `Some(component)` (a bound set) its values, relative to the component (SSP 1.0 §5.6, a
/// binding without prefix); for `None` (a system-level set) all values, named
/// `<component>.<variable>`.
fn ssv(set: &ParameterSet, component: Option<&str>) -> String {
    document(|w| {
        let root: Attrs = vec![
            ("xmlns:ssv", NS_SSV.to_owned()),
            ("version", "1.0".to_owned()),
            ("name", set.name.to_owned()),
            ("generationTool", fmu_registry::GENERATION_TOOL.to_owned()),
            ("description", set.description.to_owned()),
        ];
        element(w, "ssv:ParameterSet", &root, |w| {
            element(w, "ssv:Parameters", &Vec::new(), |w| {
                for p in set.values {
                    let name = match component {
                        Some(c) if c == p.component => p.variable.to_owned(),
                        Some(_) => continue,
                        None => p.qualified_name(),
                    };
                    element(w, "ssv:Parameter", &vec![("name", name)], |w| {
                        match p.value {
                            Value::Integer(x) => {
                                empty(w, "ssv:Integer", &vec![("value", x.to_string())])
                            }
                            Value::Real(x) => {
                                empty(w, "ssv:Real", &vec![("value", write::format_f64(x))])
                            }
                        }
                    })?;
                }
                Ok(())
            })
        })
    })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use fmu_registry::{plant, trajectory};

    use super::*;
    use crate::{Connection, Parameter, out_of_range};

    fn component(system: &System, name: &str) -> Result<&'static Component, String> {
        system
            .component(name)
            .ok_or_else(|| format!("{}.ssd: no component named `{name}`", system.name))
    }

    /// A fake `.fmu` of `info` for `version`: its modelDescription.xml and one binary.
    fn fake_fmu(version: FmiVersion, info: &ModelInfo) -> Vec<u8> {
        reproducible_zip(vec![
            (
                "modelDescription.xml".to_owned(),
                version.model_description_xml(info).into_bytes(),
            ),
            (
                format!("binaries/x/{}.so", info.model_identifier),
                version.fmi_version().as_bytes().to_vec(),
            ),
        ])
        .unwrap()
    }

    /// A fresh directory under the system's temporary one, for this test only.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("scara-ssp-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(zip: &[u8]) -> Vec<(String, Vec<u8>)> {
        let mut zip = zip::ZipArchive::new(Cursor::new(zip)).unwrap();
        (0..zip.len())
            .map(|i| {
                let mut f = zip.by_index(i).unwrap();
                let mut bytes = Vec::new();
                f.read_to_end(&mut bytes).unwrap();
                (f.name().to_owned(), bytes)
            })
            .collect()
    }

    /// Each version's archive is accepted for its own version only; the refusal names the
    /// version found; a stale archive (another model description) and a file that is no zip
    /// are refused too.
    #[test]
    fn a_resource_must_be_the_version_s_archive_of_the_tables() {
        let info = &plant::PLANT;
        let path = Path::new("ScaraPlant.fmu");
        for version in FmiVersion::ALL {
            let fmu = fake_fmu(version, info);
            check_resource(version, info, path, &fmu).unwrap();
            let other = FmiVersion::ALL.into_iter().find(|v| *v != version).unwrap();
            let e = check_resource(other, info, path, &fmu).unwrap_err();
            assert!(
                e.contains(&format!("fmiVersion \"{}\"", version.fmi_version())),
                "{e}"
            );
            assert!(e.contains(&format!("FMI {}", other.fmi_version())), "{e}");
            let controller = fake_fmu(version, &fmu_registry::controller::CONTROLLER);
            assert!(check_resource(version, info, path, &controller).is_err());
        }
        let e = check_resource(FmiVersion::Fmi3, info, path, b"not a zip").unwrap_err();
        assert!(e.contains("not a zip archive"), "{e}");
        // The FMI 3.0 description is not the FMI 2.0 one: the check tells them apart.
        assert!(
            FmiVersion::Fmi3
                .model_description_xml(info)
                .contains("fmiVersion=\"3.0\"")
        );
        assert!(
            FmiVersion::Fmi2
                .model_description_xml(info)
                .contains("fmiVersion=\"2.0\"")
        );
    }

    /// The FMI 3.0 SSP is ScaraRobot in `<dir>/fmi3`; the FMI 2.0 ones every system in `dir`.
    #[test]
    fn versions_name_their_systems_and_folders() {
        let names = |v: FmiVersion| v.systems().iter().map(|s| s.name).collect::<Vec<_>>();
        assert_eq!(names(FmiVersion::Fmi2), ["ScaraRobot", "ScaraTrajectory"]);
        assert_eq!(names(FmiVersion::Fmi3), ["ScaraRobot"]);
        let ssp = Path::new("target/ssp");
        assert_eq!(FmiVersion::Fmi2.dir(ssp), ssp);
        assert_eq!(
            FmiVersion::Fmi3.dir(ssp),
            Path::new("target/ssp/fmi3").to_path_buf()
        );
    }

    /// Around the two versions' archives of the same FMUs, the writer makes two archives with
    /// the same entry names, the same `.ssd` and `.ssv` bytes and each version's `.fmu` bytes
    /// as its resources; each refuses the other version's directory.
    #[test]
    fn one_writer_for_both_versions() {
        for system in FmiVersion::Fmi3.systems() {
            let dirs: Vec<PathBuf> = FmiVersion::ALL
                .iter()
                .map(|v| {
                    let dir = scratch(&format!("{}-{}", system.name, v.fmi_version()));
                    for c in system.components {
                        let name = format!("{}.fmu", c.info().model_identifier);
                        fs::write(dir.join(name), fake_fmu(*v, c.info())).unwrap();
                    }
                    dir
                })
                .collect();
            let out = scratch(&format!("{}-out", system.name));
            let mut written = Vec::new();
            for (v, dir) in FmiVersion::ALL.into_iter().zip(&dirs) {
                let w = write(system, dir, &v.dir(&out), v).unwrap();
                assert_eq!(w.path, v.dir(&out).join(format!("{}.ssp", system.name)));
                written.push(entries(&fs::read(&w.path).unwrap()));
                let other = dirs.iter().find(|d| *d != dir).unwrap();
                let e = archive(system, other, v).unwrap_err();
                assert!(e.contains(&format!("FMI {}", v.fmi_version())), "{e}");
            }
            let (two, three) = (&written[0], &written[1]);
            let names = |x: &[(String, Vec<u8>)]| x.iter().map(|e| e.0.clone()).collect::<Vec<_>>();
            assert_eq!(names(two), names(three));
            for ((name, a), (_, b)) in two.iter().zip(three) {
                if let Some(id) = name
                    .strip_prefix("resources/")
                    .and_then(|n| n.strip_suffix(".fmu"))
                {
                    let c = system
                        .components
                        .iter()
                        .find(|c| c.info().model_identifier == id)
                        .unwrap();
                    assert_eq!(*a, fake_fmu(FmiVersion::Fmi2, c.info()), "{name}");
                    assert_eq!(*b, fake_fmu(FmiVersion::Fmi3, c.info()), "{name}");
                } else {
                    assert_eq!(a, b, "{name}");
                }
            }
            for d in dirs.iter().chain([&out]) {
                fs::remove_dir_all(d).unwrap();
            }
        }
    }

    #[test]
    fn tables_satisfy_the_description() {
        for system in SYSTEMS {
            system.check().unwrap();
        }
    }

    /// Every connection, and every bound set's `.ssv` on each of its components, is in the
    /// `.ssd`; a system-level set is not bound.
    fn assert_ssd_names_connections_and_sets(system: &System) {
        let ssd = system_structure_ssd(system);
        for c in system.connections {
            let (se, sc) = (c.from.component, c.from.variable);
            let (ee, ec) = (c.to.component, c.to.variable);
            assert!(ssd.contains(&format!(
                "startElement=\"{se}\" startConnector=\"{sc}\" endElement=\"{ee}\" \
                 endConnector=\"{ec}\""
            )));
        }
        for set in system.parameter_sets {
            for (resource, _) in ssv_files(set) {
                let binding = format!("source=\"{resource}\"");
                assert_eq!(ssd.contains(&binding), set.bound, "{}", set.name);
            }
        }
        assert!(ssd.contains("<osp:FixedStepAlgorithm baseStepSize=\"0.001\"/>"));
    }

    #[test]
    fn ssd_names_every_connection_and_set() {
        assert_ssd_names_connections_and_sets(&ROBOT);
        let ssd = system_structure_ssd(&ROBOT);
        // Nothing is bound: the FMUs' start values are the paper's case.
        assert!(!ssd.contains("ssd:ParameterBinding"), "{ssd}");
        let sets: Vec<&str> = ROBOT.parameter_sets.iter().map(|s| s.name).collect();
        assert_eq!(sets, ["jacobi", "pid", "uncompensated"]);
        assert!(ROBOT.parameter_sets.iter().all(|s| !s.bound));
    }

    /// What the ROBOT sets pin: the algorithm (jacobi), the mode only (pid), Gauss-Seidel
    /// (uncompensated); one value each, the rest left to the controller's automatic default.
    #[test]
    fn robot_sets_pin_one_value_each() {
        let sets = ROBOT.parameter_sets;
        assert_eq!(
            value(&sets[0], "controller", "master_algorithm"),
            Value::Integer(2)
        );
        assert_eq!(value(&sets[1], "controller", "mode"), Value::Integer(2));
        assert_eq!(
            value(&sets[2], "controller", "master_delay"),
            Value::Integer(0)
        );
        assert!(sets.iter().all(|s| s.values.len() == 1));
        let jacobi = ssv(&sets[0], None);
        assert!(
            jacobi.contains("<ssv:Parameter name=\"controller.master_algorithm\">"),
            "{jacobi}"
        );
    }

    /// Both loops carry the torques' time stamp, so that a master that steps the controller
    /// first is told from one that steps the plant first.
    #[test]
    fn the_loop_carries_the_torques_time_stamp() {
        for system in SYSTEMS {
            assert!(
                system.connections.contains(&Connection::new(
                    "controller",
                    "tau_time",
                    "plant",
                    "tau_time"
                )),
                "{}",
                system.name
            );
            assert!(
                system_structure_ssd(system).contains(
                    "<ssd:Connection startElement=\"controller\" startConnector=\"tau_time\" \
                     endElement=\"plant\" endConnector=\"tau_time\"/>"
                ),
                "{}",
                system.name
            );
        }
    }

    /// OMSimulator's annotation: the last child of ssd:System, its only annotation, in the
    /// form of `write_omsimulator_annotation`'s doc (OMSimulator's importer and oms.xsd), the
    /// prefix `oms:` bound to OMSimulator's namespace on the root.
    #[test]
    fn ssd_has_omsimulator_s_system_annotation() {
        for system in SYSTEMS {
            let ssd = system_structure_ssd(system);
            assert!(
                ssd.contains(&format!("xmlns:oms=\"{NS_OMS}\"")),
                "{}",
                system.name
            );
            let annotation = "<ssd:Annotations>\n\
                 <ssc:Annotation type=\"org.openmodelica\">\n\
                 <oms:Annotations>\n\
                 <oms:SimulationInformation>\n\
                 <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.001\" \
                 relativeTolerance=\"0.0001\"/>\n\
                 </oms:SimulationInformation>\n\
                 </oms:Annotations>\n\
                 </ssc:Annotation>\n\
                 </ssd:Annotations>\n\
                 </ssd:System>";
            let compact: String = ssd
                .lines()
                .map(str::trim_start)
                .collect::<Vec<_>>()
                .join("\n");
            assert!(compact.contains(annotation), "{}:\n{ssd}", system.name);
            assert_eq!(
                compact.matches("<ssc:Annotation ").count(),
                2,
                "{}",
                system.name
            );
        }
    }

    /// ScaraRobot's controller reference inputs are driven by nothing, so they have no
    /// connector; every other input and every output has one.
    #[test]
    fn undriven_inputs_have_no_connector() {
        let controller = component(&ROBOT, "controller").unwrap();
        let names: Vec<&str> = connector_variables(&ROBOT, controller)
            .iter()
            .map(|v| v.name)
            .collect();
        assert!(!names.contains(&"theta1_ref") && !names.contains(&"theta2_ref"));
        for name in ["theta1", "theta2", "tau1", "tau2", "tau_time"] {
            assert!(names.contains(&name), "{name}: {names:?}");
        }
        let in_trajectory = component(&TRAJECTORY, "controller").unwrap();
        let names: Vec<&str> = connector_variables(&TRAJECTORY, in_trajectory)
            .iter()
            .map(|v| v.name)
            .collect();
        assert!(names.contains(&"theta1_ref") && names.contains(&"theta2_ref"));
    }

    #[test]
    fn decimals_have_no_exponent() {
        assert_eq!(decimal(1e-3), "0.001");
        assert_eq!(decimal(1e-4), "0.0001");
        assert_eq!(decimal(1e-7), "0.0000001");
        assert_eq!(decimal(2.0), "2");
        assert_eq!(decimal(0.1 + 0.2), "0.30000000000000004");
    }

    #[test]
    fn units_are_the_union_of_the_fmus_units() {
        for system in SYSTEMS {
            let units = system_units(system).unwrap();
            for c in system.components {
                for u in c.info().units {
                    assert_eq!(units.iter().filter(|x| x.name == u.name).count(), 1);
                }
            }
            assert_eq!(units[0].name, plant::PLANT.units[0].name);
            let ssd = system_structure_ssd(system);
            assert!(ssd.contains(r#"<ssc:BaseUnit s="-1" rad="1"/>"#));
            for u in used_units(system) {
                assert!(ssd.contains(&format!("<ssc:Unit name=\"{}\">", u.name)));
            }
        }
    }

    #[test]
    fn missing_variable_is_named() {
        let e = ROBOT
            .port(crate::Port {
                component: "controller",
                variable: "no_such_parameter",
            })
            .unwrap_err();
        assert!(e.contains("`no_such_parameter`"), "{e}");
        let e = component(&TRAJECTORY, "no_such_component")
            .map(|c| c.name)
            .unwrap_err();
        assert!(e.contains("ScaraTrajectory.ssd"), "{e}");
    }

    #[test]
    fn ranges_are_checked() {
        let ty = VarType::Integer {
            start: Some(0),
            min: Some(0),
            max: Some(1),
        };
        assert!(out_of_range(&ty, Value::Integer(1)).is_none());
        assert!(out_of_range(&ty, Value::Integer(2)).is_some());
        let real = VarType::Real {
            start: Some(0.0),
            unit: None,
            display_unit: None,
            min: None,
            max: None,
            min_exclusive: false,
        };
        assert!(out_of_range(&real, Value::Integer(1)).is_some());
        assert!(out_of_range(&real, Value::Real(1.0)).is_none());
        assert!(out_of_range(&real, Value::Real(f64::NAN)).is_some());
        let positive = VarType::Real {
            start: Some(1.0),
            unit: None,
            display_unit: None,
            min: Some(0.0),
            max: Some(2.0),
            min_exclusive: true,
        };
        assert!(out_of_range(&positive, Value::Real(1.0)).is_none());
        assert!(out_of_range(&positive, Value::Real(0.0)).is_some());
        assert!(out_of_range(&positive, Value::Real(2.5)).is_some());
        assert!(out_of_range(&ty, Value::Real(0.0)).is_some());
    }

    #[test]
    fn trajectory_ssd_names_every_connection_and_set() {
        assert_ssd_names_connections_and_sets(&TRAJECTORY);
        let ssd = system_structure_ssd(&TRAJECTORY);
        for c in ["plant", "controller", "trajectory"] {
            assert!(
                ssd.contains(&format!("source=\"resources/default_{c}.ssv\"")),
                "{c}"
            );
        }
        assert!(!ssd.contains("circle.ssv"));
        for m in ["ScaraPlant", "ScaraController", "ScaraTrajectory"] {
            assert!(
                ssd.contains(&format!("source=\"resources/{m}.fmu\"")),
                "{m}"
            );
        }
        // Every input of every component is driven, by exactly one connection: the loop of
        // ScaraRobot and the trajectory's references.
        for c in TRAJECTORY.components {
            for v in c.info().variables {
                if v.causality == Causality::Input {
                    let drivers = TRAJECTORY
                        .connections
                        .iter()
                        .filter(|x| x.to.component == c.name && x.to.variable == v.name)
                        .count();
                    assert_eq!(drivers, 1, "{}.{}", c.name, v.name);
                }
            }
        }
    }

    fn value(set: &ParameterSet, component: &str, name: &str) -> Value {
        let found: Vec<Value> = set
            .values
            .iter()
            .filter(|p| p.component == component && p.variable == name)
            .map(|p| p.value)
            .collect();
        assert_eq!(found.len(), 1, "{}: {component}.{name}", set.name);
        found[0]
    }

    /// As `scara-master closed-loop --trajectory line|circle`: external reference, the plant
    /// at the trajectory's start pose (which is the trajectory FMU's default), the path.
    #[test]
    fn trajectory_sets_start_the_plant_on_the_path() {
        let sets: Vec<&str> = TRAJECTORY.parameter_sets.iter().map(|s| s.name).collect();
        assert_eq!(sets, ["default", "circle"]);
        assert!(TRAJECTORY.parameter_sets[0].bound && !TRAJECTORY.parameter_sets[1].bound);
        let traj = &trajectory::TRAJECTORY;
        for (set, path) in TRAJECTORY.parameter_sets.iter().zip([2, 3]) {
            assert_eq!(value(set, "trajectory", "path"), Value::Integer(path));
            assert_eq!(value(set, "controller", "reference"), Value::Integer(2));
            // Nothing for the master: the controller detects it (master_algorithm = 0).
            assert_eq!(set.values.len(), 6, "{}", set.name);
            assert!(
                set.values
                    .iter()
                    .all(|p| !p.variable.starts_with("master_"))
            );
            for (th, pose) in [("theta1_start", 0.0), ("theta2_start", FRAC_PI_2)] {
                assert_eq!(value(set, "plant", th), Value::Real(pose));
                assert_eq!(value(set, "trajectory", th), Value::Real(pose));
                let start = match traj.variable_by_name(th).unwrap().ty {
                    VarType::Real { start, .. } => start,
                    _ => None,
                };
                assert_eq!(start, Some(pose), "{th}");
            }
        }
        let ssv = ssv(&TRAJECTORY.parameter_sets[0], Some("plant"));
        assert!(ssv.contains("name=\"theta2_start\""), "{ssv}");
        assert!(
            ssv.contains("<ssv:Real value=\"1.5707963267948966\"/>"),
            "{ssv}"
        );
        assert!(!ssv.contains("name=\"reference\""), "{ssv}");
    }

    #[test]
    fn trajectory_ssv_files() {
        let files: Vec<String> = TRAJECTORY
            .parameter_sets
            .iter()
            .flat_map(ssv_files)
            .map(|(r, _)| r)
            .collect();
        assert_eq!(
            files,
            [
                "resources/default_plant.ssv",
                "resources/default_controller.ssv",
                "resources/default_trajectory.ssv",
                "resources/circle.ssv",
            ]
        );
        let circle = ssv(&TRAJECTORY.parameter_sets[1], None);
        assert!(circle.contains("name=\"trajectory.path\""), "{circle}");
        assert!(circle.contains("name=\"plant.theta1_start\""), "{circle}");
    }

    #[test]
    fn out_of_range_parameter_is_an_error() {
        const BAD: System = System {
            name: "Bad",
            description: "",
            components: TRAJECTORY.components,
            connections: &[Connection::new(
                "controller",
                "theta1_ref",
                "trajectory",
                "theta1_ref",
            )],
            parameter_sets: &[ParameterSet {
                name: "bad",
                bound: false,
                description: "",
                values: &[
                    Parameter::new("trajectory", "path", Value::Integer(4)),
                    Parameter::new("trajectory", "duration", Value::Real(0.0)),
                    Parameter::new("plant", "no_such", Value::Real(0.0)),
                ],
            }],
        };
        let e = BAD.check().unwrap_err().to_string();
        assert!(e.starts_with("4 problem(s)"), "{e}");
    }
}
