//! Fluid forces on particles other than drag (eq. 12): pressure gradient and viscous stress.
//! Surface tension on particles at the interface is not implemented yet.

mod pressure_gradient;
mod viscous_stress;

pub use pressure_gradient::{pressure_gradient_force, pressure_gradient_forces};
pub use viscous_stress::{viscous_stress_force, viscous_stress_forces};
