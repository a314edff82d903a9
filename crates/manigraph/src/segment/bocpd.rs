//! Bayesian online changepoint detection (Adams & MacKay 2007), in log space.
//!
//! Run length convention: after sample `t`, a hypothesis with run length `r` says that the
//! current segment began at sample `t − r`; `r = 0` says sample `t` is the first of a new
//! segment (so changepoints are first samples of segments). With a constant hazard `H = 1/λ`:
//!
//! ```text
//! p(r_t = 0,     y_1:t) = H · p(y_1:t−1) · p₀(y_t)
//! p(r_t = r + 1, y_1:t) = (1 − H) · p(r_{t−1} = r, y_1:t−1) · p(y_t | the run's samples)
//! ```
//!
//! where `p₀` is the prior predictive. Several observation models may be mixed: a new segment
//! picks model m with probability `π_m`, and every (start, model) pair is a hypothesis.

use super::SegmentError;
use super::model::HypothesisBank;
use super::prior::ModelSpec;

/// Drops run-length hypotheses that are unlikely to matter.
///
/// This is an approximation: on many precise channels a hypothesis can fall further behind
/// than `log_ratio` and win later, so the pruned MAP segmentation can differ from the exact
/// one (`scripts/pruning_agreement.sh`; the README's "What pruning costs").
///
/// A hypothesis is dropped when both its log posterior and its Viterbi score are more than
/// `log_ratio` below the best ones and it is at least `min_age` samples old, and the lowest
/// are dropped while more than `max_hypotheses` remain. The newest hypothesis (r = 0), the MAP and the head of the best
/// Viterbi path are always kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pruning {
    /// Log-ratio to the best hypothesis below which a hypothesis is dropped (nats, > 0).
    pub log_ratio: f64,
    /// Hard cap on the number of hypotheses kept (≥ 3).
    pub max_hypotheses: usize,
    /// Hypotheses younger than this many samples are kept whatever their standing (the cap
    /// still applies). A new segment pays for learning its mean, trend and noise in every
    /// channel before its better fit pays back: with many precise channels it falls hundreds
    /// of nats behind first, and a ratio rule alone drops exactly the changepoints that
    /// matter.
    pub min_age: usize,
}

impl Default for Pruning {
    /// `log_ratio = 30` (a ratio of about 1e-13), at most 2000 hypotheses, no minimum age.
    fn default() -> Self {
        Self {
            log_ratio: 30.0,
            max_hypotheses: 2000,
            min_age: 0,
        }
    }
}

/// Settings of a detector: hazard, observation models, pruning and the online decision lag.
#[derive(Debug, Clone, PartialEq)]
pub struct BocpdParams {
    /// Expected segment length λ in samples (the hazard is 1/λ); > 1.
    pub expected_run: f64,
    /// Observation models with their prior weights (normalised internally).
    pub models: Vec<(ModelSpec, f64)>,
    /// Pruning, or `None` for the exact recursion.
    pub pruning: Option<Pruning>,
    /// Lag, in samples, after which the online read-out decides a changepoint.
    pub decision_lag: usize,
}

impl BocpdParams {
    /// One model, exact recursion, a decision lag of 10 samples.
    pub fn new(expected_run: f64, model: ModelSpec) -> Self {
        Self {
            expected_run,
            models: vec![(model, 1.0)],
            pruning: None,
            decision_lag: 10,
        }
    }

    /// These settings with pruning.
    pub fn pruned(mut self, pruning: Pruning) -> Self {
        self.pruning = Some(pruning);
        self
    }

    /// Checks the settings and builds a detector.
    pub fn build(&self) -> Result<Bocpd, SegmentError> {
        Bocpd::new(self)
    }
}

#[derive(Debug, Clone)]
struct Component {
    log_weight: f64,
    bank: HypothesisBank,
    starts: Vec<usize>,
    log_post: Vec<f64>,
    viterbi: Vec<f64>,
    log_pred: Vec<f64>,
    ages: Vec<usize>,
    keep: Vec<bool>,
}

/// Location of one hypothesis: (component, index).
type Slot = (usize, usize);

