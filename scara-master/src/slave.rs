//! One imported FMU archive ([`Fmu`]) and its instances: Co-Simulation slaves ([`Slave`])
//! and Model Exchange instances ([`MeInstance`], the same type over the `fmi` crate's
//! `Instance<ME>`, with the ten ME calls).
//!
//! Both FMI versions go through the same types: an archive is imported with the `fmi` crate's
//! FMI 2.0 or FMI 3.0 importer as its `modelDescription.xml` says ([`Fmu::fmi_version`]), and
//! each call of a [`Slave`] goes to the function of that version (`fmi2SetReal` or
//! `fmi3SetFloat64`, `fmi2DoStep` or `fmi3DoStep`, ...). The master above
//! ([`crate::master`], [`crate::model_exchange`]) is one coupling code for both. What differs:
//!
//! - FMI 3.0 has no `fmi3SetupExperiment`: [`Slave::setup_experiment`] keeps the tolerance,
//!   start and stop time, and [`Slave::enter_initialization_mode`] passes them to
//!   `fmi3EnterInitializationMode(tolerance, start, stop)`.
//! - FMI 3.0 has no status functions: `fmi3DoStep` returns `terminateSimulation` and
//!   `lastSuccessfulTime` as out-arguments, which the slave keeps for [`Slave::terminated`]
//!   and [`Slave::last_successful_time`]. The slaves are instantiated without event mode and
//!   without early return (`eventModeUsed = earlyReturnAllowed = false`), so a step that
//!   reports `eventHandlingNeeded` or `earlyReturn` is an error of the FMU.
//! - Real is `Float64`, Integer `Int32`, and an Enumeration is read and set with
//!   `fmi3GetInt64`/`fmi3SetInt64`.
//! - The `fmi` crate 0.8's FMI 3.0 importer has no FMU-state calls (its
//!   `fmi3GetFMUState` is compiled out): the state calls of an FMI 3.0 slave are a
//!   [`MasterError::Unsupported`].
//!
//! Variables are found by name in the archive's own `modelDescription.xml` (as parsed by the
//! `fmi` crate), never in the Rust tables, so the master sees what any importer sees.

use std::{
    collections::HashMap,
    fmt,
    path::{Path, PathBuf},
    rc::Rc,
    sync::atomic::{AtomicU64, Ordering},
};

use fmi::{
    CS, EventFlags, ME,
    fmi2::{
        Fmi2Error,
        import::Fmi2Import,
        instance::{CoSimulation, Common, FmuState, Instance, ModelExchange},
        schema::{Fmi2ModelDescription, ScalarVariableElement},
    },
    fmi3::{
        self, Fmi3Error, Fmi3Model, GetSet,
        import::Fmi3Import,
        schema::{Fmi3ModelDescription, Variable as Fmi3Variable},
    },
    schema::{
        MajorVersion,
        traits::{DefaultExperiment, FmiInterfaceType, FmiModelDescription},
    },
    traits::{FmiImport, FmiStatus, InstanceTag},
};

use crate::{archive, xml};

/// The FMI version of an archive (its `modelDescription.xml`'s `fmiVersion`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0: `target/fmu/<id>.fmu`.
    #[default]
    V2,
    /// FMI 3.0: `target/fmu/fmi3/<id>.fmu`.
    V3,
}

impl FmiVersion {
    /// Both versions, oldest first.
    pub const ALL: [FmiVersion; 2] = [FmiVersion::V2, FmiVersion::V3];

    /// The major version number: 2 or 3.
    pub fn major(self) -> u8 {
        match self {
            FmiVersion::V2 => 2,
            FmiVersion::V3 => 3,
        }
    }

    /// The version as the standard writes it: `2.0` or `3.0`.
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }

    /// The version of major number `major` (2 or 3).
    pub fn from_major(major: u8) -> Option<FmiVersion> {
        match major {
            2 => Some(FmiVersion::V2),
            3 => Some(FmiVersion::V3),
            _ => None,
        }
    }

    /// The function name of this version: `fmi2` or `fmi3` (whichever applies).
    fn pick(self, fmi2: &'static str, fmi3: &'static str) -> &'static str {
        match self {
            FmiVersion::V2 => fmi2,
            FmiVersion::V3 => fmi3,
        }
    }
}

impl fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FMI {}", self.name())
    }
}

/// The failing statuses of an FMI call (OK and Warning are success).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Discard,
    Error,
    Fatal,
}

impl From<Fmi2Error> for Status {
    fn from(e: Fmi2Error) -> Self {
        match e {
            Fmi2Error::Discard => Status::Discard,
            Fmi2Error::Fatal => Status::Fatal,
            Fmi2Error::Error | Fmi2Error::TypesPlatformMismatch(_) => Status::Error,
        }
    }
}

impl From<Fmi3Error> for Status {
    fn from(e: Fmi3Error) -> Self {
        match e {
            Fmi3Error::Discard => Status::Discard,
            Fmi3Error::Error => Status::Error,
            Fmi3Error::Fatal => Status::Fatal,
        }
    }
}

/// Everything the master can fail with.
#[derive(Debug)]
pub enum MasterError {
    /// The archives could not be built.
    Build(String),
    /// The archive could not be imported or instantiated.
    Import { path: PathBuf, source: fmi::Error },
    /// An FMI call returned a failing status.
    Call {
        instance: String,
        call: &'static str,
        status: Status,
    },
    /// No variable of that name in the model description.
    UnknownVariable { model: String, name: String },
    /// The variable cannot be accessed that way (wrong type, non-integral value, ...).
    Access { name: String, reason: String },
    /// A saved FMU state used with an instance that did not make it.
    ForeignState { instance: String },
    /// Wrong use of the master itself (bad arguments).
    Usage(String),
    /// A call the importer cannot make for this instance (the `fmi` crate 0.8's FMI 3.0
    /// importer has no FMU-state calls), or an answer of the FMU outside what the slave was
    /// instantiated for (`fmi3DoStep` asking for event handling or returning early).
    Unsupported {
        instance: String,
        call: &'static str,
        reason: &'static str,
    },
}

