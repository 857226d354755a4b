//! Error values of rust-dem.
//!
//! Every failure that a user can cause (bad input, an unstable run, a corrupt file) is a
//! [`DemError`] value whose message names the offending entry, particle or file and says what is
//! valid or what the likely cause is. Nothing in the library panics on user input.
//!
//! This file is shared by all modules: add variants, keep each message self-explanatory.

use thiserror::Error;

/// Result type used throughout rust-dem.
pub type DemResult<T> = Result<T, DemError>;

/// Everything that can go wrong in rust-dem.
#[derive(Debug, Error)]
pub enum DemError {
    /// A settings or material entry has a value outside its valid range.
    #[error("invalid value {value} for '{entry}': {valid}")]
    InvalidEntry {
        /// Name of the entry, e.g. `materials[1].youngs_modulus` (unit in the entry's docs).
        entry: String,
        /// The offending value as written.
        value: String,
        /// What is valid, e.g. `must be > 0 Pa`.
        valid: String,
    },

    /// A model name that is not known; lists the valid choices.
    #[error("unknown {entry} '{name}'; valid choices: {valid}")]
    UnknownModel {
        /// Which model kind, e.g. `rolling resistance model`.
        entry: String,
        /// The name given.
        name: String,
        /// Comma-separated list of valid names.
        valid: String,
    },

    /// A per-particle input value is invalid.
    #[error("particle {id}: invalid {entry} = {value}: {valid}")]
    InvalidParticle {
        /// Stable particle id.
        id: u64,
        /// Which quantity, e.g. `diameter`.
        entry: String,
        /// The offending value.
        value: String,
        /// What is valid.
        valid: String,
    },

    /// Two particles overlap more than the tolerance at start-up.
    #[error(
        "initial overlap between particles {id_a} and {id_b} is {overlap:.3e} m \
         ({ratio:.3e} of the smaller diameter), above the tolerance {tolerance:.3e}; \
         place particles further apart, or raise initialOverlapTolerance in \
         constant/demProperties (DemSettings::initial_overlap_tolerance of rust-dem; the \
         fraction of the smaller diameter, default 1e-3) above {ratio:.3e}, as a bed read back \
         after settling needs (overlaps ~1e-2)"
    )]
    InitialOverlap {
        /// Stable id of the first particle.
        id_a: u64,
        /// Stable id of the second particle.
        id_b: u64,
        /// Overlap (m).
        overlap: f64,
        /// Overlap divided by the smaller diameter.
        ratio: f64,
        /// Tolerance as a fraction of the smaller diameter.
        tolerance: f64,
    },

    /// A particle lies (partly) outside a wall at start-up.
    #[error(
        "particle {id} is outside wall {wall} (penetration {penetration:.3e} m, \
         {ratio:.3e} of its diameter; at most {tolerance:.3e} is allowed); \
         move the particle inside the walls"
    )]
    OutsideWall {
        /// Stable particle id.
        id: u64,
        /// Description of the wall (index and kind).
        wall: String,
        /// Distance the particle surface reaches beyond the wall (m).
        penetration: f64,
        /// Penetration divided by the diameter.
        ratio: f64,
        /// Tolerance as a fraction of the diameter.
        tolerance: f64,
    },

    /// The run became unstable and was stopped.
    #[error("DEM run stopped at step {step} (t = {time:.6e} s), particle {id}: {what}; likely cause: {cause}")]
    BlowUp {
        /// Step number at which it was detected.
        step: u64,
        /// Simulated time (s).
        time: f64,
        /// Stable id of the particle where it was detected.
        id: u64,
        /// What was detected, e.g. `overlap 0.13 of diameter above 0.10`.
        what: String,
        /// The likely cause, e.g. `time step too large`.
        cause: String,
    },

    /// A restart file cannot be used.
    #[error("restart file '{path}': {reason}")]
    Restart {
        /// Path of the file (or `<memory>`).
        path: String,
        /// Why it cannot be used (corrupt, wrong version, mismatched settings).
        reason: String,
    },

    /// An operating-system I/O error on a named file.
    #[error("file '{path}': {source}")]
    Io {
        /// Path of the file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },

    /// A particle file (`x y z d` lines or OpenFOAM `kinematicCloudPositions`) has a bad line.
    #[error("particle file '{path}'{}: {reason}", if *.line == 0 { String::new() } else { format!(", line {}", .line) })]
    ParticleFile {
        /// Path of the file.
        path: String,
        /// 1-based line number of the offending line (0 when the file as a whole is wrong).
        line: usize,
        /// What is wrong and what is valid there.
        reason: String,
    },

    /// A random fill could not place the requested number of particles without overlap.
    #[error(
        "random fill placed only {placed} of {requested} particles (solid fraction {solid_fraction:.3} \
         of the region) after {attempts} attempts; random sequential placement jams near 0.3-0.38, \
         so enlarge the region, request fewer particles, or fill on a lattice"
    )]
    FillIncomplete {
        /// Number of particles asked for.
        requested: usize,
        /// Number actually placed.
        placed: usize,
        /// Solid volume placed divided by the region volume.
        solid_fraction: f64,
        /// Total placement attempts made.
        attempts: u64,
    },
}
