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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// xd(t), m.
    pub x: Signal,
    /// yd(t), m.
    pub y: Signal,
    /// zd(t), m.
    pub z: Signal,
    /// ψd(t), rad.
    pub psi: Signal,
}

impl Reference {
    /// Eq. 49: xd = 0.5 sin(0.5t + 0.5), yd = 0.5 sin(0.5t), zd = 2 + 0.1t, ψd = π/6.
    pub fn eq49() -> Self {
        Self {
            x: Signal::sine(0.5, 0.5, 0.5),
            y: Signal::sine(0.5, 0.5, 0.0),
            z: Signal::ramp(2.0, 0.1),
            psi: Signal::constant(core::f64::consts::FRAC_PI_6),
        }
    }
    /// Eq. 51: as Eq. 49 with zd = 9 + 0.1t (the saturation experiment).
    pub fn eq51() -> Self {
        Self {
            z: Signal::ramp(9.0, 0.1),
            ..Self::eq49()
        }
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
        ReferenceSample { x, y, z, psi }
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
            },
            Reference {
                x: Signal::sine(1.0, 0.0, 0.4),
                y: Signal::sine(0.3, -0.5, 2.0),
                z: Signal {
                    rate: 0.2,
                    ..Signal::sine(0.7, -0.5, 0.0)
                },
                psi: Signal::sine(0.2, 0.5, 0.0),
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
