//! Signals: multi-rate recordings, their alignment on one time base, and the feature series
//! the segmenter reads.
//!
//! A [`Recording`] holds [`Stream`]s, each with its own timestamps and rate (end-effector
//! pose, object pose, tactile electrodes, DC pressure, 2200 Hz vibration, wrench).
//! [`align::Alignment::align`] puts them on one time base as a [`Series`]; vibration enters as log band
//! powers per frame computed from the raw samples ([`vibration`]), orientation as a rotation
//! vector relative to a reference ([`orientation`]), never as raw Euler angles.

pub mod align;
pub mod orientation;
mod recording;
mod series;
pub mod vibration;

pub use recording::{Recording, Stream, StreamKind};
pub use series::{Series, Standardization};