impl MasterError {
    /// The FMI status, if this is a failed call.
    pub fn status(&self) -> Option<Status> {
        match self {
            MasterError::Call { status, .. } => Some(*status),
            _ => None,
        }
    }
}

impl fmt::Display for MasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MasterError::Build(m) | MasterError::Usage(m) => f.write_str(m),
            MasterError::Import { path, source } => {
                write!(f, "cannot import {}: {source}", path.display())
            }
            MasterError::Call {
                instance,
                call,
                status,
            } => write!(f, "{instance}: {call} returned {status:?}"),
            MasterError::UnknownVariable { model, name } => {
                write!(f, "{model} has no variable `{name}`")
            }
            MasterError::Access { name, reason } => write!(f, "`{name}`: {reason}"),
            MasterError::ForeignState { instance } => {
                write!(f, "{instance}: FMU state belongs to another instance")
            }
            MasterError::Unsupported {
                instance,
                call,
                reason,
            } => write!(f, "{instance}: {call}: {reason}"),
        }
    }
}

impl std::error::Error for MasterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            MasterError::Import { source, .. } => Some(source),
            _ => None,
        }
    }
}

pub type Result<T, E = MasterError> = std::result::Result<T, E>;

/// The base type of a variable, as declared in the XML (FMI 3.0: `Float64` is Real, `Int32`
/// Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    Real,
    Integer,
    /// Accessed through `fmi2Get/SetInteger` (FMI 3.0: `fmi3Get/SetInt64`).
    Enumeration,
    Boolean,
    String,
}

/// A variable of the model description: what the master needs to access it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub kind: VarKind,
}

/// The importer of one archive, by FMI version.
enum Import {
    V2(Fmi2Import),
    V3(Fmi3Import),
}

impl Import {
    fn archive_path(&self) -> &Path {
        match self {
            Import::V2(i) => i.archive_path(),
            Import::V3(i) => i.archive_path(),
        }
    }
}

/// What the master reads from either version's model description.
struct Description {
    model_name: String,
    /// The Co-Simulation model identifier (else the model name).
    model_identifier: String,
    has_model_exchange: bool,
    step_size: Option<f64>,
    stop_time: Option<f64>,
}

struct Imported {
    /// Owns the unzip directory (deleted on drop): it must outlive every instance.
    import: Import,
    path: PathBuf,
    description: Description,
    variables: HashMap<String, Variable>,
    /// [`Fmu::xml_variables`], parsed on the first call.
    xml_variables: std::cell::OnceCell<Vec<xml::XmlVariable>>,
}

/// An imported FMU archive. Cheap to clone; each [`Slave`] keeps the import alive.
#[derive(Clone)]
pub struct Fmu {
    inner: Rc<Imported>,
}

impl fmt::Debug for Fmu {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.inner.path)
            .field("version", &self.fmi_version())
            .field("unzipped", &self.inner.import.archive_path())
            .finish()
    }
}

/// The FMI 2.0 variables of `md`, by name.
fn fmi2_variables(md: &Fmi2ModelDescription) -> HashMap<String, Variable> {
    md.get_model_variables()
        .map(|v| {
            let kind = match v.elem {
                ScalarVariableElement::Real(_) => VarKind::Real,
                ScalarVariableElement::Integer(_) => VarKind::Integer,
                ScalarVariableElement::Enumeration => VarKind::Enumeration,
                ScalarVariableElement::Boolean(_) => VarKind::Boolean,
                ScalarVariableElement::String => VarKind::String,
            };
            let var = Variable {
                name: v.name.clone(),
                value_reference: v.value_reference,
                kind,
            };
            (v.name.clone(), var)
        })
        .collect()
}

/// The FMI 3.0 variables of `md` that this master can access, by name: `Float64` (Real),
/// `Int32` (Integer), `Boolean` and `String`. (`fmi-schema` 0.8 parses no `<Enumeration>`
/// variables; the other types have no counterpart in the FMI 2.0 tables.)
fn fmi3_variables(md: &Fmi3ModelDescription) -> HashMap<String, Variable> {
    md.model_variables
        .variables
        .iter()
        .filter_map(|v| {
            let (name, value_reference, kind) = match v {
                Fmi3Variable::Float64(v) => (&v.name, v.value_reference, VarKind::Real),
                Fmi3Variable::Int32(v) => (&v.name, v.value_reference, VarKind::Integer),
                Fmi3Variable::Boolean(v) => (&v.name, v.value_reference, VarKind::Boolean),
                Fmi3Variable::String(v) => (&v.name, v.value_reference, VarKind::String),
                _ => return None,
            };
            let var = Variable {
                name: name.clone(),
                value_reference,
                kind,
            };
            Some((name.clone(), var))
        })
        .collect()
}

