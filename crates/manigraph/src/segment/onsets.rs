//! Onsets: a changepoint of the joint detector moved back to where one group of channels,
//! segmented on its own, saw the change begin.

use super::defaults::SegmentSettings;
use super::{SegmentError, map_segmentation};
use crate::signals::Series;

/// `changepoints` of a detector over all of `series` (indices into its rows, ascending),
/// each moved back to the earliest changepoint that a detector over one of `groups` (each a
/// list of column indices) alone places at most `window` seconds before it; a changepoint
/// with none there stays. The result is ascending without repeats, and no changepoint moves
/// to or before the one before it.
///
/// Why: a new segment in every channel at once pays for learning all their means and
/// covariances afresh, so a change that begins in a few channels — the wrist force
/// building up while the arm still holds the object on the table — is only taken once it
/// is large, a fraction of a second late. A detector over those few channels pays little
/// and sees it begin. Each group's detector has `settings` (its prior from the group's own
/// channels); `series` must be standardised like the joint detector's.
///
/// ```
/// use manigraph::segment::defaults::SegmentSettings;
/// use manigraph::segment::earliest_onsets;
/// use manigraph::signals::Series;
///
/// // Force steps at 2.0 s, the pose at 2.4 s; the joint detector said 2.4 s.
/// let times: Vec<f64> = (0..400).map(|i| i as f64 / 100.0).collect();
/// let wiggle = |i: usize| 0.01 * ((i * 7919) % 13) as f64;
/// let values = times
///     .iter()
///     .enumerate()
///     .flat_map(|(i, &t)| {
///         let force = if t < 2.0 { 0.0 } else { 1.0 };
///         let pose = if t < 2.4 { 0.0 } else { 1.0 };
///         [force + wiggle(i), pose + wiggle(i + 5)]
///     })
///     .collect();
/// let series = Series { channels: vec!["fz".into(), "z".into()], values, times: Some(times) };
/// let settings = SegmentSettings::recording_default();
/// let force_only = [vec![0]];
/// assert_eq!(earliest_onsets(&settings, &series, &force_only, &[240], 0.5)?, vec![200]);
/// // Beyond the window, or with no group, the changepoint stays.
/// assert_eq!(earliest_onsets(&settings, &series, &force_only, &[240], 0.3)?, vec![240]);
/// assert_eq!(earliest_onsets(&settings, &series, &[], &[240], 0.5)?, vec![240]);
/// # Ok::<(), manigraph::segment::SegmentError>(())
/// ```
pub fn earliest_onsets(
    settings: &SegmentSettings,
    series: &Series,
    groups: &[Vec<usize>],
    changepoints: &[usize],
    window: f64,
) -> Result<Vec<usize>, SegmentError> {
    if !(window.is_finite() && window >= 0.0) {
        return Err(SegmentError::Setting(format!(
            "the onset window must be ≥ 0 s, got {window}"
        )));
    }
    let d = series.dim();
    let n = series.n_obs();
    let Some(times) = series.times.as_deref() else {
        return Err(SegmentError::Data(
            "onsets need a time base in seconds".into(),
        ));
    };
    let mut onsets: Vec<usize> = Vec::new();
    for columns in groups.iter().filter(|c| !c.is_empty()) {
        if let Some(&bad) = columns.iter().find(|&&j| j >= d) {
            return Err(SegmentError::Setting(format!(
                "group column {bad} is beyond the series' {d} channels"
            )));
        }
        let group = series.select(columns);
        let params = settings.params_for(&group)?;
        onsets.extend(map_segmentation(&params, &group.values, group.dim())?);
    }
    onsets.sort_unstable();
    let mut moved: Vec<usize> = Vec::with_capacity(changepoints.len());
    for &c in changepoints.iter().filter(|&&c| c < n) {
        let after = moved.last().map_or(0, |&p| p + 1);
        let first = onsets
            .iter()
            .copied()
            .find(|&o| o >= after && o <= c && times[c] - times[o] <= window)
            .unwrap_or(c);
        if first >= after {
            moved.push(first);
        }
    }
    Ok(moved)
}
