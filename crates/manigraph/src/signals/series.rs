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
    /// Standard deviation of each channel; where a channel is constant, empty or varies by
    /// rounding noise only, its stream's largest standard deviation (or 1).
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

    /// The channels `columns` (indices, each below [`Self::dim`]) in that order, with the
    /// same times.
    ///
    /// ```
    /// use manigraph::signals::Series;
    /// let channels = vec!["a".into(), "b".into()];
    /// let s = Series { channels, values: vec![1.0, 2.0, 3.0, 4.0], times: None };
    /// let b = s.select(&[1]);
    /// assert_eq!((b.channels, b.values), (vec!["b".to_string()], vec![2.0, 4.0]));
    /// ```
    pub fn select(&self, columns: &[usize]) -> Series {
        let d = self.dim();
        Series {
            channels: columns.iter().map(|&j| self.channels[j].clone()).collect(),
            values: (0..self.n_obs())
                .flat_map(|i| columns.iter().map(move |&j| self.values[i * d + j]))
                .collect(),
            times: self.times.clone(),
        }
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
            std[j] = var.sqrt();
        }
        // A channel that varies by less than a millionth of the most-varying channel of its
        // stream (the name up to its last `/`), or by less than 10⁻¹² of its own magnitude,
        // carries rounding noise only (a rotation vector's unused components, a resting
        // joint): z-scoring it would blow that noise up to unit variance, so it is scaled as
        // a constant.
        let stream_of = |j: usize| self.channels[j].rsplit_once('/').map(|(s, _)| s);
        for j in 0..d {
            let widest = match stream_of(j) {
                Some(prefix) => (0..d)
                    .filter(|&k| stream_of(k) == Some(prefix))
                    .map(|k| std[k])
                    .fold(0.0, f64::max),
                None => std[j],
            };
            let floor = (1e-6 * widest).max(1e-12 * mean[j].abs()).max(1e-300);
            if std[j].is_nan() || std[j] <= floor {
                std[j] = if widest > 1e-300 { widest } else { 1.0 };
            }
        }
        Standardization { mean, std }
    }

    /// This series with every channel z-scored (NaN stays NaN).
    pub fn standardized(&self) -> Series {
        self.standardized_by(&self.standardization())
    }

    /// This series with every channel z-scored by the means and scales `z`, its own
    /// [`Self::standardization`] (one entry per channel).
    pub(crate) fn standardized_by(&self, z: &Standardization) -> Series {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn two_channel(names: [&str; 2], rounding: f64) -> Series {
        let values = (0..100)
            .flat_map(|i| {
                let t = i as f64 / 100.0;
                [0.1 * t, rounding * ((i * 7919) % 13) as f64]
            })
            .collect();
        Series {
            channels: names.iter().map(|n| n.to_string()).collect(),
            values,
            times: None,
        }
    }

    #[test]
    fn rounding_noise_in_a_stream_is_scaled_as_a_constant() {
        let z = two_channel(["tool/pose/z", "tool/pose/rx"], 1e-18).standardized();
        let widest = (0..100)
            .map(|i| z.values[2 * i + 1].abs())
            .fold(0.0, f64::max);
        assert!(
            widest < 1e-9,
            "rounding noise became {widest} standard deviations"
        );
    }

    #[test]
    fn real_variation_in_a_stream_keeps_its_own_scale() {
        let z = two_channel(["tool/pose/z", "tool/pose/rx"], 1e-4).standardized();
        let var = (0..100).map(|i| z.values[2 * i + 1].powi(2)).sum::<f64>() / 100.0;
        assert!((var - 1.0).abs() < 1e-9, "variance {var}");
    }

    #[test]
    fn channels_of_different_streams_are_scaled_apart() {
        let z = two_channel(["tool/pose/z", "hand/aperture"], 1e-18).standardized();
        let var = (0..100).map(|i| z.values[2 * i + 1].powi(2)).sum::<f64>() / 100.0;
        assert!((var - 1.0).abs() < 1e-6, "variance {var}");
    }
}
