//! Segmentation: Bayesian online changepoint detection over multivariate signals.
//!
//! [`BocpdParams`] → [`Bocpd`] (streaming, [`Bocpd::step`]) → read-outs: the online
//! changepoints ([`Bocpd::online_changepoints`], decided a fixed lag after they happen) and
//! the offline MAP segmentation ([`Bocpd::map_changepoints`], Viterbi over run lengths).
//! [`defaults`] holds the documented default settings used by the command line.

mod bocpd;
pub mod defaults;
mod model;
mod prior;

pub use bocpd::{Bocpd, BocpdParams, Pruning, RunLengthPosterior, map_segmentation};
pub use prior::{Covariance, ModelSpec, Prior, Trend};

/// What can go wrong in segmentation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SegmentError {
    /// A setting is out of range; the message names it.
    #[error("invalid setting: {0}")]
    Setting(String),
    /// A sample has the wrong number of values.
    #[error("a sample has {got} values, the detector expects {expected}")]
    Dimension {
        /// Dimension the detector was built for.
        expected: usize,
        /// Dimension of the sample.
        got: usize,
    },
    /// The data cannot be segmented; the message names the sample.
    #[error("{0}")]
    Data(String),
}
