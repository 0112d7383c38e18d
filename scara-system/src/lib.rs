//! The coupled SCARA systems, written once, as plain data.
//!
//! A [`System`] is what an SSP archive and a co-simulation master both need to know about a
//! coupled simulation: its components (FMUs of the registry, [`fmu_registry::FMUS`], each
//! under a short name: `plant`, `controller`, `trajectory`), its connections (an output of one
//! component into an input of another, by variable name) and its parameter sets (named,
//! typed values: an Integer switch is a [`Value::Integer`], never `2.0`). Two systems ship:
//!
//! - [`ROBOT`], `ScaraRobot`: the paper's loop, plant and controller, and the sets `jacobi`,
//!   `pid` and `uncompensated`, none bound (the FMUs' start values are the paper's IMC step);
//! - [`TRAJECTORY`], `ScaraTrajectory`: the same loop with the trajectory generator driving
//!   the controller's external reference; its `default` set (bound: the line of the tip) and
//!   `circle`.
//!
//! The loop is the paper's (plant `theta1`, `theta2` → controller; controller `tau1`, `tau2`
//! → plant) plus the torques' time stamp, controller `tau_time` → plant `tau_time`: with it a
//! sequential master that steps the controller first behaves, for the controller, like a
//! Jacobi one, which the controller detects and compensates (`master_algorithm = 0`, its
//! default), and the plant holds each torque over the step it belongs to whatever the
//! master's order (`plant-fmu/README.md`). So the loop needs no parameter set in any kind of
//! master.
//!
//! Nothing here runs an FMU. The lookups ([`System::link`], [`System::links`],
//! [`System::parameter`]) resolve names to the value references of the FMUs' `ModelInfo`
//! tables, and [`System::check`] proves every name, direction, type, unit and value against
//! them; [`ssp`] writes the systems as the SSP 1.0 archives `target/ssp/<name>.ssp`
//! (`cargo xtask fmu`). The masters (`scara-master`, `scara-abi-master`, `scara-bench`) build
//! their loops from [`System::links`].
#![deny(unsafe_code)]

pub mod ssp;

use std::fmt;

use fmu_registry::{FMUS, Fmu, trajectory};
use model_description::{BaseType, Causality, ModelInfo, VarType, Variable};

/// One coupled system: an SSP archive's `ssd:System` and a master's loop.
#[derive(Debug, Clone, Copy)]
pub struct System {
    /// The system's name, and the archive's file name without `.ssp`.
    pub name: &'static str,
    /// One sentence: what is coupled with what.
    pub description: &'static str,
    /// The FMUs, in the order a master indexes its slaves.
    pub components: &'static [Component],
    /// Output → input, in the order a master moves the values.
    pub connections: &'static [Connection],
    /// The bound set first, if there is one (libcosim applies the first binding by default).
    pub parameter_sets: &'static [ParameterSet],
}

/// One FMU of a system, under its short name (the `.ssd`'s component name and the prefix of
/// its parameters: `controller.mode`).
#[derive(Debug, Clone, Copy)]
pub struct Component {
    pub name: &'static str,
    pub fmu: &'static Fmu,
}

impl Component {
    /// The FMU's variable table.
    pub fn info(&self) -> &'static ModelInfo {
        self.fmu.info
    }

    /// The variable `name` of the FMU's table.
    pub fn variable(&self, name: &str) -> Option<&'static Variable> {
        self.fmu.info.variable_by_name(name)
    }
}

/// One variable of one component, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Port {
    pub component: &'static str,
    pub variable: &'static str,
}

/// An output of one component into an input of another.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
}

impl Connection {
    /// `from_component.from_variable` → `to_component.to_variable`.
    pub const fn new(
        from_component: &'static str,
        from_variable: &'static str,
        to_component: &'static str,
        to_variable: &'static str,
    ) -> Connection {
        Connection {
            from: Port {
                component: from_component,
                variable: from_variable,
            },
            to: Port {
                component: to_component,
                variable: to_variable,
            },
        }
    }
}

/// A typed value of a parameter set: an FMI Integer (the enumerated switches `mode`,
/// `reference`, `path`, `master_delay`, `master_algorithm`) or an FMI Real (in the variable's
/// SI unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Integer(i32),
    Real(f64),
}

