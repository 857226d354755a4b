//! Smoothing of mapped fields by implicit diffusion (paper eq. 14).
//!
//! One implicit Euler step of d(xi)/dt = lambda^2 / dt_CFD lap(xi) over dt_CFD is
//! (I - lambda^2 lap) xi_s = xi. Written with finite volumes on the mesh's face graph and
//! multiplied by the cell volume it reads, for every cell j,
//!
//!   V_j xi_s,j - lambda^2 sum_f w_f (xi_s,nb - xi_s,j) = V_j xi_j,
//!
//! over the internal faces f of cell j; boundary faces add nothing (zero gradient at every patch).
//! The matrix is symmetric positive definite and every row's off-diagonal part sums to zero, so
//! sum_j V_j xi_s,j = sum_j V_j xi_j: the integral is conserved. The solve is Jacobi-preconditioned
//! conjugate gradients to a relative residual of 1e-12; the remaining residual's integral is then
//! removed by adding a constant (the null space of the Laplacian), so the integral is conserved to
//! round-off, not just to the solver tolerance. A non-negative field stays non-negative up to
//! round-off (the matrix is an M-matrix).
//!
//! Face weights. OpenFOAM's `fvm::laplacian(xi)` with the Gauss scheme has face coefficient
//! |S_f| * deltaCoeff_f, and which deltaCoeff depends on the snGrad scheme
//! (surfaceInterpolation.C, uncorrectedSnGrad.H, orthogonalSnGrad.H):
//! - `orthogonal` uses `mesh.deltaCoeffs()` = 1 / |C_N - C_P|, so w_f = |S_f| / |d_f|. This is the
//!   weight DESIGN.md prescribes and our default ([`FaceWeightScheme::Orthogonal`]).
//! - `uncorrected` (and the implicit part of `corrected`) uses `mesh.nonOrthDeltaCoeffs()` =
//!   1 / max(n_f . d_f, 0.05 |d_f|), the same on orthogonal meshes and larger on skewed ones
//!   ([`FaceWeightScheme::Uncorrected`]).
//!
//! For the cross-check against OpenFOAM, [`SmoothingOperator::from_face_weights`] takes the
//! per-internal-face weights computed on the C++ side (e.g. `mesh.magSf()*mesh.deltaCoeffs()`).
//! The explicit non-orthogonal correction of `corrected` is not included.
//!
//! Threads: with the `parallel` feature the matrix-vector product runs per cell (each cell gathers
//! from its neighbours and writes only its own entry) and the dot products are summed in fixed
//! blocks in a fixed order, so results are bit-identical with and without threads.

use nalgebra::Vector3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::coupling_error::{CouplingError, CouplingResult};
use super::mesh::FoamMesh;

/// Relative residual the conjugate-gradient solve reaches.
pub const SMOOTHING_TOLERANCE: f64 = 1e-12;
/// Block length of the fixed-order reductions.
const BLOCK: usize = 4096;
/// Below this many cells threads cost more than they save; the result is the same either way.
#[cfg(feature = "parallel")]
const PARALLEL_MIN_CELLS: usize = 32768;

/// Which OpenFOAM deltaCoeffs the face weights match (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceWeightScheme {
    /// |S_f| / |d_f|: `laplacianSchemes { default Gauss linear orthogonal; }` (default).
    Orthogonal,
    /// |S_f| / max(n_f . d_f, 0.05 |d_f|): `Gauss linear uncorrected`.
    Uncorrected,
}

/// The smoothing setting (`smoothing { type ...; length ...; }` in demProperties).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// `none`: fields are used as mapped.
    None,
    /// `diffusion` with smoothing length lambda (m); default 3 d_p.
    Diffusion {
        /// Smoothing length lambda (m).
        length: f64,
    },
}

