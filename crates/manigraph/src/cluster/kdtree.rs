//! The k nearest neighbours of every point, for the sparse affinity ([`super::sparse`]): a
//! k-d tree over the points, one bounded search per point, in up to [`TREE_MAX_DIM`]
//! dimensions; every pair compared beyond.
//!
//! Own code rather than a crate: `kiddo` fixes the dimension at compile time and panics
//! when more points than a bucket holds share a coordinate on a split axis, and identical
//! goals or signatures are ordinary input here. This tree splits at the median *position*
//! of the points sorted along the widest axis, so equal coordinates fall on both sides and
//! a node of identical points is simply a leaf.

use super::sq_dist;
use std::collections::BinaryHeap;

/// Points per leaf at most, unless they all coincide.
const LEAF_SIZE: usize = 16;

/// A neighbour candidate ordered by squared distance, then index: a total order, so the k
/// nearest are one well-defined set whatever order the points are visited in.
#[derive(PartialEq)]
struct Candidate(f64, usize);

impl Eq for Candidate {}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

/// The `k` nearest of a query's candidates so far (a max-heap).
struct Nearest {
    k: usize,
    heap: BinaryHeap<Candidate>,
}

impl Nearest {
    /// Squared distance of the current k-th nearest (∞ while fewer than k).
    fn worst(&self) -> f64 {
        if self.heap.len() < self.k {
            f64::INFINITY
        } else {
            self.heap.peek().map_or(f64::INFINITY, |w| w.0)
        }
    }

    fn offer(&mut self, d: f64, j: usize) {
        let candidate = Candidate(d, j);
        if self.heap.len() < self.k {
            self.heap.push(candidate);
        } else if self.heap.peek().is_some_and(|w| candidate < *w) {
            self.heap.pop();
            self.heap.push(candidate);
        }
    }
}

enum Node {
    /// Points `order[start..end]`.
    Leaf { start: usize, end: usize },
    /// Points of `left` have `coordinate[axis] ≤ value`, those of `right` `≥ value`.
    Split {
        axis: usize,
        value: f64,
        left: usize,
        right: usize,
    },
}

/// A k-d tree over `n × dim` points (row-major), borrowed.
struct KdTree<'a> {
    points: &'a [f64],
    dim: usize,
    order: Vec<usize>,
    nodes: Vec<Node>,
}

impl<'a> KdTree<'a> {
    fn new(points: &'a [f64], dim: usize) -> Self {
        let n = points.len() / dim;
        let mut tree = KdTree {
            points,
            dim,
            order: (0..n).collect(),
            nodes: Vec::new(),
        };
        if n > 0 {
            tree.build(0, n);
        }
        tree
    }

    fn coordinate(&self, i: usize, axis: usize) -> f64 {
        self.points[i * self.dim + axis]
    }

    /// Builds the node over `order[start..end]` and returns its index. Median splits keep
    /// the depth at about log₂(n / [`LEAF_SIZE`]).
    fn build(&mut self, start: usize, end: usize) -> usize {
        let at = self.nodes.len();
        self.nodes.push(Node::Leaf { start, end });
        if end - start <= LEAF_SIZE {
            return at;
        }
        // The axis along which the node's points spread most.
        let (mut axis, mut spread) = (0, 0.0);
        for a in 0..self.dim {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for &i in &self.order[start..end] {
                let x = self.coordinate(i, a);
                lo = lo.min(x);
                hi = hi.max(x);
            }
            if hi - lo > spread {
                (axis, spread) = (a, hi - lo);
            }
        }
        if spread == 0.0 {
            return at; // all the node's points coincide
        }
        let mid = (start + end) / 2;
        let (points, dim) = (self.points, self.dim);
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            points[a * dim + axis].total_cmp(&points[b * dim + axis])
        });
        let value = self.coordinate(self.order[mid], axis);
        let left = self.build(start, mid);
        let right = self.build(mid, end);
        self.nodes[at] = Node::Split {
            axis,
            value,
            left,
            right,
        };
        at
    }

    /// Offers every point of the subtree at `node` that can be among the `k` nearest of
    /// point `query` (itself excluded) to `nearest`.
    fn search(&self, node: usize, query: usize, nearest: &mut Nearest) {
        let dim = self.dim;
        let here = &self.points[query * dim..(query + 1) * dim];
        match self.nodes[node] {
            Node::Leaf { start, end } => {
                for &j in &self.order[start..end] {
                    if j == query {
                        continue;
                    }
                    let d = sq_dist(here, &self.points[j * dim..(j + 1) * dim]);
                    if d <= nearest.worst() {
                        nearest.offer(d, j);
                    }
                }
            }
            Node::Split {
                axis,
                value,
                left,
                right,
            } => {
                let gap = here[axis] - value;
                let (near, far) = if gap < 0.0 {
                    (left, right)
                } else {
                    (right, left)
                };
                self.search(near, query, nearest);
                // The far side lies at least |gap| away; at exactly the k-th distance it may
                // still hold a point of lower index.
                if gap * gap <= nearest.worst() {
                    self.search(far, query, nearest);
                }
            }
        }
    }
}

/// Dimensions up to which [`NeighbourSearch::Auto`] uses the k-d tree. At 10⁴ points of
/// unit Gaussian noise (`cargo bench -p manigraph-bench --bench spectral -- knn/`, two
/// runs) the tree took 0.04–0.09× the time of comparing every pair in 2-D, 0.12–0.18× in
/// 4-D, 0.28–0.33× in 6-D, 0.85–1.0× in 8-D and 1.2–1.4× in 10-D.
pub const TREE_MAX_DIM: usize = 8;

