//! The co-simulation master: the communication grid, connections between slaves, the
//! open-loop run of the plant alone and the closed loop of plant and controller.
//!
//! A fixed-step master (docs/design/fmi2-export.md §13) steps every slave from `t_k = start + k h`
//! (computed, never summed) over `h`, the last step cut to the stop time. Slaves are kept in a
//! `Vec<Slave>`; a [`Connection`] names an output of one and an input of another, resolved
//! once to value references ([`Link`]). The coupled plant + controller master
//! ([`run_coupled`], [`simulate_scenario`]) moves the links into each slave in Gauss-Seidel
//! order before the steps ([`exchange`]) or, with [`Algorithm::Jacobi`], reads every output
//! before it sets any input ([`exchange_with`]); the plant alone ([`run_open_loop`]) gets
//! its torques from a function of time instead. An optional third slave, the reference
//! trajectory ([`TRAJECTORY`]), feeds the controller's external reference inputs
//! ([`trajectory_connections`]); it goes first in the Gauss-Seidel order.
//!
//! The slaves may be instances of FMI 2.0 or FMI 3.0 archives ([`crate::slave`]): this is
//! the one coupling code of both versions (`closed-loop --fmi-version 3`), and the runs are
//! the same bit for bit (`integration-tests/tests/fmi3.rs`).

use fmi::traits::InstanceTag;

use crate::slave::{Fmu, MasterError, Result, Slave};

/// The plant's inputs, in the order of the torque arrays.
pub const PLANT_INPUTS: [&str; 2] = ["tau1", "tau2"];
/// The plant's outputs, in the order of [`Row::outputs`].
pub const PLANT_OUTPUTS: [&str; 6] = ["theta1", "theta2", "omega1", "omega2", "x", "y"];

/// The plant's outputs at one communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Time (s).
    pub time: f64,
    /// Joint angles (rad).
    pub theta1: f64,
    pub theta2: f64,
    /// Joint rates (rad/s).
    pub omega1: f64,
    pub omega2: f64,
    /// Arm-tip position (m).
    pub x: f64,
    pub y: f64,
}

impl Row {
    /// The CSV header of [`Row::csv_line`].
    pub const CSV_HEADER: &'static str = "time,theta1,theta2,omega1,omega2,x,y";

    /// A row from the values of [`PLANT_OUTPUTS`].
    pub fn from_outputs(time: f64, o: [f64; 6]) -> Row {
        let [theta1, theta2, omega1, omega2, x, y] = o;
        Row {
            time,
            theta1,
            theta2,
            omega1,
            omega2,
            x,
            y,
        }
    }

    /// The values of [`PLANT_OUTPUTS`].
    pub fn outputs(&self) -> [f64; 6] {
        [
            self.theta1,
            self.theta2,
            self.omega1,
            self.omega2,
            self.x,
            self.y,
        ]
    }

    /// Time and outputs as bit patterns, for bit-identity checks.
    pub fn to_bits(&self) -> [u64; 7] {
        let o = self.outputs();
        [
            self.time.to_bits(),
            o[0].to_bits(),
            o[1].to_bits(),
            o[2].to_bits(),
            o[3].to_bits(),
            o[4].to_bits(),
            o[5].to_bits(),
        ]
    }

    /// The row as CSV, each float in the shortest form that reads back to the same `f64`.
    pub fn csv_line(&self) -> String {
        let o = self.outputs();
        format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            self.time, o[0], o[1], o[2], o[3], o[4], o[5]
        )
    }
}

/// The communication steps `(t_k, h_k)` from `start` to `stop`: `t_k = start + k h`, `h_k = h`,
/// except a shorter last step when `(stop - start) / h` is not an integer (within a relative
/// 1e-9, so that `1.0 / 1e-3` gives 1000 full steps).
pub fn communication_steps(start: f64, h: f64, stop: f64) -> Result<Vec<(f64, f64)>> {
    if !(h.is_finite() && h > 0.0 && start.is_finite() && stop.is_finite() && stop > start) {
        return Err(MasterError::Usage(format!(
            "need a finite step > 0 and start < stop (start = {start}, step = {h}, stop = {stop})"
        )));
    }
    let ratio = (stop - start) / h;
    if ratio > 1e9 {
        return Err(MasterError::Usage(format!(
            "{ratio} steps of {h} from {start} to {stop} are too many"
        )));
    }
    let nearest = ratio.round();
    let at = |k: f64| start + k * h;
    // In range: 0 <= ratio <= 1e9.
    if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) && nearest >= 1.0 {
        return Ok((0..nearest as u64).map(|k| (at(k as f64), h)).collect());
    }
    let full = ratio.floor() as u64;
    let mut steps: Vec<(f64, f64)> = (0..full).map(|k| (at(k as f64), h)).collect();
    let t = at(full as f64);
    steps.push((t, stop - t));
    Ok(steps)
}

/// A connection from the variable `from.1` of slave `from.0` to the variable `to.1` of slave
/// `to.0` (indices into the master's slaves).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    pub from: (usize, String),
    pub to: (usize, String),
}

