//! What one coupled step did, for the log line and the demStats table.

use nalgebra::Vector3;

/// The figures of one fluid step of the particle side.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Number of particles.
    pub particles: usize,
    /// DEM sub-steps taken in this fluid step.
    pub sub_steps: usize,
    /// DEM time step, s.
    pub dem_time_step: f64,
    /// Kinetic energy (translation + rotation) of all particles, J.
    pub kinetic_energy: f64,
    /// Mass-weighted mean particle velocity sum(m v) / sum(m), m/s (zero without particles).
    pub mean_velocity: Vector3<f64>,
    /// Largest overlap / diameter of the last sub-step.
    pub max_overlap_ratio: f64,
    /// Sum of the drag forces on the particles in this step, N.
    pub drag_on_particles: Vector3<f64>,
    /// Integral of the exchange term Ksl (U - Us) - forceDensity over the mesh, N.
    pub exchange_integral: Vector3<f64>,
    /// Mean force of the walls on all particles over this step, N.
    pub wall_force: Vector3<f64>,
    /// |drag - exchange| / max(|drag|, |exchange|) (0 when both vanish; -1 when not checked,
    /// i.e. not twoWay).
    pub momentum_mismatch: f64,
    /// Smallest mapped void fraction.
    pub void_fraction_min: f64,
    /// Largest mapped void fraction.
    pub void_fraction_max: f64,
    /// Solid volume moved to neighbouring cells by the bounding, m^3.
    pub moved_volume: f64,
    /// Wall seconds in the DEM sub-steps.
    pub dem_seconds: f64,
    /// Wall seconds in point location, mapping, bounding, interpolation, drag and the exchange
    /// fields, smoothing excluded.
    pub mapping_seconds: f64,
    /// Wall seconds in smoothing (eq. 14): the solid fraction, the fluid velocity the particles
    /// see, Ksl, KslUs and the explicit drag.
    pub smoothing_seconds: f64,
}

impl StepReport {
    /// The report of a step without particles.
    pub fn without_particles() -> Self {
        Self {
            particles: 0,
            sub_steps: 0,
            dem_time_step: 0.0,
            kinetic_energy: 0.0,
            mean_velocity: Vector3::zeros(),
            max_overlap_ratio: 0.0,
            drag_on_particles: Vector3::zeros(),
            exchange_integral: Vector3::zeros(),
            wall_force: Vector3::zeros(),
            momentum_mismatch: -1.0,
            void_fraction_min: 1.0,
            void_fraction_max: 1.0,
            moved_volume: 0.0,
            dem_seconds: 0.0,
            mapping_seconds: 0.0,
            smoothing_seconds: 0.0,
        }
    }
}
