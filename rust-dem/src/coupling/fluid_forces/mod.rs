//! Fluid forces on particles other than drag (eq. 12): pressure gradient, viscous stress and the
//! (optional) continuum-surface-force surface tension at the interface.

mod pressure_gradient;
mod surface_tension;
mod viscous_stress;

pub use pressure_gradient::{pressure_gradient_force, pressure_gradient_forces};
pub use surface_tension::{surface_tension_force, surface_tension_forces};
pub use viscous_stress::{viscous_stress_force, viscous_stress_forces};
