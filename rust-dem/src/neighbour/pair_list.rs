//! Half neighbour lists with contact history, rebuilt with a skin.
//!
//! Layout (compressed row storage over the particle index):
//! `partner[offsets[i]..offsets[i + 1]]` are the neighbours `j > i` of particle `i` whose centre
//! distance at the last build was below `r_i + r_j + skin`; `tangential[k]` (and `rolling[k]` when
//! the rolling model keeps history) is the contact history of pair `k`, always expressed from
//! the side of the pair's particle with the lower stable id, so it does not depend on the storage
//! order. Memory per pair: 4 bytes (partner) + 24 bytes (tangential spring) + 1 byte (reach
//! flag) + 4 bytes (owner) [+ 24 rolling].
//!
//! At a rebuild the particles are first reordered into cell order (slab axis slowest) and the
//! history of every pair in contact follows its two particles through the permutation (so it is
//! effectively keyed by the two stable ids); pairs that are no longer neighbours lose their
//! history, which is correct since they cannot have been in contact (skin criterion).
//!
//! The particle range is split into `chunk_start` chunks at slab boundaries, with a chunk size
//! fixed by the particle count only (never by the thread count): a pair owned by a particle in
//! chunk `c` has its partner in chunk `c` or `c + 1`. Forces can thus be scattered to both sides
//! of each pair by running each odd chunk after its even neighbours, with no two tasks writing the
//! same particle at once and with a summation order independent of the thread count.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::cell_grid::CellGrid;
use crate::particles::{invert_permutation, ParticleStore};

/// Target number of particles per chunk of the parallel force pass (fixed, so results do not
/// depend on the number of threads). Where the threads meet, and the bounds of their regions,
/// fall on chunks (simulation/chunk_sweeps.rs), so smaller chunks balance finer; 512 is about
/// one cell slab of the 31,152-bead dense bed (session 5: the same one-thread speed as 1024).
const PARTICLES_PER_CHUNK: usize = 512;

/// Neighbour lists, contact history, and the state of the skin criterion.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct NeighbourList {
    /// Skin distance added to the contact distance, m.
    pub skin: f64,
    /// Whether a rolling-spring history is kept per pair (EPSD rolling model).
    pub keep_rolling: bool,
    /// Grid of the last build.
    pub grid: CellGrid,
    /// Row offsets into `partner`, one more than the number of particles.
    pub offsets: Vec<u32>,
    /// Partner index of each pair (greater than the owner index).
    pub partner: Vec<u32>,
    /// Tangential spring of each pair (lower-id side), m.
    pub tangential: Vec<Vector3<f64>>,
    /// Rolling spring of each pair (lower-id side), empty unless `keep_rolling`.
    pub rolling: Vec<Vector3<f64>>,
    /// Chunk boundaries over the particle index (first 0, last the particle count).
    pub chunk_start: Vec<u32>,
    /// Positions at the last build, m (single precision suffices for the skin test; the
    /// rounding is covered by `trigger_distance`).
    pub reference: Vec<[f32; 3]>,
    /// A rebuild is due when some particle has moved further than this since the last build, m
    /// (half the skin minus the rounding of `reference`).
    pub trigger_distance: f64,
    /// Number of builds so far.
    pub builds: u64,
    /// One byte per pair. Bit 0 ([`REACH_FLAG_HISTORY`]): the pair's history may be non-zero
    /// (it was within contact reach when last evaluated, or got history at the last build); the
    /// multi-lane pair pass reads it instead of the history of the many pairs out of reach. Bit 1
    /// ([`REACH_FLAG_HIGHER_ID_OWNER`]): the owner has the higher stable id, so the history
    /// (kept from the lower-id side) changes sign on the owner's side. Not stored in restart
    /// files: [`NeighbourList::refresh_reach_flags`] rebuilds them from the history and the ids.
    #[serde(skip)]
    pub reach_flags: Vec<u8>,
    /// The owner (row) of each pair, so that a pass over the pairs needs no row loop: the
    /// pair pass tests four pairs at a time whatever rows they belong to. Not stored in
    /// restart files: rebuilt from `offsets` with the reach flags.
    #[serde(skip)]
    pub pair_owner: Vec<u32>,
    #[serde(skip)]
    scratch: Scratch,
}

