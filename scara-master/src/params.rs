//! What the command line may set and record, from the shipped FMUs' variable tables
//! (`fmu_registry::{plant, controller}`, the tables the archives' `modelDescription.xml` is
//! rendered from): names, units and display units, causality.
//!
//! - [`quantity`]: a value in the variable's unit, or with a unit suffix: the unit itself or
//!   one of its display units (`45deg` is `45 / (180/π)` rad: `value = (shown - offset) /
//!   factor`); any other suffix is refused, naming the units that fit.
//! - [`closed_loop_setting`] / [`open_loop_setting`]: a `--set` of `scara-master closed-loop`
//!   (`plant.<name>` / `controller.<name>`) or `open-loop` (a plant parameter), refused with a
//!   message when the name is unknown (the parameters' names follow, closest first), not
//!   settable (an output, a calculated parameter), an input the master drives every step
//!   (connected, [`master::scara_loop`]), or a reference input nothing drives.
//! - [`set_help`]: the settable variables with unit and start value, for `--help`.

use model_description::{Causality, ModelInfo, Unit, VarType, Variability, Variable};

use crate::master::{self, CONTROLLER, PLANT, TRAJECTORY};

/// The FMUs of the closed loop as the command line names them: the prefix, the slave index
/// and the variable table (the trajectory only with `--trajectory`).
pub const MODELS: [(&str, usize, &ModelInfo); 3] = [
    ("plant", PLANT, &fmu_registry::plant::PLANT),
    (
        "controller",
        CONTROLLER,
        &fmu_registry::controller::CONTROLLER,
    ),
    (
        "trajectory",
        TRAJECTORY,
        &fmu_registry::trajectory::TRAJECTORY,
    ),
];

/// The start value of the Real variable `name` of `info` in its table (the value the
/// archive's `modelDescription.xml` gives), if it has one.
pub fn real_start(info: &ModelInfo, name: &str) -> Option<f64> {
    match info.variable_by_name(name)?.ty {
        VarType::Real { start, .. } => start,
        _ => None,
    }
}

/// The controller's `reference` switch value that reads the external inputs (its table's
/// enum).
pub(crate) const EXTERNAL_REFERENCE: f64 = fmu_registry::controller::reference::EXTERNAL as f64;

/// The controller's reference inputs, which `scara-master` drives only from the trajectory
/// FMU (`--trajectory`), never from `--set`.
const REFERENCE_INPUTS: [&str; 2] = ["theta1_ref", "theta2_ref"];

/// The `<Unit>` of a Real variable, if it names one.
pub fn unit_of(info: &ModelInfo, v: &Variable) -> Option<&'static Unit> {
    match v.ty {
        VarType::Real {
            unit: Some(unit), ..
        } => info.unit(unit),
        _ => None,
    }
}

/// How the variable's values are shown: its display unit (name, factor, offset) if it has
/// one, else its unit with factor 1; `None` without a unit.
pub fn display(info: &ModelInfo, v: &Variable) -> Option<(&'static str, f64, f64)> {
    let unit = unit_of(info, v)?;
    let shown = match v.ty {
        VarType::Real {
            display_unit: Some(d),
            ..
        } => unit.display_unit(d),
        _ => None,
    };
    Some(shown.map_or((unit.name, 1.0, 0.0), |d| (d.name, d.factor, d.offset)))
}

/// `unit` and its display units, `|`-separated: `rad|deg`.
fn unit_names(unit: &Unit) -> String {
    std::iter::once(unit.name)
        .chain(unit.display_units.iter().map(|d| d.name))
        .collect::<Vec<_>>()
        .join("|")
}

/// A number, as `f64` reads it.
pub fn number(text: &str) -> Result<f64, String> {
    text.parse()
        .map_err(|_| format!("`{text}` is not a number"))
}

