//! The large-n path of spectral clustering: a k-nearest-neighbour affinity stored sparse,
//! whose leading eigenvectors [`super::lobpcg`] finds.

use super::lobpcg::BlockOperator;
use nalgebra::DMatrix;

/// Each point's `k` nearest other points and their squared distances, nearest first; by
/// brute force (O(n²·dim), a bounded max-heap per point), which takes a fraction of a
/// second for 10⁴ points in a few dimensions.
pub(super) fn nearest_neighbours(points: &[f64], dim: usize, k: usize) -> Vec<Vec<(usize, f64)>> {
    use std::collections::BinaryHeap;
    /// A candidate ordered by distance, then index (a total order for the heap).
    #[derive(PartialEq)]
    struct Candidate(f64, usize);
    impl Eq for Candidate {}
    impl PartialOrd for Candidate {
        fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Candidate {
        fn cmp(&self, other: &Self) -> std::cmp::Ordering {
            self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
        }
    }
    let n = points.len() / dim;
    let k = k.min(n.saturating_sub(1));
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    (0..n)
        .map(|i| {
            if k == 0 {
                return Vec::new();
            }
            let mut heap: BinaryHeap<Candidate> = BinaryHeap::with_capacity(k + 1);
            let here = row(i);
            // Distance of the current k-th nearest: most points are farther, one compare.
            let mut worst = f64::INFINITY;
            for (j, other) in points.chunks_exact(dim).enumerate() {
                let d: f64 = here.iter().zip(other).map(|(a, b)| (a - b) * (a - b)).sum();
                if d > worst || j == i {
                    continue;
                }
                let candidate = Candidate(d, j);
                if heap.len() < k {
                    heap.push(candidate);
                } else if heap.peek().is_some_and(|w| candidate < *w) {
                    heap.pop();
                    heap.push(candidate);
                }
                if heap.len() == k {
                    worst = heap.peek().map_or(f64::INFINITY, |w| w.0);
                }
            }
            heap.into_sorted_vec()
                .into_iter()
                .map(|Candidate(d, j)| (j, d))
                .collect()
        })
        .collect()
}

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

    /// Number of rows.
    fn rows(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Row sums.
    pub(super) fn row_sums(&self) -> Vec<f64> {
        (0..self.rows())
            .map(|i| {
                self.values[self.row_start[i]..self.row_start[i + 1]]
                    .iter()
                    .sum()
            })
            .collect()
    }

    /// `D M D` for a diagonal `D` given by `scale`.
    pub(super) fn scaled(mut self, scale: &[f64]) -> Self {
        for i in 0..self.rows() {
            for e in self.row_start[i]..self.row_start[i + 1] {
                self.values[e] *= scale[i] * scale[self.columns[e]];
            }
        }
        self
    }
}

impl BlockOperator for SparseSymmetric {
    fn n(&self) -> usize {
        self.rows()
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
