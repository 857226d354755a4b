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
//! sum_j V_j xi_s,j = sum_j V_j xi_j: the integral is conserved. The solve (see "Solver" below)
//! reaches a relative residual of 1e-12; the remaining residual's integral is then
//! removed by adding a constant (the null space of the Laplacian), so the integral is conserved to
//! round-off, not just to the solver tolerance. A non-negative field stays non-negative up to
//! round-off (the matrix is an M-matrix).
//!
//! Solver: when the matrix's envelope is small enough (structured meshes up to some 10^5 cells) it is
//! factorised once ([`EnvelopeCholesky`], reverse Cuthill-McKee order) and each smoothing is two
//! triangular sweeps, several fields in one sweep; CG then only verifies the residual (and would
//! refine it). Larger meshes iterate ([`IterativeSolver`]): CG preconditioned by one aggregation
//! multigrid V-cycle (`aggregation_multigrid`; DIC, OpenFOAM's diagonal incomplete Cholesky, where
//! the mesh does not coarsen), from the field itself as the guess, with all the fields of one call
//! (Ksl and the three components of KslUs; the three of U) advanced together in each pass over
//! the matrix. Nothing is carried from one smoothing to the next, so a restarted run smooths
//! exactly as an uninterrupted one. On the fine dam-break mesh (384,000 cells, lambda/dx = 3.24)
//! a field takes about 25 iterations against about 155 of the Jacobi-preconditioned CG
//! (`IterativeSolver::JacobiCg`, kept as the reference of `bench/smoothing.sh`).
//! Either way the result meets the same residual and is exactly conservative. Its error: with
//! |b - A x| <= 1e-12 |b|, |x - x*| <= cond(A) 1e-12 |x*|, and cond(A) < 1 + 2 lambda^2 max_j
//! (sum_f w_f / V_j), about 130 at lambda/dx = 3.24, so the smoothed field is right to about
//! 1e-10 of its size; the tolerance is kept that tight because the drag's momentum balance,
//! which the solver checks to 1e-10 every step, depends on U and Ksl being smoothed alike.
//!
//! Face weights. OpenFOAM's `fvm::laplacian(xi)` with the Gauss scheme has face coefficient
//! |S_f| * deltaCoeff_f, and which deltaCoeff depends on the snGrad scheme
//! (surfaceInterpolation.C, uncorrectedSnGrad.H, orthogonalSnGrad.H):
//! - `orthogonal` uses `mesh.deltaCoeffs()` = 1 / |C_N - C_P|, so w_f = |S_f| / |d_f|. This is the
//!   weight of eq. 14 (docs/ARCHITECTURE.md section 5) and our default ([`FaceWeightScheme::Orthogonal`]).
//! - `uncorrected` (and the implicit part of `corrected`) uses `mesh.nonOrthDeltaCoeffs()` =
//!   1 / max(n_f . d_f, 0.05 |d_f|), the same on orthogonal meshes and larger on skewed ones
//!   ([`FaceWeightScheme::Uncorrected`]).
//!
//! For the cross-check against OpenFOAM, [`SmoothingOperator::from_face_weights`] takes the
//! per-internal-face weights computed on the C++ side (e.g. `mesh.magSf()*mesh.deltaCoeffs()`).
//! The explicit non-orthogonal correction of `corrected` is not included.
//!
//! Threads: with the `parallel` feature the matrix-vector product runs per cell (each cell gathers
//! from its neighbours and writes only its own entry), the preconditioners' sweeps run serially in
//! cell order, and the dot products are summed in fixed blocks in a fixed order, so results are
//! bit-identical with and without threads.

use nalgebra::Vector3;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::aggregation_multigrid::AggregationMultigrid;
use super::coupling_error::{CouplingError, CouplingResult};
use super::envelope_cholesky::EnvelopeCholesky;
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
    pub fn from_name(
        name: &str,
        length: Option<f64>,
        particle_diameter: f64,
    ) -> CouplingResult<Self> {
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
    /// Conjugate-gradient iterations (0 when the direct solve already met the tolerance).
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
    /// The factorised matrix, when its envelope fits (see `envelope_cholesky`); else CG alone.
    direct: Option<EnvelopeCholesky>,
    /// The DIC preconditioner (see [`IterativeSolver::DicCg`]).
    dic: DicFactors,
    /// The multigrid hierarchy, built only when the matrix is not factorised.
    multigrid: Option<AggregationMultigrid>,
    solver: IterativeSolver,
    /// Wall nanoseconds spent in `smooth_many` since the operator was built.
    busy_nanoseconds: NanosecondCounter,
}

/// The iteration used when the matrix is not factorised (and for the residual check after the
/// direct solve).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IterativeSolver {
    /// CG preconditioned by the diagonal, one field after the other (the reference; kept to
    /// compare against, `bench/smoothing.sh`).
    JacobiCg,
    /// CG preconditioned by the diagonal incomplete Cholesky factorisation (OpenFOAM's DIC), all
    /// fields of one call advanced together in each pass over the matrix.
    DicCg,
    /// CG preconditioned by one aggregation multigrid V-cycle (`aggregation_multigrid`), the
    /// fields together as with `DicCg` (default; DIC where the mesh does not coarsen).
    MultigridCg,
}

