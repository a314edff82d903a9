//! The finger motors' gear tones make a vibration-only changepoint detector fire while the
//! hand closes with no contact: the false changepoints the paper had to cope with.

use manigraph::segment::defaults::SegmentSettings;
use manigraph::segment::map_segmentation;
use manigraph::signals::align::Alignment;
use manigraph::signals::{Recording, StreamKind};
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

#[test]
fn motor_tones_fire_a_vibration_only_detector_before_contact() {
    let scene = Scene::load("grasp").expect("shipped scene");
    let demos = simulate(&scene, 10, 0, 2024).expect("demos");
    let mut fired = 0;
    for demo in &demos {
        let vibration = demo
            .recording
            .streams
            .iter()
            .find(|s| s.kind == StreamKind::Vibration)
            .expect("vibration")
            .clone();
        let only = Recording {
            streams: vec![vibration],
        };
        let series = Alignment::default()
            .align(&only)
            .expect("aligned")
            .standardized();
        let settings = SegmentSettings::default_for(&series);
        let params = settings.params_for(&series).expect("params");
        let changepoints = map_segmentation(&params, &series.values, series.dim()).expect("bocpd");
        let times = series.times.as_deref().expect("times");
        let close = demo
            .truth
            .primitives
            .iter()
            .find(|p| p.name == "close")
            .expect("close step");
        let contact = demo
            .truth
            .contacts
            .iter()
            .filter(|c| c.pair.starts_with("finger"))
            .map(|c| c.start)
            .fold(f64::INFINITY, f64::min);
        assert!(
            contact > close.start + 0.2,
            "the fingers travel before touching"
        );
        let before_contact = changepoints
            .iter()
            .any(|&i| times[i] > close.start && times[i] < contact - 0.02);
        fired += usize::from(before_contact);
    }
    eprintln!("vibration-only changepoints before contact: {fired} of 10");
    assert!(
        fired >= 6,
        "a changepoint before contact in {fired} of 10 demonstrations"
    );
}
