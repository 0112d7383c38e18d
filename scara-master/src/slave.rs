//! One imported FMU archive ([`Fmu`]) and its instances: Co-Simulation slaves ([`Slave`])
//! and Model Exchange instances ([`MeInstance`], the same type over the `fmi` crate's
//! `Instance<ME>`, with the ten ME calls).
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
    traits::{FmiImport, FmiStatus, InstanceTag},
};

use crate::{archive, xml};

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

/// The base type of a variable, as declared in the XML.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarKind {
    Real,
    Integer,
    /// Accessed through `fmi2Get/SetInteger`.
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

struct Imported {
    /// Owns the unzip directory (deleted on drop): it must outlive every instance.
    import: Fmi2Import,
    path: PathBuf,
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
            .field("unzipped", &self.inner.import.archive_path())
            .finish()
    }
}

impl Fmu {
    /// Imports (unzips and parses) the archive at `path`.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu> {
        let path = path.as_ref().to_path_buf();
        let import: Fmi2Import =
            fmi::import::from_path(&path).map_err(|source| MasterError::Import {
                path: path.clone(),
                source,
            })?;
        let variables = import
            .model_description()
            .get_model_variables()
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
            .collect();
        crate::logging::init();
        Ok(Fmu {
            inner: Rc::new(Imported {
                import,
                path,
                variables,
                xml_variables: std::cell::OnceCell::new(),
            }),
        })
    }

    /// Builds the archives if needed ([`archive::ensure_fmus`]) and imports
    /// `target/fmu/<model_identifier>.fmu`.
    pub fn packaged(model_identifier: &str) -> Result<Fmu> {
        archive::ensure_fmus().map_err(MasterError::Build)?;
        Fmu::load(archive::fmu_path(model_identifier))
    }

    /// The packaged `ScaraPlant` FMU.
    pub fn plant() -> Result<Fmu> {
        Fmu::packaged(fmu_registry::plant::PLANT.model_identifier)
    }

    /// The packaged `ScaraController` FMU.
    pub fn controller() -> Result<Fmu> {
        Fmu::packaged(fmu_registry::controller::CONTROLLER.model_identifier)
    }

    /// The archive's `modelDescription.xml`, as parsed by the `fmi` crate.
    pub fn model_description(&self) -> &Fmi2ModelDescription {
        self.inner.import.model_description()
    }

    /// The text of the archive's `modelDescription.xml` (as unzipped by the importer).
    pub fn model_description_xml(&self) -> Result<String> {
        let path = self.unzipped_dir().join("modelDescription.xml");
        std::fs::read_to_string(&path).map_err(|e| MasterError::Access {
            name: path.display().to_string(),
            reason: format!("cannot read: {e}"),
        })
    }

    /// The archive's `<ScalarVariable>`s read with quick-xml ([`xml::scalar_variables`]),
    /// with the attributes the `fmi` crate's parser drops (those of `<Enumeration>`). Read and
    /// parsed once per import.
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
        self.model_description()
            .co_simulation
            .as_ref()
            .map_or(self.model_description().model_name.as_str(), |cs| {
                cs.model_identifier.as_str()
            })
    }

    /// The unzipped shared library for this platform.
    pub fn shared_library(&self) -> Result<PathBuf> {
        let rel = self
            .inner
            .import
            .shared_lib_path(self.model_identifier())
            .map_err(|source| MasterError::Import {
                path: self.inner.path.clone(),
                source,
            })?;
        Ok(self.unzipped_dir().join(rel))
    }

    /// The resource URI the importer passes to `fmi2Instantiate`.
    pub fn resource_uri(&self) -> String {
        self.inner.import.canonical_resource_path_string()
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Result<&Variable> {
        self.inner
            .variables
            .get(name)
            .ok_or_else(|| MasterError::UnknownVariable {
                model: self.model_description().model_name.clone(),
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
        self.model_description().model_exchange.is_some()
    }

    /// Instantiates a Model Exchange instance called `name` (not visible, logging on); an
    /// archive without `<ModelExchange>` is an import error saying so.
    pub fn instantiate_me(&self, name: &str) -> Result<MeInstance> {
        let instance = self
            .inner
            .import
            .instantiate_me(name, false, true)
            .map_err(|source| MasterError::Import {
                path: self.inner.path.clone(),
                source,
            })?;
        static NEXT_ID: AtomicU64 = AtomicU64::new(1 << 62);
        Ok(Slave {
            instance,
            fmu: self.clone(),
            name: name.to_owned(),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        })
    }

    /// Instantiates a Co-Simulation slave called `name` (not visible, logging on).
    pub fn instantiate(&self, name: &str) -> Result<Slave> {
        let instance = self
            .inner
            .import
            .instantiate_cs(name, false, true)
            .map_err(|source| MasterError::Import {
                path: self.inner.path.clone(),
                source,
            })?;
        static NEXT_ID: AtomicU64 = AtomicU64::new(0);
        Ok(Slave {
            instance,
            fmu: self.clone(),
            name: name.to_owned(),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
        })
    }
}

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

/// One instance of an FMU: a Co-Simulation slave (`Slave`, `Slave<CS>`), or a Model Exchange
/// instance ([`MeInstance`], `Slave<ME>`). The calls common to both (variables, modes, FMU
/// states) are on either; `fmi2DoStep` and the CS status calls on a slave, the ten ME calls on
/// an ME instance. Dropping it frees its FMU states and the instance (without
/// `fmi2Terminate`, as the importer does).
pub struct Slave<Tag = CS> {
    // Dropped before `fmu`, so the instance goes before the unzip directory.
    instance: Instance<Tag>,
    fmu: Fmu,
    name: String,
    id: u64,
}

/// A Model Exchange instance ([`Fmu::instantiate_me`]).
pub type MeInstance = Slave<ME>;

impl<Tag> fmt::Debug for Slave<Tag> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Slave")
            .field("name", &self.name)
            .field("fmu", &self.fmu.model_identifier())
            .finish()
    }
}

