//! Initial particles: the `InitialParticle` record every fill method produces, fills of a box or a
//! closed triangulated region on a lattice (simple cubic, hexagonal close) or at random (seeded,
//! no overlap), size distributions, and a reader for particle files (`x y z d` lines and OpenFOAM
//! `kinematicCloudPositions`).

mod initial_particle;
mod lattice_fill;
mod particle_file;
mod random_fill;
mod region;
mod size_distribution;

pub use initial_particle::InitialParticle;
pub use lattice_fill::{lattice_fill, Lattice, LatticeFill};
pub use particle_file::{parse_particle_text, read_particle_file, ParticleFileOptions};
pub use random_fill::{random_fill, RandomFill};
pub use region::{AxisBox, ClosedSurface, FillRegion, TOUCH_TOLERANCE};
pub use size_distribution::{FractionBasis, SizeDistribution};
