//! A bounded step (docs/realtime.md, "Real-time use"): through the C ABI of the packaged
//! archives, FMI 2.0 (`target/fmu/*.fmu`, their `linux64` libraries, loaded by the importer
//! `fmi2-loader`) and FMI 3.0 (`target/fmu/fmi3/*.fmu`, `x86_64-linux`, the `fmi` crate's
//! importer), the coupled communication step makes **no system call**, takes **no page
//! fault** after the first step, costs **nothing for logging that is off**, and the shipped
//! code holds **no lock** on a step path.
//!
//! - **No system call** (`no_system_call_in_any_mode`). For every mode of [`SCENARIOS`], in
//!   both versions, the test re-executes its own binary (`current_exe() --exact child
//!   --include-ignored`, what to run in `SCARA_REALTIME_CHILD`), so that whatever the filter
//!   does dies with the child. The child instantiates, sets the mode's parameters and
//!   initializes every FMU (FMI 2.0 on its main thread, then hands the instances to a worker
//!   thread; FMI 3.0 on the worker, the `fmi` crate's instances being tied to their thread),
//!   prepares every array the loop passes, then installs on the worker a seccomp-BPF filter
//!   (`seccompiler`) whose one action is `SECCOMP_RET_TRAP` for **every** system call:
//!   nothing is allowed. The worker then runs [`STEPS`] communication steps as the master
//!   couples the FMUs (get and set of each connection group of `scara_system`, the step of
//!   each FMU in the master's order, a get of the angles), from the first step on. The first
//!   system call raises `SIGSYS`, whose handler (installed before) stores the call's number
//!   (`si_syscall`) and address and spins; the child's main thread, which is not filtered,
//!   names the call (`syscalls::Sysno`) and fails. A worker that finishes publishes its
//!   results through atomics and spins too (ending a thread is a system call); the main
//!   thread checks them: every call OK, the angles finite, the step or the trajectory's end
//!   reached, the robot moved, so that a loop that did nothing cannot pass.
//! - **Logging off costs nothing.** The instances are created with `loggingOn` false; every
//!   call of the master's logger is counted (FMI 2.0: one record per call in the instance's
//!   `fmi2_loader::Log`; FMI 3.0: the `fmi` crate hands each message to the `log` crate,
//!   where [`CountingLogger`] counts it): none in the loop.
//! - **Logging on** (`logging_on_logs_nothing_in_a_normal_step`): all categories on; what the
//!   FMUs log in the first second (unfiltered) is counted and located, and the filter then
//!   runs over [`STEPS`] more steps, which must not call the logger.
//! - **No page fault** (`no_page_fault_after_the_first_step`): in a child of its own (so that
//!   no earlier run has touched the libraries' pages), `getrusage(RUSAGE_THREAD)` minor and
//!   major faults of the stepping thread after its first step and after [`STEPS`] more. The
//!   memory is locked (`mlockall`) if the child may; if `mlockall` fails with `EPERM` or
//!   `ENOMEM` (no `CAP_IPC_LOCK`, a small `RLIMIT_MEMLOCK`: an ordinary user), the child says
//!   so on stderr and pre-faults instead ([`prefault_mappings`], [`touch_stack`]), and the
//!   assertion is the same. `no_page_fault_without_mlockall` runs that fallback on every run,
//!   root or not: its children drop `CAP_IPC_LOCK` and set `RLIMIT_MEMLOCK` to 0
//!   ([`NO_MLOCK_ENV`]), so that their `mlockall` genuinely fails.
//! - **No lock**: no lock primitive, lazy initialisation, thread-local, environment or
//!   standard-stream access in the shipped crates' sources outside a justified list
//!   (`no_lock_primitive_in_the_shipped_sources`), and the packaged libraries import no lock
//!   function and nothing outside a justified list (`no_lock_import_in_the_packaged_libraries`);
//!   a contended std lock would be a `futex` system call, which the filter catches.
//! - **Controls.** A child that makes one system call of its own after some steps fails,
//!   naming it (`the_filter_names_a_system_call`); touching fresh heap pages inside the
//!   measured run counts faults (`the_fault_counter_counts`).
//!
//! Linux x86_64 only (seccomp-BPF, `getrusage(RUSAGE_THREAD)`, the `linux64` and
//! `x86_64-linux` binaries): on any other target this file compiles to no test.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering};
use std::thread;
use std::time::{Duration, Instant};

use fmi2_loader::raw::Call;
use fmi2_loader::{Instance, InstantiateArgs, Library, Status};
use scara_master::archive::{ensure_fmus_version, fmu_path, fmu_path_version};
use scara_master::master::gauss_seidel_order;
use scara_master::{FmiVersion, Fmu};
use scara_system::{Parameter, System, Value};
use seccompiler::{BpfProgram, SeccompAction, SeccompFilter, TargetArch};

/// Communication steps of each run (h = [`H`]): 100 s of simulated time.
const STEPS: usize = 100_000;
/// The communication step (s).
const H: f64 = 1e-3;
/// The environment variable that makes the `child` test run a scenario.
const CHILD_ENV: &str = "SCARA_REALTIME_CHILD";
/// The environment variable (`1`) that makes a fault child's `mlockall` fail as it does for
/// an ordinary user: the child drops `CAP_IPC_LOCK` and sets `RLIMIT_MEMLOCK` to 0 first.
const NO_MLOCK_ENV: &str = "SCARA_REALTIME_NO_MLOCK";
/// How long the child waits for its worker (the run takes well under a second).
const CHILD_TIMEOUT: Duration = Duration::from_secs(120);

// ---------------------------------------------------------------------------------------
// The scenarios: every mode of the plant and the controller, and the trajectory FMU
// ---------------------------------------------------------------------------------------

/// How the master moves the values at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Algorithm {
    /// `scara_master::master::exchange`: for each FMU in the Gauss-Seidel order, the values
    /// into it, each source read just before.
    GaussSeidel,
    /// Every source read first, then every input set.
    Jacobi,
}

/// What the run must have reached at its end (checked by the child after the loop).
#[derive(Debug, Clone, Copy)]
enum Goal {
    /// The controller's internal step: the plant at the start values of `step_theta1`,
    /// `step_theta2` of the controller's variable table.
    InternalStep,
    /// The trajectory as external reference: the plant on the trajectory's end point (its
    /// outputs at the end), and the reference moved during the run.
    Trajectory,
}

/// One mode of the coupled system: the system of `scara_system`, one of its parameter sets
/// (or none), extra parameters, the master's algorithm and what the run must reach.
#[derive(Debug)]
struct Scenario {
    name: &'static str,
    system: &'static System,
    set: Option<&'static str>,
    extra: &'static [Parameter],
    algorithm: Algorithm,
    goal: Goal,
}

const MASTER_DELAY_1: Parameter = Parameter::new("controller", "master_delay", Value::Integer(1));
const LITERAL_IMC: Parameter = Parameter::new(
    "controller",
    "structure",
    Value::Integer(fmu_registry::controller::structure::LITERAL),
);

/// Every mode: IMC (classical and literal structure), PID, the master's algorithm detected,
/// pinned to Gauss-Seidel (`master_delay = 0`), to Jacobi (`master_delay = 1`,
/// `master_algorithm = 2`) under a Jacobi master, the internal step and the external
/// reference of the trajectory FMU (line and circle); disturbance-free, the filters as
/// shipped (their default time constants).
const SCENARIOS: &[Scenario] = &[
    Scenario {
        name: "imc",
        system: &scara_system::ROBOT,
        set: None,
        extra: &[],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "imc_literal",
        system: &scara_system::ROBOT,
        set: None,
        extra: &[LITERAL_IMC],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "pid",
        system: &scara_system::ROBOT,
        set: Some("pid"),
        extra: &[],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "master_delay_0",
        system: &scara_system::ROBOT,
        set: Some("uncompensated"),
        extra: &[],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "master_delay_1_jacobi",
        system: &scara_system::ROBOT,
        set: None,
        extra: &[MASTER_DELAY_1],
        algorithm: Algorithm::Jacobi,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "detected_jacobi",
        system: &scara_system::ROBOT,
        set: None,
        extra: &[],
        algorithm: Algorithm::Jacobi,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "pinned_jacobi",
        system: &scara_system::ROBOT,
        set: Some("jacobi"),
        extra: &[],
        algorithm: Algorithm::Jacobi,
        goal: Goal::InternalStep,
    },
    Scenario {
        name: "trajectory_line",
        system: &scara_system::TRAJECTORY,
        set: Some("default"),
        extra: &[],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::Trajectory,
    },
    Scenario {
        name: "trajectory_circle",
        system: &scara_system::TRAJECTORY,
        set: Some("circle"),
        extra: &[],
        algorithm: Algorithm::GaussSeidel,
        goal: Goal::Trajectory,
    },
];

fn scenario(name: &str) -> &'static Scenario {
    SCENARIOS
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no scenario `{name}`"))
}

/// What a child does with its scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// The filter from the first step on, logging off.
    NoSystemCall,
    /// Logging on (all categories): messages counted; the filter after the last one.
    LoggingOn,
    /// Faults counted after the first step (no filter).
    Faults,
    /// Control: [`Mode::NoSystemCall`] with one `sched_yield` of the test's own after
    /// [`CONTROL_STEP`] steps.
    ControlSystemCall,
    /// Control: [`Mode::Faults`] touching fresh heap pages inside the measured run.
    ControlFaults,
}

