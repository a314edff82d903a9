//! One spectral clustering of `n` points on the sparse path (15 nearest neighbours,
//! LOBPCG), timed: three Gaussian blobs (σ = 0.5) in `dim` dimensions, k = 3, kernel width
//! 0.5·√(dim/2). Too slow at 10⁵ points for criterion's repeated samples.
//!
//! `cargo run --release -p manigraph-bench --example spectral_large -- 100000 [DIM]`

use manigraph::cluster::{Affinity, Clusters, SpectralParams};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let parse = |a: Option<String>, default: usize| {
        a.map_or(Ok(default), |s| s.parse::<usize>())
            .unwrap_or_else(|e| {
                eprintln!("usage: spectral_large [N] [DIM] (positive integers): {e}");
                std::process::exit(2)
            })
    };
    let n = parse(args.next(), 100_000);
    let dim = parse(args.next(), 2).max(1);
    let mut rng = StdRng::seed_from_u64(170);
    let noise = Normal::new(0.0, 0.5).expect("valid");
    // Blob c is centred 4 along axis c - 1 (blob 0 at the origin).
    let points: Vec<f64> = (0..n)
        .flat_map(|i| {
            let c = i % 3;
            let centre = move |k: usize| {
                if c > 0 && k == (c - 1) % dim {
                    4.0
                } else {
                    0.0
                }
            };
            (0..dim)
                .map(|k| centre(k) + noise.sample(&mut rng))
                .collect::<Vec<_>>()
        })
        .collect();
    let params = SpectralParams {
        clusters: Clusters::Fixed(3),
        bandwidth: Some(0.5 * (dim as f64 / 2.0).sqrt()),
        affinity: Affinity::Knn { neighbours: 15 },
        ..SpectralParams::default()
    };
    let start = Instant::now();
    let fit = match params.fit(&points, dim) {
        Ok(fit) => fit,
        Err(e) => {
            eprintln!("spectral_large: {e}");
            std::process::exit(1)
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let mut per_cluster = vec![[0usize; 3]; fit.n_clusters()];
    for (i, &l) in fit.labels().iter().enumerate() {
        per_cluster[l][i % 3] += 1;
    }
    println!(
        "n = {n}, dim = {dim}: {seconds:.2} s; Laplacian eigenvalues {:?}; clusters × blobs {per_cluster:?}",
        fit.eigenvalues()
    );
}