impl Fmu {
    /// Imports (unzips and parses) the archive at `path`, with the `fmi` crate's importer of
    /// the FMI version its `modelDescription.xml` declares (2.0 or 3.0).
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu> {
        let path = path.as_ref().to_path_buf();
        let import_error = |source| MasterError::Import {
            path: path.clone(),
            source,
        };
        let major = fmi::import::peek_descr_path(&path)
            .and_then(|md| md.major_version().map_err(fmi::Error::from))
            .map_err(import_error)?;
        let (import, description, variables) = match major {
            MajorVersion::FMI3 => {
                let import: Fmi3Import = fmi::import::from_path(&path).map_err(import_error)?;
                let md = import.model_description();
                let description = Description {
                    model_name: md.model_name.clone(),
                    model_identifier: md
                        .co_simulation
                        .as_ref()
                        .map_or(md.model_name.as_str(), |cs| cs.model_identifier())
                        .to_owned(),
                    has_model_exchange: md.model_exchange.is_some(),
                    step_size: md.step_size(),
                    stop_time: md.stop_time(),
                };
                let variables = fmi3_variables(md);
                (Import::V3(import), description, variables)
            }
            _ => {
                let import: Fmi2Import = fmi::import::from_path(&path).map_err(import_error)?;
                let md = import.model_description();
                let description = Description {
                    model_name: md.model_name.clone(),
                    model_identifier: md
                        .co_simulation
                        .as_ref()
                        .map_or(md.model_name.as_str(), |cs| cs.model_identifier.as_str())
                        .to_owned(),
                    has_model_exchange: md.model_exchange.is_some(),
                    step_size: md.step_size(),
                    stop_time: DefaultExperiment::stop_time(md),
                };
                let variables = fmi2_variables(md);
                (Import::V2(import), description, variables)
            }
        };
        crate::logging::init();
        Ok(Fmu {
            inner: Rc::new(Imported {
                import,
                path,
                description,
                variables,
                xml_variables: std::cell::OnceCell::new(),
            }),
        })
    }

    /// Builds the archives if needed ([`archive::ensure_fmus`]) and imports
    /// `target/fmu/<model_identifier>.fmu`.
    pub fn packaged(model_identifier: &str) -> Result<Fmu> {
        Fmu::packaged_version(model_identifier, FmiVersion::V2)
    }

    /// Builds the archives of `version` if needed ([`archive::ensure_fmus_version`]) and
    /// imports `target/fmu/<model_identifier>.fmu` (FMI 2.0) or
    /// `target/fmu/fmi3/<model_identifier>.fmu` (FMI 3.0).
    pub fn packaged_version(model_identifier: &str, version: FmiVersion) -> Result<Fmu> {
        archive::ensure_fmus_version(version).map_err(MasterError::Build)?;
        Fmu::load(archive::fmu_path_version(model_identifier, version))
    }

    /// The packaged `ScaraPlant` FMU.
    pub fn plant() -> Result<Fmu> {
        Fmu::packaged(fmu_registry::plant::PLANT.model_identifier)
    }

    /// The packaged `ScaraController` FMU.
    pub fn controller() -> Result<Fmu> {
        Fmu::packaged(fmu_registry::controller::CONTROLLER.model_identifier)
    }

    /// The FMI version of the archive.
    pub fn fmi_version(&self) -> FmiVersion {
        match self.inner.import {
            Import::V2(_) => FmiVersion::V2,
            Import::V3(_) => FmiVersion::V3,
        }
    }

    /// The `modelDescription.xml` of an FMI 2.0 archive, as parsed by the `fmi` crate.
    ///
    /// # Panics
    ///
    /// For an FMI 3.0 archive ([`Fmu::fmi_version`]; its description is
    /// [`Fmu::model_description3`]). The master itself uses the version-neutral accessors
    /// ([`Fmu::model_name`], [`Fmu::default_step_size`], ...).
    pub fn model_description(&self) -> &Fmi2ModelDescription {
        match &self.inner.import {
            Import::V2(i) => i.model_description(),
            Import::V3(_) => panic!(
                "{} is an FMI 3.0 archive: use Fmu::model_description3",
                self.path().display()
            ),
        }
    }

    /// The `modelDescription.xml` of an FMI 3.0 archive as parsed by the `fmi` crate
    /// (`None` for FMI 2.0).
    pub fn model_description3(&self) -> Option<&Fmi3ModelDescription> {
        match &self.inner.import {
            Import::V2(_) => None,
            Import::V3(i) => Some(i.model_description()),
        }
    }

    /// The model name.
    pub fn model_name(&self) -> &str {
        &self.inner.description.model_name
    }

    /// The DefaultExperiment's step size, if given.
    pub fn default_step_size(&self) -> Option<f64> {
        self.inner.description.step_size
    }

    /// The DefaultExperiment's stop time, if given.
    pub fn default_stop_time(&self) -> Option<f64> {
        self.inner.description.stop_time
    }

    /// The text of the archive's `modelDescription.xml` (as unzipped by the importer).
    pub fn model_description_xml(&self) -> Result<String> {
        let path = self.unzipped_dir().join("modelDescription.xml");
        std::fs::read_to_string(&path).map_err(|e| MasterError::Access {
            name: path.display().to_string(),
            reason: format!("cannot read: {e}"),
        })
    }

    /// The archive's variables read with quick-xml ([`xml::scalar_variables`]: FMI 2.0's
    /// `<ScalarVariable>`s, FMI 3.0's typed elements), with the attributes the `fmi` crate's
    /// parser drops (those of `<Enumeration>`). Read and parsed once per import.
    pub fn xml_variables(&self) -> Result<&[xml::XmlVariable]> {
        if let Some(vars) = self.inner.xml_variables.get() {
            return Ok(vars);
        }
        let vars = xml::scalar_variables(&self.model_description_xml()?).map_err(|reason| {
            MasterError::Access {
                name: format!("{}/modelDescription.xml", self.path().display()),
                reason,
            }
        })?;
        Ok(self.inner.xml_variables.get_or_init(|| vars))
    }

    /// The archive this was imported from.
    pub fn path(&self) -> &Path {
        &self.inner.path
    }

    /// The directory the archive was unzipped to.
    pub fn unzipped_dir(&self) -> &Path {
        self.inner.import.archive_path()
    }

