//! Clustering: spectral clustering (for segment goal poses and, later, tactile signatures)
//! and the k-means++ it runs in the spectral embedding.
//!
//! [`SpectralParams`] → [`SpectralParams::fit`] → [`Spectral`] (labels, number of clusters,
//! kernel width, Laplacian eigenvalues).

mod kdtree;
mod kmeans;
mod lobpcg;
mod sparse;
mod spectral;

pub use kdtree::{NeighbourSearch, TREE_MAX_DIM, nearest_neighbours, nearest_neighbours_by};
pub(crate) use kmeans::lloyd;
pub use kmeans::{KMeans, kmeans};
pub use spectral::{
    Affinity, Clusters, Eigensolver, Embedding, Spectral, SpectralParams, neighbour_scale,
};

/// Squared Euclidean distance.
pub(crate) fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// What can go wrong in clustering.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ClusterError {
    /// No points were given.
    #[error("no points to cluster")]
    Empty,
    /// The points' buffer is not a whole number of rows.
    #[error("{len} values do not make rows of {dim}")]
    Ragged {
        /// Buffer length.
        len: usize,
        /// Row length.
        dim: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {0} has a value that is not finite")]
    NonFinite(usize),
    /// More clusters were asked for than there are points.
    #[error("n_clusters = {asked} but there are only {points} points")]
    TooManyClusters {
        /// Clusters asked for.
        asked: usize,
        /// Points given.
        points: usize,
    },
    /// A setting is out of range; the message names it.
    #[error("invalid setting: {0}")]
    Setting(String),
}