impl Mode {
    const ALL: [(Mode, &'static str); 5] = [
        (Mode::NoSystemCall, "no-system-call"),
        (Mode::LoggingOn, "logging-on"),
        (Mode::Faults, "faults"),
        (Mode::ControlSystemCall, "control-system-call"),
        (Mode::ControlFaults, "control-faults"),
    ];

    fn name(self) -> &'static str {
        Mode::ALL.iter().find(|(m, _)| *m == self).unwrap().1
    }

    fn parse(s: &str) -> Mode {
        Mode::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .unwrap_or_else(|| panic!("no mode `{s}`"))
            .0
    }
}

/// The step after which the control child makes its system call.
const CONTROL_STEP: usize = 1234;

// ---------------------------------------------------------------------------------------
// The coupled loop, prepared before the filter
// ---------------------------------------------------------------------------------------

/// One FMU instance as the loop calls it: the three calls of a step, each answering its
/// status as plain data (`Err(status)`, the FMI 2.0 and 3.0 codes: 1 Warning, 2 Discard,
/// 3 Error, 4 Fatal), so that a failure inside the filter allocates nothing.
trait Slave {
    /// The FMI version's names of get, set and step, for messages.
    const FUNCTIONS: [&'static str; 3];
    fn get(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), u32>;
    fn set(&mut self, vr: &[u32], values: &[f64]) -> Result<(), u32>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), u32>;
    /// Calls of the master's logger with a message of the FMU, so far (one atomic read).
    fn log_calls(&self) -> usize;
}

/// An FMI 2.0 instance of the importer `fmi2-loader`, through its raw hatch (the typed calls
/// build their error message on failure); its logger appends one record to the instance's
/// log per call.
impl Slave for Instance {
    const FUNCTIONS: [&'static str; 3] = ["fmi2GetReal", "fmi2SetReal", "fmi2DoStep"];

    fn get(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), u32> {
        ok2(self.raw(Call::GetReal {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(out),
        }))
    }

    fn set(&mut self, vr: &[u32], values: &[f64]) -> Result<(), u32> {
        ok2(self.raw(Call::SetReal {
            vr: Some(vr),
            nvr: vr.len(),
            value: Some(values),
        }))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), u32> {
        ok2(self.raw(Call::DoStep {
            t,
            h,
            no_set_prior: true,
        }))
    }

    fn log_calls(&self) -> usize {
        self.log().len()
    }
}

fn ok2(s: Status) -> Result<(), u32> {
    if s == Status::Ok {
        Ok(())
    } else {
        Err(s.to_raw())
    }
}

/// An FMI 3.0 Co-Simulation instance of the `fmi` crate (each call the raw C function and a
/// match on the status), instantiated without event mode, early return or intermediate
/// variables. Its logger hands the FMU's messages to the `log` crate (module `fmu`), where
/// [`FMU_MESSAGES`] counts them.
struct Fmi3Slave(fmi::fmi3::instance::Instance<fmi::CS>);

/// The FMI 3.0 codes of the `fmi` crate's results.
fn ok3(r: Result<fmi::fmi3::Fmi3Res, fmi::fmi3::Fmi3Error>) -> Result<(), u32> {
    use fmi::fmi3::{Fmi3Error, Fmi3Res};
    match r {
        Ok(Fmi3Res::OK) => Ok(()),
        Ok(Fmi3Res::Warning) => Err(1),
        Err(Fmi3Error::Discard) => Err(2),
        Err(Fmi3Error::Error) => Err(3),
        Err(Fmi3Error::Fatal) => Err(4),
    }
}

impl Slave for Fmi3Slave {
    const FUNCTIONS: [&'static str; 3] = ["fmi3GetFloat64", "fmi3SetFloat64", "fmi3DoStep"];

    fn get(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), u32> {
        use fmi::fmi3::GetSet as _;
        ok3(self.0.get_float64(vr, out))
    }

    fn set(&mut self, vr: &[u32], values: &[f64]) -> Result<(), u32> {
        use fmi::fmi3::GetSet as _;
        ok3(self.0.set_float64(vr, values))
    }

    /// `fmi3DoStep` with its out-arguments checked, as an importer must: no event (no event
    /// mode), no early return (not allowed), no termination.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), u32> {
        use fmi::fmi3::CoSimulation as _;
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        ok3(self.0.do_step(
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        ))?;
        if event || terminate || early {
            // Not a status: reported as an error of the step.
            return Err(3);
        }
        Ok(())
    }

    fn log_calls(&self) -> usize {
        // Counted process-wide ([`Coupled::log_calls`] adds it once).
        0
    }
}

/// Messages of the FMI 3.0 FMUs that reached the `log` crate (the `fmi` crate's FMI 3.0
/// logger callback, module `fmu`), counted by [`CountingLogger`].
static FMU_MESSAGES: AtomicUsize = AtomicUsize::new(0);

/// A `log` logger that counts the FMUs' messages and does nothing else (no allocation, no
/// system call: it may run inside the filter).
struct CountingLogger;

impl log::Log for CountingLogger {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }

    fn log(&self, record: &log::Record<'_>) {
        if record.module_path() == Some("fmu") {
            FMU_MESSAGES.fetch_add(1, Ordering::AcqRel);
        }
    }

    fn flush(&self) {}
}

static COUNTING_LOGGER: CountingLogger = CountingLogger;

/// One connection group: the values from component `from` into component `to` (one get and
/// one set).
struct Transfer {
    from: usize,
    to: usize,
    from_vr: Vec<u32>,
    to_vr: Vec<u32>,
    values: [f64; 8],
}

/// A failed call in the loop, kept as plain data (no allocation inside the filter).
#[derive(Debug, Clone, Copy)]
struct Failed {
    step: usize,
    /// Index into [`Slave::FUNCTIONS`].
    function: usize,
    component: usize,
    status: u32,
}

/// The instances of one scenario, in `system.components` order, and every array the loop
/// passes.
struct Coupled<S> {
    instances: Vec<S>,
    transfers: Vec<Transfer>,
    algorithm: Algorithm,
    order: &'static [usize],
    plant: usize,
    plant_theta: [u32; 2],
    /// The trajectory's index and its reference outputs (`theta1_ref`, `theta2_ref`).
    reference: Option<(usize, [u32; 2])>,
    t: f64,
    step: usize,
}

fn failed(step: usize, function: usize, component: usize) -> impl Fn(u32) -> Failed {
    move |status| Failed {
        step,
        function,
        component,
        status,
    }
}

/// The scenario's parameters (its set, then its extra ones) as (component, value reference,
/// value).
fn parameters(sc: &Scenario) -> Vec<(usize, u32, Value)> {
    let system = sc.system;
    let set = sc.set.map(|n| {
        system
            .parameter_set(n)
            .unwrap_or_else(|| panic!("{}: no parameter set `{n}`", system.name))
    });
    set.map_or(&[][..], |s| s.values)
        .iter()
        .chain(sc.extra)
        .map(|p| {
            let (i, var) = system.parameter(p).unwrap_or_else(|e| panic!("{e}"));
            (i, var.value_reference, p.value)
        })
        .collect()
}

impl Coupled<Instance> {
    /// FMI 2.0: instantiates every component of `sc.system` from `libs` (same order), sets the
    /// scenario's parameters, initializes at t = 0 in the master's order.
    fn fmi2(sc: &Scenario, libs: &[Loaded], logging_on: bool) -> Coupled<Instance> {
        let mut instances: Vec<Instance> = sc
            .system
            .components
            .iter()
            .zip(libs)
            .map(|(c, (lib, guid, uri))| {
                lib.instantiate(&InstantiateArgs {
                    name: c.name,
                    guid,
                    resource_location: Some(uri),
                    visible: false,
                    logging_on,
                })
                .unwrap_or_else(|e| panic!("{e}"))
            })
            .collect();
        for (i, vr, value) in parameters(sc) {
            match value {
                Value::Integer(v) => instances[i].set_integer(&[vr], &[v]),
                Value::Real(v) => instances[i].set_real(&[vr], &[v]),
            }
            .unwrap_or_else(|e| panic!("{e}"));
        }
        for &i in gauss_seidel_order(instances.len()) {
            instances[i]
                .initialize(0.0)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        Coupled::resolve(sc, instances)
    }
}

impl Coupled<Fmi3Slave> {
    /// FMI 3.0: as [`Coupled::fmi2`], from the `fmi` crate's imports.
    fn fmi3(
        sc: &Scenario,
        imports: &[fmi::fmi3::import::Fmi3Import],
        logging_on: bool,
    ) -> Coupled<Fmi3Slave> {
        use fmi::fmi3::{Common as _, Fmi3Model as _, GetSet as _};
        let mut instances: Vec<Fmi3Slave> = sc
            .system
            .components
            .iter()
            .zip(imports)
            .map(|(c, import)| {
                Fmi3Slave(
                    import
                        .instantiate_cs(c.name, false, logging_on, false, false, &[])
                        .unwrap_or_else(|e| panic!("fmi3InstantiateCoSimulation({}): {e}", c.name)),
                )
            })
            .collect();
        for (i, vr, value) in parameters(sc) {
            let r = match value {
                Value::Integer(v) => instances[i].0.set_int32(&[vr], &[v]),
                Value::Real(v) => instances[i].0.set_float64(&[vr], &[v]),
            };
            assert_eq!(ok3(r), Ok(()), "{}: set {vr}", sc.name);
        }
        for &i in gauss_seidel_order(instances.len()) {
            let s = &mut instances[i].0;
            assert_eq!(ok3(s.enter_initialization_mode(None, 0.0, None)), Ok(()));
            assert_eq!(ok3(s.exit_initialization_mode()), Ok(()));
        }
        Coupled::resolve(sc, instances)
    }
}

impl<S: Slave> Coupled<S> {
    /// The connections of `sc.system` as transfers in the master's order (for each FMU of the
    /// Gauss-Seidel order, the values into it), and the variables the checks read.
    fn resolve(sc: &Scenario, instances: Vec<S>) -> Coupled<S> {
        let system = sc.system;
        let order = gauss_seidel_order(instances.len());
        let name = |i: usize| system.components[i].name;
        let mut transfers = Vec::new();
        for &to in order {
            for from in 0..instances.len() {
                let (from_vr, to_vr) = system
                    .refs_between(name(from), name(to))
                    .unwrap_or_else(|e| panic!("{e}"));
                if !from_vr.is_empty() {
                    assert!(from_vr.len() <= 8 && from_vr.len() == to_vr.len());
                    transfers.push(Transfer {
                        from,
                        to,
                        from_vr,
                        to_vr,
                        values: [0.0; 8],
                    });
                }
            }
        }
        let theta = system
            .refs_between("plant", "controller")
            .expect("the loop")
            .0;
        let reference = system.component_index("trajectory").map(|i| {
            let refs = system
                .refs_between("trajectory", "controller")
                .expect("the references")
                .0;
            (i, [refs[0], refs[1]])
        });
        Coupled {
            instances,
            transfers,
            algorithm: sc.algorithm,
            order,
            plant: system.component_index("plant").expect("plant"),
            plant_theta: [theta[0], theta[1]],
            reference,
            t: 0.0,
            step: 0,
        }
    }

