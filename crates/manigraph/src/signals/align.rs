//! Alignment of a multi-rate [`Recording`] on one time base.

use super::orientation::{from_wxyz, rotation_vector_from};
use super::vibration::VibrationFeatures;
use super::{Recording, Series, Stream, StreamKind};
use nalgebra::{DMatrix, DVector};

/// How streams become one feature series.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// Rate of the common time base (Hz); `None` uses the timestamps of the first
    /// non-vibration stream (no resampling when the streams share them).
    pub rate: Option<f64>,
    /// Vibration features.
    pub vibration: VibrationFeatures,
    /// Electrode streams become their first this-many principal components (over the
    /// recording), or stay one channel per electrode (`None`). The 19 electrodes of a
    /// BioTac move together: as raw channels they are 19 dimensions a changepoint must
    /// re-learn, which hides every change of the other signals (see [`electrode_components`]).
    pub electrode_components: Option<usize>,
}

impl Default for Alignment {
    /// 100 Hz (the electrode rate of a BioTac), the default vibration bands and
    /// [`ELECTRODE_COMPONENTS`] components per electrode array.
    fn default() -> Self {
        Self {
            rate: Some(100.0),
            vibration: VibrationFeatures::default(),
            electrode_components: Some(ELECTRODE_COMPONENTS),
        }
    }
}

/// Principal components kept per electrode array by default.
pub const ELECTRODE_COMPONENTS: usize = 3;

/// The first `k` principal components of a stream's channels: the projections of each
/// sample, centred on the stream's mean, onto the `k` leading eigenvectors of the channels'
/// covariance (over the whole stream), in order of variance; channels `NAME/pc1`…. Each
/// eigenvector's sign is fixed so that its largest entry is positive. A stream with `k` or
/// fewer channels is returned as it is.
///
/// ```
/// use manigraph::signals::align::electrode_components;
/// use manigraph::signals::{Stream, StreamKind};
/// // Three channels moving together, one of them noise-free: one component carries it all.
/// let mut s = Stream::empty("tip0/electrodes", StreamKind::Electrodes, vec!["a".into(), "b".into(), "c".into()]);
/// for i in 0..50 {
///     let x = (i as f64 * 0.3).sin();
///     s.times.push(i as f64 * 0.01);
///     s.values.extend([x, 2.0 * x, -x]);
/// }
/// let pcs = electrode_components(&s, 2);
/// assert_eq!(pcs.channels, vec!["tip0/electrodes/pc1", "tip0/electrodes/pc2"]);
/// let second: f64 = (0..50).map(|i| pcs.values[2 * i + 1].abs()).sum();
/// assert!(second < 1e-9);
/// ```
pub fn electrode_components(stream: &Stream, k: usize) -> Stream {
    let d = stream.dim();
    let n = stream.times.len();
    if d <= k || n == 0 {
        return stream.clone();
    }
    let mut mean = DVector::<f64>::zeros(d);
    for i in 0..n {
        mean += DVector::from_row_slice(stream.row(i));
    }
    mean /= n as f64;
    let mut cov = DMatrix::<f64>::zeros(d, d);
    for i in 0..n {
        let x = DVector::from_row_slice(stream.row(i)) - &mean;
        cov.syger(1.0, &x, &x, 1.0);
    }
    let eigen = cov.symmetric_eigen();
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let axes: Vec<DVector<f64>> = order[..k]
        .iter()
        .map(|&c| {
            let v = eigen.eigenvectors.column(c).into_owned();
            let largest = v
                .iter()
                .copied()
                .fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m });
            if largest < 0.0 { -v } else { v }
        })
        .collect();
    let mut values = Vec::with_capacity(n * k);
    for i in 0..n {
        let x = DVector::from_row_slice(stream.row(i)) - &mean;
        values.extend(axes.iter().map(|a| a.dot(&x)));
    }
    Stream {
        name: stream.name.clone(),
        kind: stream.kind,
        channels: (1..=k).map(|c| format!("{}/pc{c}", stream.name)).collect(),
        times: stream.times.clone(),
        values,
    }
}

/// Value of channel `j` of `stream` at time `t`, linearly interpolated (held at the ends).
fn interpolate(stream: &Stream, j: usize, t: f64) -> f64 {
    let times = &stream.times;
    let d = stream.dim();
    let k = times.partition_point(|&s| s <= t);
    if k == 0 {
        return stream.values[j];
    }
    if k == times.len() {
        return stream.values[(k - 1) * d + j];
    }
    let (t0, t1) = (times[k - 1], times[k]);
    let (v0, v1) = (stream.values[(k - 1) * d + j], stream.values[k * d + j]);
    v0 + (v1 - v0) * (t - t0) / (t1 - t0)
}

