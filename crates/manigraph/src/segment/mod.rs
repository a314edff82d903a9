//! Segmentation: Bayesian online changepoint detection over multivariate signals.
//!
//! [`BocpdParams`] → [`Bocpd`] (streaming, [`Bocpd::step`]) → read-outs: the online
//! changepoints ([`Bocpd::online_changepoints`], decided a fixed lag after they happen) and
//! the offline MAP segmentation ([`Bocpd::map_changepoints`], Viterbi over run lengths).
//! [`earliest_onsets`] moves changepoints back to where one group of channels alone saw the
//! change begin; [`motion_onsets`] moves them to where the motion after a rest begins
//! ([`rests`]); [`best_split`] finds the one best changepoint inside a stretch;
//! [`StreamSegmenter`] decides changepoints sample by sample on a live stream, z-scored by a
//! calibration.
//! [`defaults`] holds the documented default settings used by the command line.

mod bocpd;
pub mod defaults;
mod model;
mod onsets;
mod prior;
mod rests;
mod split;
mod stream;

pub use bocpd::{Bocpd, BocpdParams, Pruning, RunLengthPosterior, map_segmentation};
pub use onsets::earliest_onsets;
pub use prior::{Covariance, ModelSpec, Prior, Trend};
pub use rests::{RestSettings, motion_onsets, rests};
pub use split::best_split;
pub use stream::StreamSegmenter;

/// What can go wrong in segmentation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SegmentError {
    /// A setting is out of range; the message names it.
    #[error("invalid setting: {0}")]
    Setting(String),
    /// A sample has the wrong number of values.
    #[error("a sample has {got} values, the detector expects {expected}")]
    Dimension {
        /// Dimension the detector was built for.
        expected: usize,
        /// Dimension of the sample.
        got: usize,
    },
    /// The data cannot be segmented; the message names the sample.
    #[error("{0}")]
    Data(String),
}

/// `changepoints` (indices into `times`, ascending) without those that close a segment
/// shorter than `min_duration` seconds: a sharp transient — the burst of a contact, the
/// jolt of a release — is a segment of its own for the detector, but its end is the
/// transient dying out, not a new primitive. The changepoint that opened the short segment
/// (the event) stays; a last segment shorter than `min_duration` loses its changepoint.
///
/// ```
/// use manigraph::segment::drop_short_segments;
/// let times: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
/// // 3.0 s (event), 3.1 s (transient over), 6.0 s, 9.9 s (a 0.1 s tail).
/// assert_eq!(drop_short_segments(&[30, 31, 60, 99], &times, 0.3), vec![30, 60]);
/// ```
pub fn drop_short_segments(changepoints: &[usize], times: &[f64], min_duration: f64) -> Vec<usize> {
    let Some(&end) = times.last() else {
        return Vec::new();
    };
    let mut kept: Vec<usize> = Vec::with_capacity(changepoints.len());
    for &c in changepoints.iter().filter(|&&c| c < times.len()) {
        let opened = kept.last().map_or(times[0], |&k| times[k]);
        if times[c] - opened >= min_duration {
            kept.push(c);
        }
    }
    while kept.last().is_some_and(|&k| end - times[k] < min_duration) {
        kept.pop();
    }
    kept
}
