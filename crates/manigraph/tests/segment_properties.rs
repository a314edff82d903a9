//! Properties of the detector: invariance to the data's scale, pruning that does not change
//! the answer, known changepoints found, online read-out with a bounded lag.

use manigraph::segment::defaults::SegmentSettings;
use manigraph::segment::{BocpdParams, ModelSpec, Prior, Pruning, Trend, map_segmentation};
use manigraph::signals::Series;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

/// `n × d` unit-variance noise with a mean shift of `shift` on the first half of the
/// channels at every multiple of `every` (alternating up and down).
fn shifted_noise(n: usize, d: usize, every: usize, shift: f64, seed: u64) -> Vec<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 1.0).expect("valid");
    let mut out = Vec::with_capacity(n * d);
    for t in 0..n {
        let level = if (t / every) % 2 == 1 { shift } else { 0.0 };
        for j in 0..d {
            out.push(noise.sample(&mut rng) + if j < d / 2 { level } else { 0.0 });
        }
    }
    out
}

fn expected(n: usize, every: usize) -> Vec<usize> {
    (1..).map(|k| k * every).take_while(|&t| t < n).collect()
}

/// Same number of changepoints, each within `tolerance` of the truth.
fn assert_close(found: &[usize], truth: &[usize], tolerance: usize) {
    assert_eq!(found.len(), truth.len(), "{found:?} vs {truth:?}");
    for (f, t) in found.iter().zip(truth) {
        assert!(f.abs_diff(*t) <= tolerance, "{found:?} vs {truth:?}");
    }
}

#[test]
fn scaling_data_and_prior_together_keeps_the_changepoints() {
    let d = 3;
    let data = shifted_noise(300, d, 60, 2.0, 11);
    let prior = Prior::isotropic(d, 1.0, 0.5, d as f64 + 1.0).expect("prior");
    for spec in [
        ModelSpec::full(prior.clone()),
        ModelSpec::diagonal(prior.clone()),
        ModelSpec::full(prior.clone()).with_trend(Trend::Linear {
            time_scale: 50.0,
            slope_kappa: 0.1,
        }),
    ] {
        let base =
            map_segmentation(&BocpdParams::new(60.0, spec.clone()), &data, d).expect("segments");
        assert!(!base.is_empty());
        for c in [1e-3, 7.5, 1e4] {
            let scaled: Vec<f64> = data.iter().map(|x| x * c).collect();
            let params = BocpdParams::new(60.0, spec.scaled(c).expect("scaled"));
            assert_eq!(
                map_segmentation(&params, &scaled, d).expect("segments"),
                base,
                "c = {c}"
            );
        }
    }
}

#[test]
fn pruned_and_exact_agree_on_known_changepoints_at_d32() {
    let (n, d, every) = (600, 32, 150);
    let data = shifted_noise(n, d, every, 1.0, 3);
    let prior = Prior::isotropic(d, 1.0, 0.1, 3.0 * d as f64).expect("prior");
    let exact = BocpdParams::new(150.0, ModelSpec::full(prior));
    let pruned = exact.clone().pruned(Pruning {
        max_hypotheses: 50,
        ..Pruning::default()
    });
    let a = map_segmentation(&exact, &data, d).expect("exact");
    let b = map_segmentation(&pruned, &data, d).expect("pruned");
    assert_eq!(a, b);
    assert_close(&a, &expected(n, every), 2);
    // The pruned detector really did prune.
    let mut detector = pruned.build().expect("build");
    for row in data.chunks(d) {
        detector.observe(row).expect("step");
    }
    assert!(
        detector.hypotheses() <= 51,
        "{} hypotheses",
        detector.hypotheses()
    );
    assert!(detector.max_pruned_mass() > 0.0 && detector.max_pruned_mass() < 1e-10);
}

