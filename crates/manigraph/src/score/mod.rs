//! Scores of a segmentation against human annotations: the TCPD F1 and covering metrics
//! (van den Burg & Williams 2020), a runner over a TCPD folder, and the adjusted Rand index
//! for comparing partitions.
//!
//! Changepoints are 0-based indices of the first sample of a new segment.

mod metrics;
mod rand_index;
pub mod tcpd;

pub use metrics::{MARGIN, cover, f1};
pub use rand_index::adjusted_rand_index;
