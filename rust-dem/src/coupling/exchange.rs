//! The exchange fields of the implicit drag (eq. 13) and the momentum balance between phases.
//!
//! Ksl_j = sum_i w_ij beta_i / V_j (kg/m3/s) and (Ksl Us)_j = sum_i w_ij beta_i v_i / V_j
//! (kg/m2/s2); the fluid momentum equation gets `- fvm::Sp(Ksl, U) + KslUs`. The drag on
//! particle i is beta_i (u_i - v_i), u_i the fluid velocity seen by the particle.
//!
//! Newton's third law. sum_i beta_i (u_i - v_i) = sum_j V_j (Ksl_j U_j - (Ksl Us)_j) holds exactly
//! when u_i = sum_j w_ij U_j (interpolation `mappingWeights`). After smoothing Ksl and KslUs with
//! the operator S (A xi_s = V xi, A symmetric), it holds exactly when u_i = sum_j w_ij U~_j with U~
//! the fluid velocity smoothed by the same operator: sum_j V_j Ksl_s,j U_j = sum_j V_j Ksl_j U~_j
//! because V A^-1 is symmetric. [`momentum_balance`] computes both sides so the solver can assert
//! the balance each step, whatever interpolation it uses.

use nalgebra::Vector3;

use super::coupling_error::{CouplingError, CouplingResult};
use super::mesh::FoamMesh;
use super::void_fraction::ParticleCellWeights;

/// The per-cell exchange fields of the implicit drag.
#[derive(Debug, Clone, PartialEq)]
pub struct ExchangeFields {
    /// Ksl = sum_i w_ij beta_i / V_j (kg/m3/s).
    pub ksl: Vec<f64>,
    /// Ksl*Us = sum_i w_ij beta_i v_i / V_j (kg/m2/s2).
    pub ksl_us: Vec<Vector3<f64>>,
}

impl ExchangeFields {
    /// The solid velocity Us = KslUs / Ksl (m/s), zero where Ksl = 0.
    pub fn solid_velocity(&self) -> Vec<Vector3<f64>> {
        self.ksl.iter().zip(&self.ksl_us).map(|(k, kus)| if *k > 0.0 { kus / *k } else { Vector3::zeros() }).collect()
    }
}

/// Assembles Ksl and KslUs from per-particle beta (kg/s) and velocities (m/s) with weights w_ij.
pub fn assemble_exchange(
    mesh: &FoamMesh,
    weights: &ParticleCellWeights,
    beta: &[f64],
    particle_velocities: &[Vector3<f64>],
) -> CouplingResult<ExchangeFields> {
    let n_particles = weights.n_particles();
    for (what, got) in [("drag coefficients beta", beta.len()), ("particle velocities", particle_velocities.len())] {
        if got != n_particles {
            return Err(CouplingError::LengthMismatch { what: what.to_string(), got, expected: n_particles });
        }
    }
    let mut ksl = vec![0.0; mesh.n_cells()];
    let mut ksl_us = vec![Vector3::zeros(); mesh.n_cells()];
    for (particle, cell, weight) in weights.entries() {
        ksl[cell] += weight * beta[particle];
        ksl_us[cell] += weight * beta[particle] * particle_velocities[particle];
    }
    for (cell, volume) in mesh.cell_volumes().iter().enumerate() {
        ksl[cell] /= volume;
        ksl_us[cell] /= *volume;
    }
    Ok(ExchangeFields { ksl, ksl_us })
}

/// Drag force beta_i (u_i - v_i) (N) on every particle.
pub fn drag_forces(beta: &[f64], fluid_velocities: &[Vector3<f64>], particle_velocities: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    beta.iter()
        .zip(fluid_velocities.iter().zip(particle_velocities))
        .map(|(b, (u, v))| *b * (u - v))
        .collect()
}

/// Both sides of the drag momentum balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumBalance {
    /// sum_i F_drag,i: the force the fluid exerts on the particles (N).
    pub force_on_particles: Vector3<f64>,
    /// sum_j V_j (Ksl_j U_j - (Ksl Us)_j): minus the exchange source integrated over the mesh,
    /// i.e. the force the particles take from the fluid (N).
    pub exchange_integral: Vector3<f64>,
    /// |difference| / sum_i |F_drag,i| (0 when there is no drag at all).
    pub relative_mismatch: f64,
}

/// Compares the drag on the particles with the exchange term over the mesh (see module docs).
pub fn momentum_balance(
    mesh: &FoamMesh,
    exchange: &ExchangeFields,
    fluid_velocity: &[Vector3<f64>],
    particle_drag_forces: &[Vector3<f64>],
) -> CouplingResult<MomentumBalance> {
    if fluid_velocity.len() != mesh.n_cells() || exchange.ksl.len() != mesh.n_cells() {
        return Err(CouplingError::LengthMismatch {
            what: "fluid velocity / exchange fields".to_string(),
            got: fluid_velocity.len().min(exchange.ksl.len()),
            expected: mesh.n_cells(),
        });
    }
    let force_on_particles: Vector3<f64> = particle_drag_forces.iter().sum();
    let scale: f64 = particle_drag_forces.iter().map(|force| force.norm()).sum();
    let mut exchange_integral = Vector3::zeros();
    for cell in 0..mesh.n_cells() {
        exchange_integral += mesh.cell_volumes()[cell] * (exchange.ksl[cell] * fluid_velocity[cell] - exchange.ksl_us[cell]);
    }
    let difference = (force_on_particles - exchange_integral).norm();
    let relative_mismatch = if scale > 0.0 { difference / scale } else { difference };
    Ok(MomentumBalance { force_on_particles, exchange_integral, relative_mismatch })
}