#[derive(Debug, Clone, Default)]
struct Scratch {
    cell_start: Vec<u32>,
    cell_of: Vec<u32>,
    new_to_old: Vec<u32>,
    old_to_new: Vec<u32>,
    visited: Vec<u64>,
}

/// Bit of [`NeighbourList::reach_flags`]: the pair's history may be non-zero.
pub const REACH_FLAG_HISTORY: u8 = 1;
/// Bit of [`NeighbourList::reach_flags`]: the pair's owner has the higher stable id.
pub const REACH_FLAG_HIGHER_ID_OWNER: u8 = 2;

/// The reach flags of the CSR list `offsets` / `partner` with history `tangential` (and
/// `rolling`, empty unless kept) and stable ids `id`: [`REACH_FLAG_HISTORY`] for every pair with
/// a non-zero bit in its history, [`REACH_FLAG_HIGHER_ID_OWNER`] where the owner's id is the
/// higher one.
pub fn reach_flags_from_history(
    offsets: &[u32],
    partner: &[u32],
    id: &[u64],
    tangential: &[Vector3<f64>],
    rolling: &[Vector3<f64>],
    flags: &mut Vec<u8>,
) {
    let bits = |v: &Vector3<f64>| v.x.to_bits() | v.y.to_bits() | v.z.to_bits();
    flags.clear();
    for i in 0..offsets.len().saturating_sub(1) {
        for k in offsets[i] as usize..offsets[i + 1] as usize {
            let history = (bits(&tangential[k]) | rolling.get(k).map_or(0, bits)) != 0;
            let higher = id[i] > id[partner[k] as usize];
            flags.push(history as u8 * REACH_FLAG_HISTORY | higher as u8 * REACH_FLAG_HIGHER_ID_OWNER);
        }
    }
}

/// The row of each pair of the CSR list `offsets` into `owners` (one entry per pair).
pub fn owners_from_offsets(offsets: &[u32], owners: &mut Vec<u32>) {
    owners.clear();
    owners.reserve_exact(offsets.last().map_or(0, |&n| n as usize));
    for (i, row) in offsets.windows(2).enumerate() {
        owners.extend(std::iter::repeat_n(i as u32, (row[1] - row[0]) as usize));
    }
}

/// History of one pair in contact, saved across a rebuild.
#[derive(Clone, Copy)]
struct SavedHistory {
    low: u32,
    high: u32,
    tangential: Vector3<f64>,
    rolling: Vector3<f64>,
}

impl NeighbourList {
    /// An empty list with the given skin (m); call [`NeighbourList::rebuild`] before use.
    pub fn new(skin: f64, keep_rolling: bool) -> Self {
        Self { skin, keep_rolling, ..Default::default() }
    }

    /// Number of pairs in the list.
    pub fn pair_count(&self) -> usize {
        self.partner.len()
    }

    /// Neighbours of particle `i` as a range into `partner` / `tangential` / `rolling`.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// The old-to-new index map of the last rebuild's reorder (for other per-particle data).
    pub fn last_old_to_new(&self) -> &[u32] {
        &self.scratch.old_to_new
    }

    /// Largest squared displacement of any particle since the last build, m^2.
    pub fn max_displacement_squared(&self, positions: &[Vector3<f64>]) -> f64 {
        positions
            .iter()
            .zip(&self.reference)
            .map(|(p, r)| {
                let d = Vector3::new(p.x - r[0] as f64, p.y - r[1] as f64, p.z - r[2] as f64);
                d.norm_squared()
            })
            .fold(0.0, f64::max)
    }

    /// Rebuilds `reach_flags` from the history and the stable ids `id` (after a restart load)
    /// unless it already has one entry per pair.
    /// Also rebuilds `pair_owner` when it is not one entry per pair.
    pub fn refresh_reach_flags(&mut self, id: &[u64]) {
        if self.reach_flags.len() != self.partner.len() {
            reach_flags_from_history(&self.offsets, &self.partner, id, &self.tangential, &self.rolling, &mut self.reach_flags);
        }
        if self.pair_owner.len() != self.partner.len() {
            owners_from_offsets(&self.offsets, &mut self.pair_owner);
        }
    }