    /// The Co-Simulation model identifier.
    pub fn model_identifier(&self) -> &str {
        &self.inner.description.model_identifier
    }

    /// The unzipped shared library for this platform (the importer picks the platform
    /// folder: `linux64`, `win64` for FMI 2.0; `x86_64-linux`, `aarch64-linux`,
    /// `x86_64-windows` for FMI 3.0).
    pub fn shared_library(&self) -> Result<PathBuf> {
        let id = self.model_identifier();
        let rel = match &self.inner.import {
            Import::V2(i) => i.shared_lib_path(id),
            Import::V3(i) => i.shared_lib_path(id),
        }
        .map_err(|source| MasterError::Import {
            path: self.inner.path.clone(),
            source,
        })?;
        Ok(self.unzipped_dir().join(rel))
    }

    /// The resource location the importer passes to the instantiate function (FMI 2.0: the
    /// `fmuResourceLocation` URI; FMI 3.0: the `resourcePath` directory).
    pub fn resource_uri(&self) -> String {
        match &self.inner.import {
            Import::V2(i) => i.canonical_resource_path_string(),
            Import::V3(i) => i.canonical_resource_path_string(),
        }
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&Variable> {
        self.inner
            .variables
            .get(name)
            .ok_or_else(|| MasterError::UnknownVariable {
                model: self.model_name().to_owned(),
                name: name.to_owned(),
            })
    }

    /// The value references of Real variables, in order.
    pub fn real_refs(&self, names: &[&str]) -> Result<Vec<u32>> {
        names
            .iter()
            .map(|name| {
                let v = self.variable(name)?;
                if v.kind == VarKind::Real {
                    Ok(v.value_reference)
                } else {
                    Err(MasterError::Access {
                        name: (*name).to_owned(),
                        reason: format!("is {:?}, not Real", v.kind),
                    })
                }
            })
            .collect()
    }

    /// Whether the archive declares `<ModelExchange>` (its binary then has the ME functions).
    pub fn has_model_exchange(&self) -> bool {
        self.inner.description.has_model_exchange
    }

    fn import_error(&self, source: fmi::Error) -> MasterError {
        MasterError::Import {
            path: self.inner.path.clone(),
            source,
        }
    }

    /// Instantiates a Model Exchange instance called `name` (not visible, logging on); an
    /// archive without `<ModelExchange>` is an import error saying so.
    pub fn instantiate_me(&self, name: &str) -> Result<MeInstance> {
        let instance = match &self.inner.import {
            Import::V2(i) => Inner::V2(i.instantiate_me(name, false, true)),
            Import::V3(i) => Inner::V3(crate::logging::in_fmi3_call(name, || {
                i.instantiate_me(name, false, true)
            })),
        }
        .transpose()
        .map_err(|e| self.import_error(e))?;
        static NEXT_ID: AtomicU64 = AtomicU64::new(1 << 62);
        Ok(Slave::new(
            instance,
            self,
            name,
            NEXT_ID.fetch_add(1, Ordering::Relaxed),
        ))
    }

    /// Instantiates a Co-Simulation slave called `name` (not visible, logging on; FMI 3.0:
    /// `fmi3InstantiateCoSimulation` without event mode, early return or intermediate
    /// variables).
    pub fn instantiate(&self, name: &str) -> Result<Slave> {
        self.instantiate_logging(name, true)
    }

    /// [`Fmu::instantiate`] with `loggingOn = logging_on`. Off, the FMUs still log their
    /// warnings, errors and discarded steps, but none of their debug messages (`logEvents`,
    /// `logStatusDiscard` of the status queries): what FMPy's `instantiate(loggingOn=False)`
    /// gets (`scara-master batch`, [`crate::batch`]).
    pub fn instantiate_logging(&self, name: &str, logging_on: bool) -> Result<Slave> {
        let instance = match &self.inner.import {
            Import::V2(i) => Inner::V2(i.instantiate_cs(name, false, logging_on)),
            Import::V3(i) => Inner::V3(crate::logging::in_fmi3_call(name, || {
                i.instantiate_cs(name, false, logging_on, false, false, &[])
            })),
        }
        .transpose()
        .map_err(|e| self.import_error(e))?;
        static NEXT_ID: AtomicU64 = AtomicU64::new(0);
        Ok(Slave::new(
            instance,
            self,
            name,
            NEXT_ID.fetch_add(1, Ordering::Relaxed),
        ))
    }
}

/// An instance of either version's importer.
enum Inner<A, B> {
    V2(A),
    V3(B),
}

impl<A, B, E> Inner<std::result::Result<A, E>, std::result::Result<B, E>> {
    fn transpose(self) -> std::result::Result<Inner<A, B>, E> {
        match self {
            Inner::V2(r) => r.map(Inner::V2),
            Inner::V3(r) => r.map(Inner::V3),
        }
    }
}

/// The instance of a [`Slave`]: the `fmi` crate's FMI 2.0 or FMI 3.0 instance.
type Instance23<Tag> = Inner<Instance<Tag>, fmi3::instance::Instance<Tag>>;

/// An FMU state saved by [`Slave::get_state`] or made by [`Slave::deserialize_state`]; only
/// the instance that holds it can use it (the importer frees it with the instance).
pub struct SavedState {
    owner: u64,
    state: FmuState,
}

impl fmt::Debug for SavedState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SavedState")
            .field("owner", &self.owner)
            .finish()
    }
}

