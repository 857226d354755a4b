//! Read access to a [`Simulation`] and the quantities one monitors: energies, momentum, the
//! largest overlap, memory. All sums run serially in storage order, so they are reproducible.

use nalgebra::Vector3;

use super::engine::Simulation;
use super::pair_forces::OverlapRecord;
use super::settings::DemSettings;
use crate::contact::{ContactModel, PairTable};
use crate::neighbour::NeighbourList;
use crate::particles::ParticleStore;

impl Simulation {
    /// The particle state (storage order changes at neighbour rebuilds; use `id`).
    pub fn particles(&self) -> &ParticleStore {
        &self.store
    }

    /// Mutable particle state, for the coupling (external forces) and tools. Changing positions
    /// by more than half the skin without [`Simulation::rebuild_neighbour_lists`] loses contacts.
    pub fn particles_mut(&mut self) -> &mut ParticleStore {
        // The prediction of the next drift assumed the state stays as the step left it.
        self.next_drift = None;
        // Radii or masses may change.
        self.uniform_spheres = None;
        &mut self.store
    }

    /// The walls.
    pub fn walls(&self) -> &crate::walls::Walls {
        &self.walls
    }

    /// Mutable walls (e.g. to change a velocity).
    pub fn walls_mut(&mut self) -> &mut crate::walls::Walls {
        // The wall candidate lists may no longer match the walls.
        self.wall_candidates.valid = false;
        &mut self.walls
    }

    /// The settings the run was built with.
    pub fn settings(&self) -> &DemSettings {
        &self.settings
    }

    /// The composed contact law.
    pub fn contact_model(&self) -> &ContactModel {
        &self.model
    }

    /// The material pair table.
    pub fn pair_table(&self) -> &PairTable {
        &self.table
    }

