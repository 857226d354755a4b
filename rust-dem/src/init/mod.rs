//! Initial particles: the `InitialParticle` record every fill method produces, fills of a box or a
//! closed triangulated region on a lattice or at random (seeded, no overlap), size distributions,
//! and readers for particle files (`x y z d` lines and OpenFOAM `kinematicCloudPositions`).

mod initial_particle;

pub use initial_particle::InitialParticle;
