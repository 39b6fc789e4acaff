//! The RBF network of Eqs. 22–24 that learns the lumped disturbance online:
//!
//! ```text
//! ξj(e) = exp(−‖e − dj‖² / (2w²)),  j = 1..N              (22)
//! Δ̂ = θ̂ᵀ ξ(e)                                             (23)
//! θ̂' = Γ (ξ(e) z2 − η θ̂),  by forward Euler:               (24)
//!      θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂)
//! ```
//!
//! [`reference::PlainRbf`] is exactly that, one exponential per neuron: the
//! reference the fast form is tested against. The controller runs the fast
//! form, [`RbfBasis`] with [`RbfWeights`]: the same maths rearranged (exact
//! algebra; only the rounding differs).
//!
//! - **Tensor grid (Eq. 22).** Centre j is (c[j div n], c[j mod n]), the first
//!   input (position error) the slow index, so ξj = g1[j div n]·g2[j mod n]
//!   with `g(e) = exp(−(e − c)²k)` per input, k = 1/(2w²).
//! - **Three exponentials on an even grid (Eq. 22).** With spacing h, the
//!   middle centre c_mid and d = e − c_mid, `g[mid ± i] = g[mid]·R^{±i}·q[i]`
//!   with `R = exp(2hkd)` and `q[i] = exp(−h²k i²)` precomputed. The two `g[mid]`
//!   multiply into one joint `G = exp(−(d1² + d2²)k)`, so ξ = G·(g1 ⊗ g2) with
//!   g1, g2 taken relative to their middle: one R per input and G, not 2n
//!   exponentials. Far from the grid, where these factors would leave f64's
//!   normal range, and on uneven grids, g1 and g2 are the Gaussians themselves
//!   (one exponential per centre and input) and G = 1. Every exponential is
//!   `exp2` with log₂e folded into its constant (libm's exp2 is cheaper).
//! - **Weights as σ·M (Eqs. 23, 24).** θ̂ = σM with a scalar σ, so
//!   Δ̂ = σG·(g1ᵀ M g2), and the Euler step θ̂(1 − Γηdt) + Γdt z2 ξ becomes
//!   σ' = σ(1 − Γηdt), M' = M + (Γdt z2 G/σ') g1 g2ᵀ: the leakage factor
//!   multiplies one number instead of N. When σ' leaves [2^-30, 2^30] it is
//!   folded back: M' = σ'M + (Γdt z2 G) g1 g2ᵀ and σ' = 1.
//! - **One pass over M in lane pairs.** Δ̂ (with the weights before the update)
//!   and the update are one pass over the rows of M, each row 3 or 8 [`Pair`]s
//!   long, so the compiler unrolls it onto 128-bit registers.
//!
//! The fast form agrees with the reference to about 1e-13 relative (1e-15
//! near the grid), except that values of ξ below about 1e-90, where one of the
//! factors underflows, may come out imprecise or 0.

use crate::math;

/// Most centres per input: the config allows 1 to this many (N = n² neurons
/// per loop, so at most 225). The basis buffers are sized by it.
pub const MAX_CENTRES: usize = 15;

/// Length of the per-input buffers: MAX_CENTRES rounded up to whole pairs.
const G_LEN: usize = MAX_CENTRES.next_multiple_of(2);

/// A grid counts as even when every centre is within this fraction of h of
/// c[0] + j·h. Centres typed as decimals (steps of 0.1, say) miss the exact
/// grid by a few ulps, about 1e-16 relative; 1e-12 accepts them and nothing
/// visibly uneven. The recurrence then uses the ideal centres c_mid + (i − mid)h,
/// off the given ones by δ ≤ 2e-12·h: a relative change 2k|e − c|δ of a Gaussian
/// (the tests allow for it).
const EVEN_TOLERANCE: f64 = 1e-12;

/// Largest h²k for which an even grid takes the three-exponential form.
/// 50 = [`POWER_MAX_LN`]/(2·7): up to it the form reaches at least one
/// spacing from the middle centre on every allowed grid (the reach is
/// 700/(2hk⌊n/2⌋) = 350h/(h²k⌊n/2⌋) ≥ h for ⌊n/2⌋ ≤ 7). Sharper Gaussians,
/// already below e^−50 ≈ 2e-22 at the neighbouring centre, would use it in a
/// sliver around the middle centre only.
const EVEN_MAX_H2K: f64 = 50.0;

