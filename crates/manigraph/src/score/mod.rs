//! Scores of a segmentation against human annotations: the TCPD F1 and covering metrics
//! (van den Burg & Williams 2020), and a runner over a TCPD folder.
//!
//! Changepoints are 0-based indices of the first sample of a new segment.

mod metrics;
pub mod tcpd;

pub use metrics::{MARGIN, cover, f1};