    /// One communication step of [`H`]: the exchange of [`Algorithm`], then the step of
    /// every FMU in the Gauss-Seidel order (trajectory, controller, plant), as
    /// `scara_master`'s coupled master does. Allocates nothing.
    fn step(&mut self) -> Result<(), Failed> {
        let (instances, k) = (&mut self.instances, self.step);
        match self.algorithm {
            Algorithm::GaussSeidel => {
                for tr in &mut self.transfers {
                    let n = tr.from_vr.len();
                    instances[tr.from]
                        .get(&tr.from_vr, &mut tr.values[..n])
                        .map_err(failed(k, 0, tr.from))?;
                    instances[tr.to]
                        .set(&tr.to_vr, &tr.values[..n])
                        .map_err(failed(k, 1, tr.to))?;
                }
            }
            Algorithm::Jacobi => {
                for tr in &mut self.transfers {
                    let n = tr.from_vr.len();
                    instances[tr.from]
                        .get(&tr.from_vr, &mut tr.values[..n])
                        .map_err(failed(k, 0, tr.from))?;
                }
                for tr in &self.transfers {
                    let n = tr.from_vr.len();
                    instances[tr.to]
                        .set(&tr.to_vr, &tr.values[..n])
                        .map_err(failed(k, 1, tr.to))?;
                }
            }
        }
        for &i in self.order {
            instances[i].do_step(self.t, H).map_err(failed(k, 2, i))?;
        }
        self.step += 1;
        // The communication points as the master computes them: k h, no accumulation.
        self.t = self.step as f64 * H;
        Ok(())
    }

    /// The plant's `[theta1, theta2]` (rad).
    fn theta(&mut self) -> Result<[f64; 2], Failed> {
        let mut v = [0.0; 2];
        let (plant, vr) = (self.plant, self.plant_theta);
        self.instances[plant]
            .get(&vr, &mut v)
            .map_err(failed(self.step, 0, plant))?;
        Ok(v)
    }

    /// The trajectory's reference `[theta1_ref, theta2_ref]` (rad), if there is one.
    fn reference(&mut self) -> Result<Option<[f64; 2]>, Failed> {
        match self.reference {
            None => Ok(None),
            Some((i, vr)) => {
                let mut v = [0.0; 2];
                self.instances[i]
                    .get(&vr, &mut v)
                    .map_err(failed(self.step, 0, i))?;
                Ok(Some(v))
            }
        }
    }

    /// Calls of the master's logger with an FMU's message so far: the instances' logs (FMI
    /// 2.0), the process's count (FMI 3.0).
    fn log_calls(&self) -> usize {
        self.instances.iter().map(S::log_calls).sum::<usize>()
            + FMU_MESSAGES.load(Ordering::Acquire)
    }
}

// ---------------------------------------------------------------------------------------
// What the worker publishes: atomics only (no lock, no allocation inside the filter)
// ---------------------------------------------------------------------------------------

/// The outcome of one run of [`run_steps`], written by the worker, read by the main thread
/// after `done`.
#[derive(Debug, Default)]
struct Published {
    done: AtomicBool,
    steps: AtomicUsize,
    failed: AtomicBool,
    failed_step: AtomicUsize,
    failed_function: AtomicUsize,
    failed_component: AtomicUsize,
    failed_status: AtomicU32,
    /// The step after which θ was not finite (0: always finite).
    not_finite_step: AtomicUsize,
    /// f64 bits, indexed by [`THETA1`] … [`WARM_REF_MOVED`].
    values: [AtomicU64; 8],
    /// Calls of the master's logger in the run, the first and the last step that made one
    /// (`usize::MAX`: none).
    log_calls: AtomicUsize,
    first_log_step: AtomicUsize,
    last_log_step: AtomicUsize,
    /// Logging on: the same three of the unfiltered warm-up ([`WARM_UP`] steps).
    warm_log_calls: AtomicUsize,
    warm_first_log_step: AtomicUsize,
    warm_last_log_step: AtomicUsize,
    /// Faults of the stepping thread over the measured run.
    minor_faults: AtomicU64,
    major_faults: AtomicU64,
    /// Without the lock ([`Memory::Prefault`]): the mappings pre-faulted, their bytes, and
    /// the mappings the kernel refused to populate.
    prefaulted_mappings: AtomicUsize,
    prefaulted_bytes: AtomicU64,
    prefault_refused: AtomicUsize,
}

/// The plant's θ1 after the run (rad).
const THETA1: usize = 0;
/// The plant's θ2 after the run (rad).
const THETA2: usize = 1;
/// The trajectory's `theta1_ref` after the run (rad; NaN without a trajectory).
const REF1: usize = 2;
/// The trajectory's `theta2_ref` after the run (rad; NaN without a trajectory).
const REF2: usize = 3;
/// The largest |θ1 − θ1(0)| of the run (rad).
const MOVED: usize = 4;
/// The largest change of either reference from its value at the start (rad).
const REF_MOVED: usize = 5;
/// Logging on: [`MOVED`] of the unfiltered warm-up, which holds the motion.
const WARM_MOVED: usize = 6;
/// Logging on: [`REF_MOVED`] of the warm-up.
const WARM_REF_MOVED: usize = 7;

/// Logging on: the steps run (and their messages counted) before the filter: the first
/// second, which holds every first detection, the internal step at 0.1 s and the line's and
/// circle's motion.
const WARM_UP: usize = 1000;

fn ld(a: &AtomicUsize) -> usize {
    a.load(Ordering::Acquire)
}

fn st(a: &AtomicUsize, v: usize) {
    a.store(v, Ordering::Release);
}

impl Published {
    fn f64(&self, k: usize) -> f64 {
        f64::from_bits(self.values[k].load(Ordering::Acquire))
    }

    fn put(&self, k: usize, v: f64) {
        self.values[k].store(v.to_bits(), Ordering::Release);
    }

    fn failure(&self) -> Failed {
        Failed {
            step: ld(&self.failed_step),
            function: ld(&self.failed_function),
            component: ld(&self.failed_component),
            status: self.failed_status.load(Ordering::Acquire),
        }
    }

