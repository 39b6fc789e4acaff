/// Where in the step an RK4 stage is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// At t, on the step's own state (stage 1).
    Start,
    /// At t + dt/2 (stages 2 and 3).
    Middle,
    /// At t + dt (stage 4).
    End,
}

/// One classical fourth-order Runge–Kutta step of `ẏ = f(t, y)` over `[t, t + dt]`.
///
/// The caller holds its inputs constant over the step (zero-order hold); `f` is
/// called with the stage and its time t, t + dt/2 (twice) and t + dt, so a
/// time-varying disturbance is sampled there (the stage lets the caller reuse
/// what it computed for the step's own state and for the shared half-step time).
#[inline(always)]
pub fn rk4_step<const N: usize>(
    mut f: impl FnMut(Stage, f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    dt: f64,
) -> [f64; N] {
    let h2 = 0.5 * dt;
    let axpy = |a: f64, k: &[f64; N]| -> [f64; N] { core::array::from_fn(|i| y[i] + a * k[i]) };
    let k1 = f(Stage::Start, t, y);
    let k2 = f(Stage::Middle, t + h2, &axpy(h2, &k1));
    let k3 = f(Stage::Middle, t + h2, &axpy(h2, &k2));
    let k4 = f(Stage::End, t + dt, &axpy(dt, &k3));
    let h6 = dt / 6.0;
    core::array::from_fn(|i| y[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 is exact for cubic polynomials in t: y' = 3t² integrates to t³.
    #[test]
    fn exact_for_cubic() {
        let y = rk4_step(|_, t, _y: &[f64; 1]| [3.0 * t * t], 1.0, &[1.0], 0.5);
        assert!((y[0] - 1.5f64 * 1.5 * 1.5).abs() < 1e-14);
    }
}
