//! Hertz-Mindlin pair forces two pairs at a time in the two lanes of an SSE2 register.
//!
//! Why: a touching pair costs five square roots and up to six divisions whose latency the
//! one-pair loop cannot hide; packed `sqrtpd` / `divpd` on two lanes cost about what one scalar
//! operation costs, and the two pairs' dependency chains overlap. SSE2 is part of every x86-64
//! processor, so this needs no feature check; the AVX2 build of the same code only changes the
//! instruction encoding.
//!
//! Same bits as [`PairPass::run_hertz_mindlin`]: every lane performs the same IEEE operations
//! in the same order (packed square root and division are correctly rounded like the scalar
//! ones; no fused multiply-add is used anywhere), branches become lane selects of values that
//! are computed either way, and the forces are summed one pair after the other in list order by
//! scalar code, exactly as the one-pair loop sums them. The unit test below checks the bits.

#![cfg(target_arch = "x86_64")]

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use nalgebra::Vector3;

use super::pair_forces::{OverlapRecord, PairPass};
use crate::contact::normal_hertz::SQRT_FIVE_SIXTHS;
use crate::contact::PairProps;
use crate::neighbour::{REACH_FLAG_HIGHER_ID_OWNER, REACH_FLAG_HISTORY};

/// Two f64 lanes.
#[derive(Clone, Copy)]
struct F2(__m128d);

