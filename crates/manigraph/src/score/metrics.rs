//! The TCPD F1 and covering metrics.

use std::collections::BTreeSet;

/// Margin (samples) within which a predicted changepoint matches an annotated one.
pub const MARGIN: usize = 5;

/// Greedy nearest matching within `margin`, each annotated point used at most once:
/// the number of true positives of `prediction` against `truth`.
fn true_positives(truth: &BTreeSet<usize>, prediction: &BTreeSet<usize>, margin: usize) -> usize {
    let mut used = BTreeSet::new();
    let mut count = 0;
    for &t in truth {
        // The closest unused prediction within the margin.
        let best = prediction
            .range(t.saturating_sub(margin)..=t + margin)
            .filter(|x| !used.contains(*x))
            .min_by_key(|&&x| (x.abs_diff(t), x));
        if let Some(&x) = best {
            used.insert(x);
            count += 1;
        }
    }
    count
}

/// Keeps the points that count (1 ≤ i ≤ n − 2) and adds 0.
fn with_start(points: &[usize], n_obs: usize) -> BTreeSet<usize> {
    let mut set: BTreeSet<usize> = points
        .iter()
        .copied()
        .filter(|&i| i >= 1 && i + 2 <= n_obs)
        .collect();
    set.insert(0);
    set
}

/// The TCPD F1 score (α = 0.5, margin 5): precision against the union of annotators,
/// recall averaged over annotators.
///
/// ```
/// use manigraph::score::f1;
/// let annotations = vec![vec![], vec![10], vec![50]];
/// assert!((f1(&annotations, &[10], 100) - 0.9090909090909091).abs() < 1e-12);
/// ```
pub fn f1(annotations: &[Vec<usize>], prediction: &[usize], n_obs: usize) -> f64 {
    let x = with_start(prediction, n_obs);
    let sets: Vec<BTreeSet<usize>> = annotations.iter().map(|a| with_start(a, n_obs)).collect();
    let union: BTreeSet<usize> = sets.iter().flatten().copied().collect();
    let precision = true_positives(&union, &x, MARGIN) as f64 / x.len() as f64;
    let recall = sets
        .iter()
        .map(|t| true_positives(t, &x, MARGIN) as f64 / t.len() as f64)
        .sum::<f64>()
        / sets.len().max(1) as f64;
    if precision + recall == 0.0 {
        return 0.0;
    }
    precision * recall / (0.5 * recall + 0.5 * precision)
}

/// Segments `[start, end)` of `0..n_obs` cut at `points`.
fn segments(points: &[usize], n_obs: usize) -> Vec<(usize, usize)> {
    let mut cuts: BTreeSet<usize> = points
        .iter()
        .copied()
        .filter(|&i| i > 0 && i < n_obs)
        .collect();
    cuts.insert(0);
    let cuts: Vec<usize> = cuts.into_iter().collect();
    cuts.iter()
        .enumerate()
        .map(|(k, &s)| (s, cuts.get(k + 1).copied().unwrap_or(n_obs)))
        .collect()
}

/// The TCPD covering metric, averaged over annotators.
///
/// ```
/// use manigraph::score::cover;
/// let annotations = vec![vec![10, 20], vec![10], vec![0, 5]];
/// assert!((cover(&annotations, &[10, 20], 45) - 0.7962962962962963).abs() < 1e-12);
/// ```
pub fn cover(annotations: &[Vec<usize>], prediction: &[usize], n_obs: usize) -> f64 {
    let predicted = segments(prediction, n_obs);
    let per_annotator = annotations.iter().map(|a| {
        segments(a, n_obs)
            .iter()
            .map(|&(s, e)| {
                let best = predicted
                    .iter()
                    .map(|&(ps, pe)| {
                        let inter = e.min(pe).saturating_sub(s.max(ps));
                        let union = e.max(pe) - s.min(ps);
                        inter as f64 / union as f64
                    })
                    .fold(0.0, f64::max);
                (e - s) as f64 * best
            })
            .sum::<f64>()
            / n_obs as f64
    });
    per_annotator.sum::<f64>() / annotations.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_prediction_scores_one() {
        let a = vec![vec![30, 60]];
        assert!((f1(&a, &[30, 60], 100) - 1.0).abs() < 1e-12);
        assert!((cover(&a, &[30, 60], 100) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn margin_is_inclusive_and_matches_once() {
        let a = vec![vec![50]];
        // 55 is within the margin; 56 is not. Two predictions near one truth match once.
        assert!(f1(&a, &[55], 100) > f1(&a, &[56], 100));
        let one = f1(&a, &[50], 100);
        let two = f1(&a, &[49, 51], 100);
        assert!(two < one);
    }

    #[test]
    fn points_outside_the_counted_range_are_ignored() {
        let a = vec![vec![40]];
        assert_eq!(f1(&a, &[40, 99], 100), f1(&a, &[40], 100));
    }
}
