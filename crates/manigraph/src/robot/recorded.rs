//! Sensor frames as a recording and back: what a robot driver logs while a skill graph runs,
//! in the streams every reader and writer of [`crate::io`] knows, so that an execution
//! recorded as MCAP or as a CSV folder can be monitored after the fact as it would have
//! been live (with when each skill began and explored: [`crate::replay::SKILL_EVENTS`]).

use super::{
    BioTacFrame, ELECTRODES, HandState, PAC_PER_FRAME, PAC_RATE, SensorFrame, sensor_count,
};
use crate::signals::{Recording, Stream, StreamKind};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

fn names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("{prefix}{i}")).collect()
}

/// The streams of a recording from the robot's sensor frames: `tool/pose`, `object/pose`
/// (when tracked), `wrist/wrench`, `hand/joints` (aperture, velocity) and per fingertip
/// `tipN/electrodes`, `tipN/pressure`, `tipN/temperature` and `tipN/vibration` (each frame's
/// 22 AC samples at their own times, the last at the frame's). [`frames_from_recording`]
/// reads them back.
pub fn frames_to_recording(frames: &[SensorFrame]) -> Recording {
    let strs = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
    let pose_channels = strs(&["x", "y", "z", "qw", "qx", "qy", "qz"]);
    let mut tool = Stream::empty("tool/pose", StreamKind::Pose, pose_channels.clone());
    let mut object = Stream::empty("object/pose", StreamKind::ObjectPose, pose_channels);
    let mut wrench = Stream::empty(
        "wrist/wrench",
        StreamKind::Wrench,
        strs(&["fx", "fy", "fz", "mx", "my", "mz"]),
    );
    let mut hand = Stream::empty(
        "hand/joints",
        StreamKind::Other,
        strs(&["aperture", "velocity"]),
    );
    let tips = frames.first().map_or(0, |f| f.fingertips.len());
    let mut electrodes: Vec<Stream> = (0..tips)
        .map(|i| {
            Stream::empty(
                &format!("tip{i}/electrodes"),
                StreamKind::Electrodes,
                names("e", ELECTRODES),
            )
        })
        .collect();
    let mut pressure: Vec<Stream> = (0..tips)
        .map(|i| {
            Stream::empty(
                &format!("tip{i}/pressure"),
                StreamKind::Pressure,
                strs(&["pdc"]),
            )
        })
        .collect();
    let mut temperature: Vec<Stream> = (0..tips)
        .map(|i| {
            Stream::empty(
                &format!("tip{i}/temperature"),
                StreamKind::Temperature,
                strs(&["tac", "tdc"]),
            )
        })
        .collect();
    let mut vibration: Vec<Stream> = (0..tips)
        .map(|i| {
            Stream::empty(
                &format!("tip{i}/vibration"),
                StreamKind::Vibration,
                strs(&["pac"]),
            )
        })
        .collect();
    let push_pose = |s: &mut Stream, t: f64, pose: &nalgebra::Isometry3<f64>| {
        let p = pose.translation.vector;
        let q = pose.rotation.quaternion();
        s.times.push(t);
        s.values
            .extend_from_slice(&[p.x, p.y, p.z, q.w, q.i, q.j, q.k]);
    };
    for f in frames {
        push_pose(&mut tool, f.time, &f.world_from_tool);
        if let Some(o) = &f.world_from_object {
            push_pose(&mut object, f.time, o);
        }
        wrench.times.push(f.time);
        wrench.values.extend_from_slice(&f.wrench);
        hand.times.push(f.time);
        hand.values
            .extend_from_slice(&[f.hand.aperture, f.hand.velocity]);
        for (i, tip) in f.fingertips.iter().enumerate().take(tips) {
            electrodes[i].times.push(f.time);
            electrodes[i]
                .values
                .extend(tip.electrodes.iter().map(|&e| f64::from(e)));
            pressure[i].times.push(f.time);
            pressure[i].values.push(f64::from(tip.pdc));
            temperature[i].times.push(f.time);
            temperature[i]
                .values
                .extend_from_slice(&[f64::from(tip.tac), f64::from(tip.tdc)]);
            for (k, &v) in tip.pac.iter().enumerate() {
                let t = f.time - (PAC_PER_FRAME - 1 - k) as f64 / PAC_RATE;
                vibration[i].times.push(t);
                vibration[i].values.push(f64::from(v));
            }
        }
    }
    let mut streams = vec![tool];
    if !object.times.is_empty() {
        streams.push(object);
    }
    streams.push(wrench);
    streams.push(hand);
    for i in 0..tips {
        streams.push(electrodes[i].clone());
        streams.push(pressure[i].clone());
        streams.push(temperature[i].clone());
        streams.push(vibration[i].clone());
    }
    Recording { streams }
}

