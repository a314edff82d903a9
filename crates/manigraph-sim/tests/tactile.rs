//! The BioTac model against the facts of the project's BioTac notes.

use manigraph::robot::{BioTacFrame, PAC_PER_FRAME, PAC_RATE};
use manigraph::signals::vibration::VibrationFeatures;
use manigraph_sim::biotac::{BioTac, BioTacModel, ELECTRODE_POSITIONS};
use manigraph_sim::scene::Noise;
use manigraph_sim::world::FingertipLoad;
use nalgebra::{Vector2, Vector3};

fn sensor(seed: u64) -> BioTac {
    BioTac::new(BioTacModel::default(), Noise::default(), seed)
}

/// Frames under a constant load.
fn frames(sensor: &mut BioTac, load: FingertipLoad, n: usize, t0: f64) -> Vec<BioTacFrame> {
    (0..n)
        .map(|i| sensor.frame(t0 + 0.01 * i as f64, &[load; 11]))
        .collect()
}

fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// A point contact at electrode `e`'s place on the skin (1-based), pressed with `force`.
fn press_at(e: usize, force: f64) -> FingertipLoad {
    let p = ELECTRODE_POSITIONS[e - 1];
    let point = Vector3::new(p[0], p[1], p[2]) * 1e-3;
    FingertipLoad {
        normal: force,
        patch: Some((point, point)),
        ..FingertipLoad::default()
    }
}

#[test]
fn resting_values_and_noise_match_a_real_biotac() {
    let mut s = sensor(3);
    let rest = frames(&mut s, FingertipLoad::default(), 500, 0.0);
    for e in 0..19 {
        let v: Vec<f64> = rest.iter().map(|f| f64::from(f.electrodes[e])).collect();
        let (mean, std) = mean_std(&v);
        assert!(
            (2990.0..=3500.0).contains(&mean),
            "electrode {} rests at {mean}",
            e + 1
        );
        assert!(
            (0.3..0.8).contains(&std),
            "electrode {} noise σ {std}",
            e + 1
        );
    }
    let pdc: Vec<f64> = rest.iter().map(|f| f64::from(f.pdc)).collect();
    let (mean, std) = mean_std(&pdc);
    assert!(
        (2405.0..2445.0).contains(&mean) && std < 0.8,
        "PDC {mean} ± {std}"
    );
    let pac: Vec<f64> = rest
        .iter()
        .flat_map(|f| f.pac.iter().map(|&v| f64::from(v)))
        .collect();
    let (mean, std) = mean_std(&pac);
    assert!(
        (mean - 2048.0).abs() < 1.0 && (1.0..4.0).contains(&std),
        "PAC {mean} ± {std}"
    );
}

#[test]
fn electrodes_near_a_contact_drop_and_distant_ones_rise() {
    let s = sensor(4);
    // Pressing on electrode 18 (pad centre, x = −9.8 mm).
    let deltas = s.electrode_deltas(&press_at(18, 2.0));
    assert!(deltas[17] < -100.0, "electrode 18: {}", deltas[17]);
    // Electrode 7 at the tip is 15 mm away.
    assert!(deltas[6] > 0.0, "electrode 7: {}", deltas[6]);
    // The most affected electrode saturates near −300 counts × its gain.
    let hard = s.electrode_deltas(&press_at(18, 20.0));
    let soft = s.electrode_deltas(&press_at(18, 4.0));
    assert!(
        hard[17] < soft[17] && hard[17] > 3.0 * soft[17],
        "{} vs {}",
        hard[17],
        soft[17]
    );
}

#[test]
fn dc_pressure_rises_with_normal_force() {
    let mut s = sensor(5);
    let mut last = 0.0;
    for force in [0.0, 0.5, 1.0, 2.0, 4.0] {
        let f = frames(&mut s, press_at(17, force), 50, 0.0);
        let (mean, _) = mean_std(&f.iter().map(|f| f64::from(f.pdc)).collect::<Vec<_>>());
        assert!(
            mean > last + 50.0 * force.min(1.0) - 1.0,
            "{force} N: {mean} after {last}"
        );
        last = mean;
    }
}

fn pac_values(frames: &[BioTacFrame]) -> Vec<f64> {
    frames
        .iter()
        .flat_map(|f| f.pac.iter().map(|&v| f64::from(v)))
        .collect()
}

#[test]
fn vibration_bursts_at_contact_onset() {
    let mut s = sensor(6);
    let before = frames(&mut s, FingertipLoad::default(), 50, 0.0);
    // The contact's load rises within 3 ms.
    let mut ramp = [FingertipLoad::default(); 11];
    for (i, load) in ramp.iter_mut().enumerate().skip(4) {
        *load = press_at(17, 3.0_f64.min(i as f64 - 3.0));
    }
    let onset = s.frame(0.5, &ramp);
    let after = frames(&mut s, press_at(17, 3.0), 50, 0.51);
    let (_, quiet) = mean_std(&pac_values(&before));
    let burst = onset
        .pac
        .iter()
        .map(|&v| (f64::from(v) - 2048.0).abs())
        .fold(0.0, f64::max);
    let (_, settled) = mean_std(&pac_values(&after[20..]));
    assert!(
        burst > 20.0 * quiet,
        "burst {burst} against noise σ {quiet}"
    );
    assert!(settled < 2.0 * quiet, "the burst decays: σ {settled}");
}

#[test]
fn finger_motors_add_gear_tones() {
    let mut s = sensor(7);
    let still = frames(&mut s, FingertipLoad::default(), 100, 0.0);
    let moving_load = FingertipLoad {
        motor_speed: 1.0,
        ..FingertipLoad::default()
    };
    let moving = frames(&mut s, moving_load, 100, 1.0);
    let features = VibrationFeatures::default();
    let band = |frames: &[BioTacFrame], t0: f64| {
        let samples = pac_values(frames);
        let times: Vec<f64> = (0..samples.len())
            .map(|k| t0 + (k as f64 - (PAC_PER_FRAME - 1) as f64) / PAC_RATE)
            .collect();
        let frame_times = [t0 + 0.5];
        features.band_powers(&times, &samples, &frame_times)
    };
    let quiet = band(&still, 0.0);
    let loud = band(&moving, 1.0);
    // log10 band powers: 10–100 Hz (worms), 400–1040 Hz (pinion mesh).
    assert!(
        loud[0] > quiet[0] + 1.0,
        "worm tones: {loud:?} vs {quiet:?}"
    );
    assert!(
        loud[2] > quiet[2] + 1.0,
        "pinion tone: {loud:?} vs {quiet:?}"
    );
}

#[test]
fn slip_noise_grows_with_frictional_power() {
    let mut s = sensor(8);
    let slipping = |power: f64| FingertipLoad {
        slip_power: power,
        shear: Vector2::new(1.0, 0.0),
        ..press_at(17, 2.0)
    };
    let (_, low) = mean_std(&pac_values(
        &frames(&mut s, slipping(0.001), 100, 0.0)[10..],
    ));
    let (_, high) = mean_std(&pac_values(&frames(&mut s, slipping(0.05), 100, 1.0)[10..]));
    assert!(
        high > 3.0 * low,
        "σ {high} at 0.05 W against {low} at 0.001 W"
    );
}
