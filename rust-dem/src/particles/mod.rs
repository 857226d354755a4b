//! Particle storage: the struct-of-arrays [`ParticleStore`] holding every per-particle state, and
//! the in-place permutation that reorders it (and anything else indexed by particle) into
//! neighbour-cell order for cache locality.

mod permutation;
mod storage;

pub use permutation::{invert_permutation, permute_in_place};
pub use storage::ParticleStore;
