//! The RBF network of Eqs. 22–24 that learns the lumped disturbance online.

use crate::math;

/// Gaussian basis on a tensor grid of centres (Eq. 22):
/// `ξj(e) = exp(−‖e − dj‖² / (2w²))`, centre j = (c[j div n], c[j mod n]),
/// the first input (position error) being the slow index.
///
/// Because the grid is a tensor product, ξj = g1[j div n] · g2[j mod n] with
/// `g(e) = exp(−(e − c)² / (2w²))` per input. On an evenly spaced grid (the
/// default) ξ takes three exponentials, not 2n: from the middle centre,
/// `g[mid ± i] = g[mid] · R^{±i} · q[i]` with `R = exp(2hk(e − c_mid))` and
/// `q[i] = exp(−h²k i²)` precomputed (k = 1/(2w²), h the spacing), and the two
/// g[mid] are one joint exponential. This is exact algebra; rounding differs
/// from direct evaluation by a few ulps (tested below and by the vectors).
#[derive(Clone, Debug)]
pub struct RbfBasis {
    centres: Vec<f64>,
    k: f64,
    /// Set when the grid is evenly spaced and the Gaussians overlap enough for
    /// the two-exponential form to stay in range (h²k ≤ 50).
    even: Option<EvenGrid>,
    g1: [f64; MAX_CENTRES],
    g2: [f64; MAX_CENTRES],
}

/// Most centres per input (the config allows up to this many).
pub const MAX_CENTRES: usize = crate::sim::config::MAX_RBF_CENTRES;

#[derive(Clone, Debug)]
struct EvenGrid {
    /// The middle centre c[(n − 1)/2].
    c_mid: f64,
    /// Largest |e − c_mid| for which R^{±(n−1)/2} stays below e^700.
    max_offset: f64,
    /// 2hk
    two_hk: f64,
    /// q[i] = exp(−h²k i²)
    q: [f64; MAX_CENTRES],
}

impl RbfBasis {
    /// A basis with `centres` on both inputs and width `w`. The config has been
    /// validated (1 to 15 finite centres; w > 0).
    pub fn new(centres: &[f64], width: f64) -> Self {
        let centres = &centres[..centres.len().min(MAX_CENTRES)];
        let n = centres.len();
        let k = 1.0 / (2.0 * width * width);
        let even = (n >= 2)
            .then(|| (centres[n - 1] - centres[0]) / (n - 1) as f64)
            .filter(|&h| {
                h > 0.0
                    && h * h * k <= 50.0
                    && centres
                        .iter()
                        .enumerate()
                        .all(|(j, c)| (c - (centres[0] + j as f64 * h)).abs() <= 1e-12 * h)
            })
            .map(|h| EvenGrid {
                c_mid: centres[(n - 1) / 2],
                max_offset: 700.0 / (2.0 * h * k * (n / 2).max(1) as f64),
                two_hk: 2.0 * h * k,
                q: core::array::from_fn(|i| math::exp(-h * h * k * (i * i) as f64)),
            });
        Self {
            centres: centres.to_vec(),
            k,
            even,
            g1: [0.0; MAX_CENTRES],
            g2: [0.0; MAX_CENTRES],
        }
    }

    /// Number of neurons N = n².
    pub fn len(&self) -> usize {
        self.centres.len() * self.centres.len()
    }

    /// Always false: a basis has at least one centre.
    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The N centres dj in neuron order.
    pub fn centres(&self) -> Vec<[f64; 2]> {
        let c = &self.centres;
        c.iter()
            .flat_map(|&a| c.iter().map(move |&b| [a, b]))
            .collect()
    }

