//! An aggregation multigrid V-cycle, the preconditioner of the smoothing CG on meshes too large to
//! factorise (see `smoothing`).
//!
//! The smoothing matrix A = V + lambda^2 L is a symmetric M-matrix (positive diagonal, off-diagonal
//! entries -c_ij <= 0). Levels are built once per run by plain aggregation: cells are grouped with
//! their neighbours (a cell none of whose neighbours is taken yet starts an aggregate of itself and
//! all of them; the cells left join the aggregate of the neighbour they are most strongly coupled
//! to), and the coarse matrix is the Galerkin product P^T A P of the piecewise-constant
//! prolongation P, again a symmetric M-matrix. The coarsest level (a few thousand cells) is
//! factorised by [`EnvelopeCholesky`].
//!
//! One V-cycle from x = 0: a forward Gauss-Seidel sweep, the residual summed over each aggregate,
//! the cycle on the coarse level, its correction added back to every cell of the aggregate, a
//! backward Gauss-Seidel sweep. With the forward sweep before and the backward one after, and the
//! coarsest level solved exactly, the cycle is a symmetric positive definite operator, so it is a
//! valid CG preconditioner (Vanek, Mandel & Brezina, Computing 56, 1996; Notay, ETNA 37, 2010).
//! Everything runs serially in cell order and sums in a fixed order: the result does not depend
//! on the thread count.

use super::envelope_cholesky::EnvelopeCholesky;

/// Stop coarsening below this many cells (then factorise).
const COARSEST_CELLS: usize = 4000;
/// Give up (no multigrid) if a level shrinks by less than this factor.
const MIN_COARSENING: f64 = 1.5;

/// One level's matrix: diagonal and the positive coefficients c_ij = -A_ij of each row.
#[derive(Debug, Clone)]
struct LevelMatrix {
    diagonal: Vec<f64>,
    offsets: Vec<usize>,
    cells: Vec<u32>,
    coefficients: Vec<f64>,
}

impl LevelMatrix {
    fn n(&self) -> usize {
        self.diagonal.len()
    }
    fn row(&self, cell: usize) -> std::ops::Range<usize> {
        self.offsets[cell]..self.offsets[cell + 1]
    }
}

#[derive(Debug, Clone)]
struct Level {
    matrix: LevelMatrix,
    /// Aggregate (coarse cell) of each cell of this level.
    aggregate: Vec<u32>,
    n_coarse: usize,
}

/// The levels and the factorised coarsest matrix.
#[derive(Debug, Clone)]
pub(crate) struct AggregationMultigrid {
    levels: Vec<Level>,
    coarsest: EnvelopeCholesky,
    coarsest_n: usize,
}

/// Aggregates of `matrix`'s cells: (aggregate of each cell, number of aggregates).
fn aggregate(matrix: &LevelMatrix) -> (Vec<u32>, usize) {
    const NONE: u32 = u32::MAX;
    let n = matrix.n();
    let mut aggregate = vec![NONE; n];
    let mut count = 0u32;
    for cell in 0..n {
        if aggregate[cell] != NONE {
            continue;
        }
        let row = matrix.row(cell);
        if matrix.cells[row.clone()]
            .iter()
            .all(|&nb| aggregate[nb as usize] == NONE)
        {
            aggregate[cell] = count;
            for &nb in &matrix.cells[row] {
                aggregate[nb as usize] = count;
            }
            count += 1;
        }
    }
    // The rest join their most strongly coupled aggregated neighbour, or form their own.
    let first_pass = aggregate.clone();
    for cell in 0..n {
        if first_pass[cell] != NONE {
            continue;
        }
        let mut best: Option<(f64, u32)> = None;
        for entry in matrix.row(cell) {
            let target = first_pass[matrix.cells[entry] as usize];
            if target != NONE && best.is_none_or(|(c, _)| matrix.coefficients[entry] > c) {
                best = Some((matrix.coefficients[entry], target));
            }
        }
        aggregate[cell] = match best {
            Some((_, target)) => target,
            None => {
                count += 1;
                count - 1
            }
        };
    }
    (aggregate, count as usize)
}

/// The Galerkin coarse matrix P^T A P of the aggregation.
fn coarsen(matrix: &LevelMatrix, aggregate: &[u32], n_coarse: usize) -> LevelMatrix {
    let mut diagonal = vec![0.0; n_coarse];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n_coarse];
    for (cell, &a) in aggregate.iter().enumerate() {
        diagonal[a as usize] += matrix.diagonal[cell];
        members[a as usize].push(cell);
    }
    let mut offsets = vec![0usize];
    let mut cells = Vec::new();
    let mut coefficients = Vec::new();
    let mut row: Vec<(u32, f64)> = Vec::new();
    for (coarse, cell_list) in members.iter().enumerate() {
        row.clear();
        for &cell in cell_list {
            for entry in matrix.row(cell) {
                let target = aggregate[matrix.cells[entry] as usize];
                if target as usize == coarse {
                    // A link inside the aggregate: -c_ij enters the coarse diagonal.
                    diagonal[coarse] -= matrix.coefficients[entry];
                } else {
                    row.push((target, matrix.coefficients[entry]));
                }
            }
        }
        // Stable sort by target: the sums below run in a fixed order.
        row.sort_by_key(|&(target, _)| target);
        let mut index = 0;
        while index < row.len() {
            let target = row[index].0;
            let mut sum = 0.0;
            while index < row.len() && row[index].0 == target {
                sum += row[index].1;
                index += 1;
            }
            cells.push(target);
            coefficients.push(sum);
        }
        offsets.push(cells.len());
    }
    LevelMatrix {
        diagonal,
        offsets,
        cells,
        coefficients,
    }
}