impl F2 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY (all intrinsics in this file): SSE2 is part of the x86-64 baseline.
        unsafe { F2(_mm_set1_pd(x)) }
    }
    #[inline(always)]
    fn new(lane0: f64, lane1: f64) -> Self {
        unsafe { F2(_mm_set_pd(lane1, lane0)) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        unsafe { F2(_mm_sqrt_pd(self.0)) }
    }
    /// `f64::max(self, 0.0)` per lane (0 for NaN, as `maxsd` with a zero second operand).
    #[inline(always)]
    fn max_zero(self) -> Self {
        unsafe { F2(_mm_max_pd(self.0, _mm_setzero_pd())) }
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Mask {
        unsafe { Mask(_mm_cmpgt_pd(self.0, other.0)) }
    }
    #[inline(always)]
    fn le(self, other: Self) -> Mask {
        unsafe { Mask(_mm_cmple_pd(self.0, other.0)) }
    }
    #[inline(always)]
    fn lanes(self) -> [f64; 2] {
        let mut out = [0.0; 2];
        unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
}

impl Add for F2 {
    type Output = F2;
    #[inline(always)]
    fn add(self, o: F2) -> F2 {
        unsafe { F2(_mm_add_pd(self.0, o.0)) }
    }
}
impl Sub for F2 {
    type Output = F2;
    #[inline(always)]
    fn sub(self, o: F2) -> F2 {
        unsafe { F2(_mm_sub_pd(self.0, o.0)) }
    }
}
impl Mul for F2 {
    type Output = F2;
    #[inline(always)]
    fn mul(self, o: F2) -> F2 {
        unsafe { F2(_mm_mul_pd(self.0, o.0)) }
    }
}
impl Div for F2 {
    type Output = F2;
    #[inline(always)]
    fn div(self, o: F2) -> F2 {
        unsafe { F2(_mm_div_pd(self.0, o.0)) }
    }
}
impl Neg for F2 {
    type Output = F2;
    /// Flips the sign bit, as scalar negation does.
    #[inline(always)]
    fn neg(self) -> F2 {
        unsafe { F2(_mm_xor_pd(self.0, _mm_set1_pd(-0.0))) }
    }
}

/// Per-lane condition (all bits set = true).
#[derive(Clone, Copy)]
struct Mask(__m128d);

impl Mask {
    /// `if self { a } else { b }` per lane.
    #[inline(always)]
    fn select(self, a: F2, b: F2) -> F2 {
        unsafe { F2(_mm_or_pd(_mm_and_pd(self.0, a.0), _mm_andnot_pd(self.0, b.0))) }
    }
    /// True if some lane is true.
    #[inline(always)]
    fn any(self) -> bool {
        unsafe { _mm_movemask_pd(self.0) != 0 }
    }
    /// True if both lanes are true.
    #[inline(always)]
    fn all(self) -> bool {
        unsafe { _mm_movemask_pd(self.0) == 3 }
    }
    #[inline(always)]
    fn select3(self, a: V2, b: V2) -> V2 {
        V2 { x: self.select(a.x, b.x), y: self.select(a.y, b.y), z: self.select(a.z, b.z) }
    }
}

/// Two 3-vectors, one per lane, by component.
#[derive(Clone, Copy)]
struct V2 {
    x: F2,
    y: F2,
    z: F2,
}

impl V2 {
    #[inline(always)]
    fn load(a: &Vector3<f64>, b: &Vector3<f64>) -> Self {
        unsafe {
            let xy_a = _mm_loadu_pd(a.as_ptr());
            let xy_b = _mm_loadu_pd(b.as_ptr());
            V2 {
                x: F2(_mm_unpacklo_pd(xy_a, xy_b)),
                y: F2(_mm_unpackhi_pd(xy_a, xy_b)),
                z: F2(_mm_loadh_pd(_mm_load_sd(&a.z), &b.z)),
            }
        }
    }
    #[inline(always)]
    fn zero() -> Self {
        let z = F2::splat(0.0);
        V2 { x: z, y: z, z }
    }
    #[inline(always)]
    fn lane(self, k: usize) -> Vector3<f64> {
        Vector3::new(self.x.lanes()[k], self.y.lanes()[k], self.z.lanes()[k])
    }
    #[inline(always)]
    fn add(self, o: V2) -> V2 {
        V2 { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
    #[inline(always)]
    fn sub(self, o: V2) -> V2 {
        V2 { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
    #[inline(always)]
    fn scale(self, s: F2) -> V2 {
        V2 { x: self.x * s, y: self.y * s, z: self.z * s }
    }
    #[inline(always)]
    fn div(self, s: F2) -> V2 {
        V2 { x: self.x / s, y: self.y / s, z: self.z / s }
    }
    #[inline(always)]
    fn neg(self) -> V2 {
        V2 { x: -self.x, y: -self.y, z: -self.z }
    }
    /// nalgebra's 3-vector dot product: (a.x b.x + a.y b.y) + a.z b.z.
    #[inline(always)]
    fn dot(self, o: V2) -> F2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// nalgebra's `norm_squared` (the first term added to zero changes no bit of a square).
    #[inline(always)]
    fn norm_squared(self) -> F2 {
        self.dot(self)
    }
    /// nalgebra's cross product.
    #[inline(always)]
    fn cross(self, b: V2) -> V2 {
        V2 {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }
}

/// The material-pair properties of the two lanes.
#[derive(Clone, Copy)]
struct LaneProps {
    youngs: F2,
    shear: F2,
    beta: F2,
    friction: F2,
    damping_scale: F2,
}

impl LaneProps {
    #[inline(always)]
    fn pair(a: &PairProps, b: &PairProps) -> Self {
        LaneProps {
            youngs: F2::new(a.effective_youngs_modulus, b.effective_youngs_modulus),
            shear: F2::new(a.effective_shear_modulus, b.effective_shear_modulus),
            beta: F2::new(a.damping_factor, b.damping_factor),
            friction: F2::new(a.friction, b.friction),
            damping_scale: F2::new(a.tangential_damping_scale, b.tangential_damping_scale),
        }
    }

    #[inline(always)]
    fn splat(p: &PairProps) -> Self {
        Self::pair(p, p)
    }
}

/// The filter pass of [`PairPass::two_lane_with`]: writes the pairs of the rows `offsets`
/// (the owners `owners`, whose pairs are `partner`, with history `tangential`) whose centre
/// distance is below the contact reach to the front of `queue` (in list order) and returns how
/// many there are; the others lose their history. A function of its own so that its loop has
/// the registers to itself. `uniform_reach`: the contact reach of every pair (m) when all
/// particles are equal (the same value `ri + rj` gives, so the same test).
///
/// # Panics
/// If a partner or owner does not index `position` (from `base`) and `radius`, or `queue` is
/// shorter than the number of pairs.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn queue_within_reach(
    offsets: &[u32],
    partner: &[u32],
    radius: &[f64],
    owners: std::ops::Range<usize>,
    base: usize,
    position: &[Vector3<f64>],
    tangential: &mut [Vector3<f64>],
    reach_flags: &mut [u8],
    queue: &mut [Queued],
    uniform_reach: Option<f64>,
) -> usize {
    /// The same loop compiled for AVX2 (three-operand forms save register copies).
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn avx2<const UNIFORM: bool>(
        offsets: &[u32],
        partner: &[u32],
        radius: &[f64],
        owners: std::ops::Range<usize>,
        base: usize,
        position: &[Vector3<f64>],
        tangential: &mut [Vector3<f64>],
        reach_flags: &mut [u8],
        queue: &mut [Queued],
        reach: f64,
    ) -> usize {
        filter_body::<UNIFORM>(offsets, partner, radius, owners, base, position, tangential, reach_flags, queue, reach)
    }
    let (uniform, reach) = (uniform_reach.is_some(), uniform_reach.unwrap_or(0.0));
    let args = (offsets, partner, radius, owners, base, position);
    if std::arch::is_x86_feature_detected!("avx2") {
        let (o, p, r, w, b, x) = args;
        // SAFETY: the processor supports AVX2 (checked just above).
        unsafe {
            return if uniform {
                avx2::<true>(o, p, r, w, b, x, tangential, reach_flags, queue, reach)
            } else {
                avx2::<false>(o, p, r, w, b, x, tangential, reach_flags, queue, reach)
            };
        }
    }
    let (o, p, r, w, b, x) = args;
    if uniform {
        filter_body::<true>(o, p, r, w, b, x, tangential, reach_flags, queue, reach)
    } else {
        filter_body::<false>(o, p, r, w, b, x, tangential, reach_flags, queue, reach)
    }
}

/// The loop of [`queue_within_reach`]; with `UNIFORM`, every pair's reach is `uniform_reach`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn filter_body<const UNIFORM: bool>(
    offsets: &[u32],
    partner: &[u32],
    radius: &[f64],
    owners: std::ops::Range<usize>,
    base: usize,
    position: &[Vector3<f64>],
    tangential: &mut [Vector3<f64>],
    reach_flags: &mut [u8],
    queue: &mut [Queued],
    uniform_reach: f64,
) -> usize {
    let reach_squared = uniform_reach * uniform_reach;
    // What makes the unchecked reads below sound: every owner and partner indexes `position`
    // from `base` and `radius` (one vectorised pass over the partners).
    let span = position.len();
    let (lowest, highest) = partner.iter().fold((u32::MAX, 0u32), |(lo, hi), &j| (lo.min(j), hi.max(j)));
    assert!(
        offsets.len() == owners.len() + 1
            && owners.start >= base
            && owners.end <= base + span
            && radius.len() >= base + span
            && tangential.len() == partner.len()
            && reach_flags.len() == partner.len()
            && queue.len() >= partner.len()
            && partner.len() < 1 << 31
            && (partner.is_empty() || (lowest as usize >= base && (highest as usize) < base + span)),
        "pair pass: inconsistent neighbour list"
    );
    let first_pair = offsets[0] as usize;
    let mut queued = 0usize;
    for (row, i) in owners.enumerate() {
        // SAFETY: see the assertion above.
        let (xi, ri) = unsafe { (*position.get_unchecked(i - base), *radius.get_unchecked(i)) };
        let row = offsets[row] as usize - first_pair..offsets[row + 1] as usize - first_pair;
        let history_start = row.start;
        let history_row = &mut tangential[row.clone()];
        for (k, (&j, flag)) in partner[row.clone()].iter().zip(reach_flags[row].iter_mut()).enumerate() {
            let j = j as usize;
            // SAFETY: see the assertion above.
            let xj = unsafe { position.get_unchecked(j - base) };
            let d = xi - xj;
            let limit = if UNIFORM {
                reach_squared
            } else {
                // SAFETY: see the assertion above.
                let reach = ri + unsafe { *radius.get_unchecked(j) };
                reach * reach
            };
            // 1 or 0, hidden from the optimiser, which would otherwise branch on it.
            let within = opaque((d.norm_squared() < limit) as u64);
            let old = *flag;
            let higher = old & REACH_FLAG_HIGHER_ID_OWNER;
            queue[queued] = Queued { owner: i as u32, partner: j as u32, history: (history_start + k) as u32 | u32::from(higher) << 30 };
            queued += within as usize;
            // Not within reach: the contact (if any) has ended, its history is forgotten.
            // `within` itself is unpredictable (in a bed at rest most pairs touch only within
            // rounding), so it must not steer a branch; the one branch left is taken only by a
            // pair that has just left reach, which is rare. The history of a pair is read only
            // here and in the kernel (for pairs within reach), so a pair out of reach costs a
            // byte of traffic, not 24.
            if u64::from(old & REACH_FLAG_HISTORY) > within {
                history_row[k] = Vector3::zeros();
            }
            *flag = higher | within as u8 * REACH_FLAG_HISTORY;
        }
    }
    queued
}

/// `x`, through an empty `asm` block, so that the optimiser cannot turn arithmetic on a 0/1
/// comparison result back into a branch on the comparison.
#[inline(always)]
fn opaque(mut x: u64) -> u64 {
    // SAFETY: the block is empty; it only claims to have changed the register holding `x`.
    unsafe { std::arch::asm!("/* {0} */", inout(reg) x, options(pure, nomem, nostack, preserves_flags)) };
    x
}

/// The radii, contact reach and effective radius and mass of the two lanes' pairs.
#[derive(Clone, Copy)]
struct LaneSpheres {
    ri: F2,
    rj: F2,
    reach: F2,
    effective_radius: F2,
    effective_mass: F2,
}

impl LaneSpheres {
    /// From the radii and masses of the owners (`i`) and partners (`j`): one division for both
    /// effective quantities, as in the one-pair loop.
    #[inline(always)]
    fn pair(ri: F2, rj: F2, mi: F2, mj: F2) -> Self {
        let reach = ri + rj;
        let mass_sum = mi + mj;
        let inverse = F2::splat(1.0) / (reach * mass_sum);
        LaneSpheres {
            ri,
            rj,
            reach,
            effective_radius: ri * rj * mass_sum * inverse,
            effective_mass: mi * mj * reach * inverse,
        }
    }

    /// The same for pairs of equal spheres (the same operations, so the same bits).
    #[inline(always)]
    fn uniform(u: &super::pair_forces::UniformSpheres) -> Self {
        let (r, m) = (F2::splat(u.radius), F2::splat(u.mass));
        Self::pair(r, r, m, m)
    }
}

/// A pair whose centre distance is below the contact reach: owner, partner, and the index of its
/// history in the task's history slice with, in bit 31, [`REACH_FLAG_HIGHER_ID_OWNER`] (the
/// history changes sign on the owner's side).
#[derive(Clone, Copy, Default)]
struct Queued {
    owner: u32,
    partner: u32,
    history: u32,
}

/// The history index part of [`Queued::history`].
const HISTORY_INDEX: u32 = (1 << 31) - 1;

/// Reused scratch space of one thread.
#[derive(Default)]
struct Scratch {
    queue: Vec<Queued>,
    /// Sum of the pair forces / torques of each owner row (the one-pair loop's `fi` / `ti`).
    row_force: Vec<Vector3<f64>>,
    row_torque: Vec<Vector3<f64>>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

impl PairPass<'_> {
    /// [`PairPass::run_hertz_mindlin`] two pairs at a time (same arguments, same bits).
    ///
    /// Three passes, none with a data-dependent branch in its inner loop (in a bed at rest most
    /// neighbour pairs touch only within rounding, which no branch predictor can guess): the
    /// pairs within reach are queued (the others lose their history), the queue is evaluated
    /// two pairs at a time and summed in queue order, then each owner row's sum is added to
    /// the owner, which is what the one-pair loop does at the end of each row (nothing else
    /// touches an owner's force after its row: partners have higher indices).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn run_hertz_mindlin_two_lane(
        &self,
        owners: std::ops::Range<usize>,
        base: usize,
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        angular_velocity: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        tangential: &mut [Vector3<f64>],
        reach_flags: &mut [u8],
    ) -> OverlapRecord {
        SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let Scratch { queue, row_force, row_torque } = &mut *scratch;
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor supports AVX2 (checked just above).
                unsafe {
                    self.two_lane_avx2(
                        owners,
                        base,
                        position,
                        velocity,
                        angular_velocity,
                        force,
                        torque,
                        tangential,
                        reach_flags,
                        queue,
                        row_force,
                        row_torque,
                    )
                }
            } else {
                self.two_lane_with(
                    owners,
                    base,
                    position,
                    velocity,
                    angular_velocity,
                    force,
                    torque,
                    tangential,
                    reach_flags,
                    queue,
                    row_force,
                    row_torque,
                )
            }
        })
    }

    /// [`Self::two_lane_with`] compiled for AVX2: the three-operand (VEX) forms of the same SSE2
    /// operations save the register copies of the two-operand forms. Only `avx2` is enabled, not
    /// `fma`, so no multiply-add is fused and the bits are those of the SSE2 build.
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn two_lane_avx2(
        &self,
        owners: std::ops::Range<usize>,
        base: usize,
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        angular_velocity: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        tangential: &mut [Vector3<f64>],
        reach_flags: &mut [u8],
        queue: &mut Vec<Queued>,
        row_force: &mut Vec<Vector3<f64>>,
        row_torque: &mut Vec<Vector3<f64>>,
    ) -> OverlapRecord {
        self.two_lane_with(
            owners,
            base,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            tangential,
            reach_flags,
            queue,
            row_force,
            row_torque,
        )
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn two_lane_with(
        &self,
        owners: std::ops::Range<usize>,
        base: usize,
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        angular_velocity: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        tangential: &mut [Vector3<f64>],
        reach_flags: &mut [u8],
        queue: &mut Vec<Queued>,
        row_force: &mut Vec<Vector3<f64>>,
        row_torque: &mut Vec<Vector3<f64>>,
    ) -> OverlapRecord {
        let s = &self.particles;
        let first_pair = self.offsets[owners.start] as usize;
        let last_pair = self.offsets[owners.end] as usize;
        let pairs = last_pair - first_pair;
        // What makes the unchecked indexing of `two_pairs` sound: every queued owner, partner
        // and history index passed the checked indexing of the filter loop below, and these
        // lengths hold.
        let span = position.len();
        assert!(
            velocity.len() == span
                && angular_velocity.len() == span
                && force.len() == span
                && torque.len() == span
                && tangential.len() >= pairs
                && [s.radius.len(), s.mass.len(), s.id.len(), s.material.len()].iter().all(|&len| len >= base + span)
                && owners.start >= base
                && owners.end <= base + span,
            "pair pass: inconsistent slices"
        );
        let uniform = (self.table.material_count() == 1).then(|| LaneProps::splat(self.table.pair(0, 0)));
        let spheres = self.uniform.map(|u| LaneSpheres::uniform(&u));
        // Room for every pair plus the duplicate of an odd last pair; written by index so the
        // append has no branch. Entries are written before they are read, so stale entries of
        // an earlier call need no clearing.
        if queue.len() < pairs + 2 {
            queue.resize(pairs + 2, Queued::default());
        }
        let mut queued = queue_within_reach(
            &self.offsets[owners.start..owners.end + 1],
            &self.partner[first_pair..last_pair],
            s.radius,
            owners.clone(),
            base,
            position,
            &mut tangential[..pairs],
            &mut reach_flags[..pairs],
            queue,
            self.uniform.map(|u| u.radius + u.radius),
        );
        if queued % 2 == 1 {
            // An odd last pair: lane 1 repeats it and is discarded.
            queue[queued] = queue[queued - 1];
        }
        // The row sums are zero between calls (each is reset when it is flushed below).
        let rows = owners.len();
        if row_force.len() < rows {
            row_force.resize(rows, Vector3::zeros());
            row_torque.resize(rows, Vector3::zeros());
        }
        let mut record = OverlapRecord::default();
        let owner_base = owners.start;
        for q in queue[..queued.next_multiple_of(2)].chunks_exact(2) {
            let used = if queued >= 2 { 2 } else { queued };
            queued = queued.saturating_sub(2);
            // SAFETY: see the assertion above; the queue holds only indices the filter checked.
            unsafe { self.two_pairs(
                [q[0], q[1]],
                used,
                uniform.as_ref(),
                spheres.as_ref(),
                base,
                owner_base,
                position,
                velocity,
                angular_velocity,
                force,
                torque,
                tangential,
                row_force,
                row_torque,
                &mut record,
            ) };
        }
        for (k, i) in owners.enumerate() {
            force[i - base] += std::mem::take(&mut row_force[k]);
            torque[i - base] += std::mem::take(&mut row_torque[k]);
        }
        record
    }

    /// Evaluates the pairs `queue[0]` and `queue[1]` (distance below contact reach) and adds the
    /// first `used` of them, in order, to the owner rows' sums and the partners' forces.
    /// `uniform`: the material properties when all pairs share them.
    ///
    /// # Safety
    /// Owners and partners must index the particle slices (`index - base` below their common
    /// length, `index` below the lengths of the `particles` arrays), owners must lie in the rows
    /// of `row_force` / `row_torque` from `owner_base`, and history indices in `tangential`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    unsafe fn two_pairs(
        &self,
        queue: [Queued; 2],
        used: usize,
        uniform: Option<&LaneProps>,
        spheres: Option<&LaneSpheres>,
        base: usize,
        owner_base: usize,
        position: &[Vector3<f64>],
        velocity: &[Vector3<f64>],
        angular_velocity: &[Vector3<f64>],
        force: &mut [Vector3<f64>],
        torque: &mut [Vector3<f64>],
        tangential: &mut [Vector3<f64>],
        row_force: &mut [Vector3<f64>],
        row_torque: &mut [Vector3<f64>],
        record: &mut OverlapRecord,
    ) {
        let s = &self.particles;
        let [a, b] = queue;
        let (ia, ib, ja, jb) = (a.owner as usize, b.owner as usize, a.partner as usize, b.partner as usize);
        let (ha, hb) = ((a.history & HISTORY_INDEX) as usize, (b.history & HISTORY_INDEX) as usize);
        // Unchecked reads (see the safety conditions).
        let radius = |i: usize| *s.radius.get_unchecked(i);
        let mass = |i: usize| *s.mass.get_unchecked(i);
        #[inline(always)]
        unsafe fn at_base(values: &[Vector3<f64>], i: usize, base: usize) -> &Vector3<f64> {
            values.get_unchecked(i - base)
        }
        let at = |values: &'_ [Vector3<f64>], i: usize| -> Vector3<f64> { *at_base(values, i, base) };
        let props = match uniform {
            Some(p) => *p,
            None => {
                let material = |i: usize| *s.material.get_unchecked(i);
                LaneProps::pair(self.table.pair(material(ia), material(ja)), self.table.pair(material(ib), material(jb)))
            }
        };
        let LaneProps { youngs, shear, beta, friction, damping_scale } = props;
        let LaneSpheres { ri, rj, reach, effective_radius, effective_mass } = match spheres {
            Some(s) => *s,
            None => LaneSpheres::pair(
                F2::new(radius(ia), radius(ib)),
                F2::new(radius(ja), radius(jb)),
                F2::new(mass(ia), mass(ib)),
                F2::new(mass(ja), mass(jb)),
            ),
        };
        // History is stored from the lower-id side: -1 where the owner has the higher id (bit 31
        // of the queue entry, from the reach flags of the neighbour build), as `id(i) < id(j)`
        // gives in the one-pair loop.
        let sign_of = |q: Queued| f64::from_bits(1.0f64.to_bits() | u64::from(q.history >> 31) << 63);
        let sign = F2::new(sign_of(a), sign_of(b));
        let dt = F2::splat(self.dt);
        let zero = F2::splat(0.0);

        let d = V2::load(&at(position, ia), &at(position, ib)).sub(V2::load(&at(position, ja), &at(position, jb)));
        let distance = d.norm_squared().sqrt();
        let overlap = reach - distance;
        // `!(overlap > 0)`: touching only within rounding, no force and no history.
        let active = overlap.gt(zero);
        let n = d.scale(F2::splat(1.0) / distance);
        let w_sum = V2::load(&at(angular_velocity, ia), &at(angular_velocity, ib))
            .scale(ri)
            .add(V2::load(&at(angular_velocity, ja), &at(angular_velocity, jb)).scale(rj));
        let relative_velocity = V2::load(&at(velocity, ia), &at(velocity, ib))
            .sub(V2::load(&at(velocity, ja), &at(velocity, jb)))
            .sub(w_sum.cross(n));

        // Normal law (normal_hertz.rs, same operation order).
        let normal_speed = relative_velocity.dot(n);
        let sqrt_radius_overlap = (effective_radius * overlap).sqrt();
        let elastic = F2::splat(4.0 / 3.0) * youngs * sqrt_radius_overlap * overlap;
        let stiffness = F2::splat(2.0) * youngs * sqrt_radius_overlap;
        let normal_damping = F2::splat(-2.0 * SQRT_FIVE_SIXTHS) * beta * (stiffness * effective_mass).sqrt();
        let normal_force = (elastic - normal_damping * normal_speed).max_zero();

        // Tangential law (tangential_mindlin.rs, same operation order).
        let tangential_velocity = relative_velocity.sub(n.scale(normal_speed));
        let mut spring = V2::load(tangential.get_unchecked(ha), tangential.get_unchecked(hb)).scale(sign);
        let old_squared = spring.norm_squared();
        let rotate = old_squared.gt(zero);
        // The square root and division are the expensive part (the divider is not pipelined):
        // skipped when neither lane has a spring (a new contact, or a bed falling as a block).
        if rotate.any() {
            let projected = spring.sub(n.scale(spring.dot(n)));
            let new_squared = projected.norm_squared();
            let rotated = new_squared.gt(zero).select3(projected.scale((old_squared / new_squared).sqrt()), V2::zero());
            spring = rotate.select3(rotated, spring);
        }
        spring = spring.add(tangential_velocity.scale(dt));
        let limit = friction * normal_force;
        let stiffness_t = F2::splat(8.0) * shear * sqrt_radius_overlap;
        let damping_t = normal_damping * damping_scale;
        let trial = spring.scale(stiffness_t).add(tangential_velocity.scale(damping_t)).neg();
        let trial_squared = trial.norm_squared();
        let sticks = trial_squared.le(limit * limit);
        let has_limit = limit.gt(zero);
        let mut tangential_force = trial;
        // Sliding (four divisions and a root per lane) only when some lane slides.
        if !sticks.all() {
            let limited = trial.scale(limit / trial_squared.sqrt());
            let slid_spring = limited.add(tangential_velocity.scale(damping_t)).neg().div(stiffness_t);
            tangential_force = sticks.select3(trial, limited);
            spring = sticks.select3(spring, slid_spring);
        }
        tangential_force = has_limit.select3(tangential_force, V2::zero());
        spring = has_limit.select3(spring, V2::zero());
        // Inactive lanes: zero history, and +0 force and torque, whose addition changes no bit
        // (a sum started at +0 never becomes -0), so they need no branch below.
        let new_history = active.select3(spring.scale(sign), V2::zero());
        let contact_force = active.select3(n.scale(normal_force).add(tangential_force), V2::zero());
        let moment = n.cross(contact_force);
        let torque_i = active.select3(moment.scale(ri), V2::zero());
        let torque_j = active.select3(moment.scale(rj), V2::zero());

        for (lane, q) in queue.iter().enumerate().take(used) {
            let (i, j) = (q.owner as usize, q.partner as usize);
            *tangential.get_unchecked_mut((q.history & HISTORY_INDEX) as usize) = new_history.lane(lane);
            let f = contact_force.lane(lane);
            *row_force.get_unchecked_mut(i - owner_base) += f;
            *row_torque.get_unchecked_mut(i - owner_base) -= torque_i.lane(lane);
            *force.get_unchecked_mut(j - base) -= f;
            *torque.get_unchecked_mut(j - base) -= torque_j.lane(lane);
        }
        // The largest overlap so far. Its ratio only grows, so a lane below the threshold of the
        // record as it is now stays below it after the other lane's update: test both lanes at
        // once and go lane by lane (as the one-pair loop) only when one is above.
        let smaller = F2(_mm_min_pd(ri.0, rj.0));
        if !overlap.gt(F2::splat(record.ratio * 2.0) * smaller).any() {
            return;
        }
        let overlaps = overlap.lanes();
        let radii_i = ri.lanes();
        let radii_j = rj.lanes();
        for (lane, q) in queue.iter().enumerate().take(used) {
            let (i, j) = (q.owner as usize, q.partner as usize);
            let (ri, rj) = (radii_i[lane], radii_j[lane]);
            let smaller = ri.min(rj);
            let overlap = overlaps[lane];
            if overlap > record.ratio * 2.0 * smaller {
                let (index, partner) = if rj < ri { (j, i) } else { (i, j) };
                *record = OverlapRecord { ratio: overlap / (2.0 * smaller), index, partner: Some(partner), wall: None };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::super::pair_forces::{OverlapRecord, PairPass, ParticleView, UniformSpheres};
    use crate::contact::{ContactModel, Material, PairTable, RestitutionDamping};

    // Reference: the one-pair loop `run_hertz_mindlin` (itself checked against
    // `ContactModel::force` by the Chung-Ooi, energy and determinism tests). The two-lane path
    // must give the same bits: random pairs that miss, touch within rounding, stick and slide,
    // two materials, odd and even numbers of touching pairs per row, random history.
    #[test]
    fn two_lane_kernel_gives_the_one_pair_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let materials = [
            Material { density: 2500.0, youngs_modulus: 1e7, poisson_ratio: 0.3, restitution: 0.9, friction: 0.3, rolling_friction: 0.0 },
            Material { density: 7800.0, youngs_modulus: 5e7, poisson_ratio: 0.25, restitution: 0.5, friction: 0.6, rolling_friction: 0.0 },
        ];
        // Two materials, and one (the path that loads the properties once); unequal spheres, and
        // equal ones (the path that uses the pair quantities of equal spheres as constants).
        for (count, equal) in [(2usize, false), (1, false), (1, true)] {
            check_bits(&mut rng, &materials[..count], equal);
        }
    }

    fn check_bits(rng: &mut ChaCha8Rng, materials: &[Material], equal: bool) {
        let table = PairTable::with_damping(materials, RestitutionDamping::Tsuji).unwrap();
        let model = ContactModel::from_names("hertz", "mindlin", "none").unwrap();
        let n = 400;
        let mut position = Vec::new();
        let mut radius = Vec::new();
        let mut material = Vec::new();
        let mut id = Vec::new();
        for k in 0..n {
            position.push(Vector3::new(rng.gen_range(0.0..0.02), rng.gen_range(0.0..0.02), rng.gen_range(0.0..0.02)));
            radius.push(if equal { 1.05e-3 } else { rng.gen_range(0.8e-3..1.2e-3) });
            material.push(rng.gen_range(0..materials.len() as u16));
            id.push(((k * 7919) % 1009) as u64);
        }
        // Exactly touching pairs (the rounding case of the lattice).
        for k in 0..20 {
            position[k + 1] = position[k] + Vector3::new(radius[k] + radius[k + 1], 0.0, 0.0);
        }
        let mass: Vec<f64> = radius.iter().map(|r| 2500.0 * 4.19 * r * r * r).collect();
        let inertia: Vec<f64> = mass.iter().zip(&radius).map(|(m, r)| 0.4 * m * r * r).collect();
        let velocity: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5))).collect();
        let angular: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::new(rng.gen_range(-300.0..300.0), rng.gen_range(-300.0..300.0), rng.gen_range(-300.0..300.0))).collect();
        // All pairs j > i within 2.6 mm: many touch.
        let mut offsets = vec![0u32];
        let mut partner = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if (position[i] - position[j]).norm() < 2.6e-3 {
                    partner.push(j as u32);
                }
            }
            offsets.push(partner.len() as u32);
        }
        assert!(partner.len() > 300, "{} pairs", partner.len());
        let history: Vec<Vector3<f64>> = (0..partner.len())
            .map(|k| if k % 3 == 0 { Vector3::zeros() } else { Vector3::new(rng.gen_range(-1e-5..1e-5), rng.gen_range(-1e-5..1e-5), rng.gen_range(-1e-5..1e-5)) })
            .collect();
        let particles = ParticleView { radius: &radius, mass: &mass, inertia: &inertia, id: &id, material: &material };
        let uniform = UniformSpheres::of(&radius, &mass);
        assert_eq!(uniform.is_some(), equal);
        let pass = PairPass { particles, offsets: &offsets, partner: &partner, model: &model, table: &table, dt: 2e-6, uniform };
        let moved: Vec<Vector3<f64>> =
            position.iter().enumerate().map(|(k, p)| if k % 3 == 0 { p + Vector3::new(2e-4, -1e-4, 0.0) } else { *p }).collect();
        let mut all_flags = Vec::new();
        crate::neighbour::reach_flags_from_history(&offsets, &partner, &id, &history, &[], &mut all_flags);
        assert!(all_flags.iter().any(|f| f & crate::neighbour::REACH_FLAG_HIGHER_ID_OWNER != 0));
        let run = |two_lane: bool, owners: std::ops::Range<usize>| {
            let mut force = vec![Vector3::new(1e-3, 0.0, -2e-3); n];
            let mut torque = vec![Vector3::zeros(); n];
            let pairs = offsets[owners.start] as usize..offsets[owners.end] as usize;
            let mut tangential = history[pairs.clone()].to_vec();
            // The flags as a neighbour build sets them.
            let mut flags = all_flags[pairs].to_vec();
            let mut record = OverlapRecord::default();
            // Two passes, the second with some particles moved, so that pairs leave and enter
            // reach with the history (and the two-lane path's reach flags) of the first.
            for x in [&position, &moved] {
                record = if two_lane {
                    pass.run_hertz_mindlin_two_lane(owners.clone(), 0, x, &velocity, &angular, &mut force, &mut torque, &mut tangential, &mut flags)
                } else {
                    pass.run_hertz_mindlin(owners.clone(), 0, x, &velocity, &angular, &mut force, &mut torque, &mut tangential)
                };
            }
            (force, torque, tangential, record)
        };
        let bits = |v: &[Vector3<f64>]| v.iter().flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>();
        let mut touching = 0;
        for owners in [0..n, 0..1, 3..4, 5..97, 100..n] {
            let one = run(false, owners.clone());
            let two = run(true, owners.clone());
            assert_eq!(bits(&one.0), bits(&two.0), "forces, owners {owners:?}");
            assert_eq!(bits(&one.1), bits(&two.1), "torques, owners {owners:?}");
            assert_eq!(bits(&one.2), bits(&two.2), "history, owners {owners:?}");
            assert_eq!(one.3, two.3, "largest overlap, owners {owners:?}");
            touching += one.2.iter().filter(|h| **h != Vector3::zeros()).count();
        }
        assert!(touching > 100, "only {touching} pairs kept history");
    }
}
