//! The schedule of the force pass: which chunk tasks run, in which order, on which thread, and
//! the disjoint `&mut` slices each one gets.
//!
//! Task `c` evaluates the pairs owned by chunk `c` and writes the forces of chunks `c` and
//! `c + 1` (every partner of a pair of chunk `c` is in one of them, see [`crate::neighbour`]);
//! the even tasks reset their two chunks' forces first (and run the fused drift), the odd ones
//! apply the final kick to their two chunks after their forces (chunk 0, which no odd task
//! covers, has a kick-only task after task 0). A force is summed in the same order whatever the
//! schedule, as long as every even task runs before its odd neighbours.
//!
//! One thread runs 0, (kick 0), 2, 1, 4, 3, ...: a chunk's data is still in cache when its second
//! task runs, so a step sweeps memory once. Several threads each take a block of consecutive
//! chunks `lo..hi` (`lo` even, about the same number of particles per block) and run the same
//! order within it, in two stages: first every block's task `lo` at once (which makes chunk
//! `lo` ready for the previous block's last task, `lo - 1`), then the rest of every block at
//! once. So a step has two waits, however many chunks there are, and each thread still sweeps
//! its part of memory once. The blocks change the order in which tasks run, never the order in
//! which a force is summed: the bits are the same with any number of threads.

use nalgebra::Vector3;

use super::wall_forces::WallHistoryEntry;

/// The particle and pair arrays a task or a block writes (particle entries from its first
/// particle, pair entries from its first pair).
pub(super) struct PassSlices<'a> {
    pub position: &'a mut [Vector3<f64>],
    pub velocity: &'a mut [Vector3<f64>],
    pub angular_velocity: &'a mut [Vector3<f64>],
    pub force: &'a mut [Vector3<f64>],
    pub torque: &'a mut [Vector3<f64>],
    pub tangential: &'a mut [Vector3<f64>],
    /// Empty when no rolling history is kept.
    pub rolling: &'a mut [Vector3<f64>],
    pub reach_flags: &'a mut [u8],
}

impl PassSlices<'_> {
    /// The entries `particles` and `pairs` (relative to these slices), borrowed.
    fn range(&mut self, particles: std::ops::Range<usize>, pairs: std::ops::Range<usize>) -> PassSlices<'_> {
        PassSlices {
            position: &mut self.position[particles.clone()],
            velocity: &mut self.velocity[particles.clone()],
            angular_velocity: &mut self.angular_velocity[particles.clone()],
            force: &mut self.force[particles.clone()],
            torque: &mut self.torque[particles],
            tangential: &mut self.tangential[pairs.clone()],
            rolling: if self.rolling.is_empty() { &mut [] } else { &mut self.rolling[pairs.clone()] },
            reach_flags: &mut self.reach_flags[pairs],
        }
    }

    /// The first `particles` and `pairs` entries, and the rest.
    fn split_at(self, particles: usize, pairs: usize) -> (Self, Self) {
        let (x0, x1) = self.position.split_at_mut(particles);
        let (v0, v1) = self.velocity.split_at_mut(particles);
        let (w0, w1) = self.angular_velocity.split_at_mut(particles);
        let (f0, f1) = self.force.split_at_mut(particles);
        let (t0, t1) = self.torque.split_at_mut(particles);
        let (g0, g1) = self.tangential.split_at_mut(pairs);
        let (r0, r1) = if self.rolling.is_empty() { (&mut [][..], &mut [][..]) } else { self.rolling.split_at_mut(pairs) };
        let (l0, l1) = self.reach_flags.split_at_mut(pairs);
        let before = PassSlices { position: x0, velocity: v0, angular_velocity: w0, force: f0, torque: t0, tangential: g0, rolling: r0, reach_flags: l0 };
        let after = PassSlices { position: x1, velocity: v1, angular_velocity: w1, force: f1, torque: t1, tangential: g1, rolling: r1, reach_flags: l1 };
        (before, after)
    }
}

/// One chunk task of the force pass: a chunk and the data it may write (its own chunk and the
/// next one; particle slices start at particle `base`).
pub(super) struct ChunkTask<'a> {
    pub chunk: usize,
    /// Only the final half kick of chunk 0 (which no odd task covers).
    pub kick_only: bool,
    /// First half kick and drift of the range before its forces (even tasks of a fused step).
    pub drift: bool,
    /// Set the range's force/torque to the external values (or zero) first (even tasks; their
    /// ranges cover every particle exactly once).
    pub reset: bool,
    /// Final half kick of the range after its forces (odd tasks).
    pub kick: bool,
    pub base: usize,
    pub slices: PassSlices<'a>,
    pub wall_old: &'a [WallHistoryEntry],
    pub wall_new: &'a mut Vec<WallHistoryEntry>,
    pub external_force: &'a [Vector3<f64>],
    pub external_torque: &'a [Vector3<f64>],
}

