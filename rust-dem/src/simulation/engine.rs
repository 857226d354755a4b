//! The DEM step loop: [`Simulation`] owns the particles, walls, contact law and neighbour lists
//! and advances them with velocity Verlet.
//!
//! One step: half kick and drift in one pass (walls move too), neighbour rebuild if some particle
//! or wall moved more than half the skin, contact forces (particle pairs over the half list with
//! exact Newton's third law, then walls) in two phases of chunk tasks, the final half kick of each
//! chunk inside the second phase as soon as its forces are complete, stability checks.
//!
//! Parallel force pass without atomics: phase 0 runs the even chunks, phase 1 the odd ones; a
//! task owns (as disjoint `&mut` slices, so the compiler checks it) the force, torque and
//! velocity entries of its chunk and the next one, which hold every partner of its pairs (see
//! [`crate::neighbour`]). The split depends only on the particles, never on the thread count. Forces are summed in an order fixed by the
//! storage order and the chunking, which depends only on the particles, so a run gives the same
//! bits with any number of threads and from run to run.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::pair_forces::{OverlapRecord, PairPass, ParticleView};
use super::settings::DemSettings;
use super::wall_forces::{describe_wall, for_each_wall_contact, wall_speed, WallHistoryEntry, WallPass};
use crate::contact::{ContactModel, PairTable, RollingModel};
use crate::error::{DemError, DemResult};
use crate::init::InitialParticle;
use crate::integrate::time_step::minimum_rayleigh_time;
use crate::integrate::kick_drift;
#[cfg(feature = "parallel")]
use crate::integrate::use_threads;
use crate::neighbour::NeighbourList;
use crate::particles::ParticleStore;
use crate::walls::Walls;

/// A soft-sphere DEM simulation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    pub(crate) settings: DemSettings,
    pub(crate) model: ContactModel,
    pub(crate) table: PairTable,
    pub(crate) store: ParticleStore,
    pub(crate) walls: Walls,
    pub(crate) neighbours: NeighbourList,
    /// Wall contact history per force chunk (same chunks as `neighbours.chunk_start`).
    pub(crate) wall_history: Vec<Vec<WallHistoryEntry>>,
    #[serde(skip)]
    wall_history_next: Vec<Vec<WallHistoryEntry>>,
    pub(crate) dt: f64,
    pub(crate) rayleigh_time: f64,
    pub(crate) step: u64,
    pub(crate) time: f64,
    pub(crate) last_overlap: OverlapRecord,
    /// One bit per particle: within the skin of a wall at the last neighbour build.
    pub(crate) near_wall: Vec<u64>,
    /// Largest distance any wall has moved since the last neighbour build, m.
    pub(crate) wall_travel: f64,
    #[serde(skip)]
    pub(crate) stage_times: StageTimes,
}

/// Wall-clock time spent in each stage of the step loop since the simulation was built, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Half kicks, drift and wall motion.
    pub integration: f64,
    /// Neighbour-list rebuilds (reorder included).
    pub neighbour_search: f64,
    /// Particle-particle and particle-wall forces.
    pub forces: f64,
}

/// One task of a force phase: a chunk and the mutable data it may write.
struct ChunkTask<'a> {
    chunk: usize,
    /// Only the final half kick of chunk 0 (which no phase-1 task covers).
    kick_only: bool,
    base: usize,
    velocity: &'a mut [Vector3<f64>],
    angular_velocity: &'a mut [Vector3<f64>],
    force: &'a mut [Vector3<f64>],
    torque: &'a mut [Vector3<f64>],
    tangential: &'a mut [Vector3<f64>],
    rolling: &'a mut [Vector3<f64>],
    wall_old: &'a [WallHistoryEntry],
    wall_new: &'a mut Vec<WallHistoryEntry>,
    /// Phase 0 tasks first set their force/torque range to the external values (or zero); the
    /// phase-0 ranges cover every particle exactly once.
    external_force: &'a [Vector3<f64>],
    external_torque: &'a [Vector3<f64>],
}

