//! A BioTac-like fingertip sensor: electrodes, DC pressure, 2200 Hz AC pressure.
//!
//! Every output is computed from the physical load on the skin ([`FingertipLoad`]: normal
//! and shear force, contact patch, frictional power of sliding contacts, finger motor
//! speed), after the model in the project's BioTac notes:
//!
//! - `ΔPDC = k_p·F_n`;
//! - electrode `i` changes by `G_i [−A·tanh(a·ΔPDC·g_i/A) + c_far·ΔPDC·(1 − g_i)]` with
//!   `g_i = max_k exp(−|p_i − c_k|²/2σ²)` over points `c_k` of the contact patch (the
//!   notes' point-contact model; a line contact presses every electrode along it), plus a
//!   shear term: electrodes facing the shear direction are pressed;
//! - AC pressure is mid-scale plus a 10 Hz high-pass of the skin load (bursts at contact
//!   onset and release), slip noise whose power grows with the frictional power, and the
//!   finger motor's gear tones (worms ≈ 19 and 26 Hz, pinion mesh ≈ 780 Hz at full speed,
//!   scaling with motor speed);
//! - Gaussian noise, slow thermal drift, 12-bit quantisation.

use nalgebra::Vector3;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, LogNormal, Normal};

use manigraph::robot::{BioTacFrame, ELECTRODES, PAC_PER_FRAME, PAC_RATE};

use crate::scene::Noise;
use crate::world::FingertipLoad;

/// Electrode positions in the sensor frame (mm): +x toward the tip, the pad faces −z.
pub const ELECTRODE_POSITIONS: [[f64; 3]; ELECTRODES] = [
    [0.993, -4.855, -1.116],
    [-2.700, -3.513, -3.670],
    [-6.200, -3.513, -3.670],
    [-8.000, -4.956, -1.116],
    [-10.500, -3.513, -3.670],
    [-13.400, -4.956, -1.116],
    [4.763, 0.0, -2.330],
    [3.031, -1.950, -3.330],
    [3.031, 1.950, -3.330],
    [1.299, 0.0, -4.330],
    [0.993, 4.855, -1.116],
    [-2.700, 3.513, -3.670],
    [-6.200, 3.513, -3.670],
    [-8.000, 4.956, -1.116],
    [-10.500, 3.513, -3.670],
    [-13.400, 4.956, -1.116],
    [-2.800, 0.0, -5.080],
    [-9.800, 0.0, -5.080],
    [-13.600, 0.0, -5.080],
];

/// Outward electrode normals in the sensor frame.
pub const ELECTRODE_NORMALS: [[f64; 3]; ELECTRODES] = [
    [0.196, -0.956, -0.220],
    [0.0, -0.692, -0.722],
    [0.0, -0.692, -0.722],
    [0.0, -0.976, -0.220],
    [0.0, -0.692, -0.722],
    [0.0, -0.976, -0.220],
    [0.5, 0.0, -0.866],
    [0.5, 0.0, -0.866],
    [0.5, 0.0, -0.866],
    [0.5, 0.0, -0.866],
    [0.196, 0.956, -0.220],
    [0.0, 0.692, -0.722],
    [0.0, 0.692, -0.722],
    [0.0, 0.976, -0.220],
    [0.0, 0.692, -0.722],
    [0.0, 0.976, -0.220],
    [0.0, 0.0, -1.0],
    [0.0, 0.0, -1.0],
    [0.0, 0.0, -1.0],
];

/// Constants of the sensor model.
#[derive(Debug, Clone, PartialEq)]
pub struct BioTacModel {
    /// DC pressure sensitivity (counts/N).
    pub pressure_gain: f64,
    /// Saturation of an electrode's drop (counts).
    pub saturation: f64,
    /// Slope of the drop per count of ΔPDC, before saturation.
    pub near_slope: f64,
    /// Rise of distant electrodes per count of ΔPDC.
    pub far_slope: f64,
    /// Width of an electrode's neighbourhood (mm).
    pub sigma: f64,
    /// Electrode response to shear (counts/N).
    pub shear_gain: f64,
    /// AC pressure per newton of skin load change (counts/N).
    pub pac_gain: f64,
    /// Slip noise (counts per √W).
    pub slip_gain: f64,
    /// Motor tones at full speed: (frequency Hz, amplitude counts).
    pub motor_tones: [(f64, f64); 3],
}

impl Default for BioTacModel {
    fn default() -> Self {
        Self {
            pressure_gain: 150.0,
            saturation: 300.0,
            near_slope: 0.8,
            far_slope: 0.2,
            sigma: 2.5,
            shear_gain: 12.0,
            pac_gain: 60.0,
            slip_gain: 120.0,
            motor_tones: [(19.0, 10.0), (26.0, 7.0), (780.0, 22.0)],
        }
    }
}

/// One fingertip sensor with its own rest values, gains, drift and noise.
#[derive(Debug)]
pub struct BioTac {
    model: BioTacModel,
    noise: Noise,
    rest: [f64; ELECTRODES],
    gain: [f64; ELECTRODES],
    drift: [f64; ELECTRODES],
    rest_pdc: f64,
    drift_pdc: f64,
    rest_tac: f64,
    rest_tdc: f64,
    highpass_in: Option<f64>,
    highpass_out: f64,
    phases: [f64; 3],
    rng: StdRng,
}

fn counts(v: f64) -> u16 {
    v.round().clamp(0.0, 4095.0) as u16
}

