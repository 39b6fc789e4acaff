//! CMA-ES, ask and tell, on the unit cube (docs/fair.md §2).
//!
//! The (μ/μ_w, λ) evolution strategy with covariance matrix adaptation of
//! Hansen's tutorial ("The CMA Evolution Strategy: A Tutorial", 2016, the
//! default parameters of its Table 1, positive recombination weights only):
//!
//! ```text
//! sample   z_k ~ N(0, I),  y_k = B D z_k,  x_k = m + σ y_k            k = 1 … λ
//! rank     by f(reflect(x_k)), best first;  ⟨y⟩ = Σ_{i≤μ} w_i y_{i:λ}
//! mean     m ← m + σ ⟨y⟩
//! paths    p_σ ← (1 − c_σ) p_σ + √(c_σ(2 − c_σ) μ_eff) B D⁻¹ Bᵀ ⟨y⟩
//!          p_c ← (1 − c_c) p_c + h_σ √(c_c(2 − c_c) μ_eff) ⟨y⟩
//! step     σ ← σ exp((c_σ/d_σ)(‖p_σ‖/E‖N(0, I)‖ − 1))
//! cov.     C ← (1 − c_1 − c_μ + c_1 δ(h_σ)) C + c_1 p_c p_cᵀ + c_μ Σ w_i y_{i:λ} y_{i:λ}ᵀ
//! ```
//!
//! Bounds: every coordinate lives in [0, 1] (the tuner maps each parameter's
//! range, linear or log, onto it). A sample outside is reflected back
//! (`reflect`, a triangle wave of period 2), so the objective CMA-ES sees is
//! continuous and no penalty has to be weighed against it.
//!
//! Written here rather than taken from a crate, because the tuner needs three
//! things together that the Rust CMA-ES crates do not give: ask and tell (the
//! page spreads one generation over its workers), the normal deviates from
//! [`crate::random::Stream`], and every transcendental function from
//! [`crate::math`], so that the same seed gives the same samples to the bit
//! natively and in Wasm. The eigen-decomposition is cyclic Jacobi, which needs
//! only +, −, ×, ÷ and √ (exactly rounded everywhere).

use crate::math;
use crate::random::Stream;

/// The tuner's own stream number under the tune spec's seed (the sampling of
/// candidates): below the study draws' 1000 +, above the sensor noise's 16 – 27.
pub const SAMPLE_STREAM: u64 = 500;

/// CMA-ES's strategy parameters for dimension n and population λ.
#[derive(Clone, Debug)]
struct Strategy {
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c_1: f64,
    c_mu: f64,
    /// E‖N(0, I)‖ ≈ √n (1 − 1/(4n) + 1/(21n²)).
    chi_n: f64,
}

impl Strategy {
    fn new(n: usize, lambda: usize) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| math::ln((lambda as f64 + 1.0) / 2.0) - math::ln(i as f64))
            .collect();
        let total: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma =
            1.0 + 2.0 * math::max(0.0, math::sqrt((mu_eff - 1.0) / (nf + 1.0)) - 1.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3) * (nf + 1.3) + mu_eff);
        let c_mu = math::min(
            1.0 - c_1,
            2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0) * (nf + 2.0) + mu_eff),
        );
        let chi_n = math::sqrt(nf) * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        Self {
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c_1,
            c_mu,
            chi_n,
        }
    }
}

/// The default population for dimension n: λ = 4 + ⌊3 ln n⌋.
pub fn default_population(n: usize) -> usize {
    4 + (3.0 * math::ln(n.max(1) as f64)).floor() as usize
}

/// Maps any real onto [0, 1] by reflection at 0 and 1 (a triangle wave of period 2).
pub fn reflect(x: f64) -> f64 {
    let t = x - 2.0 * (x / 2.0).floor();
    if t <= 1.0 {
        t
    } else {
        2.0 - t
    }
}

/// One generation's samples, waiting for their objective values.
#[derive(Clone, Debug)]
struct Asked {
    /// y_k = B D z_k, per candidate.
    y: Vec<Vec<f64>>,
}

