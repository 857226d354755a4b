//! Errors of the coupling half of rust-dem (mesh copy, point location, mapping, smoothing, forces).
//!
//! Every message names what is wrong (the array, face, cell or setting) and what is valid, so the
//! C++ side can hand it to `FatalErrorInFunction` unchanged.

use thiserror::Error;

/// Result type of the coupling modules.
pub type CouplingResult<T> = Result<T, CouplingError>;

/// Everything that can go wrong in the coupling modules.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CouplingError {
    /// The mesh arrays handed over from OpenFOAM are inconsistent.
    #[error("mesh from OpenFOAM: {0}")]
    Mesh(String),

    /// A model name that is not known; lists the valid choices.
    #[error("unknown {entry} '{name}'; valid choices: {valid}")]
    UnknownModel {
        /// Which model kind, e.g. `dragModel`.
        entry: String,
        /// The name given.
        name: String,
        /// Comma-separated list of valid names.
        valid: String,
    },

    /// A setting or per-particle input is out of its valid range.
    #[error("invalid {entry} = {value}: {valid}")]
    InvalidValue {
        /// Name of the entry or quantity, e.g. `smoothing.length` or `particle 12 diameter`.
        entry: String,
        /// The offending value as text.
        value: String,
        /// What is valid.
        valid: String,
    },

    /// Per-particle or per-cell slices of different lengths.
    #[error("{what}: length {got}, expected {expected}")]
    LengthMismatch {
        /// Which slice.
        what: String,
        /// Length received.
        got: usize,
        /// Length required.
        expected: usize,
    },

    /// More solid volume than the mesh can hold at the minimum void fraction.
    #[error(
        "solid volume {solid:.6e} m3 exceeds what the mesh holds at voidFractionMin {eps_min} \
         ({capacity:.6e} m3); lower voidFractionMin or remove particles"
    )]
    MeshFull {
        /// Total solid volume to place (m3).
        solid: f64,
        /// Total capacity (1 - eps_min) * sum(V) (m3).
        capacity: f64,
        /// The minimum void fraction in use.
        eps_min: f64,
    },

    /// The conjugate-gradient solve of the smoothing equation did not converge.
    #[error(
        "smoothing of {field} did not converge: relative residual {residual:.3e} after {iterations} \
         iterations (tolerance {tolerance:.1e}); likely cause: a mesh with zero-volume cells or a \
         NaN in the mapped field"
    )]
    SmoothingNotConverged {
        /// Which field (`solid fraction`, `Ksl`, `KslUs.x` ...).
        field: String,
        /// Final relative residual.
        residual: f64,
        /// Iterations done.
        iterations: usize,
        /// Requested relative tolerance.
        tolerance: f64,
    },

    /// A non-finite number appeared in an input or result.
    #[error("non-finite value in {what} at index {index}: {value}; likely cause: {cause}")]
    NotFinite {
        /// Which quantity.
        what: String,
        /// Particle or cell index.
        index: usize,
        /// The value.
        value: f64,
        /// The likely cause.
        cause: String,
    },
}
