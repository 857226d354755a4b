//! Coupling to the OpenFOAM mesh: the mesh copy, point location, void-fraction mapping
//! (eq. 13 weights), smoothing (eq. 14), drag correlations and other fluid forces (eq. 12), fluid
//! values at particles and the exchange fields of the implicit drag with their momentum balance.

mod aggregation_multigrid;
mod cell_point;
mod coupling_error;
pub mod drag;
mod envelope_cholesky;
mod exchange;
mod flat_arrays;
pub mod fluid_forces;
mod interpolate;
mod locate;
mod mesh;
pub mod mesh_builder;
mod mesh_coupling;
mod smoothing;
pub mod void_fraction;

pub use cell_point::cell_point_interpolate;
pub use coupling_error::{CouplingError, CouplingResult};
pub use exchange::{
    assemble_exchange, balanced_fluid_velocity, drag_forces, momentum_balance, smooth_exchange,
    ExchangeFields, MomentumBalance,
};
pub use flat_arrays::{vectors_from_flat, vectors_into_flat};
pub use interpolate::{interpolate, InterpolationScheme};
pub use locate::CellLocator;
pub use mesh::{
    face_centre_and_area, FoamMesh, MeshArrays, Patch, PatchInfo, PatchKind, WallTriangle,
};
pub use mesh_coupling::{CouplingSettings, MappedParticles, MeshCoupling};
pub use smoothing::{
    face_weights, FaceWeightScheme, IterativeSolver, Smoothing, SmoothingOperator, SmoothingReport,
    SMOOTHING_TOLERANCE,
};
