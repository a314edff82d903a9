//! HIRO snap-assembly trial folders.
//!
//! A trial folder holds `R_Torques.dat` (t Fx Fy Fz Mx My Mz, 200 Hz, end-effector frame)
//! and, in some trials, `R_CartPos.dat` (t x y z roll pitch yaw, fixed-axis
//! `R = Rz(yaw)·Ry(pitch)·Rx(roll)`), on the same timestamps. Fields are separated by any
//! mix of tabs and spaces, trailing separators and a missing final newline are accepted.
//! `R_State.dat` holds the controller's phase labels and is never read here.

use super::{ReadError, check_times, parse_field, read_text};
use crate::signals::orientation::from_fixed_rpy;
use crate::signals::{Recording, Stream, StreamKind};
use std::path::Path;

/// File name of the wrench log.
pub const TORQUES: &str = "R_Torques.dat";
/// File name of the pose log.
pub const CART_POS: &str = "R_CartPos.dat";

/// Rows of a whitespace-separated numeric table with a fixed number of columns.
struct Table {
    rows: Vec<[f64; 7]>,
    lines: Vec<usize>,
}

fn read_table(path: &Path, names: &[&str; 7]) -> Result<Table, ReadError> {
    let text = read_text(path)?;
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for (k, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 7 {
            return Err(ReadError::new(
                path,
                format!(
                    "ragged row: {} fields, expected 7 ({})",
                    fields.len(),
                    names.join(" ")
                ),
            )
            .at_line(k + 1));
        }
        let mut row = [0.0; 7];
        for (j, f) in fields.iter().enumerate() {
            row[j] = parse_field(f).filter(|v| !v.is_nan()).ok_or_else(|| {
                ReadError::new(path, format!("not a number: {f:?}"))
                    .at_line(k + 1)
                    .at_column(j + 1, Some(names[j]))
            })?;
        }
        rows.push(row);
        lines.push(k + 1);
    }
    if rows.is_empty() {
        return Err(ReadError::new(path, "empty file"));
    }
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    check_times(path, &times, (1, "t"), |i| lines[i])?;
    Ok(Table { rows, lines })
}

/// Reads a trial folder into a recording: a wrench stream and, where `R_CartPos.dat`
/// exists, a pose stream (x y z + quaternion w x y z), both on the timestamps the two files
/// share (matched within 0.1 ms).
pub fn read_trial(dir: &Path) -> Result<Recording, ReadError> {
    let torques_path = dir.join(TORQUES);
    if !torques_path.is_file() {
        return Err(ReadError::new(
            dir,
            format!("not a HIRO trial folder: {TORQUES} is missing"),
        ));
    }
    let torques = read_table(&torques_path, &["t", "Fx", "Fy", "Fz", "Mx", "My", "Mz"])?;
    let pos_path = dir.join(CART_POS);
    let pose = if pos_path.is_file() {
        Some(read_table(
            &pos_path,
            &["t", "x", "y", "z", "roll", "pitch", "yaw"],
        )?)
    } else {
        None
    };
    // Inner join on time.
    let mut pairs: Vec<(usize, Option<usize>)> = Vec::new();
    match &pose {
        None => pairs.extend((0..torques.rows.len()).map(|i| (i, None))),
        Some(p) => {
            let mut j = 0;
            for (i, row) in torques.rows.iter().enumerate() {
                while j < p.rows.len() && p.rows[j][0] < row[0] - 1e-4 {
                    j += 1;
                }
                if j < p.rows.len() && (p.rows[j][0] - row[0]).abs() <= 1e-4 {
                    pairs.push((i, Some(j)));
                }
            }
        }
    }
    if pairs.is_empty() {
        let line = pose.as_ref().map_or(1, |p| p.lines[0]);
        return Err(
            ReadError::new(&pos_path, format!("no timestamp in common with {TORQUES}"))
                .at_line(line),
        );
    }
    let times: Vec<f64> = pairs.iter().map(|&(i, _)| torques.rows[i][0]).collect();
    let wrench = Stream {
        name: "wrench".into(),
        kind: StreamKind::Wrench,
        channels: ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
            .map(String::from)
            .to_vec(),
        times: times.clone(),
        values: pairs
            .iter()
            .flat_map(|&(i, _)| torques.rows[i][1..].to_vec())
            .collect(),
    };
    let mut streams = vec![wrench];
    if let Some(p) = &pose {
        let mut values = Vec::with_capacity(pairs.len() * 7);
        for &(_, j) in &pairs {
            let r = p.rows[j.unwrap_or(0)];
            let q = from_fixed_rpy(r[4], r[5], r[6]);
            values.extend_from_slice(&[r[1], r[2], r[3], q.w, q.i, q.j, q.k]);
        }
        streams.push(Stream {
            name: "pose".into(),
            kind: StreamKind::Pose,
            channels: ["x", "y", "z", "qw", "qx", "qy", "qz"]
                .map(String::from)
                .to_vec(),
            times,
            values,
        });
    }
    Ok(Recording { streams })
}
