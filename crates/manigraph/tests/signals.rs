//! Alignment of multi-rate streams and the vibration features.

use manigraph::signals::align::Alignment;
use manigraph::signals::{Recording, Stream, StreamKind};

fn stream(
    name: &str,
    kind: StreamKind,
    channels: &[&str],
    rate: f64,
    seconds: f64,
    f: impl Fn(f64) -> Vec<f64>,
) -> Stream {
    let n = (seconds * rate) as usize;
    let times: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let values = times.iter().flat_map(|&t| f(t)).collect();
    Stream {
        name: name.into(),
        kind,
        channels: channels.iter().map(|c| c.to_string()).collect(),
        times,
        values,
    }
}

#[test]
fn streams_at_their_own_rates_meet_on_one_time_base() {
    // 100 Hz pressure ramp, 2200 Hz vibration with a burst between 1.0 and 1.2 s, 50 Hz pose
    // turning about z.
    let pressure = stream("pdc", StreamKind::Pressure, &["pdc"], 100.0, 2.0, |t| {
        vec![2400.0 + 100.0 * t]
    });
    let vibration = stream("pac", StreamKind::Vibration, &["pac"], 2200.0, 2.0, |t| {
        let burst = if (1.0..1.2).contains(&t) {
            200.0 * (2.0 * std::f64::consts::PI * 300.0 * t).sin()
        } else {
            0.0
        };
        vec![2048.0 + burst]
    });
    let pose = stream(
        "pose",
        StreamKind::Pose,
        &["x", "y", "z", "qw", "qx", "qy", "qz"],
        50.0,
        2.0,
        |t| {
            let half = 0.25 * t;
            vec![0.1 * t, 0.0, 0.5, half.cos(), 0.0, 0.0, half.sin()]
        },
    );
    let recording = Recording {
        streams: vec![pressure, vibration, pose],
    };
    let series = Alignment::default().align(&recording).expect("overlap");
    let times = series.times.as_ref().expect("times");
    assert!((times[1] - times[0] - 0.01).abs() < 1e-12, "100 Hz base");
    assert_eq!(series.dim(), 1 + 3 + 6);
    let col = |name: &str| series.channels.iter().position(|c| c == name).expect(name);
    // Interpolated pressure.
    let i = 150;
    assert!((series.row(i)[col("pdc")] - (2400.0 + 100.0 * times[i])).abs() < 1e-6);
    // Pose: position and a rotation vector about z of angle 0.5·t.
    assert!((series.row(i)[col("pose/rz")] - 0.5 * times[i]).abs() < 1e-3);
    assert!(series.row(i)[col("pose/rx")].abs() < 1e-9);
    // Vibration: the burst lands in the 100–400 Hz band, only while it lasts; the first frames
    // have no full window and are missing.
    let band = col("pac/band_100_400Hz");
    assert!(series.row(0)[band].is_nan());
    let quiet = series.row(50)[band];
    let loud = series.row(115)[band];
    assert!(loud > quiet + 3.0, "burst {loud} vs quiet {quiet}");
    assert!(series.row(170)[band] < quiet + 0.5);
}
