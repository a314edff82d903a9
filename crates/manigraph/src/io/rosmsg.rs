//! ROS messages of any type, decoded by the definition the recording carries (a ROS 1
//! bag's connection `message_definition`, an MCAP `ros1msg` or `ros2msg` schema, the
//! `message_definitions` table of a ROS 2 bag since Iron): the `.msg` text with its
//! dependencies after `MSG:` lines, parsed into [`Definitions`], and messages of ROS 1's
//! serialisation or CDR decoded into their numbers ([`Definitions::decode`]).
//!
//! A topic chosen with a [`TopicChoice`] becomes one stream of the kind chosen: every number
//! of its messages a channel named by its path (`linear_acceleration.x`, `effort[2]`),
//! booleans as 0 and 1, times and durations in seconds; strings left out. A message whose
//! first field is a `std_msgs/Header` is placed at its stamp, any other at the time the
//! recording logged it.

use std::collections::BTreeMap;

use super::ReadError;
use super::joint_states::JointFields;
use crate::signals::{Stream, StreamKind};

/// A primitive field type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Primitive {
    /// `bool`: one byte.
    Bool,
    /// `byte`: ROS 1's signed, ROS 2's unsigned octet.
    Byte,
    /// `char`: an unsigned octet.
    Char,
    /// `int8`.
    Int8,
    /// `uint8`.
    UInt8,
    /// `int16`.
    Int16,
    /// `uint16`.
    UInt16,
    /// `int32`.
    Int32,
    /// `uint32`.
    UInt32,
    /// `int64`.
    Int64,
    /// `uint64`.
    UInt64,
    /// `float32`.
    Float32,
    /// `float64`.
    Float64,
    /// `string` (bounded or not).
    String,
    /// `wstring`: not read.
    WString,
    /// ROS 1's `time`, or ROS 2's `builtin_interfaces/Time`: seconds and nanoseconds.
    Time,
    /// ROS 1's `duration`, or ROS 2's `builtin_interfaces/Duration`.
    Duration,
}

impl Primitive {
    fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "bool" => Self::Bool,
            "byte" => Self::Byte,
            "char" => Self::Char,
            "int8" => Self::Int8,
            "uint8" => Self::UInt8,
            "int16" => Self::Int16,
            "uint16" => Self::UInt16,
            "int32" => Self::Int32,
            "uint32" => Self::UInt32,
            "int64" => Self::Int64,
            "uint64" => Self::UInt64,
            "float32" => Self::Float32,
            "float64" => Self::Float64,
            "time" => Self::Time,
            "duration" => Self::Duration,
            "wstring" => Self::WString,
            s if s == "string" || s.starts_with("string<=") => Self::String,
            s if s.starts_with("wstring<=") => Self::WString,
            _ => return None,
        })
    }
}

/// A field's type without its array suffix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Base {
    /// A primitive.
    Primitive(Primitive),
    /// A message, by its full name (`geometry_msgs/Vector3`).
    Message(String),
}

/// Whether a field is an array, and of what length.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Array {
    /// One value.
    Single,
    /// `T[N]`: N values, no length written.
    Fixed(usize),
    /// `T[]` or `T[<=N]`: a length, then the values.
    Sequence,
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Its type in full as ROS 1 writes it (`std_msgs/Header`, `time`, `uint16[22]`,
    /// `geometry_msgs/Vector3[]`): see [`normal_type`].
    pub type_name: String,
    /// Its name.
    pub name: String,
    /// Its type without the array suffix.
    pub base: Base,
    /// Its array suffix.
    pub array: Array,
}

/// A field's type as ROS 1 would write it in full: `Header` is `std_msgs/Header`, a ROS 2
/// name loses its `/msg/`, `builtin_interfaces/Time` is `time`, a message type without a
/// package is in `package`, the array suffix kept.
///
/// ```
/// use manigraph::io::rosmsg::normal_type;
/// assert_eq!(normal_type("BioTacData[]", "biotac_sensors"), "biotac_sensors/BioTacData[]");
/// assert_eq!(normal_type("builtin_interfaces/msg/Time", "x"), "time");
/// ```
pub fn normal_type(field_type: &str, package: &str) -> String {
    let (base, array) = field_type.split_at(field_type.find('[').unwrap_or(field_type.len()));
    let base = base.replace("/msg/", "/");
    let base = match base.as_str() {
        "Header" => "std_msgs/Header".to_owned(),
        "builtin_interfaces/Time" => "time".to_owned(),
        "builtin_interfaces/Duration" => "duration".to_owned(),
        b if b.contains('/') || Primitive::from_name(b).is_some() => b.to_owned(),
        b => format!("{package}/{b}"),
    };
    format!("{base}{array}")
}