    fn fail(&self, f: Failed) {
        st(&self.failed_step, f.step);
        st(&self.failed_function, f.function);
        st(&self.failed_component, f.component);
        self.failed_status.store(f.status, Ordering::Release);
        self.failed.store(true, Ordering::Release);
    }
}

/// `count` steps of `c` with the in-memory bookkeeping the main thread checks, published in
/// `out`. Makes no allocation and no system call of its own (except the control's one).
fn run_steps<S: Slave>(c: &mut Coupled<S>, count: usize, mode: Mode, out: &Published) {
    if let Err(f) = run_steps_inner(c, count, mode, out) {
        out.fail(f);
    }
}

fn run_steps_inner<S: Slave>(
    c: &mut Coupled<S>,
    count: usize,
    mode: Mode,
    out: &Published,
) -> Result<(), Failed> {
    let theta0 = c.theta()?;
    let ref0 = c.reference()?;
    let (mut theta, mut reference) = (theta0, ref0);
    let (mut moved, mut ref_moved) = (0.0f64, 0.0f64);
    let mut logged = c.log_calls();
    let (mut first_log, mut last_log, mut log_calls) = (usize::MAX, usize::MAX, 0);
    for k in 0..count {
        if mode == Mode::ControlSystemCall && k == CONTROL_STEP {
            // The control's own system call (sched_yield).
            thread::yield_now();
        }
        c.step()?;
        theta = c.theta()?;
        if !(theta[0].is_finite() && theta[1].is_finite()) {
            st(&out.not_finite_step, c.step);
            break;
        }
        moved = moved.max((theta[0] - theta0[0]).abs());
        if let Some(r0) = ref0 {
            reference = c.reference()?;
            if let Some(r) = reference {
                ref_moved = ref_moved.max((r[0] - r0[0]).abs().max((r[1] - r0[1]).abs()));
            }
        }
        let now = c.log_calls();
        if now != logged {
            log_calls += now - logged;
            logged = now;
            if first_log == usize::MAX {
                first_log = c.step;
            }
            last_log = c.step;
        }
        out.steps.store(k + 1, Ordering::Release);
    }
    out.put(THETA1, theta[0]);
    out.put(THETA2, theta[1]);
    let r = reference.unwrap_or([f64::NAN; 2]);
    out.put(REF1, r[0]);
    out.put(REF2, r[1]);
    out.put(MOVED, moved);
    out.put(REF_MOVED, ref_moved);
    st(&out.log_calls, log_calls);
    st(&out.first_log_step, first_log);
    st(&out.last_log_step, last_log);
    Ok(())
}

/// A seccomp-BPF program that traps every system call: no rule, and `SECCOMP_RET_TRAP` for
/// whatever matches no rule, so for every call (the action on a match, which cannot happen,
/// must differ for `seccompiler`: killing the process). The program's architecture check
/// kills a call of another ABI.
fn trap_every_system_call() -> BpfProgram {
    SeccompFilter::new(
        BTreeMap::new(),
        SeccompAction::Trap,
        SeccompAction::KillProcess,
        TargetArch::x86_64,
    )
    .and_then(TryInto::try_into)
    .unwrap_or_else(|e| panic!("seccompiler: {e}"))
}

/// One FMU's library, GUID and resource URI (the child's main thread keeps the unzipped
/// archive).
type Loaded = (Library, String, String);

/// The stepping thread: `make` gives it the instances (FMI 2.0: made, set and initialized on
/// the child's main thread, as a real-time application prepares them before it hands them to
/// its real-time thread; FMI 3.0: made here, the `fmi` crate's instances being tied to their
/// thread), so that the first step on this thread is its first use of the step path. A
/// filtered worker never returns (ending a thread is a system call): it publishes `done` and
/// spins until the main thread ends the process.
fn worker<S: Slave>(
    make: impl FnOnce() -> Coupled<S>,
    mode: Mode,
    memory: Memory,
    out: Arc<Published>,
) {
    let mut c = make();
    match mode {
        Mode::Faults | Mode::ControlFaults => {
            if memory == Memory::Prefault {
                // Without the lock: every page the step path can touch, made present now
                // (the instances exist: FMI 3.0's were made just above), then this thread's
                // stack, before the first step.
                let p = prefault_mappings();
                touch_stack();
                st(&out.prefaulted_mappings, p.mappings);
                out.prefaulted_bytes.store(p.bytes, Ordering::Release);
                st(&out.prefault_refused, p.refused);
            }
            let mut fresh: Vec<u8> = Vec::new();
            if mode == Mode::ControlFaults {
                // Address space only (a fresh mapping: above malloc's largest mmap
                // threshold): its pages are first touched inside the measured run.
                fresh.reserve_exact(CONTROL_BYTES);
            }
            if let Err(f) = c.step() {
                out.fail(f);
                out.done.store(true, Ordering::Release);
                return;
            }
            let before = sys::thread_faults();
            run_steps(&mut c, STEPS, mode, &out);
            if mode == Mode::ControlFaults {
                fresh.resize(CONTROL_BYTES, 1);
            }
            let after = sys::thread_faults();
            std::hint::black_box(&fresh);
            out.minor_faults
                .store(after.minor - before.minor, Ordering::Release);
            out.major_faults
                .store(after.major - before.major, Ordering::Release);
            out.done.store(true, Ordering::Release);
            // Not filtered: the thread ends normally.
        }
        Mode::NoSystemCall | Mode::LoggingOn | Mode::ControlSystemCall => {
            if mode == Mode::LoggingOn {
                // The first second with logging on, unfiltered: what the FMUs log, and when.
                let warm = Published::default();
                run_steps(&mut c, WARM_UP, mode, &warm);
                if warm.failed.load(Ordering::Acquire) {
                    out.fail(warm.failure());
                    out.done.store(true, Ordering::Release);
                    return;
                }
                st(&out.warm_log_calls, ld(&warm.log_calls));
                st(&out.warm_first_log_step, ld(&warm.first_log_step));
                st(&out.warm_last_log_step, ld(&warm.last_log_step));
                out.put(WARM_MOVED, warm.f64(MOVED));
                out.put(WARM_REF_MOVED, warm.f64(REF_MOVED));
            }
            // Built before the filter (seccompiler allocates).
            let program = trap_every_system_call();
            seccompiler::apply_filter(&program)
                .unwrap_or_else(|e| panic!("seccompiler::apply_filter: {e}"));
            // From here on every system call of this thread raises SIGSYS.
            run_steps(&mut c, STEPS, mode, &out);
            out.done.store(true, Ordering::Release);
            loop {
                std::hint::spin_loop();
            }
        }
    }
}

/// What the child does about page faults before its worker steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Memory {
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` succeeded.
    Locked,
    /// `mlockall` failed with `EPERM` or `ENOMEM`: the worker pre-faults instead.
    Prefault,
    /// Neither (every mode but [`Mode::Faults`]; the fault control must see its faults).
    Untouched,
}

/// Mappings of `/proc/self/maps` never touched: the vDSO's data pages (some of them are not
/// backed, and reading them raises `SIGBUS`) and the legacy execute-only `[vsyscall]` page.
const SPECIAL_MAPPINGS: &[&str] = &["[vvar]", "[vvar_vclock]", "[vsyscall]"];

/// What [`prefault_mappings`] did.
#[derive(Debug, Default)]
struct Prefaulted {
    mappings: usize,
    bytes: u64,
    refused: usize,
}

/// Pre-faults, without `mlockall`, every page of every readable mapping of the process
/// (`/proc/self/maps`: the libraries' code and data, the heap, the thread stacks), except
/// [`SPECIAL_MAPPINGS`] and guard pages (`---p`): what `mlockall(MCL_CURRENT)` makes
/// present, without the lock. Private writable mappings are populated for writing
/// (`MADV_POPULATE_WRITE`: the copy-on-write broken now, as a write fault would, contents
/// unchanged), the others for reading (`MADV_POPULATE_READ`); a mapping the kernel refuses
/// (a file mapping past its file's end, a device mapping) is counted and left alone. Linux
/// 5.14 or later; on an older kernel every mapping is refused, and the child fails saying so.
fn prefault_mappings() -> Prefaulted {
    let maps = std::fs::read_to_string("/proc/self/maps").expect("/proc/self/maps");
    let mut p = Prefaulted::default();
    for line in maps.lines() {
        // `start-end perms offset dev inode [name]`, the addresses in hexadecimal.
        let fields: Vec<&str> = line.split_whitespace().collect();
        let (range, perms) = match fields[..] {
            [range, perms, ..] => (range, perms.as_bytes()),
            _ => panic!("/proc/self/maps: `{line}`"),
        };
        let name = fields.get(5).copied().unwrap_or("");
        if perms.first() != Some(&b'r') || SPECIAL_MAPPINGS.contains(&name) {
            continue;
        }
        let (start, end) = range
            .split_once('-')
            .and_then(|(a, b)| {
                Some((
                    usize::from_str_radix(a, 16).ok()?,
                    usize::from_str_radix(b, 16).ok()?,
                ))
            })
            .unwrap_or_else(|| panic!("/proc/self/maps: `{line}`"));
        let write = perms.get(1) == Some(&b'w') && perms.get(3) == Some(&b'p');
        match sys::populate(start, end - start, write) {
            Ok(()) => {
                p.mappings += 1;
                p.bytes += (end - start) as u64;
            }
            Err(_) => p.refused += 1,
        }
    }
    assert!(
        p.mappings > 0,
        "madvise(MADV_POPULATE_READ/WRITE) refused every mapping ({} of them): Linux 5.14 or \
         later is needed to pre-fault without mlockall",
        p.refused
    );
    p
}

/// Bytes of stack [`touch_stack`] writes: far more than a step uses.
const STACK_BYTES: usize = 256 << 10;

/// Writes [`STACK_BYTES`] of a local array, so that the calling thread's stack pages down to
/// that depth are present before its first step (what `MCL_FUTURE` does for a thread's stack
/// mapped after `mlockall`).
#[inline(never)]
fn touch_stack() {
    let mut stack = [0u8; STACK_BYTES];
    std::hint::black_box(&mut stack);
}

/// Bytes the fault control touches for the first time inside its measured run (64 MiB:
/// 16384 pages of 4 KiB, fewer faults if transparent huge pages back them).
const CONTROL_BYTES: usize = 64 << 20;

// ---------------------------------------------------------------------------------------
// The one `unsafe` of this file: the SIGSYS handler and two plain system calls
// ---------------------------------------------------------------------------------------

#[allow(unsafe_code)]
mod sys {
    //! Safety argument. `install_sigsys_handler` passes `sigaction` a zeroed, then filled
    //! `struct sigaction` (a C struct for which all-zero is valid) and a handler of the
    //! `SA_SIGINFO` signature. The handler reads the `siginfo_t` the kernel passes for
    //! `SA_SIGINFO`, valid for the call; for a `SIGSYS` of seccomp (`si_code ==
    //! SYS_SECCOMP`) its union holds `_sigsys`, whose layout on x86_64 is [`SigSys`]
    //! (`<asm-generic/siginfo.h>`: three `int`s, padding to 8, then `_call_addr`, `_syscall`,
    //! `_arch`). It only stores to atomics and spins: async-signal-safe, and it never
    //! returns, since `rt_sigreturn` would be trapped again. `getrusage`, `mlockall`,
    //! `setrlimit`, `capget` and `capset` get valid arguments (who and a `rusage` to fill;
    //! flags; a resource and an `rlimit`; the kernel's `__user_cap_header_struct` and two
    //! `__user_cap_data_struct`s of version 3, [`CapHeader`] and [`CapData`]). `madvise` with
    //! `MADV_POPULATE_READ`/`WRITE` only faults pages in (contents unchanged) and fails with
    //! an error, not a signal, for a range it cannot populate or that is not mapped.