impl Connection {
    pub fn new(from: (usize, &str), to: (usize, &str)) -> Connection {
        Connection {
            from: (from.0, from.1.to_owned()),
            to: (to.0, to.1.to_owned()),
        }
    }
}

/// A [`Connection`] between Real variables, resolved to value references.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    pub from: usize,
    pub from_vr: u32,
    pub to: usize,
    pub to_vr: u32,
}

impl Link {
    /// Resolves `c` against `slaves`' model descriptions.
    pub fn resolve<Tag: InstanceTag>(slaves: &[Slave<Tag>], c: &Connection) -> Result<Link> {
        let vr = |(i, name): &(usize, String)| -> Result<u32> {
            let slave = slaves.get(*i).ok_or_else(|| {
                MasterError::Usage(format!("connection names slave {i} of {}", slaves.len()))
            })?;
            Ok(slave.fmu().real_refs(&[name.as_str()])?[0])
        };
        Ok(Link {
            from: c.from.0,
            from_vr: vr(&c.from)?,
            to: c.to.0,
            to_vr: vr(&c.to)?,
        })
    }

    /// Copies the value: `fmi2GetReal` on the source, `fmi2SetReal` on the destination.
    pub fn transfer<Tag: InstanceTag>(&self, slaves: &mut [Slave<Tag>]) -> Result<()> {
        let mut v = [0.0];
        slaves[self.from].get_real(&[self.from_vr], &mut v)?;
        slaves[self.to].set_real(&[self.to_vr], &v)
    }
}

/// The plant's input and output value references, resolved once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlantPorts {
    pub tau: [u32; 2],
    pub outputs: [u32; 6],
}

impl PlantPorts {
    pub fn resolve(fmu: &Fmu) -> Result<PlantPorts> {
        let tau = fmu.real_refs(&PLANT_INPUTS)?;
        let outputs = fmu.real_refs(&PLANT_OUTPUTS)?;
        Ok(PlantPorts {
            tau: [tau[0], tau[1]],
            outputs: std::array::from_fn(|i| outputs[i]),
        })
    }

    /// Sets `tau1`, `tau2`.
    pub fn set_tau<Tag: InstanceTag>(&self, slave: &mut Slave<Tag>, tau: [f64; 2]) -> Result<()> {
        slave.set_real(&self.tau, &tau)
    }

    /// Reads the outputs into a row stamped `time`.
    pub fn read<Tag: InstanceTag>(&self, slave: &mut Slave<Tag>, time: f64) -> Result<Row> {
        let mut o = [0.0; 6];
        slave.get_real(&self.outputs, &mut o)?;
        Ok(Row::from_outputs(time, o))
    }
}

/// Runs an instantiated (or reset) plant slave open loop from 0 to `stop`: sets `params`
/// (by name, while Instantiated), sets up the experiment with that stop time, initializes,
/// records the outputs at `t = 0`, then for each communication step `t_k = k h` sets
/// `tau1, tau2 = tau(t_k)`, steps, and records the outputs at `t_k + h_k`. Does not
/// terminate.
pub fn simulate_open_loop(
    slave: &mut Slave,
    params: &[(&str, f64)],
    tau: impl Fn(f64) -> [f64; 2],
    h: f64,
    stop: f64,
) -> Result<Vec<Row>> {
    let steps = communication_steps(0.0, h, stop)?;
    let ports = PlantPorts::resolve(slave.fmu())?;
    slave.set_all(params)?;
    slave.initialize(0.0, Some(stop))?;
    let mut rows = Vec::with_capacity(steps.len() + 1);
    rows.push(ports.read(slave, 0.0)?);
    for (t, hk) in steps {
        ports.set_tau(slave, tau(t))?;
        slave.do_step(t, hk)?;
        rows.push(ports.read(slave, t + hk)?);
    }
    Ok(rows)
}

/// The plant alone, open loop: a new instance (named after the model identifier) of `fmu`
/// run by [`simulate_open_loop`], then terminated and freed.
pub fn run_open_loop(
    fmu: &Fmu,
    params: &[(&str, f64)],
    tau: impl Fn(f64) -> [f64; 2],
    h: f64,
    stop: f64,
) -> Result<Vec<Row>> {
    let mut slave = fmu.instantiate(fmu.model_identifier())?;
    let rows = simulate_open_loop(&mut slave, params, tau, h, stop)?;
    slave.terminate()?;
    Ok(rows)
}

/// The controller's measured-angle inputs, in the order of the angle arrays.
pub const CONTROLLER_MEASUREMENTS: [&str; 2] = ["theta1", "theta2"];
/// The controller's external reference inputs.
pub const CONTROLLER_REFERENCES: [&str; 2] = ["theta1_ref", "theta2_ref"];
/// The controller's outputs, in the order of the torque arrays.
pub const CONTROLLER_OUTPUTS: [&str; 2] = ["tau1", "tau2"];

/// The controller's input and output value references, resolved once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControllerPorts {
    pub theta: [u32; 2],
    pub theta_ref: [u32; 2],
    pub tau: [u32; 2],
}