impl Value {
    /// The value as an `f64` (exact for every `i32`), for a master whose parameter lists are
    /// `(name, f64)` and which sets each by its variable's type.
    pub fn as_f64(self) -> f64 {
        match self {
            Value::Integer(x) => f64::from(x),
            Value::Real(x) => x,
        }
    }
}

/// One value of a parameter set: `component.variable = value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    pub component: &'static str,
    pub variable: &'static str,
    pub value: Value,
}

impl Parameter {
    /// `component.variable = value`.
    pub const fn new(component: &'static str, variable: &'static str, value: Value) -> Parameter {
        Parameter {
            component,
            variable,
            value,
        }
    }

    /// `component.variable`, the name of the value in a system-level set (FMPy's
    /// `simulate_ssp`, a master's `--set`).
    pub fn qualified_name(&self) -> String {
        format!("{}.{}", self.component, self.variable)
    }
}

/// A named parameter set. Every set is complete: it names every value it needs, and a
/// master applies it on top of the FMUs' start values.
#[derive(Debug, Clone, Copy)]
pub struct ParameterSet {
    pub name: &'static str,
    /// Bound to its components in the `.ssd` (applied by a tool that applies every binding);
    /// otherwise shipped as a system-level set, applied on request.
    pub bound: bool,
    pub description: &'static str,
    pub values: &'static [Parameter],
}

impl ParameterSet {
    /// The value of `component.variable`, if the set gives one.
    pub fn value(&self, component: &str, variable: &str) -> Option<Value> {
        self.values
            .iter()
            .find(|p| p.component == component && p.variable == variable)
            .map(|p| p.value)
    }

    /// The values as `("component.variable", value as f64)`, in the set's order: the
    /// parameter list of a master that sets each value by its variable's type.
    pub fn qualified_f64(&self) -> Vec<(String, f64)> {
        self.values
            .iter()
            .map(|p| (p.qualified_name(), p.value.as_f64()))
            .collect()
    }
}

/// A [`Connection`] resolved against the components' tables: component indices (into
/// [`System::components`]), value references and the common base type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Link {
    pub from: usize,
    pub from_vr: u32,
    pub to: usize,
    pub to_vr: u32,
    pub base_type: BaseType,
}

/// Every problem [`System::check`] found, at once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problems {
    pub system: &'static str,
    pub list: Vec<String>,
}

