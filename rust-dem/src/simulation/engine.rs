//! The DEM step loop: [`Simulation`] owns the particles, walls, contact law and neighbour lists
//! and advances them with velocity Verlet.
//!
//! One step: half kick and drift (walls move too), neighbour rebuild if some particle or wall
//! moved more than half the skin, contact forces (particle pairs over the half list with exact
//! Newton's third law, then walls) in chunk tasks, the final half kick of each chunk as soon as
//! its forces are complete, stability checks. When the last step's final kick has shown that
//! this step's drift triggers no rebuild (it computes exactly what the drift will find), the
//! drift runs inside the force pass, chunk by chunk, instead of in a pass of its own.
//!
//! Parallel force pass without atomic forces: a task owns (as `&mut` slices) the position,
//! force, torque and velocity entries of its chunk and the next one, which hold every partner
//! of its pairs (see [`crate::neighbour`]); the chunks depend only on the particles, never on
//! the thread count. The threads sweep the chunks towards each other and never run two tasks
//! that share a chunk at once ([`super::chunk_sweeps`]; checked in test and debug builds).
//! Forces are summed in an order fixed by the storage order and the chunking (each even task
//! before its odd neighbours), so a run gives the same bits with any number of threads, from
//! run to run, and with or without the fused drift.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::chunk_sweeps::{
    run_sweeps, ChunkTask, PassArrays, PassLayout, PassSlices, RegionBalance, Sweeps,
};
use super::pair_forces::{OverlapRecord, PairPass, ParticleView, UniformSpheres};
use super::settings::DemSettings;
use super::wall_candidates::WallCandidates;
use super::wall_forces::{
    describe_wall, for_each_wall_contact, wall_motion, WallHistoryEntry, WallPass,
};
use crate::contact::{ContactModel, HertzImpact, PairTable, RollingModel};
use crate::error::{DemError, DemResult};
use crate::init::InitialParticle;
use crate::integrate::time_step::minimum_rayleigh_time;
use crate::integrate::{
    kick_and_predict_range, kick_drift, kick_drift_range, thread_count, DriftInputs, DriftReport,
    Masses,
};
use crate::neighbour::NeighbourList;
use crate::particles::ParticleStore;
use crate::walls::Walls;

/// DEM steps an elastic collision must last for velocity Verlet to resolve its largest overlap
/// (to a few per cent); fewer mean the step, not the stiffness, made the overlap.
const RESOLVED_COLLISION_STEPS: f64 = 10.0;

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
    /// Mesh triangles each particle may touch before the next neighbour build (not stored in
    /// restart files: rebuilt from the state when needed).
    #[serde(skip)]
    pub(crate) wall_candidates: WallCandidates,
    /// Search the mesh bins at every step instead of using `wall_candidates` (reference path
    /// for tests and benchmarks; same bits).
    #[serde(skip)]
    pub(crate) brute_force_walls: bool,
    /// What the next step's first half kick and drift will report, computed by the last
    /// step's final half kick from the same values; `None` when unknown or when anything may
    /// have changed since (every `&mut` access other than [`Simulation::step`] clears it).
    #[serde(skip)]
    pub(crate) next_drift: Option<DriftReport>,
    #[serde(skip)]
    pub(crate) stage_times: StageTimes,
    /// [`UniformSpheres::of`] the particles; outer `None` when not yet computed (cleared by
    /// every mutable access to the particles).
    #[serde(skip)]
    pub(crate) uniform_spheres: Option<Option<UniformSpheres>>,
    /// The regions of chunks the pairs of threads sweep, balanced from their measured times.
    #[serde(skip)]
    balance: RegionBalance,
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

/// What the tasks of a force pass found, combined in an order-independent way.
#[derive(Clone, Copy)]
struct TaskResult {
    record: OverlapRecord,
    finite: bool,
    /// Report of the drifts fused into the pass.
    drift: DriftReport,
    /// Prediction of the next step's drift.
    next_drift: DriftReport,
}

impl Default for TaskResult {
    fn default() -> Self {
        Self {
            record: OverlapRecord::default(),
            finite: true,
            drift: DriftReport::start(),
            next_drift: DriftReport::start(),
        }
    }
}

