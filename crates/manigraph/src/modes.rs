//! Contact modes: clusters of tactile signatures from successful and failed executions
//! (Su et al. 2018, Sec. III-D), and the online test of a new signature against them —
//! which mode it is, or none seen before.
//!
//! Each signature value is centred on its training mean and scaled by its spread over the
//! training signatures, but never by less than a floor at the sensor's noise
//! ([`ModeParams::value_floor`]): a value that hardly varies in any contact state stays
//! small instead of being blown up to the weight of the ones that tell states apart, and
//! a value that swings widely in every state (the pressure's range while the tool is pushed
//! ±5 mm) no longer drowns the small ones that differ between states. (Measured with
//! `manigraph evaluate --task unscrew --seed 2018`, pose errors then confined to one skill:
//! unscaled, the classes recognised at 0.82 overall and the held-out failure found novel
//! 0 of 20 times; scaled, 0.94 and 20 of 20.) The similarity of two is
//! `exp(−|a − b|² / (2σ²))` (the paper's Fig. 7 heat map); modes are spectral clusters
//! ([`crate::cluster`]), their number from the eigengap, of the signatures that have
//! neighbours at the kernel width; the outliers — failures whose contact differs from one
//! execution to the next — form modes among themselves ([`ModeParams::outlier_degree`]).
//! (Measured with `bash scripts/evaluate_seeds.sh 2018 9071 31337`: without that, the peg's
//! signatures left a dozen outliers that took the eigengap's ten modes, 490 of 511 shared
//! one, and 8, 9 and 12 of its 20 failed skills were called failures; with it 19, 17 and
//! 18, the peg's classes at 0.795, 0.813, 0.786 overall instead of 0.585, 0.705, 0.584.)
//! [`Modes::classify`] scores a new signature by its distance to each mode's centre relative
//! to that mode's typical spread; it is *novel* when even its best score exceeds a threshold
//! calibrated on the training signatures, each scored against centres computed without it,
//! so that a chosen share of them (`false_alarm`, default 5 %) would have been called novel.
//! (The manipulation graph's monitor judges by the nearest training signatures instead,
//! [`Modes::nearest_training`]: a mode's members reach where its centre and spread do not.)

use crate::cluster::{ClusterError, Clusters, SpectralParams, neighbour_scale};
use crate::explore::TactileSignature;
use serde::{Deserialize, Serialize};

/// Settings of mode discovery.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeParams {
    /// Spectral clustering of the signatures (default: eigengap up to 10
    /// modes; kernel width the median distance to the ⌈√n⌉-th nearest signature).
    pub clustering: SpectralParams,
    /// Share of training signatures the novelty threshold would call novel (default 0.05).
    pub false_alarm: f64,
    /// Least spread a signature value is scaled by (default 0.1: 10 counts of electrode or
    /// pressure, a tenth of a decade of vibration power — about the sensor's noise).
    pub value_floor: f64,
    /// Least kernel degree of a signature taking part in the spectral clustering (default
    /// 0.5: the similarities to all others sum to at least half that of one identical
    /// neighbour). A signature with less is an outlier at the kernel width — a failure whose
    /// contact varies from one execution to the next, a pose error of another size — and each
    /// would add an eigenvalue near 0 to the Laplacian: a dozen of them exhaust the
    /// eigengap's modes, and the contact states of everything else share one. Outliers
    /// form modes among themselves instead: those within [`OUTLIER_LINK`] kernel widths of
    /// each other (single linkage) are one mode.
    pub outlier_degree: f64,
}

/// Kernel widths within which outlying signatures join one mode (single linkage).
pub const OUTLIER_LINK: f64 = 3.0;

impl Default for ModeParams {
    fn default() -> Self {
        Self {
            clustering: SpectralParams {
                clusters: Clusters::Eigengap { max: 10 },
                ..SpectralParams::default()
            },
            false_alarm: 0.05,
            value_floor: 0.1,
            outlier_degree: 0.5,
        }
    }
}

/// What can go wrong discovering modes.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModeError {
    /// Fewer than two signatures.
    #[error("mode discovery needs at least 2 signatures, got {0}")]
    TooFew(usize),
    /// Signatures of different lengths.
    #[error("signature {index} has {got} values, the first has {expected}")]
    Length {
        /// Which signature.
        index: usize,
        /// Its length.
        got: usize,
        /// The first one's length.
        expected: usize,
    },
    /// A setting is out of range.
    #[error("invalid setting: {0}")]
    Setting(String),
    /// Clustering failed.
    #[error("clustering the signatures: {0}")]
    Cluster(#[from] ClusterError),
}

