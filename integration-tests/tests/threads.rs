//! Eight threads in one process, each running its own plant + controller closed loop with its
//! own parameters, give results bit-identical to the same runs done one after the other
//! (docs/design/fmi2-export.md §3, §7: no global state, instances independent of each other).
//!
//! The master's `Fmu` and `Slave` are not `Send` (an `Rc`, the importer's raw instance
//! pointer), so the first test creates everything inside each thread: every thread imports the
//! two archives itself, into its own unzip directory, and so loads its own copy of each
//! library. The second test shares one import of each archive (`Arc<Fmi2Import>`, which is
//! `Sync`) between the threads: every instance then comes from the same loaded library (the
//! importer `dlopen`s the same path, which returns the same handle), the case a global or
//! thread-local in an FMU would break. It drives the instances with raw `fmi` calls in the
//! master's order and compares with the master's runs.

use std::{
    sync::{Arc, Barrier},
    thread,
};

use fmi::{
    fmi2::{
        import::Fmi2Import,
        instance::{CoSimulation, Common, InstanceCS},
    },
    traits::FmiImport,
};
use scara_master::{
    CoupledRow, Fmu, ensure_fmus, fmu_dir, master::communication_steps, run_coupled,
};

const THREADS: usize = 8;
const H: f64 = 1e-3;
const STOP: f64 = 2.0;

/// The parameters of thread `i`: another link-2 mass and other steps per thread.
fn params(i: usize) -> Vec<(&'static str, f64)> {
    let i = i as f64;
    vec![
        ("plant.m2", 0.05 + 0.004 * i),
        ("controller.step_theta1", 0.1 + 0.05 * i),
        ("controller.step_theta2", 0.02 * i - 0.05),
    ]
}

fn bits(rows: &[CoupledRow]) -> Vec<[u64; 5]> {
    rows.iter().map(CoupledRow::to_bits).collect()
}

/// The master's run of case `i`, on imports of its own.
fn master_run(i: usize) -> Vec<[u64; 5]> {
    let plant = Fmu::plant().unwrap();
    let controller = Fmu::controller().unwrap();
    bits(&run_coupled(&plant, &controller, H, STOP, &params(i)).unwrap())
}

/// The runs one after the other; pairwise different (the parameters matter).
fn sequential_runs() -> Vec<Vec<[u64; 5]>> {
    ensure_fmus().unwrap();
    let runs: Vec<_> = (0..THREADS).map(master_run).collect();
    for i in 0..THREADS {
        for j in 0..i {
            assert_ne!(runs[i].last(), runs[j].last(), "cases {i} and {j}");
        }
    }
    runs
}

/// Runs `f(i)` in `THREADS` threads released together by a barrier.
fn in_threads<F>(f: F) -> Vec<Vec<[u64; 5]>>
where
    F: Fn(usize) -> Vec<[u64; 5]> + Sync,
{
    let barrier = Barrier::new(THREADS);
    thread::scope(|s| {
        let handles: Vec<_> = (0..THREADS)
            .map(|i| {
                let (f, barrier) = (&f, &barrier);
                s.spawn(move || {
                    barrier.wait();
                    f(i)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

fn assert_same(sequential: &[Vec<[u64; 5]>], threaded: &[Vec<[u64; 5]>]) {
    for (i, (a, b)) in sequential.iter().zip(threaded).enumerate() {
        assert_eq!(a.len(), b.len(), "case {i}: row count");
        if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
            panic!("case {i}: row {k} differs: {:?} vs {:?}", a[k], b[k]);
        }
    }
}

#[test]
fn eight_threads_with_their_own_imports_match_sequential_runs() {
    let sequential = sequential_runs();
    let threaded = in_threads(master_run);
    assert_same(&sequential, &threaded);
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variable_by_name(name)
        .unwrap_or_else(|e| panic!("no variable {name}: {e}"))
        .value_reference
}

/// Case `i` with raw `fmi` calls on instances of the shared imports, in the master's order
/// (`scara_master::master::simulate_scenario`): parameters while Instantiated, setup and
/// initialization of the controller then the plant, then at each `t_k = k h` the plant's
/// angles into the controller, its torques into the plant, a row, and the steps (controller
/// first).
fn raw_run(plant_import: &Fmi2Import, controller_import: &Fmi2Import, i: usize) -> Vec<[u64; 5]> {
    let mut plant: InstanceCS = plant_import
        .instantiate_cs(&format!("plant-{i}"), false, true)
        .unwrap();
    let mut controller: InstanceCS = controller_import
        .instantiate_cs(&format!("controller-{i}"), false, true)
        .unwrap();
    for (name, value) in params(i) {
        match name.split_once('.').unwrap() {
            ("plant", n) => Common::set_real(&mut plant, &[vr(plant_import, n)], &[value]),
            (_, n) => Common::set_real(&mut controller, &[vr(controller_import, n)], &[value]),
        }
        .unwrap();
    }
    for s in [&mut controller, &mut plant] {
        Common::setup_experiment(s, None, 0.0, Some(STOP)).unwrap();
        Common::enter_initialization_mode(s).unwrap();
        Common::exit_initialization_mode(s).unwrap();
    }
    let theta_out = [vr(plant_import, "theta1"), vr(plant_import, "theta2")];
    let tau_in = [vr(plant_import, "tau1"), vr(plant_import, "tau2")];
    let theta_in = [
        vr(controller_import, "theta1"),
        vr(controller_import, "theta2"),
    ];
    let tau_out = [vr(controller_import, "tau1"), vr(controller_import, "tau2")];
    let exchange = |plant: &mut InstanceCS, controller: &mut InstanceCS, time: f64| {
        let (mut theta, mut tau) = ([0.0; 2], [0.0; 2]);
        Common::get_real(plant, &theta_out, &mut theta).unwrap();
        Common::set_real(controller, &theta_in, &theta).unwrap();
        Common::get_real(controller, &tau_out, &mut tau).unwrap();
        Common::set_real(plant, &tau_in, &tau).unwrap();
        CoupledRow { time, theta, tau }.to_bits()
    };
    let steps = communication_steps(0.0, H, STOP).unwrap();
    let mut rows = Vec::with_capacity(steps.len() + 1);
    for &(t, h) in &steps {
        rows.push(exchange(&mut plant, &mut controller, t));
        controller.do_step(t, h, false).unwrap();
        plant.do_step(t, h, false).unwrap();
    }
    let &(t, h) = steps.last().unwrap();
    rows.push(exchange(&mut plant, &mut controller, t + h));
    for s in [&mut controller, &mut plant] {
        Common::terminate(s).unwrap();
    }
    rows
}

#[test]
fn eight_threads_sharing_one_loaded_library_match_sequential_runs() {
    fn assert_sync<T: Send + Sync>(_: &T) {}
    let sequential = sequential_runs();
    let import = |id: &str| -> Arc<Fmi2Import> {
        Arc::new(fmi::import::from_path(fmu_dir().join(format!("{id}.fmu"))).unwrap())
    };
    let (plant, controller) = (import("ScaraPlant"), import("ScaraController"));
    assert_sync(&plant);
    // Sequentially first: the raw loop is the master's loop.
    assert_same(&sequential, &[raw_run(&plant, &controller, 0)]);
    let threaded = in_threads(|i| raw_run(&plant, &controller, i));
    assert_same(&sequential, &threaded);
}