/// What every task of a pass reads: the chunking and the read-only inputs.
pub(super) struct PassLayout<'a> {
    /// First particle of each chunk, and the particle count last.
    pub chunk_start: &'a [u32],
    /// CSR offsets of the half neighbour list.
    pub offsets: &'a [u32],
    /// Whether the even tasks run the first half kick and drift.
    pub drift: bool,
    /// Wall contact history of the last step, per chunk.
    pub wall_history: &'a [Vec<WallHistoryEntry>],
    /// External force and torque per particle (empty when unused).
    pub external_force: &'a [Vector3<f64>],
    pub external_torque: &'a [Vector3<f64>],
}

impl PassLayout<'_> {
    fn chunks(&self) -> usize {
        self.chunk_start.len() - 1
    }

    /// First particle of chunk `c` (the particle count for `c` = the number of chunks).
    fn particle(&self, c: usize) -> usize {
        self.chunk_start[c.min(self.chunks())] as usize
    }

    /// First pair of chunk `c`.
    fn pair(&self, c: usize) -> usize {
        self.offsets[self.particle(c)] as usize
    }
}

/// The mutable arrays of the chunks `first..end` of a pass (particle, pair and per-chunk
/// entries), to be handed out to their tasks.
pub(super) struct ChunkArrays<'a> {
    pub first: usize,
    pub end: usize,
    pub slices: PassSlices<'a>,
    pub wall_new: &'a mut [Vec<WallHistoryEntry>],
}

impl<'a> ChunkArrays<'a> {
    /// The same arrays, borrowed for a shorter time (to split them once per stage).
    pub fn reborrow(&mut self) -> ChunkArrays<'_> {
        let (particles, pairs) = (self.slices.position.len(), self.slices.tangential.len());
        ChunkArrays { first: self.first, end: self.end, slices: self.slices.range(0..particles, 0..pairs), wall_new: self.wall_new }
    }

    /// Splits off the chunks from `at` on (`first <= at <= end`).
    fn split(self, at: usize, layout: &PassLayout) -> (Self, Self) {
        assert!(self.first <= at && at <= self.end, "chunk split outside the block");
        let particles = layout.particle(at) - layout.particle(self.first);
        let pairs = layout.pair(at) - layout.pair(self.first);
        let (s0, s1) = self.slices.split_at(particles, pairs);
        let (h0, h1) = self.wall_new.split_at_mut(at - self.first);
        (ChunkArrays { first: self.first, end: at, slices: s0, wall_new: h0 }, ChunkArrays { first: at, end: self.end, slices: s1, wall_new: h1 })
    }

    /// Splits at each of `cuts` (increasing, within the block): `cuts.len() + 1` pieces.
    pub fn split_at_chunks(self, cuts: &[usize], layout: &PassLayout) -> Vec<Self> {
        let mut pieces = Vec::with_capacity(cuts.len() + 1);
        let mut rest = self;
        for &at in cuts {
            let (before, after) = rest.split(at, layout);
            pieces.push(before);
            rest = after;
        }
        pieces.push(rest);
        pieces
    }

    /// Task `chunk` (or the kick-only task of chunk 0), borrowing its slices from the block,
    /// which must hold them (it panics otherwise: a scheduling error).
    pub fn task<'b>(&'b mut self, chunk: usize, kick_only: bool, layout: &PassLayout<'b>) -> ChunkTask<'b> {
        let chunks = layout.chunks();
        let particles = if kick_only { 0..layout.particle(1) } else { layout.particle(chunk)..layout.particle((chunk + 2).min(chunks)) };
        let pairs = if kick_only { 0..0 } else { layout.pair(chunk)..layout.pair(chunk + 1) };
        let (p0, q0) = (layout.particle(self.first), layout.pair(self.first));
        let local = particles.start - p0..particles.end - p0;
        let local_pairs = pairs.start - q0..pairs.end - q0;
        let even = chunk % 2 == 0 && !kick_only;
        let external = |values: &'b [Vector3<f64>]| if even && !values.is_empty() { &values[particles.clone()] } else { &[][..] };
        ChunkTask {
            chunk,
            kick_only,
            drift: layout.drift && even,
            reset: even,
            kick: !even,
            base: particles.start,
            slices: self.slices.range(local, local_pairs),
            wall_old: if kick_only { &[] } else { &layout.wall_history[chunk] },
            // A kick-only task runs no wall pass; chunk 0's own list stands in.
            wall_new: &mut self.wall_new[chunk - self.first],
            external_force: external(layout.external_force),
            external_torque: external(layout.external_torque),
        }
    }
}

