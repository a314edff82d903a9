//! Spectral clustering with the random-walk Laplacian `L = I − D⁻¹K` (Shi & Malik 2000;
//! von Luxburg 2007), as in Su et al. 2018 Sec. III-C.
//!
//! `K_ij = exp(−|x_i − x_j|² / (2σ²))`, `D = diag(K·1)`. The eigenvectors of `L` are
//! `u = D^-½ v` for the eigenvectors `v` of the symmetric `S = D^-½ K D^-½` (eigenvalue
//! `1 − μ` for `μ` of `S`), which is what is decomposed. The points are embedded in the `k`
//! eigenvectors of the smallest eigenvalues and clustered there by k-means++.

use super::{ClusterError, kdtree, kmeans, lobpcg, sparse, sq_dist};
use crate::stats::median_in_place;

/// How many clusters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clusters {
    /// Exactly this many.
    Fixed(usize),
    /// Chosen by the largest eigengap `λ_{k+1} − λ_k` of `L` for `k` in `1..=max`.
    Eigengap {
        /// The largest number considered.
        max: usize,
    },
}

/// How the affinity between points is built and decomposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Affinity {
    /// Every pair: O(n²) memory; decomposed as [`SpectralParams::eigensolver`] says.
    Dense,
    /// Each point with its `neighbours` nearest ([`super::nearest_neighbours`]; symmetrised:
    /// `i ~ j` when either is among the other's), stored sparse, and LOBPCG for the leading
    /// eigenvectors, preconditioned by a sparse Cholesky factor of `(1 + 10⁻⁶) I − S` where
    /// it holds at most 300 values per point (low-dimensional points): for 10⁴–10⁵ points.
    Knn {
        /// Neighbours per point.
        neighbours: usize,
    },
    /// [`Affinity::Dense`] up to `dense_up_to` points, [`Affinity::Knn`] beyond.
    Auto {
        /// The largest n clustered densely.
        dense_up_to: usize,
        /// Neighbours per point beyond it.
        neighbours: usize,
    },
}

/// How the leading eigenvectors of a dense affinity are found (a sparse one always takes
/// LOBPCG).
///
/// ```
/// use manigraph::cluster::{Eigensolver, SpectralParams};
/// let points = [0.0, 0.05, 0.1, 0.12, 5.0, 5.02, 5.1, 5.2];
/// let full = SpectralParams { eigensolver: Eigensolver::Full, ..SpectralParams::default() };
/// let lobpcg = SpectralParams { eigensolver: Eigensolver::Lobpcg, ..full.clone() };
/// let (a, b) = (full.fit(&points, 1).unwrap(), lobpcg.fit(&points, 1).unwrap());
/// assert_eq!(a.labels(), b.labels());
/// assert!((a.eigenvalues()[1] - b.eigenvalues()[1]).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Eigensolver {
    /// A full decomposition (faer's blocked self-adjoint eigensolver): exact, O(n³) time.
    Full,
    /// LOBPCG for just the wanted eigenvectors (residuals below 10⁻⁸): O(n²) time per
    /// iteration, the products with the affinity matrix dominating.
    Lobpcg,
    /// [`Eigensolver::Full`] up to `full_up_to` points, [`Eigensolver::Lobpcg`] beyond.
    Auto {
        /// The largest n decomposed fully.
        full_up_to: usize,
    },
}

/// Where k-means runs: the rows of the leading eigenvectors, scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Embedding {
    /// `u = D^-½ v`: the random-walk Laplacian's eigenvectors, as scikit-learn's
    /// `SpectralClustering` clusters them. A component of the affinity graph sits at
    /// `1/√vol` along its own axis, so tight, well-connected components lie close to the
    /// origin and to each other.
    RandomWalk,
    /// Each row of the eigenvectors `v` scaled to unit length (Ng, Jordan & Weiss 2002):
    /// every component sits on the unit sphere along its own axis, however tight it is, so
    /// that k-means with more clusters than components splits a loose component before it
    /// joins two tight ones.
    RowNormalised,
}

