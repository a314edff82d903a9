//! Documented default settings of the segmenter, and priors set from the data's scale.
//!
//! The data is z-scored per channel first ([`Series::standardized`]), so one setting serves
//! every series. The prior then says: a segment's mean is anywhere within a few standard
//! deviations of the series' mean (κ₀ = 0.1); its noise variance is about 0.3 of the
//! series' variance ([`NoiseEstimate::Global`] × 0.3), weakly held (2 degrees of freedom for
//! one channel); and its covariance is held more firmly the more channels there are
//! ([`SegmentSettings::dof_per_channel`]). These were chosen once, by a grid over global
//! settings on the TCPD series (`examples/tcpd_sweep.rs`), and serve robot recordings too;
//! the difference-based noise estimates are kept as options — they scored worse on TCPD
//! and on the HIRO trials.

use super::{BocpdParams, Covariance, ModelSpec, Prior, Pruning, SegmentError, Trend};
use crate::signals::Series;
use crate::stats::{median_in_place, robust_sd_in_place};

/// Expected segment length: the hazard is its inverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hazard {
    /// In samples.
    Samples(f64),
    /// In seconds, for series with a time base (converted with the median sampling period).
    Seconds(f64),
}

impl Hazard {
    /// Default for series indexed by sample only (TCPD): 30 samples.
    pub const INDEX_DEFAULT: Hazard = Hazard::Samples(30.0);
    /// Default for robot recordings with a time base: 2 seconds per segment.
    pub const TIMED_DEFAULT: Hazard = Hazard::Seconds(2.0);

    /// Parses `"250"` (samples) or `"2.5s"` (seconds).
    ///
    /// ```
    /// use manigraph::segment::defaults::Hazard;
    /// assert_eq!(Hazard::parse("250"), Ok(Hazard::Samples(250.0)));
    /// assert_eq!(Hazard::parse("2.5s"), Ok(Hazard::Seconds(2.5)));
    /// assert!(Hazard::parse("fast").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let (number, seconds) = match t.strip_suffix('s') {
            Some(n) => (n, true),
            None => (t, false),
        };
        let v: f64 = number.trim().parse().map_err(|_| {
            format!("--hazard: expected a number of samples (250) or seconds (2.5s), got {text:?}")
        })?;
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("--hazard: must be > 0, got {text:?}"));
        }
        Ok(if seconds {
            Hazard::Seconds(v)
        } else {
            Hazard::Samples(v)
        })
    }

    /// The expected segment length in samples for `series`.
    pub fn samples(&self, series: &Series) -> Result<f64, SegmentError> {
        match *self {
            Hazard::Samples(n) => Ok(n),
            Hazard::Seconds(s) => {
                let times = series.times.as_ref().ok_or_else(|| {
                    SegmentError::Setting(format!(
                        "hazard: {s} s needs a time base in seconds, and this series has none; give it in samples"
                    ))
                })?;
                let mut periods: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
                if periods.is_empty() {
                    return Err(SegmentError::Setting(
                        "hazard: one sample has no sampling period".into(),
                    ));
                }
                Ok(s / median_in_place(&mut periods))
            }
        }
    }
}

/// Which mean model a segment has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeanModel {
    /// A constant mean per segment.
    Constant,
    /// A linear trend per segment.
    Linear,
    /// Each segment is constant or linear, with equal prior weight.
    Mixed,
}

