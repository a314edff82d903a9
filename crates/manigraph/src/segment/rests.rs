//! Rests: stretches where a group of channels stands still, and changepoints moved to where
//! the motion after a rest begins.

use super::SegmentError;
use crate::signals::Series;
use crate::stats::robust_sd_in_place;
use std::ops::Range;

/// How rests are found ([`rests`]) and changepoints moved to their ends ([`motion_onsets`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestSettings {
    /// Length (s) of the window a sample is judged in: the sample stands still when, over
    /// the window centred on it, every channel's range stays within [`Self::tolerance`]
    /// and its slope within [`Self::slope_tolerance`]. Default 0.1 s.
    pub window: f64,
    /// The range allowed in a window, in each channel's noise standard deviations (from its
    /// successive differences, `1.4826 · MAD(Δx) / √2`, and not below what quantising to
    /// its resolution gives). Default 6: over 11 samples (0.1 s at 100 Hz) of white noise
    /// the range exceeds 6 σ 0.12 % of the time.
    pub tolerance: f64,
    /// The least-squares slope allowed in a window, in its standard errors under white
    /// noise of each channel's standard deviation. Default 4 (a rest exceeds it 0.006 % of
    /// the time): where the range sees a jump, the slope sees a slow, steady motion — at
    /// 0.1 s, 1 cm/s is 6 standard errors for a position known to 0.17 mm.
    pub slope_tolerance: f64,
    /// Shortest rest (s). Default 0.15 s, longer than one window: at 1 cm/s the noise now
    /// and then lets a single window of a steady motion pass as still (a "rest" of 0.11 to
    /// 0.13 s inside the motion).
    pub min_rest: f64,
    /// A changepoint inside a rest, or at most this long (s) before it begins — in the
    /// motion slowing down into it — moves to the rest's end. Default 0.3 s.
    pub ahead: f64,
    /// A changepoint at most this long (s) after a rest ends — in the motion speeding up
    /// out of it — moves back to the rest's end. Default 0.3 s.
    pub behind: f64,
}

impl Default for RestSettings {
    fn default() -> Self {
        Self {
            window: 0.1,
            tolerance: 6.0,
            slope_tolerance: 4.0,
            min_rest: 0.15,
            ahead: 0.3,
            behind: 0.3,
        }
    }
}

impl RestSettings {
    fn check(&self) -> Result<(), SegmentError> {
        for (name, value) in [
            ("window", self.window),
            ("tolerance", self.tolerance),
            ("slope_tolerance", self.slope_tolerance),
            ("min_rest", self.min_rest),
            ("ahead", self.ahead),
            ("behind", self.behind),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SegmentError::Setting(format!(
                    "rest {name} must be ≥ 0, got {value}"
                )));
            }
        }
        Ok(())
    }
}