impl<Tag: InstanceTag> Slave<Tag> {
    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Fmu {
        &self.fmu
    }

    fn check<T>(
        &self,
        call: &'static str,
        result: std::result::Result<T, Fmi2Error>,
    ) -> Result<()> {
        result.map(drop).map_err(|e| MasterError::Call {
            instance: self.name.clone(),
            call,
            status: e.into(),
        })
    }

    /// `fmi2GetVersion`.
    pub fn version(&self) -> String {
        Common::get_version(&self.instance).to_owned()
    }

    /// `fmi2GetTypesPlatform`.
    pub fn types_platform(&self) -> String {
        Common::get_types_platform(&self.instance).to_owned()
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<()> {
        let r = Common::setup_experiment(&mut self.instance, tolerance, start, stop);
        self.check("fmi2SetupExperiment", r)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        let r = Common::enter_initialization_mode(&mut self.instance);
        self.check("fmi2EnterInitializationMode", r)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        let r = Common::exit_initialization_mode(&mut self.instance);
        self.check("fmi2ExitInitializationMode", r)
    }

    /// Setup (no tolerance), enter and exit initialization.
    pub fn initialize(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        self.setup_experiment(None, start, stop)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<()> {
        let r = Common::terminate(&mut self.instance);
        self.check("fmi2Terminate", r)
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<()> {
        let r = Common::reset(&mut self.instance);
        self.check("fmi2Reset", r)
    }

    /// `fmi2SetReal` by value reference.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        if vrs.len() != values.len() {
            return Err(MasterError::Usage(format!(
                "set_real: {} value references but {} values",
                vrs.len(),
                values.len()
            )));
        }
        let r = Common::set_real(&mut self.instance, vrs, values);
        self.check("fmi2SetReal", r)
    }

    /// `fmi2GetReal` by value reference.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<()> {
        if vrs.len() != values.len() {
            return Err(MasterError::Usage(format!(
                "get_real: {} value references but room for {} values",
                vrs.len(),
                values.len()
            )));
        }
        let r = Common::get_real(&mut self.instance, vrs, values);
        self.check("fmi2GetReal", r)
    }