/// The state of one CMA-ES run on [0, 1]ⁿ.
#[derive(Clone, Debug)]
pub struct Cmaes {
    n: usize,
    s: Strategy,
    mean: Vec<f64>,
    sigma: f64,
    /// C, row-major n × n.
    cov: Vec<f64>,
    /// Eigenvectors of C (columns of B, row-major) and √eigenvalues (D).
    b: Vec<f64>,
    d: Vec<f64>,
    p_sigma: Vec<f64>,
    p_c: Vec<f64>,
    generation: u64,
    rng: Stream,
    asked: Option<Asked>,
}

impl Cmaes {
    /// A run from `mean` (in [0, 1]ⁿ, n ≥ 1) with step size `sigma` and
    /// population `lambda` (≥ 2), drawing from stream [`SAMPLE_STREAM`] of `seed`.
    pub fn new(mean: Vec<f64>, sigma: f64, lambda: usize, seed: u64) -> Self {
        let n = mean.len();
        let mut eye = vec![0.0; n * n];
        (0..n).for_each(|i| eye[i * n + i] = 1.0);
        Self {
            n,
            s: Strategy::new(n, lambda),
            mean,
            sigma,
            cov: eye.clone(),
            b: eye,
            d: vec![1.0; n],
            p_sigma: vec![0.0; n],
            p_c: vec![0.0; n],
            generation: 0,
            rng: Stream::new(seed, SAMPLE_STREAM),
            asked: None,
        }
    }

    /// λ, the candidates per generation.
    pub fn population(&self) -> usize {
        self.s.lambda
    }

    /// Generations told so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The step size σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The mean m (before reflection).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The next generation's λ candidates, each reflected into [0, 1]ⁿ. Asking
    /// again before [`Cmaes::tell`] gives the same candidates.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.asked.is_none() {
            let n = self.n;
            let y: Vec<Vec<f64>> = (0..self.s.lambda)
                .map(|_| {
                    let z: Vec<f64> = (0..n).map(|_| self.rng.normal()).collect();
                    (0..n)
                        .map(|i| (0..n).map(|j| self.b[i * n + j] * self.d[j] * z[j]).sum())
                        .collect()
                })
                .collect();
            self.asked = Some(Asked { y });
        }
        let y = self.asked.as_ref().map(|a| a.y.as_slice()).unwrap_or(&[]);
        y.iter()
            .map(|yk| {
                yk.iter()
                    .zip(&self.mean)
                    .map(|(yi, mi)| reflect(mi + self.sigma * yi))
                    .collect()
            })
            .collect()
    }

    /// Updates the distribution from the objective values of the asked
    /// candidates, in the order [`Cmaes::ask`] gave them (lower is better; a
    /// NaN counts as +∞; ties keep the order asked). Returns false, and
    /// changes nothing, when nothing was asked or the count differs from λ.
    // Index loops, as the update is written in the module's doc.
    #[allow(clippy::needless_range_loop)]
    pub fn tell(&mut self, f: &[f64]) -> bool {
        let Some(asked) = self.asked.take() else {
            return false;
        };
        if f.len() != asked.y.len() {
            self.asked = Some(asked);
            return false;
        }
        let (n, s) = (self.n, &self.s);
        let key = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        let mut order: Vec<usize> = (0..f.len()).collect();
        order.sort_by(|&a, &b| key(f[a]).total_cmp(&key(f[b])).then(a.cmp(&b)));
        let best: Vec<&Vec<f64>> = order
            .iter()
            .take(s.weights.len())
            .map(|&k| &asked.y[k])
            .collect();
        let yw: Vec<f64> = (0..n)
            .map(|i| best.iter().zip(&s.weights).map(|(y, w)| w * y[i]).sum())
            .collect();
        for i in 0..n {
            self.mean[i] += self.sigma * yw[i];
        }
        // C^(−1/2) ⟨y⟩ = B D⁻¹ Bᵀ ⟨y⟩.
        let bty: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| self.b[i * n + j] * yw[i]).sum::<f64>() / self.d[j])
            .collect();
        let c_inv_half_y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| self.b[i * n + j] * bty[j]).sum())
            .collect();
        let cs = math::sqrt(s.c_sigma * (2.0 - s.c_sigma) * s.mu_eff);
        for i in 0..n {
            self.p_sigma[i] = (1.0 - s.c_sigma) * self.p_sigma[i] + cs * c_inv_half_y[i];
        }
        let ps_norm = math::sqrt(self.p_sigma.iter().map(|v| v * v).sum());
        let decay = math::pow(1.0 - s.c_sigma, 2.0 * (self.generation + 1) as f64);
        let h_sigma = ps_norm / math::sqrt(1.0 - decay) < (1.4 + 2.0 / (n as f64 + 1.0)) * s.chi_n;
        let cc = math::sqrt(s.c_c * (2.0 - s.c_c) * s.mu_eff);
        let h = if h_sigma { 1.0 } else { 0.0 };
        for i in 0..n {
            self.p_c[i] = (1.0 - s.c_c) * self.p_c[i] + h * cc * yw[i];
        }
        let delta = (1.0 - h) * s.c_c * (2.0 - s.c_c);
        let keep = 1.0 - s.c_1 - s.c_mu + s.c_1 * delta;
        for i in 0..n {
            for j in 0..=i {
                let rank_mu: f64 = best
                    .iter()
                    .zip(&s.weights)
                    .map(|(y, w)| w * y[i] * y[j])
                    .sum();
                let v = keep * self.cov[i * n + j]
                    + s.c_1 * self.p_c[i] * self.p_c[j]
                    + s.c_mu * rank_mu;
                self.cov[i * n + j] = v;
                self.cov[j * n + i] = v;
            }
        }
        self.sigma *= math::exp((s.c_sigma / s.d_sigma) * (ps_norm / s.chi_n - 1.0));
        let (b, eig) = jacobi_eigen(&self.cov, n);
        self.b = b;
        // A covariance that lost definiteness to rounding keeps a floor.
        self.d = eig
            .iter()
            .map(|&l| math::sqrt(math::max(l, 1e-300)))
            .collect();
        self.generation += 1;
        true
    }
}