/// A message definition with its dependencies: each message's fields, by full name
/// (`pkg/Type`, without `/msg/`), constants and comments left out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Definitions {
    /// The message the definition is of.
    pub top: String,
    /// Every message's fields.
    pub types: BTreeMap<String, Vec<Field>>,
}

const HEADER: &str = "std_msgs/Header";

impl Definitions {
    /// Parses the definition of the message `top` (`pkg/Type` or `pkg/msg/Type`): its own
    /// fields, then those of each message after a `MSG: pkg/Type` line.
    ///
    /// ```
    /// use manigraph::io::rosmsg::{Array, Definitions};
    /// let d = Definitions::parse("pkg/msg/Top", "uint8 MODE=1\nPart[] parts # all of them\n\
    ///     ===\nMSG: pkg/Part\nfloat64[3] xyz\n")?;
    /// assert_eq!(d.top, "pkg/Top");
    /// assert_eq!(d.types["pkg/Top"][0].type_name, "pkg/Part[]");
    /// assert_eq!(d.types["pkg/Part"][0].array, Array::Fixed(3));
    /// # Ok::<(), String>(())
    /// ```
    pub fn parse(top: &str, text: &str) -> Result<Self, String> {
        let top = top.replace("/msg/", "/");
        let mut types: BTreeMap<String, Vec<Field>> = BTreeMap::new();
        let mut current = top.clone();
        types.insert(current.clone(), Vec::new());
        for (n, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or_default().trim();
            if line.is_empty() || line.chars().all(|c| c == '=') {
                continue;
            }
            if let Some(name) = line.strip_prefix("MSG:") {
                current = name.trim().replace("/msg/", "/");
                types.entry(current.clone()).or_default();
                continue;
            }
            let mut words = line.split_whitespace();
            let (Some(field_type), Some(name)) = (words.next(), words.next()) else {
                return Err(format!(
                    "line {} of the definition of {top}: `{line}` is no field",
                    n + 1
                ));
            };
            // A constant: `TYPE NAME=VALUE` (or `TYPE NAME = VALUE`).
            if name.contains('=') || words.next().is_some_and(|w| w.starts_with('=')) {
                continue;
            }
            let package = current.split('/').next().unwrap_or_default();
            let type_name = normal_type(field_type, package);
            let (base, suffix) = type_name.split_at(type_name.find('[').unwrap_or(type_name.len()));
            let array = match suffix {
                "" => Array::Single,
                "[]" => Array::Sequence,
                s if s.starts_with("[<=") => Array::Sequence,
                s => match s
                    .strip_prefix('[')
                    .and_then(|s| s.strip_suffix(']'))
                    .and_then(|s| s.parse().ok())
                {
                    Some(n) => Array::Fixed(n),
                    None => {
                        return Err(format!(
                            "line {} of the definition of {top}: `{field_type}` is no type",
                            n + 1
                        ));
                    }
                },
            };
            let base = match Primitive::from_name(base) {
                Some(p) => Base::Primitive(p),
                None => Base::Message(base.to_owned()),
            };
            let field = Field {
                type_name: type_name.clone(),
                name: name.to_owned(),
                base,
                array,
            };
            types.entry(current.clone()).or_default().push(field);
        }
        let defs = Self { top, types };
        defs.check_types(&defs.top, &mut Vec::new())?;
        Ok(defs)
    }