    /// `fmi2SetInteger` by value reference.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        if vrs.len() != values.len() {
            return Err(MasterError::Usage(format!(
                "set_integer: {} value references but {} values",
                vrs.len(),
                values.len()
            )));
        }
        let r = Common::set_integer(&mut self.instance, vrs, values);
        self.check("fmi2SetInteger", r)
    }

    /// `fmi2GetInteger` by value reference.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<()> {
        if vrs.len() != values.len() {
            return Err(MasterError::Usage(format!(
                "get_integer: {} value references but room for {} values",
                vrs.len(),
                values.len()
            )));
        }
        let r = Common::get_integer(&mut self.instance, vrs, values);
        self.check("fmi2GetInteger", r)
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
        let vr = [var.value_reference];
        let access = |reason: String| MasterError::Access {
            name: name.to_owned(),
            reason,
        };
        match var.kind {
            VarKind::Real => self.set_real(&vr, &[value]),
            VarKind::Integer | VarKind::Enumeration => {
                let ok = value.fract() == 0.0
                    && value >= f64::from(i32::MIN)
                    && value <= f64::from(i32::MAX);
                if !ok {
                    return Err(access(format!("{value} is not an Integer")));
                }
                // Exact: an integral value in i32 range.
                self.set_integer(&vr, &[value as i32])
            }
            VarKind::Boolean => {
                let b = match value {
                    0.0 => 0,
                    1.0 => 1,
                    _ => return Err(access(format!("{value} is not a Boolean (0 or 1)"))),
                };
                let r = Common::set_boolean(&mut self.instance, &vr, &[b]);
                self.check("fmi2SetBoolean", r)
            }
            VarKind::String => Err(access("String variables are not supported".to_owned())),
        }
    }

    /// Reads the variable `name` whatever its type (Integer, Enumeration and Boolean as
    /// `f64`, which is exact).
    pub fn get_by_name(&mut self, name: &str) -> Result<f64> {
        let var = self.fmu.variable(name)?.clone();
        let vr = [var.value_reference];
        match var.kind {
            VarKind::Real => {
                let mut v = [0.0];
                self.get_real(&vr, &mut v)?;
                Ok(v[0])
            }
            VarKind::Integer | VarKind::Enumeration => {
                let mut v = [0];
                self.get_integer(&vr, &mut v)?;
                Ok(f64::from(v[0]))
            }
            VarKind::Boolean => {
                let mut v = [0];
                let r = Common::get_boolean(&mut self.instance, &vr, &mut v);
                self.check("fmi2GetBoolean", r)?;
                Ok(f64::from(u8::from(v[0] != 0)))
            }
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

    /// `fmi2GetFMUstate` into a new state.
    pub fn get_state(&mut self) -> Result<SavedState> {
        let r = self.instance.get_fmu_state();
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
        let r = self.instance.update_fmu_state(s).ok();
        self.check("fmi2GetFMUstate", r)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_state(&mut self, state: &SavedState) -> Result<()> {
        let s = self.own(state)?;
        let r = self.instance.set_fmu_state(s).ok();
        self.check("fmi2SetFMUstate", r)
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`.
    pub fn serialize_state(&mut self, state: &SavedState) -> Result<Vec<u8>> {
        let s = self.own(state)?;
        match self.instance.serialize_fmu_state(s) {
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
        match self.instance.deserialize_fmu_state(bytes) {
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
    /// go back to an earlier state).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let r = self.instance.do_step(t, h, false);
        self.check("fmi2DoStep", r)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`.
    pub fn terminated(&mut self) -> Result<bool> {
        let r = self.instance.terminated();
        let value = r.as_ref().copied().unwrap_or(false);
        self.check("fmi2GetBooleanStatus", r).map(|()| value)
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&mut self) -> Result<f64> {
        let r = self.instance.last_successful_time();
        let value = r.as_ref().copied().unwrap_or(f64::NAN);
        self.check("fmi2GetRealStatus", r).map(|()| value)
    }
}

/// The ten FMI 2.0 Model Exchange calls (FMI 2.0.4 §3.2), each an error naming the instance
/// and the call on a failing status, as the common calls.
impl Slave<ME> {
    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> Result<()> {
        let r = ModelExchange::set_time(&mut self.instance, time);
        self.check("fmi2SetTime", r)
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        let r = ModelExchange::set_continuous_states(&mut self.instance, x);
        self.check("fmi2SetContinuousStates", r)
    }

    /// `fmi2GetDerivatives` into `dx` (`nx = dx.len()`).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        let r = ModelExchange::get_derivatives(&mut self.instance, dx);
        self.check("fmi2GetDerivatives", r)
    }

    /// `fmi2GetContinuousStates` into `x` (`nx = x.len()`).
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        let r = ModelExchange::get_continuous_states(&mut self.instance, x);
        self.check("fmi2GetContinuousStates", r)
    }

    /// `fmi2GetNominalsOfContinuousStates` into `x` (`nx = x.len()`).
    pub fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        let r = ModelExchange::get_nominals_of_continuous_states(&mut self.instance, x);
        self.check("fmi2GetNominalsOfContinuousStates", r)
    }

    /// `fmi2GetEventIndicators` into `z` (`ni = z.len()`).
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        let r = ModelExchange::get_event_indicators(&mut self.instance, z);
        self.check("fmi2GetEventIndicators", r)
    }

    /// `fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint)`: `(enterEventMode,
    /// terminateSimulation)`.
    pub fn completed_integrator_step(&mut self, no_set_prior: bool) -> Result<(bool, bool)> {
        let (mut enter, mut terminate) = (false, false);
        let r = ModelExchange::completed_integrator_step(
            &mut self.instance,
            no_set_prior,
            &mut enter,
            &mut terminate,
        );
        self.check("fmi2CompletedIntegratorStep", r)
            .map(|()| (enter, terminate))
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<()> {
        let r = ModelExchange::enter_event_mode(&mut self.instance);
        self.check("fmi2EnterEventMode", r)
    }

    /// `fmi2NewDiscreteStates`: the event flags it reports.
    pub fn new_discrete_states(&mut self) -> Result<EventFlags> {
        let mut flags = EventFlags::default();
        let r = ModelExchange::new_discrete_states(&mut self.instance, &mut flags);
        self.check("fmi2NewDiscreteStates", r).map(|()| flags)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<()> {
        let r = ModelExchange::enter_continuous_time_mode(&mut self.instance);
        self.check("fmi2EnterContinuousTimeMode", r)
    }
}
