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
/// g[mid] are one joint exponential. Each exponential is `exp2` with log₂e
/// folded into its constant (libm's exp2 is cheaper than its exp). This is
/// exact algebra; rounding differs from direct evaluation by about 1e-15
/// relative near the grid and up to about 1e-13 where the Gaussians are tiny
/// (tested below and by the vectors).
#[derive(Clone, Debug)]
pub struct RbfBasis {
    centres: Vec<f64>,
    /// k·log₂e with k = 1/(2w²): ξ = 2^(−‖e − d‖² k log₂e).
    k2: f64,
    /// Set when the grid is evenly spaced and the Gaussians overlap enough for
    /// the two-exponential form to stay in range (h²k ≤ 50).
    even: Option<EvenGrid>,
    /// Gaussians of each input; entries past n stay zero (pair padding).
    g1: [f64; G_LEN],
    g2: [f64; G_LEN],
}

/// Most centres per input: the config allows 1 to this many (N = n² neurons
/// per loop, so at most 225). The basis buffers are sized by it.
pub const MAX_CENTRES: usize = 15;

/// Length of the per-input Gaussian buffers: MAX_CENTRES rounded up to pairs.
const G_LEN: usize = MAX_CENTRES.next_multiple_of(2);

#[derive(Clone, Debug)]
struct EvenGrid {
    /// The middle centre c[(n − 1)/2].
    c_mid: f64,
    /// Largest |e − c_mid| for which the highest power of R used, R^{±⌊n/2⌋},
    /// stays below e^700.
    max_offset: f64,
    /// 2hk·log₂e
    two_hk2: f64,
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
                two_hk2: 2.0 * h * k * core::f64::consts::LOG2_E,
                q: core::array::from_fn(|i| math::exp(-h * h * k * (i * i) as f64)),
            });
        Self {
            centres: centres.to_vec(),
            k2: k * core::f64::consts::LOG2_E,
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
        let r = math::exp2(g.two_hk2 * d);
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

    /// g1(e1)/G, g2(e2) and G, with ξ = G·(g1/G) ⊗ g2. On an even grid, three
    /// exponentials: the joint `G = exp(−((e1 − c_mid)² + (e2 − c_mid)²)k)` and
    /// one ratio R per input. When an input is so far from the grid that these
    /// would leave the normal floating-point range (or is not finite), one
    /// exponential per centre and input instead (and G = 1).
    #[inline(always)]
    fn factors_n(&mut self, n: usize, e: [f64; 2]) -> f64 {
        let (c, k2) = (&self.centres[..], self.k2);
        if let Some(g) = &self.even {
            let d1 = e[0] - g.c_mid;
            let d2 = e[1] - g.c_mid;
            // x = (d1² + d2²)k log₂e; up to 600 log₂e the joint factor stays normal.
            let x = (d1 * d1 + d2 * d2) * k2;
            if x <= 865.0 && math::max(d1.abs(), d2.abs()) <= g.max_offset {
                Self::from_middle(g, n, d1, 1.0, &mut self.g1);
                Self::from_middle(g, n, d2, 1.0, &mut self.g2);
                return math::exp2(-x);
            }
        }
        for (g, e) in [(&mut self.g1, e[0]), (&mut self.g2, e[1])] {
            for (c, o) in c.iter().zip(g[..n].iter_mut()) {
                let d = e - c;
                *o = math::exp2(-(d * d) * k2);
            }
        }
        1.0
    }

    #[inline(always)]
    fn factors(&mut self, e: [f64; 2]) -> f64 {
        match self.centres.len() {
            5 => self.factors_n(5, e),
            n => self.factors_n(n, e),
        }
    }

    /// ξ(e) into `out` (length N).
    pub fn eval(&mut self, e: [f64; 2], out: &mut [f64]) {
        let joint = self.factors(e);
        let n = self.centres.len();
        for (i, a) in self.g1[..n].iter().enumerate() {
            for (j, b) in self.g2[..n].iter().enumerate() {
                out[i * n + j] = joint * a * b;
            }
        }
    }

    /// Length of a weight row in [`Pair`]s: 3 for up to 6 centres (the default
    /// 5 among them), else 8 (up to 16). The padding weights stay zero; two
    /// fixed row lengths let the compiler unroll the weight pass completely.
    pub fn row_pairs(&self) -> usize {
        row_pairs(self.centres.len())
    }

    /// One fused pass over the weights: returns Δ̂ = θ̂ᵀξ(e) (Eq. 23) with the
    /// weights before the update, then applies the forward-Euler step of Eq. 24,
    /// `θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂) = θ̂(1 − Γηdt) + Γ dt z2 ξ(e)`.
    #[inline(always)]
    pub fn estimate_and_adapt(
        &mut self,
        e: [f64; 2],
        w: &mut RbfWeights,
        z2: f64,
        gamma: f64,
        eta: f64,
        dt: f64,
    ) -> f64 {
        // The default 5×5 grid gets its own copy, with every loop bound known.
        let gd = gamma * dt;
        match self.centres.len() {
            5 => self.estimate_n::<3>(5, e, w, gd, z2, eta),
            n @ ..=6 => self.estimate_n::<3>(n, e, w, gd, z2, eta),
            n => self.estimate_n::<{ G_LEN / 2 }>(n, e, w, gd, z2, eta),
        }
    }

    /// [`RbfBasis::estimate_and_adapt`] for n centres and rows of P pairs,
    /// with gd = Γ·dt.
    #[inline(always)]
    fn estimate_n<const P: usize>(
        &mut self,
        n: usize,
        e: [f64; 2],
        w: &mut RbfWeights,
        gd: f64,
        z2: f64,
        eta: f64,
    ) -> f64 {
        let joint = self.factors_n(n, e);
        let decay = 1.0 - gd * eta;
        let g2 = first::<P, _, { G_LEN / 2 }>(pairs(&self.g2));
        // θ̂ = σM: Δ̂ = σG·(h1ᵀ M g2) with h1 = g1/G; then σ' = σ(1 − Γηdt) and
        // M' = M + (Γ dt z2 G/σ') h1 g2ᵀ, or, when σ' leaves its range, σ is
        // folded into M by the plain step M' = M σ' + (Γ dt z2 G) h1 g2ᵀ.
        let out = w.scale * joint;
        let next = w.scale * decay;
        let (h1, rows) = (&self.g1[..n], w.m.as_chunks_mut::<P>().0);
        let dot = if (SCALE_MIN..=SCALE_MAX).contains(&next.abs()) {
            w.scale = next;
            pass::<P, false>(h1, g2, rows, gd * z2 * joint / next, 1.0)
        } else {
            w.scale = 1.0;
            pass::<P, true>(h1, g2, rows, gd * z2 * joint, next)
        };
        out * dot
    }
}

