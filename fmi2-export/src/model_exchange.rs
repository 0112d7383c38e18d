//! The generic bodies of the 10 FMI 2.0 Model Exchange functions (FMI 2.0.4 §3.2), all safe
//! code, for a model that implements [`ModelExchange`]. The shims that
//! [`export_model_exchange_and_cosim!`](crate::export_model_exchange_and_cosim) emits forward
//! here (re-exported from [`exports`](crate::exports)), with the same checks as every other
//! body: the handle, poisoning, the interface (an ME function on a Co-Simulation instance is
//! refused), the call sequence of §3.2.3, then every argument (NULL, counts, finiteness) before
//! the model is called, inside `catch_unwind`.
//!
//! The time is the layer's (`Sim::time`): `fmi2SetTime` sets it, and it must not go back
//! before the last event or completed integrator step (`Sim::time_floor`), behind which no
//! integrator steps. The continuous states are the table's ([`ModelInfo::states`]); there are
//! no event indicators (`numberOfEventIndicators = 0`): the models have time events only,
//! announced by `fmi2NewDiscreteStates`.
//!
//! [`ModelInfo::states`]: model_description::ModelInfo::states

use crate::exports::{CallError, CallResult, deliver_messages, dispatch, error, time_tolerance};
use crate::ffi::{
    Input, Out, Output, fmi2Boolean, fmi2EventInfo, fmi2False, fmi2OK, fmi2Real, fmi2Status,
    fmi2True,
};
use crate::instance::Instance;
use crate::logger::Category;
use crate::model::{ModelError, ModelExchange};
use crate::state::{Func, State};

/// The number of continuous states of `M` (the derivative rows of its table).
const fn states<M: ModelExchange>() -> usize {
    M::INFO.number_of_states()
}

/// A model's error in an ME call: `fmi2Error` (the standard allows `fmi2Discard` only where
/// an integrator can retry, which these models never need).
fn model_error(e: ModelError) -> CallError {
    match e {
        ModelError::Error(m) | ModelError::Discard(m) => CallError::Error(m),
    }
}

/// The count `n` the master passed for a vector of the `N` continuous states (`what`: the
/// argument's name), checked.
fn check_count<M: ModelExchange>(what: &str, n: usize) -> Result<(), CallError> {
    let expected = states::<M>();
    if n == expected {
        Ok(())
    } else {
        error(format!(
            "{what} = {n}, but {} has {expected} continuous states",
            M::INFO.model_identifier
        ))
    }
}

fn boolean(b: bool) -> fmi2Boolean {
    if b { fmi2True } else { fmi2False }
}

/// `fmi2SetTime`: the time of the next evaluations. It must be finite and not before the last
/// event or completed integrator step.
pub fn set_time<M: ModelExchange>(inst: Option<&mut Instance<M>>, time: fmi2Real) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        if !time.is_finite() {
            return error(format!("time = {time:?} is not finite"));
        }
        if time < sim.time_floor - time_tolerance(sim.time_floor) {
            return error(format!(
                "time = {time:?} is before {:?}, the last event or completed integrator step: \
                 the time must not go back",
                sim.time_floor
            ));
        }
        sim.model.set_time(time).map_err(model_error)?;
        sim.time = time;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetTime, body)
}

/// `fmi2SetContinuousStates`: exactly `N` finite values; nothing is stored otherwise.
pub fn set_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x: Input<'_, fmi2Real>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nx", x.len())?;
        let Ok(x) = x.get() else {
            return error("x is NULL");
        };
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return error(format!(
                "x[{i}] = {v:?} is not finite (continuous state {})",
                state_name::<M>(i)
            ));
        }
        inst.sim.model.set_continuous_states(x);
        Ok(fmi2OK)
    };
    dispatch(inst, Func::SetContinuousStates, body)
}

/// The name of continuous state `i` (for messages).
fn state_name<M: ModelExchange>(i: usize) -> &'static str {
    M::INFO
        .states()
        .nth(i)
        .and_then(|vr| M::INFO.variables.iter().find(|v| v.value_reference == vr))
        .map_or("?", |v| v.name)
}

/// `fmi2GetDerivatives`: the `N` derivatives at the current time, states and inputs; a
/// non-finite derivative is an error, never a silent NaN.
pub fn get_derivatives<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    dx: Output<'_, fmi2Real>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nx", dx.len())?;
        let Ok(dx) = dx.get() else {
            return error("derivatives is NULL");
        };
        let t = inst.sim.time;
        inst.sim.model.derivatives(t, dx);
        if let Some((i, v)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return error(format!(
                "the derivative of {} is {v:?} at t = {t:?}: the state or the inputs are \
                 outside what the model can evaluate",
                state_name::<M>(i)
            ));
        }
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetDerivatives, body)
}