impl Smoothing {
    /// Valid `type` names.
    pub const NAMES: [&'static str; 2] = ["none", "diffusion"];

    /// The setting for a type name; `length` is lambda (m), `None` for the default 3 d_p with
    /// `particle_diameter` (m).
    pub fn from_name(name: &str, length: Option<f64>, particle_diameter: f64) -> CouplingResult<Self> {
        match name {
            "none" => Ok(Self::None),
            "diffusion" => {
                let length = length.unwrap_or(3.0 * particle_diameter);
                if !(length > 0.0 && length.is_finite()) {
                    return Err(CouplingError::InvalidValue {
                        entry: "smoothing.length".to_string(),
                        value: format!("{length:e}"),
                        valid: "> 0 m (default 3 particle diameters)".to_string(),
                    });
                }
                Ok(Self::Diffusion { length })
            }
            _ => Err(CouplingError::UnknownModel {
                entry: "smoothing type".to_string(),
                name: name.to_string(),
                valid: Self::NAMES.join(", "),
            }),
        }
    }
}

/// Face weights w_f of the internal faces (m) for the chosen scheme.
pub fn face_weights(mesh: &FoamMesh, scheme: FaceWeightScheme) -> Vec<f64> {
    let centres = mesh.cell_centres();
    (0..mesh.n_internal_faces())
        .map(|face| {
            let delta = centres[mesh.neighbour()[face]] - centres[mesh.owner()[face]];
            let area = mesh.face_areas()[face];
            let magnitude = area.norm();
            match scheme {
                FaceWeightScheme::Orthogonal => magnitude / delta.norm(),
                FaceWeightScheme::Uncorrected => {
                    let normal_distance = area.dot(&delta) / magnitude;
                    magnitude / normal_distance.max(0.05 * delta.norm())
                }
            }
        })
        .collect()
}

/// What a smoothing solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingReport {
    /// Conjugate-gradient iterations.
    pub iterations: usize,
    /// Final relative residual |b - A x| / |b|.
    pub relative_residual: f64,
}

/// The assembled smoothing matrix for one mesh and smoothing length.
#[derive(Debug, Clone)]
pub struct SmoothingOperator {
    length: f64,
    diagonal: Vec<f64>,
    /// lambda^2 w_f, aligned with `FoamMesh::cell_neighbours` of each cell.
    off_diagonal: Vec<f64>,
    neighbour_offsets: Vec<usize>,
    neighbour_cells: Vec<usize>,
    volumes: Vec<f64>,
}

