//! The co-simulation master: the communication grid, connections between slaves, and the
//! open-loop run of the plant alone.
//!
//! A fixed-step master (fmi2-export.md §13) steps every slave from `t_k = start + k h`
//! (computed, never summed) over `h`, the last step cut to the stop time. Slaves are kept in a
//! `Vec<Slave>`; a [`Connection`] names an output of one and an input of another, resolved
//! once to value references ([`Link`]). The coupled plant + controller master moves the
//! links into each slave in Gauss-Seidel order before the steps; the plant alone, here, gets
//! its torques from a function of time instead.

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
    pub fn resolve(slaves: &[Slave], c: &Connection) -> Result<Link> {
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
    pub fn transfer(&self, slaves: &mut [Slave]) -> Result<()> {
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
    pub fn set_tau(&self, slave: &mut Slave, tau: [f64; 2]) -> Result<()> {
        slave.set_real(&self.tau, &tau)
    }

    /// Reads the outputs into a row stamped `time`.
    pub fn read(&self, slave: &mut Slave, time: f64) -> Result<Row> {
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
