//! The Model Exchange master: `scara-master closed-loop --interface me`. The plant's ODE
//! `x' = f(x, τ)` (its four continuous states θ1, θ2, ω1, ω2) is integrated here, by this
//! master, through the plant's FMI 2.0 ME interface; the controller is a sampled-data FMU
//! whose samples are time events; the trajectory (optional third FMU) is a function of time.
//!
//! # The protocol (FMI 2.0.4 §3.2.3, the closed loop of the contract)
//!
//! All FMUs are instantiated with `fmi2ModelExchange`, set up at t0 = 0 with the stop time,
//! given their parameters while Instantiated, and taken through initialization (with the
//! trajectory, the controller's inputs are set in Initialization Mode, as the CS master does).
//! Leaving it puts them in Event Mode at t0. At every event instant t_k (t0 first):
//!
//! 1. the links into the controller are moved (the plant's `theta1`, `theta2`, the
//!    trajectory's references), then `fmi2NewDiscreteStates` is called on every FMU in the
//!    Gauss-Seidel order (trajectory, controller, plant), again while any of them returns
//!    `newDiscreteStatesNeeded` (the links moved again before each round);
//! 2. the links into the plant are moved (the controller's `tau1`, `tau2`: the direct
//!    feedthrough of the angles just set, resolved at the event) and the disturbance added;
//! 3. every FMU enters Continuous-Time Mode, and the plant's states are read.
//!
//! Then the plant is integrated from t_k to t_k+1, the earliest of every FMU's
//! `nextEventTime` (the controller's next sample, the trajectory's start or end), the next
//! output instant and the stop time: each evaluation of f is `fmi2SetTime`,
//! `fmi2SetContinuousStates`, `fmi2GetDerivatives`, each accepted step ends with
//! `fmi2CompletedIntegratorStep` (a plant that asks for an event there ends the interval
//! early). At t_k+1 the others get `fmi2SetTime`; at an event every FMU enters Event Mode and
//! the iteration above repeats. The torques are thus held (piecewise constant) between the
//! controller's samples: the same sampled-data system as the Gauss-Seidel CS master, up to
//! the integrator's tolerance.
//!
//! # Output
//!
//! One [`CoupledRow`] at every instant of the CS master's grid ([`communication_steps`]:
//! `t_k = k h` and the stop time), so the two CSVs compare row by row: the angles at t_k and
//! the torques the plant holds after t_k (at an event, after the iteration). The
//! controller's `sample_period` is set to `h` unless the scenario sets it, so that its
//! samples fall on the grid as the CS controller's steps do. An event instant within
//! `1e-9 h` of a grid instant is that grid instant (the later of the two times is used, so an
//! FMU never sees Event Mode before the event time it announced).
//!
//! # The solver: DOP853 of `ode_solvers`
//!
//! [`ode_solvers::Dop853`] is Hairer and Wanner's explicit Runge-Kutta 8(5,3) pair with
//! adaptive steps (the code of "Solving Ordinary Differential Equations I", the method behind
//! SciPy's `solve_ivp(method="DOP853")`, which the Python master uses: the two masters run the
//! same method). It is chosen because the plant is smooth and not stiff between events (the
//! closed loop's fastest poles, −1/λ = −100 1/s, times a 1 ms sample are 0.1), where a
//! high-order explicit method reaches 1e-10 relative error in one or two steps per sample
//! (about 1400 accepted steps for the paper's 1000 samples); because its `rtol` and
//! `atol` are per call ([`Tolerance`], `--rtol`, `--atol`); and because the crate is small,
//! pure Rust, maintained and widely used. It depends on nalgebra 0.34 (the
//! workspace's physics is on 0.35): acceptable for this master, which links no FMU crate.
//! Each interval between events is a fresh integration from the event's state, as an ME
//! importer must restart after an event.

use std::cell::{Cell, RefCell};

use ode_solvers::{Dop853, OutputType, System, Vector4};

use crate::{
    CoupledRow, CoupledRun, Fmu, MasterError, Scenario,
    master::{
        Algorithm, CONTROLLER, CoupledLoop, LoopFailure, PLANT, communication_steps,
        gauss_seidel_order, split_coupled_params, split_params_with_trajectory,
    },
    slave::{MeInstance, Result},
};

/// The plant's number of continuous states (θ1, θ2, ω1, ω2).
pub const PLANT_STATES: usize = 4;