fn fixed_order_sum(values: impl Fn(usize) -> f64 + Sync, n: usize) -> f64 {
    let n_blocks = n.div_ceil(BLOCK);
    let block_sum = |block: usize| {
        let end = ((block + 1) * BLOCK).min(n);
        let mut sum = 0.0;
        for index in block * BLOCK..end {
            sum += values(index);
        }
        sum
    };
    #[cfg(feature = "parallel")]
    let partial: Vec<f64> = if n >= PARALLEL_MIN_CELLS {
        (0..n_blocks).into_par_iter().map(block_sum).collect()
    } else {
        (0..n_blocks).map(block_sum).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let partial: Vec<f64> = (0..n_blocks).map(block_sum).collect();
    partial.iter().sum()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    fixed_order_sum(|index| a[index] * b[index], a.len())
}

impl SmoothingOperator {
    /// The operator for smoothing length `length` (m) with weights of `scheme`.
    pub fn new(mesh: &FoamMesh, length: f64, scheme: FaceWeightScheme) -> CouplingResult<Self> {
        Self::from_face_weights(mesh, length, &face_weights(mesh, scheme))
    }

    /// The operator with explicit internal-face weights w_f (m), e.g. OpenFOAM's
    /// `magSf*deltaCoeffs` handed over from C++ for a side-by-side check.
    pub fn from_face_weights(mesh: &FoamMesh, length: f64, weights: &[f64]) -> CouplingResult<Self> {
        if !(length >= 0.0 && length.is_finite()) {
            return Err(CouplingError::InvalidValue {
                entry: "smoothing.length".to_string(),
                value: format!("{length:e}"),
                valid: ">= 0 m".to_string(),
            });
        }
        if weights.len() != mesh.n_internal_faces() {
            return Err(CouplingError::LengthMismatch {
                what: "smoothing face weights (one per internal face)".to_string(),
                got: weights.len(),
                expected: mesh.n_internal_faces(),
            });
        }
        if let Some(face) = weights.iter().position(|weight| !(*weight >= 0.0 && weight.is_finite())) {
            return Err(CouplingError::InvalidValue {
                entry: format!("smoothing face weight of face {face}"),
                value: format!("{:e}", weights[face]),
                valid: ">= 0 m and finite".to_string(),
            });
        }
        let lambda_squared = length * length;
        let volumes = mesh.cell_volumes().to_vec();
        let mut diagonal = volumes.clone();
        let mut neighbour_offsets = Vec::with_capacity(mesh.n_cells() + 1);
        let mut neighbour_cells = Vec::new();
        let mut off_diagonal = Vec::new();
        neighbour_offsets.push(0);
        for (cell, diagonal_entry) in diagonal.iter_mut().enumerate() {
            for &(neighbour, face) in mesh.cell_neighbours(cell) {
                let coefficient = lambda_squared * weights[face];
                *diagonal_entry += coefficient;
                neighbour_cells.push(neighbour);
                off_diagonal.push(coefficient);
            }
            neighbour_offsets.push(neighbour_cells.len());
        }
        Ok(Self { length, diagonal, off_diagonal, neighbour_offsets, neighbour_cells, volumes })
    }

    /// The smoothing length lambda (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    fn n_cells(&self) -> usize {
        self.diagonal.len()
    }

    fn row_product(&self, cell: usize, x: &[f64]) -> f64 {
        let mut value = self.diagonal[cell] * x[cell];
        for entry in self.neighbour_offsets[cell]..self.neighbour_offsets[cell + 1] {
            value -= self.off_diagonal[entry] * x[self.neighbour_cells[entry]];
        }
        value
    }

    /// y = A x, with A the volume-weighted smoothing matrix (m3 per unit of x).
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        #[cfg(feature = "parallel")]
        if y.len() >= PARALLEL_MIN_CELLS {
            y.par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(cell, value)| *value = self.row_product(cell, x));
            return;
        }
        for (cell, value) in y.iter_mut().enumerate() {
            *value = self.row_product(cell, x);
        }
    }

    /// Smooths a per-cell field `field` (any unit; a density such as a solid fraction or Ksl,
    /// not an extensive per-cell amount). `name` appears in the error if the solve fails.
    pub fn smooth(&self, field: &[f64], name: &str) -> CouplingResult<(Vec<f64>, SmoothingReport)> {
        let n = self.n_cells();
        if field.len() != n {
            return Err(CouplingError::LengthMismatch { what: format!("field {name}"), got: field.len(), expected: n });
        }
        if let Some(cell) = field.iter().position(|value| !value.is_finite()) {
            return Err(CouplingError::NotFinite {
                what: format!("field {name} before smoothing"),
                index: cell,
                value: field[cell],
                cause: "a non-finite particle quantity was mapped".to_string(),
            });
        }
        let rhs: Vec<f64> = field.iter().zip(&self.volumes).map(|(value, volume)| value * volume).collect();
        let rhs_norm = dot(&rhs, &rhs).sqrt();
        let mut solution = field.to_vec();
        if rhs_norm == 0.0 {
            solution.iter_mut().for_each(|value| *value = 0.0);
            return Ok((solution, SmoothingReport { iterations: 0, relative_residual: 0.0 }));
        }
        let mut product = vec![0.0; n];
        self.apply(&solution, &mut product);
        let mut residual: Vec<f64> = rhs.iter().zip(&product).map(|(b, ax)| b - ax).collect();
        let mut preconditioned: Vec<f64> = residual.iter().zip(&self.diagonal).map(|(r, d)| r / d).collect();
        let mut direction = preconditioned.clone();
        let mut residual_dot = dot(&residual, &preconditioned);
        let mut relative_residual = dot(&residual, &residual).sqrt() / rhs_norm;
        let max_iterations = 10 * n + 100;
        let mut iterations = 0;
        while relative_residual > SMOOTHING_TOLERANCE && iterations < max_iterations {
            self.apply(&direction, &mut product);
            let curvature = dot(&direction, &product);
            if curvature <= 0.0 {
                break;
            }
            let step = residual_dot / curvature;
            for cell in 0..n {
                solution[cell] += step * direction[cell];
                residual[cell] -= step * product[cell];
            }
            iterations += 1;
            relative_residual = dot(&residual, &residual).sqrt() / rhs_norm;
            if relative_residual <= SMOOTHING_TOLERANCE {
                break;
            }
            for cell in 0..n {
                preconditioned[cell] = residual[cell] / self.diagonal[cell];
            }
            let new_residual_dot = dot(&residual, &preconditioned);
            let ratio = new_residual_dot / residual_dot;
            residual_dot = new_residual_dot;
            for cell in 0..n {
                direction[cell] = preconditioned[cell] + ratio * direction[cell];
            }
        }
        // Written so that a NaN residual also fails.
        if relative_residual.is_nan() || relative_residual > SMOOTHING_TOLERANCE {
            return Err(CouplingError::SmoothingNotConverged {
                field: name.to_string(),
                residual: relative_residual,
                iterations,
                tolerance: SMOOTHING_TOLERANCE,
            });
        }
        // A constant is in the Laplacian's null space: shifting by it fixes the integral exactly.
        let target = fixed_order_sum(|cell| rhs[cell], n);
        let achieved = fixed_order_sum(|cell| solution[cell] * self.volumes[cell], n);
        let total_volume = fixed_order_sum(|cell| self.volumes[cell], n);
        let shift = (target - achieved) / total_volume;
        solution.iter_mut().for_each(|value| *value += shift);
        Ok((solution, SmoothingReport { iterations, relative_residual }))
    }

    /// Smooths each component of a per-cell vector field (e.g. Ksl*Us).
    pub fn smooth_vectors(&self, field: &[Vector3<f64>], name: &str) -> CouplingResult<(Vec<Vector3<f64>>, SmoothingReport)> {
        let mut result = vec![Vector3::zeros(); field.len()];
        let mut report = SmoothingReport { iterations: 0, relative_residual: 0.0 };
        for (axis, axis_name) in ["x", "y", "z"].iter().enumerate() {
            let component: Vec<f64> = field.iter().map(|value| value[axis]).collect();
            let (smoothed, component_report) = self.smooth(&component, &format!("{name}.{axis_name}"))?;
            for (value, smoothed_value) in result.iter_mut().zip(smoothed) {
                value[axis] = smoothed_value;
            }
            report.iterations = report.iterations.max(component_report.iterations);
            report.relative_residual = report.relative_residual.max(component_report.relative_residual);
        }
        Ok((result, report))
    }

    /// Smooths a per-cell solid volume (m3): the solid fraction solid/V is smoothed, the result is
    /// returned as volume again. Follow with `bound_solid_volume` to enforce [eps_min, 1].
    pub fn smooth_solid_volume(&self, solid_volume: &[f64]) -> CouplingResult<(Vec<f64>, SmoothingReport)> {
        let n = self.n_cells();
        if solid_volume.len() != n {
            return Err(CouplingError::LengthMismatch {
                what: "solid volume per cell".to_string(),
                got: solid_volume.len(),
                expected: n,
            });
        }
        let fraction: Vec<f64> = solid_volume.iter().zip(&self.volumes).map(|(solid, volume)| solid / volume).collect();
        let (smoothed, report) = self.smooth(&fraction, "solid fraction")?;
        Ok((smoothed.iter().zip(&self.volumes).map(|(value, volume)| value * volume).collect(), report))
    }
}