/// Settings of a segmentation run, turned into [`BocpdParams`] for a given series.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentSettings {
    /// Expected segment length.
    pub hazard: Hazard,
    /// Full or diagonal covariance.
    pub covariance: Covariance,
    /// Constant, linear or mixed mean.
    pub mean: MeanModel,
    /// Prior strength of a segment's mean, in pseudo-samples (on z-scored data).
    pub kappa: f64,
    /// Marginal degrees of freedom of the prior predictive for one channel (d = 1).
    pub marginal_dof: f64,
    /// Extra inverse-Wishart pseudo-samples per channel beyond the first: ν₀ = d − 1 +
    /// `marginal_dof` + `dof_per_channel`·(d − 1). A full covariance has d(d+1)/2 parameters;
    /// without this a new segment in many channels pays so much for re-learning it that
    /// mean shifts go unseen.
    pub dof_per_channel: f64,
    /// How the noise variance of a segment is estimated from the data.
    pub noise: NoiseEstimate,
    /// Multiplier on the noise variance estimate.
    pub noise_scale: f64,
    /// Prior precision of a trend's slope (pseudo-samples), the slope measured per
    /// expected segment length.
    pub slope_kappa: f64,
    /// Pruning of run-length hypotheses; a [`Pruning::min_age`] of 0 becomes a quarter of the
    /// expected segment length.
    pub pruning: Option<Pruning>,
    /// Lag of the online decision, in samples.
    pub decision_lag: usize,
}

impl SegmentSettings {
    /// The default for series without a time base (TCPD).
    pub fn index_default() -> Self {
        Self {
            hazard: Hazard::INDEX_DEFAULT,
            covariance: Covariance::Full,
            mean: MeanModel::Mixed,
            kappa: 0.1,
            marginal_dof: 2.0,
            dof_per_channel: 2.0,
            noise: NoiseEstimate::Global,
            noise_scale: 0.3,
            slope_kappa: 0.01,
            pruning: Some(Pruning::default()),
            decision_lag: 10,
        }
    }

    /// The default for robot recordings with a time base in seconds.
    pub fn timed_default() -> Self {
        Self {
            hazard: Hazard::TIMED_DEFAULT,
            ..Self::index_default()
        }
    }

    /// The default for multi-stream robot recordings with tactile and proprioceptive
    /// streams (MCAP, CSV folders): [`Self::timed_default`] with each channel's noise from
    /// its sample-to-sample differences ([`NoiseEstimate::RobustDifferences`] × 1). Such
    /// channels differ in precision by orders of magnitude (kinematics to 0.1 mm over
    /// metres of travel, electrodes to a count over hundreds), and one share of the
    /// series' variance for all of them hides every change in the precise ones. (On
    /// simulated demonstrations this finds 22 of 24 grasp boundaries against 6 of 24 with
    /// the global noise: `examples/segment_probe.rs` of `manigraph-sim`; on the HIRO
    /// trials, whose commanded poses repeat exactly, it scores worse, so they keep
    /// [`Self::timed_default`].)
    pub fn recording_default() -> Self {
        Self {
            noise: NoiseEstimate::RobustDifferences,
            noise_scale: 1.0,
            ..Self::timed_default()
        }
    }

    /// The default for `series`: [`Self::timed_default`] when it has times, else
    /// [`Self::index_default`].
    pub fn default_for(series: &Series) -> Self {
        if series.times.is_some() {
            Self::timed_default()
        } else {
            Self::index_default()
        }
    }

    /// The inverse-Wishart degrees of freedom ν₀ for `d` channels.
    pub fn prior_dof(&self, d: usize) -> f64 {
        let extra = (d as f64 - 1.0).max(0.0);
        extra + self.marginal_dof + self.dof_per_channel * extra
    }

    /// Detector settings for `series`, which must already be standardised.
    pub fn params_for(&self, series: &Series) -> Result<BocpdParams, SegmentError> {
        let d = series.dim();
        if d == 0 || series.n_obs() == 0 {
            return Err(SegmentError::Data("the series has no samples".into()));
        }
        let expected_run = self.hazard.samples(series)?;
        let noise: Vec<f64> = noise_variance(series, self.noise)
            .into_iter()
            .map(|v| v * self.noise_scale)
            .collect();
        let prior = Prior::with_variances(vec![0.0; d], &noise, self.kappa, self.prior_dof(d))?;
        let constant = ModelSpec {
            prior,
            trend: Trend::Constant,
            covariance: self.covariance,
        };
        let linear = constant.clone().with_trend(Trend::Linear {
            time_scale: expected_run,
            slope_kappa: self.slope_kappa,
        });
        let models = match self.mean {
            MeanModel::Constant => vec![(constant, 1.0)],
            MeanModel::Linear => vec![(linear, 1.0)],
            MeanModel::Mixed => vec![(constant, 1.0), (linear, 1.0)],
        };
        // A minimum age of 0 becomes a quarter of the expected segment length (see Pruning::min_age).
        let pruning = self.pruning.map(|p| Pruning {
            min_age: if p.min_age == 0 {
                (expected_run / 4.0).ceil() as usize
            } else {
                p.min_age
            },
            ..p
        });
        Ok(BocpdParams {
            expected_run,
            models,
            pruning,
            decision_lag: self.decision_lag,
        })
    }
}