/// Row length in pairs for n centres (see [`RbfBasis::row_pairs`]).
fn row_pairs(n: usize) -> usize {
    if n <= 6 {
        3
    } else {
        G_LEN / 2
    }
}

/// The first P of M entries (P ≤ M is checked when the code is compiled).
#[inline(always)]
fn first<const P: usize, T, const M: usize>(a: &[T; M]) -> &[T; P] {
    const { assert!(P <= M) };
    a.first_chunk::<P>()
        .unwrap_or_else(|| unreachable!("P ≤ M"))
}

/// Range of the weight scale σ before it is folded back into M: narrow enough
/// that M = θ̂/σ keeps nearly all of f64's headroom, wide enough that a fold is
/// rare (every 52 000 steps at the default attitude gains).
const SCALE_MIN: f64 = 1.0 / (1u64 << 30) as f64;
const SCALE_MAX: f64 = (1u64 << 30) as f64;

/// The RBF weights θ̂ of one loop, stored as σ·M so that the leakage factor
/// (1 − Γηdt) of each Euler step of Eq. 24 multiplies the scalar σ instead of
/// all N weights. M has n rows of [`RbfBasis::row_pairs`] [`Pair`]s (3 or 8;
/// the padding stays zero).
#[derive(Clone, Debug)]
pub struct RbfWeights {
    m: Vec<Pair>,
    scale: f64,
    n: usize,
}

impl RbfWeights {
    /// θ̂ = 0 for `basis`.
    pub fn zeros(basis: &RbfBasis) -> Self {
        let n = basis.centre_count();
        Self {
            m: vec![[0.0; 2]; n * basis.row_pairs()],
            scale: 1.0,
            n,
        }
    }

    /// θ̂ in neuron order (N = n² values).
    pub fn values(&self) -> Vec<f64> {
        let (n, p) = (self.n, row_pairs(self.n));
        self.m
            .chunks_exact(p)
            .flat_map(|row| row.as_flattened()[..n].iter().map(|m| self.scale * m))
            .collect()
    }

