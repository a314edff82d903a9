//! Changepoints decided as the samples come, for a robot's live streams.

use super::defaults::SegmentSettings;
use super::{Bocpd, SegmentError};
use crate::signals::Series;

/// A detector fed one sample at a time, z-scoring each by a calibration's means and
/// scales: what [`Bocpd::online_changepoints`] decides on a batch, decided live.
///
/// A batch segmentation z-scores the series and sets its prior from the whole of it; a
/// stream has no whole. The calibration — a few seconds of the stream's channels, the robot
/// at rest or at typical work — stands in for it: its [`Series::standardization`] z-scores
/// every sample to come and [`SegmentSettings::params_for`] sets the prior from it. It is
/// not fed to the detector. Calibrated on the series itself, the stream decides what the
/// batch decides online, sample for sample.
///
/// ```
/// use manigraph::segment::StreamSegmenter;
/// use manigraph::segment::defaults::SegmentSettings;
/// use manigraph::signals::Series;
/// // One channel: a rest at 0, then a step to 5 at sample 100, with a little noise.
/// let value = |i: usize| if i < 100 { 0.0 } else { 5.0 } + 0.1 * ((i * 7919) % 13) as f64 / 13.0;
/// let calibration = Series { channels: vec!["f".into()], values: (0..80).map(value).collect(), times: None };
/// let mut stream = StreamSegmenter::new(&calibration, &SegmentSettings::index_default())?;
/// let mut decided = Vec::new();
/// for i in 0..200 {
///     decided.extend_from_slice(stream.update(&[value(i)])?);
/// }
/// assert_eq!(decided, [100]); // decided at sample 110, the lag after it
/// # Ok::<(), manigraph::segment::SegmentError>(())
/// ```
#[derive(Debug, Clone)]
pub struct StreamSegmenter {
    detector: Bocpd,
    mean: Vec<f64>,
    std: Vec<f64>,
    /// How many of the detector's online changepoints [`Self::update`] returned already.
    returned: usize,
    /// The z-scored sample, reused.
    row: Vec<f64>,
    /// The most probable run length after the last sample.
    run_length: usize,
}

impl StreamSegmenter {
    /// A detector with `settings` for samples of `calibration`'s channels, z-scored and
    /// with the prior set by it (its times, if any, turn a hazard in seconds into samples).
    pub fn new(calibration: &Series, settings: &SegmentSettings) -> Result<Self, SegmentError> {
        let scale = calibration.standardization();
        let params = settings.params_for(&calibration.standardized_by(&scale))?;
        Ok(Self {
            detector: params.build()?,
            row: vec![0.0; scale.mean.len()],
            mean: scale.mean,
            std: scale.std,
            returned: 0,
            run_length: 0,
        })
    }

    /// Takes one sample (NaN for a missing value); returns the changepoints decided with
    /// it (sample indices from 0, the first sample taken), usually none.
    pub fn update(&mut self, sample: &[f64]) -> Result<&[usize], SegmentError> {
        if sample.len() != self.mean.len() {
            return Err(SegmentError::Dimension {
                expected: self.mean.len(),
                got: sample.len(),
            });
        }
        if let Some(j) = sample.iter().position(|v| v.is_infinite()) {
            return Err(SegmentError::Data(format!(
                "sample {}: channel {j} is infinite (NaN marks a missing value)",
                self.detector.len()
            )));
        }
        for (j, v) in sample.iter().enumerate() {
            self.row[j] = (v - self.mean[j]) / self.std[j];
        }
        self.run_length = self.detector.step(&self.row)?.map_run_length();
        let all = self.detector.online_changepoints();
        let new = &all[self.returned..];
        self.returned = all.len();
        Ok(new)
    }

    /// Every changepoint decided so far.
    pub fn changepoints(&self) -> &[usize] {
        self.detector.online_changepoints()
    }

    /// The changepoints decided so far and, at the end of a stream, the start of the
    /// current segment where it began too recently to be decided yet
    /// ([`Bocpd::finish_online`]).
    pub fn finish(&self) -> Vec<usize> {
        self.detector.finish_online()
    }

    /// How many samples it has taken.
    pub fn samples(&self) -> usize {
        self.detector.len()
    }

    /// How long ago (in samples) the most probable current segment began.
    pub fn run_length(&self) -> usize {
        self.run_length
    }

    /// The number of channels of a sample.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// How many samples after a changepoint it is decided.
    pub fn lag(&self) -> usize {
        self.detector.decision_lag()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signals::Series;

    fn steps() -> Series {
        // Two channels whose means jump at 150 and 300, with deterministic noise.
        let values = (0..450)
            .flat_map(|i: usize| {
                let level = [0.0, 2.0, -1.0][i / 150];
                let noise = |k: usize| 0.3 * (((i * 7919 + k * 104_729) % 101) as f64 / 50.0 - 1.0);
                [level + noise(0), -level + noise(1)]
            })
            .collect();
        Series {
            channels: vec!["a".into(), "b".into()],
            values,
            times: Some((0..450).map(|i| i as f64 * 0.01).collect()),
        }
    }

    #[test]
    fn calibrated_on_the_series_it_decides_what_the_batch_decides_online() {
        let series = steps();
        let settings = SegmentSettings::timed_default();
        let mut stream = StreamSegmenter::new(&series, &settings).expect("builds");
        let mut decided_at = Vec::new();
        for i in 0..series.n_obs() {
            for &c in stream.update(series.row(i)).expect("steps") {
                decided_at.push((i, c));
            }
        }
        let z = series.standardized();
        let mut batch = settings
            .params_for(&z)
            .expect("params")
            .build()
            .expect("builds");
        for i in 0..z.n_obs() {
            batch.step(z.row(i)).expect("steps");
        }
        let found: Vec<usize> = decided_at.iter().map(|&(_, c)| c).collect();
        assert_eq!(found, batch.online_changepoints());
        assert_eq!(found.len(), 2, "{found:?}");
        assert!(decided_at.iter().all(|&(i, c)| i == c + stream.lag()));
        assert_eq!(stream.finish(), batch.finish_online());
    }

    #[test]
    fn a_sample_of_the_wrong_size_or_infinite_is_refused() {
        let mut stream =
            StreamSegmenter::new(&steps(), &SegmentSettings::timed_default()).expect("builds");
        assert_eq!(
            stream.update(&[1.0]).expect_err("short"),
            SegmentError::Dimension {
                expected: 2,
                got: 1
            }
        );
        let err = stream.update(&[0.0, f64::INFINITY]).expect_err("infinite");
        assert!(err.to_string().contains("channel 1 is infinite"), "{err}");
        assert_eq!(stream.samples(), 0);
    }
}
