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
//! and positions without as many names. A message without positions (a driver publishing
//! only efforts or velocities) adds nothing; velocities and efforts are not read.
//!
//! ```
//! use manigraph::io::joint_states::JointTopic;
//!
//! let mut topic = JointTopic::new("joint_states");
//! let names = |n: &[&str]| n.iter().map(|s| s.to_string()).collect::<Vec<_>>();
//! topic.add(0.00, &names(&["shoulder", "elbow"]), &[0.1, 0.2])?;
//! topic.add(0.01, &names(&["finger"]), &[0.04])?;
//! topic.add(0.02, &names(&["elbow", "shoulder"]), &[0.3, 0.4])?;
//! let streams = topic.into_streams();
//! assert_eq!(streams[0].name, "joint_states/shoulder");
//! assert_eq!(streams[0].channels, ["shoulder", "elbow"]);
//! assert_eq!(streams[0].values, [0.1, 0.2, 0.4, 0.3]);
//! assert_eq!(streams[1].name, "joint_states/finger");
//!
//! let mut topic = JointTopic::new("joint_states");
//! topic.add(0.00, &names(&["shoulder", "elbow"]), &[0.1, 0.2])?;
//! let refused = topic.add(0.01, &names(&["elbow", "wrist"]), &[0.3, 0.4]);
//! assert!(refused.is_err_and(|e| e.contains("joint `elbow` is published in two sets")));
//! # Ok::<(), String>(())
//! ```

use crate::signals::{Stream, StreamKind};

/// The JointState messages of one topic, as they are read: a stream per set of joint names.
#[derive(Debug, Clone)]
pub struct JointTopic {
    topic: String,
    sets: Vec<Stream>,
}

impl JointTopic {
    /// No messages yet of `topic` (without its leading `/`).
    pub fn new(topic: &str) -> Self {
        Self {
            topic: topic.to_owned(),
            sets: Vec::new(),
        }
    }

    /// Adds one message at `t` (s): its joints' `names` and `positions`.
    pub fn add(&mut self, t: f64, names: &[String], positions: &[f64]) -> Result<(), String> {
        if positions.is_empty() {
            return Ok(());
        }
        if positions.len() != names.len() {
            return Err(format!(
                "{} positions for {} joint names",
                positions.len(),
                names.len()
            ));
        }
        // A set's messages name its joints in one order, as a driver publishes them.
        if let Some(set) = self.sets.iter_mut().find(|s| s.channels == names) {
            set.times.push(t);
            set.values.extend_from_slice(positions);
            return Ok(());
        }
        if let Some((i, name)) = names
            .iter()
            .enumerate()
            .find(|(i, name)| names[..*i].contains(name))
        {
            return Err(format!("joint `{name}` is named twice (name[{i}])"));
        }
        let set = self
            .sets
            .iter()
            .position(|s| s.channels.contains(&names[0]));
        let Some(set) = set else {
            if let Some(name) = names
                .iter()
                .find(|name| self.sets.iter().any(|s| s.channels.contains(name)))
            {
                return Err(self.two_sets(name, names));
            }
            let mut stream = Stream::empty(&self.topic, StreamKind::Other, names.to_vec());
            stream.times.push(t);
            stream.values.extend_from_slice(positions);
            self.sets.push(stream);
            return Ok(());
        };
        let set_names = &self.sets[set].channels;
        let order: Option<Vec<usize>> = set_names
            .iter()
            .map(|joint| names.iter().position(|n| n == joint))
            .collect();
        match order {
            Some(order) if names.len() == set_names.len() => {
                let stream = &mut self.sets[set];
                stream.times.push(t);
                stream
                    .values
                    .extend(order.into_iter().map(|k| positions[k]));
                Ok(())
            }
            _ => Err(self.two_sets(&names[0], names)),
        }
    }

    /// The error for joint `name`, in `names` and in a set of other joints.
    fn two_sets(&self, name: &String, names: &[String]) -> String {
        let other = self
            .sets
            .iter()
            .find(|s| s.channels.contains(name))
            .map(|s| s.channels.join(", "))
            .unwrap_or_default();
        format!(
            "joint `{name}` is published in two sets of joints, [{other}] and [{}]; each set must be one publisher's",
            names.join(", ")
        )
    }

    /// The streams, a set's in the order its first message came: `TOPIC` for a topic of
    /// one set, `TOPIC/JOINT` (its first joint) for each of several.
    pub fn into_streams(self) -> Vec<Stream> {
        let many = self.sets.len() > 1;
        self.sets
            .into_iter()
            .map(|mut s| {
                if many {
                    s.name = format!("{}/{}", self.topic, s.channels[0]);
                }
                s
            })
            .collect()
    }
}