impl ControllerPorts {
    pub fn resolve(fmu: &Fmu) -> Result<ControllerPorts> {
        let pair = |names: [&str; 2]| -> Result<[u32; 2]> {
            let v = fmu.real_refs(&names)?;
            Ok([v[0], v[1]])
        };
        Ok(ControllerPorts {
            theta: pair(CONTROLLER_MEASUREMENTS)?,
            theta_ref: pair(CONTROLLER_REFERENCES)?,
            tau: pair(CONTROLLER_OUTPUTS)?,
        })
    }

    /// Sets the measured angles `theta1`, `theta2`.
    pub fn set_theta<Tag: InstanceTag>(
        &self,
        slave: &mut Slave<Tag>,
        theta: [f64; 2],
    ) -> Result<()> {
        slave.set_real(&self.theta, &theta)
    }

    /// Sets the external references `theta1_ref`, `theta2_ref`.
    pub fn set_theta_ref<Tag: InstanceTag>(
        &self,
        slave: &mut Slave<Tag>,
        theta_ref: [f64; 2],
    ) -> Result<()> {
        slave.set_real(&self.theta_ref, &theta_ref)
    }

    /// Reads the torques `tau1`, `tau2`.
    pub fn read_tau<Tag: InstanceTag>(&self, slave: &mut Slave<Tag>) -> Result<[f64; 2]> {
        let mut tau = [0.0; 2];
        slave.get_real(&self.tau, &mut tau)?;
        Ok(tau)
    }
}

/// Index of the plant in the coupled master's slaves.
pub const PLANT: usize = 0;
/// Index of the controller in the coupled master's slaves.
pub const CONTROLLER: usize = 1;
/// The order in which the coupled master feeds and steps its slaves (Gauss-Seidel): the
/// controller first (its torques follow the angles just measured), then the plant.
pub const GAUSS_SEIDEL_ORDER: [usize; 2] = [CONTROLLER, PLANT];

/// Index of the trajectory (the optional third slave) in the coupled master's slaves.
pub const TRAJECTORY: usize = 2;
/// The Gauss-Seidel order with the trajectory: the trajectory first (it has no inputs; its
/// references at `t_k` go into the controller), then the controller, then the plant.
pub const GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY: [usize; 3] = [TRAJECTORY, CONTROLLER, PLANT];

/// The Gauss-Seidel order of a coupled master with `slaves` slaves: [`GAUSS_SEIDEL_ORDER`]
/// for plant and controller, [`GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY`] with the trajectory.
pub fn gauss_seidel_order(slaves: usize) -> &'static [usize] {
    if slaves == 3 {
        &GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY
    } else {
        &GAUSS_SEIDEL_ORDER
    }
}

/// The connections of `system` (`scara_system`, the one place the coupled systems are
/// written) as the master's, each end the index of its component in `system.components`:
/// for both shipped systems the slave indices [`PLANT`], [`CONTROLLER`], [`TRAJECTORY`]
/// (checked by the tests).
pub fn system_connections(system: &scara_system::System) -> Vec<Connection> {
    let index = |name: &str| {
        system
            .component_index(name)
            .expect("scara_system's connections name its components")
    };
    system
        .connections
        .iter()
        .map(|c| {
            Connection::new(
                (index(c.from.component), c.from.variable),
                (index(c.to.component), c.to.variable),
            )
        })
        .collect()
}

/// The trajectory's reference angles into the controller's external reference inputs
/// (the controller needs `reference = 2`): the connections of `scara_system::TRAJECTORY`
/// that are not in the loop ([`scara_loop`]).
pub fn trajectory_connections() -> Vec<Connection> {
    let in_loop = scara_loop();
    system_connections(&scara_system::TRAJECTORY)
        .into_iter()
        .filter(|c| !in_loop.contains(c))
        .collect()
}

/// The connections of a coupled master with `slaves` slaves: those of `scara_system::ROBOT`
/// ([`scara_loop`]), and with the trajectory (3 slaves) those of
/// `scara_system::TRAJECTORY` (the loop, then [`trajectory_connections`]).
pub fn coupled_connections(slaves: usize) -> Vec<Connection> {
    if slaves == 3 {
        system_connections(&scara_system::TRAJECTORY)
    } else {
        scara_loop()
    }
}

/// The closed loop, `scara_system::ROBOT`'s connections: the plant's angles into the
/// controller's measurements, the controller's torques and their time stamp into the plant
/// (`tau_time`: the plant then holds each torque over the step it belongs to, whatever the
/// master's order; `plant-fmu/README.md`).
pub fn scara_loop() -> Vec<Connection> {
    system_connections(&scara_system::ROBOT)
}

/// Moves the values of `links` in Gauss-Seidel order: for each slave of `order`, the links
/// into it, each reading its source's current value (so a slave earlier in the order
/// already sees its new inputs when a later one reads its outputs).
pub fn exchange<Tag: InstanceTag>(
    slaves: &mut [Slave<Tag>],
    links: &[Link],
    order: &[usize],
) -> Result<()> {
    for &to in order {
        for link in links.iter().filter(|l| l.to == to) {
            link.transfer(slaves)?;
        }
    }
    Ok(())
}