    /// Every message type `name` uses is defined, and none contains itself.
    fn check_types<'a>(&'a self, name: &'a str, within: &mut Vec<&'a str>) -> Result<(), String> {
        if within.contains(&name) {
            return Err(format!(
                "{name} contains itself in the definition of {}",
                self.top
            ));
        }
        let Some(fields) = self.types.get(name) else {
            return Err(format!(
                "{name} is used but not defined in the definition of {}",
                self.top
            ));
        };
        within.push(name);
        for f in fields {
            if let Base::Message(m) = &f.base {
                self.check_types(m, within)?;
            }
        }
        within.pop();
        Ok(())
    }

    /// The numbers of one message's bytes in `wire`'s serialisation, each with its path
    /// in `names` if given (the first message of a topic), the lengths of its
    /// variable-length arrays in `shape`, and the stamp of its header if its first field is
    /// one.
    pub fn decode(
        &self,
        wire: Wire,
        bytes: &[u8],
        names: Option<&mut Vec<String>>,
    ) -> Result<Decoded, String> {
        let (body, little) = match wire {
            Wire::Ros1 => (bytes, true),
            Wire::Cdr => match bytes {
                [0x00, 0x01, _, _, body @ ..] => (body, true),
                [0x00, 0x00, _, _, body @ ..] => (body, false),
                _ => return Err("not CDR: unknown encapsulation header".to_owned()),
            },
        };
        let mut reader = Reader {
            bytes: body,
            at: 0,
            cdr: wire == Wire::Cdr,
            little,
        };
        let mut out = Decoded::default();
        let mut names = names;
        self.visit(&self.top, "", true, &mut reader, &mut out, &mut names)?;
        let left = reader.bytes.len() - reader.at;
        // CDR may pad the end to a multiple of 4.
        if left > 0 && !(reader.cdr && left < 4) {
            return Err(format!("{left} bytes beyond the message"));
        }
        Ok(out)
    }

    /// Reads the fields of message `name` into `out`; the channels' names (under `prefix`)
    /// only where `names` is given, so that later messages allocate nothing.
    fn visit(
        &self,
        name: &str,
        prefix: &str,
        top: bool,
        r: &mut Reader,
        out: &mut Decoded,
        names: &mut Option<&mut Vec<String>>,
    ) -> Result<(), String> {
        let fields = self.types.get(name).map(Vec::as_slice).unwrap_or_default();
        for (k, f) in fields.iter().enumerate() {
            let at = |e: String| format!("field {} of {name}: {e}", f.name);
            if top && k == 0 && matches!(&f.base, Base::Message(m) if m == HEADER) {
                out.stamp = Some(self.header(r).map_err(at)?);
                continue;
            }
            let count = match f.array {
                Array::Single => None,
                Array::Fixed(n) => Some(n),
                Array::Sequence => {
                    let n = r.u32().map_err(at)? as usize;
                    out.shape.push(n);
                    Some(n)
                }
            };
            for i in 0..count.unwrap_or(1) {
                let element = || match count {
                    None => format!("{prefix}{}", f.name),
                    Some(_) => format!("{prefix}{}[{i}]", f.name),
                };
                match &f.base {
                    Base::Primitive(p) => {
                        if let Some(v) = r.primitive(*p).map_err(at)? {
                            out.values.push(v);
                            if let Some(names) = names.as_deref_mut() {
                                names.push(element());
                            }
                        }
                    }
                    Base::Message(m) => {
                        let inner = match names {
                            Some(_) => format!("{}.", element()),
                            None => String::new(),
                        };
                        self.visit(m, &inner, false, r, out, names)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// A `std_msgs/Header`: its stamp (s), its other fields read past.
    fn header(&self, r: &mut Reader) -> Result<f64, String> {
        let mut stamp = None;
        for f in self
            .types
            .get(HEADER)
            .map(Vec::as_slice)
            .unwrap_or_default()
        {
            match (&f.base, f.array) {
                (Base::Primitive(p), Array::Single) => {
                    let v = r.primitive(*p)?;
                    if f.name == "stamp" {
                        stamp = v;
                    }
                }
                _ => {
                    return Err(format!(
                        "a header with the field `{} {}`",
                        f.type_name, f.name
                    ));
                }
            }
        }
        stamp.ok_or_else(|| "a header without a stamp".to_owned())
    }
}

/// A message's serialisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wire {
    /// ROS 1: little-endian, packed.
    Ros1,
    /// CDR (ROS 2), with its 4-byte encapsulation header: each value aligned to its size.
    Cdr,
}

/// One message's numbers ([`Definitions::decode`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Decoded {
    /// Its header's stamp (s), if its first field is a header.
    pub stamp: Option<f64>,
    /// Its numbers, in the order of its fields.
    pub values: Vec<f64>,
    /// The lengths of its variable-length arrays, in the same order.
    pub shape: Vec<usize>,
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    cdr: bool,
    little: bool,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], String> {
        if self.cdr {
            self.at += (N - self.at % N) % N;
        }
        let bytes = self
            .bytes
            .get(self.at..self.at + N)
            .and_then(|b| <[u8; N]>::try_from(b).ok())
            .ok_or_else(|| format!("the message ends at byte {}", self.bytes.len()))?;
        self.at += N;
        Ok(if self.little {
            bytes
        } else {
            let mut b = bytes;
            b.reverse();
            b
        })
    }

    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take::<4>()?))
    }

    fn skip(&mut self, n: usize) -> Result<(), String> {
        if self.at + n > self.bytes.len() {
            return Err(format!("the message ends at byte {}", self.bytes.len()));
        }
        self.at += n;
        Ok(())
    }

    /// A primitive's value as a number (`None` for a string, read past).
    fn primitive(&mut self, p: Primitive) -> Result<Option<f64>, String> {
        let v = match p {
            Primitive::Bool | Primitive::Char | Primitive::UInt8 => f64::from(self.take::<1>()?[0]),
            Primitive::Byte if self.cdr => f64::from(self.take::<1>()?[0]),
            Primitive::Byte | Primitive::Int8 => f64::from(i8::from_le_bytes(self.take::<1>()?)),
            Primitive::Int16 => f64::from(i16::from_le_bytes(self.take::<2>()?)),
            Primitive::UInt16 => f64::from(u16::from_le_bytes(self.take::<2>()?)),
            Primitive::Int32 => f64::from(i32::from_le_bytes(self.take::<4>()?)),
            Primitive::UInt32 => f64::from(self.u32()?),
            Primitive::Int64 => i64::from_le_bytes(self.take::<8>()?) as f64,
            Primitive::UInt64 => u64::from_le_bytes(self.take::<8>()?) as f64,
            Primitive::Float32 => f64::from(f32::from_le_bytes(self.take::<4>()?)),
            Primitive::Float64 => f64::from_le_bytes(self.take::<8>()?),
            Primitive::String => {
                let n = self.u32()? as usize;
                self.skip(n)?;
                return Ok(None);
            }
            Primitive::WString => return Err("wstring fields are not read".to_owned()),
            Primitive::Time | Primitive::Duration => {
                let secs = self.take::<4>()?;
                let nanos = self.u32()?;
                let secs = if p == Primitive::Time && !self.cdr {
                    f64::from(u32::from_le_bytes(secs))
                } else {
                    f64::from(i32::from_le_bytes(secs))
                };
                // ROS 1's duration has signed nanoseconds.
                let nanos = if p == Primitive::Duration && !self.cdr {
                    f64::from(nanos as i32)
                } else {
                    f64::from(nanos)
                };
                secs + nanos * 1e-9
            }
        };
        Ok(Some(v))
    }
}