    use std::ffi::{c_int, c_void};
    use std::mem::MaybeUninit;
    use std::sync::atomic::{AtomicI64, AtomicU32, AtomicUsize, Ordering};

    /// The number of the first trapped system call (-1: none yet).
    pub(super) static SYSCALL: AtomicI64 = AtomicI64::new(-1);
    /// The address of the instruction after it.
    pub(super) static CALL_ADDRESS: AtomicUsize = AtomicUsize::new(0);
    /// Its `si_code` (`SYS_SECCOMP` = 1 for a call the filter trapped) and `si_arch`
    /// (`AUDIT_ARCH_X86_64` = 0xc000003e).
    pub(super) static CODE: AtomicI64 = AtomicI64::new(0);
    pub(super) static ARCH: AtomicU32 = AtomicU32::new(0);

    /// `siginfo_t` of a seccomp `SIGSYS` on x86_64.
    #[repr(C)]
    struct SigSys {
        _signo: c_int,
        _errno: c_int,
        code: c_int,
        _pad: c_int,
        call_addr: *mut c_void,
        syscall: c_int,
        arch: u32,
    }

    extern "C" fn on_sigsys(_signal: c_int, info: *mut libc::siginfo_t, _context: *mut c_void) {
        // SAFETY: the module's argument (SA_SIGINFO: `info` is valid; SIGSYS: `_sigsys`).
        let info = unsafe { &*info.cast::<SigSys>() };
        CALL_ADDRESS.store(info.call_addr as usize, Ordering::Release);
        CODE.store(i64::from(info.code), Ordering::Release);
        ARCH.store(info.arch, Ordering::Release);
        SYSCALL.store(i64::from(info.syscall), Ordering::Release);
        loop {
            std::hint::spin_loop();
        }
    }

    /// Installs [`on_sigsys`] for `SIGSYS` (process-wide; before any filter).
    pub(super) fn install_sigsys_handler() {
        // SAFETY: the module's argument.
        let r = unsafe {
            let mut action: libc::sigaction = MaybeUninit::zeroed().assume_init();
            action.sa_sigaction = on_sigsys as *const () as usize;
            action.sa_flags = libc::SA_SIGINFO;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(libc::SIGSYS, &action, std::ptr::null_mut())
        };
        assert_eq!(
            r,
            0,
            "sigaction(SIGSYS): {}",
            std::io::Error::last_os_error()
        );
    }

    /// `mlockall(MCL_CURRENT | MCL_FUTURE)`: every page mapped now resident and locked, and
    /// every page mapped later locked when it is mapped (docs/realtime.md's recipe).
    pub(super) fn lock_all_memory() -> std::io::Result<()> {
        // SAFETY: the module's argument.
        let r = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
        if r == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error())
        }
    }

    /// `madvise(MADV_POPULATE_WRITE)` (`write`) or `MADV_POPULATE_READ` over `len` bytes at
    /// `start` (page-aligned, from `/proc/self/maps`): every page present, as if each had
    /// been written or read once.
    pub(super) fn populate(start: usize, len: usize, write: bool) -> std::io::Result<()> {
        let advice = if write {
            libc::MADV_POPULATE_WRITE
        } else {
            libc::MADV_POPULATE_READ
        };
        // SAFETY: the module's argument.
        let r = unsafe { libc::madvise(start as *mut c_void, len, advice) };
        if r == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error())
        }
    }

    /// `struct __user_cap_header_struct` (`<linux/capability.h>`).
    #[repr(C)]
    struct CapHeader {
        version: u32,
        pid: c_int,
    }

    /// `struct __user_cap_data_struct` (`<linux/capability.h>`).
    #[repr(C)]
    #[derive(Clone, Copy)]
    struct CapData {
        effective: u32,
        permitted: u32,
        inheritable: u32,
    }

    /// `_LINUX_CAPABILITY_VERSION_3`: two [`CapData`], capabilities 0-31 and 32-63.
    const CAPABILITY_VERSION_3: u32 = 0x2008_0522;
    /// `CAP_IPC_LOCK`, the capability that exempts `mlock` from `RLIMIT_MEMLOCK`.
    const CAP_IPC_LOCK: u32 = 14;

    /// Makes `mlockall` fail as it does for an ordinary user: `CAP_IPC_LOCK` dropped from the
    /// calling thread's effective and permitted sets (`capset`; capabilities are per thread,
    /// and the caller is the one that locks), and `RLIMIT_MEMLOCK` set to 0 (soft and hard,
    /// for the process). Both only lower privileges, which any process may do.
    pub(super) fn forbid_memory_locking() {
        let mut header = CapHeader {
            version: CAPABILITY_VERSION_3,
            pid: 0,
        };
        let mut data = [CapData {
            effective: 0,
            permitted: 0,
            inheritable: 0,
        }; 2];
        // SAFETY: the module's argument.
        let r = unsafe { libc::syscall(libc::SYS_capget, &mut header, data.as_mut_ptr()) };
        assert_eq!(r, 0, "capget: {}", std::io::Error::last_os_error());
        data[0].effective &= !(1 << CAP_IPC_LOCK);
        data[0].permitted &= !(1 << CAP_IPC_LOCK);
        // SAFETY: the module's argument.
        let r = unsafe { libc::syscall(libc::SYS_capset, &mut header, data.as_ptr()) };
        assert_eq!(r, 0, "capset: {}", std::io::Error::last_os_error());
        let none = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: the module's argument.
        let r = unsafe { libc::setrlimit(libc::RLIMIT_MEMLOCK, &none) };
        assert_eq!(
            r,
            0,
            "setrlimit(RLIMIT_MEMLOCK, 0): {}",
            std::io::Error::last_os_error()
        );
    }

    /// Page faults of the calling thread so far.
    #[derive(Debug, Clone, Copy)]
    pub(super) struct Faults {
        pub(super) minor: u64,
        pub(super) major: u64,
    }

    /// `getrusage(RUSAGE_THREAD)`: the calling thread's minor and major faults.
    pub(super) fn thread_faults() -> Faults {
        let mut usage = MaybeUninit::<libc::rusage>::zeroed();
        // SAFETY: the module's argument.
        let r = unsafe { libc::getrusage(libc::RUSAGE_THREAD, usage.as_mut_ptr()) };
        assert_eq!(r, 0, "getrusage: {}", std::io::Error::last_os_error());
        // SAFETY: filled by getrusage (and zeroed before).
        let usage = unsafe { usage.assume_init() };
        Faults {
            minor: usage.ru_minflt as u64,
            major: usage.ru_majflt as u64,
        }
    }
}

// ---------------------------------------------------------------------------------------
// The child
// ---------------------------------------------------------------------------------------

/// What the child prints on success, checked by the parent (a filter that matched no test
/// would pass with nothing run).
const CHILD_OK: &str = "realtime child ok:";

/// The FMI version a child runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    /// The `linux64` libraries of `target/fmu/*.fmu`, through `fmi2-loader`.
    Fmi2,
    /// The `x86_64-linux` libraries of `target/fmu/fmi3/*.fmu`, through the `fmi` crate.
    Fmi3,
}

impl Version {
    const ALL: [Version; 2] = [Version::Fmi2, Version::Fmi3];

    fn name(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmi2",
            Version::Fmi3 => "fmi3",
        }
    }

    fn parse(s: &str) -> Version {
        Version::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .unwrap_or_else(|| panic!("no version `{s}`"))
    }

    fn functions(self) -> [&'static str; 3] {
        match self {
            Version::Fmi2 => <Instance as Slave>::FUNCTIONS,
            Version::Fmi3 => <Fmi3Slave as Slave>::FUNCTIONS,
        }
    }
}

/// What a child runs: `<mode>:<version>:<scenario>`.
#[derive(Debug, Clone, Copy)]
struct Spec {
    mode: Mode,
    version: Version,
    scenario: &'static Scenario,
}

impl Spec {
    fn name(&self) -> String {
        format!(
            "{}:{}:{}",
            self.mode.name(),
            self.version.name(),
            self.scenario.name
        )
    }

    fn parse(s: &str) -> Spec {
        let parts: Vec<&str> = s.split(':').collect();
        let [mode, version, scenario_name] = parts[..] else {
            panic!("{CHILD_ENV} = `{s}`: expected <mode>:<version>:<scenario>");
        };
        Spec {
            mode: Mode::parse(mode),
            version: Version::parse(version),
            scenario: scenario(scenario_name),
        }
    }
}