/// The tasks of the block of chunks `lo..hi` (`lo` even; `hi` even or the number of chunks) in
/// the cache-friendly order, as `(chunk, kick_only)`: `lo` (then the kick of chunk 0 if `lo` is
/// 0), `lo + 2`, `lo + 1`, `lo + 4`, `lo + 3`, ..., and last the odd task `hi - 1` when `hi` is
/// even (it writes chunk `hi`, the next block's first, whose even task ran in the first stage).
pub(super) fn block_order(lo: usize, hi: usize) -> Vec<(usize, bool)> {
    debug_assert!(lo % 2 == 0 && lo < hi);
    let mut order = Vec::with_capacity(hi - lo + 2);
    for c in (lo..hi).step_by(2) {
        order.push((c, false));
        if c == 0 {
            order.push((0, true));
        } else if c > lo {
            order.push((c - 1, false));
        }
    }
    if hi % 2 == 0 {
        order.push((hi - 1, false));
    }
    order
}

/// The first chunk of the second-stage piece of the block starting at chunk `lo`. The first
/// stage runs only the first task of each block's order (task `lo`), so that the blocks' first
/// stages are the same size; the second stage runs the rest on chunks `lo + 1` on, and for the
/// first block on chunk 0 too, whose kick-only task follows task 0 in its order.
pub(super) fn second_stage_first_chunk(lo: usize) -> usize {
    if lo == 0 {
        0
    } else {
        lo + 1
    }
}

/// Blocks for `threads` threads over `chunks` chunks: one per thread, each at least two chunks.
fn block_count(chunks: usize, threads: usize) -> usize {
    threads.min(chunks / 2).max(1)
}

/// Block boundaries for `threads` threads: `[0, m1, ..., chunks]` with every inner boundary even
/// and every block at least two chunks long, each block holding about the same number of
/// particles. Fewer blocks when there are too few chunks.
pub(super) fn block_bounds(chunk_start: &[u32], threads: usize) -> Vec<usize> {
    let chunks = chunk_start.len() - 1;
    let blocks = block_count(chunks, threads);
    let total = chunk_start[chunks] as u64;
    let mut bounds = vec![0usize];
    for b in 1..blocks {
        let target = total * b as u64 / blocks as u64;
        let lowest = bounds[bounds.len() - 1] + 2;
        let highest = chunks - 2 * (blocks - b);
        // The even chunk boundary nearest the target within the room left.
        let mut best = lowest;
        let mut c = lowest;
        while c <= highest {
            let distance = |c: usize| (chunk_start[c] as i64 - target as i64).unsigned_abs();
            if distance(c) < distance(best) {
                best = c;
            }
            c += 2;
        }
        bounds.push(best);
    }
    bounds.push(chunks);
    bounds
}

/// Steps over which the blocks' times are summed before a boundary may move.
const BALANCE_WINDOW: u32 = 16;

/// Block bounds kept from step to step and moved towards equal times: the time of a block
/// depends on its walls, its contacts and the speed of the core that runs it, not only on its
/// particle count. Where two neighbouring blocks' times over [`BALANCE_WINDOW`] steps differ by
/// more than two and a half chunks' worth, their boundary moves by two chunks towards the slower
/// one (a move changes the difference by about four chunks' worth, so the bounds settle instead
/// of oscillating). Only the schedule moves: the results are the same bits whatever the bounds.
#[derive(Debug, Clone, Default)]
pub(crate) struct BlockBalance {
    bounds: Vec<usize>,
    /// Seconds per block summed over the current window.
    seconds: Vec<f64>,
    steps: u32,
}

impl BlockBalance {
    /// The bounds for this pass: those kept, unless the chunk or thread count changed.
    pub fn bounds(&mut self, chunk_start: &[u32], threads: usize) -> &[usize] {
        let chunks = chunk_start.len() - 1;
        if self.bounds.len() != block_count(chunks, threads) + 1 || self.bounds.last() != Some(&chunks) {
            self.bounds = block_bounds(chunk_start, threads);
            self.seconds = vec![0.0; self.bounds.len() - 1];
            self.steps = 0;
        }
        &self.bounds
    }

