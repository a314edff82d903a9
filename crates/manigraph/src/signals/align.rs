//! Alignment of a multi-rate [`Recording`] on one time base.

use super::orientation::{from_wxyz, rotation_vector_from};
use super::vibration::VibrationFeatures;
use super::{Recording, Series, Stream, StreamKind};

/// How streams become one feature series.
#[derive(Debug, Clone, PartialEq)]
pub struct Alignment {
    /// Rate of the common time base (Hz); `None` uses the timestamps of the first
    /// non-vibration stream (no resampling when the streams share them).
    pub rate: Option<f64>,
    /// Vibration features.
    pub vibration: VibrationFeatures,
}

impl Default for Alignment {
    /// 100 Hz (the electrode rate of a BioTac) and the default vibration bands.
    fn default() -> Self {
        Self {
            rate: Some(100.0),
            vibration: VibrationFeatures::default(),
        }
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
    /// Pose streams must have 7 channels (x y z w qx qy qz). Returns `None` when the streams
    /// share no time span.
    pub fn align(&self, recording: &Recording) -> Option<Series> {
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
        for stream in &recording.streams {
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
                    let features = if matches!(kind, StreamKind::Pose | StreamKind::ObjectPose)
                        && stream.dim() == 7
                    {
                        pose_features(stream)
                    } else {
                        stream.clone()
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
        }
        let d = columns.len();
        let mut values = vec![0.0; n * d];
        for (j, (_, col)) in columns.iter().enumerate() {
            for (i, v) in col.iter().enumerate() {
                values[i * d + j] = *v;
            }
        }
        Some(Series {
            channels: columns.into_iter().map(|(c, _)| c).collect(),
            values,
            times: Some(frame_times),
        })
    }
}