    /// ‖θ̂‖.
    pub fn norm(&self) -> f64 {
        self.scale.abs() * math::sqrt(self.m.iter().flatten().map(|t| t * t).sum())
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
    const { assert!(G_LEN.is_multiple_of(2)) };
    g.as_chunks::<2>()
        .0
        .try_into()
        .unwrap_or_else(|_| unreachable!("G_LEN is even"))
}

/// Returns h1ᵀ M g2 = Σ_b g2[b] v[b] with v[b] = Σ_a h1[a] M[a][b] (the column
/// sums are the lanes), and in the same pass M[a] ← M[a]·decay + (c h1[a]) g2
/// (`PLAIN`) or M[a] + (c h1[a]) g2.
#[inline(always)]
fn pass<const P: usize, const PLAIN: bool>(
    h1: &[f64],
    g2: &[Pair; P],
    rows: &mut [[Pair; P]],
    c: f64,
    decay: f64,
) -> f64 {
    let mut v = [[0.0; 2]; P];
    for (&a, row) in h1.iter().zip(rows) {
        let ca = c * a;
        for j in 0..P {
            for l in 0..2 {
                let t = row[j][l];
                v[j][l] += a * t;
                row[j][l] = if PLAIN { t * decay } else { t } + ca * g2[j][l];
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

    /// ξ(e) straight from Eq. 22, one exponential per neuron (no shared code
    /// with the basis under test).
    fn textbook_xi(c: &[f64], w: f64, e: [f64; 2]) -> Vec<f64> {
        let k = 1.0 / (2.0 * w * w);
        c.iter()
            .flat_map(|&a| c.iter().map(move |&b| [a, b]))
            .map(|[a, b]| math::exp(-((e[0] - a).powi(2) + (e[1] - b).powi(2)) * k))
            .collect()
    }

    /// The fused estimate-and-adapt pass gives the textbook Δ̂ = θ̂ᵀξ (Eq. 23)
    /// and Euler step of Eq. 24 to rounding, for every row length (3 and 8
    /// pairs), even and uneven grids, and leakage factors that fold σ back into
    /// M often (1 − Γηdt = 0.005 and 0.5, both allowed by validation); the pair
    /// padding stays zero.
    #[test]
    fn pass_matches_textbook() {
        let grid = |n: usize, h: f64| -> Vec<f64> {
            (0..n)
                .map(|i| (i as f64 - (n - 1) as f64 / 2.0) * h)
                .collect()
        };
        let grids = [
            (grid(1, 1.0), 1.0),
            (grid(2, 1.0), 1.0),
            (grid(3, 1.5), 1.0),
            (grid(5, 1.0), 2.0),
            (grid(6, 0.8), 1.0),
            (grid(7, 0.5), 0.7),
            (grid(15, 0.4), 0.5),
            (vec![-2.0, -0.3, 0.0, 1.1, 2.5], 1.2),
        ];
        let gains = [(0.1, 0.02, 1e-3), (50.0, 19.9, 1e-3), (10.0, 50.0, 1e-3)];
        for (c, w) in &grids {
            for &(gamma, eta, dt) in &gains {
                let mut b = RbfBasis::new(c, *w);
                let n = c.len();
                let mut weights = RbfWeights::zeros(&b);
                let mut plain = vec![0.0; n * n];
                // Largest |θ̂| so far per neuron: a weight that passes through
                // zero keeps the rounding of its larger past values.
                let mut peak = vec![0.0f64; n * n];
                let mut folds = 0;
                for step in 0..400 {
                    let e = [0.01 * step as f64 - 2.0, 1.0 - 0.007 * step as f64];
                    let z2 = 0.3 - 0.002 * step as f64;
                    let before = weights.scale;
                    let got = b.estimate_and_adapt(e, &mut weights, z2, gamma, eta, dt);
                    folds += usize::from(weights.scale == 1.0 && before != 1.0);
                    let xi = textbook_xi(c, *w, e);
                    let want: f64 = plain.iter().zip(&xi).map(|(t, x)| t * x).sum();
                    let size: f64 = peak.iter().zip(&xi).map(|(t, x)| t * x).sum();
                    assert!(
                        (got - want).abs() <= 1e-13 * size + 1e-300,
                        "n={n} γ={gamma} step {step}: {got} vs {want}"
                    );
                    for ((t, x), p) in plain.iter_mut().zip(&xi).zip(&mut peak) {
                        *t += dt * gamma * (x * z2 - eta * *t);
                        *p = p.max(t.abs());
                    }
                    let got = weights.values();
                    for (j, (t, want)) in got.iter().zip(&plain).enumerate() {
                        assert!(
                            (t - want).abs() <= 1e-12 * peak[j] + 1e-300,
                            "n={n} γ={gamma} step {step} θ̂[{j}]: {t} vs {want}"
                        );
                    }
                }
                if gamma > 1.0 {
                    assert!(folds > 0, "n={n} γ={gamma}: σ never folded back");
                }
                for row in weights.m.chunks_exact(b.row_pairs()) {
                    assert!(
                        row.as_flattened()[n..].iter().all(|&t| t == 0.0),
                        "padding stays zero"
                    );
                }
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
