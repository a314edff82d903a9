//! `biotac_sensors/BioTacHand`: the message of the SynTouch BioTac ROS driver (its
//! `biotac_sensors` package), every BioTac on a hand's board in one 10 ms frame. Read in
//! ROS 1 bags, in MCAP files (ROS 1 serialised, or CDR from a ROS 2 port of the package,
//! whose `time` fields are `builtin_interfaces/Time`) and in ROS 2 bags.
//!
//! Each BioTac of the hand gives the four streams of a BioTac, named by its position on the
//! board: `TOPIC/btP/electrodes`, `…/pressure`, `…/temperature`, `…/vibration`, as a
//! `manigraph_msgs/BioTac` gives them ([`super::mcap`]).
//!
//! Times: a frame's electrodes, DC pressure and temperatures are stamped with the message's
//! header, which the driver sets to the frame's end; its 22 AC-pressure samples end there,
//! 1/2200 s apart. The driver's per-channel offsets (`bt_time`) are not used: it computes
//! them from a frame's span taken as seconds plus nanoseconds / 10⁶, which is right within
//! a second and wrong (negative, then cast to unsigned) for every frame that crosses a
//! second boundary.
//!
//! Where the recording carries the message's definition (ROS 1 bags and MCAP files do, and
//! sqlite3 bags since ROS 2 Iron), the definition is checked against the driver's, field by
//! field, so that a fork with other fields is refused by name instead of read as garbage.

use serde::{Deserialize, Serialize};

use super::mcap::{biotac_streams, push_biotac};
use super::rosmsg::Definitions;
use super::rosmsg::Wire;
use super::{ros1, ros2};
use crate::robot::BioTacFrame;
use crate::signals::Stream;

/// The ROS 2 name of the message.
pub const BIOTAC_HAND: &str = "biotac_sensors/msg/BioTacHand";

/// `biotac_sensors/BioTacData`: one BioTac's frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BioTacData {
    /// The sensor's serial number.
    pub bt_serial: String,
    /// Its position on the board (1-based).
    pub bt_position: u16,
    /// DC temperature (counts).
    pub tdc_data: u16,
    /// AC temperature (counts).
    pub tac_data: u16,
    /// DC pressure (counts).
    pub pdc_data: u16,
    /// AC pressure, oldest first (counts).
    pub pac_data: [u16; 22],
    /// Electrode impedances (counts).
    pub electrode_data: [u16; 19],
}

/// `biotac_sensors/BioTacTime`: the frame's span and each channel's offset from its start,
/// with times of type `T`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BioTacTime<T> {
    /// The frame's start (the end of the one before).
    pub frame_start_time: T,
    /// The frame's end.
    pub frame_end_time: T,
    /// DC temperature's offset (ns).
    pub tdc_ns_offset: u32,
    /// AC temperature's offset (ns).
    pub tac_ns_offset: u32,
    /// DC pressure's offset (ns).
    pub pdc_ns_offset: u32,
    /// Each AC-pressure sample's offset (ns).
    pub pac_ns_offset: [u32; 22],
    /// Each electrode's offset (ns).
    pub electrode_ns_offset: [u32; 19],
}

/// `biotac_sensors/BioTacHand`, with a header of type `H` and times of type `T` (ROS 2's
/// by default; ROS 1's in [`Ros1BioTacHand`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BioTacHand<H = ros2::Header, T = ros2::Time> {
    /// Header; the driver stamps it with the frame's end.
    pub header: H,
    /// The hand's name.
    pub hand_id: String,
    /// Each BioTac's frame.
    pub bt_data: Vec<BioTacData>,
    /// The frame's times.
    pub bt_time: BioTacTime<T>,
}

/// The message as ROS 1 lays it out.
pub type Ros1BioTacHand = BioTacHand<ros1::Header, ros1::Time>;

/// The fields of the driver's three messages, their types as [`normal_type`](super::rosmsg::normal_type) writes them.
const DRIVER: [(&str, &[(&str, &str)]); 3] = [
    (
        "biotac_sensors/BioTacHand",
        &[
            ("std_msgs/Header", "header"),
            ("string", "hand_id"),
            ("biotac_sensors/BioTacData[]", "bt_data"),
            ("biotac_sensors/BioTacTime", "bt_time"),
        ],
    ),
    (
        "biotac_sensors/BioTacData",
        &[
            ("string", "bt_serial"),
            ("uint16", "bt_position"),
            ("uint16", "tdc_data"),
            ("uint16", "tac_data"),
            ("uint16", "pdc_data"),
            ("uint16[22]", "pac_data"),
            ("uint16[19]", "electrode_data"),
        ],
    ),
    (
        "biotac_sensors/BioTacTime",
        &[
            ("time", "frame_start_time"),
            ("time", "frame_end_time"),
            ("uint32", "tdc_ns_offset"),
            ("uint32", "tac_ns_offset"),
            ("uint32", "pdc_ns_offset"),
            ("uint32[22]", "pac_ns_offset"),
            ("uint32[19]", "electrode_ns_offset"),
        ],
    ),
];

