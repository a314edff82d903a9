//! The detector against a deliberately naive O(T²) reference that recomputes every
//! hypothesis's posterior from its raw samples with dense matrix inverses and determinants.

use manigraph::segment::{BocpdParams, Covariance, ModelSpec, Prior, Trend};
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng, rngs::StdRng};

fn ln_gamma(x: f64) -> f64 {
    libm::lgamma(x)
}

/// Log density of a multivariate Student-t with `dof`, `loc`, `scale`, computed naively.
fn student_t(x: &DVector<f64>, dof: f64, loc: &DVector<f64>, scale: &DMatrix<f64>) -> f64 {
    let d = x.len() as f64;
    let inv = scale.clone().try_inverse().expect("invertible");
    let e = x - loc;
    let q = (e.transpose() * inv * &e)[(0, 0)];
    ln_gamma((dof + d) / 2.0)
        - ln_gamma(dof / 2.0)
        - d / 2.0 * (dof * std::f64::consts::PI).ln()
        - 0.5 * scale.determinant().ln()
        - (dof + d) / 2.0 * (q / dof).ln_1p()
}

/// Log predictive of `x` after the run `samples` (each with its age) under `spec`.
fn naive_predictive(spec: &ModelSpec, run: &[(usize, Vec<f64>)], age: usize, x: &[f64]) -> f64 {
    let prior = &spec.prior;
    let d = prior.dim();
    let (p, scale_t, slope_kappa) = match spec.trend {
        Trend::Constant => (1, 1.0, 1.0),
        Trend::Linear {
            time_scale,
            slope_kappa,
        } => (2, time_scale, slope_kappa),
    };
    let feat = |a: usize| {
        let mut v = vec![1.0];
        if p == 2 {
            v.push(a as f64 / scale_t);
        }
        DVector::from_vec(v)
    };
    let mut v0_inv = DMatrix::zeros(p, p);
    v0_inv[(0, 0)] = prior.kappa();
    if p == 2 {
        v0_inv[(1, 1)] = slope_kappa;
    }
    let mut m0 = DMatrix::zeros(p, d);
    for j in 0..d {
        m0[(0, j)] = prior.mean()[j];
    }
    let psi0 = match spec.covariance {
        Covariance::Full => DMatrix::from_row_slice(d, d, prior.scale()),
        Covariance::Diagonal => {
            DMatrix::from_diagonal(&DVector::from_fn(d, |i, _| prior.scale()[i * d + i]))
        }
    };
    let n = run.len();
    let phi = DMatrix::from_fn(n, p, |i, k| feat(run[i].0)[k]);
    let xs = DMatrix::from_fn(n, d, |i, j| run[i].1[j]);
    let vn_inv = &v0_inv + phi.transpose() * &phi;
    let vn = vn_inv.clone().try_inverse().expect("invertible");
    let mn = &vn * (&v0_inv * &m0 + phi.transpose() * &xs);
    let psin = &psi0 + xs.transpose() * &xs + m0.transpose() * &v0_inv * &m0
        - mn.transpose() * &vn_inv * &mn;
    let nu = prior.dof() + n as f64;
    let f = feat(age);
    let loc = mn.transpose() * &f;
    let s = 1.0 + (f.transpose() * &vn * &f)[(0, 0)];
    let xv = DVector::from_column_slice(x);
    match spec.covariance {
        Covariance::Full => {
            let a = nu - d as f64 + 1.0;
            student_t(&xv, a, &loc, &(psin * (s / a)))
        }
        Covariance::Diagonal => {
            let a = prior.dof() - d as f64 + 1.0 + n as f64;
            (0..d)
                .map(|j| {
                    student_t(
                        &DVector::from_element(1, x[j]),
                        a,
                        &DVector::from_element(1, loc[j]),
                        &DMatrix::from_element(1, 1, psin[(j, j)] * s / a),
                    )
                })
                .sum()
        }
    }
}

