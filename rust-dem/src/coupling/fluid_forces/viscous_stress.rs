//! Viscous-stress force on a particle, f = V_p div(tau) (eq. 12).
//!
//! `div tau` (N/m3) at the particle, e.g. fvc::div(mu (grad U + grad U^T)) on the C++ side. In
//! model A this force acts on the particle only and is not put into the exchange term.

use nalgebra::Vector3;

/// V_p div(tau) (N) for particle volume (m3) and stress divergence (N/m3).
pub fn viscous_stress_force(particle_volume: f64, stress_divergence: &Vector3<f64>) -> Vector3<f64> {
    particle_volume * stress_divergence
}

/// The force for every particle; slices of equal length (a shorter one truncates the output).
pub fn viscous_stress_forces(particle_volumes: &[f64], stress_divergences: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    particle_volumes.iter().zip(stress_divergences).map(|(volume, divergence)| viscous_stress_force(*volume, divergence)).collect()
}