/// The time a ROS message is read at: `--stamps header|log` on the command line.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Stamps {
    /// Its header's stamp; a message without a header, or whose stamp is unset (zero, as
    /// a publisher that does not fill it leaves it), at the time the recording logged it.
    #[default]
    Header,
    /// The time the recording logged it (a bag's receive time, an MCAP message's log
    /// time), for publishers whose stamps are wrong: another clock, repeated stamps.
    Log,
}

impl Stamps {
    /// Both, by [`Self::name`].
    pub const ALL: [Stamps; 2] = [Stamps::Header, Stamps::Log];

    /// `header` or `log`.
    pub fn name(self) -> &'static str {
        match self {
            Stamps::Header => "header",
            Stamps::Log => "log",
        }
    }

    /// The one of `name` ([`Self::name`]).
    ///
    /// ```
    /// use manigraph::io::rosmsg::Stamps;
    /// assert_eq!(Stamps::from_name("log"), Some(Stamps::Log));
    /// assert_eq!(Stamps::from_name("bag"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The time of a message whose header says `stamp` (s; `None` without a header), which
    /// the recording logged at `log_time` (s), and whether it is the log time because the
    /// stamp is unset.
    pub(crate) fn time(self, stamp: Option<f64>, log_time: f64) -> (f64, bool) {
        match (self, stamp) {
            (Stamps::Header, Some(t)) if t != 0.0 => (t, false),
            (Stamps::Header, Some(_)) => (log_time, true),
            _ => (log_time, false),
        }
    }
}