/// Settings of spectral clustering.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralParams {
    /// Number of clusters, fixed or from the eigengap (default: eigengap up to 12).
    pub clusters: Clusters,
    /// Kernel width σ; default: the median over points of the distance to their m-th
    /// nearest neighbour, m = round(ln n) clamped to 1..=7 — the local scale of Zelnik-Manor
    /// & Perona (2004), taken globally, with m small enough that a cluster of a handful of
    /// points still sees its own members.
    pub bandwidth: Option<f64>,
    /// k-means++ restarts in the embedding (default 10).
    pub restarts: usize,
    /// Seed of k-means++ and of the iterative eigensolver's start.
    pub seed: u64,
    /// Affinity (default: dense up to 3000 points, 15 neighbours beyond).
    pub affinity: Affinity,
    /// Eigensolver of a dense affinity (default: the full decomposition up to 1000 points —
    /// exact, no convergence to watch, 0.2 s at 1000 — and LOBPCG beyond, where the full
    /// one grows as n³: 1.3 s at 2000 against LOBPCG's 0.14 s; `cargo bench -p
    /// manigraph-bench --bench spectral`).
    pub eigensolver: Eigensolver,
    /// Where k-means clusters (default [`Embedding::RandomWalk`], as scikit-learn).
    pub embedding: Embedding,
}

impl Default for SpectralParams {
    fn default() -> Self {
        Self {
            clusters: Clusters::Eigengap { max: 12 },
            bandwidth: None,
            restarts: 10,
            seed: 0,
            affinity: Affinity::Auto {
                dense_up_to: 3000,
                neighbours: 15,
            },
            eigensolver: Eigensolver::Auto { full_up_to: 1000 },
            embedding: Embedding::RandomWalk,
        }
    }
}

/// A fitted spectral clustering.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectral {
    labels: Vec<usize>,
    n_clusters: usize,
    bandwidth: f64,
    eigenvalues: Vec<f64>,
}

impl Spectral {
    /// Cluster of each point, `0..n_clusters`, numbered in order of first appearance.
    pub fn labels(&self) -> &[usize] {
        &self.labels
    }
    /// Number of clusters.
    pub fn n_clusters(&self) -> usize {
        self.n_clusters
    }
    /// Kernel width used.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }
    /// Smallest eigenvalues of the random-walk Laplacian, ascending (k + 1 of them with a
    /// fixed k, max + 1 with the eigengap).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }
}

/// Renumbers labels in order of first appearance.
fn canonical(labels: &[usize]) -> (Vec<usize>, usize) {
    let mut map = std::collections::HashMap::new();
    let out = labels
        .iter()
        .map(|l| {
            let next = map.len();
            *map.entry(*l).or_insert(next)
        })
        .collect();
    (out, map.len())
}