/// The controller's parameter that the master sets to the output step `h` unless the
/// scenario sets it: its sample period in Model Exchange (s).
pub const SAMPLE_PERIOD: &str = "sample_period";

/// How many event iterations (`fmi2NewDiscreteStates` rounds) one instant may take before the
/// master gives up (an FMU that always asks for another).
pub const MAX_EVENT_ITERATIONS: usize = 100;

/// The integrator's tolerances: DOP853 keeps each step's local error estimate of state `i`
/// below `atol + rtol |x_i|` (θ in rad, ω in rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance (default 1e-10).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-12).
    pub atol: f64,
}

impl Default for Tolerance {
    fn default() -> Tolerance {
        Tolerance {
            rtol: 1e-10,
            atol: 1e-12,
        }
    }
}

impl Tolerance {
    /// Refuses a tolerance that is not finite and positive.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(MasterError::Usage(format!(
                    "--{name} {v}: the tolerance must be finite and > 0"
                )));
            }
        }
        Ok(())
    }
}

/// The counts of one ME run (for the report and the benchmarks).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MeStats {
    /// Event instants handled (t0 included).
    pub events: usize,
    /// Accepted integrator steps (`fmi2CompletedIntegratorStep` calls).
    pub steps: usize,
    /// `fmi2GetDerivatives` calls.
    pub evaluations: usize,
}

/// The plant's ODE as `ode_solvers` sees it: every evaluation goes through the FMU. The
/// first failing call is kept in `error` (the derivatives are then NaN, which makes the
/// solver stop); `stop` is set when the plant asks for an event after a step.
struct PlantOde<'a> {
    plant: RefCell<&'a mut MeInstance>,
    error: &'a RefCell<Option<MasterError>>,
    evaluations: &'a Cell<usize>,
    steps: &'a Cell<usize>,
    /// The end of the last accepted step (s).
    last: &'a Cell<f64>,
    /// The plant asked for Event Mode at `last`.
    event: &'a Cell<bool>,
}

impl PlantOde<'_> {
    fn fail(&self, e: MasterError) {
        let mut slot = self.error.borrow_mut();
        if slot.is_none() {
            *slot = Some(e);
        }
    }
}

impl System<f64, Vector4<f64>> for PlantOde<'_> {
    /// `dy = f(t, y)`: `fmi2SetTime(t)`, `fmi2SetContinuousStates(y)`, `fmi2GetDerivatives`.
    fn system(&self, t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        if self.error.borrow().is_some() {
            dy.fill(f64::NAN);
            return;
        }
        let mut plant = self.plant.borrow_mut();
        let r = plant
            .set_time(t)
            .and_then(|()| plant.set_continuous_states(y.as_slice()))
            .and_then(|()| plant.get_derivatives(dy.as_mut_slice()));
        self.evaluations.set(self.evaluations.get() + 1);
        if let Err(e) = r {
            drop(plant);
            self.fail(e);
            dy.fill(f64::NAN);
        }
    }

    /// After each accepted step: the plant at the step's end, `fmi2CompletedIntegratorStep`
    /// (no FMU state is set back before it). Stops the integration on a failure, on
    /// `terminateSimulation` and when the plant asks for an event.
    fn solout(&mut self, t: f64, y: &Vector4<f64>, _dy: &Vector4<f64>) -> bool {
        if self.error.borrow().is_some() {
            return true;
        }
        let plant = self.plant.get_mut();
        let r = plant
            .set_time(t)
            .and_then(|()| plant.set_continuous_states(y.as_slice()))
            .and_then(|()| plant.completed_integrator_step(true));
        self.steps.set(self.steps.get() + 1);
        self.last.set(t);
        match r {
            Ok((_, true)) => {
                let name = plant.name().to_owned();
                self.fail(MasterError::Usage(format!(
                    "{name}: fmi2CompletedIntegratorStep asked to terminate the simulation at \
                     t = {t} s"
                )));
                true
            }
            Ok((enter_event_mode, false)) => {
                self.event.set(enter_event_mode);
                enter_event_mode
            }
            Err(e) => {
                self.fail(e);
                true
            }
        }
    }
}