/// What to read of a ROS recording's topics: those to read by their definitions, each as
/// a stream of a kind (`--ros-topic TOPIC[=KIND]` on the command line), the time each
/// message is read at, and the fields of joint states read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TopicChoice {
    /// Topic (without its leading `/`) → the kind of its stream.
    pub kinds: BTreeMap<String, StreamKind>,
    /// The time each message of any topic is read at.
    pub stamps: Stamps,
    /// The fields of `sensor_msgs/JointState` messages read ([`super::joint_states`]).
    pub joint_fields: JointFields,
}

impl TopicChoice {
    /// No topic chosen, the header stamps and the joints' positions alone.
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
            && self.stamps == Stamps::Header
            && self.joint_fields == JointFields::POSITIONS
    }

    /// Adds `TOPIC` or `TOPIC=KIND` (a kind's name, [`StreamKind::name`]; `other` if none).
    ///
    /// ```
    /// use manigraph::io::rosmsg::TopicChoice;
    /// use manigraph::signals::StreamKind;
    /// let mut topics = TopicChoice::default();
    /// topics.add("/ft_sensor=wrench")?;
    /// topics.add("imu")?;
    /// assert_eq!(topics.kinds["ft_sensor"], StreamKind::Wrench);
    /// assert_eq!(topics.kinds["imu"], StreamKind::Other);
    /// assert!(topics.add("imu=speed").is_err());
    /// # Ok::<(), String>(())
    /// ```
    pub fn add(&mut self, spec: &str) -> Result<(), String> {
        let (topic, kind) = Self::parse(spec)?;
        self.kinds.insert(topic, kind);
        Ok(())
    }

    /// The topic (without its leading `/`) and the kind `TOPIC` or `TOPIC=KIND` names, as
    /// [`Self::add`] takes it.
    pub fn parse(spec: &str) -> Result<(String, StreamKind), String> {
        let (topic, kind) = match spec.rsplit_once('=') {
            Some((topic, kind)) => (
                topic,
                StreamKind::from_name(kind).ok_or_else(|| {
                    format!(
                        "topic {topic}: `{kind}` is not a stream kind (one of {})",
                        StreamKind::ALL.map(StreamKind::name).join(", ")
                    )
                })?,
            ),
            None => (spec, StreamKind::Other),
        };
        let topic = topic.trim_start_matches('/');
        if topic.is_empty() {
            return Err(format!("`{spec}` names no topic"));
        }
        Ok((topic.to_owned(), kind))
    }
}

/// A chosen topic as it is read: its definition, and its stream once its first message
/// has been read.
#[derive(Debug, Clone)]
pub(crate) struct ChosenTopic {
    definitions: Definitions,
    kind: StreamKind,
    /// The stream, the shape of the first message, which of its numbers the stream takes.
    read: Option<(Stream, Vec<usize>, Vec<usize>)>,
}

impl ChosenTopic {
    /// The topic of `message_type` with the recording's `definition` of it, read as a
    /// stream of `kind`.
    pub(crate) fn new(
        message_type: &str,
        definition: &[u8],
        kind: StreamKind,
    ) -> Result<Self, String> {
        let text = std::str::from_utf8(definition)
            .map_err(|_| format!("the definition of {message_type} is not UTF-8 text"))?;
        Ok(Self {
            definitions: Definitions::parse(message_type, text)?,
            kind,
            read: None,
        })
    }

    /// Whether `other` reads its messages as this one does: the same definitions, the same
    /// kind.
    pub(crate) fn reads_like(&self, other: &ChosenTopic) -> bool {
        self.definitions == other.definitions && self.kind == other.kind
    }