impl fmt::Display for Problems {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} problem(s) in the SSP description of {}",
            self.list.len(),
            self.system
        )?;
        for p in &self.list {
            write!(f, "\n  {p}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Problems {}

impl System {
    /// The component named `name`.
    pub fn component(&self, name: &str) -> Option<&'static Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// The index of the component named `name` in [`System::components`].
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }

    /// The parameter set named `name`.
    pub fn parameter_set(&self, name: &str) -> Option<&'static ParameterSet> {
        self.parameter_sets.iter().find(|s| s.name == name)
    }

    /// The component and variable `port` names, or why not.
    pub fn port(&self, port: Port) -> Result<(usize, &'static Variable), String> {
        let i = self
            .component_index(port.component)
            .ok_or_else(|| format!("{}.ssd: no component named `{}`", self.name, port.component))?;
        let c = &self.components[i];
        let v = c.variable(port.variable).ok_or_else(|| {
            format!(
                "{}.ssd: {} ({}) has no variable `{}` (the model-description table {} lacks \
                 it)",
                self.name,
                c.name,
                c.info().model_identifier,
                port.variable,
                c.info().model_name
            )
        })?;
        Ok((i, v))
    }

    /// `c` resolved to component indices and value references; an error if a name is
    /// unknown, it does not go from an output to an input, or the two ends differ in base
    /// type or unit.
    pub fn link(&self, c: &Connection) -> Result<Link, String> {
        let (from, s) = self.port(c.from)?;
        let (to, e) = self.port(c.to)?;
        let what = format!(
            "{}.ssd: connection {}.{} -> {}.{}",
            self.name, c.from.component, c.from.variable, c.to.component, c.to.variable
        );
        if s.causality != Causality::Output || e.causality != Causality::Input {
            return Err(format!("{what} must go from an output to an input"));
        }
        if s.ty.base_type() != e.ty.base_type() {
            return Err(format!("{what} joins different types"));
        }
        if unit(&s.ty) != unit(&e.ty) {
            return Err(format!(
                "{what} joins different units ({:?} and {:?})",
                unit(&s.ty),
                unit(&e.ty)
            ));
        }
        Ok(Link {
            from,
            from_vr: s.value_reference,
            to,
            to_vr: e.value_reference,
            base_type: s.ty.base_type(),
        })
    }

    /// Every connection resolved ([`System::link`]), in order.
    pub fn links(&self) -> Result<Vec<Link>, String> {
        self.connections.iter().map(|c| self.link(c)).collect()
    }

    /// The value references of the connections from component `from` into component `to`,
    /// in connection order: `(outputs of from, inputs of to)`. For a master that moves them
    /// with one Get and one Set call.
    pub fn refs_between(&self, from: &str, to: &str) -> Result<(Vec<u32>, Vec<u32>), String> {
        let (from, to) = (self.index(from)?, self.index(to)?);
        Ok(self
            .links()?
            .into_iter()
            .filter(|l| l.from == from && l.to == to)
            .map(|l| (l.from_vr, l.to_vr))
            .unzip())
    }

    fn index(&self, name: &str) -> Result<usize, String> {
        self.component_index(name)
            .ok_or_else(|| format!("{}: no component named `{name}`", self.name))
    }

    /// `p` resolved: the component index and the variable; an error if a name is unknown,
    /// the variable is not a parameter, or the value is not of its type or not in its range.
    pub fn parameter(&self, p: &Parameter) -> Result<(usize, &'static Variable), String> {
        let (i, v) = self.port(Port {
            component: p.component,
            variable: p.variable,
        })?;
        if v.causality != Causality::Parameter {
            return Err(format!("{}.{} is not a parameter", p.component, p.variable));
        }
        if let Some(problem) = out_of_range(&v.ty, p.value) {
            return Err(format!("{}.{}: {problem}", p.component, p.variable));
        }
        Ok((i, v))
    }

    /// Every name the system uses exists in the tables, with the right causality, type, unit
    /// and range; the FMUs agree on the default experiment (a positive fixed step) and on
    /// their units. All problems at once.
    pub fn check(&self) -> Result<(), Problems> {
        let mut list = Vec::new();
        for c in self.connections {
            if let Err(e) = self.link(c) {
                list.push(e);
            }
        }
        for set in self.parameter_sets {
            for p in set.values {
                if let Err(e) = self.parameter(p) {
                    list.push(format!("parameter set `{}`: {e}", set.name));
                }
            }
        }
        if let Err(e) = ssp::system_units(self) {
            list.push(e);
        }
        let experiments: Vec<_> = self
            .components
            .iter()
            .map(|c| c.info().default_experiment)
            .collect();
        if experiments.windows(2).any(|w| w[0] != w[1]) {
            list.push(format!(
                "{}.ssd: the FMUs' default experiments differ ({experiments:?})",
                self.name
            ));
        }
        if let Some(ex) = experiments.first()
            && !(ex.step_size.is_finite() && ex.step_size > 0.0)
        {
            list.push(format!(
                "{}.ssd: the fixed step {} is not a positive number",
                self.name, ex.step_size
            ));
        }
        if list.is_empty() {
            Ok(())
        } else {
            Err(Problems {
                system: self.name,
                list,
            })
        }
    }
}

/// The unit of a Real, `None` for the other types.
fn unit(ty: &VarType) -> Option<&'static str> {
    match *ty {
        VarType::Real { unit, .. } => unit,
        _ => None,
    }
}

/// Why `value` cannot be given to a variable of type `ty`, if it cannot: an Integer must be
/// in `[min, max]`, a Real finite and in `[min, max]` (`(min, max]` with `min_exclusive`); an
/// Integer value for a Real variable, or the other way round, is refused.
pub fn out_of_range(ty: &VarType, value: Value) -> Option<String> {
    match (*ty, value) {
        (VarType::Integer { min, max, .. }, Value::Integer(x)) => {
            let low = min.is_some_and(|m| x < m);
            let high = max.is_some_and(|m| x > m);
            (low || high).then(|| format!("{x} outside [{min:?}, {max:?}]"))
        }
        (
            VarType::Real {
                min,
                max,
                min_exclusive,
                ..
            },
            Value::Real(x),
        ) => {
            let low = min.is_some_and(|m| if min_exclusive { x <= m } else { x < m });
            let high = max.is_some_and(|m| x > m);
            (!x.is_finite() || low || high).then(|| {
                format!(
                    "{x} outside {}{min:?}, {max:?}]",
                    if min_exclusive { "(" } else { "[" }
                )
            })
        }
        (ty, value) => Some(format!(
            "a {value:?} cannot be bound to a {:?} variable",
            ty.base_type()
        )),
    }
}