/// Integrates the plant from `(t, x)` to `t_end` with DOP853 through its ME interface
/// ([`PlantOde`]); the plant is left at the end (its time and states set there, the step
/// completed). The end time reached (earlier than `t_end` if the plant asked for an event) and
/// whether it asked.
fn integrate(
    plant: &mut MeInstance,
    (t, x): (f64, [f64; PLANT_STATES]),
    t_end: f64,
    tol: Tolerance,
    stats: &mut MeStats,
) -> Result<(f64, [f64; PLANT_STATES], bool)> {
    let error = RefCell::new(None);
    let evaluations = Cell::new(0);
    let steps = Cell::new(0);
    let last = Cell::new(t);
    let event = Cell::new(false);
    let ode = PlantOde {
        plant: RefCell::new(plant),
        error: &error,
        evaluations: &evaluations,
        steps: &steps,
        last: &last,
        event: &event,
    };
    let mut solver = Dop853::new(
        ode,
        t,
        t_end,
        0.0,
        Vector4::from_column_slice(&x),
        tol.rtol,
        tol.atol,
    );
    solver.set_output(OutputType::Sparse);
    let outcome = solver.integrate();
    let y_end = solver.y_out().last().copied();
    drop(solver);
    stats.evaluations += evaluations.get();
    stats.steps += steps.get();
    if let Some(e) = error.into_inner() {
        return Err(e);
    }
    outcome.map_err(|e| {
        MasterError::Usage(format!(
            "DOP853 failed between t = {t} s and {t_end} s: {e:?}"
        ))
    })?;
    let y = y_end.ok_or_else(|| MasterError::Usage("DOP853 returned no state".to_owned()))?;
    Ok((last.get(), [y[0], y[1], y[2], y[3]], event.get()))
}

/// The event iteration at one instant, every FMU in Event Mode: the links into the
/// controller, `fmi2NewDiscreteStates` on all in `order` until none needs another round,
/// then the links into the plant and the disturbance. `next` gets each FMU's announced next
/// event time.
fn event_iteration(
    slaves: &mut [MeInstance],
    coupled: &CoupledLoop,
    order: &[usize],
    next: &mut [Option<f64>],
) -> Result<()> {
    for round in 0.. {
        if round == MAX_EVENT_ITERATIONS {
            return Err(MasterError::Usage(format!(
                "no end of the event iteration after {MAX_EVENT_ITERATIONS} rounds of \
                 fmi2NewDiscreteStates"
            )));
        }
        for &to in order.iter().filter(|&&i| i != PLANT) {
            for link in coupled.links.iter().filter(|l| l.to == to) {
                link.transfer(slaves)?;
            }
        }
        let mut needed = false;
        for &i in order {
            let flags = slaves[i].new_discrete_states()?;
            if flags.terminate_simulation {
                return Err(MasterError::Usage(format!(
                    "{}: fmi2NewDiscreteStates asked to terminate the simulation",
                    slaves[i].name()
                )));
            }
            needed |= flags.discrete_states_need_update;
            next[i] = flags.next_event_time;
        }
        if !needed {
            break;
        }
    }
    for link in coupled.links.iter().filter(|l| l.to == PLANT) {
        link.transfer(slaves)?;
    }
    let d = coupled.torque_offset;
    if d != [0.0; 2] {
        let tau = coupled.controller.read_tau(&mut slaves[CONTROLLER])?;
        coupled
            .plant
            .set_tau(&mut slaves[PLANT], [tau[0] + d[0], tau[1] + d[1]])?;
    }
    Ok(())
}

/// The row at `time`: the plant's angles, the controller's torques (before the disturbance),
/// the recorded variables.
fn row(
    slaves: &mut [MeInstance],
    coupled: &CoupledLoop,
    time: f64,
    run: &mut CoupledRun,
) -> Result<()> {
    let mut theta = [0.0; 2];
    slaves[PLANT].get_real(&coupled.plant.outputs[..2], &mut theta)?;
    let tau = coupled.controller.read_tau(&mut slaves[CONTROLLER])?;
    run.rows.push(CoupledRow { time, theta, tau });
    coupled.record(slaves, run)
}