    /// Adds one message, at the time `time` gives its header's stamp (s; `None` for a
    /// message without a header).
    pub(crate) fn add(
        &mut self,
        topic: &str,
        wire: Wire,
        data: &[u8],
        time: impl FnOnce(Option<f64>) -> f64,
    ) -> Result<(), String> {
        let mut names = Vec::new();
        let first = self.read.is_none();
        let decoded = self
            .definitions
            .decode(wire, data, first.then_some(&mut names))?;
        if first {
            let take = picked(self.kind, &names)?;
            let channels = match self.kind {
                StreamKind::Pose | StreamKind::ObjectPose => {
                    ["x", "y", "z", "qw", "qx", "qy", "qz"]
                        .map(str::to_owned)
                        .to_vec()
                }
                _ => take.iter().map(|&i| names[i].clone()).collect(),
            };
            if channels.is_empty() {
                return Err(format!(
                    "{} has no numbers to read as a stream",
                    self.definitions.top
                ));
            }
            let stream = Stream::empty(topic, self.kind, channels);
            self.read = Some((stream, decoded.shape.clone(), take));
        }
        let Some((stream, shape, take)) = self.read.as_mut() else {
            return Ok(());
        };
        if decoded.shape != *shape {
            return Err(format!(
                "its variable-length arrays have lengths {:?} where the first message's had {:?}",
                decoded.shape, shape
            ));
        }
        // The same shape gives the same numbers in the same places.
        let row: Option<Vec<f64>> = take
            .iter()
            .map(|&i| decoded.values.get(i).copied())
            .collect();
        let row = row.ok_or_else(|| "fewer numbers than the first message had".to_owned())?;
        stream.times.push(time(decoded.stamp));
        stream.values.extend(row);
        Ok(())
    }

    /// The stream read (`None` before the first message).
    pub(crate) fn into_stream(self) -> Option<Stream> {
        self.read.map(|(s, _, _)| s)
    }
}

/// Which of a message's numbers (named `names`) a stream of `kind` takes, in its order: a
/// pose's `position.x y z` and `orientation.w x y z` of one sub-message, a wrench's
/// `force.x y z` and `torque.x y z` of one (or all six numbers of a message that has six),
/// any other kind all of them.
fn picked(kind: StreamKind, names: &[String]) -> Result<Vec<usize>, String> {
    let group = |parts: &[&str], what: &str| -> Result<Vec<usize>, String> {
        // The prefixes under which the first part is found.
        let prefixes: Vec<&str> = names
            .iter()
            .filter_map(|n| n.strip_suffix(parts[0]))
            .filter(|p| p.is_empty() || p.ends_with('.'))
            .collect();
        let found: Vec<Vec<usize>> = prefixes
            .iter()
            .filter_map(|p| {
                parts
                    .iter()
                    .map(|part| names.iter().position(|n| *n == format!("{p}{part}")))
                    .collect::<Option<Vec<usize>>>()
            })
            .collect();
        match found.as_slice() {
            [one] => Ok(one.clone()),
            [] => Err(format!("a {what} needs the fields {}", parts.join(", "))),
            _ => Err(format!(
                "a {what}: the fields {} are found under {} prefixes ({})",
                parts.join(", "),
                found.len(),
                prefixes.join(", ")
            )),
        }
    };
    match kind {
        StreamKind::Pose | StreamKind::ObjectPose => group(
            &[
                "position.x",
                "position.y",
                "position.z",
                "orientation.w",
                "orientation.x",
                "orientation.y",
                "orientation.z",
            ],
            "pose",
        ),
        StreamKind::Wrench if names.len() == 6 => Ok((0..6).collect()),
        StreamKind::Wrench => group(
            &[
                "force.x", "force.y", "force.z", "torque.x", "torque.y", "torque.z",
            ],
            "wrench of other than six numbers",
        ),
        _ => Ok((0..names.len()).collect()),
    }
}