/// Parameter names and values, set in order.
pub type Params<'a> = Vec<(&'a str, f64)>;

/// Splits `plant.name=value` / `controller.name=value` parameters into the plant's and the
/// controller's.
pub fn split_coupled_params<'a>(params: &[(&'a str, f64)]) -> Result<(Params<'a>, Params<'a>)> {
    let (mut plant, mut controller) = (Vec::new(), Vec::new());
    for &(name, value) in params {
        match name.split_once('.') {
            Some(("plant", n)) if !n.is_empty() => plant.push((n, value)),
            Some(("controller", n)) if !n.is_empty() => controller.push((n, value)),
            _ => {
                return Err(MasterError::Usage(format!(
                    "parameter `{name}`: expected plant.<name> or controller.<name>"
                )));
            }
        }
    }
    Ok((plant, controller))
}

/// Splits `plant.name=value` / `controller.name=value` / `trajectory.name=value` parameters
/// into the plant's, the controller's and the trajectory's (indexed by [`PLANT`],
/// [`CONTROLLER`], [`TRAJECTORY`]).
pub fn split_params_with_trajectory<'a>(params: &[(&'a str, f64)]) -> Result<[Params<'a>; 3]> {
    let mut split: [Params<'a>; 3] = Default::default();
    for &(name, value) in params {
        let slave = match name.split_once('.') {
            Some(("plant", n)) if !n.is_empty() => Some((PLANT, n)),
            Some(("controller", n)) if !n.is_empty() => Some((CONTROLLER, n)),
            Some(("trajectory", n)) if !n.is_empty() => Some((TRAJECTORY, n)),
            _ => None,
        };
        let Some((i, n)) = slave else {
            return Err(MasterError::Usage(format!(
                "parameter `{name}`: expected plant.<name>, controller.<name> or \
                 trajectory.<name>"
            )));
        };
        split[i].push((n, value));
    }
    Ok(split)
}

/// The closed loop at one communication point `t_k`: the plant's angles and the torques the
/// controller computes from them (direct feedthrough), which the plant then holds over
/// `[t_k, t_k+1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledRow {
    /// Time (s).
    pub time: f64,
    /// Joint angles (rad).
    pub theta: [f64; 2],
    /// Torques (N·m).
    pub tau: [f64; 2],
}

impl CoupledRow {
    /// The CSV header of [`CoupledRow::csv_line`].
    pub const CSV_HEADER: &'static str = "time,theta1,theta2,tau1,tau2";

    /// Time, angles and torques as bit patterns, for bit-identity checks.
    pub fn to_bits(&self) -> [u64; 5] {
        [
            self.time.to_bits(),
            self.theta[0].to_bits(),
            self.theta[1].to_bits(),
            self.tau[0].to_bits(),
            self.tau[1].to_bits(),
        ]
    }

    /// The row as CSV, each float in the shortest form that reads back to the same `f64`.
    pub fn csv_line(&self) -> String {
        format!(
            "{:e},{:e},{:e},{:e},{:e}",
            self.time, self.theta[0], self.theta[1], self.tau[0], self.tau[1]
        )
    }
}

/// The coupled master's co-simulation algorithm: the order of the exchange at a
/// communication point.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// At `t_k` the plant's angles go into the controller, then the controller's torques
    /// (computed from those angles: direct feedthrough) into the plant, then both step.
    #[default]
    GaussSeidel,
    /// As libcosim, Ecos and FMPy's `simulate_ssp` do it: every slave steps from `t_k` with
    /// the inputs set at `t_k`; at `t_k+1` all outputs are read first (the controller's
    /// torques still computed with its inputs from `t_k`), then all inputs are set. The
    /// controller's feedthrough thus acts on the previous point's angles: one step of delay.
    Jacobi,
    /// As the sequential schemes of many Python frameworks and FMU Manipulation Toolbox's
    /// `fmucontainer -sequential`: the slaves one after the other in [`Scenario::order`], each
    /// set from the outputs the others had *after their last step*, then stepped, then read.
    /// The slave after another thus holds over `[t_k, t_k+1]` what that one output at
    /// `t_k+1`.
    Staggered,
}

impl Algorithm {
    /// Every algorithm, in the order of their names on the command line.
    pub const ALL: [Algorithm; 3] = [
        Algorithm::GaussSeidel,
        Algorithm::Jacobi,
        Algorithm::Staggered,
    ];

    /// The command-line name: `gauss-seidel`, `jacobi` or `staggered`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::GaussSeidel => "gauss-seidel",
            Algorithm::Jacobi => "jacobi",
            Algorithm::Staggered => "staggered",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    type Err = String;

    /// `gauss-seidel`, `jacobi` or `staggered`; anything else is an error naming them.
    fn from_str(s: &str) -> std::result::Result<Algorithm, String> {
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("algorithm `{s}`: expected gauss-seidel, jacobi or staggered"))
    }
}

