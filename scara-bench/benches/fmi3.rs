//! FMI 3.0 beside FMI 2.0: the coupled step of the paper's closed loop through the C ABI of
//! the packaged FMI 3.0 archives (`target/fmu/fmi3/<id>.fmu`, their `binaries/x86_64-linux`
//! `.so`) and of the FMI 2.0 ones (`target/fmu/<id>.fmu`, `binaries/linux64`), in the same
//! binary and run. `cargo xtask bench` runs this with the other benchmarks of `scara-bench`
//! and writes the report's "FMI 3.0 and FMI 2.0" section.
//!
//! Both versions go through one importer, the `fmi` crate 0.8 (`fmi::fmi2` and `fmi::fmi3`,
//! each call the raw C function plus a match on the status), so that the ratio is the two
//! ABIs' and not two importers'. Per communication step (h = 1 ms), as `abi.rs`'s
//! `abi/coupled/step` (the connections of `scara_system::ROBOT`, [`LOOP`]): get θ1, θ2 of the
//! plant, set them into the controller, get τ1, τ2 and `tau_time` of the controller, set them
//! into the plant, then the controller's and the plant's DoStep. FMI 2.0: `fmi2GetReal`,
//! `fmi2SetReal`, `fmi2DoStep`; FMI 3.0: `fmi3GetFloat64`, `fmi3SetFloat64` (which also take
//! the number of values), `fmi3DoStep` (with its four out-arguments, `eventHandlingNeeded`,
//! `terminateSimulation`, `earlyReturn`, `lastSuccessfulTime`, checked after each step as an
//! importer must).
//!
//! Before any timing, both loops run the paper's 1 s (default parameters, IMC, internal 30°
//! step at 0.1 s) and must give the same θ1, θ2 bit for bit at every step, through value
//! references that name the same variables in both archives' `modelDescription.xml`: the two
//! rows time the same work.
//!
//! Timings (criterion, group `fmi3`): `fmi3/coupled/fmi2_step` and `fmi3/coupled/fmi3_step`,
//! one step in steady operation (`scara_bench::time_runs`: 1-s runs, reset and
//! re-initialized between them, their first step untimed).
//!
//! Not timings (to `$SCARA_BENCH_OUT/fmi3.tsv`): the two loops in alternating 1-s runs
//! (which goes first alternates from round to round), so both see the same machine state:
//! `rounds/fmi2`, `rounds/fmi3` (medians, ns per step), `rounds/fmi2_min`, `rounds/fmi3_min`
//! (the fastest round of each: the load of a shared machine only adds time),
//! `rounds/ratio` (the median of each round's FMI 3.0 / FMI 2.0) and `rounds/count`; and
//! `steps_equal`, the steps of the 1-s check (all of them equal, or the benchmark stops).

use std::hint::black_box;
use std::time::Instant;

use criterion::Criterion;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::traits::FmiImport as _;
use fmi::{CS, fmi2, fmi3};
use scara_bench::report::{bench_mode, record};
use scara_bench::{H, LOOP, STEPS_PER_RUN, time_runs};
use scara_master::FmiVersion;
use scara_master::archive::fmu_path_version;

/// The model identifiers of the loop's two FMUs (the same in both versions).
const PLANT: &str = fmu_registry::plant::PLANT.model_identifier;
const CONTROLLER: &str = fmu_registry::controller::CONTROLLER.model_identifier;

/// The most values one direction of the loop moves (θ1, θ2; τ1, τ2, `tau_time`).
const MAX_LINKS: usize = 8;

/// The coupled loop of either version: one communication step, back to t = 0, the plant's θ.
trait CoupledLoop {
    /// One Gauss-Seidel communication step of [`H`] (see the module documentation).
    fn step(&mut self) -> Result<(), String>;
    /// Reset both instances and initialize them again at t = 0.
    fn restart(&mut self) -> Result<(), String>;
    /// The plant's `[theta1, theta2]` now (rad).
    fn theta(&mut self) -> Result<[f64; 2], String>;
}

