//! The reference trajectory (Eqs. 49 and 51), with analytic derivatives.

use crate::math;
use serde::{Deserialize, Serialize};

/// `r(t) = offset + rate·t + amp·sin(omega·t + phase)`, which covers every
/// reference in the paper. Value, first and second derivative are analytic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Signal {
    /// Constant part (m or rad).
    pub offset: f64,
    /// Ramp slope (per second).
    pub rate: f64,
    /// Sine amplitude.
    pub amp: f64,
    /// Sine angular frequency, rad/s.
    pub omega: f64,
    /// Sine phase, rad.
    pub phase: f64,
}

/// A signal value with its first and second time derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// r(t)
    pub r: f64,
    /// ṙ(t)
    pub dr: f64,
    /// r̈(t)
    pub ddr: f64,
}

impl Signal {
    /// A constant.
    pub const fn constant(c: f64) -> Self {
        Self {
            offset: c,
            rate: 0.0,
            amp: 0.0,
            omega: 0.0,
            phase: 0.0,
        }
    }
    /// `amp·sin(omega·t + phase)`.
    pub const fn sine(amp: f64, omega: f64, phase: f64) -> Self {
        Self {
            offset: 0.0,
            rate: 0.0,
            amp,
            omega,
            phase,
        }
    }
    /// `offset + rate·t`.
    pub const fn ramp(offset: f64, rate: f64) -> Self {
        Self {
            offset,
            rate,
            amp: 0.0,
            omega: 0.0,
            phase: 0.0,
        }
    }
    /// Value and analytic derivatives at `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> Sample {
        let base = self.offset + self.rate * t;
        if self.amp == 0.0 {
            return Sample {
                r: base,
                dr: self.rate,
                ddr: 0.0,
            };
        }
        let (s, c) = math::sin_cos(self.omega * t + self.phase);
        Sample {
            r: base + self.amp * s,
            dr: self.rate + self.amp * self.omega * c,
            ddr: -self.amp * self.omega * self.omega * s,
        }
    }
}

/// Desired x, y, z and yaw. Roll and pitch commands come from the outer loop (Eq. 7).
///
/// `kind` picks the form: `sinusoid` (the paper's, Eq. 49: each of `x`, `y`,
/// `z`, `psi` is a [`Signal`]) or `waypoints` (docs/studies.md §5: minimum-jerk
/// segments through `points`; the signals are then unused). The other form's
/// fields stay in the config, so switching back and forth keeps both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Which form is used (`sinusoid` when omitted).
    #[serde(default)]
    pub kind: ReferenceKind,
    /// xd(t), m.
    pub x: Signal,
    /// yd(t), m.
    pub y: Signal,
    /// zd(t), m.
    pub z: Signal,
    /// ψd(t), rad.
    pub psi: Signal,
    /// The waypoints of `kind = waypoints`: times strictly increasing, the first at t = 0.
    #[serde(default)]
    pub points: Vec<Waypoint>,
}

/// The form of a [`Reference`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// offset + rate·t + amp·sin(omega·t + phase) per axis (Eqs. 49, 51).
    #[default]
    Sinusoid,
    /// Minimum-jerk segments between waypoints, holding after the last.
    Waypoints,
}

/// Most waypoints in one reference.
pub const MAX_WAYPOINTS: usize = 1000;

/// A point the reference passes through at rest (zero velocity and acceleration).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time, s.
    pub t: f64,
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// z, m.
    pub z: f64,
    /// ψ, rad.
    pub psi: f64,
}