    /// `out[mid ± i] = scale · R^{±i} · q[i]` with R = exp(2hk d), d = e − c_mid:
    /// the Gaussians of one input relative to the middle centre, every index
    /// fixed (no search, no branch on the data).
    #[inline(always)]
    fn from_middle(g: &EvenGrid, n: usize, d: f64, scale: f64, out: &mut [f64; MAX_CENTRES]) {
        let r = math::exp(g.two_hk * d);
        let ri = 1.0 / r;
        let mid = (n - 1) / 2;
        out[mid] = scale;
        let (mut up, mut down) = (scale, scale);
        for i in 1..n - mid {
            up *= r;
            out[mid + i] = up * g.q[i];
        }
        for i in 1..=mid {
            down *= ri;
            out[mid - i] = down * g.q[i];
        }
    }

    /// g1(e1), g2(e2) with ξ = g1 ⊗ g2. On an even grid, three exponentials:
    /// the joint `exp(−((e1 − c_mid)² + (e2 − c_mid)²)k)` (folded into g1) and
    /// one ratio R per input. When an input is so far from the grid that these
    /// would leave the normal floating-point range (or is not finite), one
    /// exponential per centre and input instead.
    #[inline(always)]
    fn factors_n(&mut self, n: usize, e: [f64; 2]) {
        let (c, k) = (&self.centres[..], self.k);
        if let Some(g) = &self.even {
            let d1 = e[0] - g.c_mid;
            let d2 = e[1] - g.c_mid;
            let x = (d1 * d1 + d2 * d2) * k;
            if x <= 600.0 && d1.abs().max(d2.abs()) <= g.max_offset {
                Self::from_middle(g, n, d1, math::exp(-x), &mut self.g1);
                Self::from_middle(g, n, d2, 1.0, &mut self.g2);
                return;
            }
        }
        for (g, e) in [(&mut self.g1, e[0]), (&mut self.g2, e[1])] {
            for (c, o) in c.iter().zip(g[..n].iter_mut()) {
                let d = e - c;
                *o = math::exp(-(d * d) * k);
            }
        }
    }

    #[inline(always)]
    fn factors(&mut self, e: [f64; 2]) {
        match self.centres.len() {
            5 => self.factors_n(5, e),
            n => self.factors_n(n, e),
        }
    }

    /// ξ(e) into `out` (length N).
    pub fn eval(&mut self, e: [f64; 2], out: &mut [f64]) {
        self.factors(e);
        let n = self.centres.len();
        for (i, a) in self.g1[..n].iter().enumerate() {
            for (j, b) in self.g2[..n].iter().enumerate() {
                out[i * n + j] = a * b;
            }
        }
    }

    /// One fused pass over the weights: returns Δ̂ = θ̂ᵀξ(e) (Eq. 23) with the
    /// weights before the update, then applies the forward-Euler step of Eq. 24,
    /// `θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂)`, written as `θ̂(1 − Γηdt) + (Γ dt z2 g1) g2`.
    #[inline(always)]
    pub fn estimate_and_adapt(
        &mut self,
        e: [f64; 2],
        theta: &mut [f64],
        z2: f64,
        gamma: f64,
        eta: f64,
        dt: f64,
    ) -> f64 {
        self.factors(e);
        let gd = gamma * dt;
        let (c, decay) = (gd * z2, 1.0 - gd * eta);
        // The default 5×5 grid gets a kernel the compiler unrolls fully; other
        // sizes share the same arithmetic in the same order.
        let n = self.centres.len();
        if n == 5 {
            if let Ok(th) = <&mut [f64; 25]>::try_from(&mut *theta) {
                return kernel5(first::<5>(&self.g1), first::<5>(&self.g2), th, c, decay);
            }
        }
        adapt_rows(
            self.g1[..n].iter().zip(theta.chunks_exact_mut(n)),
            &self.g2[..n],
            c,
            decay,
        )
    }
}