impl TaskResult {
    fn combine(self, other: Self) -> Self {
        Self {
            record: self.record.max(other.record),
            finite: self.finite && other.finite,
            drift: DriftReport::combine(self.drift, other.drift),
            next_drift: DriftReport::combine(self.next_drift, other.next_drift),
        }
    }
}

/// Read-only inputs shared by the tasks of a force pass.
struct TaskContext<'a> {
    pair_pass: &'a PairPass<'a>,
    wall_pass: &'a WallPass<'a>,
    chunk_start: &'a [u32],
    mass: &'a [f64],
    inertia: &'a [f64],
    /// `Some` when every particle has the same radius, mass and inertia.
    uniform: Option<UniformSpheres>,
    reference: &'a [[f32; 3]],
    /// `(half_dt, gravity)` of the final half kick, if any.
    kick: Option<(f64, Vector3<f64>)>,
    gravity: Vector3<f64>,
    dt: f64,
}

impl TaskContext<'_> {
    /// The masses of the particles of `range`.
    fn masses(&self, range: std::ops::Range<usize>) -> Masses<'_> {
        match self.uniform {
            Some(u) => Masses::Uniform {
                mass: u.mass,
                inertia: u.inertia,
            },
            None => Masses::Each {
                mass: &self.mass[range.clone()],
                inertia: &self.inertia[range],
            },
        }
    }

    fn run(&self, task: ChunkTask) -> TaskResult {
        let ChunkTask { mut slices, .. } = task;
        let mut result = TaskResult::default();
        let range = task.base..task.base + slices.force.len();
        if task.drift {
            let drift_inputs = DriftInputs {
                force: slices.force,
                torque: slices.torque,
                masses: self.masses(range.clone()),
                reference: &self.reference[range.clone()],
            };
            result.drift = kick_drift_range(
                slices.position,
                slices.velocity,
                slices.angular_velocity,
                &drift_inputs,
                0.5 * self.dt,
                self.dt,
                self.gravity,
            );
        }
        if !task.kick_only {
            if task.reset {
                reset_forces(slices.force, task.external_force);
                reset_forces(slices.torque, task.external_torque);
            }
            let owners =
                self.chunk_start[task.chunk] as usize..self.chunk_start[task.chunk + 1] as usize;
            let pairs = self.pair_pass.run(owners.clone(), task.base, &mut slices);
            let walls = self.wall_pass.run(
                owners,
                task.base,
                slices.position,
                slices.velocity,
                slices.angular_velocity,
                slices.force,
                slices.torque,
                task.wall_old,
                task.wall_new,
            );
            result.record = pairs.max(walls);
        }
        if let (true, Some((half_dt, gravity))) = (task.kick || task.kick_only, self.kick) {
            let kick_inputs = DriftInputs {
                force: slices.force,
                torque: slices.torque,
                masses: self.masses(range.clone()),
                reference: &self.reference[range],
            };
            let (finite, next) = kick_and_predict_range(
                slices.position,
                slices.velocity,
                slices.angular_velocity,
                &kick_inputs,
                half_dt,
                self.dt,
                gravity,
            );
            result.finite = finite;
            result.next_drift = next;
        }
        result
    }
}