/// What an FMI 3.0 slave keeps between calls, for what FMI 2.0 asks the FMU: the experiment
/// of [`Slave::setup_experiment`] (passed to `fmi3EnterInitializationMode`) and the
/// out-arguments of the last `fmi3DoStep`.
#[derive(Debug, Clone, Copy)]
struct Fmi3Keep {
    /// `(tolerance, start, stop)`.
    experiment: (Option<f64>, f64, Option<f64>),
    /// `terminateSimulation` of the last `fmi3DoStep` (false before the first).
    terminated: bool,
    /// `lastSuccessfulTime` of the last `fmi3DoStep` (the start time before the first).
    last_successful_time: f64,
}

impl Default for Fmi3Keep {
    fn default() -> Self {
        Fmi3Keep {
            experiment: (None, 0.0, None),
            terminated: false,
            last_successful_time: 0.0,
        }
    }
}

/// One instance of an FMU: a Co-Simulation slave (`Slave`, `Slave<CS>`), or a Model Exchange
/// instance ([`MeInstance`], `Slave<ME>`), of either FMI version ([`Fmu::fmi_version`]). The
/// calls common to both (variables, modes, FMU states) are on either; the step and the CS
/// status calls on a slave, the ten ME calls on an ME instance. Dropping it frees its FMU
/// states and the instance (without terminating it, as the importer does).
pub struct Slave<Tag = CS> {
    // Dropped before `fmu`, so the instance goes before the unzip directory.
    instance: Instance23<Tag>,
    fmu: Fmu,
    name: String,
    id: u64,
    keep: Fmi3Keep,
}

/// A Model Exchange instance ([`Fmu::instantiate_me`]).
pub type MeInstance = Slave<ME>;

impl<Tag> fmt::Debug for Slave<Tag> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Slave")
            .field("name", &self.name)
            .field("fmu", &self.fmu.model_identifier())
            .field("version", &self.fmu.fmi_version())
            .finish()
    }
}

/// A call's outcome as a failing [`Status`] (OK and Warning are success).
fn status<T, E: Into<Status>>(r: std::result::Result<T, E>) -> std::result::Result<(), Status> {
    r.map(drop).map_err(Into::into)
}

/// Dispatches a call to the instance of either version: `$v2` with the FMI 2.0 instance
/// bound to `$i`, `$v3` with the FMI 3.0 one, each giving a `Result<_, Status>`; then checks
/// it under the call name of the version.
macro_rules! call {
    ($self:ident, $name2:literal, $name3:literal, |$i:ident| $v2:expr, |$j:ident| $v3:expr) => {{
        let r = match &mut $self.instance {
            Inner::V2($i) => status($v2),
            Inner::V3($j) => crate::logging::in_fmi3_call(&$self.name, || status($v3)),
        };
        $self.check($self.fmi_version().pick($name2, $name3), r)
    }};
}

