//! Void fraction: mapping particles onto cells (models `centre` and `divided`, eq. 13's weights
//! w_ij) and bounding the result to [eps_min, 1] without losing volume.

mod bounding;
mod centre;
mod divided;
mod input_check;
mod mapping_result;
mod particle_cell_weights;
mod sphere_average;
mod void_fraction_model;

pub use bounding::{bound_solid_volume, void_fraction_from_solid, BoundingReport};
pub use centre::map_centre;
pub use divided::{map_divided, unit_satellite_offsets, POINTS_PER_PARTICLE};
pub use mapping_result::{sphere_volume, MappingResult};
pub use particle_cell_weights::ParticleCellWeights;
pub use sphere_average::SphereAverage;
pub use void_fraction_model::VoidFractionModel;