/// A streaming changepoint detector.
///
/// ```
/// use manigraph::segment::{BocpdParams, ModelSpec, Prior};
/// let prior = Prior::isotropic(1, 1.0, 1.0, 2.0).unwrap();
/// let mut detector = BocpdParams::new(50.0, ModelSpec::full(prior)).build().unwrap();
/// let data: Vec<f64> = (0..100).map(|i| if i < 50 { 0.1 * (i % 3) as f64 } else { 5.0 }).collect();
/// for x in &data {
///     let posterior = detector.step(&[*x]).unwrap();
///     let total: f64 = posterior.log_probs().iter().map(|l| l.exp()).sum();
///     assert!((total - 1.0).abs() < 1e-9);
/// }
/// assert_eq!(detector.map_changepoints(), vec![50]);
/// assert_eq!(detector.online_changepoints(), &[50]);
/// ```
#[derive(Debug, Clone)]
pub struct Bocpd {
    dim: usize,
    log_h: f64,
    log_1mh: f64,
    pruning: Option<Pruning>,
    lag: usize,
    components: Vec<Component>,
    t: usize,
    log_evidence: f64,
    /// `best_predecessor[s]`: start of the best segment before one that begins at `s`.
    best_predecessor: Vec<usize>,
    online: Vec<usize>,
    max_pruned_mass: f64,
    /// The MAP hypothesis and the head of the best Viterbi path after the last step.
    map_slot: Option<Slot>,
    vit_slot: Option<Slot>,
}

/// The log run-length posterior after one step, computed on demand from the detector.
#[derive(Debug, Clone, Copy)]
pub struct RunLengthPosterior<'a> {
    detector: &'a Bocpd,
}

impl RunLengthPosterior<'_> {
    /// `(r, ln p(r))` for every run length with a hypothesis, ascending in r (models summed).
    pub fn entries(&self) -> Vec<(usize, f64)> {
        let now = self.detector.t - 1;
        let mut by_start: Vec<(usize, f64)> = self
            .detector
            .components
            .iter()
            .flat_map(|c| c.starts.iter().copied().zip(c.log_post.iter().copied()))
            .collect();
        by_start.sort_by_key(|e| std::cmp::Reverse(e.0));
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(by_start.len());
        for (start, l) in by_start {
            let r = now - start;
            match out.last_mut() {
                Some(last) if last.0 == r => last.1 = log_sum_exp([last.1, l].into_iter()),
                _ => out.push((r, l)),
            }
        }
        out
    }
    /// Run lengths with a hypothesis, ascending (r = 0 first).
    pub fn run_lengths(&self) -> Vec<usize> {
        self.entries().into_iter().map(|e| e.0).collect()
    }
    /// Log posterior of each run length in [`Self::run_lengths`].
    pub fn log_probs(&self) -> Vec<f64> {
        self.entries().into_iter().map(|e| e.1).collect()
    }
    /// The posterior as a dense vector over r = 0..=t, `−∞` where a hypothesis was pruned.
    pub fn to_dense(&self) -> Vec<f64> {
        let mut out = vec![f64::NEG_INFINITY; self.detector.t];
        for (r, l) in self.entries() {
            out[r] = l;
        }
        out
    }
    /// The most probable run length (of the MAP hypothesis).
    pub fn map_run_length(&self) -> usize {
        self.detector
            .map_start()
            .map_or(0, |s| self.detector.t - 1 - s)
    }
}

fn log_sum_exp(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let max = values.clone().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return max;
    }
    max + values.map(|v| (v - max).exp()).sum::<f64>().ln()
}

