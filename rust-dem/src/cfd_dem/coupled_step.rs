//! [`CfdDem`]: the particle side of one fluid step (docs/ARCHITECTURE.md section 6, steps 1-3).
//!
//! Force convention (model A, `coupling::drag`): the drag on particle i is beta_i (u_f - v_i);
//! the fluid gets the same force back, implicitly, through Ksl (U - Us) in its momentum equation.
//! The pressure-gradient and viscous-stress forces act on the particles only: the fluid equation
//! already carries eps grad p and div(eps tau), so they are not exchanged a second time.
//!
//! Newton's third law is exact by construction: the drag of step k + 1 uses the beta and mapping
//! weights the fluid's Ksl and Us of step k were built from (`lagged_exchange`), with the fluid
//! velocity solved for in step k; the balance is checked every twoWay step
//! ([`StepReport::momentum_mismatch`]). With an `interpolation` other than `mappingWeights` the
//! particles also see the lagged correction d (`MeshCoupling::seen_velocity_correction`), kept
//! with beta, and the fluid gets its reaction in `forceDensity`, so the balance stays exact. The
//! slip speed of the drag correlation is taken with the same velocity, |W U + d - v|.
//!
//! The fluid forces on the particles are frozen over the DEM sub-steps of one fluid step (the
//! fluid is frozen too); that is stable while dt_fluid is small against the particle relaxation
//! time m / beta, and it does not move the fixed point (terminal velocity, bed weight).

use std::time::Instant;

use nalgebra::Vector3;

use crate::coupling::drag::DragInput;
use crate::coupling::fluid_forces::{pressure_gradient_force, viscous_stress_force};
use crate::coupling::void_fraction::{sphere_volume, MappingResult, SphereAverage};
use crate::coupling::{FoamMesh, MappedParticles, MeshCoupling};
use crate::output::{ParticleFrame, VtpSeries};
use crate::simulation::Simulation;

use super::cfd_dem_error::{in_coupling, in_dem, CfdDemError, CfdDemResult};
use super::cfd_dem_settings::CfdDemSettings;
use super::fluid_force::FluidForce;
use super::lagged_exchange::LaggedExchange;
use super::setting_advice::SceneScales;
use super::step_report::StepReport;
use super::sub_steps::sub_step_count;
use super::wall_force::{fluid_impulse, total_momentum, wall_force_from_momentum};

/// The fluid's cell values the particles feel in one step (cell-ordered, SI units).
#[derive(Debug, Clone, Copy)]
pub struct FluidFields<'a> {
    /// Interstitial fluid velocity U, m/s.
    pub velocity: &'a [Vector3<f64>],
    /// U at the mesh points, m/s; needed by `interpolation cellPoint` only (else may be empty).
    pub point_velocity: &'a [Vector3<f64>],
    /// grad p of the total pressure, Pa/m.
    pub pressure_gradient: &'a [Vector3<f64>],
    /// div(tau), N/m^3.
    pub stress_divergence: &'a [Vector3<f64>],
    /// Fluid density, kg/m^3.
    pub density: &'a [f64],
    /// Dynamic viscosity, Pa s.
    pub viscosity: &'a [f64],
}

/// The exchange fields the step fills, cell-ordered; vectors as x y z per cell.
#[derive(Debug)]
pub struct ExchangeOutput<'a> {
    /// `voidfraction` (n), written when the mode maps the void fraction (twoWay, off).
    pub void_fraction: &'a mut [f64],
    /// `Ksl` (n), kg/(m^3 s).
    pub ksl: &'a mut [f64],
    /// `Us` (3n), m/s.
    pub us: &'a mut [f64],
    /// `forceDensity` (3n), N/m^3.
    pub force_density: &'a mut [f64],
}