impl Simulation {
    /// Builds a simulation from settings, initial particles (stable id = position in the slice)
    /// and walls. Checks the settings, the materials, every particle, initial overlaps between
    /// particles and with the walls; each problem is an error naming the entry or particle.
    /// Computes the initial forces, so the first [`Simulation::step`] is a full Verlet step.
    pub fn new(settings: DemSettings, particles: &[InitialParticle], walls: Walls) -> DemResult<Self> {
        let model = ContactModel::from_names(&settings.normal_model, &settings.tangential_model, &settings.rolling_model)?
            .with_rolling_damping_ratio(settings.rolling_damping_ratio)?;
        let damping = crate::contact::RestitutionDamping::from_name(&settings.restitution_damping)?;
        let table = PairTable::with_damping(&settings.materials, damping)?;
        walls.validate_materials(settings.materials.len())?;
        check_settings(&settings)?;
        let mut store = ParticleStore::default();
        for (index, p) in particles.iter().enumerate() {
            let id = index as u64;
            let bad = |entry: &str, value: String, valid: &str| DemError::InvalidParticle {
                id,
                entry: entry.into(),
                value,
                valid: valid.into(),
            };
            if !(p.radius.is_finite() && p.radius > 0.0) {
                return Err(bad("diameter", format!("{} m", 2.0 * p.radius), "must be a finite number > 0 m"));
            }
            if !p.position.iter().all(|x| x.is_finite()) {
                return Err(bad("position", format!("{:?}", p.position.as_slice()), "must be finite (m)"));
            }
            if !p.velocity.iter().all(|x| x.is_finite()) {
                return Err(bad("velocity", format!("{:?}", p.velocity.as_slice()), "must be finite (m/s)"));
            }
            let material = settings.materials.get(p.material as usize).ok_or_else(|| {
                bad(
                    "material",
                    p.material.to_string(),
                    &format!("must be a material index below {}", settings.materials.len()),
                )
            })?;
            store.push_sphere(id, p.position, p.velocity, p.radius, material.density, p.material);
        }
        if particles.is_empty() {
            return Err(DemError::InvalidEntry {
                entry: "particles".into(),
                value: "none".into(),
                valid: "at least one particle is needed".into(),
            });
        }
        let rayleigh_time = minimum_rayleigh_time(&store.radius, &store.material, &settings.materials)?;
        let dt = settings.time_step.time_step(rayleigh_time)?;
        let largest_diameter = 2.0 * store.radius.iter().cloned().fold(0.0, f64::max);
        let skin = settings.skin.unwrap_or(0.1 * largest_diameter);
        if !(skin.is_finite() && skin > 0.0) {
            return Err(DemError::InvalidEntry {
                entry: "skin".into(),
                value: format!("{skin}"),
                valid: "must be a finite number > 0 m (default 0.1 x the largest diameter)".into(),
            });
        }
        let keep_rolling = model.rolling == RollingModel::Epsd;
        let mut simulation = Self {
            settings,
            model,
            table,
            store,
            walls,
            neighbours: NeighbourList::new(skin, keep_rolling),
            wall_history: Vec::new(),
            wall_history_next: Vec::new(),
            dt,
            rayleigh_time,
            step: 0,
            time: 0.0,
            last_overlap: OverlapRecord::default(),
            near_wall: Vec::new(),
            wall_travel: 0.0,
            stage_times: StageTimes::default(),
        };
        simulation.rebuild_neighbours();
        simulation.check_initial_overlaps()?;
        simulation.compute_forces(None);
        simulation.store.shrink_to_fit();
        Ok(simulation)
    }