    /// Reorders the particles into cell order and rebuilds the pair list, carrying the contact
    /// history of every pair along. After it, `last_old_to_new()` maps old to new indices.
    pub fn rebuild(&mut self, store: &mut ParticleStore) {
        let n = store.len();
        let max_radius = store.radius.iter().cloned().fold(0.0, f64::max);
        self.grid = CellGrid::covering(&store.position, 2.0 * max_radius + self.skin);
        let grid = self.grid.clone();
        let cells = grid.cell_count();

        // Counting sort by linear cell index (stable, so equal cells keep index order).
        let s = &mut self.scratch;
        s.cell_of.clear();
        s.cell_of.extend(store.position.iter().map(|p| grid.linear(grid.coordinates(p)) as u32));
        s.cell_start.clear();
        s.cell_start.resize(cells + 1, 0);
        for &c in &s.cell_of {
            s.cell_start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            s.cell_start[c + 1] += s.cell_start[c];
        }
        s.new_to_old.clear();
        s.new_to_old.resize(n, 0);
        {
            // Fill positions using a running cursor per cell (reuse `old_to_new` as cursor).
            s.old_to_new.clear();
            s.old_to_new.extend_from_slice(&s.cell_start[..cells]);
            for (old, &c) in s.cell_of.iter().enumerate() {
                let slot = &mut s.old_to_new[c as usize];
                s.new_to_old[*slot as usize] = old as u32;
                *slot += 1;
            }
        }
        let mut old_to_new = std::mem::take(&mut s.old_to_new);
        invert_permutation(&s.new_to_old, &mut old_to_new);
        s.old_to_new = old_to_new;

        // Save the history of pairs in contact, renumbered to the new order.
        let mut saved: Vec<SavedHistory> = Vec::new();
        if self.offsets.len() == n + 1 {
            for i in 0..n {
                for k in self.offsets[i] as usize..self.offsets[i + 1] as usize {
                    let tangential = self.tangential[k];
                    let rolling = if self.keep_rolling { self.rolling[k] } else { Vector3::zeros() };
                    if tangential == Vector3::zeros() && rolling == Vector3::zeros() {
                        continue;
                    }
                    let a = s.old_to_new[i];
                    let b = s.old_to_new[self.partner[k] as usize];
                    saved.push(SavedHistory { low: a.min(b), high: a.max(b), tangential, rolling });
                }
            }
        }
        saved.sort_unstable_by_key(|h| (h.low, h.high));

        store.permute(&s.new_to_old, &mut s.visited);
        let mut cell_of = std::mem::take(&mut s.cell_of);
        crate::particles::permute_in_place(&mut cell_of, &s.new_to_old, &mut s.visited);
        s.cell_of = cell_of;

        // Build the half list with the 13-cell forward stencil.
        self.offsets.clear();
        self.offsets.reserve_exact(n + 1);
        self.partner.clear();
        // The history arrays are 6x the partner array per pair: size them from the last build
        // (10 % headroom) rather than letting them double.
        let expected = self.tangential.len() + self.tangential.len() / 10 + 16;
        self.tangential = Vec::with_capacity(expected);
        self.rolling = if self.keep_rolling { Vec::with_capacity(expected) } else { Vec::new() };
        let forward: Vec<[isize; 3]> = {
            let mut list = Vec::with_capacity(13);
            for ds in -1isize..=1 {
                for dm in -1isize..=1 {
                    for df in -1isize..=1 {
                        if (ds, dm, df) > (0, 0, 0) {
                            list.push([ds, dm, df]);
                        }
                    }
                }
            }
            list
        };
        let mut cursor = 0usize;
        let dims = grid.dims;
        for i in 0..n {
            self.offsets.push(self.partner.len() as u32);
            let pi = store.position[i];
            let ri = store.radius[i];
            let ci = grid.coordinates(&pi);
            let own = s.cell_of[i] as usize;
            let first_row = self.partner.len();
            let consider = |j: usize, partner: &mut Vec<u32>| {
                let reach = ri + store.radius[j] + self.skin;
                if (store.position[j] - pi).norm_squared() < reach * reach {
                    partner.push(j as u32);
                }
            };
            for j in (i + 1)..s.cell_start[own + 1] as usize {
                consider(j, &mut self.partner);
            }
            for offset in &forward {
                let c = [0, 1, 2].map(|k| ci[k] as isize + offset[k]);
                if (0..3).any(|k| c[k] < 0 || c[k] >= dims[k] as isize) {
                    continue;
                }
                let cell = grid.linear(c.map(|x| x as usize));
                for j in s.cell_start[cell] as usize..s.cell_start[cell + 1] as usize {
                    consider(j, &mut self.partner);
                }
            }
            // Attach saved history: `saved` is sorted by (low, high), and owners come in order.
            while cursor < saved.len() && (saved[cursor].low as usize) < i {
                cursor += 1;
            }
            for k in first_row..self.partner.len() {
                let j = self.partner[k];
                let mut tangential = Vector3::zeros();
                let mut rolling = Vector3::zeros();
                let mut m = cursor;
                while m < saved.len() && saved[m].low as usize == i {
                    if saved[m].high == j {
                        tangential = saved[m].tangential;
                        rolling = saved[m].rolling;
                        break;
                    }
                    m += 1;
                }
                self.tangential.push(tangential);
                if self.keep_rolling {
                    self.rolling.push(rolling);
                }
            }
        }
        self.offsets.push(self.partner.len() as u32);
        let slack = |len: usize| len + len / 4 + 64;
        if self.partner.capacity() > slack(self.partner.len()) {
            self.partner.shrink_to_fit();
        }
        if self.tangential.capacity() > slack(self.tangential.len()) {
            self.tangential.shrink_to_fit();
        }
        if self.rolling.capacity() > slack(self.rolling.len()) {
            self.rolling.shrink_to_fit();
        }
        reach_flags_from_history(&self.offsets, &self.partner, &store.id, &self.tangential, &self.rolling, &mut self.reach_flags);
        if self.reach_flags.capacity() > slack(self.reach_flags.len()) {
            self.reach_flags.shrink_to_fit();
        }
        owners_from_offsets(&self.offsets, &mut self.pair_owner);
        if self.pair_owner.capacity() > slack(self.pair_owner.len()) {
            self.pair_owner.shrink_to_fit();
        }

        // Chunks at slab boundaries, about PARTICLES_PER_CHUNK particles each.
        self.chunk_start.clear();
        self.chunk_start.push(0);
        let slab_cells = dims[1] * dims[2];
        for slab in 1..dims[0] {
            let start = s.cell_start[slab * slab_cells];
            let last = *self.chunk_start.last().unwrap_or(&0);
            if (start - last) as usize >= PARTICLES_PER_CHUNK && (n as u32 - start) as usize >= PARTICLES_PER_CHUNK / 2 {
                self.chunk_start.push(start);
            }
        }
        self.chunk_start.push(n as u32);

        // Reference positions for the skin criterion.
        self.reference.clear();
        self.reference.extend(store.position.iter().map(|p| [p.x as f32, p.y as f32, p.z as f32]));
        let largest = store.position.iter().map(|p| p.amax()).fold(0.0, f64::max);
        self.trigger_distance = 0.5 * self.skin - 4.0 * f32::EPSILON as f64 * largest;
        self.builds += 1;
    }

    /// Frees the per-particle scratch arrays of the rebuild (the permutation included), keeping
    /// only the per-cell counts; the next rebuild allocates them again.
    pub fn release_scratch(&mut self) {
        let cell_start = std::mem::take(&mut self.scratch.cell_start);
        self.scratch = Scratch { cell_start, ..Default::default() };
    }

    /// Bytes held (from capacities), scratch included.
    pub fn memory_bytes(&self) -> usize {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        bytes(&self.offsets)
            + bytes(&self.partner)
            + bytes(&self.tangential)
            + bytes(&self.rolling)
            + bytes(&self.reach_flags)
            + bytes(&self.pair_owner)
            + bytes(&self.chunk_start)
            + bytes(&self.reference)
            + bytes(&self.scratch.cell_start)
            + bytes(&self.scratch.cell_of)
            + bytes(&self.scratch.new_to_old)
            + bytes(&self.scratch.old_to_new)
            + bytes(&self.scratch.visited)
    }
}