impl Bocpd {
    fn new(params: &BocpdParams) -> Result<Self, SegmentError> {
        if !(params.expected_run.is_finite() && params.expected_run > 1.0) {
            return Err(SegmentError::Setting(format!(
                "hazard: the expected segment length must be > 1 sample, got {}",
                params.expected_run
            )));
        }
        let Some((first, _)) = params.models.first() else {
            return Err(SegmentError::Setting(
                "models: at least one model is needed".into(),
            ));
        };
        let dim = first.prior.dim();
        let total: f64 = params.models.iter().map(|(_, w)| *w).sum();
        let mut components = Vec::new();
        for (spec, weight) in &params.models {
            if spec.prior.dim() != dim {
                return Err(SegmentError::Setting(format!(
                    "models: dimensions differ ({} and {dim})",
                    spec.prior.dim()
                )));
            }
            if !(weight.is_finite() && *weight > 0.0) {
                return Err(SegmentError::Setting(format!(
                    "models: weight must be > 0, got {weight}"
                )));
            }
            if let super::Trend::Linear {
                time_scale,
                slope_kappa,
            } = spec.trend
            {
                if !(time_scale > 0.0 && slope_kappa > 0.0) {
                    return Err(SegmentError::Setting(
                        "trend: time_scale and slope_kappa must be > 0".into(),
                    ));
                }
            }
            components.push(Component {
                log_weight: (weight / total).ln(),
                bank: HypothesisBank::new(spec),
                starts: Vec::new(),
                log_post: Vec::new(),
                viterbi: Vec::new(),
                log_pred: Vec::new(),
                ages: Vec::new(),
                keep: Vec::new(),
            });
        }
        if let Some(p) = params.pruning {
            if p.log_ratio.is_nan() || p.log_ratio <= 0.0 || p.max_hypotheses < 3 {
                return Err(SegmentError::Setting(
                    "pruning: log_ratio must be > 0 and max_hypotheses ≥ 3".into(),
                ));
            }
        }
        let h = 1.0 / params.expected_run;
        Ok(Self {
            dim,
            log_h: h.ln(),
            log_1mh: (-h).ln_1p(),
            pruning: params.pruning,
            lag: params.decision_lag,
            components,
            t: 0,
            log_evidence: 0.0,
            best_predecessor: Vec::new(),
            online: Vec::new(),
            max_pruned_mass: 0.0,
            map_slot: None,
            vit_slot: None,
        })
    }

    /// Dimension of the samples.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of samples seen.
    pub fn len(&self) -> usize {
        self.t
    }

    /// Whether no sample has been seen.
    pub fn is_empty(&self) -> bool {
        self.t == 0
    }

    /// Number of live hypotheses over all models.
    pub fn hypotheses(&self) -> usize {
        self.components.iter().map(|c| c.starts.len()).sum()
    }

    /// `ln p(y_1:t)` under the model (exact without pruning).
    pub fn log_evidence(&self) -> f64 {
        self.log_evidence
    }

    /// The largest posterior mass dropped by pruning in one step so far.
    pub fn max_pruned_mass(&self) -> f64 {
        self.max_pruned_mass
    }