    /// Adds the seconds each block of the last pass took (in block order).
    pub fn record(&mut self, seconds: &[f64]) {
        if seconds.len() != self.seconds.len() || seconds.len() < 2 {
            return;
        }
        for (sum, s) in self.seconds.iter_mut().zip(seconds) {
            *sum += s;
        }
        self.steps += 1;
        if self.steps < BALANCE_WINDOW {
            return;
        }
        let chunks = *self.bounds.last().expect("bounds end with the chunk count") as f64;
        let per_chunk = self.seconds.iter().sum::<f64>() / chunks;
        for k in 1..self.bounds.len() - 1 {
            let (lower, upper) = (self.seconds[k - 1], self.seconds[k]);
            if lower - upper > 2.5 * per_chunk && self.bounds[k] >= self.bounds[k - 1] + 4 {
                self.bounds[k] -= 2;
            } else if upper - lower > 2.5 * per_chunk && self.bounds[k + 1] >= self.bounds[k] + 4 {
                self.bounds[k] += 2;
            }
        }
        self.seconds.iter_mut().for_each(|s| *s = 0.0);
        self.steps = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: a block whose chunks cost twice as much per chunk (say, a slower core) must
    // end with about half as many chunks, within the two-chunk step of a move; the bounds stay
    // even and at least two chunks apart and then stop moving.
    #[test]
    fn balance_moves_bounds_towards_equal_times() {
        let chunks = 60usize;
        let chunk_start: Vec<u32> = (0..=chunks as u32).map(|c| c * 500).collect();
        let mut balance = BlockBalance::default();
        let mut history = Vec::new();
        for _ in 0..200 * BALANCE_WINDOW {
            let bounds = balance.bounds(&chunk_start, 2).to_vec();
            history.push(bounds[1]);
            let seconds = [(bounds[1] - bounds[0]) as f64 * 2.0, (bounds[2] - bounds[1]) as f64];
            balance.record(&seconds);
        }
        let end = *history.last().unwrap();
        assert_eq!(history[0], 30, "particle-count split first");
        assert!(end % 2 == 0 && (18..=22).contains(&end), "ends at {end} (balanced: 20)");
        assert!(history[history.len() - 20 * BALANCE_WINDOW as usize..].iter().all(|&b| b == end), "still moving");
    }

    // Reference: the rules of the module documentation. Every task runs exactly once, the even
    // task of every chunk before the odd task that also writes it, and each block's tasks touch
    // only its chunks (stage 2: lo + 1 ..= hi; stage 1: lo, lo + 1), for any number of chunks
    // and threads.
    #[test]
    fn blocks_run_every_task_once_in_a_valid_order() {
        for chunks in 1..40usize {
            let chunk_start: Vec<u32> = (0..=chunks as u32).map(|c| c * 1000 + c * c).collect();
            for threads in 1..6 {
                let bounds = block_bounds(&chunk_start, threads);
                assert_eq!((bounds[0], *bounds.last().unwrap()), (0, chunks));
                let mut when = vec![None; chunks + 1];
                let mut time = 0;
                let stages: Vec<Vec<(usize, bool)>> = bounds.windows(2).map(|w| block_order(w[0], w[1])).collect();
                for (b, order) in stages.iter().enumerate() {
                    let (lo, hi) = (bounds[b], bounds[b + 1]);
                    assert!(lo % 2 == 0 && (hi - lo >= 2 || bounds.len() == 2), "{bounds:?}");
                    for (k, &(c, kick_only)) in order.iter().enumerate() {
                        // The chunks the task writes, and those its piece of the block holds.
                        let (first, last) = if kick_only { (0, 0) } else { (c, (c + 1).min(chunks - 1)) };
                        let (own_lo, own_hi) = if k == 0 { (lo, lo + 1) } else { (second_stage_first_chunk(lo), hi) };
                        assert!(own_lo <= first && last <= own_hi, "task {c} (stage of entry {k}) outside its piece of block {lo}..{hi}");
                    }
                }
                // Stage 1 of every block, then stage 2 of every block (the threads' order
                // within a stage does not matter: their chunks are disjoint).
                for stage in 0..2 {
                    for order in &stages {
                        let part = if stage == 0 { &order[..1] } else { &order[1..] };
                        for &(c, kick_only) in part {
                            let key = if kick_only { chunks } else { c };
                            assert!(when[key].is_none(), "task {c} twice");
                            when[key] = Some(time);
                            time += 1;
                        }
                    }
                }
                for c in 0..chunks {
                    assert!(when[c].is_some(), "task {c} never runs ({chunks} chunks, {threads} threads)");
                    if c % 2 == 1 {
                        assert!(when[c - 1] < when[c], "odd task {c} before even task {}", c - 1);
                        if c + 1 < chunks {
                            assert!(when[c + 1] < when[c], "odd task {c} before even task {}", c + 1);
                        }
                    }
                }
                assert!(when[chunks] > when[0], "kick of chunk 0 before task 0");
            }
        }
    }
}