#[test]
fn default_settings_find_shifts_in_32_channels() {
    let (n, d) = (1000, 32);
    let values = shifted_noise(n, d, 200, 3.0, 5);
    let series = Series {
        channels: (0..d).map(|j| format!("c{j}")).collect(),
        values,
        times: None,
    }
    .standardized();
    let settings = SegmentSettings::default_for(&series);
    let cps = map_segmentation(
        &settings.params_for(&series).expect("params"),
        &series.values,
        d,
    )
    .expect("segments");
    assert_close(&cps, &expected(n, 200), 2);
}

#[test]
fn online_read_out_decides_each_change_after_the_lag() {
    let d = 2;
    let data = shifted_noise(400, d, 100, 4.0, 9);
    let prior = Prior::isotropic(d, 1.0, 0.1, d as f64 + 1.0).expect("prior");
    let mut params = BocpdParams::new(100.0, ModelSpec::full(prior));
    params.decision_lag = 7;
    let mut detector = params.build().expect("build");
    let mut decided_at = Vec::new();
    for (t, row) in data.chunks(d).enumerate() {
        let before = detector.online_changepoints().len();
        detector.observe(row).expect("step");
        if detector.online_changepoints().len() > before {
            decided_at.push((t, *detector.online_changepoints().last().expect("one")));
        }
    }
    let found: Vec<usize> = decided_at.iter().map(|&(_, s)| s).collect();
    assert_eq!(found.len(), 3, "{decided_at:?}");
    for (&(t, s), truth) in decided_at.iter().zip([100, 200, 300]) {
        assert_eq!(t, s + 7, "decided exactly the lag after the change");
        assert!(s.abs_diff(truth) <= 2, "{s} vs {truth}");
    }
}

#[test]
fn bad_settings_and_samples_are_errors() {
    let prior = Prior::isotropic(2, 1.0, 1.0, 3.0).expect("prior");
    assert!(
        BocpdParams::new(0.5, ModelSpec::full(prior.clone()))
            .build()
            .is_err()
    );
    let mut detector = BocpdParams::new(10.0, ModelSpec::full(prior))
        .build()
        .expect("build");
    assert!(detector.step(&[1.0]).is_err());
    assert!(detector.step(&[1.0, f64::INFINITY]).is_err());
    assert!(detector.step(&[1.0, f64::NAN]).is_ok());
    assert!(
        Prior::new(vec![0.0, 0.0], 1.0, 3.0, vec![1.0, 2.0, 2.0, 1.0]).is_err(),
        "not positive definite"
    );
    assert!(
        Prior::new(vec![0.0], 1.0, -0.5, vec![1.0]).is_err(),
        "dof too small"
    );
}

/// Many precise channels, one of which changes level by 5 noise standard deviations: a new
/// segment falls far behind while it learns every channel's mean, then catches up. Pruning
/// by ratio alone drops it; a minimum age keeps it long enough, and the answer is the exact
/// one.
#[test]
fn a_minimum_age_keeps_the_changepoint_a_ratio_alone_prunes() {
    let (n, d, at) = (400, 20, 200);
    let mut rng = StdRng::seed_from_u64(5);
    let noise = Normal::new(0.0, 0.01).expect("valid");
    let data: Vec<f64> = (0..n)
        .flat_map(|t| {
            let shift = if t >= at { 0.05 } else { 0.0 };
            let mut row: Vec<f64> = (0..d)
                .map(|j| j as f64 / d as f64 - 0.5 + noise.sample(&mut rng))
                .collect();
            row[0] += shift;
            row
        })
        .collect();
    let prior = Prior::with_variances(vec![0.0; d], &vec![1e-4; d], 1e-4, 3.0 * d as f64 - 1.0)
        .expect("prior");
    let exact = BocpdParams::new(200.0, ModelSpec::full(prior));
    let ratio_only = exact.clone().pruned(Pruning::default());
    let with_age = exact.clone().pruned(Pruning {
        min_age: 50,
        ..Pruning::default()
    });
    let truth = map_segmentation(&exact, &data, d).expect("exact");
    assert_eq!(truth, vec![at]);
    assert_eq!(map_segmentation(&with_age, &data, d).expect("aged"), truth);
    assert!(
        map_segmentation(&ratio_only, &data, d)
            .expect("ratio")
            .is_empty()
    );
}
