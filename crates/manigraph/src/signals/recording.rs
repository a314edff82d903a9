//! Multi-rate recordings made of timestamped streams.

/// What a stream measures; decides how it becomes features.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StreamKind {
    /// End-effector pose: x y z (m) and a unit quaternion w x y z (`world_from_tool`).
    Pose,
    /// Object pose from motion capture, same layout as [`StreamKind::Pose`].
    ObjectPose,
    /// Tactile electrode values (counts), one channel per electrode.
    Electrodes,
    /// DC pressure (counts).
    Pressure,
    /// Raw vibration (AC pressure) samples at a high rate (counts).
    Vibration,
    /// Wrench: Fx Fy Fz (N), Mx My Mz (N·m).
    Wrench,
    /// Sensor temperatures (counts): recorded, not a contact signal, left out of features.
    Temperature,
    /// Anything else: used as it is.
    Other,
}

impl StreamKind {
    /// The kind's name in files and bindings: `pose`, `object_pose`, `electrodes`,
    /// `pressure`, `vibration`, `wrench`, `temperature`, `other`.
    ///
    /// ```
    /// use manigraph::signals::StreamKind;
    /// assert_eq!(StreamKind::ObjectPose.name(), "object_pose");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            StreamKind::Pose => "pose",
            StreamKind::ObjectPose => "object_pose",
            StreamKind::Electrodes => "electrodes",
            StreamKind::Pressure => "pressure",
            StreamKind::Vibration => "vibration",
            StreamKind::Wrench => "wrench",
            StreamKind::Temperature => "temperature",
            StreamKind::Other => "other",
        }
    }

    /// Every kind, in the order of [`StreamKind::name`]'s list.
    pub const ALL: [StreamKind; 8] = [
        StreamKind::Pose,
        StreamKind::ObjectPose,
        StreamKind::Electrodes,
        StreamKind::Pressure,
        StreamKind::Vibration,
        StreamKind::Wrench,
        StreamKind::Temperature,
        StreamKind::Other,
    ];

    /// The kind of a [`StreamKind::name`].
    ///
    /// ```
    /// use manigraph::signals::StreamKind;
    /// assert_eq!(StreamKind::from_name("wrench"), Some(StreamKind::Wrench));
    /// assert_eq!(StreamKind::from_name("force"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// One timestamped stream: `times.len()` rows of `channels.len()` values, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Stream {
    /// Stream name, e.g. `"tip0/electrodes"`.
    pub name: String,
    /// What it measures.
    pub kind: StreamKind,
    /// Channel names.
    pub channels: Vec<String>,
    /// Time of each row (s), strictly increasing.
    pub times: Vec<f64>,
    /// Row-major values.
    pub values: Vec<f64>,
}

impl Stream {
    /// A stream with no samples yet.
    pub fn empty(name: &str, kind: StreamKind, channels: Vec<String>) -> Self {
        Self {
            name: name.to_owned(),
            kind,
            channels,
            times: Vec::new(),
            values: Vec::new(),
        }
    }
    /// Number of channels.
    pub fn dim(&self) -> usize {
        self.channels.len()
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let d = self.dim();
        &self.values[i * d..(i + 1) * d]
    }
    /// Mean sampling rate (Hz), from the first and last timestamps.
    pub fn rate(&self) -> Option<f64> {
        let (first, last) = (self.times.first()?, self.times.last()?);
        (self.times.len() > 1 && last > first)
            .then(|| (self.times.len() - 1) as f64 / (last - first))
    }
}

/// A recording: streams sharing one clock.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Streams, in the order they were read.
    pub streams: Vec<Stream>,
}

impl Recording {
    /// The first stream of a kind.
    pub fn stream(&self, kind: StreamKind) -> Option<&Stream> {
        self.streams.iter().find(|s| s.kind == kind)
    }
}