impl<Tag: InstanceTag> Slave<Tag> {
    fn new(instance: Instance23<Tag>, fmu: &Fmu, name: &str, id: u64) -> Slave<Tag> {
        Slave {
            instance,
            fmu: fmu.clone(),
            name: name.to_owned(),
            id,
            keep: Fmi3Keep::default(),
        }
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    /// The FMI version of the instance (its archive's).
    pub fn fmi_version(&self) -> FmiVersion {
        match self.instance {
            Inner::V2(_) => FmiVersion::V2,
            Inner::V3(_) => FmiVersion::V3,
        }
    }

    fn check(&self, call: &'static str, result: std::result::Result<(), Status>) -> Result<()> {
        result.map_err(|status| MasterError::Call {
            instance: self.name.clone(),
            call,
            status,
        })
    }

    fn unsupported(&self, call: &'static str, reason: &'static str) -> MasterError {
        MasterError::Unsupported {
            instance: self.name.clone(),
            call,
            reason,
        }
    }

    /// `fmi2GetVersion` / `fmi3GetVersion`.
    pub fn version(&self) -> String {
        match &self.instance {
            Inner::V2(i) => Common::get_version(i).to_owned(),
            Inner::V3(i) => fmi3::Common::get_version(i).to_owned(),
        }
    }

    /// `fmi2GetTypesPlatform`; empty for FMI 3.0, which has no types platform.
    pub fn types_platform(&self) -> String {
        match &self.instance {
            Inner::V2(i) => Common::get_types_platform(i).to_owned(),
            Inner::V3(_) => String::new(),
        }
    }

    /// `fmi2SetupExperiment`. FMI 3.0 has none: the values are kept for
    /// [`Slave::enter_initialization_mode`].
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<()> {
        match &mut self.instance {
            Inner::V2(i) => {
                let r = status(Common::setup_experiment(i, tolerance, start, stop));
                self.check("fmi2SetupExperiment", r)
            }
            Inner::V3(_) => {
                self.keep.experiment = (tolerance, start, stop);
                Ok(())
            }
        }
    }

    /// `fmi2EnterInitializationMode`, or `fmi3EnterInitializationMode` with the experiment of
    /// [`Slave::setup_experiment`] (no tolerance, start 0, no stop time if none was set up).
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        let (tolerance, start, stop) = self.keep.experiment;
        self.keep.last_successful_time = start;
        self.keep.terminated = false;
        call!(
            self,
            "fmi2EnterInitializationMode",
            "fmi3EnterInitializationMode",
            |i| Common::enter_initialization_mode(i),
            |i| fmi3::Common::enter_initialization_mode(i, tolerance, start, stop)
        )
    }

    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode` (a CS slave then is in
    /// Step Mode: no event mode).
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2ExitInitializationMode",
            "fmi3ExitInitializationMode",
            |i| Common::exit_initialization_mode(i),
            |i| fmi3::Common::exit_initialization_mode(i)
        )
    }

    /// Setup (no tolerance), enter and exit initialization.
    pub fn initialize(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.setup_experiment(None, start, stop)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// `fmi2Terminate` / `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2Terminate",
            "fmi3Terminate",
            |i| Common::terminate(i),
            |i| fmi3::Common::terminate(i)
        )
    }

    /// `fmi2Reset` / `fmi3Reset` (FMI 3.0: the kept experiment is forgotten too).
    pub fn reset(&mut self) -> Result<()> {
        self.keep = Fmi3Keep::default();
        call!(self, "fmi2Reset", "fmi3Reset", |i| Common::reset(i), |i| {
            fmi3::Common::reset(i)
        })
    }

    fn same_length(call: &str, vrs: usize, values: usize) -> Result<()> {
        if vrs == values {
            Ok(())
        } else {
            Err(MasterError::Usage(format!(
                "{call}: {vrs} value references but {values} values"
            )))
        }
    }

    /// `fmi2SetReal` / `fmi3SetFloat64` by value reference.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        Self::same_length("set_real", vrs.len(), values.len())?;
        call!(
            self,
            "fmi2SetReal",
            "fmi3SetFloat64",
            |i| Common::set_real(i, vrs, values),
            |i| i.set_float64(vrs, values)
        )
    }

    /// `fmi2GetReal` / `fmi3GetFloat64` by value reference.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        Self::same_length("get_real", vrs.len(), values.len())?;
        call!(
            self,
            "fmi2GetReal",
            "fmi3GetFloat64",
            |i| Common::get_real(i, vrs, values),
            |i| i.get_float64(vrs, values)
        )
    }

    /// `fmi2SetInteger` / `fmi3SetInt32` by value reference.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        Self::same_length("set_integer", vrs.len(), values.len())?;
        call!(
            self,
            "fmi2SetInteger",
            "fmi3SetInt32",
            |i| Common::set_integer(i, vrs, values),
            |i| i.set_int32(vrs, values)
        )
    }

    /// `fmi2GetInteger` / `fmi3GetInt32` by value reference.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()> {
        Self::same_length("get_integer", vrs.len(), values.len())?;
        call!(
            self,
            "fmi2GetInteger",
            "fmi3GetInt32",
            |i| Common::get_integer(i, vrs, values),
            |i| i.get_int32(vrs, values)
        )
    }

    /// An Enumeration by value reference: `fmi2SetInteger` / `fmi3SetInt64`.
    fn set_enumeration(&mut self, vr: u32, value: i32) -> Result<()> {
        call!(
            self,
            "fmi2SetInteger",
            "fmi3SetInt64",
            |i| Common::set_integer(i, &[vr], &[value]),
            |i| i.set_int64(&[vr], &[i64::from(value)])
        )
    }

    /// An Enumeration by value reference: `fmi2GetInteger` / `fmi3GetInt64`.
    fn get_enumeration(&mut self, vr: u32) -> Result<i64> {
        let (mut v2, mut v3) = ([0_i32], [0_i64]);
        call!(
            self,
            "fmi2GetInteger",
            "fmi3GetInt64",
            |i| Common::get_integer(i, &[vr], &mut v2),
            |i| i.get_int64(&[vr], &mut v3)
        )?;
        Ok(match self.instance {
            Inner::V2(_) => i64::from(v2[0]),
            Inner::V3(_) => v3[0],
        })
    }

    /// A Boolean by value reference: `fmi2SetBoolean` / `fmi3SetBoolean`.
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<()> {
        call!(
            self,
            "fmi2SetBoolean",
            "fmi3SetBoolean",
            |i| Common::set_boolean(i, &[vr], &[i32::from(value)]),
            |i| i.set_boolean(&[vr], &[value])
        )
    }

    /// A Boolean by value reference: `fmi2GetBoolean` / `fmi3GetBoolean`.
    fn get_boolean(&mut self, vr: u32) -> Result<bool> {
        let (mut v2, mut v3) = ([0], [false]);
        call!(
            self,
            "fmi2GetBoolean",
            "fmi3GetBoolean",
            |i| Common::get_boolean(i, &[vr], &mut v2),
            |i| i.get_boolean(&[vr], &mut v3)
        )?;
        Ok(match self.instance {
            Inner::V2(_) => v2[0] != 0,
            Inner::V3(_) => v3[0],
        })
    }

    /// Sets the Real variable `name`.
    pub fn set_real_by_name(&mut self, name: &str, value: f64) -> Result<()> {
        let vr = self.fmu.real_refs(&[name])?;
        self.set_real(&vr, &[value])
    }

    /// Reads the Real variable `name`.
    pub fn get_real_by_name(&mut self, name: &str) -> Result<f64> {
        let vr = self.fmu.real_refs(&[name])?;
        let mut v = [0.0];
        self.get_real(&vr, &mut v)?;
        Ok(v[0])
    }

    /// Sets the variable `name` whatever its type: Real as is, Integer and Enumeration if
    /// `value` is an integer in `i32` range, Boolean from 0 or 1.
    pub fn set_by_name(&mut self, name: &str, value: f64) -> Result<()> {
        let var = self.fmu.variable(name)?.clone();
        let vr = var.value_reference;
        let access = |reason: String| MasterError::Access {
            name: name.to_owned(),
            reason,
        };
        match var.kind {
            VarKind::Real => self.set_real(&[vr], &[value]),
            VarKind::Integer | VarKind::Enumeration => {
                let ok = value.fract() == 0.0
                    && value >= f64::from(i32::MIN)
                    && value <= f64::from(i32::MAX);
                if !ok {
                    return Err(access(format!("{value} is not an Integer")));
                }
                // Exact: an integral value in i32 range.
                let value = value as i32;
                if var.kind == VarKind::Integer {
                    self.set_integer(&[vr], &[value])
                } else {
                    self.set_enumeration(vr, value)
                }
            }
            VarKind::Boolean => {
                let b = match value {
                    0.0 => false,
                    1.0 => true,
                    _ => return Err(access(format!("{value} is not a Boolean (0 or 1)"))),
                };
                self.set_boolean(vr, b)
            }
            VarKind::String => Err(access("String variables are not supported".to_owned())),
        }
    }

    /// Reads the variable `name` whatever its type (Integer, Enumeration and Boolean as
    /// `f64`, which is exact for an Integer and a Boolean, and for an Enumeration value
    /// within ±2^53).
    pub fn get_by_name(&mut self, name: &str) -> Result<f64> {
        let var = self.fmu.variable(name)?.clone();
        let vr = [var.value_reference];
        match var.kind {
            VarKind::Real => {
                let mut v = [0.0];
                self.get_real(&vr, &mut v)?;
                Ok(v[0])
            }
            VarKind::Integer => {
                let mut v = [0];
                self.get_integer(&vr, &mut v)?;
                Ok(f64::from(v[0]))
            }
            // The enumerations' values are small integers.
            VarKind::Enumeration => Ok(self.get_enumeration(vr[0])? as f64),
            VarKind::Boolean => Ok(f64::from(u8::from(self.get_boolean(vr[0])?))),
            VarKind::String => Err(MasterError::Access {
                name: name.to_owned(),
                reason: "String variables are not supported".to_owned(),
            }),
        }
    }

    /// Sets each `(name, value)` with [`Slave::set_by_name`].
    pub fn set_all(&mut self, values: &[(&str, f64)]) -> Result<()> {
        values
            .iter()
            .try_for_each(|&(name, value)| self.set_by_name(name, value))
    }

    /// The FMI 2.0 instance, or the error that the `fmi` crate's FMI 3.0 importer cannot
    /// make the FMU-state call `call`.
    fn fmi2_for_state(&mut self, call: &'static str) -> Result<&mut Instance<Tag>> {
        const NO_STATE: &str = "the fmi crate 0.8's FMI 3.0 importer has no FMU-state calls \
                                (fmi3GetFMUState is compiled out)";
        if let Inner::V3(_) = self.instance {
            return Err(self.unsupported(call, NO_STATE));
        }
        match &mut self.instance {
            Inner::V2(i) => Ok(i),
            Inner::V3(_) => unreachable!("checked above"),
        }
    }

    /// `fmi2GetFMUstate` into a new state (FMI 3.0: [`MasterError::Unsupported`]).
    pub fn get_state(&mut self) -> Result<SavedState> {
        let r = self.fmi2_for_state("fmi3GetFMUState")?.get_fmu_state();
        match r {
            Ok(state) => Ok(SavedState {
                owner: self.id,
                state,
            }),
            Err(e) => Err(MasterError::Call {
                instance: self.name.clone(),
                call: "fmi2GetFMUstate",
                status: e.into(),
            }),
        }
    }

    fn own<'s>(&self, state: &'s SavedState) -> Result<&'s FmuState> {
        if state.owner == self.id {
            Ok(&state.state)
        } else {
            Err(MasterError::ForeignState {
                instance: self.name.clone(),
            })
        }
    }

    /// `fmi2GetFMUstate` overwriting `state`.
    pub fn update_state(&mut self, state: &SavedState) -> Result<()> {
        let s = self.own(state)?;
        let r = status(
            self.fmi2_for_state("fmi3GetFMUState")?
                .update_fmu_state(s)
                .ok(),
        );
        self.check("fmi2GetFMUstate", r)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&mut self, state: &SavedState) -> Result<()> {
        let s = self.own(state)?;
        let r = status(
            self.fmi2_for_state("fmi3SetFMUState")?
                .set_fmu_state(s)
                .ok(),
        );
        self.check("fmi2SetFMUstate", r)
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize_state(&mut self, state: &SavedState) -> Result<Vec<u8>> {
        let s = self.own(state)?;
        match self
            .fmi2_for_state("fmi3SerializeFMUState")?
            .serialize_fmu_state(s)
        {
            Ok(bytes) => Ok(bytes),
            Err(e) => Err(MasterError::Call {
                instance: self.name.clone(),
                call: "fmi2SerializeFMUstate",
                status: e.into(),
            }),
        }
    }

    /// `fmi2DeSerializeFMUstate` into a new state of this instance.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<SavedState> {
        match self
            .fmi2_for_state("fmi3DeserializeFMUState")?
            .deserialize_fmu_state(bytes)
        {
            Ok(state) => Ok(SavedState {
                owner: self.id,
                state,
            }),
            Err(e) => Err(MasterError::Call {
                instance: self.name.clone(),
                call: "fmi2DeSerializeFMUstate",
                status: e.into(),
            }),
        }
    }
}