/// The coupled particle side of a run: the DEM, the mesh coupling and the lagged exchange.
#[derive(Debug)]
pub struct CfdDem {
    pub(crate) simulation: Simulation,
    pub(crate) mesh_coupling: MeshCoupling,
    pub(crate) settings: CfdDemSettings,
    pub(crate) last: Option<LaggedExchange>,
    /// The cells binned for the drag's void fraction (with `dragAveragingRadius` > 0).
    pub(crate) drag_average: Option<SphereAverage>,
}

/// Weighted average of a cell field over the cells particle i maps into (None: outside the mesh).
fn at_particle<T>(mapping: &MappingResult, particle: usize, field: &[T], zero: T) -> Option<T>
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let (cells, weights) = mapping.weights.particle(particle);
    if cells.is_empty() {
        return None;
    }
    let (mut sum, mut total) = (zero, 0.0);
    for (&cell, &weight) in cells.iter().zip(weights) {
        sum = sum + field[cell] * weight;
        total += weight;
    }
    Some(sum * (1.0 / total))
}

/// The sum of the particles' external (fluid) forces, N.
fn external_force_sum(store: &crate::particles::ParticleStore) -> Vector3<f64> {
    if store.external_enabled {
        store.external_force.iter().sum()
    } else {
        Vector3::zeros()
    }
}

fn check_length(name: &str, actual: usize, expected: usize) -> CfdDemResult<()> {
    if actual == expected {
        Ok(())
    } else {
        Err(CfdDemError::Input(format!(
            "field '{name}' has {actual} values, expected {expected} for the mesh the coupling \
             was created with (has the mesh changed?)"
        )))
    }
}

impl CfdDem {
    /// Couples `simulation` to `mesh` with `settings` (checked here).
    pub fn new(
        settings: CfdDemSettings,
        simulation: Simulation,
        mesh: FoamMesh,
    ) -> CfdDemResult<Self> {
        settings.validate().map_err(CfdDemError::Input)?;
        let mesh_coupling =
            MeshCoupling::new(mesh, settings.mapping).map_err(in_coupling("coupling setup"))?;
        let drag_average = (settings.drag_averaging_radius > 0.0)
            .then(|| SphereAverage::new(mesh_coupling.mesh()));
        let mut cfd_dem = Self {
            simulation,
            mesh_coupling,
            settings,
            last: None,
            drag_average,
        };
        cfd_dem.simulation.particles_mut().enable_external_forces();
        Ok(cfd_dem)
    }