    fn check_initial_overlaps(&self) -> DemResult<()> {
        let s = &self.store;
        let tolerance = self.settings.initial_overlap_tolerance;
        for i in 0..s.len() {
            for k in self.neighbours.range(i) {
                let j = self.neighbours.partner[k] as usize;
                let overlap = s.radius[i] + s.radius[j] - (s.position[i] - s.position[j]).norm();
                let ratio = overlap / (2.0 * s.radius[i].min(s.radius[j]));
                if ratio > tolerance {
                    let (id_a, id_b) = (s.id[i].min(s.id[j]), s.id[i].max(s.id[j]));
                    return Err(DemError::InitialOverlap { id_a, id_b, overlap, ratio, tolerance });
                }
            }
        }
        let mut buffer = Vec::new();
        for i in 0..s.len() {
            if let Some((plane, distance)) = self.walls.plane_behind(&s.position[i]) {
                return Err(DemError::OutsideWall {
                    id: s.id[i],
                    wall: describe_wall(&self.walls, plane),
                    penetration: s.radius[i] - distance,
                    ratio: (s.radius[i] - distance) / (2.0 * s.radius[i]),
                    tolerance,
                });
            }
            let mut worst: Option<(f64, u64)> = None;
            for_each_wall_contact(&self.walls, &s.position[i], s.radius[i], &mut buffer, |contact| {
                if worst.map_or(true, |(o, _)| contact.overlap > o) {
                    worst = Some((contact.overlap, contact.feature));
                }
            });
            if let Some((penetration, feature)) = worst {
                let ratio = penetration / (2.0 * s.radius[i]);
                if ratio > tolerance {
                    return Err(DemError::OutsideWall {
                        id: s.id[i],
                        wall: describe_wall(&self.walls, (feature >> 32) as usize),
                        penetration,
                        ratio,
                        tolerance,
                    });
                }
            }
        }
        Ok(())
    }

    /// Advances one time step. Stops with [`DemError::BlowUp`] (naming the particle, the step
    /// and the likely cause) when an overlap exceeds `blow_up_overlap` of a diameter or a value
    /// becomes non-finite; the state is then left as it was detected.
    pub fn step(&mut self) -> DemResult<()> {
        let half_dt = 0.5 * self.dt;
        let gravity = self.settings.gravity;
        let clock = std::time::Instant::now();
        let report = kick_drift(&mut self.store, half_dt, self.dt, gravity, &self.neighbours.reference);
        self.walls.advance(self.dt);
        self.wall_travel += self.max_wall_speed() * self.dt;
        self.step += 1;
        self.time += self.dt;
        if !report.all_finite {
            return Err(self.non_finite_error());
        }
        let mut clock2 = std::time::Instant::now();
        self.stage_times.integration += (clock2 - clock).as_secs_f64();
        let trigger = self.neighbours.trigger_distance;
        if report.max_displacement_squared > trigger * trigger || self.wall_travel > trigger {
            self.rebuild_neighbours();
            let now = std::time::Instant::now();
            self.stage_times.neighbour_search += (now - clock2).as_secs_f64();
            clock2 = now;
        }
        // The final half kick runs inside the force pass, chunk by chunk as forces complete.
        let finite = self.compute_forces(Some((half_dt, gravity)));
        self.stage_times.forces += clock2.elapsed().as_secs_f64();
        if !finite {
            return Err(self.non_finite_error());
        }
        if self.last_overlap.ratio > self.settings.blow_up_overlap {
            return Err(self.overlap_error());
        }
        Ok(())
    }

    /// Runs `steps` steps (stops at the first error).
    pub fn run(&mut self, steps: u64) -> DemResult<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Recreates what a restart file does not hold (scratch buffers, timers).
    pub(crate) fn after_restart_load(&mut self) {
        let chunks = self.neighbours.chunk_start.len().saturating_sub(1);
        self.wall_history.resize(chunks, Vec::new());
        self.wall_history_next = vec![Vec::new(); chunks];
        self.stage_times = StageTimes::default();
    }

    pub(crate) fn rebuild_neighbours_public(&mut self) {
        self.rebuild_neighbours();
    }