/// The registry entry whose model identifier is `id` (at compile time: a missing one fails
/// the build).
const fn registry(id: &str) -> &'static Fmu {
    let mut i = 0;
    while i < FMUS.len() {
        if model_description::const_str_eq(FMUS[i].info.model_identifier, id) {
            return &FMUS[i];
        }
        i += 1;
    }
    panic!("no FMU with this model identifier in fmu_registry::FMUS")
}

/// The plant, `plant`: component of both systems.
pub const PLANT: Component = Component {
    name: "plant",
    fmu: registry("ScaraPlant"),
};
/// The controller, `controller`: component of both systems.
pub const CONTROLLER: Component = Component {
    name: "controller",
    fmu: registry("ScaraController"),
};
/// The trajectory generator, `trajectory`: component of [`TRAJECTORY`].
pub const TRAJECTORY_GENERATOR: Component = Component {
    name: "trajectory",
    fmu: registry("ScaraTrajectory"),
};

/// Every system `cargo xtask fmu` writes, in this order.
pub const SYSTEMS: &[&System] = &[&ROBOT, &TRAJECTORY];

/// The paper's loop and the torques' time stamp, then the trajectory's references into the
/// controller ([`TRAJECTORY`]'s connections).
const LOOP_AND_REFERENCES: &[Connection] = &[
    Connection::new("plant", "theta1", "controller", "theta1"),
    Connection::new("plant", "theta2", "controller", "theta2"),
    Connection::new("controller", "tau1", "plant", "tau1"),
    Connection::new("controller", "tau2", "plant", "tau2"),
    Connection::new("controller", "tau_time", "plant", "tau_time"),
    Connection::new("trajectory", "theta1_ref", "controller", "theta1_ref"),
    Connection::new("trajectory", "theta2_ref", "controller", "theta2_ref"),
];

/// The loop: [`ROBOT`]'s connections.
const LOOP: &[Connection] = LOOP_AND_REFERENCES.split_at(5).0;

/// `ScaraRobot`: the paper's loop, plant and controller.
///
/// Its parameter sets: none bound (the FMUs' start values are the paper's IMC step, and the
/// controller detects the master's algorithm by itself), three system-level sets for users
/// who choose, in the order of their file names; each pins one value.
pub const ROBOT: System = System {
    name: "ScaraRobot",
    description: "Two-link SCARA robot (ScaraPlant) in closed loop with its IMC/PID position \
                  controller (ScaraController)",
    components: &[PLANT, CONTROLLER],
    connections: LOOP,
    parameter_sets: &[
        ParameterSet {
            name: "jacobi",
            bound: false,
            description: "IMC, the master's algorithm pinned to Jacobi (parallel): the one-step \
                          delay compensated whatever the order of the master's calls",
            values: &[Parameter::new(
                "controller",
                "master_algorithm",
                Value::Integer(2),
            )],
        },
        ParameterSet {
            name: "pid",
            bound: false,
            description: "PID (paper Table 3), the master's algorithm detected by the controller",
            values: &[Parameter::new("controller", "mode", Value::Integer(2))],
        },
        ParameterSet {
            name: "uncompensated",
            bound: false,
            description: "IMC pinned to Gauss-Seidel: under a Jacobi master, the one-step delay \
                          not compensated",
            values: &[Parameter::new(
                "controller",
                "master_delay",
                Value::Integer(0),
            )],
        },
    ],
};

/// The trajectory's default start pose (rad): the plant starts there, at rest.
const START: (f64, f64) = (0.0, trajectory::THETA2_START_DEFAULT);

/// The controller's `reference` value of its external inputs `theta1_ref`, `theta2_ref`.
const EXTERNAL_REFERENCE: i32 = 2;