    /// The DEM engine.
    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }
    /// The settings in use.
    pub fn settings(&self) -> &CfdDemSettings {
        &self.settings
    }
    /// The number of particles.
    pub fn particle_count(&self) -> usize {
        self.simulation.particle_count()
    }
    /// The number of mesh cells.
    pub fn n_cells(&self) -> usize {
        self.mesh_coupling.mesh().n_cells()
    }

    /// Start-up advice on the settings for this mesh and these particles (see
    /// [`setting_advice`](super::setting_advice)); empty when there is nothing to say.
    pub fn setting_advice(&self) -> Vec<String> {
        let radii = &self.simulation.particles().radius;
        SceneScales::of(self.mesh_coupling.mesh().cell_volumes(), radii)
            .map_or_else(Vec::new, |scales| {
                super::setting_advice(&self.settings, self.simulation.settings(), &scales)
            })
    }

    /// The particles whose centre lies in no cell of the mesh (indices, in order): an initial
    /// fill must have none.
    pub fn particles_outside_mesh(&self) -> CfdDemResult<Vec<usize>> {
        let mapped = self.map()?;
        Ok(mapped
            .mapping
            .centre_cells
            .iter()
            .enumerate()
            .filter_map(|(i, cell)| cell.is_none().then_some(i))
            .collect())
    }

    /// Maps the particles where they are now: mapping, smoothing, bounding.
    pub(crate) fn map(&self) -> CfdDemResult<MappedParticles> {
        let store = self.simulation.particles();
        let hints = vec![None; store.len()];
        self.mesh_coupling
            .map_particles(&store.position, &store.radius, &hints)
            .map_err(in_coupling("mapping the particles to the mesh"))
    }

    /// Wall seconds the smoothing operator has spent so far (0 without smoothing); differences of
    /// it are the `smoothing_seconds` of a step, whichever field was smoothed where.
    fn smoothing_clock(&self) -> f64 {
        self.mesh_coupling
            .smoothing()
            .map_or(0.0, |operator| operator.busy_seconds())
    }

    /// The cell velocities the balanced particle velocity is built from (U smoothed like Ksl, or
    /// U itself): computed once per fluid step, as U is frozen over it.
    fn seen_cell_velocity<'u>(
        &self,
        u: &'u [Vector3<f64>],
    ) -> CfdDemResult<std::borrow::Cow<'u, [Vector3<f64>]>> {
        Ok(match self.mesh_coupling.seen_cell_velocity(u) {
            Ok(Some(smoothed)) => std::borrow::Cow::Owned(smoothed),
            Ok(None) => std::borrow::Cow::Borrowed(u),
            Err(error) => return Err(in_coupling("fluid velocity at the particles")(error)),
        })
    }

    /// The void fraction of the particles where they are now (mapping, smoothing, bounding),
    /// for the fluid's first step: written into `void_fraction` (n cells) when the mode maps it
    /// (twoWay, off); a oneWay fluid keeps its own. Returns the mapped field either way.
    pub fn initial_void_fraction(&self, void_fraction: &mut [f64]) -> CfdDemResult<Vec<f64>> {
        check_length("voidfraction", void_fraction.len(), self.n_cells())?;
        let mapped = self.map()?;
        if self.settings.mode.maps_void_fraction() {
            void_fraction.copy_from_slice(&mapped.void_fraction);
        }
        Ok(mapped.void_fraction)
    }

    /// The fluid velocity each particle sees, the balanced W U plus `correction` (empty: none);
    /// `seen_cells` from [`Self::seen_cell_velocity`].
    fn seen_velocity(
        &self,
        mapped: &MappedParticles,
        seen_cells: &[Vector3<f64>],
        correction: &[Vector3<f64>],
    ) -> CfdDemResult<Vec<Vector3<f64>>> {
        let mut seen = self
            .mesh_coupling
            .fluid_velocity_at_particles_from(mapped, seen_cells)
            .map_err(in_coupling("fluid velocity at the particles"))?;
        for (velocity, d) in seen.iter_mut().zip(correction) {
            *velocity += d;
        }
        Ok(seen)
    }

    /// The new lagged correction of `interpolation` (empty for mappingWeights) and the velocity
    /// the particles see with it, from one evaluation of the balanced velocity.
    fn correction_and_seen(
        &self,
        mapped: &MappedParticles,
        fluid: &FluidFields,
        seen_cells: &[Vector3<f64>],
    ) -> CfdDemResult<(Vec<Vector3<f64>>, Vec<Vector3<f64>>)> {
        let mut seen = self.seen_velocity(mapped, seen_cells, &[])?;
        let correction = self
            .mesh_coupling
            .seen_velocity_correction(
                mapped,
                &self.simulation.particles().position,
                fluid.velocity,
                fluid.point_velocity,
                &seen,
            )
            .map_err(in_coupling("fluid velocity at the particles"))?;
        for (velocity, d) in seen.iter_mut().zip(&correction) {
            *velocity += d;
        }
        Ok((correction, seen))
    }

    /// beta of every particle from the mapped eps (at the particle, or averaged around it with
    /// `dragAveragingRadius`), the fluid's rho, mu and the velocity the particles see (0 outside
    /// the mesh).
    fn beta(
        &self,
        mapped: &MappedParticles,
        seen: &[Vector3<f64>],
        fluid: &FluidFields,
    ) -> CfdDemResult<Vec<f64>> {
        let store = self.simulation.particles();
        let mut beta = vec![0.0; store.len()];
        for i in 0..store.len() {
            let m = &mapped.mapping;
            let (Some(eps), Some(rho_f), Some(mu_f)) = (
                at_particle(m, i, &mapped.void_fraction, 0.0),
                at_particle(m, i, fluid.density, 0.0),
                at_particle(m, i, fluid.viscosity, 0.0),
            ) else {
                continue;
            };
            let eps = self.drag_average.as_ref().map_or(eps, |average| {
                let radius = self.settings.drag_averaging_radius * 2.0 * store.radius[i];
                average
                    .average(&store.position[i], radius, &mapped.void_fraction)
                    .unwrap_or(eps)
            });
            // A parcel of coarse graining k: k^3 real particles of diameter d / k, each with
            // the drag of its own Reynolds number.
            let k = self.settings.coarse_graining;
            let input = DragInput {
                diameter: 2.0 * store.radius[i] / k,
                void_fraction: eps.min(1.0),
                fluid_density: rho_f,
                fluid_viscosity: mu_f,
                slip_speed: (seen[i] - store.velocity[i]).norm(),
            };
            beta[i] = k
                * k
                * k
                * self
                    .settings
                    .drag
                    .beta(&input, store.id[i] as usize)
                    .map_err(in_coupling("drag"))?;
        }
        Ok(beta)
    }

    /// The mapping, beta and correction the fluid's exchange fields of the last step were built
    /// from; computed now when there are none (the first step, or a changed particle count).
    fn lagged_exchange(
        &mut self,
        fluid: &FluidFields,
        seen_cells: &[Vector3<f64>],
    ) -> CfdDemResult<LaggedExchange> {
        let n = self.particle_count();
        match self.last.take() {
            Some(last) if last.beta.len() == n => Ok(last),
            _ => {
                let mapped = self.map()?;
                let (correction, seen) = self.correction_and_seen(&mapped, fluid, seen_cells)?;
                let beta = self.beta(&mapped, &seen, fluid)?;
                Ok(LaggedExchange {
                    mapped,
                    beta,
                    correction,
                })
            }
        }
    }

    /// Step 1: the fluid forces on the particles, frozen over the sub-steps, set as their
    /// external forces. Returns the drag sum, the exchange integral and the mismatch (-1 when
    /// not twoWay).
    fn set_fluid_forces(
        &mut self,
        fluid: &FluidFields,
        seen_cells: &[Vector3<f64>],
    ) -> CfdDemResult<(Vector3<f64>, Vector3<f64>, f64)> {
        let LaggedExchange {
            mapped,
            beta,
            correction,
        } = self.lagged_exchange(fluid, seen_cells)?;
        let fluid_velocity = self.seen_velocity(&mapped, seen_cells, &correction)?;
        let store = self.simulation.particles();
        let n = store.len();
        let drag: Vec<Vector3<f64>> = (0..n)
            .map(|i| (fluid_velocity[i] - store.velocity[i]) * beta[i])
            .collect();
        let (drag_sum, exchange_integral, mismatch) =
            if self.settings.mode == super::CouplingMode::TwoWay {
                let fields = self
                    .mesh_coupling
                    .exchange_fields(&mapped, &beta, &store.velocity, &correction)
                    .map_err(in_coupling("exchange fields"))?;
                let balance = self
                    .mesh_coupling
                    .momentum_balance(&fields, fluid.velocity, &drag)
                    .map_err(in_coupling("momentum balance"))?;
                (
                    balance.force_on_particles,
                    balance.exchange_integral,
                    balance.relative_mismatch,
                )
            } else {
                (drag.iter().sum(), Vector3::zeros(), -1.0)
            };
        let pressure_gradient = self.settings.has_force(FluidForce::PressureGradient);
        let viscous_stress = self.settings.has_force(FluidForce::ViscousStress);
        let mut external = drag;
        for (i, force) in external.iter_mut().enumerate() {
            let volume = sphere_volume(store.radius[i]);
            if pressure_gradient {
                let zero = Vector3::zeros();
                if let Some(g) = at_particle(&mapped.mapping, i, fluid.pressure_gradient, zero) {
                    *force += pressure_gradient_force(volume, &g);
                }
            }
            if viscous_stress {
                let zero = Vector3::zeros();
                if let Some(t) = at_particle(&mapped.mapping, i, fluid.stress_divergence, zero) {
                    *force += viscous_stress_force(volume, &t);
                }
            }
        }
        let store = self.simulation.particles_mut();
        store.enable_external_forces();
        store.external_force.copy_from_slice(&external);
        Ok((drag_sum, exchange_integral, mismatch))
    }

    /// One fluid step of `dt_fluid` s: fluid forces on the particles from `fluid`, the DEM
    /// sub-steps (eq. 17), then mapping, smoothing, bounding and the exchange fields at the new
    /// positions, written into `out` (Ksl, Us and forceDensity stay zero unless twoWay; the void
    /// fraction is written when the mode maps it).
    pub fn step(
        &mut self,
        dt_fluid: f64,
        fluid: &FluidFields,
        out: &mut ExchangeOutput,
    ) -> CfdDemResult<StepReport> {
        let n = self.n_cells();
        for (name, len, expected) in [
            ("U", fluid.velocity.len(), n),
            ("grad(p)", fluid.pressure_gradient.len(), n),
            ("div(tau)", fluid.stress_divergence.len(), n),
            ("rho", fluid.density.len(), n),
            ("mu", fluid.viscosity.len(), n),
            ("voidfraction", out.void_fraction.len(), n),
            ("Ksl", out.ksl.len(), n),
            ("Us", out.us.len(), 3 * n),
            ("forceDensity", out.force_density.len(), 3 * n),
        ] {
            check_length(name, len, expected)?;
        }
        if !(dt_fluid.is_finite() && dt_fluid > 0.0) {
            return Err(CfdDemError::Input(format!(
                "fluid time step {dt_fluid} s is not > 0"
            )));
        }
        let mode = self.settings.mode;
        let smoothing_start = self.smoothing_clock();

        // 1. Fluid forces on the particles, frozen over the sub-steps.
        let clock = Instant::now();
        let seen_cells = if mode.fluid_forces_on_particles() {
            self.seen_cell_velocity(fluid.velocity)?
        } else {
            std::borrow::Cow::Borrowed(fluid.velocity)
        };
        let n_particles = self.particle_count();
        let (mut drag_sum, mut exchange_integral, mut mismatch) =
            (Vector3::zeros(), Vector3::zeros(), -1.0);
        // The first half kick of the sub-steps still uses the forces of the last evaluation,
        // which hold the last step's fluid forces (see `wall_force`).
        let previous_fluid_force = external_force_sum(self.simulation.particles());
        if mode.fluid_forces_on_particles() && n_particles > 0 {
            (drag_sum, exchange_integral, mismatch) = self.set_fluid_forces(fluid, &seen_cells)?;
        }
        let mut coupling_seconds = clock.elapsed().as_secs_f64();

        // 2. DEM sub-steps with the fluid frozen.
        let clock = Instant::now();
        let sub_steps = sub_step_count(
            dt_fluid,
            self.settings.dem_time_step_fraction,
            self.simulation.rayleigh_time(),
        );
        let dem_time_step = dt_fluid / sub_steps as f64;
        let store = self.simulation.particles();
        let momentum_before = total_momentum(&store.mass, &store.velocity);
        let fluid_force = external_force_sum(store);
        let weight: Vector3<f64> =
            store.mass.iter().sum::<f64>() * self.simulation.settings().gravity;
        if n_particles > 0 {
            self.simulation
                .set_time_step(dem_time_step)
                .map_err(in_dem("DEM"))?;
            self.simulation
                .run(sub_steps as u64)
                .map_err(in_dem("DEM"))?;
        }
        let store = self.simulation.particles();
        let momentum_after = total_momentum(&store.mass, &store.velocity);
        let fluid_impulse =
            fluid_impulse(previous_fluid_force, fluid_force, dt_fluid, dem_time_step);
        let wall_force = wall_force_from_momentum(
            momentum_before,
            momentum_after,
            dt_fluid,
            fluid_impulse,
            weight,
        );
        let total_mass: f64 = store.mass.iter().sum();
        let mean_velocity = if total_mass > 0.0 {
            momentum_after / total_mass
        } else {
            Vector3::zeros()
        };
        let dem_seconds = clock.elapsed().as_secs_f64();

        // 3. Mapping, smoothing, bounding and the exchange fields at the new positions.
        let clock = Instant::now();
        let mapped = self.map()?;
        out.ksl.fill(0.0);
        out.us.fill(0.0);
        out.force_density.fill(0.0);
        if mode.maps_void_fraction() {
            out.void_fraction.copy_from_slice(&mapped.void_fraction);
        }
        // Read before `mapped` moves into the lagged exchange below (no copy of the weights).
        let (eps_min, eps_max) = mapped
            .void_fraction
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &e| {
                (lo.min(e), hi.max(e))
            });
        let moved_volume = mapped.bounding.moved_volume;
        if mode.fluid_forces_on_particles() {
            let (correction, seen) = self.correction_and_seen(&mapped, fluid, &seen_cells)?;
            let beta = self.beta(&mapped, &seen, fluid)?;
            if mode == super::CouplingMode::TwoWay {
                let fields = self
                    .mesh_coupling
                    .exchange_fields(
                        &mapped,
                        &beta,
                        &self.simulation.particles().velocity,
                        &correction,
                    )
                    .map_err(in_coupling("exchange fields"))?;
                out.ksl.copy_from_slice(&fields.ksl);
                for (cell, velocity) in fields.solid_velocity().iter().enumerate() {
                    out.us[3 * cell..3 * cell + 3].copy_from_slice(velocity.as_slice());
                }
                for (cell, force) in fields.explicit_force.iter().enumerate() {
                    out.force_density[3 * cell..3 * cell + 3].copy_from_slice(force.as_slice());
                }
            }
            self.last = Some(LaggedExchange {
                mapped,
                beta,
                correction,
            });
        }
        coupling_seconds += clock.elapsed().as_secs_f64();
        // Every smoothing of the step (solid fraction, U, Ksl, KslUs, explicit drag) is counted
        // as smoothing, the rest of steps 1 and 3 as mapping.
        let smoothing_seconds = self.smoothing_clock() - smoothing_start;
        let mapping_seconds = (coupling_seconds - smoothing_seconds).max(0.0);
        Ok(StepReport {
            particles: n_particles,
            sub_steps,
            dem_time_step,
            kinetic_energy: self.simulation.kinetic_energy(),
            mean_velocity,
            max_overlap_ratio: self.simulation.max_overlap_ratio(),
            drag_on_particles: drag_sum,
            exchange_integral,
            wall_force,
            momentum_mismatch: mismatch,
            void_fraction_min: eps_min,
            void_fraction_max: eps_max,
            moved_volume,
            dem_seconds,
            mapping_seconds,
            smoothing_seconds,
        })
    }

    /// Appends the particles at `time` (s) to the VTP series `<directory>/particles.vtp.series`.
    pub fn write_frame(&self, time: f64, directory: &std::path::Path) -> CfdDemResult<()> {
        let store = self.simulation.particles();
        let diameters: Vec<f64> = store.radius.iter().map(|r| 2.0 * r).collect();
        let frame = ParticleFrame {
            time,
            positions: &store.position,
            ids: &store.id,
            diameters: &diameters,
            velocities: &store.velocity,
            angular_velocities: &store.angular_velocity,
            forces: &store.force,
            extra_scalars: &[],
            extra_vectors: &[],
        };
        let mut series =
            VtpSeries::open(directory, "particles").map_err(in_dem("particle output"))?;
        series.write(&frame).map_err(in_dem("particle output"))?;
        Ok(())
    }
}
