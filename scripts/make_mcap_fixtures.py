#!/usr/bin/env python3
"""Make the MCAP fixtures of compressed chunks, written by the `mcap` library (Foxglove's
Python implementation, independent of this project's), so that the MCAP reader is checked
on chunks as `ros2 bag record -s mcap`, `mcap convert` and Foxglove write them: compressed.

    pip install mcap zstandard lz4
    python3 scripts/make_mcap_fixtures.py fixtures

Into `fixtures/mcap/`: `chunks_zstd.mcap` and `chunks_lz4.mcap`, the schemas, channels and
messages of `fixtures/rosbag2/biotac_hand/biotac_hand.mcap` (made by
`scripts/make_ros_fixtures.py`) rewritten in chunks of at most 16 KiB, zstd- and
lz4-compressed.
"""
import pathlib
import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer


def rewrite(source, out, compression):
    with open(source, "rb") as f, open(out, "wb") as o:
        reader = make_reader(f)
        writer = Writer(o, chunk_size=16 * 1024, compression=compression)
        writer.start(profile="ros2", library="scripts/make_mcap_fixtures.py")
        schemas, channels = {}, {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding,
                                                            schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schemas[schema.id],
                    channel.metadata)
            writer.add_message(channels[channel.id], message.log_time, message.data,
                               message.publish_time, message.sequence)
        writer.finish()


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    fixtures = pathlib.Path(sys.argv[1])
    source = fixtures / "rosbag2/biotac_hand/biotac_hand.mcap"
    (fixtures / "mcap").mkdir(exist_ok=True)
    for name, compression in [("zstd", CompressionType.ZSTD), ("lz4", CompressionType.LZ4)]:
        rewrite(source, fixtures / f"mcap/chunks_{name}.mcap", compression)
    print(f"two MCAP files into {fixtures / 'mcap'}")


if __name__ == "__main__":
    main()
