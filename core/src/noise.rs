//! The seeded state disturbance of original-model.md §8.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

use crate::math;
use crate::params::{NoiseKind, NoiseParams};

/// A reproducible disturbance source: ChaCha8 (portable, bit-identical on every platform)
/// seeded from [`NoiseParams::seed`], Gaussian samples by the polar method on the portable
/// logarithm ([`crate::math`]; the same bits on every CPU).
#[derive(Clone, Debug)]
pub struct Disturbance {
    params: NoiseParams,
    rng: ChaCha8Rng,
}

impl Disturbance {
    /// A source at the start of its stream.
    pub fn new(params: NoiseParams) -> Self {
        Self {
            params,
            rng: ChaCha8Rng::seed_from_u64(params.seed),
        }
    }

    /// Restart the stream with another seed.
    pub fn reseed(&mut self, seed: u64) {
        self.params.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// The parameters.
    pub fn params(&self) -> &NoiseParams {
        &self.params
    }

    /// Position in the random stream (with the seed, all a snapshot needs).
    pub fn stream_position(&self) -> u128 {
        self.rng.get_word_pos()
    }

    /// Jump to a position of the stream of the current seed.
    pub fn set_stream_position(&mut self, pos: u128) {
        self.rng.set_word_pos(pos);
    }

    /// Add one disturbance sample to a state laid out as blocks of `dof` positions followed
    /// by `dof` velocities.
    pub fn apply(&mut self, x: &mut [f64], dof: usize) {
        let (sp, sv) = (self.params.sigma_position, self.params.sigma_velocity);
        match self.params.kind {
            NoiseKind::Independent => {
                for (i, xi) in x.iter_mut().enumerate() {
                    let g = standard_normal(&mut self.rng);
                    *xi += g * if (i / dof).is_multiple_of(2) { sp } else { sv };
                }
            }
            NoiseKind::Shared => {
                let gp = standard_normal(&mut self.rng);
                let gv = standard_normal(&mut self.rng);
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi += if (i / dof).is_multiple_of(2) { gp * sp } else { gv * sv };
                }
            }
        }
    }
}

/// One standard normal sample: Marsaglia's polar method on two uniforms of [−1, 1) (a pair
/// outside the open unit disc, −1 included, is drawn again).
///
/// Why not `rand_distr::StandardNormal`: its ziggurat calls `exp` and `ln` through the
/// platform libm (num-traits' `std` path), whose results differ between CPUs (see
/// [`crate::math`]), so one seed gave different disturbances on different machines. Here
/// the only elementary function is the portable [`math::ln`], with IEEE arithmetic and
/// `sqrt` (correctly rounded everywhere). The pair's second sample `v·f` is dropped: keeping
/// it would be state beyond the stream position, which is all a snapshot records
/// ([`Disturbance::stream_position`]).
pub(crate) fn standard_normal<R: Rng>(rng: &mut R) -> f64 {
    loop {
        let u = symmetric_uniform(rng);
        let v = symmetric_uniform(rng);
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return u * (-2.0 * math::ln(s) / s).sqrt();
        }
    }
}

/// A uniform double of [−1, 1) from the top 53 bits of one word: `k · 2^-52 − 1`, exact.
fn symmetric_uniform<R: Rng>(rng: &mut R) -> f64 {
    const ULP: f64 = 1.0 / (1u64 << 52) as f64;
    (rng.next_u64() >> 11) as f64 * ULP - 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_samples_have_the_standard_normal_moments_and_tails() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 400_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let nf = n as f64;
        let mean = xs.iter().sum::<f64>() / nf;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / nf;
        let skew = xs.iter().map(|x| (x - mean).powi(3)).sum::<f64>() / nf;
        let kurt = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / nf;
        // Standard errors at n = 4e5: mean 1.6e-3, variance 2.2e-3, skewness 3.9e-3,
        // kurtosis 1.5e-2; the bounds are about five of them.
        assert!(mean.abs() < 8e-3, "mean {mean}");
        assert!((var - 1.0).abs() < 1.2e-2, "variance {var}");
        assert!(skew.abs() < 2e-2, "skewness {skew}");
        assert!((kurt - 3.0).abs() < 8e-2, "kurtosis {kurt}");
        // Tails: P(|Z| > 1) = 0.3173, P(|Z| > 2) = 0.0455, P(|Z| > 3) = 0.0027.
        for (t, p) in [(1.0, 0.317_31), (2.0, 0.045_50), (3.0, 0.002_70)] {
            let frac = xs.iter().filter(|x| x.abs() > t).count() as f64 / nf;
            let se = (p * (1.0 - p) / nf).sqrt();
            assert!((frac - p).abs() < 5.0 * se, "P(|Z| > {t}) = {frac}, expected {p}");
        }
    }

    #[test]
    fn a_seed_gives_the_same_stream_and_a_resumed_position_continues_it() {
        let params = NoiseParams {
            seed: 3,
            ..NoiseParams::default()
        };
        let dof = 3;
        let mut a = Disturbance::new(params);
        let mut x = vec![0.0; 12];
        a.apply(&mut x, dof);
        let pos = a.stream_position();
        let mut next = vec![0.0; 12];
        a.apply(&mut next, dof);
        let mut b = Disturbance::new(params);
        let mut y = vec![0.0; 12];
        b.apply(&mut y, dof);
        assert_eq!(x, y);
        let mut c = Disturbance::new(params);
        c.set_stream_position(pos);
        let mut resumed = vec![0.0; 12];
        c.apply(&mut resumed, dof);
        assert_eq!(next, resumed);
        assert_ne!(x, next);
    }

    #[test]
    fn the_uniforms_cover_minus_one_to_one_exactly() {
        struct Fixed(u64);
        impl rand_core::TryRng for Fixed {
            type Error = core::convert::Infallible;
            fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
                Ok(self.0 as u32)
            }
            fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
                Ok(self.0)
            }
            fn try_fill_bytes(&mut self, _: &mut [u8]) -> Result<(), Self::Error> {
                Ok(())
            }
        }
        assert_eq!(symmetric_uniform(&mut Fixed(0)), -1.0);
        assert_eq!(symmetric_uniform(&mut Fixed(u64::MAX)), 1.0 - 2f64.powi(-52));
        assert_eq!(symmetric_uniform(&mut Fixed(1 << 63)), 0.0);
    }
}
