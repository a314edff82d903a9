//! k-means++ seeding (Arthur & Vassilvitskii 2007) and Lloyd iterations, with restarts.

use super::sq_dist;
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// A k-means result.
#[derive(Debug, Clone, PartialEq)]
pub struct KMeans {
    /// Cluster of each point, `0..k`.
    pub labels: Vec<usize>,
    /// Centroids, `k × dim` row-major.
    pub centroids: Vec<f64>,
    /// Sum of squared distances of points to their centroid.
    pub inertia: f64,
}

/// k-means of `points` (`n × dim`, row-major) into `k` clusters: the best of `restarts`
/// k-means++ initialisations by inertia, each refined by Lloyd iterations until no label
/// changes (at most 300). Deterministic for a seed. `k` must be in `1..=n`.
///
/// ```
/// let points = [0.0, 0.1, 0.2, 10.0, 10.1, 10.2];
/// let fit = manigraph::cluster::kmeans(&points, 1, 2, 5, 7);
/// assert_eq!(fit.labels[0], fit.labels[2]);
/// assert_ne!(fit.labels[0], fit.labels[3]);
/// ```
pub fn kmeans(points: &[f64], dim: usize, k: usize, restarts: usize, seed: u64) -> KMeans {
    let n = points.len() / dim.max(1);
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    let mut rng = StdRng::seed_from_u64(seed);
    let mut best: Option<KMeans> = None;
    for _ in 0..restarts.max(1) {
        // k-means++ seeding.
        let mut centroids: Vec<f64> = Vec::with_capacity(k * dim);
        centroids.extend_from_slice(row(rng.random_range(0..n)));
        let mut nearest: Vec<f64> = (0..n).map(|i| sq_dist(row(i), &centroids[..dim])).collect();
        while centroids.len() < k * dim {
            let total: f64 = nearest.iter().sum();
            let pick = if total > 0.0 {
                let mut target = rng.random_range(0.0..total);
                let mut chosen = n - 1;
                for (i, w) in nearest.iter().enumerate() {
                    if target < *w {
                        chosen = i;
                        break;
                    }
                    target -= w;
                }
                chosen
            } else {
                rng.random_range(0..n)
            };
            let start = centroids.len();
            centroids.extend_from_slice(row(pick));
            for (i, d) in nearest.iter_mut().enumerate() {
                *d = d.min(sq_dist(row(i), &centroids[start..start + dim]));
            }
        }
        let fit = lloyd(points, dim, centroids);
        if best.as_ref().is_none_or(|b| fit.inertia < b.inertia) {
            best = Some(fit);
        }
    }
    best.unwrap_or(KMeans {
        labels: vec![0; n],
        centroids: Vec::new(),
        inertia: 0.0,
    })
}

/// Lloyd iterations from `centroids` (`k × dim`, row-major) until no label changes (at
/// most 300): each point to its nearest centroid (the lower index on a tie), each
/// centroid to the mean of its points (kept where it has none).
pub(crate) fn lloyd(points: &[f64], dim: usize, mut centroids: Vec<f64>) -> KMeans {
    let n = points.len() / dim.max(1);
    let k = centroids.len() / dim.max(1);
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    let mut labels = vec![usize::MAX; n];
    for _ in 0..300 {
        let mut changed = false;
        for (i, label) in labels.iter_mut().enumerate() {
            let (mut bj, mut bd) = (0, f64::INFINITY);
            for j in 0..k {
                let d = sq_dist(row(i), &centroids[j * dim..(j + 1) * dim]);
                if d < bd {
                    (bj, bd) = (j, d);
                }
            }
            if *label != bj {
                *label = bj;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let mut sums = vec![0.0; k * dim];
        let mut counts = vec![0usize; k];
        for (i, &l) in labels.iter().enumerate() {
            counts[l] += 1;
            for (s, x) in sums[l * dim..(l + 1) * dim].iter_mut().zip(row(i)) {
                *s += x;
            }
        }
        for j in 0..k {
            if counts[j] > 0 {
                for (c, s) in centroids[j * dim..(j + 1) * dim]
                    .iter_mut()
                    .zip(&sums[j * dim..(j + 1) * dim])
                {
                    *c = s / counts[j] as f64;
                }
            }
        }
    }
    let inertia = (0..n)
        .map(|i| sq_dist(row(i), &centroids[labels[i] * dim..(labels[i] + 1) * dim]))
        .sum();
    KMeans {
        labels,
        centroids,
        inertia,
    }
}