/// The values every set of [`TRAJECTORY`] shares (every set is complete), then `path`.
macro_rules! trajectory_set {
    ($path:expr) => {
        &[
            Parameter::new("plant", "theta1_start", Value::Real(START.0)),
            Parameter::new("plant", "theta2_start", Value::Real(START.1)),
            Parameter::new(
                "controller",
                "reference",
                Value::Integer(EXTERNAL_REFERENCE),
            ),
            Parameter::new("trajectory", "path", Value::Integer($path)),
            Parameter::new("trajectory", "theta1_start", Value::Real(START.0)),
            Parameter::new("trajectory", "theta2_start", Value::Real(START.1)),
        ]
    };
}

/// `ScaraTrajectory`: the loop of [`ROBOT`] with ScaraTrajectory driving the controller's
/// external reference (as `scara-master closed-loop --trajectory line|circle`).
///
/// Its sets: `default` (bound: the external reference, the start pose and the path are what
/// this system is; the line) and `circle` (unbound), each complete.
pub const TRAJECTORY: System = System {
    name: "ScaraTrajectory",
    description: "Two-link SCARA robot (ScaraPlant) in closed loop with its IMC position \
                  controller (ScaraController), whose reference angles come from the \
                  trajectory generator (ScaraTrajectory)",
    components: &[PLANT, CONTROLLER, TRAJECTORY_GENERATOR],
    connections: LOOP_AND_REFERENCES,
    parameter_sets: &[
        ParameterSet {
            name: "default",
            bound: true,
            description: "Line of the tip (trajectory path = 2) as the controller's external \
                          reference; the plant starts at rest at the trajectory's start pose",
            values: trajectory_set!(trajectory::path_kind::LINE),
        },
        ParameterSet {
            name: "circle",
            bound: false,
            description: "Circle of the tip (trajectory path = 3) as the controller's external \
                          reference; otherwise as default",
            values: trajectory_set!(trajectory::path_kind::CIRCLE),
        },
    ],
};

#[cfg(test)]
mod tests {
    use std::f64::consts::FRAC_PI_2;

    use super::*;

    /// Every connection resolves, output to input, with the same base type and unit on both
    /// ends (checked here against the tables directly, not through `link`).
    #[test]
    fn every_connection_resolves_and_its_ends_agree() {
        for system in SYSTEMS {
            for c in system.connections {
                let from = system.component(c.from.component).unwrap();
                let to = system.component(c.to.component).unwrap();
                let s = from.variable(c.from.variable).unwrap();
                let e = to.variable(c.to.variable).unwrap();
                assert_eq!(s.causality, Causality::Output, "{c:?}");
                assert_eq!(e.causality, Causality::Input, "{c:?}");
                assert_eq!(s.ty.base_type(), e.ty.base_type(), "{c:?}");
                assert_eq!(unit(&s.ty), unit(&e.ty), "{c:?}");
                let link = system.link(c).unwrap();
                assert_eq!(system.components[link.from].name, c.from.component);
                assert_eq!(system.components[link.to].name, c.to.component);
                assert_eq!(link.from_vr, s.value_reference);
                assert_eq!(link.to_vr, e.value_reference);
            }
        }
    }

    /// Every set entry resolves to a parameter of its component, with a value of its type in
    /// its declared range.
    #[test]
    fn every_set_entry_resolves_and_is_in_range() {
        for system in SYSTEMS {
            for set in system.parameter_sets {
                for p in set.values {
                    let v = system
                        .component(p.component)
                        .and_then(|c| c.variable(p.variable))
                        .unwrap_or_else(|| panic!("{}: {p:?}", set.name));
                    assert_eq!(v.causality, Causality::Parameter, "{p:?}");
                    match (v.ty, p.value) {
                        (VarType::Integer { min, max, .. }, Value::Integer(x)) => {
                            assert!(min.is_none_or(|m| x >= m), "{p:?}");
                            assert!(max.is_none_or(|m| x <= m), "{p:?}");
                        }
                        (VarType::Real { min, max, .. }, Value::Real(x)) => {
                            assert!(x.is_finite());
                            assert!(min.is_none_or(|m| x >= m), "{p:?}");
                            assert!(max.is_none_or(|m| x <= m), "{p:?}");
                        }
                        (ty, value) => panic!("{p:?}: {value:?} for {ty:?}"),
                    }
                    assert!(system.parameter(p).is_ok(), "{p:?}");
                }
            }
            system.check().unwrap();
        }
    }