impl SpectralParams {
    /// Clusters `points` (`n × dim`, row-major).
    ///
    /// Degenerate input: one point, or all points identical, gives one cluster (with a fixed
    /// k > 1 asked of identical points, an error); more clusters asked than points is an error.
    ///
    /// ```
    /// use manigraph::cluster::SpectralParams;
    /// // Two tight groups on a line.
    /// let points = [0.0, 0.05, 0.1, 0.12, 5.0, 5.02, 5.1, 5.2];
    /// let fit = SpectralParams::default().fit(&points, 1).unwrap();
    /// assert_eq!(fit.n_clusters(), 2);
    /// assert_eq!(fit.labels(), &[0, 0, 0, 0, 1, 1, 1, 1]);
    /// ```
    pub fn fit(&self, points: &[f64], dim: usize) -> Result<Spectral, ClusterError> {
        if dim == 0 || points.is_empty() {
            return Err(ClusterError::Empty);
        }
        if points.len() % dim != 0 {
            return Err(ClusterError::Ragged {
                len: points.len(),
                dim,
            });
        }
        let n = points.len() / dim;
        if let Some(i) = (0..n).find(|&i| {
            points[i * dim..(i + 1) * dim]
                .iter()
                .any(|v| !v.is_finite())
        }) {
            return Err(ClusterError::NonFinite(i));
        }
        match self.clusters {
            Clusters::Fixed(0) => {
                return Err(ClusterError::Setting("n_clusters must be ≥ 1".into()));
            }
            Clusters::Fixed(k) if k > n => {
                return Err(ClusterError::TooManyClusters {
                    asked: k,
                    points: n,
                });
            }
            Clusters::Eigengap { max: 0 } => {
                return Err(ClusterError::Setting("eigengap: max must be ≥ 1".into()));
            }
            _ => {}
        }
        if let Some(b) = self.bandwidth.filter(|b| !(b.is_finite() && *b > 0.0)) {
            return Err(ClusterError::Setting(format!(
                "bandwidth must be > 0, got {b}"
            )));
        }
        let wanted = match self.clusters {
            Clusters::Fixed(k) => k + 1,
            Clusters::Eigengap { max } => max + 1,
        }
        .min(n);
        let neighbours = match self.affinity {
            Affinity::Dense => None,
            Affinity::Knn { neighbours } => Some(neighbours),
            Affinity::Auto {
                dense_up_to,
                neighbours,
            } => (n > dense_up_to).then_some(neighbours),
        };
        let (bandwidth, inv_sqrt, mu, vectors) = match neighbours {
            None => self.dense(points, dim, wanted),
            Some(0) => {
                return Err(ClusterError::Setting("neighbours must be ≥ 1".into()));
            }
            Some(k) => self.knn(points, dim, k, wanted),
        };
        if mu.is_empty() {
            // All points identical (or just one): one cluster.
            if let Clusters::Fixed(k) = self.clusters {
                if k > 1 {
                    return Err(ClusterError::Setting(format!(
                        "n_clusters = {k} but all {n} points are identical"
                    )));
                }
            }
            return Ok(Spectral {
                labels: vec![0; n],
                n_clusters: 1,
                bandwidth,
                eigenvalues: vec![0.0],
            });
        }
        let laplacian: Vec<f64> = mu.iter().map(|m| (1.0 - m).max(0.0)).collect();
        let k = match self.clusters {
            Clusters::Fixed(k) => k,
            Clusters::Eigengap { max } => {
                let max = max.min(laplacian.len() - 1).max(1);
                (1..=max)
                    .max_by(|&a, &b| {
                        (laplacian[a] - laplacian[a - 1])
                            .total_cmp(&(laplacian[b] - laplacian[b - 1]))
                    })
                    .unwrap_or(1)
            }
        };
        // Embedding: the k leading eigenvectors of S, signs fixed so that the largest entry
        // of each is positive, each row scaled as `self.embedding` says.
        let mut embedding = vec![0.0; n * k];
        for (c, v) in vectors.iter().take(k).enumerate() {
            let peak = v
                .iter()
                .copied()
                .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            let sign = if peak < 0.0 { -1.0 } else { 1.0 };
            for i in 0..n {
                embedding[i * k + c] = sign * v[i];
            }
        }
        for (row, &scale) in embedding.chunks_mut(k).zip(&inv_sqrt) {
            let scale = match self.embedding {
                Embedding::RandomWalk => scale,
                Embedding::RowNormalised => {
                    let norm = row.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if norm > 0.0 { 1.0 / norm } else { 1.0 }
                }
            };
            row.iter_mut().for_each(|x| *x *= scale);
        }
        let fit = kmeans(&embedding, k, k, self.restarts, self.seed);
        let (labels, n_clusters) = canonical(&fit.labels);
        Ok(Spectral {
            labels,
            n_clusters,
            bandwidth,
            eigenvalues: laplacian,
        })
    }
}

/// Shift of the sparse path's preconditioner `((1 + shift) I − S)⁻¹`: below the gaps between
/// the wanted eigenvalues, so that it separates them; `(1 + shift) I − S` stays positive
/// definite since S's eigenvalues are at most 1.
const PRECONDITIONER_SHIFT: f64 = 1e-6;

/// Values of the preconditioner's Cholesky factor allowed per point; beyond, LOBPCG runs
/// without it. The fill grows with the points' dimension (at 10⁴ points: 236 per point in
/// 3-D, where the factor halved the time; 533 in 4-D, where it cost more than it saved;
/// 1519 in 10-D, where factoring took 64 s against 1.9 s of iterations without it).
const FACTOR_VALUES_PER_POINT: usize = 300;

