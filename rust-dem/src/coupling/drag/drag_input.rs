//! What every drag correlation gets per particle, and the convention of its result.
//!
//! Convention (all correlations): the drag force on particle i is F_i = beta_i (u_f - v_p), with
//! beta_i in kg/s, u_f the interstitial (not superficial) fluid velocity at the particle and v_p
//! the particle velocity. This is the force of "model A" (set II of Zhou et al. 2010): the
//! pressure-gradient force -V_p grad p is a separate force on the particle and is not contained in
//! beta. Each correlation file says how its Reynolds number and voidage function are defined.

/// Per-particle inputs of a drag correlation (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragInput {
    /// Particle diameter d (m).
    pub diameter: f64,
    /// Void fraction eps at the particle (dimensionless, 0 < eps <= 1).
    pub void_fraction: f64,
    /// Fluid density rho_f (kg/m3).
    pub fluid_density: f64,
    /// Fluid dynamic viscosity mu_f (Pa s).
    pub fluid_viscosity: f64,
    /// Slip speed |u_f - v_p| (m/s).
    pub slip_speed: f64,
}

impl DragInput {
    /// Particle Reynolds number on the slip speed, rho_f d |u_f - v_p| / mu_f (no eps factor).
    pub fn slip_reynolds(&self) -> f64 {
        self.fluid_density * self.diameter * self.slip_speed / self.fluid_viscosity
    }

    /// Particle volume pi d^3 / 6 (m3).
    pub fn particle_volume(&self) -> f64 {
        std::f64::consts::PI * self.diameter.powi(3) / 6.0
    }
}
