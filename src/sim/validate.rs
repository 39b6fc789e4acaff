//! Every rule a config must satisfy, checked once before the first step.
//! Each failure names the field's dotted path, the value and what is allowed.

use super::config::*;
use crate::error::rules::{fmt, per_axis, positive, within, R};
use crate::error::ConfigError;
use crate::model::Range;
use crate::reference::Signal;

fn range(path: &str, r: &Range) -> R {
    within(&format!("{path}.min"), r.min, -1e6, 1e6)?;
    within(&format!("{path}.max"), r.max, -1e6, 1e6)?;
    if r.min < r.max {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            format!("{path}.min"),
            fmt(r.min),
            format!("must be below {path}.max = {}", fmt(r.max)),
        ))
    }
}

fn signal(path: &str, s: &Signal) -> R {
    within(&format!("{path}.offset"), s.offset, -1e4, 1e4)?;
    within(&format!("{path}.rate"), s.rate, -1e3, 1e3)?;
    within(&format!("{path}.amp"), s.amp, -1e4, 1e4)?;
    within(&format!("{path}.omega"), s.omega, -1e3, 1e3)?;
    within(&format!("{path}.phase"), s.phase, -1e4, 1e4)
}

/// Checks every field of `c`.
pub fn validate(c: &SimConfig) -> R {
    // Time grid
    positive("duration", c.duration, MAX_DURATION)?;
    within("dt", c.dt, DT_RANGE.0, DT_RANGE.1)?;
    let steps = c.steps();
    if !(1..=MAX_STEPS).contains(&steps) {
        return Err(ConfigError::invalid(
            "duration",
            fmt(c.duration),
            format!(
                "duration/dt = {steps} steps; must be between 1 and {MAX_STEPS} (dt = {})",
                fmt(c.dt)
            ),
        ));
    }
    if c.record_every < 1 {
        return Err(ConfigError::invalid(
            "record_every",
            c.record_every,
            "must be at least 1",
        ));
    }
    if c.trace_rows() > MAX_TRACE_ROWS {
        return Err(ConfigError::invalid(
            "record_every",
            c.record_every,
            format!(
                "gives {} trace rows for {steps} steps; at most {MAX_TRACE_ROWS} allowed (use record_every ≥ {})",
                c.trace_rows(),
                steps.div_ceil(MAX_TRACE_ROWS)
            ),
        ));
    }

    // Plant
    let p = &c.params;
    positive("params.m", p.m, 1e3)?;
    positive("params.l", p.l, 1e2)?;
    within("params.g", p.g, 0.0, 1e3)?;
    positive("params.ix", p.ix, 1e3)?;
    positive("params.iy", p.iy, 1e3)?;
    positive("params.iz", p.iz, 1e3)?;
    positive("params.b", p.b, 1e3)?;
    positive("params.d", p.d, 1e3)?;

    let l = &c.limits;
    range("limits.u1", &l.u1)?;
    range("limits.u2", &l.u2)?;
    range("limits.u3", &l.u3)?;
    range("limits.u4", &l.u4)?;
    range("limits.uxy", &l.uxy)?;
    if !(l.tilt_command_deg > 0.0 && l.tilt_command_deg < 90.0) {
        return Err(ConfigError::invalid(
            "limits.tilt_command_deg",
            fmt(l.tilt_command_deg),
            "must be greater than 0 and less than 90",
        ));
    }

    let dv = &c.divergence;
    if !(dv.max_tilt_deg > 0.0 && dv.max_tilt_deg < 90.0) {
        return Err(ConfigError::invalid(
            "divergence.max_tilt_deg",
            fmt(dv.max_tilt_deg),
            "must be greater than 0 and less than 90",
        ));
    }
    positive("divergence.max_position", dv.max_position, 1e9)?;

    let s = c.initial_state;
    for (name, v) in crate::model::State::names().iter().zip(s.to_array()) {
        within(&format!("initial_state.{name}"), v, -1e4, 1e4)?;
    }
    let tilt = crate::math::deg2rad(dv.max_tilt_deg);
    for (name, v) in [("phi", s.phi), ("theta", s.theta)] {
        if v.abs() >= tilt {
            return Err(ConfigError::invalid(
                format!("initial_state.{name}"),
                fmt(v),
                format!(
                    "must be within ±{} rad (divergence.max_tilt_deg = {})",
                    fmt(tilt),
                    fmt(dv.max_tilt_deg)
                ),
            ));
        }
    }

    signal("reference.x", &c.reference.x)?;
    signal("reference.y", &c.reference.y)?;
    signal("reference.z", &c.reference.z)?;
    signal("reference.psi", &c.reference.psi)?;

    let d = &c.disturbance;
    within("disturbance.scale", d.scale, -1e3, 1e3)?;
    within("disturbance.omega", d.omega, -1e3, 1e3)?;
    per_axis("disturbance.bias", &d.bias, |p, v| within(p, *v, -1e4, 1e4))?;
    per_axis("disturbance.amplitude", &d.amplitude, |p, v| {
        within(p, *v, -1e4, 1e4)
    })?;

    let co = &c.cascade;
    positive("cascade.dirty_tau", co.dirty_tau, 10.0)?;
    if co.dirty_tau < c.dt {
        return Err(ConfigError::invalid(
            "cascade.dirty_tau",
            fmt(co.dirty_tau),
            format!("must be at least dt = {}", fmt(c.dt)),
        ));
    }

    c.controller.validate(c.dt)
}