/// How [`nearest_neighbours_by`] searches; every way gives the same lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NeighbourSearch {
    /// The k-d tree up to [`TREE_MAX_DIM`] dimensions, every pair beyond.
    Auto,
    /// A k-d tree: about n·log n in few dimensions.
    KdTree,
    /// Every pair compared: n², the same in any dimension.
    EveryPair,
}

/// Each point's `k` nearest other points (at most n − 1) and their squared distances,
/// nearest first, ties by lower index: exactly the lists a comparison of every pair gives.
/// `points` is `n × dim`, row-major, finite. [`NeighbourSearch::Auto`].
///
/// ```
/// use manigraph::cluster::nearest_neighbours;
/// // Four points on a line; the two nearest of each.
/// let lists = nearest_neighbours(&[0.0, 1.0, 3.0, 3.5], 1, 2);
/// assert_eq!(lists[0], vec![(1, 1.0), (2, 9.0)]);
/// assert_eq!(lists[3], vec![(2, 0.25), (1, 6.25)]);
/// ```
pub fn nearest_neighbours(points: &[f64], dim: usize, k: usize) -> Vec<Vec<(usize, f64)>> {
    nearest_neighbours_by(points, dim, k, NeighbourSearch::Auto)
}

/// [`nearest_neighbours`] by the given search.
pub fn nearest_neighbours_by(
    points: &[f64],
    dim: usize,
    k: usize,
    search: NeighbourSearch,
) -> Vec<Vec<(usize, f64)>> {
    if dim == 0 {
        return Vec::new();
    }
    let n = points.len() / dim;
    let k = k.min(n.saturating_sub(1));
    if k == 0 {
        return vec![Vec::new(); n];
    }
    let tree = match search {
        NeighbourSearch::Auto => dim <= TREE_MAX_DIM,
        NeighbourSearch::KdTree => true,
        NeighbourSearch::EveryPair => false,
    };
    let tree = tree.then(|| KdTree::new(points, dim));
    let row = |i: usize| &points[i * dim..(i + 1) * dim];
    (0..n)
        .map(|i| {
            let mut nearest = Nearest {
                k,
                heap: BinaryHeap::with_capacity(k + 1),
            };
            match &tree {
                Some(tree) => tree.search(0, i, &mut nearest),
                None => {
                    for j in (0..n).filter(|&j| j != i) {
                        let d = sq_dist(row(i), row(j));
                        if d <= nearest.worst() {
                            nearest.offer(d, j);
                        }
                    }
                }
            }
            nearest
                .heap
                .into_sorted_vec()
                .into_iter()
                .map(|Candidate(d, j)| (j, d))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    /// Every pair compared: the lists the tree must give.
    fn every_pair(points: &[f64], dim: usize, k: usize) -> Vec<Vec<(usize, f64)>> {
        let n = points.len() / dim;
        let row = |i: usize| &points[i * dim..(i + 1) * dim];
        (0..n)
            .map(|i| {
                let mut all: Vec<Candidate> = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| Candidate(sq_dist(row(i), row(j)), j))
                    .collect();
                all.sort();
                all.truncate(k);
                all.into_iter().map(|Candidate(d, j)| (j, d)).collect()
            })
            .collect()
    }

    #[test]
    fn the_tree_finds_what_every_pair_finds() {
        let mut rng = StdRng::seed_from_u64(21);
        for (n, dim, k) in [
            (500, 2, 15),
            (300, 3, 7),
            (200, 10, 5),
            (40, 1, 39),
            (5, 2, 9),
        ] {
            let points: Vec<f64> = (0..n * dim).map(|_| rng.random::<f64>()).collect();
            let truth = every_pair(&points, dim, k.min(n - 1));
            for search in [NeighbourSearch::KdTree, NeighbourSearch::EveryPair] {
                assert_eq!(
                    nearest_neighbours_by(&points, dim, k, search),
                    truth,
                    "n {n} dim {dim} k {k} {search:?}"
                );
            }
        }
    }

    #[test]
    fn coinciding_points_and_ties_are_handled() {
        // A grid of integer points, each three times: many equal distances and whole
        // leaves of one point.
        let mut points = Vec::new();
        for _copy in 0..3 {
            for x in 0..12 {
                for y in 0..9 {
                    points.extend([x as f64, y as f64]);
                }
            }
        }
        assert_eq!(
            nearest_neighbours_by(&points, 2, 10, NeighbourSearch::KdTree),
            every_pair(&points, 2, 10)
        );
        // 200 identical points: every other point at distance 0, lowest indices first.
        let same = vec![0.5; 400];
        let lists = nearest_neighbours_by(&same, 2, 4, NeighbourSearch::KdTree);
        assert_eq!(lists[0], vec![(1, 0.0), (2, 0.0), (3, 0.0), (4, 0.0)]);
        assert_eq!(lists[199], vec![(0, 0.0), (1, 0.0), (2, 0.0), (3, 0.0)]);
    }

    #[test]
    fn no_neighbours_for_one_point_or_none_asked() {
        assert_eq!(nearest_neighbours(&[1.0, 2.0], 2, 3), vec![Vec::new()]);
        assert_eq!(nearest_neighbours(&[1.0, 2.0, 3.0], 1, 0).len(), 3);
        assert!(nearest_neighbours(&[], 2, 3).is_empty());
    }
}
