//! MCAP files whose chunks are compressed, as `ros2 bag record -s mcap`, `mcap convert` and
//! Foxglove write them: `fixtures/mcap/chunks_zstd.mcap` and `chunks_lz4.mcap`, the messages
//! of `fixtures/rosbag2/biotac_hand/biotac_hand.mcap` rewritten by Foxglove's `mcap` Python
//! library (`scripts/make_mcap_fixtures.py`).

mod common;

use common::fixtures;
use manigraph::io::recording;

#[test]
fn compressed_chunks_read_as_the_uncompressed_file() {
    let plain = fixtures().join("rosbag2/biotac_hand/biotac_hand.mcap");
    let expected = recording::read(&plain, None).expect("reads");
    assert_eq!(expected.streams.len(), 8);
    for (name, compression) in [("chunks_zstd", "zstd"), ("chunks_lz4", "lz4")] {
        let path = fixtures().join(format!("mcap/{name}.mcap"));
        let bytes = std::fs::read(&path).expect("reads");
        // Several chunks, each compressed as the name says.
        let summary = mcap::read::Summary::read(&bytes)
            .expect("a summary")
            .expect("a summary section");
        assert!(summary.chunk_indexes.len() > 1, "{name}");
        for chunk in &summary.chunk_indexes {
            assert_eq!(chunk.compression, compression, "{name}");
            assert!(chunk.compressed_size < chunk.uncompressed_size, "{name}");
        }
        let r = recording::read(&path, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r, expected, "{name}");
    }
}