/// Contact modes learned from signatures. Serialised whole inside
/// `manipulation_graph.json` (docs/manipulation_graph.md), so that a saved graph monitors
/// as the one that was learned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Modes {
    mean: Vec<f64>,
    scale: Vec<f64>,
    bandwidth: f64,
    labels: Vec<usize>,
    centres: Vec<Vec<f64>>,
    spreads: Vec<f64>,
    threshold: f64,
    /// The training signatures, standardised.
    members: Vec<Vec<f64>>,
}

/// The verdict on one signature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Verdict {
    /// The mode it is closest to (relative to each mode's spread).
    pub mode: usize,
    /// Its distance to that mode's centre over the mode's spread.
    pub score: f64,
    /// Whether the score exceeds the calibrated threshold: a contact state never seen.
    pub novel: bool,
}

impl ModeParams {
    /// Discovers the modes of `signatures`.
    ///
    /// ```
    /// use manigraph::explore::TactileSignature;
    /// use manigraph::modes::ModeParams;
    /// // Two contact states, eight executions each, and a little noise.
    /// let sig = |a: f64, b: f64, i: usize| TactileSignature {
    ///     values: vec![a + 0.01 * (i % 3) as f64, b - 0.01 * (i % 2) as f64],
    /// };
    /// let training: Vec<_> = (0..16).map(|i| if i < 8 { sig(0.0, 5.0, i) } else { sig(3.0, 0.0, i) }).collect();
    /// let modes = ModeParams::default().discover(&training).unwrap();
    /// assert_eq!(modes.n_modes(), 2);
    /// let held = modes.classify(&sig(0.0, 5.0, 1));
    /// assert_eq!(held.mode, modes.labels()[0]);
    /// assert!(!held.novel);
    /// assert!(modes.classify(&sig(-3.0, -5.0, 0)).novel);
    /// ```
    pub fn discover(&self, signatures: &[TactileSignature]) -> Result<Modes, ModeError> {
        let n = signatures.len();
        if n < 2 {
            return Err(ModeError::TooFew(n));
        }
        if !(self.false_alarm > 0.0 && self.false_alarm < 1.0) {
            return Err(ModeError::Setting(format!(
                "false_alarm must be in (0, 1), got {}",
                self.false_alarm
            )));
        }
        let dim = signatures[0].values.len();
        if let Some((index, s)) = signatures
            .iter()
            .enumerate()
            .find(|(_, s)| s.values.len() != dim)
        {
            return Err(ModeError::Length {
                index,
                got: s.values.len(),
                expected: dim,
            });
        }
        if !(self.outlier_degree.is_finite() && self.outlier_degree >= 0.0) {
            return Err(ModeError::Setting(format!(
                "outlier_degree must be ≥ 0, got {}",
                self.outlier_degree
            )));
        }
        if !(self.value_floor.is_finite() && self.value_floor > 0.0) {
            return Err(ModeError::Setting(format!(
                "value_floor must be > 0, got {}",
                self.value_floor
            )));
        }
        let (mean, scale) = standardisation(signatures, dim, self.value_floor);
        let z: Vec<Vec<f64>> = signatures
            .iter()
            .map(|s| standardise(&s.values, &mean, &scale))
            .collect();
        let flat: Vec<f64> = z.iter().flatten().copied().collect();
        let mut clustering = self.clustering.clone();
        if clustering.bandwidth.is_none() {
            let m = (n as f64).sqrt().ceil() as usize;
            let width = neighbour_scale(&flat, dim, m);
            clustering.bandwidth = (width > 0.0).then_some(width);
        }
        let bandwidth = clustering.bandwidth.unwrap_or(1.0);
        let (labels, k, k_core) = self.cluster_with_outliers(&clustering, &z, bandwidth)?;
        let members: Vec<Vec<usize>> = (0..k)
            .map(|c| (0..n).filter(|&i| labels[i] == c).collect())
            .collect();
        let centres: Vec<Vec<f64>> = members.iter().map(|m| centre(&z, m, None)).collect();
        // A mode's spread: the median distance of its members to its centre, at least a
        // tenth of the kernel width (a mode of identical signatures still has a scale); a
        // mode of outliers, found alone at the kernel width, has that width as its scale.
        let spreads: Vec<f64> = members
            .iter()
            .zip(&centres)
            .enumerate()
            .map(|(mi, (m, c))| {
                let mut d: Vec<f64> = m.iter().map(|&i| distance(&z[i], c)).collect();
                d.sort_by(f64::total_cmp);
                d.get(d.len() / 2)
                    .copied()
                    .unwrap_or(0.0)
                    .max(if mi < k_core {
                        0.1 * bandwidth
                    } else {
                        bandwidth
                    })
            })
            .collect();
        // Calibration: each training signature against its own mode's centre without it
        // (other modes as they are), best score over modes.
        let scores: Vec<f64> = (0..n)
            .map(|i| {
                (0..k)
                    .map(|c| {
                        let own = labels[i] == c;
                        if own && members[c].len() < 2 {
                            return f64::INFINITY;
                        }
                        let centre_c = if own {
                            centre(&z, &members[c], Some(i))
                        } else {
                            centres[c].clone()
                        };
                        distance(&z[i], &centre_c) / spreads[c]
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let threshold = calibrated_threshold(scores, self.false_alarm);
        Ok(Modes {
            mean,
            scale,
            bandwidth,
            labels,
            centres,
            spreads,
            threshold,
            members: z,
        })
    }

    /// Labels `0..k` of the standardised signatures `z`, `k`, and the number of spectral
    /// clusters among them: first the spectral clusters of the signatures whose kernel
    /// degree reaches [`ModeParams::outlier_degree`], then the outliers' single-linkage
    /// groups at [`OUTLIER_LINK`] kernel widths. Everything is clustered when fewer than
    /// two signatures reach it.
    fn cluster_with_outliers(
        &self,
        clustering: &SpectralParams,
        z: &[Vec<f64>],
        bandwidth: f64,
    ) -> Result<(Vec<usize>, usize, usize), ModeError> {
        let n = z.len();
        let degree: Vec<f64> = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| kernel(&z[i], &z[j], bandwidth))
                    .sum()
            })
            .collect();
        let mut core: Vec<usize> = (0..n)
            .filter(|&i| degree[i] >= self.outlier_degree)
            .collect();
        if core.len() < 2 {
            core = (0..n).collect();
        }
        let dim = z.first().map_or(0, Vec::len);
        let flat: Vec<f64> = core.iter().flat_map(|&i| z[i].iter().copied()).collect();
        let mut clustering = clustering.clone();
        if let Clusters::Eigengap { max } = clustering.clusters {
            clustering.clusters = Clusters::Eigengap {
                max: max.min(core.len()),
            };
        }
        let fit = clustering.fit(&flat, dim)?;
        let mut labels = vec![usize::MAX; n];
        for (&i, &l) in core.iter().zip(fit.labels()) {
            labels[i] = l;
        }
        let k_core = fit.n_clusters();
        let mut k = k_core;
        // Outliers: single linkage, each group a mode.
        let link = OUTLIER_LINK * bandwidth;
        for i in 0..n {
            if labels[i] != usize::MAX {
                continue;
            }
            labels[i] = k;
            let mut stack = vec![i];
            while let Some(a) = stack.pop() {
                for b in 0..n {
                    if labels[b] == usize::MAX && distance(&z[a], &z[b]) < link {
                        labels[b] = k;
                        stack.push(b);
                    }
                }
            }
            k += 1;
        }
        Ok((labels, k, k_core))
    }
}

/// The score that `false_alarm` of `scores` (each a training signature's own, measured
/// without it) exceed: the ⌈(1 − false_alarm)(n + 1)⌉-th smallest; where that one is
/// infinite (signatures with nothing to compare with), the largest finite score, or 1.
pub(crate) fn calibrated_threshold(mut scores: Vec<f64>, false_alarm: f64) -> f64 {
    let n = scores.len();
    if n == 0 {
        return 1.0;
    }
    scores.sort_by(f64::total_cmp);
    let rank = (((1.0 - false_alarm) * (n + 1) as f64).ceil() as usize).clamp(1, n);
    let threshold = scores[rank - 1];
    if threshold.is_finite() {
        threshold
    } else {
        scores
            .iter()
            .copied()
            .filter(|s| s.is_finite())
            .fold(1.0, f64::max)
    }
}

impl Modes {
    /// Checks a deserialised value: every length agrees, every number is finite, scales
    /// and spreads are positive, labels name modes. The error names the field.
    pub(crate) fn check(&self) -> Result<(), (String, String)> {
        let bad = |field: String, problem: String| Err((field, problem));
        let d = self.mean.len();
        if d == 0 {
            return bad("mean".into(), "no values".into());
        }
        let vectors = [
            ("scale", &self.scale),
            ("spreads", &self.spreads),
            ("mean", &self.mean),
        ];
        for (name, v) in vectors {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return bad(name.into(), format!("{x} is not finite"));
            }
        }
        if self.scale.len() != d {
            return bad(
                "scale".into(),
                format!("{} values, mean has {d}", self.scale.len()),
            );
        }
        if let Some(x) = self.scale.iter().chain(&self.spreads).find(|x| **x <= 0.0) {
            return bad("scale, spreads".into(), format!("{x} is not positive"));
        }
        for (name, rows) in [("centres", &self.centres), ("members", &self.members)] {
            for (i, row) in rows.iter().enumerate() {
                if row.len() != d {
                    return bad(
                        format!("{name}[{i}]"),
                        format!("{} values, mean has {d}", row.len()),
                    );
                }
                if let Some(x) = row.iter().find(|x| !x.is_finite()) {
                    return bad(format!("{name}[{i}]"), format!("{x} is not finite"));
                }
            }
        }
        if self.spreads.len() != self.centres.len() {
            return bad(
                "spreads".into(),
                format!(
                    "{} values for {} centres",
                    self.spreads.len(),
                    self.centres.len()
                ),
            );
        }
        if self.labels.len() != self.members.len() {
            return bad(
                "labels".into(),
                format!(
                    "{} labels for {} members",
                    self.labels.len(),
                    self.members.len()
                ),
            );
        }
        if let Some((i, l)) = self
            .labels
            .iter()
            .enumerate()
            .find(|(_, l)| **l >= self.centres.len())
        {
            return bad(
                format!("labels[{i}]"),
                format!("mode {l} of {}", self.centres.len()),
            );
        }
        for (name, x) in [("bandwidth", self.bandwidth), ("threshold", self.threshold)] {
            if !(x.is_finite() && x > 0.0) {
                return bad(name.into(), format!("{x} is not a positive number"));
            }
        }
        Ok(())
    }

