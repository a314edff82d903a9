//! What several test files share: the fixtures' folder, and the made-up BioTac frames the
//! fixture script (`scripts/make_ros_fixtures.py`) writes into the ROS bags.

use std::path::{Path, PathBuf};

/// The repository's `fixtures/` folder.
pub(crate) fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The script's `biotac_frame`: electrodes, pdc, tac, tdc and the 22 pac samples of frame i.
#[allow(dead_code)] // Not every test file that shares the module uses it.
pub(crate) fn biotac_frame(i: usize) -> ([f64; 19], f64, f64, f64, [f64; 22]) {
    let electrodes = std::array::from_fn(|j| (3000 + 17 * j + (i * (j + 1)) % 23) as f64);
    let pac = std::array::from_fn(|k| (2048 + ((i * 22 + k) * 37) % 101) as f64 - 50.0);
    (
        electrodes,
        (1800 + 3 * i) as f64,
        (2100 + i % 11) as f64,
        (2500 - i) as f64,
        pac,
    )
}