/// The child process of the tests below: runs `SCARA_REALTIME_CHILD =
/// <mode>:<version>:<scenario>`. Not a test of its own (ignored; the parents run it with
/// `--include-ignored`).
#[test]
#[ignore = "the child process of the real-time tests, run by them with SCARA_REALTIME_CHILD"]
fn child() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let spec = Spec::parse(&spec);
    let sc = spec.scenario;
    let logging_on = spec.mode == Mode::LoggingOn;
    let out = Arc::new(Published::default());
    let shared = Arc::clone(&out);
    let thread_name = spec.name();
    // The archives as they are (the parent built them if needed), unzipped into directories
    // this function keeps (and removes at its end; the worker never ends).
    let (keep, handle, memory): (Box<dyn std::any::Any>, _, _) = match spec.version {
        Version::Fmi2 => {
            let fmus: Vec<Fmu> = sc
                .system
                .components
                .iter()
                .map(|c| Fmu::load(fmu_path(c.fmu.id())).unwrap_or_else(|e| panic!("{e}")))
                .collect();
            let libs: Vec<Loaded> = fmus
                .iter()
                .map(|f| {
                    let so = f.shared_library().unwrap_or_else(|e| panic!("{e}"));
                    let lib = Library::load(&so).unwrap_or_else(|e| panic!("{e}"));
                    (lib, f.model_description().guid.clone(), f.resource_uri())
                })
                .collect();
            let coupled = Coupled::fmi2(sc, &libs, logging_on);
            let memory = prepare(spec.mode);
            let handle = thread::Builder::new()
                .name(thread_name)
                .spawn(move || worker(move || coupled, spec.mode, memory, shared))
                .expect("spawn");
            (Box::new(fmus), handle, memory)
        }
        Version::Fmi3 => {
            log::set_logger(&COUNTING_LOGGER).expect("the only logger");
            log::set_max_level(log::LevelFilter::Trace);
            let imports: Arc<Vec<fmi::fmi3::import::Fmi3Import>> = Arc::new(
                sc.system
                    .components
                    .iter()
                    .map(|c| {
                        let path = fmu_path_version(c.fmu.id(), FmiVersion::V3);
                        fmi::import::from_path(&path)
                            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
                    })
                    .collect(),
            );
            let theirs = Arc::clone(&imports);
            let memory = prepare(spec.mode);
            let handle = thread::Builder::new()
                .name(thread_name)
                .spawn(move || {
                    let make = move || {
                        let c = Coupled::fmi3(sc, &theirs, logging_on);
                        // The instances keep their libraries loaded; the unzipped
                        // directories are the main thread's.
                        drop(theirs);
                        c
                    };
                    worker(make, spec.mode, memory, shared)
                })
                .expect("spawn");
            (Box::new(imports), handle, memory)
        }
    };
    let start = Instant::now();
    loop {
        let nr = sys::SYSCALL.load(Ordering::Acquire);
        if nr >= 0 {
            let name = syscalls::Sysno::new(nr as usize).map_or("unknown", |s| s.name());
            panic!(
                "{}: system call {name} (number {nr}, si_code {}, arch {:#x}) at address {:#x}, \
                 after {} steps of the filtered run",
                spec.name(),
                sys::CODE.load(Ordering::Acquire),
                sys::ARCH.load(Ordering::Acquire),
                sys::CALL_ADDRESS.load(Ordering::Acquire),
                ld(&out.steps)
            );
        }
        if out.done.load(Ordering::Acquire) {
            break;
        }
        if handle.is_finished() {
            // The worker ended without `done`: it panicked before any filter.
            if let Err(e) = handle.join() {
                std::panic::resume_unwind(e);
            }
            panic!("{}: the worker ended without its outcome", spec.name());
        }
        assert!(
            start.elapsed() < CHILD_TIMEOUT,
            "{}: the worker did not finish",
            spec.name()
        );
        thread::sleep(Duration::from_millis(1));
    }
    check_outcome(&spec, &out, memory);
    drop(keep);
}

/// What the child does before it starts the worker: the SIGSYS handler, and for the fault
/// run the docs' recipe, `mlockall(MCL_CURRENT | MCL_FUTURE)` (the libraries loaded, the FMI
/// 2.0 instances made; the worker's stack, mapped after it, is locked when it is mapped).
/// If `mlockall` fails with `EPERM` or `ENOMEM` (no `CAP_IPC_LOCK`, `RLIMIT_MEMLOCK` smaller
/// than the process: an ordinary user; or made to fail by [`NO_MLOCK_ENV`]), one line on
/// stderr says so and the worker pre-faults instead. The fault control runs with neither, so
/// that its fresh pages fault.
fn prepare(mode: Mode) -> Memory {
    sys::install_sigsys_handler();
    if mode != Mode::Faults {
        return Memory::Untouched;
    }
    if std::env::var_os(NO_MLOCK_ENV).is_some_and(|v| v == "1") {
        sys::forbid_memory_locking();
    }
    match sys::lock_all_memory() {
        Ok(()) => Memory::Locked,
        Err(e) if matches!(e.raw_os_error(), Some(libc::EPERM | libc::ENOMEM)) => {
            eprintln!(
                "realtime child: mlockall(MCL_CURRENT | MCL_FUTURE) failed ({e}; it needs \
                 CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process's size): pre-faulting \
                 instead (every readable mapping of /proc/self/maps, {} KiB of the worker's \
                 stack)",
                STACK_BYTES >> 10
            );
            Memory::Prefault
        }
        Err(e) => panic!("mlockall(MCL_CURRENT | MCL_FUTURE): {e}"),
    }
}

/// Every call of the run returned OK and θ stayed finite.
fn check_calls(spec: &Spec, out: &Published) {
    let who = spec.name();
    if out.failed.load(Ordering::Acquire) {
        let f = out.failure();
        let component = spec.scenario.system.components[f.component].name;
        panic!(
            "{who}: {component} {} returned status {} (1 Warning, 2 Discard, 3 Error, 4 Fatal) \
             at step {}",
            spec.version.functions()[f.function],
            f.status,
            f.step
        );
    }
    assert_eq!(
        ld(&out.not_finite_step),
        0,
        "{who}: θ not finite after this step"
    );
}

/// The run's own checks: every call fmi2OK, θ finite, the goal reached, the robot moved, and
/// what the mode measures.
fn check_outcome(spec: &Spec, out: &Published, memory: Memory) {
    let (sc, mode, who) = (spec.scenario, spec.mode, spec.name());
    check_calls(spec, out);
    assert_eq!(ld(&out.steps), STEPS, "{who}: steps run");
    let theta = [out.f64(THETA1), out.f64(THETA2)];
    // The motion (logging on: mostly in the warm-up; the values are 0 otherwise).
    let moved = out.f64(MOVED).max(out.f64(WARM_MOVED));
    let ref_moved = out.f64(REF_MOVED).max(out.f64(WARM_REF_MOVED));
    let goal = match sc.goal {
        Goal::InternalStep => {
            let controller = sc.system.component("controller").expect("controller");
            let start = |n: &str| match controller.variable(n).map(|v| &v.ty) {
                Some(model_description::VarType::Real { start: Some(s), .. }) => *s,
                other => panic!("controller.{n}: {other:?}"),
            };
            let target = [start("step_theta1"), start("step_theta2")];
            assert!(
                moved > 0.5 * target[0].abs(),
                "{who}: the robot did not move (largest |Δθ1| {moved})"
            );
            target
        }
        Goal::Trajectory => {
            assert!(
                ref_moved > 0.05 && moved > 0.01,
                "{who}: the reference or the robot did not move ({ref_moved}, {moved})"
            );
            [out.f64(REF1), out.f64(REF2)]
        }
    };
    for i in 0..2 {
        assert!(
            (theta[i] - goal[i]).abs() < 1e-3,
            "{who}: θ{} = {} after {} s, expected {} (the goal of the run)",
            i + 1,
            theta[i],
            STEPS as f64 * H,
            goal[i]
        );
    }
    let log_calls = ld(&out.log_calls);
    let minor = out.minor_faults.load(Ordering::Acquire);
    let major = out.major_faults.load(Ordering::Acquire);
    match mode {
        Mode::NoSystemCall | Mode::Faults => {
            assert_eq!(
                log_calls,
                0,
                "{who}: logging off, but the master's logger was called {log_calls} times \
                 (first at step {}, last at step {})",
                ld(&out.first_log_step),
                ld(&out.last_log_step)
            );
        }
        Mode::LoggingOn => {
            assert_eq!(
                log_calls,
                0,
                "{who}: logging on: the master's logger was called {log_calls} times in the \
                 steps after the first second (first at step {}, last at step {})",
                ld(&out.first_log_step),
                ld(&out.last_log_step)
            );
        }
        Mode::ControlSystemCall | Mode::ControlFaults => {}
    }
    if mode == Mode::Faults {
        assert_eq!(
            (minor, major),
            (0, 0),
            "{who}: page faults (minor, major) in {STEPS} steps after the first"
        );
    }
    let warm = |a: &AtomicUsize| match ld(a) {
        usize::MAX => "-".to_owned(),
        n => n.to_string(),
    };
    let memory = match memory {
        Memory::Locked => "; memory locked".to_owned(),
        Memory::Prefault => format!(
            "; memory pre-faulted ({} mappings, {:.1} MiB; {} refused by the kernel)",
            ld(&out.prefaulted_mappings),
            out.prefaulted_bytes.load(Ordering::Acquire) as f64 / f64::from(1 << 20),
            ld(&out.prefault_refused)
        ),
        Memory::Untouched => String::new(),
    };
    let logging = if mode == Mode::LoggingOn {
        format!(
            "; in the first {WARM_UP} steps {} logger calls (steps {} to {})",
            ld(&out.warm_log_calls),
            warm(&out.warm_first_log_step),
            warm(&out.warm_last_log_step)
        )
    } else {
        String::new()
    };
    println!(
        "{CHILD_OK} {who}: {STEPS} steps; θ = ({:.6}, {:.6}) rad; logger calls \
         {log_calls}; faults minor {minor} major {major}{memory}{logging}",
        theta[0], theta[1],
    );
}