/// The highest powers used, R^{±⌊n/2⌋}, stay within e^{±700}: 700 is below
/// ln 2^1022 ≈ 708.4, so R, 1/R and every power of them in the recurrence are
/// normal f64 numbers. This bounds |e − c_mid| on the fast path.
const POWER_MAX_LN: f64 = 700.0;

/// The joint G = 2^−x (x = (d1² + d2²)k log₂e) is taken for x ≤ 865 only,
/// 865 = ⌊600 log₂e⌋, so G ≥ 2^−865 ≈ e^−600. With the weight scale
/// σ ∈ [[`SCALE_MIN`], [`SCALE_MAX`]] the products σG (Δ̂) and Γdt z2 G/σ'
/// (the update) stay ≥ 2^−895·Γdt|z2|: normal numbers for any Γdt|z2| above
/// 2^−127, rounded relatively like the direct form. Farther out the direct
/// form has G = 1 and lets each Gaussian underflow by itself.
const JOINT_MAX_LOG2: f64 = 865.0;

/// Gaussian basis on a tensor grid of centres (Eq. 22), with buffers for the
/// factors ξ = G·(g1 ⊗ g2) of one evaluation (see the module doc).
#[derive(Clone, Debug)]
pub struct RbfBasis {
    centres: Vec<f64>,
    /// k·log₂e with k = 1/(2w²): ξ = 2^(−‖e − d‖² k log₂e).
    k_log2e: f64,
    /// Set when the grid is evenly spaced and h²k ≤ [`EVEN_MAX_H2K`].
    even: Option<EvenGrid>,
    /// The factors of each input; entries past n stay zero (pair padding).
    g1: [f64; G_LEN],
    g2: [f64; G_LEN],
}