impl Reference {
    /// Eq. 49: xd = 0.5 sin(0.5t + 0.5), yd = 0.5 sin(0.5t), zd = 2 + 0.1t, ψd = π/6.
    pub fn eq49() -> Self {
        Self {
            kind: ReferenceKind::Sinusoid,
            x: Signal::sine(0.5, 0.5, 0.5),
            y: Signal::sine(0.5, 0.5, 0.0),
            z: Signal::ramp(2.0, 0.1),
            psi: Signal::constant(core::f64::consts::FRAC_PI_6),
            points: Vec::new(),
        }
    }
    /// Eq. 51: as Eq. 49 with zd = 9 + 0.1t (the saturation experiment).
    pub fn eq51() -> Self {
        Self {
            z: Signal::ramp(9.0, 0.1),
            ..Self::eq49()
        }
    }
    /// Minimum-jerk segments through `points` (the sinusoid fields as Eq. 49's, unused).
    pub fn waypoints(points: Vec<Waypoint>) -> Self {
        Self {
            kind: ReferenceKind::Waypoints,
            points,
            ..Self::eq49()
        }
    }
}

/// The minimum-jerk quintic from `p0` to `p1` over `h` seconds at s = (t − t0)/h
/// in [0, 1]: p = p0 + (p1 − p0)(10s³ − 15s⁴ + 6s⁵), with its exact first and
/// second time derivatives (zero at both ends).
#[inline]
pub fn min_jerk(p0: f64, p1: f64, h: f64, s: f64) -> Sample {
    let d = p1 - p0;
    let s2 = s * s;
    let s3 = s2 * s;
    Sample {
        r: p0 + d * (s3 * (10.0 + s * (-15.0 + 6.0 * s))),
        dr: d * (s2 * (30.0 + s * (-60.0 + 30.0 * s))) / h,
        ddr: d * (s * (60.0 + s * (-180.0 + 120.0 * s))) / (h * h),
    }
}

/// The waypoint reference at t: the segment holding t (the last point's hold
/// after it). Cold and out of line: the paper's sinusoids keep a small step loop.
#[cold]
#[inline(never)]
fn waypoints_at(points: &[Waypoint], t: f64) -> ReferenceSample {
    let hold = |w: &Waypoint| {
        let c = |r| Sample {
            r,
            dr: 0.0,
            ddr: 0.0,
        };
        ReferenceSample {
            x: c(w.x),
            y: c(w.y),
            z: c(w.z),
            psi: c(w.psi),
        }
    };
    // First point after t; the segment is the one ending there.
    let next = points.partition_point(|w| w.t <= t);
    match (
        next.checked_sub(1).and_then(|i| points.get(i)),
        points.get(next),
    ) {
        (Some(a), Some(b)) => {
            let h = b.t - a.t;
            let s = (t - a.t) / h;
            ReferenceSample {
                x: min_jerk(a.x, b.x, h, s),
                y: min_jerk(a.y, b.y, h, s),
                z: min_jerk(a.z, b.z, h, s),
                psi: min_jerk(a.psi, b.psi, h, s),
            }
        }
        (Some(last), None) => hold(last),
        // Before the first point (validation puts it at t = 0): hold it.
        (None, Some(first)) => hold(first),
        (None, None) => ReferenceSample::default(),
    }
}

/// The references of one step: xd, yd, zd and ψd, each with its derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[allow(missing_docs)]
pub struct ReferenceSample {
    pub x: Sample,
    pub y: Sample,
    pub z: Sample,
    pub psi: Sample,
}

/// [`Reference`] ready for the step loop: signals that share a frequency share
/// one sin/cos of ωt, and each phase is applied by angle addition,
/// `sin(ωt + φ) = s + (s (cos φ − 1) + c sin φ)` (exact algebra; within an ulp
/// or two of evaluating each sine on its own).
#[derive(Clone, Debug)]
pub struct ReferenceEval {
    /// The waypoints, when the reference is of that kind (else empty).
    points: Vec<Waypoint>,
    signals: [Signal; 4],
    /// (sin φ, cos φ − 1) per signal.
    phase: [(f64, f64); 4],
    /// An earlier signal with the same ω whose sin/cos of ωt this one reuses.
    share: [Option<usize>; 4],
}