/// The rests of the channels `columns` of `series` (which needs a time base in seconds):
/// half-open ranges of sample indices, ascending, each at least
/// [`RestSettings::min_rest`] long, in which every sample stands still (see
/// [`RestSettings::window`]). A sample with a missing value (NaN) in a window does not
/// stand still. Where the recording starts or ends at rest, the first range starts at 0
/// or the last ends at `series.n_obs()`.
///
/// ```
/// use manigraph::segment::{RestSettings, rests};
/// use manigraph::signals::Series;
/// use rand::{SeedableRng, rngs::StdRng};
/// use rand_distr::{Distribution, Normal};
///
/// // Still until 1.0 s, a motion to 2.0 s, still again to the end (3.0 s), at 100 Hz,
/// // with noise σ 0.001 (the motion covers 0.01 a sample).
/// let mut rng = StdRng::seed_from_u64(3);
/// let noise = Normal::new(0.0, 0.001).unwrap();
/// let times: Vec<f64> = (0..300).map(|i| i as f64 / 100.0).collect();
/// let values = times.iter().map(|&t| t.clamp(1.0, 2.0) + noise.sample(&mut rng)).collect();
/// let series = Series { channels: vec!["x".into()], values, times: Some(times) };
/// let found = rests(&series, &[0], &RestSettings::default())?;
/// assert_eq!(found.len(), 2, "{found:?}");
/// assert!(found[0].start == 0 && (99..=102).contains(&found[0].end), "{found:?}");
/// assert!((199..=201).contains(&found[1].start) && found[1].end == 300, "{found:?}");
/// # Ok::<(), manigraph::segment::SegmentError>(())
/// ```
pub fn rests(
    series: &Series,
    columns: &[usize],
    settings: &RestSettings,
) -> Result<Vec<Range<usize>>, SegmentError> {
    settings.check()?;
    let d = series.dim();
    let n = series.n_obs();
    let Some(times) = series.times.as_deref() else {
        return Err(SegmentError::Data(
            "rests need a time base in seconds".into(),
        ));
    };
    if let Some(&bad) = columns.iter().find(|&&j| j >= d) {
        return Err(SegmentError::Setting(format!(
            "rest column {bad} is beyond the series' {d} channels"
        )));
    }
    if columns.is_empty() || n < 2 {
        return Ok(Vec::new());
    }
    let period = (times[n - 1] - times[0]) / (n - 1) as f64;
    if !(period.is_finite() && period > 0.0) {
        return Err(SegmentError::Data("rests need times that increase".into()));
    }
    let half = ((settings.window / period / 2.0).round() as usize).max(1);
    let group = series.select(columns);
    let g = columns.len();
    // Each channel's noise standard deviation from its successive differences, and never
    // below what quantising to its resolution (the smallest step it takes) gives, so that
    // a channel quantised to steps most samples do not take still rests.
    let (noise, resolution): (Vec<f64>, Vec<f64>) = (0..g)
        .map(|j| {
            let mut steps: Vec<f64> = (1..n)
                .map(|i| group.values[i * g + j] - group.values[(i - 1) * g + j])
                .filter(|v| !v.is_nan())
                .collect();
            let resolution = steps
                .iter()
                .map(|v| v.abs())
                .filter(|&v| v > 0.0)
                .fold(f64::INFINITY, f64::min);
            let resolution = if resolution.is_finite() {
                resolution
            } else {
                0.0
            };
            let sd = robust_sd_in_place(&mut steps) / std::f64::consts::SQRT_2;
            (sd.max(resolution / 12f64.sqrt()), resolution)
        })
        .unzip();
    let still_at = |i: usize| {
        let window = i.saturating_sub(half)..(i + half + 1).min(n);
        let centre = (window.start + window.end - 1) as f64 / 2.0;
        let spread: f64 = window.clone().map(|k| (k as f64 - centre).powi(2)).sum();
        (0..g).all(|j| {
            let (mut low, mut high, mut moment) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for k in window.clone() {
                let v = group.values[k * g + j];
                if v.is_nan() {
                    return false;
                }
                low = low.min(v);
                high = high.max(v);
                moment += (k as f64 - centre) * v;
            }
            // Least-squares slope per sample and its standard error under white noise.
            let slope = moment / spread;
            let slope_error = noise[j] / spread.sqrt();
            high - low <= (settings.tolerance * noise[j]).max(resolution[j])
                && slope.abs() <= settings.slope_tolerance * slope_error
        })
    };
    // A window centred on a still sample is still throughout: the rest spans the windows.
    let mut found: Vec<Range<usize>> = Vec::new();
    let mut run: Option<usize> = None;
    for i in 0..=n {
        let still = i < n && still_at(i);
        match (still, run) {
            (true, None) => run = Some(i),
            (false, Some(first)) => {
                let start = first.saturating_sub(half);
                let end = (i + half).min(n);
                // Windows of two runs that overlap or touch are one rest.
                match found.last_mut() {
                    Some(last) if last.end >= start => last.end = end,
                    _ => found.push(start..end),
                }
                run = None;
            }
            _ => {}
        }
    }
    found.retain(|r| times[r.end - 1] - times[r.start] + period >= settings.min_rest);
    Ok(found)
}

