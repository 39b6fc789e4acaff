//! Every rule a config must satisfy, checked once before the first step.
//! Each failure names the field's dotted path, the value and what is allowed.

use super::config::*;
use crate::disturbance::MAX_TERMS;
use crate::error::rules::{fmt, per_axis, positive, within, R};
use crate::error::ConfigError;
use crate::model::Range;
use crate::random::SEED_LIMIT;
use crate::reference::{ReferenceKind, Signal, Waypoint, MAX_WAYPOINTS};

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
    if c.reference.kind == ReferenceKind::Waypoints {
        waypoints("reference.points", &c.reference.points)?;
    }

    let d = &c.disturbance;
    within("disturbance.scale", d.scale, -1e3, 1e3)?;
    within("disturbance.omega", d.omega, -1e3, 1e3)?;
    per_axis("disturbance.bias", &d.bias, |p, v| within(p, *v, -1e4, 1e4))?;
    per_axis("disturbance.amplitude", &d.amplitude, |p, v| {
        within(p, *v, -1e4, 1e4)
    })?;

    if d.terms.len() > MAX_TERMS {
        return Err(ConfigError::invalid(
            "disturbance.terms",
            format!("a list of {}", d.terms.len()),
            format!("must have at most {MAX_TERMS} terms"),
        ));
    }
    for (i, t) in d.terms.iter().enumerate() {
        t.check(&format!("disturbance.terms.{i}"))?;
    }

    if c.random_seed >= SEED_LIMIT {
        return Err(ConfigError::invalid(
            "random_seed",
            c.random_seed,
            "must be an integer from 0 to 2^53 − 1 (9007199254740991)",
        ));
    }
    let n = &c.sensor_noise;
    within("sensor_noise.position", n.position, 0.0, 10.0)?;
    within("sensor_noise.angle", n.angle, 0.0, 1.0)?;
    within("sensor_noise.velocity", n.velocity, 0.0, 100.0)?;
    within("sensor_noise.rate", n.rate, 0.0, 100.0)?;
    if let Some(p) = &c.plant {
        let opt = |path: &str, v: Option<f64>, check: &dyn Fn(&str, f64) -> R| match v {
            Some(v) => check(path, v),
            None => Ok(()),
        };
        opt("plant.m", p.m, &|p, v| positive(p, v, 1e3))?;
        opt("plant.ix", p.ix, &|p, v| positive(p, v, 1e3))?;
        opt("plant.iy", p.iy, &|p, v| positive(p, v, 1e3))?;
        opt("plant.iz", p.iz, &|p, v| positive(p, v, 1e3))?;
        opt("plant.g", p.g, &|p, v| within(p, v, 0.0, 1e3))?;
    }
    within(
        "actuator.time_constant",
        c.actuator.time_constant,
        0.0,
        10.0,
    )?;

    let co = &c.cascade;
    positive("cascade.dirty_tau", co.dirty_tau, 10.0)?;
    if co.dirty_tau < c.dt {
        return Err(ConfigError::invalid(
            "cascade.dirty_tau",
            fmt(co.dirty_tau),
            format!("must be at least dt = {}", fmt(c.dt)),
        ));
    }

    c.controller.validate(c.dt)?;
    theory(c)
}

/// Waypoints: 1 to MAX_WAYPOINTS of them, the first at t = 0, times strictly
/// increasing, every value finite and in range.
fn waypoints(path: &str, points: &[Waypoint]) -> R {
    if points.is_empty() || points.len() > MAX_WAYPOINTS {
        return Err(ConfigError::invalid(
            path,
            format!("a list of {}", points.len()),
            format!("must have 1 to {MAX_WAYPOINTS} points when reference.kind is waypoints"),
        ));
    }
    for (i, w) in points.iter().enumerate() {
        let p = |field: &str| format!("{path}.{i}.{field}");
        within(&p("t"), w.t, 0.0, 1e4)?;
        within(&p("x"), w.x, -1e4, 1e4)?;
        within(&p("y"), w.y, -1e4, 1e4)?;
        within(&p("z"), w.z, -1e4, 1e4)?;
        within(&p("psi"), w.psi, -1e4, 1e4)?;
        if i == 0 && w.t != 0.0 {
            return Err(ConfigError::invalid(
                p("t"),
                fmt(w.t),
                "the first point must be at t = 0",
            ));
        }
        if i > 0 && w.t <= points[i - 1].t {
            return Err(ConfigError::invalid(
                p("t"),
                fmt(w.t),
                format!(
                    "must be after the previous point's t = {}",
                    fmt(points[i - 1].t)
                ),
            ));
        }
    }
    Ok(())
}

/// Checks `theory.*` of `c` (after the time grid and the controller).
fn theory(c: &SimConfig) -> R {
    let th = &c.theory;
    if let Epsilon::Set(e) = th.epsilon {
        positive("theory.epsilon", e, 1e12)?;
    }
    let p = &c.controller.proposed;
    let per_sample = 6 * (p.rbf_centres.len() * p.rbf_centres.len()) as u64;
    if th.record && c.trace_rows() * per_sample > MAX_WEIGHT_VALUES {
        return Err(ConfigError::invalid(
            "theory.record",
            "true",
            format!(
                "V3 needs the weights at every trace row: {} rows × {per_sample} weights exceed {MAX_WEIGHT_VALUES} values; raise record_every to at least {}",
                c.trace_rows(),
                c.steps().div_ceil(MAX_WEIGHT_VALUES / per_sample)
            ),
        ));
    }
    if th.weights_every > 0 {
        let snaps = c.steps().div_ceil(u64::from(th.weights_every));
        if snaps * per_sample > MAX_WEIGHT_VALUES {
            return Err(ConfigError::invalid(
                "theory.weights_every",
                th.weights_every,
                format!(
                    "gives {snaps} snapshots × {per_sample} weights, more than {MAX_WEIGHT_VALUES} values; use at least {}",
                    c.steps().div_ceil(MAX_WEIGHT_VALUES / per_sample)
                ),
            ));
        }
    }
    Ok(())
}