#[derive(Clone, Debug)]
struct EvenGrid {
    /// The middle centre c[(n − 1)/2].
    c_mid: f64,
    /// Largest |e − c_mid| for which R^{±⌊n/2⌋} stays within e^{±700}
    /// ([`POWER_MAX_LN`]).
    max_offset: f64,
    /// 2hk·log₂e: R = 2^(2hk log₂e · d).
    two_hk_log2e: f64,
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
                let tolerance = EVEN_TOLERANCE * h;
                h > 0.0
                    && h * h * k <= EVEN_MAX_H2K
                    && (centres.iter().enumerate())
                        .all(|(j, c)| (c - (centres[0] + j as f64 * h)).abs() <= tolerance)
            })
            .map(|h| EvenGrid {
                c_mid: centres[(n - 1) / 2],
                max_offset: POWER_MAX_LN / (2.0 * h * k * (n / 2) as f64),
                two_hk_log2e: 2.0 * h * k * core::f64::consts::LOG2_E,
                q: core::array::from_fn(|i| math::exp(-h * h * k * (i * i) as f64)),
            });
        Self {
            centres: centres.to_vec(),
            k_log2e: k * core::f64::consts::LOG2_E,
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

    /// `out[mid ± i] = R^{±i} · q[i]` with R = exp(2hk d), d = e − c_mid: the
    /// Gaussians of one input relative to the middle one, every index fixed
    /// (no search, no branch on the data).
    fn from_middle(g: &EvenGrid, n: usize, d: f64, out: &mut [f64; G_LEN]) {
        let r = math::exp2(g.two_hk_log2e * d);
        let r_inv = 1.0 / r;
        let mid = (n - 1) / 2;
        out[mid] = 1.0;
        let (mut up, mut down) = (1.0, 1.0);
        for i in 1..n - mid {
            up *= r;
            out[mid + i] = up * g.q[i];
        }
        for i in 1..=mid {
            down *= r_inv;
            out[mid - i] = down * g.q[i];
        }
    }

    /// Fills g1, g2 and returns G, with ξ = G·(g1 ⊗ g2): on an even grid near
    /// enough to the middle, three exponentials (the joint G and one R per
    /// input); otherwise, or for a non-finite e, one exponential per centre
    /// and input and G = 1. `n` is the centre count, passed in (and the
    /// function always inlined) so that the 5×5 copy of
    /// [`RbfBasis::estimate_and_adapt`] sees it as a constant.
    #[inline(always)]
    fn factors(&mut self, n: usize, e: [f64; 2]) -> f64 {
        let (c, k_log2e) = (&self.centres[..], self.k_log2e);
        if let Some(g) = &self.even {
            let d1 = e[0] - g.c_mid;
            let d2 = e[1] - g.c_mid;
            let x = (d1 * d1 + d2 * d2) * k_log2e;
            if x <= JOINT_MAX_LOG2 && d1.abs() <= g.max_offset && d2.abs() <= g.max_offset {
                Self::from_middle(g, n, d1, &mut self.g1);
                Self::from_middle(g, n, d2, &mut self.g2);
                return math::exp2(-x);
            }
        }
        for (g, e) in [(&mut self.g1, e[0]), (&mut self.g2, e[1])] {
            for (c, o) in c.iter().zip(g[..n].iter_mut()) {
                let d = e - c;
                *o = math::exp2(-(d * d) * k_log2e);
            }
        }
        1.0
    }

    /// ξ(e) into `out` (length N).
    pub fn eval(&mut self, e: [f64; 2], out: &mut [f64]) {
        let n = self.centres.len();
        let joint = self.factors(n, e);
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
    /// Always inlined into the DSC law: in Wasm this saves 1.5 % of the
    /// proposed run's instructions (callgrind on Node), natively nothing.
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
        // The default 5×5 grid gets its own copy, with every loop bound known:
        // `factors` and `estimate_rows` are always inlined to carry n = 5 into
        // their loops. Without any one of the three a full run takes 14–15 %
        // more instructions natively, 18–19 % more in Wasm (3–11 % more time).
        let gamma_dt = gamma * dt;
        match self.centres.len() {
            5 => self.estimate_rows::<3>(5, e, w, gamma_dt, z2, eta),
            n @ ..=6 => self.estimate_rows::<3>(n, e, w, gamma_dt, z2, eta),
            n => self.estimate_rows::<{ G_LEN / 2 }>(n, e, w, gamma_dt, z2, eta),
        }
    }

    /// [`RbfBasis::estimate_and_adapt`] for n centres and weight rows of
    /// ROW_PAIRS pairs (always inlined: see the 5×5 copy there).
    #[inline(always)]
    fn estimate_rows<const ROW_PAIRS: usize>(
        &mut self,
        n: usize,
        e: [f64; 2],
        w: &mut RbfWeights,
        gamma_dt: f64,
        z2: f64,
        eta: f64,
    ) -> f64 {
        let joint = self.factors(n, e);
        let g2 = first_pairs::<ROW_PAIRS>(&self.g2);
        let (g1, rows) = (&self.g1[..n], w.m.as_chunks_mut::<ROW_PAIRS>().0);
        // Δ̂ = σG·(g1ᵀ M g2), with σ before the step.
        let sigma_joint = w.scale * joint;
        let sigma_next = w.scale * (1.0 - gamma_dt * eta);
        let dot = if (SCALE_MIN..=SCALE_MAX).contains(&sigma_next.abs()) {
            // M' = M + (Γ dt z2 G/σ') g1 g2ᵀ
            w.scale = sigma_next;
            weight_pass::<ROW_PAIRS, false>(g1, g2, rows, gamma_dt * z2 * joint / sigma_next, 1.0)
        } else {
            // σ' folded into M: M' = σ'M + (Γ dt z2 G) g1 g2ᵀ, σ' = 1.
            w.scale = 1.0;
            weight_pass::<ROW_PAIRS, true>(g1, g2, rows, gamma_dt * z2 * joint, sigma_next)
        };
        sigma_joint * dot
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

/// The first P pairs of a per-input buffer (P ≤ G_LEN/2 is checked when the
/// code is compiled; the padding past n is zero).
fn first_pairs<const P: usize>(g: &[f64; G_LEN]) -> &[Pair; P] {
    const { assert!(2 * P <= G_LEN) };
    g.as_chunks::<2>()
        .0
        .first_chunk::<P>()
        .unwrap_or_else(|| unreachable!("2P ≤ G_LEN"))
}

/// Range of the weight scale σ before it is folded back into M. Narrow enough
/// that M = θ̂/σ is at most 2^30 times θ̂ (keeping 2^993 of f64's 2^1023 of
/// headroom) and that σG stays normal ([`JOINT_MAX_LOG2`]); wide enough that a
/// fold is rare: ln 2^30/(Γηdt) ≈ 52 000 steps at the default attitude gains
/// (Γ = 1, η = 0.4, dt = 1e-3).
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

    /// θ̂ ← θ̂ + c·ξ for ξ in neuron order (length N): for the compensated
    /// update of the anti-saturation alternative (`dsc`), off the hot path.
    pub fn add_scaled(&mut self, c: f64, xi: &[f64]) {
        let (n, p) = (self.n, row_pairs(self.n));
        let per_scale = c / self.scale;
        for (row, xs) in self.m.chunks_exact_mut(p).zip(xi.chunks_exact(n)) {
            for (m, x) in row.as_flattened_mut().iter_mut().zip(xs) {
                *m += per_scale * x;
            }
        }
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

/// Returns g1ᵀ M g2 = Σ_b g2[b] v[b] with v[b] = Σ_a g1[a] M[a][b] (the column
/// sums are the lanes), and in the same pass M[a] ← M[a] + (c g1[a]) g2, or
/// with `FOLD` M[a] ← M[a]·fold + (c g1[a]) g2. Always inlined, so that each
/// copy is unrolled for its row length (without it a full run takes 6 % more
/// instructions natively, 2.4 % more in Wasm).
#[inline(always)]
fn weight_pass<const ROW_PAIRS: usize, const FOLD: bool>(
    g1: &[f64],
    g2: &[Pair; ROW_PAIRS],
    rows: &mut [[Pair; ROW_PAIRS]],
    c: f64,
    fold: f64,
) -> f64 {
    let mut v = [[0.0; 2]; ROW_PAIRS];
    for (&a, row) in g1.iter().zip(rows) {
        let ca = c * a;
        for j in 0..ROW_PAIRS {
            for l in 0..2 {
                let m = row[j][l];
                v[j][l] += a * m;
                row[j][l] = if FOLD { m * fold } else { m } + ca * g2[j][l];
            }
        }
    }
    let mut sum = [0.0; 2];
    for j in 0..ROW_PAIRS {
        for l in 0..2 {
            sum[l] += v[j][l] * g2[j][l];
        }
    }
    sum[0] + sum[1]
}

/// The network exactly as Eqs. 22–24 are written, one exponential per neuron
/// and the weights θ̂ as a plain vector: the reference that the fast form
/// ([`RbfBasis`], [`RbfWeights`]) is tested against. Slow and obviously right;
/// the two agree to rounding, not bit for bit.
pub mod reference {
    use crate::math;

    /// The textbook RBF network on the tensor grid of `centres` × `centres`.
    #[derive(Clone, Debug)]
    pub struct PlainRbf {
        /// The N centres dj in neuron order: (c[j div n], c[j mod n]).
        centres: Vec<[f64; 2]>,
        /// 1/(2w²) for the width w.
        k: f64,
    }

    impl PlainRbf {
        /// The network with `centres` on both inputs and width `w`.
        pub fn new(centres: &[f64], width: f64) -> Self {
            let centres = centres
                .iter()
                .flat_map(|&a| centres.iter().map(move |&b| [a, b]))
                .collect();
            Self::from_centres(centres, width)
        }

        /// The network with the N centres `centres` (in neuron order) and width `w`.
        pub fn from_centres(centres: Vec<[f64; 2]>, width: f64) -> Self {
            Self {
                centres,
                k: 1.0 / (2.0 * width * width),
            }
        }

        /// The centres dj in neuron order.
        pub fn centres(&self) -> &[[f64; 2]] {
            &self.centres
        }

        /// ‖e − dj‖²: the squared distance from e to centre j.
        fn sq(e: [f64; 2], d: &[f64; 2]) -> f64 {
            (e[0] - d[0]) * (e[0] - d[0]) + (e[1] - d[1]) * (e[1] - d[1])
        }

        /// Number of neurons N = n².
        pub fn len(&self) -> usize {
            self.centres.len()
        }

        /// Always false for a validated config (at least one centre).
        pub fn is_empty(&self) -> bool {
            self.centres.is_empty()
        }

        /// θ̂ = 0: N weights.
        pub fn zeros(&self) -> Vec<f64> {
            vec![0.0; self.len()]
        }

        /// ξ(e) of Eq. 22: `ξj = exp(−‖e − dj‖² / (2w²))`.
        pub fn xi(&self, e: [f64; 2]) -> Vec<f64> {
            self.centres
                .iter()
                .map(|d| math::exp(-Self::sq(e, d) * self.k))
                .collect()
        }

        /// Δ̂(e) = θ̂ᵀξ(e) (Eq. 23) for the weights `theta` (N values).
        pub fn estimate(&self, theta: &[f64], e: [f64; 2]) -> f64 {
            self.centres
                .iter()
                .zip(theta)
                .map(|(d, t)| t * math::exp(-Self::sq(e, d) * self.k))
                .sum()
        }

        /// The network's reach at e, max_j ξj(e) = exp(−min_j ‖e − dj‖²/(2w²)):
        /// 0 for a non-finite e.
        pub fn max_activation(&self, e: [f64; 2]) -> f64 {
            let nearest = self
                .centres
                .iter()
                .map(|d| Self::sq(e, d))
                .fold(f64::INFINITY, math::min);
            math::exp(-nearest * self.k)
        }

        /// Returns Δ̂ = θ̂ᵀξ(e) (Eq. 23) with the weights before the update,
        /// then takes the forward-Euler step of Eq. 24,
        /// `θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂)`.
        pub fn estimate_and_adapt(
            &self,
            e: [f64; 2],
            theta: &mut [f64],
            z2: f64,
            gamma: f64,
            eta: f64,
            dt: f64,
        ) -> f64 {
            let xi = self.xi(e);
            let estimate = theta.iter().zip(&xi).map(|(t, x)| t * x).sum();
            for (t, x) in theta.iter_mut().zip(&xi) {
                *t += dt * gamma * (x * z2 - eta * *t);
            }
            estimate
        }
    }
}

#[cfg(test)]
mod tests {
    use super::reference::PlainRbf;
    use super::*;

    /// The three-exponential form agrees with direct evaluation, inside and far
    /// outside the grid, and gives zeros (not NaN) where the Gaussians underflow.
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

    /// Uneven grids and widely separated Gaussians fall back to direct evaluation.
    #[test]
    fn uneven_grid_is_direct() {
        assert!(RbfBasis::new(&[-2.0, 0.0, 0.5], 1.0).even.is_none());
        assert!(RbfBasis::new(&[-100.0, 0.0, 100.0], 1.0).even.is_none());
        assert!(RbfBasis::new(&[0.0], 1.0).even.is_none());
    }

    /// Relative tolerance of the fast form against the reference (see the
    /// module doc: about 1e-13 where the Gaussians are tiny).
    const REL: f64 = 1e-12;
    /// Absolute tolerance of ξ: values below about 1e-90 may come out
    /// imprecise or 0 in the fast form. q[i] = e^(−h²k i²) underflows for
    /// h²k i² > 745, while the reach |d| ≤ 350h/(h²k⌊n/2⌋) keeps such a neuron
    /// below e^−(27.3 − 12.8)² ≈ 4e-91 (and likewise where G·g1 underflows).
    const TINY: f64 = 1e-80;

    /// Bound on |ξj(fast) − ξj(reference)| at e, per neuron: REL relative, TINY
    /// absolute, and on an even grid the shift of the centres. The recurrence
    /// puts centre i at c_mid + (i − mid)h, off the given one by the δi that
    /// [`EVEN_TOLERANCE`] accepts; that moves its Gaussian by a relative
    /// 2k|e − c|δ (to first order; doubled for the second).
    fn xi_tolerances(basis: &RbfBasis, c: &[f64], w: f64, e: [f64; 2], xi: &[f64]) -> Vec<f64> {
        let n = c.len();
        let mid = (n - 1) / 2;
        let offsets: Vec<f64> = match basis.even {
            Some(_) => {
                let h = (c[n - 1] - c[0]) / (n - 1) as f64;
                (0..n)
                    .map(|i| (c[i] - (c[mid] + (i as f64 - mid as f64) * h)).abs())
                    .collect()
            }
            None => vec![0.0; n],
        };
        let k = 1.0 / (2.0 * w * w);
        (0..n * n)
            .map(|j| {
                let (a, b) = (j / n, j % n);
                let shift = (e[0] - c[a]).abs() * offsets[a] + (e[1] - c[b]).abs() * offsets[b];
                (REL + 4.0 * k * shift) * xi[j] + TINY
            })
            .collect()
    }

    /// Centres and width.
    type Grid = (Vec<f64>, f64);
    /// (Γ, η, dt).
    type Gains = (f64, f64, f64);
    /// (e, z2) of one step.
    type Step = ([f64; 2], f64);

    /// The fused estimate-and-adapt pass against [`PlainRbf`] for `steps`
    /// steps of (e, z2); checks Δ̂, every weight and the zero padding, and
    /// returns how often σ was folded back into M.
    fn run_against_reference(c: &[f64], w: f64, (gamma, eta, dt): Gains, steps: &[Step]) -> usize {
        let n = c.len();
        let mut fast = RbfBasis::new(c, w);
        let mut weights = RbfWeights::zeros(&fast);
        let plain = PlainRbf::new(c, w);
        let mut theta = plain.zeros();
        // Per neuron: the largest |θ̂| so far (the rounding of the σ·M form is
        // relative to it: a weight that passes through zero keeps the rounding
        // of its larger past values), and the error that the ξ tolerances can
        // have summed up to in θ̂ through the Euler steps.
        let mut peak = vec![0.0f64; n * n];
        let mut carried = vec![0.0f64; n * n];
        let mut folds = 0;
        for (step, &(e, z2)) in steps.iter().enumerate() {
            let case = format!("c={c:?} w={w} γ={gamma} η={eta} dt={dt} step {step} e={e:?}");
            let before = weights.scale;
            let got = fast.estimate_and_adapt(e, &mut weights, z2, gamma, eta, dt);
            folds += usize::from(weights.scale == 1.0 && before != 1.0);
            let xi = plain.xi(e);
            let tol = xi_tolerances(&fast, c, w, e, &xi);
            let bound: f64 = (0..n * n)
                .map(|j| peak[j] * tol[j] + (REL * peak[j] + carried[j]) * xi[j])
                .sum();
            let want = plain.estimate_and_adapt(e, &mut theta, z2, gamma, eta, dt);
            assert!(
                (got - want).abs() <= bound + 1e-300,
                "{case}: Δ̂ {got} vs {want}"
            );
            for j in 0..n * n {
                peak[j] = peak[j].max(theta[j].abs());
                carried[j] += dt * gamma * z2.abs() * tol[j];
            }
            for (j, (t, want)) in weights.values().iter().zip(&theta).enumerate() {
                assert!(
                    (t - want).abs() <= REL * peak[j] + carried[j] + 1e-300,
                    "{case} θ̂[{j}]: {t} vs {want}"
                );
            }
        }
        for row in weights.m.chunks_exact(fast.row_pairs()) {
            assert!(
                row.as_flattened()[n..].iter().all(|&t| t == 0.0),
                "padding stays zero"
            );
        }
        folds
    }

    /// Fixed cases: every row length (3 and 8 pairs), even and uneven grids, and
    /// leakage factors that fold σ back into M often (1 − Γηdt = 0.005 and 0.5,
    /// both allowed by validation).
    #[test]
    fn pass_matches_reference() {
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
        let steps: Vec<_> = (0..400)
            .map(|s| {
                let s = s as f64;
                ([0.01 * s - 2.0, 1.0 - 0.007 * s], 0.3 - 0.002 * s)
            })
            .collect();
        for (c, w) in &grids {
            for gains in [(0.1, 0.02, 1e-3), (50.0, 19.9, 1e-3), (10.0, 50.0, 1e-3)] {
                let folds = run_against_reference(c, *w, gains, &steps);
                assert!(gains.0 < 1.0 || folds > 0, "σ never folded back");
            }
        }
    }

    /// ξ of the fast form equals the reference's at e, to rounding.
    fn check_xi(c: &[f64], w: f64, e: [f64; 2]) {
        let mut fast = RbfBasis::new(c, w);
        let mut got = vec![0.0; fast.len()];
        fast.eval(e, &mut got);
        let want = PlainRbf::new(c, w).xi(e);
        let tol = xi_tolerances(&fast, c, w, e, &want);
        for (j, (x, y)) in got.iter().zip(&want).enumerate() {
            assert!(
                (x - y).abs() <= tol[j],
                "c={c:?} w={w} e={e:?} ξ[{j}]: {x} vs {y}"
            );
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod random {
        use super::*;
        use proptest::prelude::*;

        /// 1 to 15 centres: an even grid (spacing h from c0, the default's
        /// kind), the same with a jitter of a few ulps (still even), or an
        /// uneven one; and a width from 1/1000 to 20 spacings (at least 1e-3,
        /// as validation asks; the sharp ones take the direct form).
        fn grid() -> impl Strategy<Value = Grid> {
            (
                1..=MAX_CENTRES,
                -3.0..3.0f64,
                0.05..2.0f64,
                -3.0..1.3f64,
                0..3u8,
                prop::collection::vec(-1.0..1.0f64, MAX_CENTRES),
            )
                .prop_map(|(n, c0, h, log_w, kind, jitter)| {
                    let c = (0..n)
                        .map(|j| {
                            let ideal = c0 + j as f64 * h;
                            match kind {
                                0 => ideal,
                                1 => ideal * (1.0 + 4.0 * f64::EPSILON * jitter[j]),
                                _ => ideal + 0.4 * h * jitter[j],
                            }
                        })
                        .collect();
                    (
                        c,
                        (h * math::exp(log_w * core::f64::consts::LN_10)).max(1e-3),
                    )
                })
        }

        /// An error across the grid, near its middle (a few widths), or far
        /// from it (up to 10⁴ widths, where everything underflows).
        fn error(c: &[f64], w: f64) -> impl Strategy<Value = [f64; 2]> {
            let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mid = c[(c.len() - 1) / 2];
            let one = prop_oneof![
                2 => (lo - 2.0 * w)..(hi + 2.0 * w),
                2 => (mid - 4.0 * w)..(mid + 4.0 * w),
                1 => (mid - 40.0 * w)..(mid + 40.0 * w),
                1 => (mid - 1e4 * w)..(mid + 1e4 * w),
            ];
            prop::array::uniform2(one)
        }

        /// Gains allowed by validation (Γ ≤ 1e4, η ≤ 1e3, dt in [1e-5, 1e-2],
        /// Γηdt < 1), the leakage Γηdt drawn log-uniformly from 1e-6 to 0.999 so
        /// that σ folds back anywhere from never to every few steps; Γ or η is
        /// sometimes 0.
        fn gains() -> impl Strategy<Value = Gains> {
            (-5.0..-2.0f64, -2.0..4.0f64, -6.0..0.0f64, 0..8u8).prop_map(
                |(log_dt, log_g, log_leak, zero)| {
                    let dt = math::exp(log_dt * core::f64::consts::LN_10);
                    let gamma = if zero == 0 {
                        0.0
                    } else {
                        math::exp(log_g * core::f64::consts::LN_10)
                    };
                    let leak = math::exp(log_leak * core::f64::consts::LN_10).min(0.999);
                    let eta = if zero == 1 || gamma == 0.0 {
                        0.0
                    } else {
                        (leak / (gamma * dt)).min(1e3)
                    };
                    (gamma, eta, dt)
                },
            )
        }

        /// A grid, its width, gains and 300 steps of (e, z2), each e drawn
        /// by [`error`].
        fn case() -> impl Strategy<Value = (Grid, Gains, Vec<Step>)> {
            (grid(), gains()).prop_flat_map(|((c, w), g)| {
                let steps = prop::collection::vec((error(&c, w), -2.0..2.0f64), 300);
                (Just((c, w)), Just(g), steps)
            })
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(500))]

            /// ξ from the fast form (every path: three exponentials, direct,
            /// uneven) agrees with Eq. 22 evaluated directly.
            #[test]
            fn xi_matches_reference(((c, w), es) in grid().prop_flat_map(|(c, w)| {
                let es = prop::collection::vec(error(&c, w), 20);
                (Just((c, w)), es)
            })) {
                for e in es {
                    check_xi(&c, w, e);
                }
            }

            /// Δ̂ and the weights of the fused pass agree with the plain
            /// Eqs. 23–24 over many steps, σ folding back or not.
            #[test]
            fn estimate_and_adapt_matches_reference(((c, w), g, steps) in case()) {
                run_against_reference(&c, w, g, &steps);
            }
        }
    }
}
