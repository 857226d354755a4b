//! rust-dem: the particle half of demIsoFoam.
//!
//! Soft-sphere DEM (storage, contact laws, walls, neighbour search, integration, initial fill,
//! output, restart) and the coupling to an OpenFOAM mesh (point location, void-fraction mapping,
//! smoothing, fluid-particle forces). Pure Rust, tested with plain `cargo test`.
#![warn(missing_docs)]

pub mod error;
pub mod particles;
pub mod contact;
pub mod walls;
pub mod neighbour;
pub mod integrate;
pub mod init;
pub mod output;
pub mod coupling;
pub mod simulation;
pub mod restart;