    /// Number of modes.
    pub fn n_modes(&self) -> usize {
        self.centres.len()
    }

    /// Length of the signatures the modes were learned from (and classify).
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// The mode of each training signature.
    pub fn labels(&self) -> &[usize] {
        &self.labels
    }

    /// The novelty threshold on the score.
    pub fn threshold(&self) -> f64 {
        self.threshold
    }

    /// The kernel width in standardised units.
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// The training signature nearest to `signature` among `candidates` (indices into the
    /// training signatures, as in [`Modes::labels`]) and its distance, in standardised
    /// units. `None` when there is no candidate or `signature` has another length.
    pub fn nearest_training(
        &self,
        signature: &TactileSignature,
        candidates: &[usize],
    ) -> Option<(usize, f64)> {
        if signature.values.len() != self.mean.len() {
            return None;
        }
        let z = standardise(&signature.values, &self.mean, &self.scale);
        self.nearest_to(&z, candidates.iter().copied())
    }

    /// The distance (standardised units) from `signature` to each of `candidates`
    /// (indices into the training signatures, as in [`Modes::labels`]; one that is none is
    /// infinitely far); `None` when `signature` has another length.
    pub fn distances_to(
        &self,
        signature: &TactileSignature,
        candidates: &[usize],
    ) -> Option<Vec<f64>> {
        if signature.values.len() != self.mean.len() {
            return None;
        }
        let z = standardise(&signature.values, &self.mean, &self.scale);
        Some(
            candidates
                .iter()
                .map(|&j| {
                    self.members
                        .get(j)
                        .map_or(f64::INFINITY, |m| distance(&z, m))
                })
                .collect(),
        )
    }