impl Simulation {
    /// Builds a simulation from settings, initial particles (stable id = position in the slice)
    /// and walls. Checks the settings, the materials, every particle, initial overlaps between
    /// particles and with the walls; each problem is an error naming the entry or particle.
    /// Computes the initial forces, so the first [`Simulation::step`] is a full Verlet step.
    pub fn new(
        settings: DemSettings,
        particles: &[InitialParticle],
        walls: Walls,
    ) -> DemResult<Self> {
        let model = ContactModel::from_names(
            &settings.normal_model,
            &settings.tangential_model,
            &settings.rolling_model,
        )?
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
                return Err(bad(
                    "diameter",
                    format!("{} m", 2.0 * p.radius),
                    "must be a finite number > 0 m",
                ));
            }
            if !p.position.iter().all(|x| x.is_finite()) {
                return Err(bad(
                    "position",
                    format!("{:?}", p.position.as_slice()),
                    "must be finite (m)",
                ));
            }
            if !p.velocity.iter().all(|x| x.is_finite()) {
                return Err(bad(
                    "velocity",
                    format!("{:?}", p.velocity.as_slice()),
                    "must be finite (m/s)",
                ));
            }
            let material = settings.materials.get(p.material as usize).ok_or_else(|| {
                bad(
                    "material",
                    p.material.to_string(),
                    &format!(
                        "must be a material index below {}",
                        settings.materials.len()
                    ),
                )
            })?;
            store.push_sphere(
                id,
                p.position,
                p.velocity,
                p.radius,
                material.density,
                p.material,
            );
        }
        if particles.is_empty() {
            return Err(DemError::InvalidEntry {
                entry: "particles".into(),
                value: "none".into(),
                valid: "at least one particle is needed".into(),
            });
        }
        let rayleigh_time =
            minimum_rayleigh_time(&store.radius, &store.material, &settings.materials)?;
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
            wall_candidates: WallCandidates::default(),
            brute_force_walls: false,
            next_drift: None,
            stage_times: StageTimes::default(),
            uniform_spheres: None,
            balance: RegionBalance::default(),
        };
        simulation.rebuild_neighbours();
        simulation.check_initial_overlaps()?;
        simulation.compute_forces(None, false);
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
                    return Err(DemError::InitialOverlap {
                        id_a,
                        id_b,
                        overlap,
                        ratio,
                        tolerance,
                    });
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
            for_each_wall_contact(
                &self.walls,
                &s.position[i],
                s.radius[i],
                &mut buffer,
                |contact| {
                    if worst.is_none_or(|(o, _)| contact.overlap > o) {
                        worst = Some((contact.overlap, contact.feature));
                    }
                },
            );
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
        self.walls.advance(self.dt);
        self.wall_travel += self.max_wall_speed() * self.dt;
        self.step += 1;
        self.time += self.dt;
        let trigger = self.neighbours.trigger_distance;
        // The last step's final kick computed what this step's drift will report (the same
        // operations on the same values). When that report is finite and triggers no rebuild,
        // the drift runs inside the force pass, chunk by chunk, saving a pass over memory; the
        // results are the same bits either way.
        let fused = match self.next_drift.take() {
            Some(next) => {
                next.all_finite
                    && !(next.max_displacement_squared > trigger * trigger)
                    && !(self.wall_travel > trigger)
            }
            None => false,
        };
        let mut clock2 = std::time::Instant::now();
        if !fused {
            let report = kick_drift(
                &mut self.store,
                half_dt,
                self.dt,
                gravity,
                &self.neighbours.reference,
            );
            if !report.all_finite {
                return Err(self.non_finite_error());
            }
            clock2 = std::time::Instant::now();
            self.stage_times.integration += (clock2 - clock).as_secs_f64();
            if report.max_displacement_squared > trigger * trigger || self.wall_travel > trigger {
                self.rebuild_neighbours();
                let now = std::time::Instant::now();
                self.stage_times.neighbour_search += (now - clock2).as_secs_f64();
                clock2 = now;
            }
        }
        // The final half kick runs inside the force pass, chunk by chunk as forces complete.
        let finite = self.compute_forces(Some((half_dt, gravity)), fused);
        self.stage_times.forces += clock2.elapsed().as_secs_f64();
        if !finite {
            self.next_drift = None;
            return Err(self.non_finite_error());
        }
        if self.last_overlap.ratio > self.settings.blow_up_overlap {
            self.next_drift = None;
            return Err(self.overlap_error());
        }
        Ok(())
    }

    /// Runs `steps` steps (stops at the first error). With several threads, a caller outside
    /// the thread pool has the loop run on a pool thread (`rayon::scope`), so that the
    /// fork-joins of each step hand work between pool threads instead of waking the calling
    /// thread, which is measurably faster on two threads. Same bits either way.
    pub fn run(&mut self, steps: u64) -> DemResult<()> {
        let mut steps_loop = || -> DemResult<()> {
            for _ in 0..steps {
                self.step()?;
            }
            Ok(())
        };
        #[cfg(feature = "parallel")]
        if thread_count() > 1 && rayon::current_thread_index().is_none() {
            return rayon::scope(|_| steps_loop());
        }
        steps_loop()
    }

    /// Recreates what a restart file does not hold (scratch buffers, timers).
    pub(crate) fn after_restart_load(&mut self) {
        let chunks = self.neighbours.chunk_start.len().saturating_sub(1);
        self.wall_history.resize(chunks, Vec::new());
        self.wall_history_next = vec![Vec::new(); chunks];
        self.stage_times = StageTimes::default();
        self.next_drift = None;
        self.uniform_spheres = None;
    }

    pub(crate) fn rebuild_neighbours_public(&mut self) {
        self.next_drift = None;
        self.rebuild_neighbours();
    }

    pub(crate) fn wall_history_next_ref(&self) -> &[Vec<WallHistoryEntry>] {
        &self.wall_history_next
    }

    /// Removes wall `wall` (numbered as in contacts and errors: the planes first, then the
    /// meshes) with the contact history of its contacts; the walls after it move down one index
    /// and keep their own history. Popping [`Walls::planes`] through [`Self::walls_mut`] would
    /// hand the history of every later wall (and of every mesh, numbered after the planes) to
    /// its neighbour, since the history is keyed by wall index. An index beyond the walls is an
    /// error naming the valid range.
    pub fn remove_wall(&mut self, wall: usize) -> DemResult<()> {
        let planes = self.walls.planes.len();
        let count = planes + self.walls.meshes.len();
        if wall >= count {
            return Err(DemError::InvalidEntry {
                entry: "remove_wall.wall".into(),
                value: format!("{wall}"),
                valid: format!(
                    "a wall index below {count} (planes 0..{planes}, meshes {planes}..{count})"
                ),
            });
        }
        if wall < planes {
            self.walls.planes.remove(wall);
        } else {
            self.walls.meshes.remove(wall - planes);
        }
        let wall = wall as u64;
        for chunk in self.wall_history.iter_mut() {
            chunk.retain(|entry| entry.feature >> 32 != wall);
            for entry in chunk.iter_mut() {
                if entry.feature >> 32 > wall {
                    entry.feature -= 1 << 32;
                }
            }
        }
        self.wall_candidates.valid = false;
        Ok(())
    }

    /// Chooses the particle-wall search: `true` (the default) tests each particle against the
    /// mesh triangles listed for it at the last neighbour build, `false` searches the mesh bins
    /// at every step (the reference path, kept for verification and benchmarks). Both give the
    /// same contacts and the same bits.
    pub fn set_wall_candidate_lists(&mut self, on: bool) {
        self.brute_force_walls = !on;
        self.wall_candidates.valid = false;
    }

    fn max_wall_speed(&self) -> f64 {
        let planes = self.walls.planes.iter().map(|p| p.velocity.norm());
        let meshes = self.walls.meshes.iter().map(|m| m.velocity.norm());
        planes.chain(meshes).fold(0.0, f64::max)
    }

    fn rebuild_neighbours(&mut self) {
        self.neighbours.rebuild(&mut self.store);
        // Particles within the skin of a wall, and the mesh triangles within the skin of each
        // (a particle and a wall each move less than half the skin before the next rebuild, so
        // no other particle or triangle can come into contact until then).
        self.wall_travel = 0.0;
        let skin = self.neighbours.skin;
        if self.brute_force_walls {
            // The reference path: the walls' own search for the near-wall bits, no lists.
            self.wall_candidates.clear();
            let n = self.store.len();
            self.near_wall.clear();
            self.near_wall.resize(n.div_ceil(64), 0);
            let mut buffer = Vec::new();
            for i in 0..n {
                self.walls.contacts(
                    &self.store.position[i],
                    self.store.radius[i] + skin,
                    &mut buffer,
                );
                if !buffer.is_empty() {
                    self.near_wall[i / 64] |= 1 << (i % 64);
                }
            }
        } else {
            self.wall_candidates.rebuild(
                &self.walls,
                &self.store.position,
                &self.store.radius,
                skin,
                &mut self.near_wall,
            );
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
    /// chunk as soon as its forces are complete and predicts the next step's drift (stored in
    /// `self.next_drift`). With `drift`, each chunk's first half kick and drift (which must not
    /// trigger a rebuild: see [`Self::step`]) runs just before the chunk's forces. Returns false
    /// if a kicked velocity is not finite.
    ///
    /// The tasks and their order: [`super::chunk_sweeps`] (the threads sweep towards each
    /// other, each sweeping its part of memory once; the same bits with any number of threads).
    fn compute_forces(&mut self, kick: Option<(f64, Vector3<f64>)>, drift: bool) -> bool {
        if !self.brute_force_walls && !self.wall_candidates.matches(&self.walls, self.store.len()) {
            let s = &self.store;
            self.wall_candidates.refresh(
                &self.walls,
                &s.position,
                &s.radius,
                self.neighbours.skin,
                &self.near_wall,
            );
        }
        let use_candidates =
            !self.brute_force_walls && self.wall_candidates.matches(&self.walls, self.store.len());
        self.neighbours.refresh_reach_flags(&self.store.id);
        let uniform = *self.uniform_spheres.get_or_insert_with(|| {
            UniformSpheres::of(&self.store.radius, &self.store.mass, &self.store.inertia)
        });
        let gravity = kick.map_or(self.settings.gravity, |k| k.1);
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
        let particles = ParticleView {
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
            owner: &neighbours.pair_owner,
            model: &self.model,
            table: &self.table,
            dt: self.dt,
            uniform,
        };
        let wall_pass = WallPass {
            particles,
            walls: &self.walls,
            model: &self.model,
            table: &self.table,
            dt: self.dt,
            near_wall: &self.near_wall,
            candidates: if use_candidates {
                Some(&self.wall_candidates)
            } else {
                None
            },
        };
        let context = TaskContext {
            pair_pass: &pair_pass,
            wall_pass: &wall_pass,
            chunk_start: &neighbours.chunk_start,
            mass,
            inertia,
            uniform,
            reference: &neighbours.reference,
            kick,
            gravity,
            dt: self.dt,
        };
        let layout = PassLayout {
            chunk_start: &neighbours.chunk_start,
            offsets: &neighbours.offsets,
            drift,
            wall_history: &self.wall_history,
            external_force,
            external_torque,
        };
        let chunks = neighbours.chunk_start.len() - 1;
        let slices = PassSlices {
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            tangential: &mut neighbours.tangential,
            rolling: &mut neighbours.rolling,
            reach_flags: &mut neighbours.reach_flags,
        };
        let arrays = PassArrays::new(slices, &mut self.wall_history_next);
        let threads = thread_count();
        let sweeps = Sweeps::new(
            chunks,
            self.balance.bounds(&neighbours.chunk_start, threads),
            threads,
        );
        let (total, region_seconds) = run_sweeps(
            &layout,
            &arrays,
            &sweeps,
            |task| context.run(task),
            TaskResult::default,
            TaskResult::combine,
        );
        self.balance.record(&region_seconds);
        std::mem::swap(&mut self.wall_history, &mut self.wall_history_next);
        self.last_overlap = total.record;
        self.next_drift = if kick.is_some() {
            Some(total.next_drift)
        } else {
            None
        };
        debug_assert!(
            !drift
                || !(total.drift.max_displacement_squared
                    > self.neighbours.trigger_distance.powi(2)),
            "a fused drift went beyond the skin criterion"
        );
        total.finite
    }

    /// The error of an overlap above the limit, with its likely cause told apart from the
    /// elastic Hertz impact at the measured speed: a collision the step resolves but that
    /// overlaps too much is too soft for its speed (the Young's modulus that would keep it below
    /// the limit is named); one lasting few steps is a time step too large.
    fn overlap_error(&self) -> DemError {
        let r = self.last_overlap;
        let s = &self.store;
        let i = r.index;
        let limit = self.settings.blow_up_overlap;
        let diameter = 2.0 * s.radius[i];
        let (what, impact, speed, partner_material, wall_note) = match (r.partner, r.wall) {
            (Some(j), _) => {
                let props = self.table.pair(s.material[i], s.material[j]);
                let impact = HertzImpact {
                    effective_youngs_modulus: props.effective_youngs_modulus,
                    effective_radius: s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]),
                    effective_mass: s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]),
                    damping_factor: props.damping_factor,
                };
                let what = format!(
                    "overlap with particle {} is {:.3} of the diameter, above the limit {limit}",
                    s.id[j], r.ratio
                );
                // The approach rate along the line of centres.
                let normal = (s.position[j] - s.position[i]).normalize();
                let speed = (s.velocity[i] - s.velocity[j]).dot(&normal);
                (what, impact, speed, s.material[j], None)
            }
            (None, wall) => {
                let wall = wall.unwrap_or(0);
                let (wall_velocity, wall_material) =
                    wall_motion(&self.walls, wall).unwrap_or((Vector3::zeros(), s.material[i]));
                let props = self.table.pair(s.material[i], wall_material);
                let impact = HertzImpact {
                    effective_youngs_modulus: props.effective_youngs_modulus,
                    effective_radius: s.radius[i],
                    effective_mass: s.mass[i],
                    damping_factor: props.damping_factor,
                };
                let what = format!(
                    "overlap with {} is {:.3} of the diameter, above the limit {limit}",
                    describe_wall(&self.walls, wall),
                    r.ratio
                );
                let wall_speed = wall_velocity.norm();
                let note = (wall_speed * self.dt > 0.01 * diameter).then(|| {
                    format!(
                        "walls moving too fast (this one moves {:.3} of a diameter per step, \
                         {wall_speed:.3e} m/s), or ",
                        wall_speed * self.dt / diameter
                    )
                });
                // The wall's normal is not kept: the whole relative speed, an upper bound.
                let speed = (s.velocity[i] - wall_velocity).norm();
                (what, impact, speed, wall_material, note)
            }
        };
        // Coincident centres give no normal: no approach rate then.
        let speed = if speed.is_finite() { speed } else { 0.0 };
        let collision = impact.follow(r.ratio * diameter, speed);
        let approach = collision.approach_speed;
        let reached = collision.max_overlap / diameter;
        let duration = 2.0 * collision.compression_time;
        let steps = duration / self.dt;
        let chi = self.dt / self.rayleigh_time;
        let resolved = steps >= RESOLVED_COLLISION_STEPS;
        let time_step = format!(
            "time step too large for the collision: an impact at {approach:.3e} m/s lasts \
             {:.3e} s, {steps:.1} steps of dt = {:.3e} s ({chi:.3} x the Rayleigh time {:.3e} s; \
             the particles close {:.3} of a diameter per step), and at least \
             {RESOLVED_COLLISION_STEPS} are needed: lower demTimeStepFraction to {:.3} or less",
            duration,
            self.dt,
            self.rayleigh_time,
            speed.abs() * self.dt / diameter,
            chi * steps / RESOLVED_COLLISION_STEPS
        );
        let mut cause = wall_note.unwrap_or_default();
        // The collision followed on its own with the contact law: if it goes beyond the limit,
        // the stiffness is the cause (with a resolving step, the only one).
        if reached > limit {
            let factor = HertzImpact::stiffening_for(reached, limit);
            let material = |m: u16| &self.settings.materials[m as usize];
            let youngs = material(s.material[i])
                .youngs_modulus
                .max(material(partner_material).youngs_modulus)
                * factor;
            cause.push_str(&format!(
                "the contact is too soft for its speed: this collision, begun at {approach:.3e} \
                 m/s, reaches {reached:.3} of the diameter under the contact law at the \
                 effective modulus E* = {:.3e} Pa. \
                 Raise the Young's modulus (youngsModulus) of the materials in contact \
                 {factor:.3} times, to {youngs:.3e} Pa, to keep such an impact below {limit} of \
                 the diameter (the DEM step shrinks as E^-0.4), or raise the limit \
                 (overlapLimit), or slow the particles",
                impact.effective_youngs_modulus
            ));
            if resolved {
                cause.push_str(&format!(
                    "; the time step resolves the collision in {steps:.0} steps, so a smaller \
                     step does not help"
                ));
            } else {
                cause.push_str(&format!("; and the {time_step}"));
            }
        } else {
            cause.push_str(&time_step);
        }
        DemError::BlowUp {
            step: self.step,
            time: self.time,
            id: s.id[i],
            what,
            cause,
        }
    }

    fn non_finite_error(&self) -> DemError {
        let s = &self.store;
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        let bad = (0..s.len())
            .find(|&i| {
                !(finite(&s.position[i])
                    && finite(&s.velocity[i])
                    && finite(&s.angular_velocity[i]))
            })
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
        return Err(bad(
            "initial_overlap_tolerance",
            tolerance,
            "must be a finite fraction >= 0 of the diameter (default 1e-3)",
        ));
    }
    let limit = settings.blow_up_overlap;
    if !(limit > 0.0 && limit <= 1.0) {
        return Err(bad(
            "blow_up_overlap",
            limit,
            "must lie in (0, 1] (fraction of the diameter, default 0.1)",
        ));
    }
    Ok(())
}