/// Residual norm below which LOBPCG has an eigenvector of a dense affinity.
const LOBPCG_TOLERANCE: f64 = 1e-8;

/// Kernel width, `D^-½`, leading eigenvalues of `S` (descending) and eigenvectors.
type Decomposition = (f64, Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

impl SpectralParams {
    /// The dense path: every pair.
    fn dense(&self, points: &[f64], dim: usize, wanted: usize) -> Decomposition {
        let n = points.len() / dim;
        let row = |i: usize| &points[i * dim..(i + 1) * dim];
        let dist2: Vec<f64> = (0..n * n)
            .map(|k| sq_dist(row(k / n), row(k % n)))
            .collect();
        let bandwidth = self
            .bandwidth
            .unwrap_or_else(|| default_bandwidth(&dist2, n));
        if bandwidth == 0.0 || n == 1 {
            return (bandwidth, Vec::new(), Vec::new(), Vec::new());
        }
        let gamma = 1.0 / (2.0 * bandwidth * bandwidth);
        // The kernel in the distances' place: one n × n buffer.
        let mut kernel = dist2;
        kernel.iter_mut().for_each(|d| *d = (-gamma * *d).exp());
        let inv_sqrt: Vec<f64> = kernel
            .chunks(n)
            .map(|row| 1.0 / row.iter().sum::<f64>().sqrt())
            .collect();
        // S = D^-½ K D^-½ in the kernel's place.
        let mut s = kernel;
        for (row, &left) in s.chunks_mut(n).zip(&inv_sqrt) {
            for (v, &right) in row.iter_mut().zip(&inv_sqrt) {
                *v = *v * left * right;
            }
        }
        let full = match self.eigensolver {
            Eigensolver::Full => true,
            Eigensolver::Lobpcg => false,
            Eigensolver::Auto { full_up_to } => n <= full_up_to,
        };
        let (mu, vectors) = if full {
            full_eigenpairs(&s, n, wanted)
        } else {
            // Row-major, as column-major: the transpose, which is S again.
            let s = nalgebra::DMatrix::from_vec(n, n, s);
            lobpcg::leading_eigenpairs(&s, wanted, self.seed, LOBPCG_TOLERANCE, 1000, None)
        };
        (bandwidth, inv_sqrt, mu, vectors)
    }

    /// The sparse path: `k` nearest neighbours, LOBPCG.
    fn knn(&self, points: &[f64], dim: usize, k: usize, wanted: usize) -> Decomposition {
        let n = points.len() / dim;
        let neighbours = kdtree::nearest_neighbours(points, dim, k);
        let bandwidth = self.bandwidth.unwrap_or_else(|| {
            // The same rule as the dense path, from the neighbour lists (m ≤ 7).
            let m = bandwidth_rank(n);
            let mut local: Vec<f64> = neighbours
                .iter()
                .filter_map(|list| list.get(m.saturating_sub(1)).map(|e| e.1.sqrt()))
                .collect();
            let median = median_in_place(&mut local);
            if median > 0.0 {
                median
            } else {
                let mut nonzero: Vec<f64> = neighbours
                    .iter()
                    .flatten()
                    .filter(|e| e.1 > 0.0)
                    .map(|e| e.1.sqrt())
                    .collect();
                median_in_place(&mut nonzero)
            }
        });
        if bandwidth == 0.0 || n == 1 {
            return (bandwidth, Vec::new(), Vec::new(), Vec::new());
        }
        let kernel = sparse::SparseSymmetric::knn_kernel(&neighbours, bandwidth);
        let inv_sqrt: Vec<f64> = kernel.row_sums().iter().map(|d| 1.0 / d.sqrt()).collect();
        let s = kernel.scaled(&inv_sqrt);
        // Shift-and-invert through a sparse Cholesky factor where its fill allows: the
        // wanted eigenvalues of S crowd just below 1 (1 − 5·10⁻⁴ to 1 on three blobs of 10⁴
        // points), where LOBPCG on S alone took 100 iterations and with it takes 4.
        let inverse = s.shifted_inverse(PRECONDITIONER_SHIFT, FACTOR_VALUES_PER_POINT * n);
        let precondition = inverse.as_ref().map(|f| f as &dyn lobpcg::BlockOperator);
        let (mu, vectors) =
            lobpcg::leading_eigenpairs(&s, wanted, self.seed, 1e-6, 1000, precondition);
        (bandwidth, inv_sqrt, mu, vectors)
    }
}

/// The `count` largest eigenvalues of `S = D^-½ K D^-½` (descending) and their unit
/// eigenvectors. `s` is S (n×n row-major).
///
/// A full dense decomposition (faer's blocked self-adjoint eigensolver; nalgebra's if that
/// fails).
fn full_eigenpairs(s: &[f64], n: usize, count: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let s = |i: usize, j: usize| s[i * n + j];
    if let Ok(eigen) = faer::Mat::<f64>::from_fn(n, n, s).self_adjoint_eigen(faer::Side::Lower) {
        // Ascending: the last `count` columns, largest first.
        let values = eigen.S().column_vector();
        let vectors = eigen.U();
        let picked: Vec<usize> = (0..n).rev().take(count).collect();
        let mu = picked.iter().map(|&c| values[c]).collect();
        let vecs = picked
            .iter()
            .map(|&c| (0..n).map(|i| vectors[(i, c)]).collect())
            .collect();
        return (mu, vecs);
    }
    let eigen = nalgebra::SymmetricEigen::new(nalgebra::DMatrix::from_fn(n, n, s));
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    order.truncate(count);
    let mu = order.iter().map(|&c| eigen.eigenvalues[c]).collect();
    let vectors = order
        .iter()
        .map(|&c| eigen.eigenvectors.column(c).iter().copied().collect())
        .collect();
    (mu, vectors)
}

/// The neighbour rank m of the default bandwidth: round(ln n) in 1..=7, and below n
/// (0 for a single point).
fn bandwidth_rank(n: usize) -> usize {
    ((n as f64).ln().round() as usize)
        .clamp(1, 7)
        .min(n.saturating_sub(1))
}

/// Median over points of the distance to the m-th nearest neighbour, m = round(ln n) in
/// 1..=7 (and < n); if that is 0, the median of the non-zero pairwise distances; 0 if all
/// points coincide.
/// The median over points of the distance to their `m`-th nearest neighbour (`m` clamped
/// to `1..n`), or the median nonzero distance where that is 0; 0 for fewer than two points.
/// A kernel width at the scale of groups of about `m + 1` points.
///
/// ```
/// use manigraph::cluster::neighbour_scale;
/// // Two groups of three points 1 apart inside, 10 apart between.
/// let points = [0.0, 1.0, 2.0, 10.0, 11.0, 12.0];
/// assert_eq!(neighbour_scale(&points, 1, 1), 1.0);
/// assert_eq!(neighbour_scale(&points, 1, 2), 2.0);
/// ```
pub fn neighbour_scale(points: &[f64], dim: usize, m: usize) -> f64 {
    if dim == 0 {
        return 0.0;
    }
    let n = points.len() / dim;
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    let dist2: Vec<f64> = (0..n * n)
        .map(|k| sq_dist(row(k / n), row(k % n)))
        .collect();
    scale_at_rank(&dist2, n, m.clamp(1, n.saturating_sub(1).max(1)))
}

fn default_bandwidth(dist2: &[f64], n: usize) -> f64 {
    scale_at_rank(dist2, n, bandwidth_rank(n))
}

fn scale_at_rank(dist2: &[f64], n: usize, kth: usize) -> f64 {
    if kth == 0 || n < 2 {
        return 0.0;
    }
    let mut local: Vec<f64> = (0..n)
        .map(|i| {
            let mut row: Vec<f64> = (0..n)
                .filter(|&j| j != i)
                .map(|j| dist2[i * n + j])
                .collect();
            row.select_nth_unstable_by(kth - 1, f64::total_cmp);
            row[kth - 1].sqrt()
        })
        .collect();
    let m = median_in_place(&mut local);
    if m > 0.0 {
        return m;
    }
    let mut nonzero: Vec<f64> = dist2
        .iter()
        .filter(|&&d| d > 0.0)
        .map(|d| d.sqrt())
        .collect();
    median_in_place(&mut nonzero)
}