/// Runs instantiated ME instances of plant and controller (`slaves[PLANT]`,
/// `slaves[CONTROLLER]`, and the trajectory `slaves[TRAJECTORY]` if there are three) in
/// closed loop from 0 to `stop`, with rows on the grid of step `h` (module docs); the
/// scenario's parameters, disturbance and recorded variables as for CS; its algorithm must be
/// Gauss-Seidel (the default) and it has no order. Keeps what a failure in the loop leaves, as
/// [`crate::master::simulate_scenario_keeping_rows`]. Does not terminate.
pub fn simulate_me_keeping_rows(
    slaves: &mut [MeInstance],
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
    tol: Tolerance,
) -> Result<(CoupledRun, Option<LoopFailure>, MeStats)> {
    if slaves.len() != 2 && slaves.len() != 3 {
        return Err(MasterError::Usage(format!(
            "the coupled master needs a plant and a controller, not {} FMUs",
            slaves.len()
        )));
    }
    if scenario.algorithm != Algorithm::GaussSeidel || scenario.order.is_some() {
        return Err(MasterError::Usage(format!(
            "the Model Exchange master resolves the loop at each event; the co-simulation \
             algorithm {} (and an order) are for --interface cs",
            scenario.algorithm
        )));
    }
    tol.check()?;
    let steps = communication_steps(0.0, h, stop)?;
    let order = gauss_seidel_order(slaves.len());
    let mut params: [Vec<(&str, f64)>; 3] = if slaves.len() == 2 {
        let (p, c) = split_coupled_params(&scenario.params)?;
        [p, c, Vec::new()]
    } else {
        split_params_with_trajectory(&scenario.params)?
    };
    let controller = slaves[CONTROLLER].fmu();
    if controller.variable(SAMPLE_PERIOD).is_ok()
        && !params[CONTROLLER].iter().any(|(n, _)| *n == SAMPLE_PERIOD)
    {
        params[CONTROLLER].push((SAMPLE_PERIOD, h));
    }
    let coupled = CoupledLoop::resolve(slaves, scenario)?;
    for (slave, params) in slaves.iter_mut().zip(&params) {
        slave.set_all(params)?;
    }
    for &i in order {
        slaves[i].setup_experiment(None, 0.0, Some(stop))?;
        slaves[i].enter_initialization_mode()?;
    }
    if slaves.len() == 3 {
        for link in coupled.links.iter().filter(|l| l.to == CONTROLLER) {
            link.transfer(slaves)?;
        }
    }
    for &i in order {
        slaves[i].exit_initialization_mode()?;
    }
    let end = steps.last().map_or(0.0, |&(t, hk)| t + hk);
    let grid: Vec<f64> = steps.iter().map(|&(t, _)| t).chain([end]).collect();
    let mut run = CoupledRun {
        rows: Vec::with_capacity(grid.len()),
        recorded: Vec::with_capacity(if coupled.recorded.is_empty() {
            0
        } else {
            grid.len()
        }),
    };
    let mut stats = MeStats::default();
    let mut next = vec![None; slaves.len()];
    let mut t = 0.0;
    let mut x = [0.0; PLANT_STATES];
    // The instant t0: Event Mode after initialization.
    let start = (|| -> Result<()> {
        event_iteration(slaves, &coupled, order, &mut next)?;
        stats.events += 1;
        row(slaves, &coupled, grid[0], &mut run)?;
        for &i in order {
            slaves[i].enter_continuous_time_mode()?;
        }
        slaves[PLANT].get_continuous_states(&mut x)
    })();
    if let Err(error) = start {
        return Ok((run, Some(LoopFailure { time: t, error }), stats));
    }
    let eps = 1e-9 * h;
    let mut k = 1;
    while k < grid.len() {
        let t_row = grid[k];
        let t_event = next
            .iter()
            .flatten()
            .copied()
            .filter(|&e| e > t)
            .fold(f64::INFINITY, f64::min);
        let (t_to, on_row, timed) = if t_event < t_row - eps {
            (t_event, false, true)
        } else if t_event <= t_row + eps {
            (t_event.max(t_row), true, true)
        } else {
            (t_row, true, false)
        };
        let interval = (|| -> Result<(f64, bool, bool)> {
            let (t_end, x_end, asked) =
                integrate(&mut slaves[PLANT], (t, x), t_to, tol, &mut stats)?;
            x = x_end;
            // The plant stopped early (it asked for an event): that instant is not the row's.
            let (t_now, on_row, event) = if asked && t_end < t_to - eps {
                (t_end, false, true)
            } else {
                (t_to.max(t_end), on_row, timed || asked)
            };
            slaves[PLANT].set_time(t_now)?;
            slaves[PLANT].set_continuous_states(&x)?;
            for &i in order.iter().filter(|&&i| i != PLANT) {
                slaves[i].set_time(t_now)?;
            }
            if event {
                for &i in order {
                    slaves[i].enter_event_mode()?;
                }
                event_iteration(slaves, &coupled, order, &mut next)?;
                stats.events += 1;
            }
            if on_row {
                row(slaves, &coupled, t_row, &mut run)?;
            }
            if event {
                for &i in order {
                    slaves[i].enter_continuous_time_mode()?;
                }
                slaves[PLANT].get_continuous_states(&mut x)?;
            }
            Ok((t_now, on_row, event))
        })();
        match interval {
            Ok((t_now, on_row, _)) => {
                t = t_now;
                if on_row {
                    k += 1;
                }
            }
            Err(error) => {
                if !coupled.recorded.is_empty() {
                    run.rows.truncate(run.recorded.len());
                }
                return Ok((run, Some(LoopFailure { time: t, error }), stats));
            }
        }
    }
    Ok((run, None, stats))
}