/// A recording whose streams do not make sensor frames.
#[derive(Debug, thiserror::Error)]
#[error("{stream}: {message}")]
pub struct RecordedError {
    /// The stream at fault (or what is missing).
    pub stream: String,
    /// What is wrong with it.
    pub message: String,
}

fn fault(stream: &str, message: impl Into<String>) -> RecordedError {
    RecordedError {
        stream: stream.to_owned(),
        message: message.into(),
    }
}

/// How far apart two timestamps may be and still be one sample's (s): MCAP's nanosecond
/// timestamps round seconds by far less.
pub const SAME_TIME: f64 = 1e-6;

/// The row of `stream` sampled at `t` (within [`SAME_TIME`]).
fn row_at(stream: &Stream, t: f64) -> Result<&[f64], RecordedError> {
    let i = stream.times.partition_point(|&s| s < t - SAME_TIME);
    match stream.times.get(i) {
        Some(&s) if (s - t).abs() <= SAME_TIME => Ok(stream.row(i)),
        _ => Err(fault(
            &stream.name,
            format!("no sample at {t} s, the time of a tool pose"),
        )),
    }
}

/// A raw sensor count: a whole number from 0 to 65535.
fn count(stream: &Stream, t: f64, v: f64) -> Result<u16, RecordedError> {
    sensor_count(v)
        .ok_or_else(|| fault(&stream.name, format!("at {t} s: {v} is not a sensor count")))
}

/// The pose of a row of x y z qw qx qy qz (the quaternion normalised).
pub(crate) fn pose(row: &[f64]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(row[0], row[1], row[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(row[3], row[4], row[5], row[6])),
    )
}

/// The streams of one fingertip: `PREFIX/electrodes`, `PREFIX/pressure`,
/// `PREFIX/vibration` and, if recorded, `PREFIX/temperature`.
struct Fingertip<'a> {
    electrodes: &'a Stream,
    pressure: &'a Stream,
    vibration: &'a Stream,
    temperature: Option<&'a Stream>,
}

impl Fingertip<'_> {
    fn frame(&self, t: f64) -> Result<BioTacFrame, RecordedError> {
        let e = row_at(self.electrodes, t)?;
        if e.len() != ELECTRODES {
            return Err(fault(
                &self.electrodes.name,
                format!("{} channels, a BioTac has {ELECTRODES} electrodes", e.len()),
            ));
        }
        let mut electrodes = [0u16; ELECTRODES];
        for (slot, &v) in electrodes.iter_mut().zip(e) {
            *slot = count(self.electrodes, t, v)?;
        }
        let pdc = row_at(self.pressure, t)?
            .first()
            .ok_or_else(|| fault(&self.pressure.name, "no channel"))?;
        let pdc = count(self.pressure, t, *pdc)?;
        let (tac, tdc) = match self.temperature {
            Some(s) => {
                let row = row_at(s, t)?;
                let at = |k: usize| row.get(k).map_or(Ok(0), |&v| count(s, t, v));
                (at(0)?, at(1)?)
            }
            None => (0, 0),
        };
        // The frame's AC samples: the 22 ending at its time.
        let v = self.vibration;
        let end = v.times.partition_point(|&s| s <= t + SAME_TIME);
        let first_time = t - (PAC_PER_FRAME - 1) as f64 / PAC_RATE;
        let start = end
            .checked_sub(PAC_PER_FRAME)
            .filter(|&s| (v.times[s] - first_time).abs() <= SAME_TIME.max(0.1 / PAC_RATE));
        let Some(start) = start else {
            return Err(fault(
                &v.name,
                format!("not the {PAC_PER_FRAME} samples at {PAC_RATE} Hz that end at {t} s"),
            ));
        };
        let mut pac = [0u16; PAC_PER_FRAME];
        for (k, slot) in pac.iter_mut().enumerate() {
            *slot = count(v, t, v.values[start + k])?;
        }
        Ok(BioTacFrame {
            electrodes,
            pdc,
            tac,
            tdc,
            pac,
        })
    }
}