/// How a segment's noise variance is estimated from a (z-scored) series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseEstimate {
    /// `(1.4826·MAD(Δx))² / 2` from first differences: a level shift moves one difference,
    /// not their median, so this sees the within-segment noise even in series full of
    /// changepoints; too small where most differences are exactly zero.
    RobustDifferences,
    /// `(1.4826·MAD(Δ²x))² / 6` from second differences: a steady motion (a linear trend)
    /// moves no second difference, so this sees the noise about a trend even in channels
    /// that are in motion most of the time.
    RobustSecondDifferences,
    /// `mean(Δx²) / 2`: includes the jumps, so it errs large.
    Differences,
    /// The series' variance (1 after z-scoring).
    Global,
}

/// Per-channel noise variance of a z-scored series, with a floor of 1e-4 (1 % of the
/// series' standard deviation).
///
/// ```
/// use manigraph::segment::defaults::{NoiseEstimate, noise_variance};
/// use manigraph::signals::Series;
/// use rand::{SeedableRng, rngs::StdRng};
/// use rand_distr::{Distribution, Normal};
/// // A channel swinging all the time (amplitude 1, period 100 samples), noise σ 0.01.
/// let mut rng = StdRng::seed_from_u64(1);
/// let noise = Normal::new(0.0, 0.01).unwrap();
/// let values: Vec<f64> = (0..2000)
///     .map(|i| (i as f64 * std::f64::consts::TAU / 100.0).sin() + noise.sample(&mut rng))
///     .collect();
/// let series = Series { channels: vec!["x".into()], values, times: None }.standardized();
/// let truth = (0.01f64 / std::f64::consts::FRAC_1_SQRT_2).powi(2); // σ² after z-scoring
/// let first = noise_variance(&series, NoiseEstimate::RobustDifferences)[0];
/// let second = noise_variance(&series, NoiseEstimate::RobustSecondDifferences)[0];
/// // The swing's changing velocity moves the first differences, hardly the second.
/// assert!(first > 5.0 * truth, "{first}");
/// assert!((second / truth - 1.0).abs() < 0.25, "{second}");
/// ```
pub fn noise_variance(series: &Series, estimate: NoiseEstimate) -> Vec<f64> {
    let d = series.dim();
    if estimate == NoiseEstimate::Global {
        return vec![1.0; d];
    }
    (0..d)
        .map(|j| {
            let column: Vec<f64> = (0..series.n_obs())
                .map(|i| series.values[i * d + j])
                .filter(|v| !v.is_nan())
                .collect();
            let (mut diffs, per_noise): (Vec<f64>, f64) =
                if estimate == NoiseEstimate::RobustSecondDifferences {
                    // Var(x₂ − 2x₁ + x₀) = 6σ² for white noise.
                    let d2 = column.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]);
                    (d2.collect(), 6.0)
                } else {
                    (column.windows(2).map(|w| w[1] - w[0]).collect(), 2.0)
                };
            if diffs.is_empty() {
                return 1.0;
            }
            if estimate == NoiseEstimate::Differences {
                return (diffs.iter().map(|x| x * x).sum::<f64>() / (2.0 * diffs.len() as f64))
                    .max(1e-4);
            }
            let sigma = robust_sd_in_place(&mut diffs);
            (sigma * sigma / per_noise).max(1e-4)
        })
        .collect()
}
