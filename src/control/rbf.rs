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
    /// Gaussians of each input; entries past n stay zero (pair padding).
    g1: [f64; G_LEN],
    g2: [f64; G_LEN],
}

/// Most centres per input (the config allows up to this many).
pub const MAX_CENTRES: usize = crate::sim::config::MAX_RBF_CENTRES;

/// Length of the per-input Gaussian buffers: MAX_CENTRES rounded up to pairs.
const G_LEN: usize = MAX_CENTRES.next_multiple_of(2);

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
            g1: [0.0; G_LEN],
            g2: [0.0; G_LEN],
        }
    }

    /// Number of neurons N = n².
    pub fn len(&self) -> usize {
        self.centres.len() * self.centres.len()
    }

    /// Centres per input n.
    pub fn centre_count(&self) -> usize {
        self.centres.len()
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
    fn from_middle(g: &EvenGrid, n: usize, d: f64, scale: f64, out: &mut [f64; G_LEN]) {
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

    /// Length of a weight row in [`Pair`]s: ⌈n/2⌉ (rows are padded to even
    /// length with weights that stay zero).
    pub fn row_pairs(&self) -> usize {
        self.centres.len().div_ceil(2)
    }

    /// One fused pass over the weights: returns Δ̂ = θ̂ᵀξ(e) (Eq. 23) with the
    /// weights before the update, then applies the forward-Euler step of Eq. 24,
    /// `θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂)`, written as `θ̂(1 − Γηdt) + (Γ dt z2 g1) g2`.
    /// `theta` holds n rows of [`RbfBasis::row_pairs`] pairs.
    #[inline(always)]
    pub fn estimate_and_adapt(
        &mut self,
        e: [f64; 2],
        theta: &mut [Pair],
        z2: f64,
        gamma: f64,
        eta: f64,
        dt: f64,
    ) -> f64 {
        self.factors(e);
        let gd = gamma * dt;
        let (c, decay) = (gd * z2, 1.0 - gd * eta);
        let n = self.centres.len();
        let g2 = pairs(&self.g2);
        // The default 5×5 grid gets a kernel the compiler unrolls fully; other
        // sizes run the same arithmetic in the same order.
        if n == 5 {
            if let Ok(rows) = <&mut [[Pair; 3]; 5]>::try_from(theta.as_chunks_mut::<3>().0) {
                return kernel(first(&self.g1), first(g2), rows, c, decay);
            }
        }
        let p = self.row_pairs();
        adapt_rows(&self.g1[..n], &g2[..p], theta.chunks_exact_mut(p), c, decay)
    }
}

/// Two lanes of f64. The weight pass is written lane by lane over pairs, so the
/// compiler maps it onto one 128-bit register (SSE2 natively, simd128 in Wasm);
/// each lane does the same IEEE operations in the same order either way, so
/// results are bit-identical with or without vector instructions.
pub type Pair = [f64; 2];

/// The Gaussians of one input as pairs (the padding past n is zero).
#[inline(always)]
fn pairs(g: &[f64; G_LEN]) -> &[Pair; G_LEN / 2] {
    g.as_chunks::<2>()
        .0
        .try_into()
        .unwrap_or_else(|_| unreachable!("G_LEN is even"))
}

#[inline(always)]
fn first<const P: usize, T, const M: usize>(a: &[T; M]) -> &[T; P] {
    a.first_chunk::<P>()
        .unwrap_or_else(|| unreachable!("P ≤ M"))
}

/// [`adapt_rows`] with the row length fixed at compile time (fully unrolled):
/// the same arithmetic in the same order.
#[inline(always)]
fn kernel<const N: usize, const P: usize>(
    g1: &[f64; N],
    g2: &[Pair; P],
    rows: &mut [[Pair; P]; N],
    c: f64,
    decay: f64,
) -> f64 {
    let mut v = [[0.0; 2]; P];
    for a in 0..N {
        let (ga, row) = (g1[a], &mut rows[a]);
        let ca = c * ga;
        for j in 0..P {
            for l in 0..2 {
                v[j][l] += ga * row[j][l];
                row[j][l] = row[j][l] * decay + ca * g2[j][l];
            }
        }
    }
    let mut w = [0.0; 2];
    for j in 0..P {
        for l in 0..2 {
            w[l] += v[j][l] * g2[j][l];
        }
    }
    w[0] + w[1]
}

/// Δ̂ = Σ_b g2[b] v[b] with v[b] = Σ_a g1[a] θ̂[a][b] (the column sums are the
/// lanes), and θ̂[a] ← θ̂[a](1 − Γηdt) + (Γ dt z2 g1[a]) g2, in one pass.
#[inline(always)]
fn adapt_rows<R: AsMut<[Pair]>>(
    g1: &[f64],
    g2: &[Pair],
    rows: impl Iterator<Item = R>,
    c: f64,
    decay: f64,
) -> f64 {
    let mut v = [[0.0; 2]; G_LEN / 2];
    let v = &mut v[..g2.len()];
    for (&a, mut row) in g1.iter().zip(rows) {
        let ca = c * a;
        for ((t, b), v) in row.as_mut().iter_mut().zip(g2).zip(v.iter_mut()) {
            for l in 0..2 {
                v[l] += a * t[l];
                t[l] = t[l] * decay + ca * b[l];
            }
        }
    }
    let mut w = [0.0; 2];
    for (v, b) in v.iter().zip(g2) {
        for l in 0..2 {
            w[l] += v[l] * b[l];
        }
    }
    w[0] + w[1]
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

    /// The unrolled 5-centre kernel computes exactly what the general one does,
    /// and both agree with the textbook θ̂ᵀξ and Euler step to rounding.
    #[test]
    fn fixed_kernel_matches_general() {
        let c = [-2.0, -1.0, 0.0, 1.0, 2.0];
        let mut b = RbfBasis::new(&c, 2.0);
        assert_eq!(b.row_pairs(), 3);
        let mut th5 = vec![[0.0; 2]; 15];
        let mut thn = th5.clone();
        let mut plain = [0.0; 25];
        let mut xi = [0.0; 25];
        let (gamma, eta, dt, z2) = (0.1, 0.02, 1e-3, 0.3);
        for step in 0..50 {
            let e = [0.1 * step as f64 - 2.0, 1.0 - 0.05 * step as f64];
            let d5 = b.estimate_and_adapt(e, &mut th5, z2, gamma, eta, dt);
            b.factors(e);
            let gd = gamma * dt;
            let g2 = pairs(&b.g2);
            let dn = adapt_rows(
                &b.g1[..5],
                &g2[..3],
                thn.chunks_exact_mut(3),
                gd * z2,
                1.0 - gd * eta,
            );
            assert_eq!(d5.to_bits(), dn.to_bits());
            b.eval(e, &mut xi);
            let want: f64 = plain.iter().zip(&xi).map(|(t, x)| t * x).sum();
            assert!(
                (d5 - want).abs() <= 1e-14 * (1.0 + want.abs()),
                "{d5} vs {want}"
            );
            for (t, x) in plain.iter_mut().zip(&xi) {
                *t += dt * gamma * (x * z2 - eta * *t);
            }
        }
        assert_eq!(th5, thn);
        for (r, row) in th5.chunks_exact(3).enumerate() {
            assert_eq!(row[2][1], 0.0, "padding stays zero");
            for (j, t) in row.as_flattened()[..5].iter().enumerate() {
                let want = plain[5 * r + j];
                assert!((t - want).abs() <= 1e-15 * (1.0 + want.abs()));
            }
        }
    }

    /// Uneven grids and widely separated Gaussians fall back to direct evaluation.
    #[test]
    fn uneven_grid_is_direct() {
        assert!(RbfBasis::new(&[-2.0, 0.0, 0.5], 1.0).even.is_none());
        assert!(RbfBasis::new(&[-100.0, 0.0, 100.0], 1.0).even.is_none());
        assert!(RbfBasis::new(&[0.0], 1.0).even.is_none());
    }
}
