//! Vibration features: log band power per frame, computed from the raw high-rate samples.
//!
//! Decimating a 2200 Hz vibration signal to 100 Hz would alias or discard exactly the
//! transients that mark contact events. Instead, for each frame time the last
//! [`VibrationFeatures::window`] raw samples are detrended, Hann-windowed and transformed
//! (rustfft), and the mean power in each band becomes `log10(power + 1)`.

use rustfft::{FftPlanner, num_complex::Complex};

/// Settings of the band-power features.
#[derive(Debug, Clone, PartialEq)]
pub struct VibrationFeatures {
    /// Samples per analysis window (ending at the frame time).
    pub window: usize,
    /// Frequency bands (Hz), `[low, high)`.
    pub bands: Vec<(f64, f64)>,
}

impl Default for VibrationFeatures {
    /// 128-sample windows (58 ms at 2200 Hz, 17 Hz bins) and the bands 10–100 Hz (finger
    /// worm-gear tones, contact transients), 100–400 Hz (slip), 400–1040 Hz (pinion mesh,
    /// texture).
    fn default() -> Self {
        Self {
            window: 128,
            bands: vec![(10.0, 100.0), (100.0, 400.0), (400.0, 1040.0)],
        }
    }
}

impl VibrationFeatures {
    /// Channel names of the features of a stream called `name`.
    pub fn channel_names(&self, name: &str) -> Vec<String> {
        self.bands
            .iter()
            .map(|(lo, hi)| format!("{name}/band_{lo:.0}_{hi:.0}Hz"))
            .collect()
    }

    /// Log band powers at each of `frame_times` from raw `samples` taken at `times`
    /// (row-major, `bands.len()` values per frame). Frames whose window is not yet full are NaN.
    ///
    /// ```
    /// use manigraph::signals::vibration::VibrationFeatures;
    /// let rate = 2200.0;
    /// let times: Vec<f64> = (0..2200).map(|i| i as f64 / rate).collect();
    /// // A 780 Hz tone: power lands in the top band only.
    /// let samples: Vec<f64> = times.iter().map(|t| 2048.0 + 50.0 * (2.0 * std::f64::consts::PI * 780.0 * t).sin()).collect();
    /// let f = VibrationFeatures::default().band_powers(&times, &samples, &[0.5]);
    /// assert!(f[2] > f[0] + 2.0 && f[2] > f[1] + 2.0);
    /// ```
    pub fn band_powers(&self, times: &[f64], samples: &[f64], frame_times: &[f64]) -> Vec<f64> {
        let n = self.window.max(4);
        let nb = self.bands.len();
        let mut out = vec![f64::NAN; frame_times.len() * nb];
        if times.len() < n {
            return out;
        }
        let rate = (times.len() - 1) as f64 / (times[times.len() - 1] - times[0]);
        let hann: Vec<f64> = (0..n)
            .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
            .collect();
        let norm: f64 = hann.iter().map(|w| w * w).sum();
        let fft = FftPlanner::new().plan_fft_forward(n);
        let mut buf = vec![Complex::new(0.0, 0.0); n];
        let bins: Vec<(usize, usize)> = self
            .bands
            .iter()
            .map(|&(lo, hi)| {
                let a = ((lo * n as f64 / rate).ceil() as usize).max(1);
                let b = ((hi * n as f64 / rate).ceil() as usize).min(n / 2 + 1);
                (a, b.max(a + 1))
            })
            .collect();
        for (f, &ft) in frame_times.iter().enumerate() {
            // Index one past the last sample at or before the frame time.
            let end = times.partition_point(|&t| t <= ft);
            if end < n {
                continue;
            }
            let window = &samples[end - n..end];
            if window.iter().any(|v| v.is_nan()) {
                continue;
            }
            let mean = window.iter().sum::<f64>() / n as f64;
            for ((b, x), w) in buf.iter_mut().zip(window).zip(&hann) {
                *b = Complex::new((x - mean) * w, 0.0);
            }
            fft.process(&mut buf);
            for (k, &(a, b)) in bins.iter().enumerate() {
                let power: f64 =
                    buf[a..b].iter().map(|c| c.norm_sqr()).sum::<f64>() / ((b - a) as f64 * norm);
                out[f * nb + k] = (power + 1.0).log10();
            }
        }
        out
    }
}
