//! The one best changepoint inside a stretch of samples: where splitting it into two
//! segments explains the samples best under the detector's segment models.

use super::SegmentError;
use super::bocpd::{BocpdParams, Pruning};

/// `ln p(rows[..t] as one segment)` for t = 1..=n under `params`' models (a mixture, with
/// their weights) and prior, with no changepoint allowed (entry t − 1 for the first t
/// rows). `rows` yields the rows in the order to take them.
fn one_segment_evidence<'a, I>(params: &BocpdParams, rows: I) -> Result<Vec<f64>, SegmentError>
where
    I: Iterator<Item = &'a [f64]> + Clone,
{
    // The detector checks the models and their weights (each > 0).
    params.build()?;
    let total: f64 = params.models.iter().map(|(_, w)| w).sum();
    let mut per_model: Vec<Vec<f64>> = Vec::with_capacity(params.models.len());
    for (model, weight) in &params.models {
        // One model at a time, so its "no change since the start" hypothesis is never
        // pruned in favour of another model's. A changepoint prior of e^-700 per sample:
        // every other hypothesis weighs nothing, and the ratio pruning drops it as soon as
        // it is made.
        let single = BocpdParams {
            expected_run: f64::exp(700.0),
            models: vec![(model.clone(), 1.0)],
            pruning: Some(Pruning {
                log_ratio: 30.0,
                max_hypotheses: 3,
                min_age: 1,
            }),
            decision_lag: params.decision_lag,
        };
        let mut detector = single.build()?;
        let log_weight = (weight / total).ln();
        let mut evidence = Vec::new();
        for row in rows.clone() {
            detector.observe(row)?;
            evidence.push(log_weight + detector.log_evidence());
        }
        per_model.push(evidence);
    }
    let n = per_model.first().map_or(0, Vec::len);
    Ok((0..n)
        .map(|t| {
            let top = per_model
                .iter()
                .map(|e| e[t])
                .fold(f64::NEG_INFINITY, f64::max);
            top + per_model
                .iter()
                .map(|e| (e[t] - top).exp())
                .sum::<f64>()
                .ln()
        })
        .collect())
}

/// The changepoint `c` in `shortest..=n − shortest` (an index into the `n` rows of `data`,
/// `dim` values each) that makes `data[..c]` and `data[c..]` most probable as two segments
/// under `params`' segment models (each segment's evidence with its parameters integrated
/// out, as the detector scores one; several models weigh in as a mixture with their
/// weights, each integrated on its own), if the two are more probable than one segment by more
/// than the prior odds against a changepoint, `ln(expected_run − 1)` nats. `None` when
/// one segment explains the rows better, when the best split is one of `shortest` rows from
/// either end (a transient there, which a shorter piece would fit better still), or when
/// the rows are too few for two of `shortest` rows.
///
/// ```
/// use manigraph::segment::{BocpdParams, ModelSpec, Prior, best_split};
/// let wiggle = |i: usize| 0.05 * ((i * 7919 % 13) as f64 - 6.0) / 6.0;
/// // A level shift at row 60 of 100.
/// let data: Vec<f64> = (0..100).map(|i| if i < 60 { 0.0 } else { 1.0 } + wiggle(i)).collect();
/// let prior = Prior::isotropic(1, 1.0, 0.1, 2.0)?;
/// let params = BocpdParams::new(100.0, ModelSpec::full(prior));
/// assert_eq!(best_split(&params, &data, 1, 5)?, Some(60));
/// assert_eq!(best_split(&params, &data[..9], 1, 5)?, None);
/// // No shift: one segment.
/// let flat: Vec<f64> = (0..100).map(wiggle).collect();
/// assert_eq!(best_split(&params, &flat, 1, 5)?, None);
/// # Ok::<(), manigraph::segment::SegmentError>(())
/// ```
pub fn best_split(
    params: &BocpdParams,
    data: &[f64],
    dim: usize,
    shortest: usize,
) -> Result<Option<usize>, SegmentError> {
    if dim == 0 || data.len() % dim != 0 {
        return Err(SegmentError::Data(format!(
            "{} values do not make rows of {dim}",
            data.len()
        )));
    }
    let n = data.len() / dim;
    let shortest = shortest.max(1);
    if n < 2 * shortest {
        return Ok(None);
    }
    let forward = one_segment_evidence(params, data.chunks_exact(dim))?;
    // Time reversed: a constant mean stays one, a trend turns its sign.
    let backward = one_segment_evidence(params, data.chunks_exact(dim).rev())?;
    // Split at c: rows[..c] forward (entry c − 1), rows[c..] backward (n − c rows, entry
    // n − c − 1).
    let best = (shortest..=n - shortest)
        .map(|c| (c, forward[c - 1] + backward[n - c - 1]))
        .filter(|(_, score)| score.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
    let odds = (params.expected_run - 1.0).max(1.0).ln();
    // At either end of the range the evidence would cut off a still shorter piece: a
    // transient at that end, not a boundary between two segments.
    let inside = |c: usize| n == 2 * shortest || (c > shortest && c < n - shortest);
    Ok(best
        .filter(|&(c, two)| two - forward[n - 1] > odds && inside(c))
        .map(|(c, _)| c))
}
