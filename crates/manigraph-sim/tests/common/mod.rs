//! Helpers shared by the simulator's integration tests.

use manigraph::skills::{DemoSegmentation, DemoSegments};
use manigraph_sim::execution::simulate;
use manigraph_sim::scene::Scene;

/// `n` demonstrations of `scene` simulated from `seed`, each segmented with the defaults.
pub(crate) fn segmented_demonstrations(scene: &Scene, n: usize, seed: u64) -> Vec<DemoSegments> {
    simulate(scene, n, 0, seed)
        .expect("demonstrations")
        .iter()
        .map(|e| {
            DemoSegmentation::default()
                .segment(&e.name, &e.recording)
                .expect("segments")
        })
        .collect()
}