/// The value `text` for the variable `v` of `info` (called `full` in messages), in the
/// variable's unit: a plain number is in that unit already; `<number><unit>` (spaces allowed
/// between) converts from the unit or one of its display units. A suffix that is no unit of
/// the variable is refused, naming those that are.
pub fn quantity(info: &ModelInfo, v: &Variable, full: &str, text: &str) -> Result<f64, String> {
    let text = text.trim();
    if let Ok(value) = text.parse::<f64>() {
        return Ok(value);
    }
    let unit = unit_of(info, v);
    if let Some(unit) = unit {
        let candidates = std::iter::once((unit.name, 1.0, 0.0)).chain(
            unit.display_units
                .iter()
                .map(|d| (d.name, d.factor, d.offset)),
        );
        for (name, factor, offset) in candidates {
            let shown = text.strip_suffix(name).map(|n| n.trim_end().parse::<f64>());
            if let Some(Ok(shown)) = shown {
                return Ok((shown - offset) / factor);
            }
        }
    }
    // The longest prefix that is a number; the rest is what was meant as a unit.
    let split = (1..=text.len())
        .rev()
        .filter(|&i| text.is_char_boundary(i))
        .find(|&i| text[..i].trim_end().parse::<f64>().is_ok());
    match (split, unit) {
        (None, _) => Err(format!("`{text}` is not a number")),
        (Some(i), Some(unit)) => Err(format!(
            "`{}` is not a unit of {full} (its unit is {}; give {} or a plain number in {})",
            text[i..].trim(),
            unit.name,
            unit_names(unit),
            unit.name
        )),
        (Some(i), None) => Err(format!(
            "`{}`: {full} has no unit; give a plain number",
            text[i..].trim()
        )),
    }
}

/// Whether the variable takes values from the master at all (a parameter or an input).
fn settable(v: &Variable) -> bool {
    matches!(v.causality, Causality::Parameter | Causality::Input)
        && v.variability != Variability::Constant
}

/// The parameters of `info`: what `--set` is for (the inputs are the master's).
fn parameter_names(info: &ModelInfo) -> impl Iterator<Item = &'static str> + '_ {
    info.variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .map(|v| v.name)
}

/// `candidates` ordered by closeness to `name` (Damerau-Levenshtein distance, ignoring case;
/// ties keep their order).
pub fn closest_first<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Vec<&'a str> {
    let name = name.to_lowercase();
    let mut all: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(&name, &c.to_lowercase()), c))
        .collect();
    all.sort_by_key(|&(d, _)| d);
    all.into_iter().map(|(_, c)| c).collect()
}