    /// The training signature nearest to `signature` among all of them, and its distance
    /// (standardised units); `None` when the lengths differ or there is none.
    pub fn nearest_of_all(&self, signature: &TactileSignature) -> Option<(usize, f64)> {
        if signature.values.len() != self.mean.len() {
            return None;
        }
        let z = standardise(&signature.values, &self.mean, &self.scale);
        self.nearest_to(&z, 0..self.members.len())
    }

    /// The nearest other training signature to training signature `i` among `candidates`
    /// and its distance (standardised units); `None` when there is no other.
    pub fn nearest_other(&self, i: usize, candidates: &[usize]) -> Option<(usize, f64)> {
        let z = self.members.get(i)?;
        self.nearest_to(z, candidates.iter().copied().filter(|&j| j != i))
    }

    fn nearest_to(
        &self,
        z: &[f64],
        candidates: impl Iterator<Item = usize>,
    ) -> Option<(usize, f64)> {
        candidates
            .filter_map(|j| self.members.get(j).map(|m| (j, distance(z, m))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The verdict on `signature`: its closest mode and whether it is novel. One call per
    /// executed skill; nothing is re-fitted. A signature of another length is novel.
    pub fn classify(&self, signature: &TactileSignature) -> Verdict {
        if signature.values.len() != self.mean.len() {
            return Verdict {
                mode: 0,
                score: f64::INFINITY,
                novel: true,
            };
        }
        let z = standardise(&signature.values, &self.mean, &self.scale);
        let (mode, score) = self
            .centres
            .iter()
            .zip(&self.spreads)
            .map(|(c, s)| distance(&z, c) / s)
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (m, s)| {
                    if s < best.1 { (m, s) } else { best }
                },
            );
        Verdict {
            mode,
            score,
            novel: score.is_nan() || score > self.threshold,
        }
    }

    /// The similarity matrix (`n × n`, row-major) of `signatures` with the modes' kernel
    /// width: the heat map of the paper's Fig. 7.
    pub fn similarity(&self, signatures: &[TactileSignature]) -> Vec<f64> {
        let z: Vec<Vec<f64>> = signatures
            .iter()
            .map(|s| standardise(&s.values, &self.mean, &self.scale))
            .collect();
        z.iter()
            .flat_map(|a| {
                z.iter().map(move |b| {
                    if a.len() == b.len() {
                        kernel(a, b, self.bandwidth)
                    } else {
                        0.0
                    }
                })
            })
            .collect()
    }
}

/// Per-value mean over the signatures, and spread (standard deviation), at least `floor`.
fn standardisation(
    signatures: &[TactileSignature],
    dim: usize,
    floor: f64,
) -> (Vec<f64>, Vec<f64>) {
    let n = signatures.len() as f64;
    let mean: Vec<f64> = (0..dim)
        .map(|j| signatures.iter().map(|s| s.values[j]).sum::<f64>() / n)
        .collect();
    let scale = (0..dim)
        .map(|j| {
            let var = signatures
                .iter()
                .map(|s| (s.values[j] - mean[j]).powi(2))
                .sum::<f64>()
                / n;
            var.sqrt().max(floor)
        })
        .collect();
    (mean, scale)
}

fn standardise(values: &[f64], mean: &[f64], scale: &[f64]) -> Vec<f64> {
    values
        .iter()
        .zip(mean)
        .zip(scale)
        .map(|((v, m), s)| (v - m) / s)
        .collect()
}

/// The squared-exponential similarity `exp(−|a − b|² / (2σ²))` of two standardised
/// signatures at kernel width `bandwidth` (σ).
fn kernel(a: &[f64], b: &[f64], bandwidth: f64) -> f64 {
    (-distance(a, b).powi(2) / (2.0 * bandwidth * bandwidth)).exp()
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Mean of the points `members` of `z`, leaving out `without` if given.
fn centre(z: &[Vec<f64>], members: &[usize], without: Option<usize>) -> Vec<f64> {
    let dim = z.first().map_or(0, Vec::len);
    let used: Vec<usize> = members
        .iter()
        .copied()
        .filter(|&i| Some(i) != without)
        .collect();
    let mut c = vec![0.0; dim];
    for &i in &used {
        for (a, v) in c.iter_mut().zip(&z[i]) {
            *a += v / used.len() as f64;
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// Two contact states told apart by one quiet value, while another swings widely in
    /// both (a pressure range while the tool is pushed about).
    fn swinging(n: usize) -> (Vec<TactileSignature>, Vec<usize>) {
        let mut x: u64 = 12345;
        let mut draw = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut out = Vec::new();
        let mut truth = Vec::new();
        for i in 0..n {
            let state = i % 2;
            let quiet = 0.6 * state as f64 + 0.02 * draw();
            let values = vec![quiet, 8.0 * draw()];
            out.push(TactileSignature { values });
            truth.push(state);
        }
        (out, truth)
    }

    /// Whether no mode holds signatures of both states.
    fn pure(labels: &[usize], truth: &[usize]) -> bool {
        let mixed = |a: usize, b: usize| labels[a] == labels[b] && truth[a] != truth[b];
        !(0..labels.len()).any(|a| (0..labels.len()).any(|b| mixed(a, b)))
    }

    #[test]
    fn scaling_by_spread_keeps_apart_the_states_a_swinging_value_hides() {
        let (signatures, truth) = swinging(40);
        let scaled = ModeParams::default().discover(&signatures).expect("modes");
        assert!(scaled.n_modes() >= 2);
        assert!(pure(scaled.labels(), &truth), "{:?}", scaled.labels());
        // One common scale for every value (a floor above every spread): the swinging
        // values decide, and the states are lost.
        let unscaled = ModeParams {
            value_floor: 1e6,
            ..ModeParams::default()
        }
        .discover(&signatures)
        .expect("modes");
        assert!(!pure(unscaled.labels(), &truth), "{:?}", unscaled.labels());
    }

    #[test]
    fn bad_settings_are_named() {
        let (signatures, _) = swinging(6);
        for floor in [0.0, -1.0, f64::NAN] {
            let err = ModeParams {
                value_floor: floor,
                ..ModeParams::default()
            }
            .discover(&signatures)
            .expect_err("bad floor");
            assert!(err.to_string().contains("value_floor"), "{err}");
        }
        let err = ModeParams {
            false_alarm: 1.5,
            ..ModeParams::default()
        }
        .discover(&signatures)
        .expect_err("bad share");
        assert!(err.to_string().contains("false_alarm"), "{err}");
        let err = ModeParams {
            outlier_degree: -0.5,
            ..ModeParams::default()
        }
        .discover(&signatures)
        .expect_err("bad degree");
        assert!(err.to_string().contains("outlier_degree"), "{err}");
    }

    /// Two contact states of 20 executions each and 12 failures, each unlike any other.
    fn states_and_outliers() -> Vec<TactileSignature> {
        let mut x: u64 = 777;
        let mut noise = move || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.04
        };
        let mut out = Vec::new();
        for (a, b) in [(0.0, 0.0), (3.0, 0.0)] {
            for _ in 0..20 {
                out.push(TactileSignature {
                    values: vec![a + noise(), b + noise()],
                });
            }
        }
        for i in 0..12 {
            let angle = i as f64 * std::f64::consts::TAU / 12.0;
            out.push(TactileSignature {
                values: vec![1.5 + 8.0 * angle.cos(), 8.0 * angle.sin()],
            });
        }
        out
    }

    #[test]
    fn outliers_do_not_use_up_the_modes_of_the_states() {
        let signatures = states_and_outliers();
        let modes = ModeParams::default().discover(&signatures).expect("modes");
        let labels = modes.labels();
        assert!(labels[..20].iter().all(|&l| l == labels[0]));
        assert!(labels[20..40].iter().all(|&l| l == labels[20]));
        assert_ne!(labels[0], labels[20]);
        // Each outlier is a mode of its own, apart from the states.
        let outliers: BTreeSet<usize> = labels[40..].iter().copied().collect();
        assert_eq!(outliers.len(), 12);
        assert!(!outliers.contains(&labels[0]) && !outliers.contains(&labels[20]));
        // All clustered together, the 14 groups get at most the eigengap's 10 modes: some
        // unlike signatures share one.
        let all_in = ModeParams {
            outlier_degree: 0.0,
            ..ModeParams::default()
        }
        .discover(&signatures)
        .expect("modes");
        assert!(all_in.n_modes() <= 10);
        let groups: BTreeSet<usize> = [0, 20]
            .iter()
            .chain(&(40..52).collect::<Vec<_>>())
            .map(|&i| all_in.labels()[i])
            .collect();
        assert!(groups.len() < 14);
    }
}