/// The error for a chosen topic the recording never had, listing those it has.
pub(crate) fn missing_topic(
    path: &std::path::Path,
    topic: &str,
    topics: &std::collections::BTreeSet<String>,
) -> ReadError {
    ReadError::new(
        path,
        format!(
            "topic /{topic}, chosen to be read, is not in the recording (its topics: {})",
            topics
                .iter()
                .map(|t| format!("/{t}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A custom message with a string and a byte before float64s, so that CDR pads them.
    const DEFINITION: &str = "Header header\nstring label\nuint8 flag\nfloat64[2] xy\n\
        Item[] items\nbool ok\n===\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\n\
        string frame_id\n===\nMSG: pkg/Item\nint16 id\nfloat32 v\n";

    fn ros1_bytes() -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(&1u32.to_le_bytes()); // seq
        b.extend_from_slice(&5u32.to_le_bytes()); // stamp
        b.extend_from_slice(&250_000_000u32.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes()); // frame_id
        b.extend_from_slice(b"w");
        b.extend_from_slice(&3u32.to_le_bytes()); // label
        b.extend_from_slice(b"abc");
        b.push(7); // flag
        b.extend_from_slice(&0.5f64.to_le_bytes());
        b.extend_from_slice(&(-2.0f64).to_le_bytes());
        b.extend_from_slice(&2u32.to_le_bytes()); // items
        for (id, v) in [(-3i16, 1.5f32), (4, 2.5)] {
            b.extend_from_slice(&id.to_le_bytes());
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.push(1); // ok
        b
    }

    #[test]
    fn a_ros1_message_decodes_field_by_field() {
        let d = Definitions::parse("pkg/Custom", DEFINITION).expect("parses");
        let mut names = Vec::new();
        let m = d
            .decode(Wire::Ros1, &ros1_bytes(), Some(&mut names))
            .expect("decodes");
        assert_eq!(m.stamp, Some(5.25));
        assert_eq!(
            names,
            [
                "flag",
                "xy[0]",
                "xy[1]",
                "items[0].id",
                "items[0].v",
                "items[1].id",
                "items[1].v",
                "ok"
            ]
        );
        assert_eq!(m.values, [7.0, 0.5, -2.0, -3.0, 1.5, 4.0, 2.5, 1.0]);
        assert_eq!(m.shape, [2]);
        let b = ros1_bytes();
        assert!(d.decode(Wire::Ros1, &b[..b.len() - 1], None).is_err());
        let mut longer = b.clone();
        longer.push(0);
        assert!(d.decode(Wire::Ros1, &longer, None).is_err());
    }

    #[test]
    fn times_and_durations_keep_their_signs() {
        let d = Definitions::parse("pkg/T", "time t\nduration d\n").expect("parses");
        let mut b = Vec::new();
        b.extend_from_slice(&3_000_000_000u32.to_le_bytes()); // ROS 1 time: unsigned
        b.extend_from_slice(&0u32.to_le_bytes());
        b.extend_from_slice(&(-1i32).to_le_bytes()); // ROS 1 duration: both signed
        b.extend_from_slice(&(-250_000_000i32).to_le_bytes());
        let m = d.decode(Wire::Ros1, &b, None).expect("decodes");
        assert_eq!(m.values, [3e9, -1.25]);
        // CDR: a time's seconds are signed, its nanoseconds not.
        let mut c = vec![0, 1, 0, 0];
        c.extend_from_slice(&(-2i32).to_le_bytes());
        c.extend_from_slice(&500_000_000u32.to_le_bytes());
        c.extend_from_slice(&(-1i32).to_le_bytes());
        c.extend_from_slice(&250_000_000u32.to_le_bytes());
        let m = d.decode(Wire::Cdr, &c, None).expect("decodes");
        assert_eq!(m.values, [-1.5, -0.75]);
    }

    #[test]
    fn big_endian_cdr_is_aligned_and_swapped() {
        let d = Definitions::parse("pkg/B", "uint8 a\nfloat64 b\nint16 c\n").expect("parses");
        let mut c = vec![0, 0, 0, 0, 7];
        c.extend_from_slice(&[0; 7]); // to the float64's 8-byte boundary
        c.extend_from_slice(&(-2.5f64).to_be_bytes());
        c.extend_from_slice(&(-300i16).to_be_bytes());
        let m = d.decode(Wire::Cdr, &c, None).expect("decodes");
        assert_eq!(m.values, [7.0, -2.5, -300.0]);
    }

    #[test]
    fn an_undefined_or_recursive_type_is_refused() {
        let err = Definitions::parse("pkg/A", "B b\n").expect_err("refused");
        assert!(err.contains("pkg/B is used but not defined"), "{err}");
        let err = Definitions::parse("pkg/A", "B b\n===\nMSG: pkg/B\nA a\n").expect_err("refused");
        assert!(err.contains("contains itself"), "{err}");
    }

    #[test]
    fn poses_and_wrenches_take_their_fields_by_name() {
        let names: Vec<String> = [
            "pose.position.x",
            "pose.position.y",
            "pose.position.z",
            "pose.orientation.x",
            "pose.orientation.y",
            "pose.orientation.z",
            "pose.orientation.w",
            "covariance[0]",
        ]
        .map(str::to_owned)
        .to_vec();
        assert_eq!(
            picked(StreamKind::Pose, &names),
            Ok(vec![0, 1, 2, 6, 3, 4, 5])
        );
        assert!(picked(StreamKind::Wrench, &names).is_err());
        assert_eq!(picked(StreamKind::Other, &names).map(|p| p.len()), Ok(8));
    }
}
