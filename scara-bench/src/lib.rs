//! Benchmark support: the packaged FMUs loaded with `dlopen` and called through their raw
//! FMI 2.0 C functions, exactly as an importer written in C calls them (no wrapper between
//! the benchmark and the ABI), plus the closed loop both benchmarks and the batch run use,
//! and [`plain`]: the same closed loop as plain arithmetic, the baseline of the coupled step;
//! [`direct`]: the same closed loop on the models in Rust, the baseline of the FMI layer.
//!
//! Every FMI call goes through the importer crate `fmi2-loader` (its safe [`Instance`]); this
//! crate has no `unsafe` code that calls an FMU.

pub mod direct;
pub mod fmu;
pub mod plain;
pub mod report;

use std::path::PathBuf;

pub use fmi2_loader::Instance;
pub use fmu::Fmu;
use fmu_registry::{controller, plant};

/// The communication step of every benchmark (s).
pub const H: f64 = 1e-3;
/// Steps of one 1-second run at [`H`].
pub const STEPS_PER_RUN: usize = 1000;

/// The shared library of the packaged archive `target/fmu/<model_identifier>.fmu`, unzipped
/// to `target/bench-fmu/<model_identifier>/` (rebuilding the archives first if they are stale).
pub fn packaged_library(model_identifier: &str) -> Result<PathBuf, String> {
    scara_master::archive::ensure_fmus()?;
    let archive = scara_master::archive::fmu_path(model_identifier);
    let dir = scara_master::archive::target_dir()
        .join("bench-fmu")
        .join(model_identifier);
    let file = std::fs::File::open(&archive).map_err(|e| format!("{}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", archive.display()))?;
    let inner = format!("binaries/linux64/{model_identifier}.so");
    let mut entry = zip
        .by_name(&inner)
        .map_err(|e| format!("{}: no {inner}: {e}", archive.display()))?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let out = dir.join(format!("{model_identifier}.so"));
    let mut f = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    std::io::copy(&mut entry, &mut f).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(out)
}

/// Times `iters` calls of `step(state, k)` for criterion's `iter_custom`, in runs of
/// [`STEPS_PER_RUN`] steps (`k` the step within the run). `restart(state)` before each run and
/// the run's first step (`k = 0`) are not timed: the first step follows the run's setup
/// (cold caches; before issue 30 the controller also discretised for `h` there, now at
/// initialization for `h = sample_period`), so every benchmark of this harness, through the
/// ABI or direct, and the plain loop, measures a step in steady operation, as the instruction
/// counts do. `benches/distribution.rs` times every step, the first ones included.
pub fn time_runs<S>(
    iters: u64,
    state: &mut S,
    mut restart: impl FnMut(&mut S),
    mut step: impl FnMut(&mut S, usize),
) -> std::time::Duration {
    use std::time::{Duration, Instant};
    let mut spent = Duration::ZERO;
    // A new run before the first timed step.
    let mut k = STEPS_PER_RUN;
    let mut start = Instant::now();
    for _ in 0..iters {
        if k == STEPS_PER_RUN {
            spent += start.elapsed();
            restart(state);
            step(state, 0);
            k = 1;
            start = Instant::now();
        }
        step(state, k);
        k += 1;
    }
    spent + start.elapsed()
}

/// Both FMUs, loaded once.
#[derive(Debug)]
pub struct Fmus {
    pub plant: Fmu,
    pub controller: Fmu,
}

impl Fmus {
    /// Loads the packaged plant and controller.
    pub fn load() -> Result<Fmus, String> {
        Ok(Fmus {
            plant: Fmu::open(&packaged_library("ScaraPlant")?, plant::PLANT.guid)?,
            controller: Fmu::open(
                &packaged_library("ScaraController")?,
                controller::CONTROLLER.guid,
            )?,
        })
    }
}

/// The closed loop of the paper with default parameters (IMC, internal 30° step at 0.1 s),
/// Gauss-Seidel at [`H`]: per communication step the four Get/Set calls and two DoSteps.
#[derive(Debug)]
pub struct Coupled {
    pub plant: Instance,
    pub controller: Instance,
    t: f64,
}

/// The plant's `[theta1, theta2]` (outputs), as [`Coupled::theta`] reads them.
const PLANT_THETA: [u32; 2] = [plant::vr::THETA1, plant::vr::THETA2];

/// The value references of the loop of `scara_system::ROBOT`, grouped by direction so that
/// each direction is one `fmi2GetReal` and one `fmi2SetReal`: `(source outputs, destination
/// inputs)`, in the system's connection order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoopRefs {
    /// The plant's outputs into the controller's inputs: `theta1`, `theta2`.
    pub plant_to_controller: (Vec<u32>, Vec<u32>),
    /// The controller's outputs into the plant's inputs: `tau1`, `tau2` and their time stamp
    /// `tau_time`.
    pub controller_to_plant: (Vec<u32>, Vec<u32>),
}

