//! A multivariate series on one time base.

/// Samples on one time base: `n_obs` rows of `dim` values (row-major), optional times in
/// seconds, a name per channel. NaN marks a missing value.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Channel names, one per column.
    pub channels: Vec<String>,
    /// Row-major values, `n_obs × dim`.
    pub values: Vec<f64>,
    /// Time of each row in seconds, when the source has a time base in seconds.
    pub times: Option<Vec<f64>>,
}

/// Per-channel location and scale used to standardise a series.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardization {
    /// Mean of each channel (over its non-missing values).
    pub mean: Vec<f64>,
    /// Standard deviation of each channel; 1 where a channel is constant or empty.
    pub std: Vec<f64>,
}

impl Series {
    /// Number of channels.
    pub fn dim(&self) -> usize {
        self.channels.len()
    }

    /// Number of rows.
    pub fn n_obs(&self) -> usize {
        if self.channels.is_empty() {
            0
        } else {
            self.values.len() / self.channels.len()
        }
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let d = self.dim();
        &self.values[i * d..(i + 1) * d]
    }

    /// Per-channel mean and standard deviation over non-missing values.
    ///
    /// ```
    /// use manigraph::signals::Series;
    /// let s = Series { channels: vec!["a".into()], values: vec![1.0, f64::NAN, 3.0], times: None };
    /// let z = s.standardization();
    /// assert_eq!(z.mean, vec![2.0]);
    /// assert!((z.std[0] - 1.0).abs() < 1e-12);
    /// ```
    pub fn standardization(&self) -> Standardization {
        let d = self.dim();
        let mut mean = vec![0.0; d];
        let mut std = vec![1.0; d];
        for j in 0..d {
            let column = || {
                self.values
                    .iter()
                    .skip(j)
                    .step_by(d.max(1))
                    .filter(|v| !v.is_nan())
            };
            let n = column().count();
            if n == 0 {
                continue;
            }
            let m = column().sum::<f64>() / n as f64;
            let var = column().map(|v| (v - m) * (v - m)).sum::<f64>() / n as f64;
            mean[j] = m;
            if var.sqrt() > 1e-12 * m.abs().max(1e-300) {
                std[j] = var.sqrt();
            }
        }
        Standardization { mean, std }
    }

    /// This series with every channel z-scored (NaN stays NaN).
    pub fn standardized(&self) -> Series {
        let z = self.standardization();
        let d = self.dim();
        let values = self
            .values
            .iter()
            .enumerate()
            .map(|(k, v)| (v - z.mean[k % d]) / z.std[k % d])
            .collect();
        Series {
            channels: self.channels.clone(),
            values,
            times: self.times.clone(),
        }
    }
}