/// The variable `name` of `info`, or why not: unknown (with the parameters' names, closest
/// first) or not settable.
fn lookup(info: &'static ModelInfo, full: &str, name: &str) -> Result<&'static Variable, String> {
    let Some(v) = info.variable_by_name(name) else {
        let names = closest_first(name, parameter_names(info)).join(", ");
        return Err(format!(
            "{} has no variable `{name}`; its parameters, closest first: {names}",
            info.model_name
        ));
    };
    if !settable(v) {
        let what = match v.causality {
            Causality::Output => "an output",
            Causality::CalculatedParameter => "a calculated parameter",
            Causality::Local => "a local variable",
            _ => "not settable",
        };
        return Err(format!(
            "{full} is {what} of {}: it cannot be set (--record {full} shows it)",
            info.model_name
        ));
    }
    Ok(v)
}

/// A `--set` of `scara-master closed-loop`: `plant.<name>=<value>` or
/// `controller.<name>=<value>` (or `trajectory.<name>=<value>`, which the command line
/// accepts with `--trajectory` only), the value converted to the variable's unit ([`quantity`]).
/// Refused (see the module documentation): unknown or unsettable names, the inputs the
/// closed loop connects, the controller's reference inputs and `controller.reference = 2`
/// (scara-master drives no reference input).
pub fn closed_loop_setting(kv: &str) -> Result<(String, f64), String> {
    let (full, text) = kv.split_once('=').ok_or("expected name=value")?;
    let model = full
        .split_once('.')
        .filter(|(_, n)| !n.is_empty())
        .and_then(|(prefix, name)| {
            let &(_, slave, info) = MODELS.iter().find(|(p, _, _)| *p == prefix)?;
            Some((name, slave, info))
        });
    let Some((name, slave, info)) = model else {
        return Err(format!(
            "`{full}`: expected plant.<name> or controller.<name> (with --trajectory also \
             trajectory.<name>)"
        ));
    };
    let v = lookup(info, full, name)?;
    if let Some(c) = master::scara_loop()
        .into_iter()
        .find(|c| c.to == (slave, name.to_owned()))
    {
        let from = format!("{}.{}", MODELS[c.from.0].0, c.from.1);
        let instead = if name == "tau_time" {
            "it is the time stamp of the controller's torques".to_owned()
        } else if slave == PLANT {
            format!("use --disturbance {name}={text} to add a torque")
        } else {
            format!("the plant's start angle is plant.{name}_start")
        };
        return Err(format!(
            "{full} is connected to {from} (the master sets it every step); {instead}"
        ));
    }
    if slave == CONTROLLER && REFERENCE_INPUTS.contains(&name) {
        return Err(format!(
            "{full}: the controller's reference inputs are driven only by ScaraTrajectory \
             (--trajectory line|circle connects trajectory.theta1_ref, theta2_ref to them; \
             its parameters are --set trajectory.<name>=value); without it the reference is \
             the internal step (controller.step_time, controller.step_theta1, \
             controller.step_theta2)"
        ));
    }
    let value = quantity(info, v, full, text)?;
    if slave == CONTROLLER && name == "reference" && value == EXTERNAL_REFERENCE {
        return Err(format!(
            "{full}=2 selects the external reference inputs theta1_ref, theta2_ref: \
             --trajectory line|circle sets it and drives them from ScaraTrajectory (leave \
             this --set out); without --trajectory keep the internal step \
             (controller.step_time, controller.step_theta1, controller.step_theta2)"
        ));
    }
    Ok((full.to_owned(), value))
}

/// A `--set` of `scara-master open-loop`: `<name>=<value>` of a plant parameter (the
/// torques are `--tau1`, `--tau2`).
pub fn open_loop_setting(kv: &str) -> Result<(String, f64), String> {
    let (name, text) = kv.split_once('=').ok_or("expected name=value")?;
    let info = &fmu_registry::plant::PLANT;
    let v = lookup(info, name, name)?;
    if v.causality == Causality::Input {
        return Err(format!(
            "{name} is the input the open loop sets every step; use --{name} {text}"
        ));
    }
    Ok((name.to_owned(), quantity(info, v, name, text)?))
}

/// `v` in the shortest form that reads back to the same `f64`, or with 7 significant digits
/// when that is shorter than the shortest form (a measured or converted value in a table).
pub fn short(v: f64) -> String {
    let exact = format!("{v}");
    let rounded = format!("{}", format!("{v:.6e}").parse::<f64>().unwrap_or(v));
    if rounded.len() < exact.len() {
        rounded
    } else {
        exact
    }
}

/// `v` without float noise, for the values of a run's settings the command line echoes (the
/// scenario line, the warnings; the shared rule 7 of `simulate` and `sweep`): rounded to 12
/// significant digits, then in the shortest form that reads back to that `f64`
/// (`1.4000000000000001` is `1.4`, `0.1 + 0.2` is `0.3`, `45deg` in rad is
/// `0.785398163397`). Non-finite values as Rust prints them.
pub fn plain(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let rounded: f64 = format!("{v:.11e}").parse().unwrap_or(v);
    format!("{rounded}")
}

/// The guard-rail warning for the `--set` text `kv` (`plant.name=value` /
/// `controller.name=value` / `trajectory.name=value`): an angle (a variable whose unit is
/// `rad`) given as a bare number (no unit suffix) larger than a turn in magnitude, |v| > 2π,
/// is almost surely meant in degrees: `warning: controller.step_theta1=45: 45 rad = 2578°;
/// did you mean 45deg?` (degrees rounded to an integer). `None` otherwise (a unit given, not
/// an angle, within a turn, not a known variable).
pub fn bare_angle_warning(kv: &str) -> Option<String> {
    let (full, text) = kv.split_once('=')?;
    let text = text.trim();
    let value: f64 = text.parse().ok()?;
    let (prefix, name) = full.split_once('.')?;
    let &(_, _, info) = MODELS.iter().find(|(p, _, _)| *p == prefix)?;
    let v = info.variable_by_name(name)?;
    let is_angle = unit_of(info, v).is_some_and(|u| u.name == "rad");
    (is_angle && value.abs() > std::f64::consts::TAU).then(|| {
        format!(
            "warning: {full}={text}: {} rad = {:.0}°; did you mean {text}deg?",
            plain(value),
            value * model_description::DEG_PER_RAD
        )
    })
}

/// One line per variable the `--set` of a command accepts, under a heading per FMU:
/// name (with `prefix.` if given), units, start value in the unit and the display unit.
/// Inputs are left out.
pub fn set_help(models: &[(Option<&str>, &'static ModelInfo)]) -> String {
    let mut out = String::new();
    for &(prefix, info) in models {
        out.push_str(&format!(
            "\n{} parameters (unit, start):\n",
            info.model_name
        ));
        for v in info
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            let name = prefix.map_or_else(|| v.name.to_owned(), |p| format!("{p}.{}", v.name));
            let (units, start) = match v.ty {
                VarType::Real { start, .. } => {
                    let units = unit_of(info, v).map_or_else(String::new, unit_names);
                    let start = start.map_or_else(String::new, |s| {
                        let mut text = short(s);
                        match display(info, v) {
                            Some((d, factor, offset))
                                if s != 0.0 && (factor != 1.0 || offset != 0.0) =>
                            {
                                text.push_str(&format!(" = {} {d}", short(s * factor + offset)));
                            }
                            _ => {}
                        }
                        text
                    });
                    (units, start)
                }
                VarType::Integer { start, min, max } => {
                    let range = match (min, max) {
                        (Some(a), Some(b)) => format!("integer {a}..{b}"),
                        _ => "integer".to_owned(),
                    };
                    (range, start.map_or_else(String::new, |s| s.to_string()))
                }
                VarType::Boolean { start } => (
                    "0|1".to_owned(),
                    start.map_or_else(String::new, |s| u8::from(s).to_string()),
                ),
                VarType::Enumeration { start, .. } => (
                    "enumeration".to_owned(),
                    start.map_or_else(String::new, |s| s.to_string()),
                ),
            };
            out.push_str(format!("  {name:<26} {units:<16} {start}").trim_end());
            out.push('\n');
        }
    }
    out.trim_end().to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_and_misfits_are_refused() {
        let (name, v) = closed_loop_setting("controller.step_theta1=45deg").unwrap();
        assert_eq!(name, "controller.step_theta1");
        assert!((v - std::f64::consts::FRAC_PI_4).abs() < 1e-15, "{v}");
        assert_eq!(
            closed_loop_setting("controller.step_theta1=0.5").unwrap().1,
            0.5
        );
        assert_eq!(
            closed_loop_setting("controller.step_theta1=0.5 rad")
                .unwrap()
                .1,
            0.5
        );
        assert_eq!(closed_loop_setting("plant.l1=70mm").unwrap().1, 0.07);
        assert_eq!(
            closed_loop_setting("controller.lambda1=0.02s").unwrap().1,
            0.02
        );
        assert_eq!(closed_loop_setting("controller.N=50 1/s").unwrap().1, 50.0);
        assert_eq!(closed_loop_setting("plant.m2=-1e-3").unwrap().1, -1e-3);
        let e = closed_loop_setting("controller.step_theta1=45mm").unwrap_err();
        assert_eq!(
            e,
            "`mm` is not a unit of controller.step_theta1 (its unit is rad; give rad|deg or a \
             plain number in rad)"
        );
        let e = closed_loop_setting("controller.mode=2deg").unwrap_err();
        assert!(e.contains("controller.mode has no unit"), "{e}");
        let e = closed_loop_setting("plant.m2=heavy").unwrap_err();
        assert_eq!(e, "`heavy` is not a number");
        assert_eq!(
            open_loop_setting("theta1_start=90deg").unwrap().1,
            std::f64::consts::FRAC_PI_2
        );
    }

    #[test]
    fn unknown_names_list_the_settable_ones_closest_first() {
        let e = closed_loop_setting("controller.lamda1=0.02").unwrap_err();
        assert!(
            e.starts_with(
                "ScaraController has no variable `lamda1`; its parameters, closest first: \
                 lambda1, lambda2, "
            ),
            "{e}"
        );
        // Every parameter is listed once.
        assert!(
            e.contains("step_theta2") && e.contains("master_delay"),
            "{e}"
        );
        assert!(
            !e.contains("Tr1_effective") && !e.contains("model_theta1"),
            "{e}"
        );
        let e = open_loop_setting("mm2=1").unwrap_err();
        assert!(
            e.contains("ScaraPlant has no variable `mm2`; its parameters, closest first: m2, m1"),
            "{e}"
        );
        assert_eq!(
            closest_first("kp1", ["Kd1", "Kp1", "N"]),
            ["Kp1", "Kd1", "N"]
        );
    }

    #[test]
    fn what_the_master_drives_is_refused() {
        assert_eq!(
            closed_loop_setting("plant.tau1=3").unwrap_err(),
            "plant.tau1 is connected to controller.tau1 (the master sets it every step); use \
             --disturbance tau1=3 to add a torque"
        );
        assert!(
            closed_loop_setting("controller.theta2=1")
                .unwrap_err()
                .starts_with("controller.theta2 is connected to plant.theta2")
        );
        for e in [
            closed_loop_setting("controller.reference=2").unwrap_err(),
            closed_loop_setting("controller.theta1_ref=0.5").unwrap_err(),
        ] {
            assert!(e.contains("reference"), "{e}");
            assert!(e.contains("controller.step_theta1"), "{e}");
        }
        assert_eq!(
            closed_loop_setting("controller.reference=1").unwrap().1,
            1.0
        );
        let e = closed_loop_setting("plant.theta1=1").unwrap_err();
        assert_eq!(
            e,
            "plant.theta1 is an output of ScaraPlant: it cannot be set (--record plant.theta1 \
             shows it)"
        );
        assert!(
            closed_loop_setting("controller.Tr1_effective=1")
                .unwrap_err()
                .contains("a calculated parameter")
        );
        assert_eq!(
            open_loop_setting("tau1=3").unwrap_err(),
            "tau1 is the input the open loop sets every step; use --tau1 3"
        );
    }

    #[test]
    fn the_help_lists_units_and_start_values() {
        let help = set_help(&[
            (Some("plant"), &fmu_registry::plant::PLANT),
            (Some("controller"), &fmu_registry::controller::CONTROLLER),
        ]);
        let line = |name: &str| {
            help.lines()
                .find(|l| l.split_whitespace().next() == Some(name))
                .unwrap_or_else(|| panic!("{name}: {help}"))
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
        };
        assert_eq!(
            line("controller.step_theta1"),
            "controller.step_theta1 rad|deg 0.5235988 = 30 deg"
        );
        assert_eq!(line("controller.mode"), "controller.mode integer 1..2 1");
        assert_eq!(line("plant.m2"), "plant.m2 kg 0.064");
        assert_eq!(line("plant.l1"), "plant.l1 m|mm 0.07");
        assert!(!help.contains("plant.tau1") && !help.contains("controller.theta1_ref"));
    }

    /// Rule 7: no float noise in what is printed; every value that has a short decimal form
    /// prints as it (the values here are the `f64`s nearest to the decimal, or sums that miss
    /// it by an ulp).
    #[test]
    fn printed_numbers_have_no_float_noise() {
        assert_eq!(1.1 + 0.3, 1.4000000000000001, "the noise this removes");
        assert_eq!(plain(1.1 + 0.3), "1.4");
        assert_eq!(plain(0.1 + 0.2), "0.3");
        assert_eq!(plain(1.0), "1");
        assert_eq!(plain(0.001), "0.001");
        assert_eq!(plain(-2.5e-7), "-0.00000025");
        assert_eq!(plain(std::f64::consts::FRAC_PI_4), "0.785398163397");
        assert_eq!(plain(f64::INFINITY), "inf");
        assert!(plain(f64::NAN).contains("NaN"));
    }

    /// Guard rail: an angle above a turn without a unit warns (and names the degrees, 45 rad
    /// = 45·180/π = 2578.31°); a unit, a smaller angle or a variable that is no angle do not.
    #[test]
    fn a_bare_angle_above_a_turn_warns() {
        assert_eq!(
            bare_angle_warning("controller.step_theta1=45").as_deref(),
            Some("warning: controller.step_theta1=45: 45 rad = 2578°; did you mean 45deg?")
        );
        assert_eq!(
            bare_angle_warning("plant.theta2_start=-7").as_deref(),
            Some("warning: plant.theta2_start=-7: -7 rad = -401°; did you mean -7deg?")
        );
        for quiet in [
            "controller.step_theta1=45deg",
            "controller.step_theta1=45 rad",
            "controller.step_theta1=6.28",
            "controller.step_theta1=-6.28",
            "plant.m2=45",
            "controller.lambda1=10",
            "controller.bogus=45",
            "controller.step_theta1",
        ] {
            assert_eq!(bare_angle_warning(quiet), None, "{quiet}");
        }
    }
}