    pub(crate) fn wall_history_next_ref(&self) -> &[Vec<WallHistoryEntry>] {
        &self.wall_history_next
    }

    fn max_wall_speed(&self) -> f64 {
        let planes = self.walls.planes.iter().map(|p| p.velocity.norm());
        let meshes = self.walls.meshes.iter().map(|m| m.velocity.norm());
        planes.chain(meshes).fold(0.0, f64::max)
    }

    fn rebuild_neighbours(&mut self) {
        self.neighbours.rebuild(&mut self.store);
        // Particles within the skin of a wall (a particle and a wall each move less than half
        // the skin before the next rebuild, so no other particle can reach a wall until then).
        let n = self.store.len();
        self.near_wall.clear();
        self.near_wall.resize(n.div_ceil(64), 0);
        self.wall_travel = 0.0;
        if !self.walls.is_empty() {
            let mut buffer = Vec::new();
            let skin = self.neighbours.skin;
            for i in 0..n {
                self.walls.contacts(&self.store.position[i], self.store.radius[i] + skin, &mut buffer);
                if !buffer.is_empty() {
                    self.near_wall[i / 64] |= 1 << (i % 64);
                }
            }
        }
        // Carry the wall history through the reorder and into the new chunks.
        let old_to_new = self.neighbours.last_old_to_new();
        let mut all: Vec<WallHistoryEntry> = self.wall_history.drain(..).flatten().collect();
        for entry in &mut all {
            entry.particle = old_to_new[entry.particle as usize];
        }
        all.sort_unstable_by_key(|e| (e.particle, e.feature));
        let chunks = self.neighbours.chunk_start.len() - 1;
        self.wall_history = vec![Vec::new(); chunks];
        self.wall_history_next = vec![Vec::new(); chunks];
        let mut c = 0;
        for entry in all {
            while entry.particle >= self.neighbours.chunk_start[c + 1] {
                c += 1;
            }
            self.wall_history[c].push(entry);
        }
        self.neighbours.release_scratch();
    }