// ---------------------------------------------------------------------------------------
// The parent tests
// ---------------------------------------------------------------------------------------

/// Runs `spec` in a child process (this test binary, its `child` test).
fn run_child(spec: &Spec) -> Output {
    run_child_with(spec, &[])
}

/// [`run_child`] with extra environment variables.
fn run_child_with(spec: &Spec, env: &[(&str, &str)]) -> Output {
    let exe = std::env::current_exe().expect("current_exe");
    Command::new(exe)
        .args(["--exact", "child", "--include-ignored", "--nocapture"])
        .args(["--test-threads", "1"])
        .env(CHILD_ENV, spec.name())
        .envs(env.iter().copied())
        .output()
        .expect("run the child")
}

/// The child's output, for messages.
fn show(o: &Output) -> String {
    format!(
        "status {}\n--- stdout\n{}--- stderr\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The child's success line (it ran, passed, and printed what it measured).
fn child_passed(spec: &Spec) -> String {
    child_passed_with(spec, &[]).0
}

/// [`child_passed`] with extra environment variables; also the child's stderr.
fn child_passed_with(spec: &Spec, env: &[(&str, &str)]) -> (String, String) {
    let o = run_child_with(spec, env);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let want = format!("{CHILD_OK} {}:", spec.name());
    // libtest prints `test child ... ` before the child's own line.
    let line = stdout
        .lines()
        .find_map(|l| l.find(&want).map(|at| l[at..].to_owned()));
    match (o.status.success(), line) {
        (true, Some(l)) => (l, String::from_utf8_lossy(&o.stderr).into_owned()),
        _ => panic!("{} failed:\n{}", spec.name(), show(&o)),
    }
}

/// Both versions' archives, built if missing or stale (`cargo xtask fmu`), before any child.
fn archives() {
    for version in [FmiVersion::V2, FmiVersion::V3] {
        ensure_fmus_version(version).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// `mode` for every scenario in both versions, one child each; the children's lines.
fn every_scenario(mode: Mode) {
    every_scenario_with(mode, &[]);
}

/// [`every_scenario`] with extra environment variables for the children: their lines, and
/// the lines of their stderr (printed too) that start with `realtime child:`.
fn every_scenario_with(mode: Mode, env: &[(&str, &str)]) -> Vec<(String, Vec<String>)> {
    archives();
    let mut lines = Vec::new();
    for version in Version::ALL {
        for scenario in SCENARIOS {
            let spec = Spec {
                mode,
                version,
                scenario,
            };
            let (line, stderr) = child_passed_with(&spec, env);
            let notes: Vec<String> = stderr
                .lines()
                .filter(|l| l.starts_with("realtime child:"))
                .map(str::to_owned)
                .collect();
            for n in &notes {
                println!("{}: {n}", spec.name());
            }
            println!("{line}");
            lines.push((line, notes));
        }
    }
    lines
}

/// The filtered run of every scenario: no system call in 10⁵ coupled steps from the first
/// step on, no call of the master's logger with logging off.
#[test]
fn no_system_call_in_any_mode() {
    every_scenario(Mode::NoSystemCall);
}

/// Logging on, all categories: what the FMUs log in the first second is printed; the 10⁵
/// steps after it call neither the logger nor the kernel.
#[test]
fn logging_on_logs_nothing_in_a_normal_step() {
    every_scenario(Mode::LoggingOn);
}

/// No page fault of the stepping thread in 10⁵ steps after the first, each scenario in a
/// fresh process: with the memory locked if the user may (root, `CAP_IPC_LOCK`, a large
/// `RLIMIT_MEMLOCK`), pre-faulted otherwise (the line of each child says which).
#[test]
fn no_page_fault_after_the_first_step() {
    every_scenario(Mode::Faults);
}

/// The same without the lock, whoever runs it: each child drops `CAP_IPC_LOCK` and sets
/// `RLIMIT_MEMLOCK` to 0 ([`NO_MLOCK_ENV`]), so `mlockall` fails with `EPERM`; the child must
/// say so, pre-fault, and take no fault in 10⁵ steps after the first.
#[test]
fn no_page_fault_without_mlockall() {
    for (line, notes) in every_scenario_with(Mode::Faults, &[(NO_MLOCK_ENV, "1")]) {
        assert!(
            line.contains("; memory pre-faulted ("),
            "the child did not pre-fault: {line}"
        );
        assert!(
            notes.len() == 1
                && notes[0].contains(
                    "mlockall(MCL_CURRENT | MCL_FUTURE) failed (Operation not \
                                      permitted"
                ),
            "the child did not say that mlockall failed with EPERM: {notes:?}"
        );
    }
}

/// Control: a system call of the test's own inside the filtered run fails the child, which
/// names it, in both versions.
#[test]
fn the_filter_names_a_system_call() {
    archives();
    for version in Version::ALL {
        let spec = Spec {
            mode: Mode::ControlSystemCall,
            version,
            scenario: scenario("imc"),
        };
        let o = run_child(&spec);
        let all = show(&o);
        assert!(!o.status.success(), "the control child passed:\n{all}");
        assert!(
            all.contains("system call sched_yield")
                && all.contains(&format!("after {CONTROL_STEP} steps")),
            "the control child did not name its sched_yield:\n{all}"
        );
    }
}

/// Control: pages first touched inside the measured run are counted.
#[test]
fn the_fault_counter_counts() {
    archives();
    let spec = Spec {
        mode: Mode::ControlFaults,
        version: Version::Fmi2,
        scenario: scenario("imc"),
    };
    let line = child_passed(&spec);
    let minor: u64 = line
        .split("faults minor ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no fault count in {line}"));
    assert!(
        minor > 0,
        "no minor fault for {CONTROL_BYTES} fresh bytes: {line}"
    );
}

// ---------------------------------------------------------------------------------------
// No lock: the shipped sources and the packaged libraries' imports
// ---------------------------------------------------------------------------------------

/// Identifiers that name a lock, a lazy or once-only initialisation (a lock inside), a
/// thread-local (a lazily allocated TLS block in a `dlopen`ed library, a destructor
/// registered on first use), the environment, the standard streams (each behind a lock), the
/// clock, threads, files, processes, the panic hook (a lock), or a randomly seeded hash map
/// (`getrandom` on first use): what may make a system call or take a lock.
const SUSPECT: &[&str] = &[
    "Mutex",
    "RwLock",
    "Condvar",
    "Barrier",
    "Once",
    "OnceLock",
    "OnceCell",
    "LazyLock",
    "LazyCell",
    "lazy_static",
    "thread_local",
    "mpsc",
    "park",
    "spawn",
    "sleep",
    "thread",
    "stdout",
    "stderr",
    "stdin",
    "println",
    "eprintln",
    "print",
    "eprint",
    "dbg",
    "env",
    "Instant",
    "SystemTime",
    "fs",
    "File",
    "process",
    "set_hook",
    "take_hook",
    "HashMap",
    "HashSet",
    "RandomState",
];

/// The places in the shipped sources where a [`SUSPECT`] identifier is allowed, each with
/// why it is not on a step path: (file, identifier, reason).
const JUSTIFIED: &[(&str, &str, &str)] = &[(
    "model-description/src/write.rs",
    "HashSet",
    "the modelDescription.xml writer's duplicate checks: run by the build (cargo xtask fmu) \
     and the tests, never by an FMU",
)];

/// The shipped crates' source folders: the export layers, the model-description types, the
/// robot, and every registered FMU's folder (its cdylib crate, its library crate, its FMI 3.0
/// crate), without their `tests/` folders.
fn shipped_sources() -> Vec<PathBuf> {
    let root = integration_tests::archive::workspace_root();
    let mut dirs: Vec<PathBuf> = [
        "fmi2-export",
        "fmi3-export",
        "model-description",
        "scara-robot",
    ]
    .iter()
    .map(|d| root.join(d).join("src"))
    .collect();
    for f in scara_master::archive::FMUS {
        let folder = root.join(f.folder);
        dirs.push(folder.join("src"));
        dirs.push(folder.join("fmi3").join("src"));
        dirs.push(folder.join(f.library_crate().replace('_', "-")).join("src"));
    }
    let mut files = Vec::new();
    for d in dirs {
        assert!(d.is_dir(), "{} is not a folder", d.display());
        collect_rs(&d, &mut files);
    }
    files.sort();
    files
}

fn collect_rs(dir: &std::path::Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.expect("dir entry").path();
        if p.is_dir() {
            collect_rs(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The [`SUSPECT`] identifiers of `tokens` with their line, outside `#[cfg(test)]` items
/// (unit tests) and outside `env!` (read at compile time). Comments are not tokens; doc
/// comments are string literals of `#[doc]` attributes.
fn suspects(tokens: proc_macro2::TokenStream, found: &mut Vec<(usize, String)>) {
    use proc_macro2::{Delimiter, TokenTree};
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    let mut i = 0;
    while i < tokens.len() {
        match &tokens[i] {
            TokenTree::Punct(p) if p.as_char() == '#' => {
                if let Some(TokenTree::Group(g)) = tokens.get(i + 1)
                    && g.delimiter() == Delimiter::Bracket
                    && g.stream().to_string().replace(' ', "") == "cfg(test)"
                {
                    // Skip the attribute and its item: up to its body or its `;`.
                    i += 2;
                    while i < tokens.len() {
                        match &tokens[i] {
                            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => break,
                            TokenTree::Punct(p) if p.as_char() == ';' => break,
                            _ => i += 1,
                        }
                    }
                    i += 1;
                    continue;
                }
                i += 1;
            }
            TokenTree::Ident(id) => {
                let name = id.to_string();
                let compile_time = name == "env"
                    && matches!(tokens.get(i + 1), Some(TokenTree::Punct(p)) if p.as_char() == '!');
                if SUSPECT.contains(&name.as_str()) && !compile_time {
                    found.push((id.span().start().line, name));
                }
                i += 1;
            }
            TokenTree::Group(g) => {
                suspects(g.stream(), found);
                i += 1;
            }
            _ => i += 1,
        }
    }
}

/// No lock primitive (nor anything else of [`SUSPECT`]) in the shipped sources, except the
/// [`JUSTIFIED`] places, each of which must still be there.
#[test]
fn no_lock_primitive_in_the_shipped_sources() {
    let root = integration_tests::archive::workspace_root();
    let files = shipped_sources();
    assert!(files.len() > 20, "only {} source files found", files.len());
    let mut unexplained = Vec::new();
    let mut used = vec![false; JUSTIFIED.len()];
    for file in &files {
        let rel = file
            .strip_prefix(&root)
            .unwrap_or(file)
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let tokens: proc_macro2::TokenStream = text
            .parse()
            .unwrap_or_else(|e| panic!("{rel}: cannot tokenize: {e:?}"));
        let mut found = Vec::new();
        suspects(tokens, &mut found);
        for (line, name) in found {
            match JUSTIFIED
                .iter()
                .position(|(f, n, _)| *f == rel && *n == name)
            {
                Some(k) => used[k] = true,
                None => unexplained.push(format!("{rel}:{line}: {name}")),
            }
        }
    }
    assert!(
        unexplained.is_empty(),
        "lock primitives, lazy initialisation, thread-locals, environment, streams, clocks, \
         files or seeded hash maps in the shipped sources (remove them from the step paths, \
         or justify the place in JUSTIFIED, docs/realtime.md):\n{}",
        unexplained.join("\n")
    );
    let stale: Vec<_> = JUSTIFIED
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|((f, n, _), _)| format!("{f}: {n}"))
        .collect();
    assert!(
        stale.is_empty(),
        "JUSTIFIED entries no longer needed: {stale:?}"
    );
}

/// Why the packaged libraries may import a function: what it serves, and whether it can
/// reach a lock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Import {
    /// No lock, no system call on any path the FMUs take (memory, strings, maths, TLS
    /// access, start-up).
    Plain,
    /// Used only off the step paths (instantiation, errors, panics, the unwinder, std's
    /// thread-local destructors); may make system calls there.
    OffStepPath,
    /// Can take a lock: `syscall` is how std's futex-based `Mutex`, `Once`, `ReentrantLock`
    /// (stderr) and thread parking wait and wake. Only off the step paths (a panic's message,
    /// a `Once`): an uncontended std lock makes no system call, a contended one a `futex`,
    /// which `no_system_call_in_any_mode` would name.
    Lock,
}

/// Every dynamic import of the packaged FMI 2.0 and FMI 3.0 libraries, justified.
const IMPORTS: &[(&str, Import)] = &[
    // C runtime of a shared library (weak references, start-up and unloading).
    ("__cxa_finalize", Import::Plain),
    ("__gmon_start__", Import::Plain),
    ("_ITM_deregisterTMCloneTable", Import::Plain),
    ("_ITM_registerTMCloneTable", Import::Plain),
    // Thread-local access (errno; Rust's thread-locals of std: panic count, thread info).
    ("__errno_location", Import::Plain),
    ("__tls_get_addr", Import::OffStepPath),
    // Memory and strings.
    ("memcpy", Import::Plain),
    ("memmove", Import::Plain),
    ("memset", Import::Plain),
    ("bcmp", Import::Plain),
    ("strlen", Import::Plain),
    // The physics' libm (pure functions).
    ("sin", Import::Plain),
    ("sincos", Import::Plain),
    ("acos", Import::Plain),
    ("atan2", Import::Plain),
    ("exp2", Import::Plain),
    ("expm1", Import::Plain),
    ("hypot", Import::Plain),
    ("log2", Import::Plain),
    ("pow", Import::Plain),
    // The heap: instantiation, initialization, FMU states, error messages (never a step:
    // the zero-allocation tests).
    ("malloc", Import::OffStepPath),
    ("calloc", Import::OffStepPath),
    ("realloc", Import::OffStepPath),
    ("free", Import::OffStepPath),
    ("posix_memalign", Import::OffStepPath),
    // std's thread-local destructors, registered on a thread's first use of one.
    ("__cxa_thread_atexit_impl", Import::OffStepPath),
    ("pthread_key_create", Import::OffStepPath),
    ("pthread_key_delete", Import::OffStepPath),
    ("pthread_setspecific", Import::OffStepPath),
    // Unwinding: a panic, caught at every entry point.
    ("_Unwind_Backtrace", Import::OffStepPath),
    ("_Unwind_DeleteException", Import::OffStepPath),
    ("_Unwind_GetDataRelBase", Import::OffStepPath),
    ("_Unwind_GetIP", Import::OffStepPath),
    ("_Unwind_GetIPInfo", Import::OffStepPath),
    ("_Unwind_GetLanguageSpecificData", Import::OffStepPath),
    ("_Unwind_GetRegionStart", Import::OffStepPath),
    ("_Unwind_GetTextRelBase", Import::OffStepPath),
    ("_Unwind_RaiseException", Import::OffStepPath),
    ("_Unwind_Resume", Import::OffStepPath),
    ("_Unwind_SetGR", Import::OffStepPath),
    ("_Unwind_SetIP", Import::OffStepPath),
    ("abort", Import::OffStepPath),
    // std's panic report (RUST_BACKTRACE, the message on stderr, the backtrace's
    // symbolisation from the library's own file) and thread ids.
    ("getenv", Import::OffStepPath),
    ("write", Import::OffStepPath),
    ("writev", Import::OffStepPath),
    ("gettid", Import::OffStepPath),
    ("dl_iterate_phdr", Import::OffStepPath),
    ("open64", Import::OffStepPath),
    ("read", Import::OffStepPath),
    ("close", Import::OffStepPath),
    ("lseek64", Import::OffStepPath),
    ("fstat64", Import::OffStepPath),
    ("stat64", Import::OffStepPath),
    ("statx", Import::OffStepPath),
    ("readlink", Import::OffStepPath),
    ("realpath", Import::OffStepPath),
    ("getcwd", Import::OffStepPath),
    ("mmap64", Import::OffStepPath),
    ("munmap", Import::OffStepPath),
    // std's futex.
    ("syscall", Import::Lock),
];

/// Name prefixes of lock functions (POSIX threads, semaphores, C11 threads, file locks).
const LOCK_FUNCTIONS: &[&str] = &[
    "pthread_mutex",
    "pthread_rwlock",
    "pthread_cond",
    "pthread_spin",
    "pthread_barrier",
    "pthread_once",
    "sem_",
    "mtx_",
    "cnd_",
    "call_once",
    "flock",
    "lockf",
    "futex",
];

/// The undefined dynamic symbols of a shared library, sorted (no version suffix).
fn dynamic_imports(so: &std::path::Path) -> Vec<String> {
    use object::{Object as _, ObjectSymbol as _};
    let data = std::fs::read(so).unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let file = object::File::parse(&*data).unwrap_or_else(|e| panic!("{}: {e}", so.display()));
    let mut names: Vec<String> = file
        .dynamic_symbols()
        .filter(|s| s.is_undefined())
        .filter_map(|s| s.name().ok().map(str::to_owned))
        .filter(|n| !n.is_empty())
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The packaged libraries (FMI 2.0 `linux64`, FMI 3.0 `x86_64-linux`) import no lock
/// function, and nothing that is not in [`IMPORTS`]; of those, only `syscall` can lock.
#[test]
fn no_lock_import_in_the_packaged_libraries() {
    archives();
    let mut problems = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    for version in [FmiVersion::V2, FmiVersion::V3] {
        for f in scara_master::archive::FMUS {
            let path = scara_master::archive::fmu_path_version(f.id(), version);
            let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let so = fmu.shared_library().unwrap_or_else(|e| panic!("{e}"));
            let imports = dynamic_imports(&so);
            assert!(
                imports.iter().any(|i| i == "malloc"),
                "{}: no imports read ({imports:?})",
                so.display()
            );
            for name in imports {
                if LOCK_FUNCTIONS.iter().any(|p| name.starts_with(p)) {
                    problems.push(format!("{} ({version}): imports the lock {name}", f.id()));
                } else if !IMPORTS.iter().any(|(n, _)| *n == name) {
                    problems.push(format!(
                        "{} ({version}): imports {name}, which IMPORTS does not justify",
                        f.id()
                    ));
                }
                seen.insert(name);
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    let locks: Vec<&str> = IMPORTS
        .iter()
        .filter(|(n, k)| *k == Import::Lock && seen.contains(*n))
        .map(|(n, _)| *n)
        .collect();
    assert!(
        locks.len() <= 1,
        "more than std's futex can lock: {locks:?}"
    );
}
