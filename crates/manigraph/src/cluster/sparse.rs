//! The large-n path of spectral clustering: a k-nearest-neighbour affinity stored sparse,
//! and the leading eigenvectors of `S = D^-½ K D^-½` by LOBPCG (Knyazev 2001), a block
//! method: it converges to the leading invariant subspace even when the leading eigenvalue
//! is repeated, as it is (1, once per cluster) for well-separated clusters.

use nalgebra::{DMatrix, SymmetricEigen};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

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
    pub(super) fn n(&self) -> usize {
        self.row_start.len() - 1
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

/// Orthonormalises the columns of `block` against the orthonormal columns of `against` and
/// among themselves (block Gram–Schmidt, twice, then a Householder QR); drops columns that
/// vanish.
fn orthonormal_complement(block: &DMatrix<f64>, against: &DMatrix<f64>) -> DMatrix<f64> {
    let mut v = block.clone();
    for _ in 0..2 {
        if against.ncols() > 0 {
            let projection = against.transpose() * &v;
            v -= against * projection;
        }
    }
    let scale = block.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    if v.ncols() == 0 || scale == 0.0 {
        return DMatrix::zeros(block.nrows(), 0);
    }
    // Cholesky QR twice (fast, and stable enough after two passes); when the block is
    // nearly rank-deficient the Gram matrix is not positive definite: Householder QR then,
    // dropping the columns that vanish.
    let cholesky_qr = |v: &DMatrix<f64>| {
        let gram = v.transpose() * v;
        let r = gram.cholesky()?.l().transpose();
        let r_inv = r.try_inverse()?;
        Some(v * r_inv)
    };
    let well_conditioned = cholesky_qr(&v).and_then(|q| cholesky_qr(&q)).filter(|q| {
        let gram = q.transpose() * q;
        (gram - DMatrix::identity(q.ncols(), q.ncols())).amax() < 1e-8
    });
    let mut q = match well_conditioned {
        Some(q) => q,
        None => {
            let qr = v.clone().qr();
            let (q, r) = (qr.q(), qr.r());
            let kept: Vec<nalgebra::DVector<f64>> = (0..r.ncols().min(r.nrows()))
                .filter(|&c| r[(c, c)].abs() > 1e-10 * scale)
                .map(|c| q.column(c).into_owned())
                .collect();
            if kept.is_empty() {
                return DMatrix::zeros(block.nrows(), 0);
            }
            DMatrix::from_columns(&kept)
        }
    };
    // Once more against `against`: the factorisation keeps the span, rounding may not.
    if against.ncols() > 0 {
        let projection = against.transpose() * &q;
        q -= against * projection;
        if let Some(again) = cholesky_qr(&q) {
            q = again;
        }
    }
    q
}

/// Eigenpairs of a small symmetric matrix, eigenvalues descending.
fn descending(h: DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let h = (&h + h.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(h);
    let mut order: Vec<usize> = (0..eigen.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let values = order.iter().map(|&i| eigen.eigenvalues[i]).collect();
    let vectors = DMatrix::from_columns(
        &order
            .iter()
            .map(|&i| eigen.eigenvectors.column(i).into_owned())
            .collect::<Vec<_>>(),
    );
    (values, vectors)
}

/// The `count` largest eigenvalues (descending) and unit eigenvectors of the symmetric
/// `a`, by LOBPCG without a preconditioner, a block of `count + 8` vectors drawn from
/// `seed`, until every wanted residual `|a v − λ v|` is below `tolerance` or after
/// `max_iterations`.
pub(super) fn leading_eigenpairs(
    a: &SparseSymmetric,
    count: usize,
    seed: u64,
    tolerance: f64,
    max_iterations: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.n();
    let block = (count + 8).min(n);
    let mut rng = StdRng::seed_from_u64(seed);
    let start = DMatrix::from_fn(n, block, |_, _| StandardNormal.sample(&mut rng));
    let mut x = orthonormal_complement(&start, &DMatrix::zeros(n, 0));
    let mut ax = a.times(&x);
    let (mut theta, rotation) = descending(x.transpose() * &ax);
    x = &x * &rotation;
    ax = &ax * &rotation;
    let mut p: Option<DMatrix<f64>> = None;
    for _ in 0..max_iterations {
        let m = x.ncols();
        let mut residual = ax.clone();
        for (c, &t) in theta.iter().enumerate().take(m) {
            residual.column_mut(c).axpy(-t, &x.column(c), 1.0);
        }
        let worst = (0..count.min(m))
            .map(|c| residual.column(c).norm())
            .fold(0.0, f64::max);
        if worst < tolerance {
            break;
        }
        let search = match &p {
            Some(p) => DMatrix::from_columns(
                &residual
                    .column_iter()
                    .chain(p.column_iter())
                    .map(|c| c.into_owned())
                    .collect::<Vec<_>>(),
            ),
            None => residual,
        };
        let q = orthonormal_complement(&search, &x);
        if q.ncols() == 0 {
            break;
        }
        let aq = a.times(&q);
        // Rayleigh–Ritz on [X Q].
        let basis = DMatrix::from_columns(
            &x.column_iter()
                .chain(q.column_iter())
                .map(|c| c.into_owned())
                .collect::<Vec<_>>(),
        );
        let abasis = DMatrix::from_columns(
            &ax.column_iter()
                .chain(aq.column_iter())
                .map(|c| c.into_owned())
                .collect::<Vec<_>>(),
        );
        let (values, y) = descending(basis.transpose() * &abasis);
        let y = y.columns(0, m).into_owned();
        let yq = y.rows(m, q.ncols()).into_owned();
        let new_x = &basis * &y;
        ax = &abasis * &y;
        p = Some(&q * &yq);
        x = new_x;
        theta = values[..m].to_vec();
    }
    let values = theta[..count.min(x.ncols())].to_vec();
    let vectors = (0..values.len())
        .map(|c| x.column(c).iter().copied().collect())
        .collect();
    (values, vectors)
}
