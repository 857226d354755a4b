//! Particle-wall contact forces and the per-particle wall contact history.
//!
//! Every step each particle marked near a wall asks the walls for its contacts (a plane test per
//! plane; meshes test the particle's candidate triangles of the last neighbour rebuild, or search
//! their bins). The history of a contact is keyed by (particle, wall feature key) and kept
//! in per-chunk lists sorted by particle index, so a chunk task reads its old list and writes its
//! new one without touching any other chunk's data. Only contacts with a non-zero history are
//! stored, so a frictionless run stores nothing and a bed stores about one entry per particle
//! touching a wall.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::pair_forces::{OverlapRecord, ParticleView};
use super::wall_candidates::WallCandidates;
use crate::contact::{ContactGeometry, ContactHistory, ContactModel, PairTable, RollingModel};
use crate::walls::{WallContact, Walls};

/// History of one particle-wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallHistoryEntry {
    /// Storage index of the particle.
    pub particle: u32,
    /// Wall feature key ([`crate::walls::feature_key`]).
    pub feature: u64,
    /// Contact history (particle's side).
    pub history: ContactHistory,
}

/// Calls `visit` for every contact of the sphere (centre m, radius m) with the walls; `buffer`
/// is reused scratch space.
#[inline]
pub fn for_each_wall_contact(
    walls: &Walls,
    centre: &Vector3<f64>,
    radius: f64,
    buffer: &mut Vec<WallContact>,
    mut visit: impl FnMut(&WallContact),
) {
    if walls.is_empty() {
        return;
    }
    walls.contacts(centre, radius, buffer);
    for contact in buffer.iter() {
        visit(contact);
    }
}

/// Velocity (m/s) and material of wall `index` (planes first, then meshes); `None` for an
/// unknown index.
pub fn wall_motion(walls: &Walls, index: usize) -> Option<(Vector3<f64>, u16)> {
    if let Some(p) = walls.planes.get(index) {
        return Some((p.velocity, p.material));
    }
    walls
        .meshes
        .get(index.wrapping_sub(walls.planes.len()))
        .map(|m| (m.velocity, m.material))
}

/// Description of wall `index` for messages.
pub fn describe_wall(walls: &Walls, index: usize) -> String {
    if let Some(p) = walls.planes.get(index) {
        return format!(
            "wall {index} (plane through ({}, {}, {}) m with normal ({}, {}, {}))",
            p.point.x, p.point.y, p.point.z, p.normal.x, p.normal.y, p.normal.z
        );
    }
    match walls.meshes.get(index.wrapping_sub(walls.planes.len())) {
        Some(m) => format!(
            "wall {index} (triangle mesh {} of {} triangles)",
            index - walls.planes.len(),
            m.triangles().len()
        ),
        None => format!("wall {index}"),
    }
}

/// Read-only inputs of the wall pass.
pub struct WallPass<'a> {
    /// Particle state (read only).
    pub particles: ParticleView<'a>,
    /// The walls.
    pub walls: &'a Walls,
    /// Contact law.
    pub model: &'a ContactModel,
    /// Material pair table.
    pub table: &'a PairTable,
    /// Time step, s.
    pub dt: f64,
    /// One bit per particle: set when the particle was within the skin of some wall at the last
    /// neighbour build; only those particles are tested against the walls.
    pub near_wall: &'a [u64],
    /// Candidate triangles per particle (see [`super::wall_candidates`]); `None`: search the
    /// mesh bins (the reference path, same bits).
    pub(crate) candidates: Option<&'a WallCandidates>,
}

impl WallPass<'_> {
    /// Adds the wall forces of particles `owners` to `force` / `torque` (entry 0 = particle
    /// `base`, as for `position` / `velocity` / `angular_velocity`), reading the history from `old` and
    /// writing the surviving history to `new` (both sorted by particle). Returns the largest
    /// wall overlap.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &self,
        owners: std::ops::Range<usize>,
        base: usize,
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        angular_velocity: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        old: &[WallHistoryEntry],
        new: &mut Vec<WallHistoryEntry>,
    ) -> OverlapRecord {
        let p = &self.particles;
        let epsd = self.model.rolling == RollingModel::Epsd;
        let mut record = OverlapRecord::default();
        new.clear();
        if self.walls.is_empty() {
            return record;
        }
        let mut cursor = 0usize;
        let mut buffer = Vec::new();
        // The particles near a wall in increasing order, from the set bits of `near_wall` (a
        // test of every particle's bit cost more than the contacts of the few near a wall).
        let near = (owners.start / 64..owners.end.div_ceil(64)).flat_map(|word| {
            let low = (word * 64).max(owners.start) - word * 64;
            let high = ((word + 1) * 64).min(owners.end) - word * 64;
            let in_range = if high > low {
                (u64::MAX >> (64 - (high - low))) << low
            } else {
                0
            };
            let mut bits = self.near_wall[word] & in_range;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let bit = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    word * 64 + bit
                })
            })
        });
        for i in near {
            while cursor < old.len() && (old[cursor].particle as usize) < i {
                cursor += 1;
            }
            let mut end = cursor;
            while end < old.len() && old[end].particle as usize == i {
                end += 1;
            }
            let own = &old[cursor..end];
            let xi = position[i - base];
            let ri = p.radius[i];
            let mut fi = Vector3::zeros();
            let mut ti = Vector3::zeros();
            match self.candidates {
                Some(candidates) => candidates.contacts(self.walls, i, &xi, ri, &mut buffer),
                None => self.walls.contacts(&xi, ri, &mut buffer),
            }
            for contact in buffer.iter() {
                let mut history = own
                    .iter()
                    .find(|e| e.feature == contact.feature)
                    .map(|e| e.history)
                    .unwrap_or_default();
                let n = contact.normal;
                let vi = velocity[i - base];
                let wi = angular_velocity[i - base];
                let mi = p.mass[i];
                let geometry = ContactGeometry {
                    normal: n,
                    overlap: contact.overlap,
                    effective_radius: ri,
                    effective_mass: mi,
                    relative_velocity: vi - wi.cross(&n) * ri - contact.wall_velocity,
                    relative_angular_velocity: wi,
                    rolling_inertia: if epsd {
                        crate::contact::rolling_inertia_of_pair(p.inertia[i], mi, ri, None)
                    } else {
                        0.0
                    },
                    dt: self.dt,
                };
                let props = self.table.pair(p.material[i], contact.material);
                let result = self.model.force_with(
                    self.table.damping().law(),
                    props,
                    &geometry,
                    &mut history,
                );
                fi += result.force;
                ti += result.rolling_torque - n.cross(&result.force) * ri;
                if history != ContactHistory::default() {
                    new.push(WallHistoryEntry {
                        particle: i as u32,
                        feature: contact.feature,
                        history,
                    });
                }
                let ratio = contact.overlap / (2.0 * ri);
                if ratio > record.ratio {
                    record = OverlapRecord {
                        ratio,
                        index: i,
                        partner: None,
                        wall: Some((contact.feature >> 32) as usize),
                    };
                }
            }
            force[i - base] += fi;
            torque[i - base] += ti;
        }
        record
    }
}