impl BioTac {
    /// A sensor drawn from `seed`: rest values 2990–3500 counts, gains lognormal(0, 0.3),
    /// DC pressure at rest 2412–2437.
    pub fn new(model: BioTacModel, noise: Noise, seed: u64) -> Self {
        let mut rng = StdRng::seed_from_u64(seed);
        let gains = LogNormal::new(0.0, 0.3).ok();
        let per_second = noise.drift_per_minute / 60.0;
        let mut rest = [0.0; ELECTRODES];
        let mut gain = [0.0; ELECTRODES];
        let mut drift = [0.0; ELECTRODES];
        for i in 0..ELECTRODES {
            rest[i] = rng.random_range(2990.0..3500.0);
            gain[i] = gains.as_ref().map_or(1.0, |g| g.sample(&mut rng));
            drift[i] = rng.random_range(-per_second..=per_second);
        }
        Self {
            rest_pdc: rng.random_range(2412.0..2437.0),
            drift_pdc: rng.random_range(-per_second..=per_second),
            rest_tac: rng.random_range(2020.0..2040.0),
            rest_tdc: rng.random_range(2540.0..2570.0),
            model,
            noise,
            rest,
            gain,
            drift,
            highpass_in: None,
            highpass_out: 0.0,
            phases: [0.0; 3],
            rng,
        }
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            Normal::new(0.0, sigma)
                .map(|n| n.sample(&mut self.rng))
                .unwrap_or(0.0)
        } else {
            0.0
        }
    }

    /// Electrode changes (counts) under `load`.
    pub fn electrode_deltas(&self, load: &FingertipLoad) -> [f64; ELECTRODES] {
        let m = &self.model;
        let mut out = [0.0; ELECTRODES];
        let dpdc = m.pressure_gain * load.normal;
        if let Some((from, to)) = load.patch
            && dpdc > 0.0
        {
            const POINTS: usize = 5;
            let points: [Vector3<f64>; POINTS] =
                std::array::from_fn(|k| from + (to - from) * (k as f64 / (POINTS - 1) as f64));
            for (i, delta) in out.iter_mut().enumerate() {
                let p = Vector3::from(ELECTRODE_POSITIONS[i]);
                // Proximity to the patch: its nearest point. For a point contact this is
                // the notes' g; for a line contact an electrode under any part of the
                // line is pressed, and only those away from all of it rise.
                let g = points
                    .iter()
                    .map(|c| (-(p - c * 1000.0).norm_squared() / (2.0 * m.sigma * m.sigma)).exp())
                    .fold(0.0, f64::max);
                *delta = self.gain[i]
                    * (-m.saturation * (m.near_slope * dpdc * g / m.saturation).tanh()
                        + m.far_slope * dpdc * (1.0 - g));
            }
        }
        for (i, delta) in out.iter_mut().enumerate() {
            let n = ELECTRODE_NORMALS[i];
            *delta -= self.gain[i] * m.shear_gain * (load.shear.x * n[0] + load.shear.y * n[1]);
        }
        out
    }

    /// A frame at time `t` (s) from the loads of the last 10 ms at 1 kHz: `loads[0]` at
    /// `t − 10 ms` to `loads[10]` at `t`.
    pub fn frame(&mut self, t: f64, loads: &[FingertipLoad; 11]) -> BioTacFrame {
        let now = &loads[10];
        let deltas = self.electrode_deltas(now);
        let mut electrodes = [0u16; ELECTRODES];
        for i in 0..ELECTRODES {
            let noise = self.gauss(self.noise.electrode);
            electrodes[i] = counts(self.rest[i] + self.drift[i] * t + deltas[i] + noise);
        }
        let pdc_noise = self.gauss(self.noise.pdc);
        let pdc = counts(
            self.rest_pdc + self.drift_pdc * t + self.model.pressure_gain * now.normal + pdc_noise,
        );
        let tac = counts(self.rest_tac + self.gauss(1.0));
        let tdc = counts(self.rest_tdc + 0.5 * self.drift_pdc * t + self.gauss(0.5));
        let dt = 1.0 / PAC_RATE;
        let rc = 1.0 / (2.0 * std::f64::consts::PI * 10.0);
        let alpha = rc / (rc + dt);
        let mut pac = [0u16; PAC_PER_FRAME];
        for (k, sample) in pac.iter_mut().enumerate() {
            // Time of this sample within the last 10 ms, in physics steps.
            let s = (0.010 - (PAC_PER_FRAME - 1 - k) as f64 * dt) * 1000.0;
            let i = (s.floor() as usize).min(9);
            let frac = s - i as f64;
            let lerp = |f: fn(&FingertipLoad) -> f64| {
                f(&loads[i]) * (1.0 - frac) + f(&loads[i + 1]) * frac
            };
            let skin = lerp(|l| l.normal + l.shear.norm());
            let power = lerp(|l| l.slip_power).max(0.0);
            let motor = lerp(|l| l.motor_speed);
            let x = self.model.pac_gain * skin;
            // The filter starts settled on the first load: a sensor already touching
            // something at power-up shows no burst.
            let previous = self.highpass_in.unwrap_or(x);
            self.highpass_out = alpha * (self.highpass_out + x - previous);
            self.highpass_in = Some(x);
            let mut value = 2048.0 + self.highpass_out;
            value += self.gauss(self.model.slip_gain * power.sqrt());
            for (j, &(freq, amp)) in self.model.motor_tones.iter().enumerate() {
                self.phases[j] = (self.phases[j] + 2.0 * std::f64::consts::PI * freq * motor * dt)
                    % (2.0 * std::f64::consts::PI);
                value += amp * motor * self.phases[j].sin();
            }
            value += self.gauss(self.noise.pac);
            *sample = counts(value);
        }
        BioTacFrame {
            electrodes,
            pdc,
            tac,
            tdc,
            pac,
        }
    }
}
