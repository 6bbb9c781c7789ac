//! The seeded state disturbance of original-model.md §8.

use rand_chacha::ChaCha8Rng;
use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

use crate::params::{NoiseKind, NoiseParams};

/// A reproducible disturbance source: ChaCha8 (portable, bit-identical on every platform)
/// seeded from [`NoiseParams::seed`], Gaussian samples by `rand_distr`.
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
                    let g: f64 = StandardNormal.sample(&mut self.rng);
                    *xi += g * if (i / dof).is_multiple_of(2) { sp } else { sv };
                }
            }
            NoiseKind::Shared => {
                let gp: f64 = StandardNormal.sample(&mut self.rng);
                let gv: f64 = StandardNormal.sample(&mut self.rng);
                for (i, xi) in x.iter_mut().enumerate() {
                    *xi += if (i / dof).is_multiple_of(2) { gp * sp } else { gv * sv };
                }
            }
        }
    }
}