/// Eigenvectors (columns of the returned row-major matrix) and eigenvalues of
/// the symmetric n × n matrix `a` by cyclic Jacobi rotations, until the
/// off-diagonal part is below 1e-15 of the whole or 50 sweeps have run.
pub fn jacobi_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = a.to_vec();
    let mut v = vec![0.0; n * n];
    (0..n).for_each(|i| v[i * n + i] = 1.0);
    let total: f64 = a.iter().map(|x| x * x).sum();
    for _ in 0..50 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        if off <= 1e-30 * total || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes a_pq: t = tan θ, the smaller root of
                // t² + 2ζt − 1 = 0 with ζ = (a_qq − a_pp)/(2 a_pq).
                let zeta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = zeta.signum() / (zeta.abs() + math::sqrt(1.0 + zeta * zeta));
                let c = 1.0 / math::sqrt(1.0 + t * t);
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let eig = (0..n).map(|i| a[i * n + i]).collect();
    (v, eig)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Jacobi gives V Λ Vᵀ = A and VᵀV = I to 1e-12 on a dense symmetric matrix.
    #[test]
    fn jacobi_reconstructs_and_is_orthogonal() {
        let n = 6;
        let mut r = Stream::new(3, 0);
        let m: Vec<f64> = (0..n * n).map(|_| r.normal()).collect();
        // A = M Mᵀ + I: symmetric positive definite, eigenvalues spread.
        let a: Vec<f64> = (0..n * n)
            .map(|ij| {
                let (i, j) = (ij / n, ij % n);
                (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>()
                    + f64::from(u8::from(i == j))
            })
            .collect();
        let (v, l) = jacobi_eigen(&a, n);
        for i in 0..n {
            for j in 0..n {
                let back: f64 = (0..n).map(|k| v[i * n + k] * l[k] * v[j * n + k]).sum();
                assert!((back - a[i * n + j]).abs() < 1e-12, "A[{i}][{j}]");
                let dot: f64 = (0..n).map(|k| v[k * n + i] * v[k * n + j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((dot - want).abs() < 1e-12, "VᵀV[{i}][{j}]");
            }
        }
        assert!(
            l.iter().all(|&x| x >= 1.0 - 1e-12),
            "eigenvalues of MMᵀ + I are ≥ 1: {l:?}"
        );
    }

    /// Reflection keeps [0, 1] as it is, is continuous at the edges and has period 2.
    #[test]
    fn reflection_folds_onto_the_unit_interval() {
        for (x, want) in [
            (0.3, 0.3),
            (1.2, 0.8),
            (-0.25, 0.25),
            (2.3, 0.3),
            (-1.5, 0.5),
            (1.0, 1.0),
            (0.0, 0.0),
        ] {
            assert!(
                (reflect(x) - want).abs() < 1e-15,
                "reflect({x}) = {}",
                reflect(x)
            );
        }
        assert!((0..1000).all(|i| (0.0..=1.0).contains(&reflect(i as f64 * 0.37 - 180.0))));
    }

    /// Runs CMA-ES on f over the unit cube and gives the evaluations used to
    /// reach `target` (or `cap` if it never did).
    fn evaluations_to(
        f: impl Fn(&[f64]) -> f64,
        n: usize,
        target: f64,
        cap: usize,
        seed: u64,
    ) -> usize {
        let mut es = Cmaes::new(vec![0.5; n], 0.2, default_population(n), seed);
        let mut used = 0;
        while used < cap {
            let xs = es.ask();
            let fs: Vec<f64> = xs.iter().map(|x| f(x)).collect();
            used += fs.len();
            if fs.iter().any(|&v| v < target) {
                return used;
            }
            assert!(es.tell(&fs));
        }
        cap
    }

    /// On the sphere centred at 0.3 in 8-D (inside the cube), CMA-ES converges
    /// at its known linear rate: f < 1e-12 within 3000 evaluations (the tutorial's
    /// defaults take about 1500 on the unbounded sphere of this dimension).
    #[test]
    fn converges_on_the_sphere() {
        let sphere = |x: &[f64]| x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum::<f64>();
        for seed in 0..3 {
            let used = evaluations_to(sphere, 8, 1e-12, 3000, seed);
            assert!(
                used < 3000,
                "seed {seed}: no convergence in 3000 evaluations"
            );
        }
    }

    /// On an ill-conditioned ellipsoid (condition 10⁶, rotated) the covariance
    /// adapts: f < 1e-10 within 6000 evaluations in 6-D, where a method without
    /// covariance adaptation would need orders of magnitude more.
    #[test]
    fn adapts_to_an_ill_conditioned_rotated_ellipsoid() {
        let n = 6;
        let ellipsoid = |x: &[f64]| {
            // Rotate by a fixed orthogonal matrix (Householder of (1, …, 1)).
            let d: Vec<f64> = x.iter().map(|v| v - 0.4).collect();
            let s: f64 = d.iter().sum::<f64>() * 2.0 / n as f64;
            (0..n)
                .map(|i| {
                    let r = d[i] - s;
                    math::pow(1e6, i as f64 / (n - 1) as f64) * r * r
                })
                .sum::<f64>()
        };
        let used = evaluations_to(ellipsoid, n, 1e-10, 6000, 1);
        assert!(used < 6000, "no convergence in 6000 evaluations");
    }

    /// The minimum at a bound (x = 0 in every coordinate) is reached through
    /// the reflection.
    #[test]
    fn finds_a_minimum_on_the_boundary() {
        let f = |x: &[f64]| x.iter().sum::<f64>();
        let used = evaluations_to(f, 4, 1e-6, 4000, 2);
        assert!(used < 4000);
    }

    /// The same seed gives the same candidates; asking twice without telling
    /// gives the same generation; a wrong count is refused.
    #[test]
    fn ask_and_tell_are_deterministic() {
        let mut a = Cmaes::new(vec![0.5; 3], 0.3, 7, 9);
        let mut b = Cmaes::new(vec![0.5; 3], 0.3, 7, 9);
        let xa = a.ask();
        assert_eq!(xa, a.ask());
        assert_eq!(xa, b.ask());
        assert!(!a.tell(&[1.0; 6]));
        let f: Vec<f64> = xa.iter().map(|x| x[0] + 2.0 * x[1]).collect();
        assert!(a.tell(&f) && b.tell(&f));
        assert_eq!(a.ask(), b.ask());
        assert_ne!(a.ask(), xa);
        let mut c = Cmaes::new(vec![0.5; 3], 0.3, 7, 10);
        assert_ne!(c.ask(), xa);
    }
}