    /// Adds one sample and returns the log run-length posterior.
    ///
    /// A sample containing a NaN carries no evidence: the hypotheses age (and a changepoint may
    /// still occur there) but no model is updated.
    pub fn step(&mut self, x: &[f64]) -> Result<RunLengthPosterior<'_>, SegmentError> {
        self.observe(x)?;
        Ok(RunLengthPosterior { detector: self })
    }

    /// Adds one sample, like [`Bocpd::step`], without building the posterior.
    pub fn observe(&mut self, x: &[f64]) -> Result<(), SegmentError> {
        if x.len() != self.dim {
            return Err(SegmentError::Dimension {
                expected: self.dim,
                got: x.len(),
            });
        }
        let t = self.t;
        if let Some(v) = x.iter().find(|v| v.is_infinite()) {
            return Err(SegmentError::Data(format!(
                "sample {t}: value {v} is not finite"
            )));
        }
        let missing = x.iter().any(|v| v.is_nan());
        // The best Viterbi path so far ends in `vit_slot`, normalised to a score of 0.
        self.best_predecessor.push(
            self.vit_slot
                .map_or(0, |(m, i)| self.components[m].starts[i]),
        );
        let (log_h, log_1mh) = if t == 0 {
            (0.0, f64::NEG_INFINITY)
        } else {
            (self.log_h, self.log_1mh)
        };
        let mut lp_max = (f64::NEG_INFINITY, (0, 0));
        let mut v_max = (f64::NEG_INFINITY, (0, 0));
        for (m, c) in self.components.iter_mut().enumerate() {
            c.bank.push_prior();
            c.starts.push(t);
            c.log_post.push(0.0);
            c.viterbi.push(0.0);
            let n = c.starts.len();
            c.log_pred.resize(n, 0.0);
            if missing {
                c.log_pred.fill(0.0);
            } else {
                c.ages.clear();
                c.ages.extend(c.starts.iter().map(|s| t - s));
                c.bank.predict_and_update(x, &c.ages, &mut c.log_pred);
            }
            // The previous posterior is normalised, so p(y_1:t−1) contributes ln 1 = 0; the
            // best Viterbi score before this sample is 0 too.
            let old = n - 1;
            let fresh = log_h + c.log_weight + c.log_pred[old];
            let (post, vit) = (&mut c.log_post[..old], &mut c.viterbi[..old]);
            for (i, ((lp, v), pred)) in post
                .iter_mut()
                .zip(vit.iter_mut())
                .zip(&c.log_pred)
                .enumerate()
            {
                *lp += log_1mh + pred;
                *v += log_1mh + pred;
                if *lp > lp_max.0 {
                    lp_max = (*lp, (m, i));
                }
                if *v > v_max.0 {
                    v_max = (*v, (m, i));
                }
            }
            c.log_post[old] = fresh;
            c.viterbi[old] = fresh;
            if fresh > lp_max.0 {
                lp_max = (fresh, (m, old));
            }
            if fresh > v_max.0 {
                v_max = (fresh, (m, old));
            }
        }
        let sum: f64 = self
            .components
            .iter()
            .flat_map(|c| c.log_post.iter())
            .map(|l| (l - lp_max.0).exp())
            .sum();
        let norm = lp_max.0 + sum.ln();
        if !norm.is_finite() || !v_max.0.is_finite() {
            return Err(SegmentError::Data(format!(
                "sample {t}: the predictive density underflowed under every hypothesis"
            )));
        }
        self.log_evidence += norm;
        for c in &mut self.components {
            c.log_post.iter_mut().for_each(|l| *l -= norm);
            c.viterbi.iter_mut().for_each(|v| *v -= v_max.0);
        }
        self.map_slot = Some(lp_max.1);
        self.vit_slot = Some(v_max.1);
        if self.pruning.is_some() {
            self.prune();
        }
        self.t += 1;
        self.decide_online();
        Ok(())
    }

    fn map_start(&self) -> Option<usize> {
        self.map_slot.map(|(m, i)| self.components[m].starts[i])
    }

    fn best_slot(&self, field: impl Fn(&Component) -> &Vec<f64>) -> Option<Slot> {
        let mut best: Option<(Slot, f64)> = None;
        for (m, c) in self.components.iter().enumerate() {
            for (i, &v) in field(c).iter().enumerate() {
                if best.is_none_or(|(_, b)| v > b) {
                    best = Some(((m, i), v));
                }
            }
        }
        best.map(|(s, _)| s)
    }

    fn prune(&mut self) {
        let Some(pruning) = self.pruning else { return };
        let t = self.t;
        let (map, vit) = (self.map_slot, self.vit_slot);
        let best = map.map_or(0.0, |(m, i)| self.components[m].log_post[i]);
        // A hypothesis's standing: its log-ratio to the best, by filtering posterior or by
        // Viterbi score (normalised to a maximum of 0), whichever is better — so both the
        // posterior and the MAP path keep what they need.
        let standing = |c: &Component, i: usize| (c.log_post[i] - best).max(c.viterbi[i]);
        let young = |start: usize| t - start < pruning.min_age.max(1);
        let protected = |m: usize, i: usize, start: usize| {
            start == t || Some((m, i)) == map || Some((m, i)) == vit
        };
        let mut kept: Vec<f64> = Vec::new();
        for (m, c) in self.components.iter_mut().enumerate() {
            c.keep.clear();
            for i in 0..c.starts.len() {
                let k = standing(c, i) >= -pruning.log_ratio
                    || young(c.starts[i])
                    || protected(m, i, c.starts[i]);
                c.keep.push(k);
                if k {
                    kept.push(standing(c, i));
                }
            }
        }
        if kept.len() > pruning.max_hypotheses {
            // Keep the `max_hypotheses` best standing (plus the protected ones).
            let cut = kept.len() - pruning.max_hypotheses;
            kept.select_nth_unstable_by(cut, |a, b| a.total_cmp(b));
            let threshold = kept[cut];
            for (m, c) in self.components.iter_mut().enumerate() {
                for i in 0..c.keep.len() {
                    if c.keep[i] && standing(c, i) < threshold && !protected(m, i, c.starts[i]) {
                        c.keep[i] = false;
                    }
                }
            }
        }
        let mut dropped = 0.0;
        for c in &mut self.components {
            for (l, k) in c.log_post.iter().zip(&c.keep) {
                if !k {
                    dropped += l.exp();
                }
            }
        }
        if dropped == 0.0 {
            return;
        }
        self.max_pruned_mass = self.max_pruned_mass.max(dropped);
        for c in &mut self.components {
            c.bank.retain(&c.keep);
            let keep = &c.keep;
            let mut idx = 0;
            c.starts.retain(|_| (keep[idx], idx += 1).0);
            idx = 0;
            c.log_post.retain(|_| (keep[idx], idx += 1).0);
            idx = 0;
            c.viterbi.retain(|_| (keep[idx], idx += 1).0);
        }
        let norm = log_sum_exp(
            self.components
                .iter()
                .flat_map(|c| c.log_post.iter().copied()),
        );
        for c in &mut self.components {
            c.log_post.iter_mut().for_each(|l| *l -= norm);
        }
        // Indices moved: find the protected MAP and Viterbi heads again.
        self.map_slot = self.best_slot(|c| &c.log_post);
        self.vit_slot = self.best_slot(|c| &c.viterbi);
    }

    /// Online read-out: a changepoint at `s` is decided at sample `s + lag` if the MAP
    /// hypothesis then says the current segment began exactly `lag` samples ago.
    fn decide_online(&mut self) {
        let Some(start) = self.map_start() else {
            return;
        };
        let now = self.t - 1;
        if start > 0
            && now - start == self.lag
            && self.online.last().is_none_or(|&last| start > last)
        {
            self.online.push(start);
        }
    }

    /// How many samples after a changepoint the online read-out decides it
    /// ([`BocpdParams::decision_lag`]).
    pub fn decision_lag(&self) -> usize {
        self.lag
    }

    /// Changepoints decided online so far, each `decision_lag` samples after it happened.
    pub fn online_changepoints(&self) -> &[usize] {
        &self.online
    }

    /// Online changepoints plus, at the end of a stream, the start of the current MAP
    /// segment when it began too recently to be decided yet.
    pub fn finish_online(&self) -> Vec<usize> {
        let mut out = self.online.clone();
        if let Some(start) = self.map_start() {
            if start > 0 && self.t - 1 - start < self.lag && out.last().is_none_or(|&l| start > l) {
                out.push(start);
            }
        }
        out
    }

    /// The maximum a posteriori segmentation of all samples so far (Viterbi over run
    /// lengths): the first sample of every segment but the first.
    pub fn map_changepoints(&self) -> Vec<usize> {
        let Some((m, i)) = self.vit_slot else {
            return Vec::new();
        };
        let mut start = self.components[m].starts[i];
        let mut out = Vec::new();
        while start > 0 {
            out.push(start);
            start = self.best_predecessor[start];
        }
        out.reverse();
        out
    }
}

/// Runs a detector over every row of `data` (row-major, `dim` columns) and returns the MAP
/// changepoints.
pub fn map_segmentation(
    params: &BocpdParams,
    data: &[f64],
    dim: usize,
) -> Result<Vec<usize>, SegmentError> {
    let mut detector = params.build()?;
    if dim != detector.dim() {
        return Err(SegmentError::Dimension {
            expected: detector.dim(),
            got: dim,
        });
    }
    for row in data.chunks_exact(dim) {
        detector.observe(row)?;
    }
    Ok(detector.map_changepoints())
}