impl Slave<CS> {
    /// `fmi2DoStep(t, h)`, with `noSetFMUStatePriorToCurrentPoint = false` (this master may
    /// go back to an earlier state); or `fmi3DoStep(t, h, false, ...)`, whose out-arguments
    /// are kept (`terminateSimulation`, `lastSuccessfulTime`) or checked: this slave was
    /// instantiated without event mode and early return, so `eventHandlingNeeded` or
    /// `earlyReturn` is a [`MasterError::Unsupported`].
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        call!(
            self,
            "fmi2DoStep",
            "fmi3DoStep",
            |i| i.do_step(t, h, false),
            |i| fmi3::CoSimulation::do_step(
                i,
                t,
                h,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last
            )
        )?;
        if let Inner::V3(_) = self.instance {
            self.keep.terminated = terminate;
            self.keep.last_successful_time = last;
            if event {
                return Err(self.unsupported(
                    "fmi3DoStep",
                    "eventHandlingNeeded = true, but the slave was instantiated with \
                     eventModeUsed = false",
                ));
            }
            if early {
                return Err(self.unsupported(
                    "fmi3DoStep",
                    "earlyReturn = true, but the slave was instantiated with \
                     earlyReturnAllowed = false",
                ));
            }
        }
        Ok(())
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`; FMI 3.0: `terminateSimulation` of the last
    /// `fmi3DoStep` (false before the first).
    pub fn terminated(&mut self) -> Result<bool> {
        match &mut self.instance {
            Inner::V2(i) => {
                let r = i.terminated();
                let value = r.as_ref().copied().unwrap_or(false);
                self.check("fmi2GetBooleanStatus", status(r))
                    .map(|()| value)
            }
            Inner::V3(_) => Ok(self.keep.terminated),
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`; FMI 3.0: `lastSuccessfulTime` of the
    /// last `fmi3DoStep` (the start time before the first).
    pub fn last_successful_time(&mut self) -> Result<f64> {
        match &mut self.instance {
            Inner::V2(i) => {
                let r = i.last_successful_time();
                let value = r.as_ref().copied().unwrap_or(f64::NAN);
                self.check("fmi2GetRealStatus", status(r)).map(|()| value)
            }
            Inner::V3(_) => Ok(self.keep.last_successful_time),
        }
    }
}

