//! The anti-saturation auxiliary system of Eq. 27 and the remark after it,
//! and the alternative that replaces it as an option: the compensating signal
//! of command-filtered backstepping (Farrell, Polycarpou, Sharma, Dong,
//! "Command filtered backstepping", IEEE TAC 54(6), 2009), see
//! [`compensating_step`].

/// Which anti-saturation scheme runs when `anti_saturation` is on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum AntiSaturationScheme {
    /// The paper's auxiliary system λ of Eq. 27 (default).
    #[default]
    Eq27,
    /// Beyond the paper: the compensating signal χ of command-filtered
    /// backstepping, χ' = −k2 χ + bΔu, whose compensated error z2 − χ drives
    /// the adaptation law (Eq. 24) in place of z2; u = u0, no λ.
    CompensatingSignal,
}

/// One forward-Euler step of the compensating signal (Farrell et al. 2009,
/// Eq. 19 of their paper for the last step, written for one subsystem here):
///
/// ```text
/// χ' = −k2 χ + b Δu,   Δu = ū − u  (applied minus commanded)
/// ```
///
/// χ is what the saturation did to z2: the state of the stable filter
/// −k2 driven by the input deficit bΔu, so z2 − χ is the part of the error the
/// control law (and the network) can still act on.
#[inline]
pub fn compensating_step(chi: f64, b: f64, du: f64, k2: f64, dt: f64) -> f64 {
    chi + dt * (-k2 * chi + b * du)
}

/// How λ is initialised when saturation starts while λ is inactive.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum LambdaJump {
    /// λ0 = Δu/b, as the remark after Eq. 27 prints (default).
    #[default]
    DuOverB,
    /// λ0 = Δu, matching the scaling of Eq. 28.
    Du,
}

/// Eq. 27: `λ' = −kλ − g/λ + Δu` for |λ| ≥ ε, else 0, with
/// `g = |z2·b·Δu| + Δu²/2` and `Δu = ū − u`. g ≥ 0, so −g/λ always shrinks |λ|.
#[inline(always)]
pub fn lambda_dot(lam: f64, z2: f64, b: f64, du: f64, k: f64, eps: f64) -> f64 {
    if lam.abs() < eps {
        return 0.0;
    }
    let shrink = (z2 * b * du).abs() + 0.5 * du * du; // the paper's g
    -k * lam - shrink / lam + du
}

/// One forward-Euler step of Eq. 27 with a zero-crossing guard: a step that
/// would cross zero or land inside |λ| < ε sets λ = 0 (−g/λ is stiff near 0).
/// An inactive λ (|λ| < ε) is left as it is.
#[inline(always)]
pub fn lambda_step(lam: f64, z2: f64, b: f64, du: f64, k: f64, eps: f64, dt: f64) -> f64 {
    if lam.abs() < eps {
        return lam;
    }
    let next = lam + dt * lambda_dot(lam, z2, b, du, k, eps);
    if next * lam <= 0.0 || next.abs() < eps {
        0.0
    } else {
        next
    }
}

/// The jump that (re)starts the auxiliary system: when λ is inactive and
/// `u0 + λ` lies outside the limits, λ becomes Δu/b (or Δu), with Δu computed
/// from `u0 + λ`. Returns the λ to use in u = u0 + λ (Eq. 28).
#[inline(always)]
pub fn lambda_trigger(
    lam: f64,
    u0: f64,
    b: f64,
    limit: &crate::model::Range,
    jump: LambdaJump,
    eps: f64,
) -> f64 {
    if lam.abs() >= eps {
        return lam;
    }
    let trial = u0 + lam;
    let sat = limit.sat(trial);
    if sat == trial {
        return lam;
    }
    let du = sat - trial;
    match jump {
        LambdaJump::DuOverB => du / b,
        LambdaJump::Du => du,
    }
}