/// Pose streams become position (3) + rotation vector relative to the first sample (3).
fn pose_features(stream: &Stream) -> Stream {
    let reference = from_wxyz([
        stream.values[3],
        stream.values[4],
        stream.values[5],
        stream.values[6],
    ]);
    let mut values = Vec::with_capacity(stream.times.len() * 6);
    for i in 0..stream.times.len() {
        let r = stream.row(i);
        values.extend_from_slice(&r[..3]);
        let q = from_wxyz([r[3], r[4], r[5], r[6]]);
        values.extend_from_slice(&rotation_vector_from(&reference, &q));
    }
    let channels = ["x", "y", "z", "rx", "ry", "rz"]
        .iter()
        .map(|c| format!("{}/{c}", stream.name))
        .collect();
    Stream {
        name: stream.name.clone(),
        kind: stream.kind,
        channels,
        times: stream.times.clone(),
        values,
    }
}

impl Alignment {
    /// Aligns every stream of `recording` on a common time base spanning the time all
    /// streams cover, at [`Alignment::rate`] (or on the first non-vibration stream's
    /// timestamps).
    ///
    /// Pose streams must have 7 channels (x y z qw qx qy qz). Returns `None` when the streams
    /// share no time span.
    pub fn align(&self, recording: &Recording) -> Option<Series> {
        self.align_by_stream(recording).map(|(series, _)| series)
    }

    /// [`Self::align`], and for each column of the series the index of the recording's
    /// stream it comes from.
    pub fn align_by_stream(&self, recording: &Recording) -> Option<(Series, Vec<usize>)> {
        let start = recording
            .streams
            .iter()
            .filter_map(|s| s.times.first())
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        let end = recording
            .streams
            .iter()
            .filter_map(|s| s.times.last())
            .fold(f64::INFINITY, |a, &b| a.min(b));
        if end.partial_cmp(&start) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let frame_times: Vec<f64> = match self.rate {
            Some(rate) => {
                let n = ((end - start) * rate).floor() as usize + 1;
                (0..n).map(|i| start + i as f64 / rate).collect()
            }
            None => recording
                .streams
                .iter()
                .find(|s| !matches!(s.kind, StreamKind::Vibration | StreamKind::Temperature))?
                .times
                .iter()
                .copied()
                .filter(|&t| t >= start && t <= end)
                .collect(),
        };
        let n = frame_times.len();
        let mut columns: Vec<(String, Vec<f64>)> = Vec::new();
        let mut sources: Vec<usize> = Vec::new();
        for (index, stream) in recording.streams.iter().enumerate() {
            match stream.kind {
                StreamKind::Temperature => {}
                StreamKind::Vibration => {
                    for j in 0..stream.dim() {
                        let raw: Vec<f64> = (0..stream.times.len())
                            .map(|i| stream.values[i * stream.dim() + j])
                            .collect();
                        let feats = self
                            .vibration
                            .band_powers(&stream.times, &raw, &frame_times);
                        let nb = self.vibration.bands.len();
                        let label = if stream.dim() == 1 {
                            stream.name.clone()
                        } else {
                            format!("{}/{}", stream.name, stream.channels[j])
                        };
                        for (b, name) in
                            self.vibration.channel_names(&label).into_iter().enumerate()
                        {
                            columns.push((name, (0..n).map(|f| feats[f * nb + b]).collect()));
                        }
                    }
                }
                kind => {
                    let features = match (kind, self.electrode_components) {
                        (StreamKind::Pose | StreamKind::ObjectPose, _) if stream.dim() == 7 => {
                            pose_features(stream)
                        }
                        (StreamKind::Electrodes, Some(k)) => electrode_components(stream, k),
                        _ => stream.clone(),
                    };
                    for (j, name) in features.channels.iter().enumerate() {
                        columns.push((
                            name.clone(),
                            frame_times
                                .iter()
                                .map(|&t| interpolate(&features, j, t))
                                .collect(),
                        ));
                    }
                }
            }
            sources.resize(columns.len(), index);
        }
        let d = columns.len();
        let mut values = vec![0.0; n * d];
        for (j, (_, col)) in columns.iter().enumerate() {
            for (i, v) in col.iter().enumerate() {
                values[i * d + j] = *v;
            }
        }
        let series = Series {
            channels: columns.into_iter().map(|(c, _)| c).collect(),
            values,
            times: Some(frame_times),
        };
        Some((series, sources))
    }
}
