//! Velocity Verlet ("kick-drift-kick") for spheres.
//!
//! Per step of length dt: v += dt/2 (F/m + g), w += dt/2 T/I; x += dt v; forces at the new
//! positions; v += dt/2 (F/m + g), w += dt/2 T/I. Second order in dt and symplectic for
//! conservative forces; velocity-dependent contact damping is evaluated with the half-step
//! velocity, as in LIGGGHTS. Spheres need no orientation, only the angular velocity.
//!
//! Every particle writes only its own entries, so the parallel and the serial loops give
//! bit-identical results.

use nalgebra::Vector3;

use crate::particles::ParticleStore;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// Particles per parallel work item of the element-wise loops.
const CHUNK: usize = 4096;

/// What the drift observed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftReport {
    /// Largest squared displacement from the neighbour-list reference position, m^2.
    pub max_displacement_squared: f64,
    /// False if some position or velocity is not finite.
    pub all_finite: bool,
}

/// True when loops should be split over the current rayon pool (more than one thread). With one
/// thread the same chunks run on the calling thread, which gives the same results and avoids
/// handing work to a pool thread.
#[inline]
pub fn use_threads() -> bool {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads() > 1
    }
    #[cfg(not(feature = "parallel"))]
    {
        false
    }
}

/// Adds `half_dt * (F/m + g)` to the velocities and `half_dt * T/I` to the angular velocities.
/// Returns false if some new velocity or angular velocity is not finite.
pub fn half_kick(store: &mut ParticleStore, half_dt: f64, gravity: Vector3<f64>) -> bool {
    let ParticleStore { velocity, angular_velocity, mass, inertia, force, torque, .. } = store;
    let (mass, inertia, force, torque) = (&mass[..], &inertia[..], &force[..], &torque[..]);
    let dv = gravity * half_dt;
    let kick = |chunk: usize, v: &mut [Vector3<f64>], w: &mut [Vector3<f64>]| -> bool {
        let base = chunk * CHUNK;
        let mut finite = true;
        for k in 0..v.len() {
            let i = base + k;
            let vi = v[k] + force[i] * (half_dt / mass[i]) + dv;
            let wi = w[k] + torque[i] * (half_dt / inertia[i]);
            v[k] = vi;
            w[k] = wi;
            // A sum is finite only if every term is (an overflow to infinity also counts).
            finite &= ((vi.x + vi.y) + (vi.z + wi.x) + (wi.y + wi.z)).is_finite();
        }
        finite
    };
    #[cfg(feature = "parallel")]
    if use_threads() {
        return velocity
            .par_chunks_mut(CHUNK)
            .zip(angular_velocity.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(chunk, (v, w))| kick(chunk, v, w))
            .reduce(|| true, |a, b| a && b);
    }
    velocity
        .chunks_mut(CHUNK)
        .zip(angular_velocity.chunks_mut(CHUNK))
        .enumerate()
        .map(|(chunk, (v, w))| kick(chunk, v, w))
        .fold(true, |a, b| a && b)
}

/// The first half of a step: `half_kick` followed by the drift x += dt v, in one pass. Measures
/// the displacement from `reference` (the positions of the last neighbour build) and whether the
/// state is finite.
pub fn kick_drift(
    store: &mut ParticleStore,
    half_dt: f64,
    dt: f64,
    gravity: Vector3<f64>,
    reference: &[[f32; 3]],
) -> DriftReport {
    let ParticleStore { position, velocity, angular_velocity, mass, inertia, force, torque, .. } = store;
    let (mass, inertia, force, torque) = (&mass[..], &inertia[..], &force[..], &torque[..]);
    let dv = gravity * half_dt;
    let chunk_step = |chunk: usize, x: &mut [Vector3<f64>], v: &mut [Vector3<f64>], w: &mut [Vector3<f64>]| -> DriftReport {
        let base = chunk * CHUNK;
        let mut max_d2 = 0.0f64;
        let mut finite = true;
        for k in 0..x.len() {
            let i = base + k;
            let vi = v[k] + force[i] * (half_dt / mass[i]) + dv;
            let wi = w[k] + torque[i] * (half_dt / inertia[i]);
            v[k] = vi;
            w[k] = wi;
            let xi = x[k] + vi * dt;
            x[k] = xi;
            let r = reference[i];
            let d = Vector3::new(xi.x - r[0] as f64, xi.y - r[1] as f64, xi.z - r[2] as f64);
            let d2 = d.norm_squared();
            finite &= ((d2 + wi.x) + (wi.y + wi.z)).is_finite();
            max_d2 = max_d2.max(d2);
        }
        DriftReport { max_displacement_squared: max_d2, all_finite: finite }
    };
    let combine = |a: DriftReport, b: DriftReport| DriftReport {
        max_displacement_squared: a.max_displacement_squared.max(b.max_displacement_squared),
        all_finite: a.all_finite && b.all_finite,
    };
    let start = DriftReport { max_displacement_squared: 0.0, all_finite: true };
    #[cfg(feature = "parallel")]
    if use_threads() {
        return position
            .par_chunks_mut(CHUNK)
            .zip(velocity.par_chunks_mut(CHUNK))
            .zip(angular_velocity.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(chunk, ((x, v), w))| chunk_step(chunk, x, v, w))
            .reduce(|| start, combine);
    }
    position
        .chunks_mut(CHUNK)
        .zip(velocity.chunks_mut(CHUNK))
        .zip(angular_velocity.chunks_mut(CHUNK))
        .enumerate()
        .map(|(chunk, ((x, v), w))| chunk_step(chunk, x, v, w))
        .fold(start, combine)
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: a free particle under gravity, x(t) = x0 + v0 t + g t^2 / 2, which velocity
    // Verlet integrates exactly (constant acceleration); tolerance is round-off.
    #[test]
    fn free_fall_is_exact() {
        let mut store = ParticleStore::default();
        store.push_sphere(0, Vector3::zeros(), Vector3::new(1.0, 0.0, 2.0), 1e-3, 2500.0, 0);
        let g = Vector3::new(0.0, 0.0, -9.81);
        let dt = 1e-4;
        let reference = vec![[0.0f32; 3]];
        for _ in 0..1000 {
            kick_drift(&mut store, 0.5 * dt, dt, g, &reference);
            half_kick(&mut store, 0.5 * dt, g);
        }
        let t = 0.1;
        let expected = Vector3::new(t, 0.0, 2.0 * t - 0.5 * 9.81 * t * t);
        assert!((store.position[0] - expected).norm() < 1e-12);
        assert!((store.velocity[0].z - (2.0 - 9.81 * t)).abs() < 1e-12);
    }
}
