//! `sensor_msgs/JointState` topics as robots publish them: often by more than one driver.
//! An arm's driver and a gripper's both publish on `/joint_states`, each a message of its
//! own joints (Baxter's `/robot/joint_states` alternates the body's and each gripper's),
//! and a dual-arm robot's two drivers publish six joints each. Read as one stream, their
//! positions would be mixed row by row.
//!
//! So a topic gives a stream per set of joint names, its channels the joints in the order
//! of the set's first message, later messages of the set reordered by name. A topic of one
//! set is the stream `TOPIC`, as ever; of several, `TOPIC/JOINT` each, JOINT the first
//! joint of its set. Refused, naming the joint: a joint in two sets (one publisher's
//! message of some of its joints, another's of others), a joint named twice in a message,
//! and positions without as many names.
//!
//! Positions are read; velocities and efforts where [`JointFields`] asks for them (joint
//! torques are what a robot without a wrist force sensor feels contact by), as the streams
//! `SET/velocity` and `SET/effort` beside the positions' `SET`. A message adds a row to the
//! stream of each field it fills; an empty field (a driver publishing only efforts) adds
//! none.
//!
//! ```
//! use manigraph::io::joint_states::{JointFields, JointTopic};
//!
//! let mut topic = JointTopic::new("joint_states", JointFields::POSITIONS);
//! let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
//! topic.add(0.00, &names(&["shoulder", "elbow"]), [&[0.1, 0.2], &[], &[]])?;
//! topic.add(0.01, &names(&["finger"]), [&[0.04], &[], &[]])?;
//! topic.add(0.02, &names(&["elbow", "shoulder"]), [&[0.3, 0.4], &[], &[]])?;
//! let streams = topic.into_streams();
//! assert_eq!(streams[0].name, "joint_states/shoulder");
//! assert_eq!(streams[0].channels, ["shoulder", "elbow"]);
//! assert_eq!(streams[0].values, [0.1, 0.2, 0.4, 0.3]);
//! assert_eq!(streams[1].name, "joint_states/finger");
//!
//! let mut topic = JointTopic::new("joint_states", JointFields::POSITIONS);
//! topic.add(0.00, &names(&["shoulder", "elbow"]), [&[0.1, 0.2], &[], &[]])?;
//! let refused = topic.add(0.01, &names(&["elbow", "wrist"]), [&[0.3, 0.4], &[], &[]]);
//! assert!(refused.is_err_and(|e| e.contains("joint `elbow` is published in two sets")));
//!
//! let mut topic = JointTopic::new("joint_states", JointFields::ALL);
//! topic.add(0.00, &names(&["shoulder", "elbow"]), [&[0.1, 0.2], &[], &[]])?;
//! topic.add(0.01, &names(&["shoulder", "elbow"]), [&[], &[], &[-1.5, 0.5]])?;
//! let streams = topic.into_streams();
//! assert_eq!(streams[1].name, "joint_states/effort");
//! assert_eq!((streams[1].times.as_slice(), streams[1].values.as_slice()), (&[0.01][..], &[-1.5, 0.5][..]));
//! # Ok::<(), String>(())
//! ```

use crate::signals::{Stream, StreamKind};

/// Which fields of a JointState are read: positions always (`--joint-fields` on the
/// command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointFields {
    /// Velocities too.
    pub velocity: bool,
    /// Efforts too.
    pub effort: bool,
}

impl Default for JointFields {
    fn default() -> Self {
        Self::POSITIONS
    }
}

impl JointFields {
    /// Positions alone.
    pub const POSITIONS: JointFields = JointFields {
        velocity: false,
        effort: false,
    };
    /// Positions, velocities and efforts.
    pub const ALL: JointFields = JointFields {
        velocity: true,
        effort: true,
    };
    /// The fields' names, in a message's order.
    pub const NAMES: [&'static str; 3] = ["position", "velocity", "effort"];

    /// The fields a comma-separated list of [`Self::NAMES`] names (`position` may be left out).
    ///
    /// ```
    /// use manigraph::io::joint_states::JointFields;
    /// assert_eq!(JointFields::parse("position,effort")?.effort, true);
    /// assert!(JointFields::parse("torque").is_err());
    /// # Ok::<(), String>(())
    /// ```
    pub fn parse(list: &str) -> Result<Self, String> {
        let mut fields = Self::POSITIONS;
        for name in list.split(',').map(str::trim) {
            match name {
                "position" => {}
                "velocity" => fields.velocity = true,
                "effort" => fields.effort = true,
                other => {
                    return Err(format!(
                        "`{other}` is not a JointState field (one of {})",
                        Self::NAMES.join(", ")
                    ));
                }
            }
        }
        Ok(fields)
    }

    fn reads(self, field: usize) -> bool {
        [true, self.velocity, self.effort][field]
    }
}

/// The streams of one set of joints: positions, velocities, efforts, each once its first
/// row comes.
#[derive(Debug, Clone)]
struct JointSet {
    names: Vec<String>,
    fields: [Option<Stream>; 3],
}

/// The JointState messages of one topic, as they are read: a stream per set of joint names
/// and field read.
#[derive(Debug, Clone)]
pub struct JointTopic {
    topic: String,
    fields: JointFields,
    sets: Vec<JointSet>,
}

impl JointTopic {
    /// No messages yet of `topic` (without its leading `/`), `fields` to be read.
    pub fn new(topic: &str, fields: JointFields) -> Self {
        Self {
            topic: topic.to_owned(),
            fields,
            sets: Vec::new(),
        }
    }

