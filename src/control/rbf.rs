//! The RBF network of Eqs. 22–24 that learns the lumped disturbance online.

use crate::math;

/// Gaussian basis on a tensor grid of centres (Eq. 22):
/// `ξj(e) = exp(−‖e − dj‖² / (2w²))`, centre j = (c[j div n], c[j mod n]),
/// the first input (position error) being the slow index.
///
/// Because the grid is a tensor product, ξj = g1[j div n] · g2[j mod n] with
/// `g(e) = exp(−(e − c)² / (2w²))` per input: 2n exponentials instead of n².
#[derive(Clone, Debug)]
pub struct RbfBasis {
    centres: Vec<f64>,
    inv_two_w2: f64,
    g1: Vec<f64>,
    g2: Vec<f64>,
}

impl RbfBasis {
    /// A basis with `centres` on both inputs and width `w`. The config has been
    /// validated (non-empty, finite centres; w > 0).
    pub fn new(centres: &[f64], width: f64) -> Self {
        let n = centres.len();
        Self { centres: centres.to_vec(), inv_two_w2: 1.0 / (2.0 * width * width), g1: vec![0.0; n], g2: vec![0.0; n] }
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
        c.iter().flat_map(|&a| c.iter().map(move |&b| [a, b])).collect()
    }

    /// Evaluates the two per-input factor vectors for `e`.
    #[inline(always)]
    fn factors(&mut self, e: [f64; 2]) {
        let k = self.inv_two_w2;
        for ((c, g1), g2) in self.centres.iter().zip(self.g1.iter_mut()).zip(self.g2.iter_mut()) {
            let d1 = e[0] - c;
            let d2 = e[1] - c;
            *g1 = math::exp(-(d1 * d1) * k);
            *g2 = math::exp(-(d2 * d2) * k);
        }
    }

    /// ξ(e) into `out` (length N).
    pub fn eval(&mut self, e: [f64; 2], out: &mut [f64]) {
        self.factors(e);
        let n = self.centres.len();
        for (i, a) in self.g1.iter().enumerate() {
            for (j, b) in self.g2.iter().enumerate() {
                out[i * n + j] = a * b;
            }
        }
    }

    /// One fused pass over the weights: returns Δ̂ = θ̂ᵀξ(e) (Eq. 23) with the
    /// weights before the update, then applies the forward-Euler step of Eq. 24,
    /// `θ̂ ← θ̂ + dt·Γ(ξ(e) z2 − η θ̂)`.
    #[inline(always)]
    pub fn estimate_and_adapt(&mut self, e: [f64; 2], theta: &mut [f64], z2: f64, gamma: f64, eta: f64, dt: f64) -> f64 {
        self.factors(e);
        let n = self.centres.len();
        let gd = gamma * dt;
        let mut dhat = 0.0;
        for (a, row) in self.g1.iter().zip(theta.chunks_exact_mut(n)) {
            for (b, th) in self.g2.iter().zip(row.iter_mut()) {
                let xi = a * b;
                dhat += *th * xi;
                *th += gd * (xi * z2 - eta * *th);
            }
        }
        dhat
    }
}
