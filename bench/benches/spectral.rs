//! Spectral clustering speed: n points in 2-D (three anisotropic blobs), fixed kernel width
//! and k = 3, the same data scripts/spectral_sklearn_time.py times with scikit-learn; the
//! dense path at n = 300–2000, decomposed fully (the baseline) and by LOBPCG, and the sparse
//! path (15 nearest neighbours, LOBPCG) at n = 1000 and 10000; and its neighbour search,
//! the k-d tree against comparing every pair (the baseline), at n = 10000 in 2- to 10-D.
//!
//! `cargo bench -p manigraph-bench --bench spectral`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use manigraph::cluster::{
    Affinity, Clusters, Eigensolver, NeighbourSearch, SpectralParams, nearest_neighbours_by,
};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use std::hint::black_box;

/// Three blobs at (0,0), (4,0), (0,4), σ = 0.5, sheared, `n` points in all (seeded).
pub fn blobs(n: usize) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(170);
    let noise = Normal::new(0.0, 0.5).expect("valid");
    let centres = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)];
    (0..n)
        .flat_map(|i| {
            let (cx, cy) = centres[i % 3];
            let (x, y) = (cx + noise.sample(&mut rng), cy + noise.sample(&mut rng));
            [0.6 * x - 0.4 * y, -0.6 * x + 0.8 * y]
        })
        .collect()
}

/// `n` points of unit Gaussian noise in `dim` dimensions (seeded).
fn cloud(n: usize, dim: usize) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(171);
    let noise = Normal::new(0.0, 1.0).expect("valid");
    (0..n * dim).map(|_| noise.sample(&mut rng)).collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("knn");
    group.sample_size(10);
    for dim in [2usize, 4, 6, 8, 10] {
        let points = cloud(10_000, dim);
        for (name, search) in [
            ("kd_tree", NeighbourSearch::KdTree),
            ("every_pair", NeighbourSearch::EveryPair),
        ] {
            group.bench_with_input(BenchmarkId::new(name, dim), &points, |b, p| {
                b.iter(|| nearest_neighbours_by(black_box(p), dim, 15, search))
            });
        }
    }
    group.finish();
    for (name, eigensolver) in [
        ("spectral_dense_full", Eigensolver::Full),
        ("spectral_dense_lobpcg", Eigensolver::Lobpcg),
    ] {
        let mut group = c.benchmark_group(name);
        group.sample_size(10);
        for n in [300usize, 1000, 2000] {
            let points = blobs(n);
            let params = SpectralParams {
                clusters: Clusters::Fixed(3),
                bandwidth: Some(0.5),
                affinity: Affinity::Dense,
                eigensolver,
                ..SpectralParams::default()
            };
            group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
                b.iter(|| params.fit(black_box(p), 2).expect("fits"))
            });
        }
        group.finish();
    }
    let mut group = c.benchmark_group("spectral_knn");
    group.sample_size(10);
    for n in [1000usize, 10000] {
        let points = blobs(n);
        let params = SpectralParams {
            clusters: Clusters::Fixed(3),
            bandwidth: Some(0.5),
            affinity: Affinity::Knn { neighbours: 15 },
            ..SpectralParams::default()
        };
        group.bench_with_input(BenchmarkId::from_parameter(n), &points, |b, p| {
            b.iter(|| params.fit(black_box(p), 2).expect("fits"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