/// The sensor frames of a recording, one per tool pose, as [`frames_to_recording`] writes
/// them (or a robot driver logs them, every stream on the tool pose's clock): the tool pose
/// (`StreamKind::Pose`, required), the object's pose where tracked, the wrist wrench and
/// `hand/joints` if recorded (else zeros), and each fingertip whose `PREFIX/electrodes`
/// stream has a `PREFIX/pressure` and a `PREFIX/vibration` beside it, in the order of their
/// names. An error names the stream that is missing, or lacks a sample a frame needs.
///
/// ```
/// use manigraph::robot::recorded::{frames_from_recording, frames_to_recording};
/// use manigraph::robot::{BioTacFrame, HandState, SensorFrame, ELECTRODES, PAC_PER_FRAME};
/// use nalgebra::Isometry3;
/// let frames: Vec<SensorFrame> = (1..=3)
///     .map(|i| SensorFrame {
///         time: 0.01 * i as f64,
///         world_from_tool: Isometry3::translation(0.1 * i as f64, 0.0, 0.3),
///         world_from_object: None,
///         wrench: [0.0, 0.0, -1.0 * i as f64, 0.0, 0.0, 0.0],
///         hand: HandState { aperture: 0.05, velocity: 0.0 },
///         fingertips: vec![BioTacFrame {
///             electrodes: [3000 + i as u16; ELECTRODES], pdc: 2400, tac: 2000, tdc: 2100,
///             pac: [2048 + i as u16; PAC_PER_FRAME],
///         }],
///     })
///     .collect();
/// let back = frames_from_recording(&frames_to_recording(&frames)).unwrap();
/// assert_eq!(back.len(), 3);
/// assert_eq!(back[2].fingertips, frames[2].fingertips);
/// assert_eq!(back[1].wrench, frames[1].wrench);
/// ```
pub fn frames_from_recording(recording: &Recording) -> Result<Vec<SensorFrame>, RecordedError> {
    let tool = recording
        .stream(StreamKind::Pose)
        .ok_or_else(|| fault("tool pose", "the recording has no pose stream"))?;
    if tool.dim() != 7 {
        return Err(fault(&tool.name, "not x y z qw qx qy qz"));
    }
    let object = recording.stream(StreamKind::ObjectPose);
    if let Some(o) = object.filter(|o| o.dim() != 7) {
        return Err(fault(&o.name, "not x y z qw qx qy qz"));
    }
    let wrench = recording.stream(StreamKind::Wrench);
    let hand = recording.streams.iter().find(|s| s.name == "hand/joints");
    let beside = |prefix: &str, what: &str| {
        recording
            .streams
            .iter()
            .find(|s| s.name == format!("{prefix}/{what}"))
    };
    let mut tips: Vec<(&str, Fingertip<'_>)> = Vec::new();
    for e in recording
        .streams
        .iter()
        .filter(|s| s.kind == StreamKind::Electrodes)
    {
        let prefix = e.name.rsplit_once('/').map_or("", |(p, _)| p);
        let need = |what: &str| {
            beside(prefix, what).ok_or_else(|| {
                fault(
                    &format!("{prefix}/{what}"),
                    format!("missing beside {}", e.name),
                )
            })
        };
        tips.push((
            e.name.as_str(),
            Fingertip {
                electrodes: e,
                pressure: need("pressure")?,
                vibration: need("vibration")?,
                temperature: beside(prefix, "temperature"),
            },
        ));
    }
    tips.sort_by(|a, b| a.0.cmp(b.0));
    tool.times
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let world_from_object = match object {
                Some(s) => row_at(s, t).ok().map(pose),
                None => None,
            };
            let wrench = match wrench {
                Some(s) => {
                    let row = row_at(s, t)?;
                    std::array::from_fn(|k| row.get(k).copied().unwrap_or(0.0))
                }
                None => [0.0; 6],
            };
            let hand = match hand {
                Some(s) => {
                    let row = row_at(s, t)?;
                    HandState {
                        aperture: row.first().copied().unwrap_or(0.0),
                        velocity: row.get(1).copied().unwrap_or(0.0),
                    }
                }
                None => HandState {
                    aperture: 0.0,
                    velocity: 0.0,
                },
            };
            Ok(SensorFrame {
                time: t,
                world_from_tool: pose(tool.row(i)),
                world_from_object,
                wrench,
                hand,
                fingertips: tips
                    .iter()
                    .map(|(_, tip)| tip.frame(t))
                    .collect::<Result<_, _>>()?,
            })
        })
        .collect()
}