impl AggregationMultigrid {
    /// The hierarchy of the matrix with `diagonal` and coefficients c = -A_ij of the neighbours
    /// `neighbour_cells[neighbour_offsets[i]..neighbour_offsets[i + 1]]` of each cell; `None` when
    /// the mesh does not coarsen (or the coarsest level does not factorise): the caller then
    /// preconditions otherwise.
    pub(crate) fn new(
        diagonal: &[f64],
        off_diagonal: &[f64],
        neighbour_offsets: &[usize],
        neighbour_cells: &[usize],
    ) -> Option<Self> {
        if diagonal.len() >= u32::MAX as usize {
            return None;
        }
        let mut matrix = LevelMatrix {
            diagonal: diagonal.to_vec(),
            offsets: neighbour_offsets.to_vec(),
            cells: neighbour_cells.iter().map(|&c| c as u32).collect(),
            coefficients: off_diagonal.to_vec(),
        };
        let mut levels = Vec::new();
        while matrix.n() > COARSEST_CELLS {
            let (aggregate, n_coarse) = aggregate(&matrix);
            if (matrix.n() as f64) < MIN_COARSENING * n_coarse as f64 {
                return None;
            }
            let coarse = coarsen(&matrix, &aggregate, n_coarse);
            levels.push(Level {
                matrix,
                aggregate,
                n_coarse,
            });
            matrix = coarse;
        }
        if levels.is_empty() {
            return None;
        }
        let coarsest = EnvelopeCholesky::new(&matrix.diagonal, &|cell: usize| {
            matrix
                .row(cell)
                .map(|entry| (matrix.cells[entry] as usize, matrix.coefficients[entry]))
                .collect()
        })?;
        Some(Self {
            levels,
            coarsest,
            coarsest_n: matrix.n(),
        })
    }

    /// Number of levels including the coarsest.
    pub(crate) fn depth(&self) -> usize {
        self.levels.len() + 1
    }

    /// z = B r, B one V-cycle from zero (symmetric positive definite), for M interleaved fields.
    pub(crate) fn apply<const M: usize>(&self, residual: &[[f64; M]], z: &mut [[f64; M]]) {
        self.cycle(0, residual, z);
    }

    fn cycle<const M: usize>(&self, level: usize, rhs: &[[f64; M]], x: &mut [[f64; M]]) {
        if level == self.levels.len() {
            let mut columns: [Vec<f64>; M] =
                std::array::from_fn(|r| rhs.iter().map(|value| value[r]).collect());
            {
                let mut iter = columns.iter_mut();
                let views: [&mut [f64]; M] =
                    std::array::from_fn(|_| iter.next().map(|v| &mut v[..]).unwrap_or(&mut []));
                self.coarsest.solve(views);
            }
            for (cell, value) in x.iter_mut().enumerate().take(self.coarsest_n) {
                *value = std::array::from_fn(|r| columns[r][cell]);
            }
            return;
        }
        let Level {
            matrix,
            aggregate,
            n_coarse,
        } = &self.levels[level];
        let n = matrix.n();
        // Forward Gauss-Seidel from x = 0: only the cells already visited are non-zero.
        for cell in 0..n {
            let mut sum = rhs[cell];
            for entry in matrix.row(cell) {
                let neighbour = matrix.cells[entry] as usize;
                if neighbour < cell {
                    let c = matrix.coefficients[entry];
                    for r in 0..M {
                        sum[r] += c * x[neighbour][r];
                    }
                }
            }
            let d = matrix.diagonal[cell];
            x[cell] = std::array::from_fn(|r| sum[r] / d);
        }
        // Residual summed per aggregate. After the forward sweep row i of b - A x reduces to
        // its upper part, sum_{j>i} c_ij x_j (the rest is the sweep's own equation for x_i).
        let mut coarse_rhs = vec![[0.0; M]; *n_coarse];
        for cell in 0..n {
            let mut residual = [0.0; M];
            for entry in matrix.row(cell) {
                let neighbour = matrix.cells[entry] as usize;
                if neighbour > cell {
                    let c = matrix.coefficients[entry];
                    for r in 0..M {
                        residual[r] += c * x[neighbour][r];
                    }
                }
            }
            let target = &mut coarse_rhs[aggregate[cell] as usize];
            for r in 0..M {
                target[r] += residual[r];
            }
        }
        let mut coarse_x = vec![[0.0; M]; *n_coarse];
        self.cycle(level + 1, &coarse_rhs, &mut coarse_x);
        for cell in 0..n {
            let correction = coarse_x[aggregate[cell] as usize];
            for r in 0..M {
                x[cell][r] += correction[r];
            }
        }
        // Backward Gauss-Seidel.
        for cell in (0..n).rev() {
            let mut sum = rhs[cell];
            for entry in matrix.row(cell) {
                let c = matrix.coefficients[entry];
                let neighbour = &x[matrix.cells[entry] as usize];
                for r in 0..M {
                    sum[r] += c * neighbour[r];
                }
            }
            let d = matrix.diagonal[cell];
            x[cell] = std::array::from_fn(|r| sum[r] / d);
        }
    }
}