/// The ten Model Exchange calls (FMI 2.0.4 §3.2; FMI 3.0 §3.2 under their FMI 3.0 names),
/// each an error naming the instance and the call on a failing status, as the common calls.
impl Slave<ME> {
    /// `fmi2SetTime` / `fmi3SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<()> {
        call!(
            self,
            "fmi2SetTime",
            "fmi3SetTime",
            |i| ModelExchange::set_time(i, time),
            |i| fmi3::ModelExchange::set_time(i, time)
        )
    }

    /// `fmi2SetContinuousStates` / `fmi3SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        call!(
            self,
            "fmi2SetContinuousStates",
            "fmi3SetContinuousStates",
            |i| ModelExchange::set_continuous_states(i, x),
            |i| fmi3::ModelExchange::set_continuous_states(i, x)
        )
    }

    /// `fmi2GetDerivatives` / `fmi3GetContinuousStateDerivatives` into `dx` (`nx = dx.len()`).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        call!(
            self,
            "fmi2GetDerivatives",
            "fmi3GetContinuousStateDerivatives",
            |i| ModelExchange::get_derivatives(i, dx),
            |i| fmi3::ModelExchange::get_continuous_state_derivatives(i, dx)
        )
    }

    /// `fmi2GetContinuousStates` / `fmi3GetContinuousStates` into `x` (`nx = x.len()`).
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        call!(
            self,
            "fmi2GetContinuousStates",
            "fmi3GetContinuousStates",
            |i| ModelExchange::get_continuous_states(i, x),
            |i| fmi3::ModelExchange::get_continuous_states(i, x)
        )
    }

    /// `fmi2GetNominalsOfContinuousStates` / `fmi3GetNominalsOfContinuousStates` into `x`
    /// (`nx = x.len()`).
    pub fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        call!(
            self,
            "fmi2GetNominalsOfContinuousStates",
            "fmi3GetNominalsOfContinuousStates",
            |i| ModelExchange::get_nominals_of_continuous_states(i, x),
            |i| fmi3::ModelExchange::get_nominals_of_continuous_states(i, x)
        )
    }

    /// `fmi2GetEventIndicators` / `fmi3GetEventIndicators` into `z` (`ni = z.len()`; the
    /// FMI 3.0 importer's `Ok(false)` is the FMU's Discard).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        call!(
            self,
            "fmi2GetEventIndicators",
            "fmi3GetEventIndicators",
            |i| ModelExchange::get_event_indicators(i, z),
            |i| match fmi3::ModelExchange::get_event_indicators(i, z) {
                Ok(true) => Ok(()),
                Ok(false) => Err(Fmi3Error::Discard),
                Err(e) => Err(e),
            }
        )
    }

    /// `fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint)` /
    /// `fmi3CompletedIntegratorStep`: `(enterEventMode, terminateSimulation)`.
    pub fn completed_integrator_step(&mut self, no_set_prior: bool) -> Result<(bool, bool)> {
        let (mut enter, mut terminate) = (false, false);
        call!(
            self,
            "fmi2CompletedIntegratorStep",
            "fmi3CompletedIntegratorStep",
            |i| ModelExchange::completed_integrator_step(
                i,
                no_set_prior,
                &mut enter,
                &mut terminate
            ),
            |i| fmi3::ModelExchange::completed_integrator_step(
                i,
                no_set_prior,
                &mut enter,
                &mut terminate
            )
        )
        .map(|()| (enter, terminate))
    }

    /// `fmi2EnterEventMode` / `fmi3EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2EnterEventMode",
            "fmi3EnterEventMode",
            |i| ModelExchange::enter_event_mode(i),
            |i| fmi3::Common::enter_event_mode(i)
        )
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`: the event flags it reports.
    pub fn new_discrete_states(&mut self) -> Result<EventFlags> {
        let mut flags = EventFlags::default();
        call!(
            self,
            "fmi2NewDiscreteStates",
            "fmi3UpdateDiscreteStates",
            |i| ModelExchange::new_discrete_states(i, &mut flags),
            |i| fmi3::Common::update_discrete_states(i, &mut flags)
        )
        .map(|()| flags)
    }

    /// `fmi2EnterContinuousTimeMode` / `fmi3EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        call!(
            self,
            "fmi2EnterContinuousTimeMode",
            "fmi3EnterContinuousTimeMode",
            |i| ModelExchange::enter_continuous_time_mode(i),
            |i| fmi3::ModelExchange::enter_continuous_time_mode(i)
        )
    }
}