    /// Evaluates all contact forces and torques (plus the external ones) at the current state
    /// and, with `kick = Some((half_dt, gravity))`, applies the final half kick of the step to each
    /// chunk as soon as its forces are complete. Returns false if a kicked velocity is not finite.
    fn compute_forces(&mut self, kick: Option<(f64, Vector3<f64>)>) -> bool {
        let ParticleStore {
            position,
            velocity,
            angular_velocity,
            radius,
            mass,
            inertia,
            force,
            torque,
            id,
            material,
            external_force,
            external_torque,
            ..
        } = &mut self.store;
        let (external_force, external_torque) = (&external_force[..], &external_torque[..]);
        let (mass_all, inertia_all) = (&mass[..], &inertia[..]);
        let particles = ParticleView {
            position,
            radius,
            mass,
            inertia,
            id,
            material,
        };
        let neighbours = &mut self.neighbours;
        let pair_pass = PairPass {
            particles,
            offsets: &neighbours.offsets,
            partner: &neighbours.partner,
            model: &self.model,
            table: &self.table,
            dt: self.dt,
        };
        let wall_pass = WallPass {
            particles,
            walls: &self.walls,
            model: &self.model,
            table: &self.table,
            dt: self.dt,
            near_wall: &self.near_wall,
        };
        let chunk_start = &neighbours.chunk_start;
        let chunks = chunk_start.len() - 1;
        let offsets = &neighbours.offsets;
        let mut record = OverlapRecord::default();
        let mut finite = true;
        let mut unused_wall_history = Vec::new();
        for phase in 0..2 {
            // Split the mutable arrays into the pieces each task of this phase may write.
            let mut tasks: Vec<ChunkTask> = Vec::with_capacity(chunks / 2 + 2);
            let mut force_rest: &mut [Vector3<f64>] = force;
            let mut torque_rest: &mut [Vector3<f64>] = torque;
            let mut velocity_rest: &mut [Vector3<f64>] = velocity;
            let mut angular_rest: &mut [Vector3<f64>] = angular_velocity;
            if phase == 1 {
                // Chunk 0 is complete after phase 0; give it its own kick-only task.
                let end = chunk_start[1] as usize;
                let (f, rest) = std::mem::take(&mut force_rest).split_at_mut(end);
                force_rest = rest;
                let (t, rest) = std::mem::take(&mut torque_rest).split_at_mut(end);
                torque_rest = rest;
                let (v, rest) = std::mem::take(&mut velocity_rest).split_at_mut(end);
                velocity_rest = rest;
                let (w, rest) = std::mem::take(&mut angular_rest).split_at_mut(end);
                angular_rest = rest;
                tasks.push(ChunkTask {
                    chunk: 0,
                    kick_only: true,
                    base: 0,
                    velocity: v,
                    angular_velocity: w,
                    force: f,
                    torque: t,
                    tangential: &mut [],
                    rolling: &mut [],
                    wall_old: &[],
                    wall_new: &mut unused_wall_history,
                    external_force: &[],
                    external_torque: &[],
                });
            }
            let mut tangential_rest: &mut [Vector3<f64>] = &mut neighbours.tangential;
            let mut rolling_rest: &mut [Vector3<f64>] = &mut neighbours.rolling;
            let keep_rolling = !rolling_rest.is_empty();
            let mut consumed = if phase == 1 { chunk_start[1] as usize } else { 0 };
            let mut consumed_pairs = 0usize;
            let mut wall_new_iter = self.wall_history_next.iter_mut().enumerate().skip(phase);
            for chunk in (phase..chunks).step_by(2) {
                let start = chunk_start[chunk] as usize;
                let end = chunk_start[(chunk + 2).min(chunks)] as usize;
                let (_, rest) = std::mem::take(&mut force_rest).split_at_mut(start - consumed);
                let (f, rest) = rest.split_at_mut(end - start);
                force_rest = rest;
                let (_, rest) = std::mem::take(&mut torque_rest).split_at_mut(start - consumed);
                let (t, rest) = rest.split_at_mut(end - start);
                torque_rest = rest;
                let (_, rest) = std::mem::take(&mut velocity_rest).split_at_mut(start - consumed);
                let (v, rest) = rest.split_at_mut(end - start);
                velocity_rest = rest;
                let (_, rest) = std::mem::take(&mut angular_rest).split_at_mut(start - consumed);
                let (w, rest) = rest.split_at_mut(end - start);
                angular_rest = rest;
                consumed = end;
                let pair_start = offsets[start] as usize;
                let pair_end = offsets[chunk_start[chunk + 1] as usize] as usize;
                let (_, rest) = std::mem::take(&mut tangential_rest).split_at_mut(pair_start - consumed_pairs);
                let (tg, rest) = rest.split_at_mut(pair_end - pair_start);
                tangential_rest = rest;
                let rl = if keep_rolling {
                    let (_, rest) = std::mem::take(&mut rolling_rest).split_at_mut(pair_start - consumed_pairs);
                    let (rl, rest) = rest.split_at_mut(pair_end - pair_start);
                    rolling_rest = rest;
                    rl
                } else {
                    &mut []
                };
                consumed_pairs = pair_end;
                let wall_new = loop {
                    match wall_new_iter.next() {
                        Some((c, v)) if c == chunk => break v,
                        Some(_) => continue,
                        None => unreachable!("one wall history list per chunk"),
                    }
                };
                tasks.push(ChunkTask {
                    chunk,
                    kick_only: false,
                    base: start,
                    velocity: v,
                    angular_velocity: w,
                    force: f,
                    torque: t,
                    tangential: tg,
                    rolling: rl,
                    wall_old: &self.wall_history[chunk],
                    wall_new,
                    external_force: if phase == 0 && !external_force.is_empty() { &external_force[start..end] } else { &[] },
                    external_torque: if phase == 0 && !external_torque.is_empty() { &external_torque[start..end] } else { &[] },
                });
            }
            let run = |task: ChunkTask| -> (OverlapRecord, bool) {
                let mut result = OverlapRecord::default();
                if !task.kick_only {
                    if phase == 0 {
                        reset_forces(task.force, task.external_force);
                        reset_forces(task.torque, task.external_torque);
                    }
                    let owners = chunk_start[task.chunk] as usize..chunk_start[task.chunk + 1] as usize;
                    let pairs = pair_pass.run(
                        owners.clone(),
                        task.base,
                        task.velocity,
                        task.angular_velocity,
                        task.force,
                        task.torque,
                        task.tangential,
                        task.rolling,
                    );
                    let walls = wall_pass.run(
                        owners,
                        task.base,
                        task.velocity,
                        task.angular_velocity,
                        task.force,
                        task.torque,
                        task.wall_old,
                        task.wall_new,
                    );
                    result = pairs.max(walls);
                }
                let mut finite = true;
                if let (1, Some((half_dt, gravity))) = (phase, kick) {
                    let range = task.base..task.base + task.force.len();
                    finite = kick_range(
                        task.velocity,
                        task.angular_velocity,
                        task.force,
                        task.torque,
                        &mass_all[range.clone()],
                        &inertia_all[range],
                        half_dt,
                        gravity,
                    );
                }
                (result, finite)
            };
            #[cfg(feature = "parallel")]
            if use_threads() {
                let results: Vec<(OverlapRecord, bool)> = tasks.into_par_iter().map(run).collect();
                for (r, f) in results {
                    record = record.max(r);
                    finite &= f;
                }
                continue;
            }
            for task in tasks {
                let (r, f) = run(task);
                record = record.max(r);
                finite &= f;
            }
        }
        std::mem::swap(&mut self.wall_history, &mut self.wall_history_next);
        self.last_overlap = record;
        finite
    }