/// A wall-clock accumulator that a shared operator can add to (`&self`).
#[derive(Debug, Default)]
struct NanosecondCounter(std::sync::atomic::AtomicU64);

impl Clone for NanosecondCounter {
    fn clone(&self) -> Self {
        Self(std::sync::atomic::AtomicU64::new(self.get()))
    }
}

impl NanosecondCounter {
    fn get(&self) -> u64 {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
    fn add(&self, nanoseconds: u64) {
        self.0
            .fetch_add(nanoseconds, std::sync::atomic::Ordering::Relaxed);
    }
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

/// [`fixed_order_sum`] of M values per index at once, each summed in the same fixed order.
fn fixed_order_sum_many<const M: usize>(
    values: impl Fn(usize) -> [f64; M] + Sync,
    n: usize,
) -> [f64; M] {
    let n_blocks = n.div_ceil(BLOCK);
    let block_sum = |block: usize| {
        let end = ((block + 1) * BLOCK).min(n);
        let mut sum = [0.0; M];
        for index in block * BLOCK..end {
            let value = values(index);
            for r in 0..M {
                sum[r] += value[r];
            }
        }
        sum
    };
    #[cfg(feature = "parallel")]
    let partial: Vec<[f64; M]> = if n >= PARALLEL_MIN_CELLS {
        (0..n_blocks).into_par_iter().map(block_sum).collect()
    } else {
        (0..n_blocks).map(block_sum).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let partial: Vec<[f64; M]> = (0..n_blocks).map(block_sum).collect();
    let mut total = [0.0; M];
    for sum in &partial {
        for r in 0..M {
            total[r] += sum[r];
        }
    }
    total
}

fn dot_many<const M: usize>(a: &[[f64; M]], b: &[[f64; M]]) -> [f64; M] {
    fixed_order_sum_many(
        |index| std::array::from_fn(|r| a[index][r] * b[index][r]),
        a.len(),
    )
}

/// The DIC preconditioner (OpenFOAM's diagonal incomplete Cholesky): M = (D* + L) D*^-1 (D* + L^T)
/// with L the strict lower part of A in cell order and D*_i = A_ii - sum_{j<i} A_ij^2 / D*_j, the
/// diagonal that makes M match A on its diagonal. It exists for an M-matrix; should a pivot not
/// be positive (round-off on a degenerate mesh), D* is A's diagonal (symmetric Gauss-Seidel).
/// The off-diagonal coefficients (positive, -A_ij) are split into the lower and the upper
/// neighbours of each cell so the sweeps do not test every entry.
#[derive(Debug, Clone)]
struct DicFactors {
    reciprocal: Vec<f64>,
    lower_offsets: Vec<usize>,
    lower_cells: Vec<usize>,
    lower_coefficients: Vec<f64>,
    upper_offsets: Vec<usize>,
    upper_cells: Vec<usize>,
    upper_coefficients: Vec<f64>,
}

impl DicFactors {
    fn new(
        diagonal: &[f64],
        off_diagonal: &[f64],
        neighbour_offsets: &[usize],
        neighbour_cells: &[usize],
    ) -> Self {
        let n = diagonal.len();
        let mut factors = Self {
            reciprocal: vec![0.0; n],
            lower_offsets: vec![0],
            lower_cells: Vec::new(),
            lower_coefficients: Vec::new(),
            upper_offsets: vec![0],
            upper_cells: Vec::new(),
            upper_coefficients: Vec::new(),
        };
        for cell in 0..n {
            for entry in neighbour_offsets[cell]..neighbour_offsets[cell + 1] {
                let neighbour = neighbour_cells[entry];
                if neighbour < cell {
                    factors.lower_cells.push(neighbour);
                    factors.lower_coefficients.push(off_diagonal[entry]);
                } else if neighbour > cell {
                    factors.upper_cells.push(neighbour);
                    factors.upper_coefficients.push(off_diagonal[entry]);
                }
            }
            factors.lower_offsets.push(factors.lower_cells.len());
            factors.upper_offsets.push(factors.upper_cells.len());
        }
        let mut pivots_positive = true;
        for cell in 0..n {
            let mut pivot = diagonal[cell];
            for entry in factors.lower_offsets[cell]..factors.lower_offsets[cell + 1] {
                let coefficient = factors.lower_coefficients[entry];
                pivot -= coefficient * coefficient * factors.reciprocal[factors.lower_cells[entry]];
            }
            if !(pivot > 0.0 && pivot.is_finite()) {
                pivots_positive = false;
                break;
            }
            factors.reciprocal[cell] = 1.0 / pivot;
        }
        if !pivots_positive {
            factors.reciprocal = diagonal.iter().map(|d| 1.0 / d).collect();
        }
        factors
    }
}

impl SmoothingOperator {
    /// The operator for smoothing length `length` (m) with weights of `scheme`.
    pub fn new(mesh: &FoamMesh, length: f64, scheme: FaceWeightScheme) -> CouplingResult<Self> {
        Self::from_face_weights(mesh, length, &face_weights(mesh, scheme))
    }

    /// The operator with explicit internal-face weights w_f (m), e.g. OpenFOAM's
    /// `magSf*deltaCoeffs` handed over from C++ for a side-by-side check.
    pub fn from_face_weights(
        mesh: &FoamMesh,
        length: f64,
        weights: &[f64],
    ) -> CouplingResult<Self> {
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
        if let Some(face) = weights
            .iter()
            .position(|weight| !(*weight >= 0.0 && weight.is_finite()))
        {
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
        let direct = EnvelopeCholesky::new(&diagonal, &|cell: usize| {
            (neighbour_offsets[cell]..neighbour_offsets[cell + 1])
                .map(|entry| (neighbour_cells[entry], off_diagonal[entry]))
                .collect()
        });
        let dic = DicFactors::new(
            &diagonal,
            &off_diagonal,
            &neighbour_offsets,
            &neighbour_cells,
        );
        let multigrid = match direct {
            Some(_) => None,
            None => AggregationMultigrid::new(
                &diagonal,
                &off_diagonal,
                &neighbour_offsets,
                &neighbour_cells,
            ),
        };
        Ok(Self {
            length,
            diagonal,
            off_diagonal,
            neighbour_offsets,
            neighbour_cells,
            volumes,
            direct,
            dic,
            multigrid,
            solver: IterativeSolver::MultigridCg,
            busy_nanoseconds: NanosecondCounter::default(),
        })
    }

    /// The same operator without the factorisation: every smoothing iterates, as on a large mesh
    /// (for tests and `bench/smoothing.sh`).
    pub fn without_direct(mut self) -> Self {
        if self.direct.take().is_some() {
            self.multigrid = AggregationMultigrid::new(
                &self.diagonal,
                &self.off_diagonal,
                &self.neighbour_offsets,
                &self.neighbour_cells,
            );
        }
        self
    }

    /// Levels of the multigrid preconditioner (0: none, the matrix is factorised or the mesh
    /// does not coarsen).
    pub fn multigrid_levels(&self) -> usize {
        self.multigrid.as_ref().map_or(0, |m| m.depth())
    }

    /// The same operator iterating with `solver`.
    pub fn with_iterative_solver(mut self, solver: IterativeSolver) -> Self {
        self.solver = solver;
        self
    }

    /// The iteration in use.
    pub fn iterative_solver(&self) -> IterativeSolver {
        self.solver
    }

    /// Wall seconds spent smoothing by this operator so far (all calls, all fields).
    pub fn busy_seconds(&self) -> f64 {
        self.busy_nanoseconds.get() as f64 * 1e-9
    }

    /// True when the matrix is factorised (direct solve; CG only checks the residual).
    pub fn is_direct(&self) -> bool {
        self.direct.is_some()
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
            y.par_iter_mut()
                .enumerate()
                .with_min_len(BLOCK)
                .for_each(|(cell, value)| *value = self.row_product(cell, x));
            return;
        }
        for (cell, value) in y.iter_mut().enumerate() {
            *value = self.row_product(cell, x);
        }
    }

    /// Per-block partial sums over the fixed blocks of BLOCK cells, `kernel(block, range)`
    /// returning the block's sums; blocks run in parallel on large meshes, the partial sums are
    /// added in block order, so the total is the same with any thread count.
    fn blockwise<const M: usize, T: Send>(
        n: usize,
        chunks: &mut [T],
        kernel: impl Fn(std::ops::Range<usize>, &mut T) -> [f64; M] + Sync,
    ) -> [f64; M] {
        let range = |block: usize| block * BLOCK..((block + 1) * BLOCK).min(n);
        #[cfg(feature = "parallel")]
        let partial: Vec<[f64; M]> = if n >= PARALLEL_MIN_CELLS {
            chunks
                .par_iter_mut()
                .enumerate()
                .map(|(block, chunk)| kernel(range(block), chunk))
                .collect()
        } else {
            chunks
                .iter_mut()
                .enumerate()
                .map(|(block, chunk)| kernel(range(block), chunk))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let partial: Vec<[f64; M]> = chunks
            .iter_mut()
            .enumerate()
            .map(|(block, chunk)| kernel(range(block), chunk))
            .collect();
        let mut total = [0.0; M];
        for sum in &partial {
            for r in 0..M {
                total[r] += sum[r];
            }
        }
        total
    }

    /// q = A p for M interleaved vectors, returning p . q per field (one pass).
    fn apply_and_dot<const M: usize>(&self, p: &[[f64; M]], q: &mut [[f64; M]]) -> [f64; M] {
        let n = self.n_cells();
        let mut chunks: Vec<&mut [[f64; M]]> = q.chunks_mut(BLOCK).collect();
        Self::blockwise(n, &mut chunks, |range, chunk| {
            let mut sum = [0.0; M];
            for (cell, value) in range.zip(chunk.iter_mut()) {
                let diagonal = self.diagonal[cell];
                let mut row: [f64; M] = std::array::from_fn(|r| diagonal * p[cell][r]);
                for entry in self.neighbour_offsets[cell]..self.neighbour_offsets[cell + 1] {
                    let coefficient = self.off_diagonal[entry];
                    let neighbour = &p[self.neighbour_cells[entry]];
                    for r in 0..M {
                        row[r] -= coefficient * neighbour[r];
                    }
                }
                for r in 0..M {
                    sum[r] += p[cell][r] * row[r];
                }
                *value = row;
            }
            sum
        })
    }

    /// z = M^-1 r with the DIC factors, returning r . z per field: a forward sweep
    /// (D* + L) u = r, then a backward sweep (D* + L^T) z = D* u in place. Serial in cell order,
    /// so the same with any thread count; the dot product is summed per fixed block.
    fn precondition_dic<const M: usize>(
        &self,
        residual: &[[f64; M]],
        z: &mut [[f64; M]],
    ) -> [f64; M] {
        let n = self.n_cells();
        let dic = &self.dic;
        for cell in 0..n {
            let mut sum = residual[cell];
            for entry in dic.lower_offsets[cell]..dic.lower_offsets[cell + 1] {
                let coefficient = dic.lower_coefficients[entry];
                let neighbour = &z[dic.lower_cells[entry]];
                for r in 0..M {
                    sum[r] += coefficient * neighbour[r];
                }
            }
            let reciprocal = dic.reciprocal[cell];
            z[cell] = std::array::from_fn(|r| sum[r] * reciprocal);
        }
        let n_blocks = n.div_ceil(BLOCK);
        let mut partial = vec![[0.0; M]; n_blocks];
        for cell in (0..n).rev() {
            let mut sum = [0.0; M];
            for entry in dic.upper_offsets[cell]..dic.upper_offsets[cell + 1] {
                let coefficient = dic.upper_coefficients[entry];
                let neighbour = &z[dic.upper_cells[entry]];
                for r in 0..M {
                    sum[r] += coefficient * neighbour[r];
                }
            }
            let reciprocal = dic.reciprocal[cell];
            let block = &mut partial[cell / BLOCK];
            for r in 0..M {
                z[cell][r] += sum[r] * reciprocal;
                block[r] += residual[cell][r] * z[cell][r];
            }
        }
        let mut total = [0.0; M];
        for sum in &partial {
            for r in 0..M {
                total[r] += sum[r];
            }
        }
        total
    }

    /// z = M^-1 r with the preconditioner in use, returning r . z per field.
    fn precondition<const M: usize>(&self, residual: &[[f64; M]], z: &mut [[f64; M]]) -> [f64; M] {
        match (&self.multigrid, self.solver) {
            (Some(multigrid), IterativeSolver::MultigridCg) => {
                multigrid.apply(residual, z);
                dot_many(residual, z)
            }
            _ => self.precondition_dic(residual, z),
        }
    }

    /// Preconditioned CG (multigrid or DIC, see [`IterativeSolver`]) on A x_r = rhs_r for M fields at once from the guesses in `solution`,
    /// each to SMOOTHING_TOLERANCE: every field keeps its own CG coefficients and stops changing
    /// once it has converged, so each result is what a solve of that field alone would give to
    /// the tolerance; the passes over the matrix and the preconditioner are shared.
    fn block_conjugate_gradients<const M: usize>(
        &self,
        rhs: &[[f64; M]],
        rhs_norm: [f64; M],
        solution: &mut [[f64; M]],
        names: [&str; M],
    ) -> CouplingResult<[SmoothingReport; M]> {
        let n = self.n_cells();
        let relative = |squares: [f64; M]| -> [f64; M] {
            std::array::from_fn(|r| {
                if rhs_norm[r] == 0.0 {
                    0.0
                } else {
                    squares[r].sqrt() / rhs_norm[r]
                }
            })
        };
        // r = b - A x
        let mut residual = vec![[0.0; M]; n];
        self.apply_and_dot(solution, &mut residual);
        let mut chunks: Vec<&mut [[f64; M]]> = residual.chunks_mut(BLOCK).collect();
        let squares = Self::blockwise(n, &mut chunks, |range, chunk| {
            let mut sum = [0.0; M];
            for (cell, value) in range.zip(chunk.iter_mut()) {
                for r in 0..M {
                    value[r] = rhs[cell][r] - value[r];
                    sum[r] += value[r] * value[r];
                }
            }
            sum
        });
        let mut relative_residual = relative(squares);
        let mut iterations = [0usize; M];
        // Written so that a NaN residual stays active (and then fails).
        let mut active: [bool; M] =
            std::array::from_fn(|r| !(relative_residual[r] <= SMOOTHING_TOLERANCE));
        if active.iter().any(|a| *a) {
            let mut preconditioned = vec![[0.0; M]; n];
            let mut residual_dot = self.precondition(&residual, &mut preconditioned);
            let mut direction = preconditioned.clone();
            let mut product = vec![[0.0; M]; n];
            let max_iterations = 10 * n + 100;
            let mut iteration = 0;
            while active.iter().any(|a| *a) && iteration < max_iterations {
                iteration += 1;
                let curvature = self.apply_and_dot(&direction, &mut product);
                // A converged field takes steps of 0 and so stays as it is.
                let mut step = [0.0; M];
                for r in 0..M {
                    if active[r] && curvature[r] > 0.0 {
                        step[r] = residual_dot[r] / curvature[r];
                    } else {
                        // Converged (or broken down: the check below then fails).
                        active[r] = false;
                    }
                }
                let (direction_ref, product_ref) = (&direction, &product);
                let mut chunks: Vec<(&mut [[f64; M]], &mut [[f64; M]])> = solution
                    .chunks_mut(BLOCK)
                    .zip(residual.chunks_mut(BLOCK))
                    .collect();
                let squares = Self::blockwise(n, &mut chunks, |range, (x, res)| {
                    let mut sum = [0.0; M];
                    for ((cell, x), res) in range.zip(x.iter_mut()).zip(res.iter_mut()) {
                        for r in 0..M {
                            x[r] += step[r] * direction_ref[cell][r];
                            res[r] -= step[r] * product_ref[cell][r];
                            sum[r] += res[r] * res[r];
                        }
                    }
                    sum
                });
                let updated = relative(squares);
                for r in 0..M {
                    if active[r] {
                        iterations[r] += 1;
                        relative_residual[r] = updated[r];
                        active[r] = !(relative_residual[r] <= SMOOTHING_TOLERANCE);
                    }
                }
                if !active.iter().any(|a| *a) {
                    break;
                }
                let new_residual_dot = self.precondition(&residual, &mut preconditioned);
                let mut ratio = [0.0; M];
                for r in 0..M {
                    if active[r] {
                        ratio[r] = new_residual_dot[r] / residual_dot[r];
                        residual_dot[r] = new_residual_dot[r];
                    }
                }
                // (a converged field's direction is no longer used)
                for (p, z) in direction.iter_mut().zip(&preconditioned) {
                    for r in 0..M {
                        p[r] = z[r] + ratio[r] * p[r];
                    }
                }
            }
        }
        for r in 0..M {
            if relative_residual[r].is_nan() || relative_residual[r] > SMOOTHING_TOLERANCE {
                return Err(CouplingError::SmoothingNotConverged {
                    field: names[r].to_string(),
                    residual: relative_residual[r],
                    iterations: iterations[r],
                    tolerance: SMOOTHING_TOLERANCE,
                });
            }
        }
        Ok(std::array::from_fn(|r| SmoothingReport {
            iterations: iterations[r],
            relative_residual: relative_residual[r],
        }))
    }

    /// Smooths a per-cell field `field` (any unit; a density such as a solid fraction or Ksl,
    /// not an extensive per-cell amount). `name` appears in the error if the solve fails.
    pub fn smooth(&self, field: &[f64], name: &str) -> CouplingResult<(Vec<f64>, SmoothingReport)> {
        let [result] = self.smooth_many([field], [name])?;
        Ok(result)
    }

    /// Smooths M fields at once (one sweep of the direct solver for all of them); each result is
    /// what [`SmoothingOperator::smooth`] gives for that field alone, to the solver tolerance.
    pub fn smooth_many<const M: usize>(
        &self,
        fields: [&[f64]; M],
        names: [&str; M],
    ) -> CouplingResult<[(Vec<f64>, SmoothingReport); M]> {
        let n = self.n_cells();
        for (field, name) in fields.iter().zip(names) {
            if field.len() != n {
                return Err(CouplingError::LengthMismatch {
                    what: format!("field {name}"),
                    got: field.len(),
                    expected: n,
                });
            }
            if let Some(cell) = field.iter().position(|value| !value.is_finite()) {
                return Err(CouplingError::NotFinite {
                    what: format!("field {name} before smoothing"),
                    index: cell,
                    value: field[cell],
                    cause: "a non-finite particle quantity was mapped".to_string(),
                });
            }
        }
        let clock = std::time::Instant::now();
        let result = match self.solver {
            IterativeSolver::JacobiCg => self.smooth_many_jacobi(fields, names),
            IterativeSolver::DicCg | IterativeSolver::MultigridCg => {
                self.smooth_many_together(fields, names)
            }
        };
        self.busy_nanoseconds
            .add(u64::try_from(clock.elapsed().as_nanos()).unwrap_or(u64::MAX));
        result
    }

    /// Adds the constant that restores the integral sum_j V_j xi_j exactly (a constant is in the
    /// Laplacian's null space, so this only moves the solution within the solver tolerance).
    fn restore_integral(&self, field: &[f64], solution: &mut [f64]) {
        let n = self.n_cells();
        let target = fixed_order_sum(|cell| field[cell] * self.volumes[cell], n);
        let achieved = fixed_order_sum(|cell| solution[cell] * self.volumes[cell], n);
        let total_volume = fixed_order_sum(|cell| self.volumes[cell], n);
        let shift = (target - achieved) / total_volume;
        solution.iter_mut().for_each(|value| *value += shift);
    }

    /// The default path: the direct solve when factorised, then DIC-CG on all M fields at once
    /// (only a residual check after the direct solve).
    fn smooth_many_together<const M: usize>(
        &self,
        fields: [&[f64]; M],
        names: [&str; M],
    ) -> CouplingResult<[(Vec<f64>, SmoothingReport); M]> {
        let n = self.n_cells();
        let rhs: Vec<[f64; M]> = (0..n)
            .map(|cell| std::array::from_fn(|r| fields[r][cell] * self.volumes[cell]))
            .collect();
        let mut solution: Vec<[f64; M]> = match &self.direct {
            Some(direct) => {
                let mut columns: [Vec<f64>; M] =
                    std::array::from_fn(|r| (0..n).map(|cell| rhs[cell][r]).collect());
                {
                    let mut iter = columns.iter_mut();
                    let views: [&mut [f64]; M] =
                        std::array::from_fn(|_| iter.next().map(|v| &mut v[..]).unwrap_or(&mut []));
                    direct.solve(views);
                }
                (0..n)
                    .map(|cell| std::array::from_fn(|r| columns[r][cell]))
                    .collect()
            }
            // The field itself is the starting guess of the iteration.
            None => (0..n)
                .map(|cell| std::array::from_fn(|r| fields[r][cell]))
                .collect(),
        };
        let rhs_norm: [f64; M] = dot_many(&rhs, &rhs).map(f64::sqrt);
        let reports = self.block_conjugate_gradients(&rhs, rhs_norm, &mut solution, names)?;
        Ok(std::array::from_fn(|r| {
            let mut values: Vec<f64> = if rhs_norm[r] == 0.0 {
                vec![0.0; n]
            } else {
                solution.iter().map(|value| value[r]).collect()
            };
            if rhs_norm[r] != 0.0 {
                self.restore_integral(fields[r], &mut values);
            }
            (values, reports[r])
        }))
    }

    /// The reference path: the direct solve when factorised, then Jacobi-CG one field after the
    /// other.
    fn smooth_many_jacobi<const M: usize>(
        &self,
        fields: [&[f64]; M],
        names: [&str; M],
    ) -> CouplingResult<[(Vec<f64>, SmoothingReport); M]> {
        let rhs: [Vec<f64>; M] = std::array::from_fn(|r| {
            fields[r]
                .iter()
                .zip(&self.volumes)
                .map(|(value, volume)| value * volume)
                .collect()
        });
        let mut solutions: [Vec<f64>; M] = std::array::from_fn(|r| match &self.direct {
            Some(_) => rhs[r].clone(),
            // The field itself is the starting guess of the iteration.
            None => fields[r].to_vec(),
        });
        if let Some(direct) = &self.direct {
            let columns: [&mut [f64]; M] = {
                let mut iter = solutions.iter_mut();
                std::array::from_fn(|_| iter.next().map(|v| &mut v[..]).unwrap_or(&mut []))
            };
            direct.solve(columns);
        }
        let mut reports = [SmoothingReport {
            iterations: 0,
            relative_residual: 0.0,
        }; M];
        for r in 0..M {
            let rhs_norm = dot(&rhs[r], &rhs[r]).sqrt();
            if rhs_norm == 0.0 {
                solutions[r].iter_mut().for_each(|value| *value = 0.0);
                continue;
            }
            // After the direct solve this only checks (and, were it ever needed, refines).
            reports[r] =
                self.conjugate_gradients(&rhs[r], rhs_norm, &mut solutions[r], names[r])?;
            self.restore_integral(fields[r], &mut solutions[r]);
        }
        let mut solutions = solutions.into_iter();
        Ok(std::array::from_fn(|r| {
            (solutions.next().unwrap_or_default(), reports[r])
        }))
    }

    /// Jacobi-preconditioned CG on A x = rhs from the guess in `solution`, to SMOOTHING_TOLERANCE.
    fn conjugate_gradients(
        &self,
        rhs: &[f64],
        rhs_norm: f64,
        solution: &mut [f64],
        name: &str,
    ) -> CouplingResult<SmoothingReport> {
        let n = self.n_cells();
        let mut product = vec![0.0; n];
        self.apply(solution, &mut product);
        let mut residual: Vec<f64> = rhs.iter().zip(&product).map(|(b, ax)| b - ax).collect();
        let mut relative_residual = dot(&residual, &residual).sqrt() / rhs_norm;
        let mut iterations = 0;
        if relative_residual > SMOOTHING_TOLERANCE {
            let mut preconditioned: Vec<f64> = residual
                .iter()
                .zip(&self.diagonal)
                .map(|(r, d)| r / d)
                .collect();
            let mut direction = preconditioned.clone();
            let mut residual_dot = dot(&residual, &preconditioned);
            let max_iterations = 10 * n + 100;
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
        Ok(SmoothingReport {
            iterations,
            relative_residual,
        })
    }

    /// Smooths each component of a per-cell vector field (e.g. Ksl*Us), all three in one solve.
    pub fn smooth_vectors(
        &self,
        field: &[Vector3<f64>],
        name: &str,
    ) -> CouplingResult<(Vec<Vector3<f64>>, SmoothingReport)> {
        let components: [Vec<f64>; 3] =
            std::array::from_fn(|axis| field.iter().map(|value| value[axis]).collect());
        let names = [
            format!("{name}.x"),
            format!("{name}.y"),
            format!("{name}.z"),
        ];
        let smoothed = self.smooth_many(
            [&components[0][..], &components[1][..], &components[2][..]],
            [names[0].as_str(), names[1].as_str(), names[2].as_str()],
        )?;
        let mut result = vec![Vector3::zeros(); field.len()];
        let mut report = SmoothingReport {
            iterations: 0,
            relative_residual: 0.0,
        };
        for (axis, (values, component_report)) in smoothed.iter().enumerate() {
            for (value, smoothed_value) in result.iter_mut().zip(values) {
                value[axis] = *smoothed_value;
            }
            report.iterations = report.iterations.max(component_report.iterations);
            report.relative_residual = report
                .relative_residual
                .max(component_report.relative_residual);
        }
        Ok((result, report))
    }

    /// Smooths a per-cell solid volume (m3): the solid fraction solid/V is smoothed, the result is
    /// returned as volume again. Follow with `bound_solid_volume` to enforce [eps_min, 1].
    pub fn smooth_solid_volume(
        &self,
        solid_volume: &[f64],
    ) -> CouplingResult<(Vec<f64>, SmoothingReport)> {
        let n = self.n_cells();
        if solid_volume.len() != n {
            return Err(CouplingError::LengthMismatch {
                what: "solid volume per cell".to_string(),
                got: solid_volume.len(),
                expected: n,
            });
        }
        let fraction: Vec<f64> = solid_volume
            .iter()
            .zip(&self.volumes)
            .map(|(solid, volume)| solid / volume)
            .collect();
        let (smoothed, report) = self.smooth(&fraction, "solid fraction")?;
        Ok((
            smoothed
                .iter()
                .zip(&self.volumes)
                .map(|(value, volume)| value * volume)
                .collect(),
            report,
        ))
    }
}

#[cfg(test)]
mod tests {
    //! The iterative solve against the direct one (the envelope Cholesky factorisation, itself
    //! checked against a dense solve in `envelope_cholesky`) and against the Jacobi-CG reference,
    //! on a skewed polyhedral mesh; conservation to round-off (the Laplacian's rows sum to zero and
    //! the constant shift restores the integral), positivity (A is an M-matrix, so A^-1 >= 0) and
    //! thread-count independence (every reduction is summed per fixed block in block order).
    use super::*;
    use crate::coupling::mesh_builder::{box_mesh, BoxMeshSpec};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn mesh(cells: [usize; 3], skewed: bool) -> FoamMesh {
        let size = Vector3::new(
            0.0025 * cells[0] as f64,
            0.0025 * cells[1] as f64,
            0.0025 * cells[2] as f64,
        );
        let mut spec = BoxMeshSpec::regular(cells, Vector3::zeros(), size);
        if skewed {
            spec.perturbation = 0.2;
            spec.split_prisms = true;
            spec.seed = 5;
        }
        box_mesh(&spec).expect("test mesh builds")
    }

    /// Sparse, spiky, non-negative, like a mapped solid fraction.
    fn spiky(n: usize, seed: u64) -> Vec<f64> {
        let mut random = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                if random.gen_bool(0.2) {
                    random.gen_range(0.0..0.6)
                } else {
                    0.0
                }
            })
            .collect()
    }

    fn integral(mesh: &FoamMesh, field: &[f64]) -> f64 {
        field
            .iter()
            .zip(mesh.cell_volumes())
            .map(|(x, v)| x * v)
            .sum()
    }

    fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    }

    // lambda = 8.1 mm on cells of about 2.5 mm: lambda/dx = 3.24 as on the fine dam-break mesh.
    const LENGTH: f64 = 8.1e-3;

    #[test]
    fn dic_cg_and_multigrid_cg_match_the_direct_solve_and_conserve() {
        // Above the multigrid's coarsest size, so it has two levels; still factorised.
        let mesh = mesh([18, 14, 16], true);
        let direct =
            SmoothingOperator::new(&mesh, LENGTH, FaceWeightScheme::Orthogonal).expect("op");
        assert!(direct.is_direct(), "the test mesh is factorised");
        let multigrid = direct.clone().without_direct();
        assert!(multigrid.multigrid_levels() >= 2, "the multigrid is built");
        let dic = multigrid
            .clone()
            .with_iterative_solver(IterativeSolver::DicCg);
        let n = mesh.n_cells();
        let fields: Vec<Vec<f64>> = (0..4).map(|seed| spiky(n, seed)).collect();
        let views = [
            &fields[0][..],
            &fields[1][..],
            &fields[2][..],
            &fields[3][..],
        ];
        let names = ["a", "b", "c", "d"];
        let exact = direct.smooth_many(views, names).expect("direct");
        for iterative in [&multigrid, &dic] {
            let together = iterative.smooth_many(views, names).expect("CG");
            for r in 0..4 {
                let (alone, report) = iterative.smooth(views[r], names[r]).expect("alone");
                assert!(report.iterations > 0 && report.relative_residual <= SMOOTHING_TOLERANCE);
                // |x - x*| / |x*| <= cond(A) * relative residual; cond(A) < 1 + 2 lambda^2
                // max_j sum_f w_f / V_j, a few hundred here, so 1e-12 of residual is within 1e-9.
                for candidate in [&together[r].0, &alone] {
                    let difference = largest_difference(&exact[r].0, candidate);
                    assert!(
                        difference < 1e-9,
                        "{:?}, field {r}: {difference:e} from the direct solve",
                        iterative.iterative_solver()
                    );
                }
                let before = integral(&mesh, views[r]);
                let after = integral(&mesh, &together[r].0);
                assert!(
                    ((after - before) / before).abs() < 1e-13,
                    "field {r}: integral {before:e} -> {after:e}"
                );
                let smallest = together[r].0.iter().fold(f64::INFINITY, |m, x| m.min(*x));
                assert!(
                    smallest > -1e-13,
                    "field {r}: smallest smoothed value {smallest:e}"
                );
            }
        }
    }

    #[test]
    fn dic_needs_far_fewer_iterations_than_jacobi_for_the_same_answer() {
        let mesh = mesh([16, 12, 14], true);
        let operator = SmoothingOperator::new(&mesh, LENGTH, FaceWeightScheme::Orthogonal)
            .expect("op")
            .without_direct();
        let jacobi = operator
            .clone()
            .with_iterative_solver(IterativeSolver::JacobiCg);
        let operator = operator.with_iterative_solver(IterativeSolver::DicCg);
        let field = spiky(mesh.n_cells(), 9);
        let (a, dic_report) = operator.smooth(&field, "x").expect("DIC");
        let (b, jacobi_report) = jacobi.smooth(&field, "x").expect("Jacobi");
        assert!(largest_difference(&b, &a) < 1e-9);
        // DIC removes most of the error's high-frequency part the Jacobi scaling leaves; a
        // preconditioner that saved less than half the iterations would not pay for its sweeps.
        assert!(
            2 * dic_report.iterations < jacobi_report.iterations,
            "DIC {} vs Jacobi {} iterations",
            dic_report.iterations,
            jacobi_report.iterations
        );
    }

    #[test]
    fn a_zero_field_among_others_stays_zero() {
        let mesh = mesh([6, 5, 4], false);
        let operator = SmoothingOperator::new(&mesh, LENGTH, FaceWeightScheme::Orthogonal)
            .expect("op")
            .without_direct();
        let n = mesh.n_cells();
        let (zero, field) = (vec![0.0; n], spiky(n, 3));
        let [(z, _), (x, _)] = operator
            .smooth_many([&zero[..], &field[..]], ["0", "x"])
            .expect("ok");
        assert!(z.iter().all(|v| *v == 0.0));
        assert!(x.iter().any(|v| *v != 0.0));
    }

    #[cfg(feature = "parallel")]
    #[test]
    fn the_result_is_bit_identical_with_one_and_two_threads() {
        // Above PARALLEL_MIN_CELLS, so the products and sums do run on the threads.
        let mesh = mesh([40, 30, 30], false);
        assert!(mesh.n_cells() >= PARALLEL_MIN_CELLS);
        let operator = SmoothingOperator::new(&mesh, LENGTH, FaceWeightScheme::Orthogonal)
            .expect("op")
            .without_direct();
        let n = mesh.n_cells();
        let (a, b, c) = (spiky(n, 1), spiky(n, 2), spiky(n, 4));
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| {
                    operator
                        .smooth_many([&a[..], &b[..], &c[..]], ["a", "b", "c"])
                        .expect("converges")
                })
        };
        let (one, two) = (run(1), run(2));
        for r in 0..3 {
            assert_eq!(one[r].1.iterations, two[r].1.iterations);
            assert!(
                one[r]
                    .0
                    .iter()
                    .zip(&two[r].0)
                    .all(|(x, y)| x.to_bits() == y.to_bits()),
                "field {r} differs between 1 and 2 threads"
            );
        }
    }
}
