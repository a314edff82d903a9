//! The large-n path of spectral clustering: a k-nearest-neighbour affinity stored sparse,
//! whose leading eigenvectors [`super::lobpcg`] finds, preconditioned by a sparse Cholesky
//! factor of the shifted Laplacian ([`ShiftedInverse`]) where its fill allows.

use super::lobpcg::BlockOperator;
use nalgebra::DMatrix;

/// A symmetric sparse matrix in compressed rows.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SparseSymmetric {
    row_start: Vec<usize>,
    columns: Vec<usize>,
    values: Vec<f64>,
}

impl SparseSymmetric {
    /// The kernel `K_ij = exp(−d²/2σ²)` on the symmetrised k-nearest-neighbour graph
    /// (`i ~ j` when either is among the other's neighbours), with `K_ii = 1`.
    pub(super) fn knn_kernel(neighbours: &[Vec<(usize, f64)>], bandwidth: f64) -> Self {
        let n = neighbours.len();
        let gamma = 1.0 / (2.0 * bandwidth * bandwidth);
        let mut entries: Vec<Vec<(usize, f64)>> = (0..n).map(|i| vec![(i, 1.0)]).collect();
        for (i, list) in neighbours.iter().enumerate() {
            for &(j, d2) in list {
                let w = (-gamma * d2).exp();
                entries[i].push((j, w));
                entries[j].push((i, w));
            }
        }
        let mut row_start = Vec::with_capacity(n + 1);
        let mut columns = Vec::new();
        let mut values = Vec::new();
        row_start.push(0);
        for mut row in entries {
            row.sort_by_key(|e| e.0);
            row.dedup_by_key(|e| e.0);
            for (j, w) in row {
                columns.push(j);
                values.push(w);
            }
            row_start.push(columns.len());
        }
        Self {
            row_start,
            columns,
            values,
        }
    }

    /// Row sums.
    pub(super) fn row_sums(&self) -> Vec<f64> {
        (0..self.n())
            .map(|i| {
                self.values[self.row_start[i]..self.row_start[i + 1]]
                    .iter()
                    .sum()
            })
            .collect()
    }

    /// `D M D` for a diagonal `D` given by `scale`.
    pub(super) fn scaled(mut self, scale: &[f64]) -> Self {
        for i in 0..self.n() {
            for e in self.row_start[i]..self.row_start[i + 1] {
                self.values[e] *= scale[i] * scale[self.columns[e]];
            }
        }
        self
    }
}

impl BlockOperator for SparseSymmetric {
    fn n(&self) -> usize {
        self.row_start.len() - 1
    }

    /// `self · x` for a block `x` (n × b), row by row over a row-major copy of `x` so that
    /// each stored entry touches `b` contiguous values.
    fn times(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let (n, b) = x.shape();
        // Column-major b × n: column j is row j of x.
        let xt = x.transpose();
        let mut out_t = DMatrix::zeros(b, n);
        for i in 0..n {
            let mut target = out_t.column_mut(i);
            for e in self.row_start[i]..self.row_start[i + 1] {
                target.axpy(self.values[e], &xt.column(self.columns[e]), 1.0);
            }
        }
        out_t.transpose()
    }
}

/// `((1 + shift) I − S)⁻¹` for a symmetric `S` with eigenvalues at most 1, by a sparse
/// Cholesky factor (faer, fill-reducing AMD ordering): the preconditioner that turns
/// LOBPCG's search for the leading eigenvectors of `S` into shift-and-invert — the
/// eigenvalues `μ` near 1 become `1 / (1 + shift − μ)`, far apart from the bulk.
pub(super) struct ShiftedInverse {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl SparseSymmetric {
    /// `S`'s shifted inverse, or `None` when its factor would hold more than `budget`
    /// values (the fill of a neighbour graph in many dimensions can approach n²) or the
    /// factorisation fails.
    pub(super) fn shifted_inverse(&self, shift: f64, budget: usize) -> Option<ShiftedInverse> {
        use faer::sparse::{SparseColMat, Triplet};
        let n = self.n();
        let mut triplets = Vec::with_capacity(self.values.len() / 2 + n);
        for i in 0..n {
            for e in self.row_start[i]..self.row_start[i + 1] {
                let j = self.columns[e];
                if j < i {
                    triplets.push(Triplet::new(i, j, -self.values[e]));
                } else if j == i {
                    triplets.push(Triplet::new(i, i, 1.0 + shift - self.values[e]));
                }
            }
        }
        let lower = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).ok()?;
        let symbolic = faer::sparse::linalg::cholesky::factorize_symbolic_cholesky(
            lower.symbolic(),
            faer::Side::Lower,
            Default::default(),
            Default::default(),
        )
        .ok()?;
        if symbolic.len_val() > budget {
            return None;
        }
        // `sp_cholesky` repeats the symbolic analysis: faer's high-level factor does not
        // take this one, nor tell its size before the numeric factorisation allocates it.
        let llt = lower.sp_cholesky(faer::Side::Lower).ok()?;
        Some(ShiftedInverse { llt })
    }
}

impl BlockOperator for ShiftedInverse {
    fn n(&self) -> usize {
        faer::linalg::solvers::ShapeCore::nrows(&self.llt)
    }

    /// The inverse applied to each column of `x`.
    fn times(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        use faer::linalg::solvers::Solve;
        let (n, b) = x.shape();
        let mut rhs = faer::Mat::<f64>::from_fn(n, b, |i, j| x[(i, j)]);
        self.llt.solve_in_place(rhs.as_mut());
        DMatrix::from_fn(n, b, |i, j| rhs[(i, j)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// S of a few points on a line, with two neighbours each.
    fn small() -> SparseSymmetric {
        let points = [0.0, 0.3, 0.5, 1.1, 1.2, 2.0, 2.4];
        let kernel = SparseSymmetric::knn_kernel(
            &crate::cluster::kdtree::nearest_neighbours(&points, 1, 2),
            0.5,
        );
        let inv_sqrt: Vec<f64> = kernel.row_sums().iter().map(|d| 1.0 / d.sqrt()).collect();
        kernel.scaled(&inv_sqrt)
    }

    #[test]
    fn the_shifted_inverse_inverts_the_shifted_matrix() {
        let s = small();
        let shift = 1e-3;
        let inverse = s.shifted_inverse(shift, 1000).expect("factors");
        let x = DMatrix::from_fn(7, 2, |i, j| {
            (i as f64 + 1.0) * if j == 0 { 1.0 } else { -0.5 }
        });
        let y = inverse.times(&x);
        // ((1 + shift) I − S) y = x.
        let back = &y * (1.0 + shift) - s.times(&y);
        assert!((back - &x).amax() < 1e-9 * x.amax());
    }

    #[test]
    fn a_factor_over_its_budget_is_not_made() {
        assert!(small().shifted_inverse(1e-3, 3).is_none());
    }
}