/// `fmi2GetEventIndicators`: these FMUs have none (`numberOfEventIndicators = 0`), so `ni`
/// must be 0.
pub fn get_event_indicators<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    z: Output<'_, fmi2Real>,
) -> fmi2Status {
    let body = |_inst: &mut Instance<M>| {
        let n = z.len();
        if n != 0 {
            return error(format!(
                "ni = {n}, but {} has no event indicators (numberOfEventIndicators = 0)",
                M::INFO.model_identifier
            ));
        }
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetEventIndicators, body)
}

/// `fmi2GetContinuousStates`.
pub fn get_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x: Output<'_, fmi2Real>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nx", x.len())?;
        let Ok(x) = x.get() else {
            return error("x is NULL");
        };
        inst.sim.model.continuous_states(x);
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetContinuousStates, body)
}

/// `fmi2GetNominalsOfContinuousStates`.
pub fn get_nominals_of_continuous_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    x_nominal: Output<'_, fmi2Real>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        check_count::<M>("nx", x_nominal.len())?;
        let Ok(x) = x_nominal.get() else {
            return error("x_nominal is NULL");
        };
        inst.sim.model.nominals(x);
        Ok(fmi2OK)
    };
    dispatch(inst, Func::GetNominalsOfContinuousStates, body)
}

/// `fmi2CompletedIntegratorStep`: the step up to the current time is accepted (SetTime must
/// not go back behind it from now on). No model asks for an event or the end here.
pub fn completed_integrator_step<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
    enter_event_mode: Out<'_, fmi2Boolean>,
    terminate_simulation: Out<'_, fmi2Boolean>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (Some(enter), Some(terminate)) = (enter_event_mode.get(), terminate_simulation.get())
        else {
            return error("enterEventMode or terminateSimulation is NULL");
        };
        inst.sim.time_floor = inst.sim.time;
        *enter = fmi2False;
        *terminate = fmi2False;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::CompletedIntegratorStep, body)
}

/// `fmi2EnterEventMode` at the current time.
pub fn enter_event_mode<M: ModelExchange>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        let t = sim.time;
        sim.model.enter_event_mode(t);
        sim.time_floor = t;
        sim.state = State::EventMode;
        if inst.logger.enabled(Category::Events) {
            inst.logger.log(
                fmi2OK,
                Category::Events,
                &format!("fmi2EnterEventMode: t = {t:?}"),
            );
        }
        Ok(fmi2OK)
    };
    dispatch(inst, Func::EnterEventMode, body)
}

/// `fmi2NewDiscreteStates`: one step of the event iteration at the current time; the next
/// time event, if the model has one, must be later than now.
pub fn new_discrete_states<M: ModelExchange>(
    inst: Option<&mut Instance<M>>,
    event_info: Out<'_, fmi2EventInfo>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| -> CallResult {
        let Some(info) = event_info.get() else {
            return error("fmi2EventInfo is NULL");
        };
        let t = inst.sim.time;
        let update = inst.sim.model.new_discrete_states(t).map_err(model_error)?;
        if let Some(next) = update.next_event_time
            && !(next.is_finite() && next > t)
        {
            return error(format!(
                "internal error: the next time event {next:?} is not after t = {t:?}"
            ));
        }
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: boolean(update.new_discrete_states_needed),
            terminateSimulation: boolean(update.terminate_simulation),
            nominalsOfContinuousStatesChanged: fmi2False,
            valuesOfContinuousStatesChanged: boolean(update.values_of_continuous_states_changed),
            nextEventTimeDefined: boolean(update.next_event_time.is_some()),
            nextEventTime: update.next_event_time.unwrap_or(0.0),
        };
        let status = if inst.sim.model.has_messages() {
            deliver_messages(inst, Func::NewDiscreteStates, fmi2OK)
        } else {
            fmi2OK
        };
        Ok(status)
    };
    dispatch(inst, Func::NewDiscreteStates, body)
}

/// `fmi2EnterContinuousTimeMode`: the event iteration has converged.
pub fn enter_continuous_time_mode<M: ModelExchange>(inst: Option<&mut Instance<M>>) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let sim = &mut inst.sim;
        let t = sim.time;
        sim.model
            .enter_continuous_time_mode(t)
            .map_err(model_error)?;
        sim.state = State::ContinuousTimeMode;
        Ok(fmi2OK)
    };
    dispatch(inst, Func::EnterContinuousTimeMode, body)
}