/// Dense log posteriors over (start) for each t, for a mixture of models.
// Indexed loops on purpose: the reference should read like the equations.
#[allow(clippy::needless_range_loop)]
fn naive_posteriors(models: &[(ModelSpec, f64)], lambda: f64, data: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let h = 1.0 / lambda;
    let total: f64 = models.iter().map(|m| m.1).sum();
    let mut out = Vec::new();
    // log joint per (model, start), normalised each step.
    let mut prev: Vec<Vec<f64>> = vec![Vec::new(); models.len()];
    for t in 0..data.len() {
        let missing = data[t].iter().any(|v| v.is_nan());
        let mut cur: Vec<Vec<f64>> = Vec::new();
        for (m, (spec, w)) in models.iter().enumerate() {
            let mut row = Vec::new();
            for s in 0..=t {
                let run: Vec<(usize, Vec<f64>)> = (s..t)
                    .filter(|&i| !data[i].iter().any(|v| v.is_nan()))
                    .map(|i| (i - s, data[i].clone()))
                    .collect();
                let lp = if missing {
                    0.0
                } else {
                    naive_predictive(spec, &run, t - s, &data[t])
                };
                let v = if s == t {
                    let lh = if t == 0 { 0.0 } else { h.ln() };
                    lh + (w / total).ln() + lp
                } else {
                    prev[m][s] + (1.0 - h).ln() + lp
                };
                row.push(v);
            }
            cur.push(row);
        }
        let max = cur
            .iter()
            .flatten()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let norm = max
            + cur
                .iter()
                .flatten()
                .map(|v| (v - max).exp())
                .sum::<f64>()
                .ln();
        for row in &mut cur {
            row.iter_mut().for_each(|v| *v -= norm);
        }
        // Marginal over models, by run length r = t − s.
        let marginal: Vec<f64> = (0..=t)
            .map(|r| {
                let s = t - r;
                let vals: Vec<f64> = cur.iter().map(|row| row[s]).collect();
                let mx = vals.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b));
                mx + vals.iter().map(|v| (v - mx).exp()).sum::<f64>().ln()
            })
            .collect();
        out.push(marginal);
        prev = cur;
    }
    out
}

fn synthetic(d: usize, n: usize, seed: u64, nan_at: Option<usize>) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|t| {
            if Some(t) == nan_at {
                let mut row = vec![0.5; d];
                row[0] = f64::NAN;
                return row;
            }
            let shift = if t >= n / 2 { 2.0 } else { 0.0 };
            (0..d)
                .map(|j| shift * (j as f64 + 1.0) + 0.02 * t as f64 + rng.random_range(-1.0..1.0))
                .collect()
        })
        .collect()
}

fn prior(d: usize) -> Prior {
    let mut scale = vec![0.0; d * d];
    for i in 0..d {
        for j in 0..d {
            scale[i * d + j] = if i == j { 1.5 } else { 0.3 };
        }
    }
    Prior::new(
        (0..d).map(|j| 0.1 * j as f64).collect(),
        0.5,
        d as f64 + 1.5,
        scale,
    )
    .expect("valid prior")
}

fn check(models: Vec<(ModelSpec, f64)>, d: usize, nan_at: Option<usize>) {
    let data = synthetic(d, 36, 7 + d as u64, nan_at);
    let lambda = 12.0;
    let expected = naive_posteriors(&models, lambda, &data);
    let params = BocpdParams {
        expected_run: lambda,
        models,
        pruning: None,
        decision_lag: 5,
    };
    let mut detector = params.build().expect("valid settings");
    for (t, x) in data.iter().enumerate() {
        let post = detector.step(x).expect("step");
        let dense = post.to_dense();
        let total: f64 = dense.iter().map(|l| l.exp()).sum();
        assert!(
            (total - 1.0).abs() < 1e-12,
            "t = {t}: posterior sums to {total}"
        );
        for (r, (&got, &want)) in dense.iter().zip(&expected[t]).enumerate() {
            if want > -50.0 {
                let rel = (got - want).abs() / want.abs().max(1.0);
                assert!(rel < 1e-9, "t = {t}, r = {r}: {got} vs naive {want}");
            }
        }
    }
}

#[test]
fn full_constant_model_matches_naive_reference() {
    for d in [1, 2, 4, 9] {
        check(vec![(ModelSpec::full(prior(d)), 1.0)], d, None);
    }
}

#[test]
fn diagonal_constant_model_matches_naive_reference() {
    for d in [1, 3] {
        check(vec![(ModelSpec::diagonal(prior(d)), 1.0)], d, None);
    }
}

#[test]
fn trend_models_match_naive_reference() {
    let trend = Trend::Linear {
        time_scale: 10.0,
        slope_kappa: 2.0,
    };
    for d in [1, 3] {
        check(
            vec![(ModelSpec::full(prior(d)).with_trend(trend), 1.0)],
            d,
            None,
        );
        check(
            vec![(ModelSpec::diagonal(prior(d)).with_trend(trend), 1.0)],
            d,
            None,
        );
    }
}

#[test]
fn mixture_of_models_matches_naive_reference() {
    let trend = Trend::Linear {
        time_scale: 10.0,
        slope_kappa: 2.0,
    };
    let d = 2;
    check(
        vec![
            (ModelSpec::full(prior(d)), 0.7),
            (ModelSpec::full(prior(d)).with_trend(trend), 0.3),
        ],
        d,
        None,
    );
}

#[test]
fn missing_sample_ages_hypotheses_without_evidence() {
    check(vec![(ModelSpec::full(prior(3)), 1.0)], 3, Some(11));
    check(
        vec![(
            ModelSpec::diagonal(prior(2)).with_trend(Trend::Linear {
                time_scale: 5.0,
                slope_kappa: 1.0,
            }),
            1.0,
        )],
        2,
        Some(20),
    );
}