/// [`adapt_rows`] for the default 5×5 grid, fully unrolled, same arithmetic in
/// the same order (the increment is formed first so the update is one flat,
/// vectorisable pass).
#[inline(always)]
fn kernel5(g1: &[f64; 5], g2: &[f64; 5], th: &mut [f64; 25], c: f64, decay: f64) -> f64 {
    let mut dhat = 0.0;
    let mut inc = [0.0; 25];
    for a in 0..5 {
        let r = &th[5 * a..5 * a + 5];
        let dot = r[0] * g2[0] + r[1] * g2[1] + r[2] * g2[2] + r[3] * g2[3] + r[4] * g2[4];
        dhat += g1[a] * dot;
        let ca = c * g1[a];
        for b in 0..5 {
            inc[5 * a + b] = ca * g2[b];
        }
    }
    for (t, i) in th.iter_mut().zip(&inc) {
        *t = *t * decay + i;
    }
    dhat
}

#[inline(always)]
fn first<const N: usize>(a: &[f64; MAX_CENTRES]) -> &[f64; N] {
    a.first_chunk::<N>()
        .unwrap_or_else(|| unreachable!("N ≤ MAX_CENTRES"))
}

/// Σ_a g1[a] (θ̂[a]·g2), then θ̂[a] ← θ̂[a](1 − Γηdt) + (Γ dt z2 g1[a]) g2.
#[inline(always)]
fn adapt_rows<'a, R: AsMut<[f64]> + 'a>(
    rows: impl Iterator<Item = (&'a f64, R)>,
    g2: &[f64],
    c: f64,
    decay: f64,
) -> f64 {
    let mut dhat = 0.0;
    for (a, mut row) in rows {
        let row = row.as_mut();
        let dot: f64 = row.iter().zip(g2).map(|(t, b)| t * b).sum();
        dhat += a * dot;
        let ca = c * a;
        for (th, b) in row.iter_mut().zip(g2) {
            *th = *th * decay + ca * b;
        }
    }
    dhat
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-exponential recurrence agrees with direct evaluation, inside and
    /// far outside the grid, and gives zeros (not NaN) where the Gaussians underflow.
    #[test]
    fn recurrence_matches_direct() {
        let c = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let mut even = RbfBasis::new(&c, 2.0);
        assert!(even.even.is_some());
        let mut direct = even.clone();
        direct.even = None;
        let (mut a, mut b) = (vec![0.0; 25], vec![0.0; 25]);
        for e in [
            [0.0, 0.0],
            [0.3, -0.7],
            [-9.0, 0.7],
            [40.0, -55.0],
            [1e6, -1e9],
            [2.49, -2.51],
        ] {
            even.eval(e, &mut a);
            direct.eval(e, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!(x.is_finite());
                assert!(
                    (x - y).abs() <= 1e-13 * y.abs() + 1e-300,
                    "{e:?}: {x} vs {y}"
                );
            }
        }
    }

    /// The unrolled 5-centre kernel computes exactly what the general one does.
    #[test]
    fn fixed_kernel_matches_general() {
        let c = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let mut b = RbfBasis::new(&c, 2.0);
        let mut th5 = vec![0.0; 25];
        let mut thn = vec![0.0; 25];
        for step in 0..50 {
            let e = [0.1 * step as f64 - 2.0, 1.0 - 0.05 * step as f64];
            let d5 = b.estimate_and_adapt(e, &mut th5, 0.3, 0.1, 0.02, 1e-3);
            b.factors(e);
            let gd = 0.1 * 1e-3;
            let dn = adapt_rows(
                b.g1[..5].iter().zip(thn.chunks_exact_mut(5)),
                &b.g2[..5],
                gd * 0.3,
                1.0 - gd * 0.02,
            );
            assert_eq!(d5.to_bits(), dn.to_bits());
        }
        assert_eq!(th5, thn);
    }

    /// Uneven grids and widely separated Gaussians fall back to direct evaluation.
    #[test]
    fn uneven_grid_is_direct() {
        assert!(RbfBasis::new(&[-2.0, 0.0, 0.5], 1.0).even.is_none());
        assert!(RbfBasis::new(&[-100.0, 0.0, 100.0], 1.0).even.is_none());
        assert!(RbfBasis::new(&[0.0], 1.0).even.is_none());
    }
}
