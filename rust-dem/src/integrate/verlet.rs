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

/// Adds `half_dt * (F/m + g)` to the velocities and `half_dt * T/I` to the angular velocities.
/// Returns false if some new velocity or angular velocity is not finite.
pub fn half_kick(store: &mut ParticleStore, half_dt: f64, gravity: Vector3<f64>) -> bool {
    let ParticleStore { velocity, angular_velocity, mass, inertia, force, torque, .. } = store;
    let dv = gravity * half_dt;
    let kick = |(v, w, m, i, f, t): (&mut Vector3<f64>, &mut Vector3<f64>, &f64, &f64, &Vector3<f64>, &Vector3<f64>)| -> bool {
        *v += f * (half_dt / m) + dv;
        *w += t * (half_dt / i);
        // A sum is finite only if every term is.
        (v.x + v.y + v.z + w.x + w.y + w.z).is_finite()
    };
    #[cfg(feature = "parallel")]
    {
        velocity
            .par_chunks_mut(CHUNK)
            .zip(angular_velocity.par_chunks_mut(CHUNK))
            .zip(mass.par_chunks(CHUNK).zip(inertia.par_chunks(CHUNK)))
            .zip(force.par_chunks(CHUNK).zip(torque.par_chunks(CHUNK)))
            .map(|(((v, w), (m, i)), (f, t))| {
                let mut finite = true;
                for item in v.iter_mut().zip(w.iter_mut()).zip(m.iter().zip(i)).zip(f.iter().zip(t)) {
                    let (((v, w), (m, i)), (f, t)) = item;
                    finite &= kick((v, w, m, i, f, t));
                }
                finite
            })
            .reduce(|| true, |a, b| a && b)
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut finite = true;
        for item in velocity.iter_mut().zip(angular_velocity.iter_mut()).zip(mass.iter().zip(inertia.iter())).zip(force.iter().zip(torque.iter())) {
            let (((v, w), (m, i)), (f, t)) = item;
            finite &= kick((v, w, m, i, f, t));
        }
        finite
    }
}

/// Moves the particles by `dt * v` and measures the displacement from `reference` (the positions
/// of the last neighbour build, same length) and whether the state is finite.
pub fn drift(store: &mut ParticleStore, dt: f64, reference: &[[f32; 3]]) -> DriftReport {
    let ParticleStore { position, velocity, .. } = store;
    let chunk_drift = |(x, v, r): (&mut [Vector3<f64>], &[Vector3<f64>], &[[f32; 3]])| -> DriftReport {
        let mut max_d2 = 0.0f64;
        let mut finite = true;
        for ((x, v), r) in x.iter_mut().zip(v).zip(r) {
            *x += v * dt;
            let d = Vector3::new(x.x - r[0] as f64, x.y - r[1] as f64, x.z - r[2] as f64);
            let d2 = d.norm_squared();
            // `!(d2 <= max)` also catches NaN.
            finite &= d2.is_finite() && v.x.is_finite() && v.y.is_finite() && v.z.is_finite();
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
    {
        position
            .par_chunks_mut(CHUNK)
            .zip(velocity.par_chunks(CHUNK))
            .zip(reference.par_chunks(CHUNK))
            .map(|((x, v), r)| chunk_drift((x, v, r)))
            .reduce(|| start, combine)
    }
    #[cfg(not(feature = "parallel"))]
    {
        position
            .chunks_mut(CHUNK)
            .zip(velocity.chunks(CHUNK))
            .zip(reference.chunks(CHUNK))
            .map(|((x, v), r)| chunk_drift((x, v, r)))
            .fold(start, combine)
    }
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
            half_kick(&mut store, 0.5 * dt, g);
            drift(&mut store, dt, &reference);
            half_kick(&mut store, 0.5 * dt, g);
        }
        let t = 0.1;
        let expected = Vector3::new(t, 0.0, 2.0 * t - 0.5 * 9.81 * t * t);
        assert!((store.position[0] - expected).norm() < 1e-12);
        assert!((store.velocity[0].z - (2.0 - 9.81 * t)).abs() < 1e-12);
    }
}