/// Moves the values of `links` with `algorithm`: Gauss-Seidel through [`exchange`] in
/// [`GAUSS_SEIDEL_ORDER`] (with the trajectory, [`GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY`]);
/// Jacobi reads every source first, then sets every destination (no slave sees another's new
/// inputs). A staggered master has no exchange of its own at a point (it sets each slave just
/// before its step, [`simulate_scenario_keeping_rows`]): here it reads and sets as Jacobi.
pub fn exchange_with(slaves: &mut [Slave], links: &[Link], algorithm: Algorithm) -> Result<()> {
    match algorithm {
        Algorithm::GaussSeidel => exchange(slaves, links, gauss_seidel_order(slaves.len())),
        Algorithm::Jacobi | Algorithm::Staggered => {
            let values = source_values(slaves, links)?;
            for (link, v) in links.iter().zip(values) {
                slaves[link.to].set_real(&[link.to_vr], &[v])?;
            }
            Ok(())
        }
    }
}

/// Every link's source value, read now, in the order of `links`.
fn source_values(slaves: &mut [Slave], links: &[Link]) -> Result<Vec<f64>> {
    let mut values = Vec::with_capacity(links.len());
    for link in links {
        let mut v = [0.0];
        slaves[link.from].get_real(&[link.from_vr], &mut v)?;
        values.push(v[0]);
    }
    Ok(values)
}