impl ReferenceEval {
    /// Prepares `r` (x, y, z, ψ).
    pub fn new(r: &Reference) -> Self {
        let signals = [r.x, r.y, r.z, r.psi];
        let waves = |j: usize| signals[j].amp != 0.0;
        Self {
            points: match r.kind {
                ReferenceKind::Sinusoid => Vec::new(),
                ReferenceKind::Waypoints => r.points.clone(),
            },
            signals,
            phase: signals.map(|sig| math::rotation(sig.phase)),
            share: core::array::from_fn(|i| {
                (0..i).find(|&j| waves(i) && waves(j) && signals[j].omega == signals[i].omega)
            }),
        }
    }

    /// xd, yd, zd, ψd with their derivatives at `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> ReferenceSample {
        let mut wave = [(0.0, 0.0); 4];
        let mut out = [Sample::default(); 4];
        for i in 0..4 {
            let sig = &self.signals[i];
            let base = sig.offset + sig.rate * t;
            if sig.amp == 0.0 {
                out[i] = Sample {
                    r: base,
                    dr: sig.rate,
                    ddr: 0.0,
                };
                continue;
            }
            wave[i] = match self.share[i] {
                Some(j) => wave[j],
                None => math::sin_cos(sig.omega * t),
            };
            let (s, c) = math::rotate(wave[i], self.phase[i]);
            out[i] = Sample {
                r: base + sig.amp * s,
                dr: sig.rate + sig.amp * sig.omega * c,
                ddr: -sig.amp * sig.omega * sig.omega * s,
            };
        }
        let [x, y, z, psi] = out;
        if self.points.is_empty() {
            ReferenceSample { x, y, z, psi }
        } else {
            waypoints_at(&self.points, t)
        }
    }
}

impl Default for Reference {
    fn default() -> Self {
        Self::eq49()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step loop's evaluator gives each signal's own value and derivatives
    /// to a few ulps of its scale, whichever signals share a frequency: a
    /// constant with the same ω as a sine (it must not lend its zero "wave"),
    /// equal ω with different phases, different ω, ω = 0 and negative ω.
    #[test]
    fn shared_frequencies_match_each_signal() {
        let cases = [
            Reference::eq49(),
            Reference {
                x: Signal {
                    omega: 0.5,
                    ..Signal::constant(1.0)
                },
                y: Signal::sine(0.5, 0.5, 0.0),
                z: Signal::sine(2.0, 0.5, -1.3),
                psi: Signal::sine(0.1, 0.7, 0.2),
                ..Reference::eq49()
            },
            Reference {
                x: Signal::sine(1.0, 0.0, 0.4),
                y: Signal::sine(0.3, -0.5, 2.0),
                z: Signal {
                    rate: 0.2,
                    ..Signal::sine(0.7, -0.5, 0.0)
                },
                psi: Signal::sine(0.2, 0.5, 0.0),
                ..Reference::eq49()
            },
        ];
        for r in &cases {
            let eval = ReferenceEval::new(r);
            for k in 0..3000 {
                let t = k as f64 * 0.01;
                let got = eval.at(t);
                for (g, s) in [r.x, r.y, r.z, r.psi]
                    .iter()
                    .zip([got.x, got.y, got.z, got.psi])
                {
                    let want = g.at(t);
                    let tol = 8.0 * f64::EPSILON;
                    let scale = g.offset.abs() + (g.rate * t).abs() + g.amp.abs();
                    assert!(
                        (s.r - want.r).abs() <= tol * scale,
                        "{g:?} t={t}: {s:?} vs {want:?}"
                    );
                    let w = g.amp.abs() * g.omega.abs();
                    assert!(
                        (s.dr - want.dr).abs() <= tol * (g.rate.abs() + w),
                        "{g:?} t={t}"
                    );
                    assert!(
                        (s.ddr - want.ddr).abs() <= tol * w * g.omega.abs(),
                        "{g:?} t={t}"
                    );
                }
            }
        }
        // Only waving signals with equal ω share.
        let eval = ReferenceEval::new(&cases[1]);
        assert_eq!(eval.share, [None, None, Some(1), None]);
    }
}
