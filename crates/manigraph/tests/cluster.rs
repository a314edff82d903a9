//! Spectral clustering against scikit-learn's `SpectralClustering` on non-convex fixtures
//! (made by scripts/make_cluster_fixtures.py), and on degenerate input.

use manigraph::cluster::{ClusterError, Clusters, SpectralParams};
use manigraph::score::adjusted_rand_index;
use std::path::Path;

#[derive(serde::Deserialize)]
struct Fixture {
    name: String,
    dim: usize,
    points: Vec<Vec<f64>>,
    gamma: f64,
    n_clusters: usize,
    sklearn_labels: Vec<usize>,
}

fn fixture(name: &str) -> Fixture {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/clustering")
        .join(format!("{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("fixture")).expect("valid fixture")
}

fn check(name: &str) {
    let f = fixture(name);
    let points: Vec<f64> = f.points.iter().flatten().copied().collect();
    let params = SpectralParams {
        clusters: Clusters::Fixed(f.n_clusters),
        bandwidth: Some((1.0 / (2.0 * f.gamma)).sqrt()),
        ..SpectralParams::default()
    };
    let fit = params.fit(&points, f.dim).expect("fits");
    let ari = adjusted_rand_index(fit.labels(), &f.sklearn_labels);
    assert_eq!(ari, 1.0, "{}: ARI {ari} against scikit-learn", f.name);
}

#[test]
fn two_moons_match_scikit_learn() {
    check("two_moons");
}

#[test]
fn concentric_circles_match_scikit_learn() {
    check("circles");
}

#[test]
fn anisotropic_blobs_match_scikit_learn() {
    check("anisotropic_blobs");
}

/// Well-separated compact clusters, like the goal poses of repeated demonstrations: the
/// default bandwidth and the eigengap find their number. (On the anisotropic-blob fixture the
/// eigengap says 4, not 3: structure inside one blob makes a fourth small eigenvalue; for
/// elongated clusters such as moons and rings the small eigenvalues rise slowly and the gap
/// says little. Give the number of clusters there. With many more points per cluster — 60
/// here — the default width, set by the round(ln n)-th neighbour, fragments each cluster and
/// the eigengap over-counts.)
#[test]
fn the_eigengap_finds_the_number_of_well_separated_clusters() {
    use rand::{SeedableRng, rngs::StdRng};
    use rand_distr::{Distribution, Normal};
    let mut rng = StdRng::seed_from_u64(4);
    let spread = Normal::new(0.0, 0.01).expect("valid");
    for (k, reps) in [(2usize, 15), (3, 15), (5, 15), (8, 15)] {
        let centres: Vec<[f64; 3]> = (0..k)
            .map(|c| [0.1 * c as f64, 0.05 * (c % 3) as f64, 0.02 * (c % 2) as f64])
            .collect();
        let mut points = Vec::new();
        let mut truth = Vec::new();
        for _ in 0..reps {
            for (c, centre) in centres.iter().enumerate() {
                points.extend(centre.iter().map(|x| x + spread.sample(&mut rng)));
                truth.push(c);
            }
        }
        let fit = SpectralParams::default().fit(&points, 3).expect("fits");
        assert_eq!(fit.n_clusters(), k);
        assert_eq!(adjusted_rand_index(fit.labels(), &truth), 1.0);
    }
}

#[test]
fn same_seed_same_labels() {
    let f = fixture("anisotropic_blobs");
    let points: Vec<f64> = f.points.iter().flatten().copied().collect();
    let params = SpectralParams {
        clusters: Clusters::Fixed(3),
        seed: 9,
        ..SpectralParams::default()
    };
    assert_eq!(
        params.fit(&points, 2).expect("fits"),
        params.fit(&points, 2).expect("fits")
    );
}

#[test]
fn degenerate_input_has_a_documented_result_or_a_clear_error() {
    let one = SpectralParams::default()
        .fit(&[1.0, 2.0], 2)
        .expect("one point");
    assert_eq!((one.n_clusters(), one.labels()), (1, &[0][..]));
    let same = SpectralParams::default()
        .fit(&[0.5; 12], 3)
        .expect("identical points");
    assert_eq!(same.n_clusters(), 1);
    let asked = SpectralParams {
        clusters: Clusters::Fixed(2),
        ..SpectralParams::default()
    };
    assert!(
        asked.fit(&[0.5; 12], 3).is_err(),
        "two clusters of identical points"
    );
    let too_many = SpectralParams {
        clusters: Clusters::Fixed(5),
        ..SpectralParams::default()
    };
    assert_eq!(
        too_many.fit(&[0.0, 1.0, 2.0], 1),
        Err(ClusterError::TooManyClusters {
            asked: 5,
            points: 3
        })
    );
    assert_eq!(
        SpectralParams::default().fit(&[], 2),
        Err(ClusterError::Empty)
    );
    assert_eq!(
        SpectralParams::default().fit(&[0.0, f64::NAN], 1),
        Err(ClusterError::NonFinite(1))
    );
    assert!(matches!(
        SpectralParams::default().fit(&[0.0, 1.0, 2.0], 2),
        Err(ClusterError::Ragged { .. })
    ));
}

/// With every other point as a neighbour the sparse affinity is the dense one: LOBPCG must
/// give the dense decomposition's eigenvalues and the same partition.
#[test]
fn knn_with_every_neighbour_equals_the_dense_path() {
    use manigraph::cluster::Affinity;
    for name in ["two_moons", "circles", "anisotropic_blobs"] {
        let f = fixture(name);
        let points: Vec<f64> = f.points.iter().flatten().copied().collect();
        let n = f.points.len();
        let base = SpectralParams {
            clusters: Clusters::Fixed(f.n_clusters),
            bandwidth: Some((1.0 / (2.0 * f.gamma)).sqrt()),
            affinity: Affinity::Dense,
            ..SpectralParams::default()
        };
        let sparse = SpectralParams {
            affinity: Affinity::Knn { neighbours: n - 1 },
            ..base.clone()
        };
        let (d, s) = (
            base.fit(&points, f.dim).expect("dense"),
            sparse.fit(&points, f.dim).expect("sparse"),
        );
        for (a, b) in d.eigenvalues().iter().zip(s.eigenvalues()) {
            assert!((a - b).abs() < 1e-6, "{name}: eigenvalue {a} vs {b}");
        }
        assert_eq!(adjusted_rand_index(d.labels(), s.labels()), 1.0, "{name}");
    }
}

/// The sparse path on its own graph: 15 neighbours per point.
#[test]
fn knn_affinity_recovers_the_fixtures_partitions() {
    use manigraph::cluster::Affinity;
    for name in ["two_moons", "circles", "anisotropic_blobs"] {
        let f = fixture(name);
        let points: Vec<f64> = f.points.iter().flatten().copied().collect();
        let params = SpectralParams {
            clusters: Clusters::Fixed(f.n_clusters),
            bandwidth: Some((1.0 / (2.0 * f.gamma)).sqrt()),
            affinity: Affinity::Knn { neighbours: 15 },
            ..SpectralParams::default()
        };
        let fit = params.fit(&points, f.dim).expect("fits");
        let ari = adjusted_rand_index(fit.labels(), &f.sklearn_labels);
        eprintln!("{name}: ARI {ari} (15 neighbours) against scikit-learn's dense partition");
        assert!(ari > 0.95, "{name}: ARI {ari}");
    }
}

/// LOBPCG on the dense affinity gives the full decomposition's eigenvalues and
/// scikit-learn's partitions, with the number of clusters fixed and from the eigengap.
#[test]
fn lobpcg_on_the_dense_affinity_equals_the_full_decomposition() {
    use manigraph::cluster::{Affinity, Eigensolver};
    for name in ["two_moons", "circles", "anisotropic_blobs"] {
        let f = fixture(name);
        let points: Vec<f64> = f.points.iter().flatten().copied().collect();
        for clusters in [Clusters::Fixed(f.n_clusters), Clusters::Eigengap { max: 8 }] {
            let full = SpectralParams {
                clusters,
                bandwidth: Some((1.0 / (2.0 * f.gamma)).sqrt()),
                affinity: Affinity::Dense,
                eigensolver: Eigensolver::Full,
                ..SpectralParams::default()
            };
            let lobpcg = SpectralParams {
                eigensolver: Eigensolver::Lobpcg,
                ..full.clone()
            };
            let (a, b) = (
                full.fit(&points, f.dim).expect("full"),
                lobpcg.fit(&points, f.dim).expect("lobpcg"),
            );
            assert_eq!(a.eigenvalues().len(), b.eigenvalues().len(), "{name}");
            for (x, y) in a.eigenvalues().iter().zip(b.eigenvalues()) {
                assert!((x - y).abs() < 1e-9, "{name}: eigenvalue {x} vs {y}");
            }
            assert_eq!(a.n_clusters(), b.n_clusters(), "{name} {clusters:?}");
            assert_eq!(
                adjusted_rand_index(a.labels(), b.labels()),
                1.0,
                "{name} {clusters:?}"
            );
            if let Clusters::Fixed(_) = clusters {
                let ari = adjusted_rand_index(b.labels(), &f.sklearn_labels);
                assert_eq!(ari, 1.0, "{name}: ARI {ari} against scikit-learn");
            }
        }
    }
}

/// With more clusters asked than the affinity has components, k-means must split a loose
/// component, not join two tight ones: tight components sit near the origin of the
/// random-walk embedding (at 1/√vol), on the unit sphere of the row-normalised one.
#[test]
fn row_normalised_embedding_keeps_tight_components_apart() {
    use manigraph::cluster::Embedding;
    // Two tight groups of 40 (at 0 and 5, within 0.004) and two loose ones of 15 (spread
    // over 3 units), far apart at a kernel width of 0.3.
    let mut points = Vec::new();
    let mut component = Vec::new();
    for i in 0..40 {
        let wiggle = 0.001 * ((i * 7) % 5) as f64;
        points.extend([wiggle, 5.0 + wiggle]);
        component.extend([0, 1]);
    }
    for i in 0..15 {
        points.extend([10.0 + 0.2 * i as f64, 20.0 + 0.2 * i as f64]);
        component.extend([2, 3]);
    }
    let spans_components = |labels: &[usize]| {
        let k = labels.iter().max().map_or(0, |m| m + 1);
        (0..k).any(|l| {
            let mut seen = labels
                .iter()
                .zip(&component)
                .filter(|(x, _)| **x == l)
                .map(|(_, c)| *c);
            let first = seen.next();
            seen.any(|c| Some(c) != first)
        })
    };
    let params = SpectralParams {
        clusters: Clusters::Fixed(6),
        bandwidth: Some(0.3),
        embedding: Embedding::RowNormalised,
        ..SpectralParams::default()
    };
    let fit = params.fit(&points, 1).expect("fits");
    assert!(!spans_components(fit.labels()), "{:?}", fit.labels());
    let random_walk = SpectralParams {
        embedding: Embedding::RandomWalk,
        ..params
    };
    // The failure the row normalisation is for: the random-walk embedding joins the two
    // tight groups (at this seed; it shows that the case is a real one).
    let fit = random_walk.fit(&points, 1).expect("fits");
    assert!(spans_components(fit.labels()), "{:?}", fit.labels());
}