    fn overlap_error(&self) -> DemError {
        let r = self.last_overlap;
        let s = &self.store;
        let i = r.index;
        let dt_ratio = self.dt / self.rayleigh_time;
        let (what, cause) = match (r.partner, r.wall) {
            (Some(j), _) => {
                let speed = (s.velocity[i] - s.velocity[j]).norm();
                (
                    format!(
                        "overlap with particle {} is {:.3} of the diameter, above the limit {}",
                        s.id[j], r.ratio, self.settings.blow_up_overlap
                    ),
                    format!(
                        "time step too large (dt = {:.3e} s = {:.2} x the Rayleigh time {:.3e} s; \
                         chi <= 0.2 is safe) or particles too fast (relative speed {:.3e} m/s moves \
                         {:.3} of a diameter per step)",
                        self.dt,
                        dt_ratio,
                        self.rayleigh_time,
                        speed,
                        speed * self.dt / (2.0 * s.radius[i])
                    ),
                )
            }
            (None, wall) => {
                let wall = wall.unwrap_or(0);
                let wall_speed = wall_speed(&self.walls, wall);
                let cause = if wall_speed * self.dt > 0.01 * 2.0 * s.radius[i] {
                    format!(
                        "walls moving too fast ({} moves at {:.3e} m/s, {:.3} of a diameter per \
                         step) or time step too large (dt = {:.3e} s = {:.2} x the Rayleigh time)",
                        describe_wall(&self.walls, wall),
                        wall_speed,
                        wall_speed * self.dt / (2.0 * s.radius[i]),
                        self.dt,
                        dt_ratio
                    )
                } else {
                    format!(
                        "time step too large (dt = {:.3e} s = {:.2} x the Rayleigh time {:.3e} s; \
                         chi <= 0.2 is safe) or particle too fast ({:.3e} m/s)",
                        self.dt,
                        dt_ratio,
                        self.rayleigh_time,
                        s.velocity[i].norm()
                    )
                };
                (
                    format!(
                        "overlap with {} is {:.3} of the diameter, above the limit {}",
                        describe_wall(&self.walls, wall),
                        r.ratio,
                        self.settings.blow_up_overlap
                    ),
                    cause,
                )
            }
        };
        DemError::BlowUp { step: self.step, time: self.time, id: s.id[i], what, cause }
    }