    /// The components are the registry's FMUs under their short names, in the order the
    /// masters index their slaves (plant 0, controller 1, trajectory 2).
    #[test]
    fn components_are_registry_entries() {
        let names: Vec<(&str, &str)> = TRAJECTORY
            .components
            .iter()
            .map(|c| (c.name, c.fmu.id()))
            .collect();
        assert_eq!(
            names,
            [
                ("plant", "ScaraPlant"),
                ("controller", "ScaraController"),
                ("trajectory", "ScaraTrajectory")
            ]
        );
        for c in TRAJECTORY.components {
            let entry = fmu_registry::by_id(c.fmu.id()).unwrap();
            assert_eq!(
                (c.fmu.package, c.fmu.folder, c.info().guid),
                (entry.package, entry.folder, entry.info.guid)
            );
        }
        assert_eq!(ROBOT.components.len(), 2);
    }

    /// The loop: angles to the controller, torques and their time stamp to the plant; the
    /// trajectory system adds the two references and nothing else.
    #[test]
    fn the_loop_and_the_references() {
        let plant = fmu_registry::plant::vr::THETA1;
        let links = ROBOT.links().unwrap();
        assert_eq!(links.len(), 5);
        assert_eq!(
            (links[0].from, links[0].from_vr, links[0].to),
            (0, plant, 1)
        );
        assert_eq!(
            ROBOT.refs_between("controller", "plant").unwrap(),
            (
                vec![
                    fmu_registry::controller::vr::TAU1,
                    fmu_registry::controller::vr::TAU2,
                    fmu_registry::controller::vr::TAU_TIME
                ],
                vec![
                    fmu_registry::plant::vr::TAU1,
                    fmu_registry::plant::vr::TAU2,
                    fmu_registry::plant::vr::TAU_TIME
                ]
            )
        );
        assert!(links.iter().all(|l| l.base_type == BaseType::Real));
        assert_eq!(&TRAJECTORY.connections[..5], ROBOT.connections);
        assert!(
            TRAJECTORY.connections[5..]
                .iter()
                .all(|c| c.from.component == "trajectory" && c.to.component == "controller")
        );
    }

    /// Integer switches are Integers; the sets' values as a master's `(name, f64)` list.
    #[test]
    fn sets_are_typed() {
        let pid = ROBOT.parameter_set("pid").unwrap();
        assert_eq!(pid.value("controller", "mode"), Some(Value::Integer(2)));
        assert_eq!(pid.qualified_f64(), [("controller.mode".to_owned(), 2.0)]);
        let default = TRAJECTORY.parameter_set("default").unwrap();
        assert_eq!(
            default.value("plant", "theta2_start"),
            Some(Value::Real(FRAC_PI_2))
        );
        assert_eq!(default.value("trajectory", "path"), Some(Value::Integer(2)));
        assert!(ROBOT.parameter_set("no_such_set").is_none());
    }

    #[test]
    fn bad_names_and_directions_are_errors() {
        let e = ROBOT
            .link(&Connection::new("controller", "tau1", "plant", "theta1"))
            .unwrap_err();
        assert!(e.contains("from an output to an input"), "{e}");
        let e = ROBOT
            .link(&Connection::new("plant", "theta1", "trajectory", "x"))
            .unwrap_err();
        assert!(e.contains("no component named `trajectory`"), "{e}");
        let e = ROBOT
            .parameter(&Parameter::new("controller", "mode", Value::Real(2.0)))
            .unwrap_err();
        assert!(e.contains("cannot be bound"), "{e}");
        let e = ROBOT
            .parameter(&Parameter::new("controller", "mode", Value::Integer(3)))
            .unwrap_err();
        assert!(e.contains("outside"), "{e}");
    }

    /// A connection whose ends have different units is refused (plant `omega1`, rad/s, into
    /// the controller's `theta1`, rad).
    #[test]
    fn different_units_are_an_error() {
        let e = ROBOT
            .link(&Connection::new("plant", "omega1", "controller", "theta1"))
            .unwrap_err();
        assert!(e.contains("different units"), "{e}");
    }
}