/// `changepoints` (indices into the rows of `series`, ascending) moved to where the motion
/// after a rest of the channels `columns` begins ([`rests`]): a changepoint inside a rest
/// or at most [`RestSettings::ahead`] before it moves forward to the rest's end, one at
/// most [`RestSettings::behind`] after a rest's end moves back to it. A rest that lasts to
/// the end of the recording has no motion after it and moves nothing. The result is
/// ascending without repeats (two changepoints moved to one place are one).
///
/// Why: the detector sees a motion stop — the arm slowing down at its goal — as clearly
/// as it sees one start, and a motion that starts smoothly from rest is only taken once it
/// has gone some way. The pause between two steps then ends up split between them, or in
/// the wrong one. A step begins when the hand starts to move again; the rest before it is
/// the end of the step before, and the goal of that step is where the hand rested.
///
/// ```
/// use manigraph::segment::{RestSettings, motion_onsets};
/// use manigraph::signals::Series;
/// use rand::{SeedableRng, rngs::StdRng};
/// use rand_distr::{Distribution, Normal};
///
/// // Still until 1.0 s, moving to 2.0 s, still to 3.0 s, moving to the end (4.0 s).
/// let mut rng = StdRng::seed_from_u64(4);
/// let noise = Normal::new(0.0, 0.001).unwrap();
/// let times: Vec<f64> = (0..400).map(|i| i as f64 / 100.0).collect();
/// let values = times
///     .iter()
///     .map(|&t| t.clamp(1.0, 2.0) + (t - 3.0).max(0.0) + noise.sample(&mut rng))
///     .collect();
/// let series = Series { channels: vec!["x".into()], values, times: Some(times) };
/// let settings = RestSettings::default();
/// // Where the motion stops (2.0 s) → where the next begins; 0.1 s into a motion → its
/// // start; the middle of a motion stays.
/// let moved = motion_onsets(&series, &[0], &[110, 150, 200, 310], &settings)?;
/// assert_eq!(moved.len(), 3);
/// // (A few samples late: a third of the samples move, which widens the noise estimate.)
/// assert!((99..=104).contains(&moved[0]) && moved[1] == 150, "{moved:?}");
/// assert!((299..=304).contains(&moved[2]), "{moved:?}");
/// # Ok::<(), manigraph::segment::SegmentError>(())
/// ```
pub fn motion_onsets(
    series: &Series,
    columns: &[usize],
    changepoints: &[usize],
    settings: &RestSettings,
) -> Result<Vec<usize>, SegmentError> {
    let found = rests(series, columns, settings)?;
    let n = series.n_obs();
    let times = series.times.as_deref().unwrap_or_default();
    let onsets: Vec<&Range<usize>> = found.iter().filter(|r| r.end < n).collect();
    let mut moved: Vec<usize> = changepoints
        .iter()
        .copied()
        .filter(|&c| c < n)
        .map(|c| {
            let t = times[c];
            let forward = onsets
                .iter()
                .find(|r| times[r.start] - settings.ahead <= t && c < r.end);
            let back = onsets
                .iter()
                .rev()
                .find(|r| r.end <= c && t - times[r.end] <= settings.behind);
            forward.or(back).map_or(c, |r| r.end)
        })
        .collect();
    moved.sort_unstable();
    moved.dedup();
    Ok(moved)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{SeedableRng, rngs::StdRng};
    use rand_distr::{Distribution, Normal};

    /// One channel at 100 Hz from `f(t)` plus white noise of `sigma`.
    fn series(seconds: f64, sigma: f64, seed: u64, f: impl Fn(f64) -> f64) -> Series {
        let mut rng = StdRng::seed_from_u64(seed);
        let noise = Normal::new(0.0, sigma).expect("a valid σ");
        let times: Vec<f64> = (0..(seconds * 100.0) as usize)
            .map(|i| i as f64 / 100.0)
            .collect();
        let values = times
            .iter()
            .map(|&t| f(t) + noise.sample(&mut rng))
            .collect();
        Series {
            channels: vec!["x".into()],
            values,
            times: Some(times),
        }
    }

    #[test]
    fn noise_alone_is_one_rest_and_a_slow_steady_motion_is_none() {
        let settings = RestSettings::default();
        // Positions known to 0.17 mm (m), still, then at 1 cm/s.
        // Noise breaks a window's range now and then (0.12 % of windows at 6 σ): nearly all
        // of the time is rest.
        let still = series(3.0, 1.7e-4, 1, |_| 0.2);
        let covered: usize = rests(&still, &[0], &settings)
            .expect("rests")
            .iter()
            .map(|r| r.len())
            .sum();
        assert!(covered >= 285, "{covered} of 300 samples at rest");
        let moving = series(3.0, 1.7e-4, 2, |t| 0.2 + 0.01 * t);
        let found = rests(&moving, &[0], &settings).expect("rests");
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn a_channel_quantised_to_steps_it_rarely_takes_rests() {
        // Counts that sit at 100 and flick to 101 now and then: most differences are 0.
        let times: Vec<f64> = (0..300).map(|i| i as f64 / 100.0).collect();
        let values = (0..300)
            .map(|i| if i % 37 == 0 { 101.0 } else { 100.0 })
            .collect();
        let counts = Series {
            channels: vec!["c".into()],
            values,
            times: Some(times),
        };
        let found = rests(&counts, &[0], &RestSettings::default()).expect("rests");
        assert_eq!(found, vec![0..300]);
    }

    #[test]
    fn a_missing_value_breaks_a_rest() {
        let mut gap = series(3.0, 1e-3, 3, |_| 1.0);
        gap.values[150] = f64::NAN;
        let found = rests(&gap, &[0], &RestSettings::default()).expect("rests");
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(found[0].end <= 150 && found[1].start > 150, "{found:?}");
    }

    #[test]
    fn bad_input_and_settings_are_named() {
        let mut untimed = series(1.0, 1e-3, 4, |_| 0.0);
        untimed.times = None;
        let settings = RestSettings::default();
        assert!(matches!(
            rests(&untimed, &[0], &settings),
            Err(SegmentError::Data(m)) if m.contains("time base")
        ));
        let timed = series(1.0, 1e-3, 4, |_| 0.0);
        assert!(matches!(
            rests(&timed, &[3], &settings),
            Err(SegmentError::Setting(m)) if m.contains("column 3")
        ));
        let negative = RestSettings {
            ahead: -1.0,
            ..settings
        };
        assert!(matches!(
            motion_onsets(&timed, &[0], &[10], &negative),
            Err(SegmentError::Setting(m)) if m.contains("ahead")
        ));
        assert_eq!(
            rests(&timed, &[], &settings).expect("rests"),
            Vec::<std::ops::Range<usize>>::new()
        );
    }

    #[test]
    fn a_rest_to_the_end_moves_nothing_and_far_changepoints_stay() {
        // Moving until 1.5 s, then still to the end (3.0 s).
        let stops = series(3.0, 1e-3, 5, |t| t.min(1.5));
        let settings = RestSettings::default();
        let moved = motion_onsets(&stops, &[0], &[50, 160, 250], &settings).expect("rests");
        assert_eq!(moved, vec![50, 160, 250]);
    }
}
