//! BOCPD speed: manigraph's exact recursion against the `changepoint` crate's exact `Bocpd`
//! with an equivalent Normal-Inverse-Wishart prior, on the same data in the same process;
//! then manigraph with its default pruning.
//!
//! `cargo bench -p manigraph-bench --bench bocpd`, then `python3 scripts/bench_summary.py`
//! for ns per hypothesis·step, samples/s and the ratios.

use changepoint::rv::nalgebra as na;
use changepoint::{Bocpd as TheirBocpd, BocpdLike, utils::map_changepoints};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use manigraph::segment::{BocpdParams, ModelSpec, Prior, Pruning, map_segmentation};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use std::hint::black_box;

const T: usize = 1000;
const LAMBDA: f64 = 250.0;

/// `T × d` unit noise whose mean moves by 2 in every channel each 250 samples.
fn data(d: usize) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(42);
    let noise = Normal::new(0.0, 1.0).expect("valid");
    (0..T * d)
        .map(|k| {
            let t = k / d;
            noise.sample(&mut rng) + if (t / 250) % 2 == 1 { 2.0 } else { 0.0 }
        })
        .collect()
}

/// The shared prior: μ₀ = 0, κ₀ = 1, ν₀ = 3d + 2 (an integer, as `rv` requires) and
/// Ψ₀ = (ν₀ − d − 1)·I, so that the prior mean of Σ is the true noise covariance I.
fn dof(d: usize) -> usize {
    3 * d + 2
}

fn ours(d: usize) -> BocpdParams {
    let mut scale = vec![0.0; d * d];
    (0..d).for_each(|i| scale[i * d + i] = (dof(d) - d - 1) as f64);
    let prior = Prior::new(vec![0.0; d], 1.0, dof(d) as f64, scale).expect("valid prior");
    BocpdParams::new(LAMBDA, ModelSpec::full(prior))
}

fn theirs(d: usize, values: &[f64]) -> Vec<usize> {
    let prior = changepoint::rv::dist::NormalInvWishart::new(
        na::DVector::zeros(d),
        1.0,
        dof(d),
        na::DMatrix::identity(d, d) * (dof(d) - d - 1) as f64,
    )
    .expect("valid prior");
    let mut cpd = TheirBocpd::new(LAMBDA, prior);
    let rows: Vec<na::DVector<f64>> = values
        .chunks(d)
        .map(na::DVector::from_column_slice)
        .collect();
    let history: Vec<Vec<f64>> = rows.iter().map(|x| cpd.step(x).to_vec()).collect();
    // That crate reports the index before each change; ours the first index after.
    map_changepoints(&history)
        .into_iter()
        .filter(|&c| c > 0)
        .map(|c| c + 1)
        .collect()
}

fn bench(c: &mut Criterion) {
    let hypothesis_steps = (T * (T + 1) / 2) as u64;
    let mut group = c.benchmark_group("bocpd_exact");
    group.sample_size(10);
    group.throughput(Throughput::Elements(hypothesis_steps));
    for d in [1, 8, 32] {
        let values = data(d);
        let params = ours(d);
        let a = map_segmentation(&params, &values, d).expect("segments");
        let b = theirs(d, &values);
        eprintln!("d = {d}: manigraph {a:?}, changepoint crate {b:?}");
        group.bench_with_input(BenchmarkId::new("manigraph", d), &values, |bench, v| {
            bench.iter(|| map_segmentation(&params, black_box(v), d).expect("segments"))
        });
        group.bench_with_input(
            BenchmarkId::new("changepoint_crate", d),
            &values,
            |bench, v| bench.iter(|| theirs(d, black_box(v))),
        );
    }
    group.finish();

    let mut group = c.benchmark_group("bocpd_pruned");
    group.throughput(Throughput::Elements(T as u64));
    for d in [1, 8, 32] {
        let values = data(d);
        let params = ours(d).pruned(Pruning::default());
        let exact = map_segmentation(&ours(d), &values, d).expect("segments");
        let pruned = map_segmentation(&params, &values, d).expect("segments");
        assert_eq!(exact, pruned, "d = {d}: pruning changed the changepoints");
        group.bench_with_input(BenchmarkId::new("manigraph", d), &values, |bench, v| {
            bench.iter(|| map_segmentation(&params, black_box(v), d).expect("segments"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
