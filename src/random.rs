//! Random numbers that are the same on every target (studies.md §1).
//!
//! The integer stream is xoshiro256++ seeded through SplitMix64
//! ([`rand_xoshiro`]): integer arithmetic only, so native and Wasm draw the
//! same bits. The floating-point transforms are written out here, with their
//! transcendental functions from [`crate::math`] (libm on every target).
//!
//! Every random source of a run or a study has its own [`Stream`], seeded with
//! `seed + 0x9E3779B97F4A7C15 · (stream + 1)` (wrapping): disturbance noise on
//! axis i is stream i ([`Axis::index`](crate::axes::Axis::index) order
//! x y z φ θ ψ), sensor noise on state j (paper order, then rates) is 16 + j,
//! a study's draw k of cell c is 1000 + c·65536 + k.

use crate::math;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The golden-ratio increment that separates stream seeds (SplitMix64's own).
const STREAM_STEP: u64 = 0x9E37_79B9_7F4A_7C15;

/// 2⁻⁵³: a 53-bit integer times this is a uniform double in [0, 1).
const TWO_POW_M53: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Largest `random_seed` (exclusive): 2⁵³, so a seed is exact in JSON and JavaScript.
pub const SEED_LIMIT: u64 = 1 << 53;

/// Stream number of disturbance noise on axis `i` (x y z φ θ ψ = 0..5).
pub const fn disturbance_stream(axis_index: usize) -> u64 {
    axis_index as u64
}

/// Stream number of sensor noise on state `j` (φ θ ψ x y z, then their rates = 0..11).
pub const fn sensor_stream(state_index: usize) -> u64 {
    16 + state_index as u64
}

/// Stream number of a study's draw `k` in cell `c`.
pub const fn draw_stream(cell: u64, draw: u64) -> u64 {
    1000 + cell * 65_536 + draw
}

/// One random source: a seeded xoshiro256++ generator.
#[derive(Clone, Debug)]
pub struct Stream(Xoshiro256PlusPlus);

impl Stream {
    /// The generator of stream `stream` under `seed`.
    pub fn new(seed: u64, stream: u64) -> Self {
        let s = seed.wrapping_add(STREAM_STEP.wrapping_mul(stream.wrapping_add(1)));
        Self(Xoshiro256PlusPlus::seed_from_u64(s))
    }

    /// The next 64 raw bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// A uniform double in [0, 1): the top 53 bits times 2⁻⁵³.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * TWO_POW_M53
    }

    /// A fresh 53-bit integer (the top 53 bits), exact as a JSON or JS number.
    #[inline]
    pub fn seed53(&mut self) -> u64 {
        self.next_u64() >> 11
    }

    /// A standard normal by Box–Muller, one value per two uniforms:
    /// `sqrt(−2 ln(1 − u1)) · cos(2π u2)` (1 − u1 is in (0, 1], so the log is finite).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        math::sqrt(-2.0 * math::ln(1.0 - u1)) * math::cos(2.0 * core::f64::consts::PI * u2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stream seeds and the xoshiro256++ output match a from-scratch
    /// SplitMix64 + xoshiro256++ (the reference C algorithms, written out here).
    #[test]
    fn stream_matches_reference_algorithm() {
        fn splitmix(x: &mut u64) -> u64 {
            *x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = *x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn xoshiro(s: &mut [u64; 4]) -> u64 {
            let r = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
            let t = s[1] << 17;
            s[2] ^= s[0];
            s[3] ^= s[1];
            s[1] ^= s[2];
            s[0] ^= s[3];
            s[2] ^= t;
            s[3] = s[3].rotate_left(45);
            r
        }
        for (seed, stream) in [(0u64, 0u64), (1, 16), (12345, 1000 + 3 * 65536 + 7)] {
            let mut x = seed.wrapping_add(STREAM_STEP.wrapping_mul(stream + 1));
            let mut s = [0u64; 4];
            s.iter_mut().for_each(|v| *v = splitmix(&mut x));
            let mut ours = Stream::new(seed, stream);
            for _ in 0..8 {
                assert_eq!(ours.next_u64(), xoshiro(&mut s));
            }
        }
    }

    /// Uniforms lie in [0, 1) and normals have mean 0 and variance 1 within
    /// sampling error (n = 200 000: sd of the mean 0.0022, of the variance 0.0032).
    #[test]
    fn transforms_have_their_distributions() {
        let mut r = Stream::new(7, 3);
        let n = 200_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            let z = r.normal();
            sum += z;
            sq += z * z;
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
    }

    /// Different streams of one seed, and one stream of different seeds, differ.
    #[test]
    fn streams_are_distinct() {
        let first = |seed, stream| Stream::new(seed, stream).next_u64();
        assert_ne!(first(0, 0), first(0, 1));
        assert_ne!(first(0, 0), first(1, 0));
        assert_eq!(first(5, 9), first(5, 9));
    }
}
