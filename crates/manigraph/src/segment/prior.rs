//! The Normal-Inverse-Wishart prior of a segment and the observation models built on it.

use super::SegmentError;

/// Normal-Inverse-Wishart prior over a segment's mean (or trend) and covariance.
///
/// A segment's samples are `x = Bᵀ φ(τ) + ε`, `ε ~ N(0, Σ)`, with `Σ ~ IW(Ψ₀, ν₀)` and the
/// coefficients `B | Σ ~ MN(M₀, V₀, Σ)`. For the constant-mean model `φ = [1]`, `M₀ = μ₀ᵀ` and
/// `V₀ = 1/κ₀` (the textbook NIW); the trend model adds a slope row with prior mean zero and
/// precision `slope_kappa` ([`Trend::Linear`]).
///
/// ```
/// use manigraph::segment::Prior;
/// let prior = Prior::isotropic(2, 0.5, 1.0, 4.0).unwrap();
/// assert_eq!(prior.dim(), 2);
/// assert!(Prior::isotropic(2, -1.0, 1.0, 4.0).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Prior {
    mean: Vec<f64>,
    kappa: f64,
    dof: f64,
    scale: Vec<f64>,
}

impl Prior {
    /// A prior from its parameters: location `mean` (μ₀, length d), `kappa` (κ₀ > 0),
    /// degrees of freedom `dof` (ν₀ > d − 1) and `scale` (Ψ₀, d×d row-major, symmetric positive
    /// definite).
    pub fn new(
        mean: Vec<f64>,
        kappa: f64,
        dof: f64,
        scale: Vec<f64>,
    ) -> Result<Self, SegmentError> {
        let d = mean.len();
        if d == 0 {
            return Err(SegmentError::Setting(
                "prior mean: dimension must be at least 1".into(),
            ));
        }
        if mean.iter().any(|m| !m.is_finite()) {
            return Err(SegmentError::Setting(
                "prior mean: values must be finite".into(),
            ));
        }
        if !(kappa.is_finite() && kappa > 0.0) {
            return Err(SegmentError::Setting(format!(
                "prior kappa: must be > 0, got {kappa}"
            )));
        }
        if !(dof.is_finite() && dof > d as f64 - 1.0) {
            return Err(SegmentError::Setting(format!(
                "prior dof: must be > d − 1 = {}, got {dof}",
                d - 1
            )));
        }
        if scale.len() != d * d {
            return Err(SegmentError::Setting(format!(
                "prior scale: expected {d}×{d} = {} entries, got {}",
                d * d,
                scale.len()
            )));
        }
        for i in 0..d {
            for j in 0..i {
                let (a, b) = (scale[i * d + j], scale[j * d + i]);
                if (a - b).abs() > 1e-12 * (a.abs() + b.abs() + 1.0) {
                    return Err(SegmentError::Setting(format!(
                        "prior scale: not symmetric at ({i}, {j})"
                    )));
                }
            }
        }
        let matrix = nalgebra::DMatrix::from_row_slice(d, d, &scale);
        if nalgebra::Cholesky::new(matrix).is_none() {
            return Err(SegmentError::Setting(
                "prior scale: not positive definite".into(),
            ));
        }
        Ok(Self {
            mean,
            kappa,
            dof,
            scale,
        })
    }

    /// A prior centred on `location` in every dimension with scale `Ψ₀ = noise_var · (ν₀ − d + 1) · I`:
    /// the prior predictive of one sample then has per-dimension scale
    /// `noise_var · (κ₀ + 1) / κ₀` and `ν₀ − d + 1` degrees of freedom.
    pub fn isotropic(
        dim: usize,
        noise_var: f64,
        kappa: f64,
        dof: f64,
    ) -> Result<Self, SegmentError> {
        Self::with_variances(vec![0.0; dim], &vec![noise_var; dim], kappa, dof)
    }

    /// Like [`Prior::isotropic`] with a location and a noise variance per dimension.
    pub fn with_variances(
        mean: Vec<f64>,
        noise_vars: &[f64],
        kappa: f64,
        dof: f64,
    ) -> Result<Self, SegmentError> {
        let d = mean.len();
        if noise_vars.len() != d {
            return Err(SegmentError::Setting(format!(
                "prior noise variances: expected {d}, got {}",
                noise_vars.len()
            )));
        }
        if let Some(v) = noise_vars.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(SegmentError::Setting(format!(
                "prior noise variance: must be > 0, got {v}"
            )));
        }
        let marginal_dof = dof - d as f64 + 1.0;
        let mut scale = vec![0.0; d * d];
        for (i, v) in noise_vars.iter().enumerate() {
            scale[i * d + i] = v * marginal_dof.max(f64::MIN_POSITIVE);
        }
        Self::new(mean, kappa, dof, scale)
    }

    /// Dimension d of the observations.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }
    /// Location μ₀.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }
    /// Strength κ₀ of the location, in pseudo-samples.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
    /// Degrees of freedom ν₀ of the inverse-Wishart.
    pub fn dof(&self) -> f64 {
        self.dof
    }
    /// Scale Ψ₀, d×d row-major.
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// The same prior for data mapped by `x ↦ c·x`: location times `c`, scale times `c²`.
    pub fn scaled(&self, c: f64) -> Result<Self, SegmentError> {
        Self::new(
            self.mean.iter().map(|m| m * c).collect(),
            self.kappa,
            self.dof,
            self.scale.iter().map(|s| s * c * c).collect(),
        )
    }
}

/// How a segment's samples depend on the time since the segment began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Trend {
    /// A constant mean per segment (the textbook NIW model).
    Constant,
    /// A mean that moves linearly with the time τ since the segment began (Bayesian linear
    /// regression on `[1, τ / time_scale]`, matrix-normal-inverse-Wishart prior).
    Linear {
        /// Samples per unit of the slope feature.
        time_scale: f64,
        /// Prior precision of the slope, in pseudo-samples (like κ₀ for the mean); the slope's
        /// prior mean is zero.
        slope_kappa: f64,
    },
}

/// Covariance structure of the noise inside a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Covariance {
    /// A full covariance: the exact multivariate Student-t predictive.
    Full,
    /// Independent dimensions: a product of univariate Student-t predictives, each the marginal
    /// of the full model's prior.
    Diagonal,
}

/// One observation model: a trend and a covariance structure under a [`Prior`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSpec {
    /// The prior over the segment's parameters.
    pub prior: Prior,
    /// Constant or linear mean.
    pub trend: Trend,
    /// Full or diagonal covariance.
    pub covariance: Covariance,
}

impl ModelSpec {
    /// The constant-mean model with full covariance.
    pub fn full(prior: Prior) -> Self {
        Self {
            prior,
            trend: Trend::Constant,
            covariance: Covariance::Full,
        }
    }
    /// The constant-mean model with independent dimensions.
    pub fn diagonal(prior: Prior) -> Self {
        Self {
            prior,
            trend: Trend::Constant,
            covariance: Covariance::Diagonal,
        }
    }
    /// This model with a trend.
    pub fn with_trend(mut self, trend: Trend) -> Self {
        self.trend = trend;
        self
    }
    /// The same model for data mapped by `x ↦ c·x`.
    pub fn scaled(&self, c: f64) -> Result<Self, SegmentError> {
        Ok(Self {
            prior: self.prior.scaled(c)?,
            ..self.clone()
        })
    }
}