/// The plant's θ1, θ2 (outputs): the first direction's sources.
fn plant_theta() -> &'static [u32] {
    &LOOP.plant_to_controller.0
}

/// An archive imported by the `fmi` crate (unzipped to a temporary directory it owns).
fn import<I: fmi::traits::FmiImport>(id: &str, version: FmiVersion) -> I {
    let path = fmu_path_version(id, version);
    fmi::import::from_path(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (cargo xtask fmu)", path.display()))
}

/// The FMI 2.0 loop: `fmi::fmi2` instances of the packaged `.so` (`binaries/linux64`).
struct Fmi2Loop {
    plant: fmi2::instance::Instance<CS>,
    controller: fmi2::instance::Instance<CS>,
    t: f64,
}

impl Fmi2Loop {
    fn new(plant: &Fmi2Import, controller: &Fmi2Import) -> Result<Fmi2Loop, String> {
        let inst = |i: &Fmi2Import, name: &str| {
            i.instantiate_cs(name, false, false)
                .map_err(|e| format!("fmi2Instantiate({name}): {e}"))
        };
        let mut l = Fmi2Loop {
            plant: inst(plant, "plant")?,
            controller: inst(controller, "controller")?,
            t: 0.0,
        };
        l.initialize()?;
        Ok(l)
    }

    fn initialize(&mut self) -> Result<(), String> {
        for i in [&mut self.plant, &mut self.controller] {
            i.setup_experiment(None, 0.0, None)
                .map_err(|e| format!("fmi2SetupExperiment: {e:?}"))?;
            i.enter_initialization_mode()
                .map_err(|e| format!("fmi2EnterInitializationMode: {e:?}"))?;
            i.exit_initialization_mode()
                .map_err(|e| format!("fmi2ExitInitializationMode: {e:?}"))?;
        }
        self.t = 0.0;
        Ok(())
    }
}

impl CoupledLoop for Fmi2Loop {
    #[inline]
    fn step(&mut self) -> Result<(), String> {
        let refs = &*LOOP;
        let mut v = [0.0; MAX_LINKS];
        let (outputs, inputs) = &refs.plant_to_controller;
        let n = outputs.len();
        self.plant
            .get_real(outputs, &mut v[..n])
            .map_err(|e| format!("plant fmi2GetReal: {e:?}"))?;
        self.controller
            .set_real(inputs, &v[..n])
            .map_err(|e| format!("controller fmi2SetReal: {e:?}"))?;
        let (outputs, inputs) = &refs.controller_to_plant;
        let n = outputs.len();
        self.controller
            .get_real(outputs, &mut v[..n])
            .map_err(|e| format!("controller fmi2GetReal: {e:?}"))?;
        self.plant
            .set_real(inputs, &v[..n])
            .map_err(|e| format!("plant fmi2SetReal: {e:?}"))?;
        self.controller
            .do_step(self.t, H, true)
            .map_err(|e| format!("controller fmi2DoStep: {e:?}"))?;
        self.plant
            .do_step(self.t, H, true)
            .map_err(|e| format!("plant fmi2DoStep: {e:?}"))?;
        self.t += H;
        Ok(())
    }

    fn restart(&mut self) -> Result<(), String> {
        for i in [&mut self.plant, &mut self.controller] {
            i.reset().map_err(|e| format!("fmi2Reset: {e:?}"))?;
        }
        self.initialize()
    }

    fn theta(&mut self) -> Result<[f64; 2], String> {
        let mut theta = [0.0; 2];
        self.plant
            .get_real(plant_theta(), &mut theta)
            .map_err(|e| format!("plant fmi2GetReal: {e:?}"))?;
        Ok(theta)
    }
}

/// The FMI 3.0 loop: `fmi::fmi3` instances of the packaged `.so` (`binaries/x86_64-linux`),
/// instantiated without event mode, early return or intermediate variables.
struct Fmi3Loop {
    plant: fmi3::instance::Instance<CS>,
    controller: fmi3::instance::Instance<CS>,
    t: f64,
}

impl Fmi3Loop {
    fn new(plant: &Fmi3Import, controller: &Fmi3Import) -> Result<Fmi3Loop, String> {
        let inst = |i: &Fmi3Import, name: &str| {
            i.instantiate_cs(name, false, false, false, false, &[])
                .map_err(|e| format!("fmi3InstantiateCoSimulation({name}): {e}"))
        };
        let mut l = Fmi3Loop {
            plant: inst(plant, "plant")?,
            controller: inst(controller, "controller")?,
            t: 0.0,
        };
        l.initialize()?;
        Ok(l)
    }

    fn initialize(&mut self) -> Result<(), String> {
        for i in [&mut self.plant, &mut self.controller] {
            i.enter_initialization_mode(None, 0.0, None)
                .map_err(|e| format!("fmi3EnterInitializationMode: {e:?}"))?;
            i.exit_initialization_mode()
                .map_err(|e| format!("fmi3ExitInitializationMode: {e:?}"))?;
        }
        self.t = 0.0;
        Ok(())
    }
}

/// `fmi3DoStep(t, h)` of `i`, its out-arguments checked: no event (the instance has no event
/// mode), no early return (not allowed), no termination (`lastSuccessfulTime` matters only
/// after an early return or a termination, both errors here).
#[inline]
fn do_step3(i: &mut fmi3::instance::Instance<CS>, t: f64, who: &str) -> Result<(), String> {
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
    i.do_step(
        t,
        H,
        true,
        &mut event,
        &mut terminate,
        &mut early,
        &mut last,
    )
    .map_err(|e| format!("{who} fmi3DoStep: {e:?}"))?;
    if event || terminate || early {
        return Err(format!(
            "{who} fmi3DoStep at t = {t}: eventHandlingNeeded {event}, terminateSimulation \
             {terminate}, earlyReturn {early}, lastSuccessfulTime {last}"
        ));
    }
    Ok(())
}

impl CoupledLoop for Fmi3Loop {
    #[inline]
    fn step(&mut self) -> Result<(), String> {
        let refs = &*LOOP;
        let mut v = [0.0; MAX_LINKS];
        let (outputs, inputs) = &refs.plant_to_controller;
        let n = outputs.len();
        self.plant
            .get_float64(outputs, &mut v[..n])
            .map_err(|e| format!("plant fmi3GetFloat64: {e:?}"))?;
        self.controller
            .set_float64(inputs, &v[..n])
            .map_err(|e| format!("controller fmi3SetFloat64: {e:?}"))?;
        let (outputs, inputs) = &refs.controller_to_plant;
        let n = outputs.len();
        self.controller
            .get_float64(outputs, &mut v[..n])
            .map_err(|e| format!("controller fmi3GetFloat64: {e:?}"))?;
        self.plant
            .set_float64(inputs, &v[..n])
            .map_err(|e| format!("plant fmi3SetFloat64: {e:?}"))?;
        do_step3(&mut self.controller, self.t, "controller")?;
        do_step3(&mut self.plant, self.t, "plant")?;
        self.t += H;
        Ok(())
    }

    fn restart(&mut self) -> Result<(), String> {
        for i in [&mut self.plant, &mut self.controller] {
            i.reset().map_err(|e| format!("fmi3Reset: {e:?}"))?;
        }
        self.initialize()
    }

    fn theta(&mut self) -> Result<[f64; 2], String> {
        let mut theta = [0.0; 2];
        self.plant
            .get_float64(plant_theta(), &mut theta)
            .map_err(|e| format!("plant fmi3GetFloat64: {e:?}"))?;
        Ok(theta)
    }
}

/// The four imports: (FMI 2.0 plant, controller), (FMI 3.0 plant, controller).
struct Imports {
    v2: (Fmi2Import, Fmi2Import),
    v3: (Fmi3Import, Fmi3Import),
}

impl Imports {
    /// Builds the archives of both versions if they are missing or stale, and imports them.
    fn load() -> Imports {
        for version in FmiVersion::ALL {
            scara_master::ensure_fmus_version(version)
                .unwrap_or_else(|e| panic!("the FMI {version} archives: {e}"));
        }
        Imports {
            v2: (
                import(PLANT, FmiVersion::V2),
                import(CONTROLLER, FmiVersion::V2),
            ),
            v3: (
                import(PLANT, FmiVersion::V3),
                import(CONTROLLER, FmiVersion::V3),
            ),
        }
    }

    fn fmi2(&self) -> Fmi2Loop {
        Fmi2Loop::new(&self.v2.0, &self.v2.1).expect("the FMI 2.0 loop")
    }

    fn fmi3(&self) -> Fmi3Loop {
        Fmi3Loop::new(&self.v3.0, &self.v3.1).expect("the FMI 3.0 loop")
    }
}

/// The variable names of `vrs` in an FMI 2.0 archive's model description.
fn names2(i: &Fmi2Import, vrs: &[u32]) -> Vec<String> {
    let md = i.model_description();
    vrs.iter()
        .map(|&vr| {
            md.get_model_variables()
                .find(|v| v.value_reference == vr)
                .map_or_else(|| format!("<no FMI 2.0 variable {vr}>"), |v| v.name.clone())
        })
        .collect()
}

/// The names of the `Float64` variables `vrs` in an FMI 3.0 archive's model description.
fn names3(i: &Fmi3Import, vrs: &[u32]) -> Vec<String> {
    use fmi::fmi3::schema::Variable;
    let md = i.model_description();
    vrs.iter()
        .map(|&vr| {
            md.model_variables
                .variables
                .iter()
                .find_map(|v| match v {
                    Variable::Float64(f) if f.value_reference == vr => Some(f.name.clone()),
                    _ => None,
                })
                .unwrap_or_else(|| format!("<no FMI 3.0 Float64 {vr}>"))
        })
        .collect()
}

/// The loops time the same work: every value reference of [`LOOP`] names the same variable
/// in both versions' archives, and the paper's 1 s gives the same θ1, θ2 at every step, bit
/// for bit (after a restart too). Returns the number of steps compared.
fn check_same_loop(imports: &Imports) -> usize {
    let l = &*LOOP;
    for (what, vrs, v2, v3) in [
        (
            "plant outputs",
            &l.plant_to_controller.0,
            &imports.v2.0,
            &imports.v3.0,
        ),
        (
            "controller inputs",
            &l.plant_to_controller.1,
            &imports.v2.1,
            &imports.v3.1,
        ),
        (
            "controller outputs",
            &l.controller_to_plant.0,
            &imports.v2.1,
            &imports.v3.1,
        ),
        (
            "plant inputs",
            &l.controller_to_plant.1,
            &imports.v2.0,
            &imports.v3.0,
        ),
    ] {
        let (a, b) = (names2(v2, vrs), names3(v3, vrs));
        assert_eq!(a, b, "{what} {vrs:?}: FMI 2.0 and FMI 3.0 names differ");
    }
    let (mut a, mut b) = (imports.fmi2(), imports.fmi3());
    let mut steps = 0;
    for run in 0..2 {
        if run > 0 {
            a.restart().expect("FMI 2.0 restart");
            b.restart().expect("FMI 3.0 restart");
        }
        for k in 0..STEPS_PER_RUN {
            a.step().expect("FMI 2.0 step");
            b.step().expect("FMI 3.0 step");
            let (ta, tb) = (a.theta().expect("θ"), b.theta().expect("θ"));
            assert!(
                ta.map(f64::to_bits) == tb.map(f64::to_bits),
                "run {run}, step {k}: θ of FMI 2.0 {ta:?} != FMI 3.0 {tb:?}"
            );
            steps += 1;
        }
    }
    record("fmi3.tsv", "steps_equal", steps);
    println!("FMI 3.0 and FMI 2.0 loops: θ equal bit for bit over {steps} steps");
    steps
}

/// The seconds of one 1-s run of `l` from its second step on (the first discretises the
/// controller: setup, as in `abi.rs`).
fn timed_run(l: &mut impl CoupledLoop) -> f64 {
    l.restart().expect("restart");
    l.step().expect("first step");
    let start = Instant::now();
    for _ in 1..STEPS_PER_RUN {
        l.step().expect("step");
    }
    let t = start.elapsed().as_secs_f64();
    black_box(l.theta().expect("theta"));
    t
}

/// The two loops in alternating 1-s runs, `rounds` of each (even rounds FMI 2.0 first, odd
/// rounds FMI 3.0 first): medians, fastest rounds and the median per-round ratio to
/// `fmi3.tsv` (see the module documentation).
fn rounds(imports: &Imports, rounds: usize) {
    let (mut a, mut b) = (imports.fmi2(), imports.fmi3());
    let (mut t2, mut t3) = (Vec::with_capacity(rounds), Vec::with_capacity(rounds));
    for r in 0..rounds {
        if r % 2 == 0 {
            t2.push(timed_run(&mut a));
            t3.push(timed_run(&mut b));
        } else {
            t3.push(timed_run(&mut b));
            t2.push(timed_run(&mut a));
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let ratio = median(t3.iter().zip(&t2).map(|(x, y)| x / y).collect());
    let ns = |t: f64| t / (STEPS_PER_RUN - 1) as f64 * 1e9;
    let fastest = |v: &[f64]| ns(v.iter().copied().fold(f64::INFINITY, f64::min));
    let (min2, min3) = (fastest(&t2), fastest(&t3));
    let (m2, m3) = (ns(median(t2)), ns(median(t3)));
    for (key, v) in [
        ("fmi2", m2),
        ("fmi3", m3),
        ("fmi2_min", min2),
        ("fmi3_min", min3),
    ] {
        record("fmi3.tsv", &format!("rounds/{key}"), format!("{v:.2}"));
    }
    record("fmi3.tsv", "rounds/ratio", format!("{ratio:.4}"));
    record("fmi3.tsv", "rounds/count", rounds);
    println!(
        "coupled step, {rounds} alternating rounds: medians FMI 2.0 {m2:.1} ns, FMI 3.0 \
         {m3:.1} ns per step (ratio {ratio:.3}); fastest rounds {min2:.1} ns, {min3:.1} ns \
         ({:.3})",
        min3 / min2
    );
}

/// The criterion rows: one step in steady operation of each loop, FMI 2.0 first.
fn per_step(c: &mut Criterion, imports: &Imports) {
    let mut g = c.benchmark_group("fmi3");
    let mut a = imports.fmi2();
    g.bench_function("coupled/fmi2_step", |bench| {
        bench.iter_custom(|iters| {
            time_runs(
                iters,
                &mut a,
                |l| l.restart().expect("restart"),
                |l, _| l.step().expect("step"),
            )
        })
    });
    let mut b = imports.fmi3();
    g.bench_function("coupled/fmi3_step", |bench| {
        bench.iter_custom(|iters| {
            time_runs(
                iters,
                &mut b,
                |l| l.restart().expect("restart"),
                |l, _| l.step().expect("step"),
            )
        })
    });
    g.finish();
}

fn main() {
    let imports = Imports::load();
    check_same_loop(&imports);
    rounds(&imports, if bench_mode() { 2000 } else { 2 });
    let mut c = Criterion::default().configure_from_args();
    per_step(&mut c, &imports);
    c.final_summary();
}