/// The most values one direction of the loop moves (the step's stack buffer).
pub(crate) const MAX_LINKS: usize = 8;

/// [`LoopRefs`] of `scara_system::ROBOT`, resolved once.
pub static LOOP: std::sync::LazyLock<LoopRefs> = std::sync::LazyLock::new(|| {
    let robot = &scara_system::ROBOT;
    let refs = |from, to| {
        let r = robot
            .refs_between(from, to)
            .expect("scara_system::ROBOT resolves against the registry's tables");
        assert!(r.0.len() <= MAX_LINKS, "{from} -> {to}: too many links");
        r
    };
    LoopRefs {
        plant_to_controller: refs("plant", "controller"),
        controller_to_plant: refs("controller", "plant"),
    }
});

impl Coupled {
    /// Two fresh instances, initialized at `t = 0`.
    pub fn new(fmus: &Fmus) -> Result<Coupled, String> {
        let mut c = Coupled {
            plant: fmus.plant.instantiate("plant")?,
            controller: fmus.controller.instantiate("controller")?,
            t: 0.0,
        };
        c.plant.initialize(0.0)?;
        c.controller.initialize(0.0)?;
        Ok(c)
    }

    /// Back to `t = 0` (`fmi2Reset` and initialization again).
    pub fn restart(&mut self) -> Result<(), String> {
        self.plant.reset()?;
        self.controller.reset()?;
        self.plant.initialize(0.0)?;
        self.controller.initialize(0.0)?;
        self.t = 0.0;
        Ok(())
    }

    /// One communication step ([`LOOP`]): θ from the plant to the controller, τ and its time
    /// stamp back, both DoSteps.
    #[inline]
    pub fn step(&mut self) -> Result<(), String> {
        let refs = &*LOOP;
        let mut v = [0.0; MAX_LINKS];
        let (outputs, inputs) = &refs.plant_to_controller;
        self.plant.get_real(outputs, &mut v[..outputs.len()])?;
        self.controller.set_real(inputs, &v[..inputs.len()])?;
        let (outputs, inputs) = &refs.controller_to_plant;
        self.controller.get_real(outputs, &mut v[..outputs.len()])?;
        self.plant.set_real(inputs, &v[..inputs.len()])?;
        self.controller.do_step(self.t, H, true)?;
        self.plant.do_step(self.t, H, true)?;
        self.t += H;
        Ok(())
    }

    /// The communication point of the next step (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The plant's `[theta1, theta2]` now (rad).
    pub fn theta(&mut self) -> Result<[f64; 2], String> {
        let mut theta = [0.0; 2];
        self.plant.get_real(&PLANT_THETA, &mut theta)?;
        Ok(theta)
    }
}

/// The command line of the profiling examples (`coupled_loop`, `plain_loop`): `[RUNS
/// [STEPS]]`, the number of runs (default 100) and of steps per run (default
/// [`STEPS_PER_RUN`]). Panics with a usage message on anything else.
pub fn runs_and_steps() -> (usize, usize) {
    let mut args = std::env::args().skip(1);
    let runs = args
        .next()
        .map_or(100, |a| a.parse().expect("RUNS: a number of runs"));
    let steps = args.next().map_or(STEPS_PER_RUN, |a| {
        a.parse().expect("STEPS: a number of steps per run")
    });
    (runs, steps)
}

/// One independent 1-second run (fresh instances, [`STEPS_PER_RUN`] steps, freed), returning
/// the final `theta1` (rad).
pub fn one_run(fmus: &Fmus) -> Result<f64, String> {
    run_of(fmus, STEPS_PER_RUN)
}

/// One independent run of `steps` steps (fresh instances, freed), returning the final `theta1`
/// (rad). Runs of two lengths differ by the steps alone: their difference is the cost of a step
/// without the run's setup (instantiation, initialization with the controller's
/// discretisation), see `xtask/src/callgrind.rs`.
pub fn run_of(fmus: &Fmus, steps: usize) -> Result<f64, String> {
    let mut c = Coupled::new(fmus)?;
    for _ in 0..steps {
        c.step()?;
    }
    Ok(c.theta()?[0])
}

/// `runs` independent runs spread over `threads` threads (each takes the next run number
/// from a shared counter). Returns the sum of the final `theta1`, so nothing is optimized away.
pub fn batch(fmus: &Fmus, runs: usize, threads: usize) -> Result<f64, String> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| {
                s.spawn(|| {
                    let mut sum = 0.0;
                    while next.fetch_add(1, Ordering::Relaxed) < runs {
                        sum += one_run(fmus)?;
                    }
                    Ok::<f64, String>(sum)
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().map_err(|_| "a batch thread panicked".to_owned())?)
            .sum()
    })
}

/// The number of threads "all cores" means here.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}