/// What a coupled run does beyond the plain loop.
#[derive(Debug, Clone, Default)]
pub struct Scenario<'a> {
    /// `plant.<name>` / `controller.<name>` (with the trajectory also `trajectory.<name>`)
    /// parameters, set while Instantiated.
    pub params: Vec<(&'a str, f64)>,
    /// A constant torque disturbance the master adds to the controller's torques before
    /// passing them to the plant (N·m). The recorded torques are the controller's.
    pub torque_offset: [f64; 2],
    /// Extra Real variables recorded at every communication point, as (slave index, name).
    pub record: Vec<(usize, &'a str)>,
    /// The co-simulation algorithm (default Gauss-Seidel).
    pub algorithm: Algorithm,
    /// The order in which a staggered master sets, steps and reads its slaves (indices
    /// [`PLANT`], [`CONTROLLER`], [`TRAJECTORY`], each once); `None`: the Gauss-Seidel order
    /// ([`gauss_seidel_order`]). Only for [`Algorithm::Staggered`].
    pub order: Option<Vec<usize>>,
}

/// A coupled run: one [`CoupledRow`] per communication point and, per row, the values of
/// [`Scenario::record`] in order.
#[derive(Debug, Clone, Default)]
pub struct CoupledRun {
    pub rows: Vec<CoupledRow>,
    pub recorded: Vec<Vec<f64>>,
}

impl CoupledRun {
    /// The time series of recorded variable `k` (index into [`Scenario::record`]).
    pub fn series(&self, k: usize) -> Vec<f64> {
        self.recorded.iter().map(|r| r[k]).collect()
    }
}

/// The coupled loop's value references, resolved once, and the exchange at a communication
/// point.
/// (The Model Exchange master, [`crate::model_exchange`], uses it too.)
pub(crate) struct CoupledLoop {
    pub(crate) links: Vec<Link>,
    pub(crate) plant: PlantPorts,
    pub(crate) controller: ControllerPorts,
    pub(crate) recorded: Vec<(usize, u32)>,
    pub(crate) torque_offset: [f64; 2],
}

impl CoupledLoop {
    pub(crate) fn resolve<Tag: InstanceTag>(
        slaves: &[Slave<Tag>],
        scenario: &Scenario<'_>,
    ) -> Result<CoupledLoop> {
        let links = coupled_connections(slaves.len())
            .iter()
            .map(|c| Link::resolve(slaves, c))
            .collect::<Result<Vec<_>>>()?;
        let recorded = scenario
            .record
            .iter()
            .map(|&(i, name)| {
                let slave = slaves.get(i).ok_or_else(|| {
                    MasterError::Usage(format!("no slave {i} to record `{name}` from"))
                })?;
                Ok((i, slave.fmu().real_refs(&[name])?[0]))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(CoupledLoop {
            links,
            plant: PlantPorts::resolve(slaves[PLANT].fmu())?,
            controller: ControllerPorts::resolve(slaves[CONTROLLER].fmu())?,
            recorded,
            torque_offset: scenario.torque_offset,
        })
    }

    /// The communication point `time` with `algorithm`; appends its row and recorded values
    /// to `run`. Gauss-Seidel: the exchange, the disturbance, then the angles, the torques
    /// (computed from those angles) and the recorded variables are read. Jacobi: the angles,
    /// the torques (computed with the controller's inputs of the previous point) and the
    /// recorded variables are read first, then the exchange and the disturbance set the
    /// inputs. Either way the row's torques are those the plant holds (before the
    /// disturbance is added) over the next step, and the recorded values are read with them.
    fn point(
        &self,
        slaves: &mut [Slave],
        algorithm: Algorithm,
        time: f64,
        run: &mut CoupledRun,
    ) -> Result<()> {
        let read_first = algorithm == Algorithm::Jacobi;
        if !read_first {
            exchange_with(slaves, &self.links, algorithm)?;
        }
        let mut theta = [0.0; 2];
        slaves[PLANT].get_real(&self.plant.outputs[..2], &mut theta)?;
        let tau = self.controller.read_tau(&mut slaves[CONTROLLER])?;
        let disturb = |slaves: &mut [Slave]| -> Result<()> {
            let d = self.torque_offset;
            if d != [0.0; 2] {
                self.plant
                    .set_tau(&mut slaves[PLANT], [tau[0] + d[0], tau[1] + d[1]])?;
            }
            Ok(())
        };
        if !read_first {
            disturb(slaves)?;
        }
        run.rows.push(CoupledRow { time, theta, tau });
        self.record(slaves, run)?;
        if read_first {
            exchange_with(slaves, &self.links, algorithm)?;
            disturb(slaves)?;
        }
        Ok(())
    }
}

impl CoupledLoop {
    /// The staggered master's communication point `time` ([`Algorithm::Staggered`]): each
    /// slave of `order` in turn gets its inputs from `outputs` (per link, the source's value
    /// as read after its last step; the disturbance added to the plant's torques), is stepped
    /// over `[time, time + hk]` and read into `outputs`. The row is taken when the plant has
    /// its inputs, before its step: its angles at `time` and the torques it was just given
    /// (the controller's). `hk = None`: only the row at the end of the run, with the torques
    /// the plant would be given next.
    fn staggered_point(
        &self,
        slaves: &mut [Slave],
        order: &[usize],
        outputs: &mut [f64],
        (time, hk): (f64, Option<f64>),
        run: &mut CoupledRun,
    ) -> Result<()> {
        for &i in order {
            for (link, &v) in self.links.iter().zip(outputs.iter()) {
                if link.to == i {
                    slaves[i].set_real(&[link.to_vr], &[v])?;
                }
            }
            if i == PLANT {
                let tau = self.torques_in(outputs);
                let d = self.torque_offset;
                if d != [0.0; 2] {
                    self.plant
                        .set_tau(&mut slaves[PLANT], [tau[0] + d[0], tau[1] + d[1]])?;
                }
                let mut theta = [0.0; 2];
                slaves[PLANT].get_real(&self.plant.outputs[..2], &mut theta)?;
                run.rows.push(CoupledRow { time, theta, tau });
                self.record(slaves, run)?;
            }
            let Some(hk) = hk else {
                continue;
            };
            slaves[i].do_step(time, hk)?;
            for (link, v) in self.links.iter().zip(outputs.iter_mut()) {
                if link.from == i {
                    let mut x = [0.0];
                    slaves[i].get_real(&[link.from_vr], &mut x)?;
                    *v = x[0];
                }
            }
        }
        Ok(())
    }

    /// The controller's torques among `outputs` (one value per link).
    fn torques_in(&self, outputs: &[f64]) -> [f64; 2] {
        let mut tau = [0.0; 2];
        for (link, &v) in self.links.iter().zip(outputs) {
            if link.to == PLANT
                && let Some(j) = self.plant.tau.iter().position(|&vr| vr == link.to_vr)
            {
                tau[j] = v;
            }
        }
        tau
    }

    /// Reads the recorded variables into `run` (nothing if none are recorded).
    pub(crate) fn record<Tag: InstanceTag>(
        &self,
        slaves: &mut [Slave<Tag>],
        run: &mut CoupledRun,
    ) -> Result<()> {
        if !self.recorded.is_empty() {
            let mut values = Vec::with_capacity(self.recorded.len());
            for &(i, vr) in &self.recorded {
                let mut v = [0.0];
                slaves[i].get_real(&[vr], &mut v)?;
                values.push(v[0]);
            }
            run.recorded.push(values);
        }
        Ok(())
    }
}

/// The staggered order of `scenario` for `slaves` slaves: its [`Scenario::order`] (checked:
/// every slave once), else the Gauss-Seidel order.
pub fn staggered_order(scenario: &Scenario<'_>, slaves: usize) -> Result<Vec<usize>> {
    let Some(order) = &scenario.order else {
        return Ok(gauss_seidel_order(slaves).to_vec());
    };
    let mut sorted = order.clone();
    sorted.sort_unstable();
    if sorted != (0..slaves).collect::<Vec<_>>() {
        return Err(MasterError::Usage(format!(
            "the staggered order {order:?} must name each of the {slaves} slaves once"
        )));
    }
    Ok(order.clone())
}

/// Runs an instantiated (or reset) plant and controller, `slaves[PLANT]` and
/// `slaves[CONTROLLER]`, in closed loop from 0 to `stop` with fixed steps `h` (docs/design/fmi2-export.md
/// §13) and the scenario's [`Algorithm`]: sets the scenario's parameters (while
/// Instantiated), sets both up with that stop time and initializes them; then at each
/// communication point `t_k` exchanges the angles and the torques (plus the scenario's
/// offset), recording a [`CoupledRow`] and the scenario's variables (Gauss-Seidel: after
/// the exchange, [`GAUSS_SEIDEL_ORDER`]; Jacobi: before it, at `t_0` too, where the
/// controller's torques are computed with its start inputs (no exchange in initialization
/// mode, as FMPy's `simulate_ssp`; libcosim and Ecos exchange there, which gives the same run
/// when the plant starts at the controller's start angles), and steps both over `[t_k, t_k + h_k]`. The last row is at `stop` (values there,
/// not stepped). Does not terminate.
///
/// With three slaves, `slaves[TRAJECTORY]` is the reference trajectory: its
/// `theta1_ref`, `theta2_ref` go into the controller's inputs of the same names
/// ([`coupled_connections`]), the parameters may also be `trajectory.<name>`
/// ([`split_params_with_trajectory`]), the Gauss-Seidel order is
/// [`GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY`], and the controller's inputs are set in
/// initialization mode (all three slaves are in it at once) before any slave leaves it.
pub fn simulate_scenario(
    slaves: &mut [Slave],
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
) -> Result<CoupledRun> {
    match simulate_scenario_keeping_rows(slaves, scenario, h, stop)? {
        (run, None) => Ok(run),
        (_, Some(failure)) => Err(failure.error),
    }
}

/// Where a coupled run stopped early ([`simulate_scenario_keeping_rows`]): the
/// communication point `t_k` whose exchange or step to `t_k + h_k` failed, and the error.
#[derive(Debug)]
pub struct LoopFailure {
    /// `t_k` (s): the rows of the run end at or just before it.
    pub time: f64,
    /// What failed (for a step: the slave's `fmi2DoStep` or `fmi3DoStep` and its status).
    pub error: MasterError,
}

impl LoopFailure {
    /// Whether a slave refused to go on from `t_k` (`fmi2DoStep` or `fmi3DoStep` returned
    /// Discard: for these FMUs, a state or an output that became non-finite).
    pub fn diverged(&self) -> bool {
        matches!(
            self.error,
            MasterError::Call {
                call: "fmi2DoStep" | "fmi3DoStep",
                status: crate::Status::Discard,
                ..
            }
        )
    }
}

/// [`simulate_scenario`], keeping what a failure in the loop leaves: the rows (and recorded
/// values) of every communication point up to the failure, with the failure itself. Errors
/// before the first step (parameters, initialization, unknown variables) are `Err`.
pub fn simulate_scenario_keeping_rows(
    slaves: &mut [Slave],
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
) -> Result<(CoupledRun, Option<LoopFailure>)> {
    if slaves.len() != 2 && slaves.len() != 3 {
        return Err(MasterError::Usage(format!(
            "the coupled master needs a plant and a controller, not {} slaves",
            slaves.len()
        )));
    }
    let steps = communication_steps(0.0, h, stop)?;
    let order = gauss_seidel_order(slaves.len());
    if scenario.order.is_some() && scenario.algorithm != Algorithm::Staggered {
        return Err(MasterError::Usage(format!(
            "an order of the slaves is for the staggered algorithm, not {}",
            scenario.algorithm
        )));
    }
    let staggered = match scenario.algorithm {
        Algorithm::Staggered => Some(staggered_order(scenario, slaves.len())?),
        _ => None,
    };
    let coupled = if slaves.len() == 2 {
        let (plant_params, controller_params) = split_coupled_params(&scenario.params)?;
        let coupled = CoupledLoop::resolve(slaves, scenario)?;
        slaves[PLANT].set_all(&plant_params)?;
        slaves[CONTROLLER].set_all(&controller_params)?;
        for &i in order {
            slaves[i].initialize(0.0, Some(stop))?;
        }
        coupled
    } else {
        let params = split_params_with_trajectory(&scenario.params)?;
        let coupled = CoupledLoop::resolve(slaves, scenario)?;
        for (slave, params) in slaves.iter_mut().zip(&params) {
            slave.set_all(params)?;
        }
        // All three in initialization mode, then the controller's inputs (the trajectory's
        // start references, the plant's start angles) set there, so that its reference
        // filter and predictor start at rest at them (as they would at a reference that
        // stays put); then out of initialization in Gauss-Seidel order.
        for &i in order {
            slaves[i].setup_experiment(None, 0.0, Some(stop))?;
            slaves[i].enter_initialization_mode()?;
        }
        for link in coupled.links.iter().filter(|l| l.to == CONTROLLER) {
            link.transfer(slaves)?;
        }
        for &i in order {
            slaves[i].exit_initialization_mode()?;
        }
        coupled
    };
    let mut run = CoupledRun {
        rows: Vec::with_capacity(steps.len() + 1),
        recorded: Vec::with_capacity(if coupled.recorded.is_empty() {
            0
        } else {
            steps.len() + 1
        }),
    };
    // The staggered master's outputs as read after each slave's last step: after
    // initialization, all of them.
    let mut outputs = match staggered {
        Some(_) => source_values(slaves, &coupled.links)?,
        None => Vec::new(),
    };
    let mut loop_step = |t: f64, hk: Option<f64>, run: &mut CoupledRun| -> Result<()> {
        if let Some(order) = &staggered {
            return coupled.staggered_point(slaves, order, &mut outputs, (t, hk), run);
        }
        coupled.point(slaves, scenario.algorithm, t, run)?;
        if let Some(hk) = hk {
            for &i in order {
                slaves[i].do_step(t, hk)?;
            }
        }
        Ok(())
    };
    let end = steps.last().map_or(0.0, |&(t, hk)| t + hk);
    let points = steps
        .iter()
        .map(|&(t, hk)| (t, Some(hk)))
        .chain([(end, None)]);
    for (t, hk) in points {
        if let Err(error) = loop_step(t, hk, &mut run) {
            // A row whose recorded values could not all be read is left out.
            if !coupled.recorded.is_empty() {
                run.rows.truncate(run.recorded.len());
            }
            return Ok((run, Some(LoopFailure { time: t, error })));
        }
    }
    Ok((run, None))
}

/// A scenario run on new instances named `plant` and `controller` of the two archives
/// (loaded in one process: the importer `dlopen`s them `RTLD_LOCAL`), terminated and freed.
pub fn run_scenario(
    plant: &Fmu,
    controller: &Fmu,
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
) -> Result<CoupledRun> {
    let slaves = vec![
        plant.instantiate("plant")?,
        controller.instantiate("controller")?,
    ];
    run_and_terminate(slaves, scenario, h, stop)
}

/// [`simulate_scenario`] on `slaves`, then each terminated in the Gauss-Seidel order of their
/// number ([`gauss_seidel_order`]); they are freed when dropped.
fn run_and_terminate(
    mut slaves: Vec<Slave>,
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
) -> Result<CoupledRun> {
    let run = simulate_scenario(&mut slaves, scenario, h, stop)?;
    for &i in gauss_seidel_order(slaves.len()) {
        slaves[i].terminate()?;
    }
    Ok(run)
}

/// [`run_scenario`] with the trajectory as the third slave: new instances named `plant`,
/// `controller` and `trajectory`, run in [`GAUSS_SEIDEL_ORDER_WITH_TRAJECTORY`] (or Jacobi),
/// terminated and freed. The scenario's parameters should select an external reference
/// (`controller.reference = 2`) and start the plant at the trajectory's start pose.
pub fn run_scenario_with_trajectory(
    plant: &Fmu,
    controller: &Fmu,
    trajectory: &Fmu,
    scenario: &Scenario<'_>,
    h: f64,
    stop: f64,
) -> Result<CoupledRun> {
    let slaves = vec![
        plant.instantiate("plant")?,
        controller.instantiate("controller")?,
        trajectory.instantiate("trajectory")?,
    ];
    run_and_terminate(slaves, scenario, h, stop)
}

/// The plant and controller in closed loop with parameters only ([`run_scenario`] of a
/// default [`Scenario`]): new instances named `plant` and `controller` of the two archives
/// (loaded in one process: the importer `dlopen`s them `RTLD_LOCAL`), run, terminated and
/// freed.
pub fn run_coupled(
    plant: &Fmu,
    controller: &Fmu,
    h: f64,
    stop: f64,
    params: &[(&str, f64)],
) -> Result<Vec<CoupledRow>> {
    let scenario = Scenario {
        params: params.to_vec(),
        ..Scenario::default()
    };
    Ok(run_scenario(plant, controller, &scenario, h, stop)?.rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The systems' components are the slaves at the master's indices, and their
    /// connections are the paper's loop with the torques' time stamp, plus the trajectory's
    /// two references.
    #[test]
    fn the_systems_give_the_loop_at_the_slave_indices() {
        let system = &scara_system::TRAJECTORY;
        for (i, name) in [
            (PLANT, "plant"),
            (CONTROLLER, "controller"),
            (TRAJECTORY, "trajectory"),
        ] {
            assert_eq!(system.component_index(name), Some(i), "{name}");
            if i != TRAJECTORY {
                assert_eq!(scara_system::ROBOT.component_index(name), Some(i), "{name}");
            }
        }
        let c = Connection::new;
        assert_eq!(
            scara_loop(),
            [
                c((PLANT, "theta1"), (CONTROLLER, "theta1")),
                c((PLANT, "theta2"), (CONTROLLER, "theta2")),
                c((CONTROLLER, "tau1"), (PLANT, "tau1")),
                c((CONTROLLER, "tau2"), (PLANT, "tau2")),
                c((CONTROLLER, "tau_time"), (PLANT, "tau_time")),
            ]
        );
        let references = [
            c((TRAJECTORY, "theta1_ref"), (CONTROLLER, "theta1_ref")),
            c((TRAJECTORY, "theta2_ref"), (CONTROLLER, "theta2_ref")),
        ];
        assert_eq!(trajectory_connections(), references);
        assert_eq!(coupled_connections(2), scara_loop());
        let mut all = scara_loop();
        all.extend(references);
        assert_eq!(coupled_connections(3), all);
    }
}