    fn non_finite_error(&self) -> DemError {
        let s = &self.store;
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        let bad = (0..s.len())
            .find(|&i| !(finite(&s.position[i]) && finite(&s.velocity[i]) && finite(&s.angular_velocity[i])))
            .unwrap_or(0);
        let quantity = if !finite(&s.position[bad]) {
            "position"
        } else if !finite(&s.velocity[bad]) {
            "velocity"
        } else {
            "angular velocity"
        };
        let external = !s.external_force.is_empty() && !finite(&s.external_force[bad]);
        DemError::BlowUp {
            step: self.step,
            time: self.time,
            id: s.id[bad],
            what: format!("{quantity} is not finite"),
            cause: if external {
                "the external (fluid) force on it is not finite".into()
            } else {
                format!(
                    "time step too large (dt = {:.3e} s = {:.2} x the Rayleigh time {:.3e} s; chi <= 0.2 is safe)",
                    self.dt,
                    self.dt / self.rayleigh_time,
                    self.rayleigh_time
                )
            },
        }
    }
}

/// Velocity Verlet half kick of one range: v += half_dt (F/m + g), w += half_dt T/I. Returns
/// false if a new value is not finite. Same arithmetic as [`crate::integrate::half_kick`].
#[allow(clippy::too_many_arguments)]
fn kick_range(
    velocity: &mut [Vector3<f64>],
    angular_velocity: &mut [Vector3<f64>],
    force: &[Vector3<f64>],
    torque: &[Vector3<f64>],
    mass: &[f64],
    inertia: &[f64],
    half_dt: f64,
    gravity: Vector3<f64>,
) -> bool {
    let dv = gravity * half_dt;
    let mut finite = true;
    for k in 0..velocity.len() {
        let v = velocity[k] + force[k] * (half_dt / mass[k]) + dv;
        let w = angular_velocity[k] + torque[k] * (half_dt / inertia[k]);
        velocity[k] = v;
        angular_velocity[k] = w;
        // A sum is finite only if every term is; a tree of sums keeps the loop free of a
        // floating-point dependency chain.
        finite &= ((v.x + v.y) + (v.z + w.x) + (w.y + w.z)).is_finite();
    }
    finite
}

/// Sets `values` to `external` (if it is non-empty) or zero.
fn reset_forces(values: &mut [Vector3<f64>], external: &[Vector3<f64>]) {
    if external.is_empty() {
        values.iter_mut().for_each(|v| *v = Vector3::zeros());
    } else {
        values.copy_from_slice(external);
    }
}

fn check_settings(settings: &DemSettings) -> DemResult<()> {
    let bad = |entry: &str, value: f64, valid: &str| DemError::InvalidEntry {
        entry: entry.into(),
        value: format!("{value}"),
        valid: valid.into(),
    };
    if !settings.gravity.iter().all(|g| g.is_finite()) {
        return Err(DemError::InvalidEntry {
            entry: "gravity".into(),
            value: format!("{:?}", settings.gravity.as_slice()),
            valid: "must be a finite vector (m/s^2)".into(),
        });
    }
    let tolerance = settings.initial_overlap_tolerance;
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(bad("initial_overlap_tolerance", tolerance, "must be a finite fraction >= 0 of the diameter (default 1e-3)"));
    }
    let limit = settings.blow_up_overlap;
    if !(limit > 0.0 && limit <= 1.0) {
        return Err(bad("blow_up_overlap", limit, "must lie in (0, 1] (fraction of the diameter, default 0.1)"));
    }
    Ok(())
}