    /// Adds one message at `t` (s): its joints' `names` and its positions, velocities and
    /// efforts (each empty or one per name).
    pub fn add(&mut self, t: f64, names: &[String], values: [&[f64]; 3]) -> Result<(), String> {
        // The fields read that the message fills; no allocation, as this runs per message.
        let fields = self.fields;
        let read = move |f: &usize| fields.reads(*f) && !values[*f].is_empty();
        if !(0..3).any(|f| read(&f)) {
            return Ok(());
        }
        for f in (0..3).filter(read) {
            if values[f].len() != names.len() {
                return Err(format!(
                    "{} {} for {} joint names",
                    values[f].len(),
                    ["positions", "velocities", "efforts"][f],
                    names.len()
                ));
            }
        }
        let (set, order) = self.set_of(names)?;
        let set = &mut self.sets[set];
        for f in (0..3).filter(read) {
            let stream = set.fields[f].get_or_insert_with(|| {
                Stream::empty(&self.topic, StreamKind::Other, set.names.clone())
            });
            stream.times.push(t);
            match &order {
                None => stream.values.extend_from_slice(values[f]),
                Some(order) => stream.values.extend(order.iter().map(|&k| values[f][k])),
            }
        }
        Ok(())
    }

    /// The set of `names` (made if new), and where its joints are in `names` if they come
    /// in another order.
    fn set_of(&mut self, names: &[String]) -> Result<(usize, Option<Vec<usize>>), String> {
        // A set's messages name its joints in one order, as a driver publishes them.
        if let Some(set) = self.sets.iter().position(|s| s.names == names) {
            return Ok((set, None));
        }
        if let Some((i, name)) = names
            .iter()
            .enumerate()
            .find(|(i, name)| names[..*i].contains(name))
        {
            return Err(format!("joint `{name}` is named twice (name[{i}])"));
        }
        let Some(set) = self.sets.iter().position(|s| s.names.contains(&names[0])) else {
            if let Some(name) = names
                .iter()
                .find(|name| self.sets.iter().any(|s| s.names.contains(name)))
            {
                return Err(self.two_sets(name, names));
            }
            self.sets.push(JointSet {
                names: names.to_vec(),
                fields: [None, None, None],
            });
            return Ok((self.sets.len() - 1, None));
        };
        let set_names = &self.sets[set].names;
        let order: Option<Vec<usize>> = set_names
            .iter()
            .map(|joint| names.iter().position(|n| n == joint))
            .collect();
        match order {
            Some(order) if names.len() == set_names.len() => Ok((set, Some(order))),
            _ => Err(self.two_sets(&names[0], names)),
        }
    }

    /// The error for joint `name`, in `names` and in a set of other joints.
    fn two_sets(&self, name: &String, names: &[String]) -> String {
        let other = self
            .sets
            .iter()
            .find(|s| s.names.contains(name))
            .map(|s| s.names.join(", "))
            .unwrap_or_default();
        format!(
            "joint `{name}` is published in two sets of joints, [{other}] and [{}]; each set must be one publisher's",
            names.join(", ")
        )
    }

    /// The streams, a set's in the order its first message came, each set's positions
    /// (`TOPIC` for a topic of one set, `TOPIC/JOINT` (its first joint) for each of
    /// several), then its velocities and efforts (`…/velocity`, `…/effort`).
    pub fn into_streams(self) -> Vec<Stream> {
        self.into_fields().into_iter().map(|(_, s)| s).collect()
    }

    /// As [`Self::into_streams`], each stream with the field it holds (an index into
    /// [`JointFields::NAMES`]: 0 for positions).
    pub fn into_fields(self) -> Vec<(usize, Stream)> {
        let many = self.sets.len() > 1;
        let mut out = Vec::new();
        for set in self.sets {
            let name = if many {
                format!("{}/{}", self.topic, set.names[0])
            } else {
                self.topic.clone()
            };
            for (f, stream) in set.fields.into_iter().enumerate() {
                if let Some(mut stream) = stream {
                    stream.name = match f {
                        0 => name.clone(),
                        _ => format!("{name}/{}", JointFields::NAMES[f]),
                    };
                    out.push((f, stream));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn a_field_read_must_have_a_value_per_joint_and_one_not_read_need_not() {
        let mut topic = JointTopic::new("j", JointFields::POSITIONS);
        // Velocities are not read: their length does not matter.
        topic
            .add(0.0, &names(&["a", "b"]), [&[1.0, 2.0], &[1.0], &[]])
            .expect("reads");
        let mut topic = JointTopic::new("j", JointFields::ALL);
        let err = topic
            .add(0.0, &names(&["a", "b"]), [&[1.0, 2.0], &[1.0], &[]])
            .expect_err("refused");
        assert_eq!(err, "1 velocities for 2 joint names");
        // Efforts reordered by name with the positions.
        topic
            .add(0.0, &names(&["a", "b"]), [&[1.0, 2.0], &[], &[3.0, 4.0]])
            .expect("reads");
        topic
            .add(0.1, &names(&["b", "a"]), [&[], &[], &[5.0, 6.0]])
            .expect("reads");
        let streams = topic.into_streams();
        assert_eq!(streams.len(), 2);
        assert_eq!(streams[0].times, [0.0]);
        assert_eq!(streams[1].name, "j/effort");
        assert_eq!(streams[1].values, [3.0, 4.0, 6.0, 5.0]);
    }
}