/// [`simulate_me_keeping_rows`] without the partial rows of a failure.
pub fn simulate_me(
    slaves: &mut [MeInstance],
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
    tol: Tolerance,
) -> Result<(CoupledRun, MeStats)> {
    match simulate_me_keeping_rows(slaves, scenario, h, stop, tol)? {
        (run, None, stats) => Ok((run, stats)),
        (_, Some(failure), _) => Err(failure.error),
    }
}

/// New ME instances named `plant`, `controller` (and `trajectory` if given) of the archives,
/// at the master's indices.
pub fn instantiate_all(
    plant: &Fmu,
    controller: &Fmu,
    trajectory: Option<&Fmu>,
) -> Result<Vec<MeInstance>> {
    let mut slaves = vec![
        plant.instantiate_me("plant")?,
        controller.instantiate_me("controller")?,
    ];
    if let Some(trajectory) = trajectory {
        slaves.push(trajectory.instantiate_me("trajectory")?);
    }
    Ok(slaves)
}

/// The ME closed loop on new instances ([`instantiate_all`]), run by [`simulate_me`], each
/// terminated in the Gauss-Seidel order, freed.
pub fn run_me(
    plant: &Fmu,
    controller: &Fmu,
    trajectory: Option<&Fmu>,
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
    tol: Tolerance,
) -> Result<(CoupledRun, MeStats)> {
    let mut slaves = instantiate_all(plant, controller, trajectory)?;
    let out = simulate_me(&mut slaves, scenario, h, stop, tol)?;
    for &i in gauss_seidel_order(slaves.len()) {
        slaves[i].terminate()?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_tolerance_is_the_documented_one_and_bad_ones_are_refused() {
        let t = Tolerance::default();
        assert_eq!((t.rtol, t.atol), (1e-10, 1e-12));
        assert!(t.check().is_ok());
        for bad in [0.0, -1e-9, f64::NAN, f64::INFINITY] {
            let e = Tolerance { rtol: bad, ..t }.check().unwrap_err();
            assert!(e.to_string().starts_with("--rtol "), "{e}");
            let e = Tolerance { atol: bad, ..t }.check().unwrap_err();
            assert!(e.to_string().starts_with("--atol "), "{e}");
        }
    }

    /// DOP853 as configured here (sparse output, the default tolerances) on an ODE with a
    /// known solution, the harmonic oscillator x'' = -x from (1, 0): x(t) = cos t to far
    /// better than 1e-8 over one period, with `solout` seeing every accepted step.
    #[test]
    fn dop853_meets_the_tolerance_on_a_known_solution() {
        struct Oscillator(usize);
        impl System<f64, Vector4<f64>> for Oscillator {
            fn system(&self, _t: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
                *dy = Vector4::new(y[2], y[3], -y[0], -y[1]);
            }
            fn solout(&mut self, _t: f64, _y: &Vector4<f64>, _dy: &Vector4<f64>) -> bool {
                self.0 += 1;
                false
            }
        }
        let tol = Tolerance::default();
        let period = 2.0 * std::f64::consts::PI;
        let mut s = Dop853::new(
            Oscillator(0),
            0.0,
            period,
            0.0,
            Vector4::new(1.0, 0.0, 0.0, 1.0),
            tol.rtol,
            tol.atol,
        );
        s.set_output(OutputType::Sparse);
        let stats = s.integrate().unwrap();
        let (t, y) = (*s.x_out().last().unwrap(), *s.y_out().last().unwrap());
        assert!((t - period).abs() < 1e-12, "{t}");
        // x1 = cos t, x2 = sin t.
        assert!((y[0] - 1.0).abs() < 1e-9, "{}", y[0]);
        assert!(y[1].abs() < 1e-9, "{}", y[1]);
        assert_eq!(s.x_out().len(), stats.accepted_steps as usize + 1);
    }
}