/// Checks a recording's definition of `biotac_sensors/BioTacHand` against the driver's:
/// the same fields of the same types in the same order in the hand, its BioTacs' data and
/// its times. The error names the first field that differs.
///
/// ```
/// use manigraph::io::biotac_hand::check_definition;
/// let driver = "Header header\nstring hand_id\nBioTacData[] bt_data\nBioTacTime bt_time\n\
///     ===\nMSG: biotac_sensors/BioTacData\nstring bt_serial\nuint16 bt_position\n\
///     uint16 tdc_data\nuint16 tac_data\nuint16 pdc_data\nuint16[22] pac_data\n\
///     uint16[19] electrode_data\n===\nMSG: biotac_sensors/BioTacTime\n\
///     time frame_start_time\ntime frame_end_time\nuint32 tdc_ns_offset\n\
///     uint32 tac_ns_offset\nuint32 pdc_ns_offset\nuint32[22] pac_ns_offset\n\
///     uint32[19] electrode_ns_offset\n===\nMSG: std_msgs/Header\nuint32 seq\ntime stamp\n\
///     string frame_id\n";
/// assert!(check_definition(driver).is_ok());
/// let err = check_definition(&driver.replace("uint16 bt_position", "int8 bt_position"))
///     .unwrap_err();
/// assert!(err.contains("`int8 bt_position` where the driver has `uint16 bt_position`"), "{err}");
/// ```
pub fn check_definition(definition: &str) -> Result<(), String> {
    let found = Definitions::parse(BIOTAC_HAND, definition)?;
    for (name, fields) in DRIVER {
        let short = name.trim_start_matches("biotac_sensors/");
        let Some(theirs) = found.types.get(name) else {
            return Err(format!(
                "the recording's definition of {BIOTAC_HAND} has no {name}, so it is not the \
                 BioTac driver's"
            ));
        };
        let differs = |what: String| {
            Err(format!(
                "the recording's definition of {BIOTAC_HAND} is not the BioTac driver's: \
                 {short} has {what}"
            ))
        };
        for (k, &(ty, field)) in fields.iter().enumerate() {
            match theirs.get(k) {
                Some(f) if f.type_name == ty && f.name == field => {}
                Some(f) => {
                    return differs(format!(
                        "`{} {}` where the driver has `{ty} {field}`",
                        f.type_name, f.name
                    ));
                }
                None => return differs(format!("no `{ty} {field}`")),
            }
        }
        if let Some(f) = theirs.get(fields.len()) {
            return differs(format!(
                "`{} {}` beyond the driver's fields",
                f.type_name, f.name
            ));
        }
    }
    Ok(())
}

/// The stamp (s) and the BioTacs of a message's bytes.
pub(crate) fn decode(encoding: Wire, data: &[u8]) -> Result<(f64, Vec<BioTacData>), String> {
    match encoding {
        Wire::Cdr => {
            let m: BioTacHand = ros2::decode(data)?;
            Ok((m.header.stamp.seconds(), m.bt_data))
        }
        Wire::Ros1 => {
            let m: Ros1BioTacHand = ros1::decode(data)?;
            let header = ros2::Header::try_from(m.header)?;
            Ok((header.stamp.seconds(), m.bt_data))
        }
    }
}

/// Adds one frame of the hand on `topic` at `stamp` to `streams` (the topic's streams so
/// far): each BioTac's four streams, made at its first frame. Two BioTacs at one position
/// are refused.
pub(crate) fn add_frame(
    streams: &mut Vec<Stream>,
    topic: &str,
    stamp: f64,
    biotacs: &[BioTacData],
) -> Result<(), String> {
    for (k, b) in biotacs.iter().enumerate() {
        if biotacs[..k].iter().any(|o| o.bt_position == b.bt_position) {
            return Err(format!(
                "two BioTacs at board position {} in one frame",
                b.bt_position
            ));
        }
    }
    for b in biotacs {
        let prefix = format!("{topic}/bt{}", b.bt_position);
        let electrodes = format!("{prefix}/electrodes");
        let at = match streams.iter().position(|s| s.name == electrodes) {
            Some(at) => at,
            None => {
                streams.extend(biotac_streams(&prefix));
                streams.len() - 4
            }
        };
        let frame = BioTacFrame {
            electrodes: b.electrode_data,
            pdc: b.pdc_data,
            tac: b.tac_data,
            tdc: b.tdc_data,
            pac: b.pac_data,
        };
        push_biotac(&mut streams[at..at + 4], stamp, &frame);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_with_two_biotacs_at_one_position_is_refused() {
        let b = BioTacData {
            bt_serial: String::new(),
            bt_position: 2,
            tdc_data: 0,
            tac_data: 0,
            pdc_data: 0,
            pac_data: [0; 22],
            electrode_data: [0; 19],
        };
        let mut streams = Vec::new();
        let err = add_frame(&mut streams, "hand", 1.0, &[b.clone(), b]).expect_err("refused");
        assert!(err.contains("board position 2"), "{err}");
    }
}