    /// Neighbour lists and contact history.
    pub fn neighbour_list(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// Forces a neighbour-list rebuild (and reorder) now, e.g. after moving particles by hand.
    pub fn rebuild_neighbour_lists(&mut self) {
        self.rebuild_neighbours_public();
    }

    /// Time step, s.
    pub fn time_step(&self) -> f64 {
        self.dt
    }

    /// Smallest Rayleigh time of the particles, s (paper eq. 17).
    pub fn rayleigh_time(&self) -> f64 {
        self.rayleigh_time
    }

    /// Sets the overlap / diameter above which the run stops (`blow_up_overlap`), e.g. a new
    /// value given for a restart. Must lie in (0, 1].
    pub fn set_overlap_limit(&mut self, limit: f64) -> crate::error::DemResult<()> {
        if !(limit > 0.0 && limit <= 1.0) {
            return Err(crate::error::DemError::InvalidEntry {
                entry: "blow_up_overlap".into(),
                value: format!("{limit}"),
                valid: "must lie in (0, 1] (fraction of the diameter, default 0.1)".into(),
            });
        }
        self.settings.blow_up_overlap = limit;
        Ok(())
    }

    /// Sets the time step (s), e.g. to sub-step a fluid step exactly. Must be finite and > 0; it
    /// is not limited to the Rayleigh time (the run stops with a blow-up error if it is unstable).
    pub fn set_time_step(&mut self, dt: f64) -> crate::error::DemResult<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(crate::error::DemError::InvalidEntry {
                entry: "time_step".into(),
                value: format!("{dt}"),
                valid: format!(
                    "must be a finite number > 0 s (Rayleigh time {:.4e} s)",
                    self.rayleigh_time
                ),
            });
        }
        if dt != self.dt {
            // The prediction of the next drift used the old step.
            self.next_drift = None;
        }
        self.dt = dt;
        Ok(())
    }

    /// Steps taken so far.
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of particles.
    pub fn particle_count(&self) -> usize {
        self.store.len()
    }

    /// Translational plus rotational kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        let s = &self.store;
        (0..s.len())
            .map(|i| {
                0.5 * s.mass[i] * s.velocity[i].norm_squared()
                    + 0.5 * s.inertia[i] * s.angular_velocity[i].norm_squared()
            })
            .sum()
    }

    /// Translational kinetic energy, J.
    pub fn translational_kinetic_energy(&self) -> f64 {
        let s = &self.store;
        (0..s.len())
            .map(|i| 0.5 * s.mass[i] * s.velocity[i].norm_squared())
            .sum()
    }

    /// Gravitational potential energy -sum m g . x, J (zero at the origin).
    pub fn potential_energy(&self) -> f64 {
        let s = &self.store;
        let g = self.settings.gravity;
        (0..s.len())
            .map(|i| -s.mass[i] * g.dot(&s.position[i]))
            .sum()
    }

    /// Elastic energy stored in the Hertz normal springs, sum 8/15 E* sqrt(R*) delta^{5/2} over
    /// particle pairs and wall contacts, J (the integral of the Hertz force; tangential spring
    /// energy is not included).
    pub fn normal_elastic_energy(&self) -> f64 {
        let s = &self.store;
        let mut energy = 0.0;
        let mut buffer = Vec::new();
        for i in 0..s.len() {
            for k in self.neighbours.range(i) {
                let j = self.neighbours.partner[k] as usize;
                let reach = s.radius[i] + s.radius[j];
                let overlap = reach - (s.position[i] - s.position[j]).norm();
                if overlap > 0.0 {
                    let e_star = self
                        .table
                        .pair(s.material[i], s.material[j])
                        .effective_youngs_modulus;
                    let r_star = s.radius[i] * s.radius[j] / reach;
                    energy += 8.0 / 15.0 * e_star * r_star.sqrt() * overlap.powf(2.5);
                }
            }
            super::wall_forces::for_each_wall_contact(
                &self.walls,
                &s.position[i],
                s.radius[i],
                &mut buffer,
                |c| {
                    let e_star = self
                        .table
                        .pair(s.material[i], c.material)
                        .effective_youngs_modulus;
                    energy += 8.0 / 15.0 * e_star * s.radius[i].sqrt() * c.overlap.powf(2.5);
                },
            );
        }
        energy
    }

    /// Total linear momentum sum m v, kg m/s.
    pub fn momentum(&self) -> Vector3<f64> {
        let s = &self.store;
        (0..s.len()).fold(Vector3::zeros(), |acc, i| acc + s.velocity[i] * s.mass[i])
    }

    /// Largest overlap over the last force evaluation, as a fraction of the (smaller) diameter.
    pub fn max_overlap_ratio(&self) -> f64 {
        self.last_overlap.ratio
    }

    /// Details of the largest overlap of the last force evaluation.
    pub fn max_overlap(&self) -> OverlapRecord {
        self.last_overlap
    }

    /// Wall-clock time per stage since construction (not saved in restarts), s.
    pub fn stage_times(&self) -> super::engine::StageTimes {
        self.stage_times
    }

    /// Sets all contact history (tangential and rolling springs, pairs and walls) to zero. Only
    /// for tests that show a result depends on the history.
    #[doc(hidden)]
    pub fn forget_contact_history_for_testing(&mut self) {
        self.neighbours
            .tangential
            .iter_mut()
            .for_each(|t| *t = Vector3::zeros());
        self.neighbours
            .rolling
            .iter_mut()
            .for_each(|t| *t = Vector3::zeros());
        self.wall_history.iter_mut().for_each(|w| w.clear());
    }

    /// Number of neighbour-list builds so far.
    pub fn neighbour_builds(&self) -> u64 {
        self.neighbours.builds
    }

    /// Bytes held by particle, neighbour and contact-history storage (from Vec capacities).
    pub fn memory_bytes(&self) -> usize {
        let walls: usize = self
            .wall_history
            .iter()
            .chain(self.wall_history_next_ref())
            .map(|v| v.capacity() * std::mem::size_of::<super::wall_forces::WallHistoryEntry>())
            .sum();
        self.store.memory_bytes()
            + self.neighbours.memory_bytes()
            + walls
            + self.wall_candidates.memory_bytes()
    }

    /// Bytes of the wall candidate lists (part of [`Simulation::memory_bytes`]) and the number
    /// of triangles they list.
    pub fn wall_candidate_memory(&self) -> (usize, usize) {
        (
            self.wall_candidates.memory_bytes(),
            self.wall_candidates.listed(),
        )
    }

    /// [`Simulation::memory_bytes`] divided by the number of particles.
    pub fn memory_bytes_per_particle(&self) -> f64 {
        self.memory_bytes() as f64 / self.store.len().max(1) as f64
    }
}
