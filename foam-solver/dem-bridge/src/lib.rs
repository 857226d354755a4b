//! The cxx bridge between demIsoFoam (C++, OpenFOAM) and rust-dem.
//!
//! This crate is the only place `cxx` appears. It holds types and calls only, no physics: the
//! C++ side hands over typed settings (parsed from `constant/demProperties` with OpenFOAM's own
//! dictionary parser) and whole cell-ordered arrays; Rust fills the exchange fields in place.
//! Nothing of OpenFOAM crosses the bridge, and C++ sees Rust only through the opaque
//! [`Coupling`] handle. Every call that can fail returns `Result`, which cxx turns into a C++
//! `rust::Error` exception; demIsoFoam converts it into a `FatalError` (see
//! `foam-solver/demIsoFoam/demBridge.H`). The C++-side usage is described in `API.md`.
#![warn(missing_docs)]

mod coupling;

pub use coupling::{new_coupling, version, BridgeError, Coupling};

/// The declarations cxx turns into `target/cxxbridge/dem-bridge/src/lib.rs.h` (namespace `dem`).
#[cxx::bridge(namespace = "dem")]
pub mod ffi {
    /// The settings of `constant/demProperties` that exist so far, already parsed and
    /// name-checked by the C++ side; Rust checks them again and names the entry on error.
    #[derive(Debug, Clone, PartialEq)]
    pub struct CouplingSettings {
        /// `coupling`: how particles and fluid interact: "off", "oneWay" (fluid acts on the
        /// particles only) or "twoWay" (and the particles act back on the fluid).
        pub coupling_mode: String,
        /// `voidFractionModel`: how a particle's volume is given to cells: "centre" (all to the
        /// cell holding the centre) or "divided" (29 satellite points, paper section 2.4).
        pub void_fraction_model: String,
        /// `voidFractionMin`: lower bound of the mapped void fraction, dimensionless, in (0, 1).
        pub void_fraction_min: f64,
        /// `smoothing.type`: "none" or "diffusion" (one implicit step of eq. 14).
        pub smoothing_type: String,
        /// `smoothing.length`: the smoothing length lambda of eq. 14, in m; > 0 for "diffusion".
        pub smoothing_length: f64,
        /// `demTimeStepFraction`: chi of eq. 17, dt_DEM = chi * dt_Rayleigh, in (0, 0.5].
        pub dem_time_step_fraction: f64,
    }

    extern "Rust" {
        /// The coupling state of one run: particles (none yet) and the mesh size.
        type Coupling;

        /// Checks `settings` and creates the coupling for a mesh of `n_cells` cells.
        fn new_coupling(settings: &CouplingSettings, n_cells: usize) -> Result<Box<Coupling>>;

        /// The number of particles currently held.
        fn n_particles(self: &Coupling) -> usize;

        /// Fills the exchange fields, cell-ordered, in place: `voidfraction` (n_cells,
        /// dimensionless), `ksl` (n_cells, implicit drag coefficient, kg/(m^3 s)), `us` (3*n_cells,
        /// drag-weighted particle velocity, m/s) and `force_density` (3*n_cells, explicit force
        /// per unit volume, N/m^3). With no particles `voidfraction` is left as given (the static
        /// porous field of `0/voidfraction`, or 1) and the others are set to zero.
        fn fill_exchange_fields(
            self: &mut Coupling,
            voidfraction: &mut [f64],
            ksl: &mut [f64],
            us: &mut [f64],
            force_density: &mut [f64],
        ) -> Result<()>;

        /// The bridge's crate name and version, e.g. "dem-bridge 0.1.0", for the start-up log.
        fn version() -> String;
    }
}
