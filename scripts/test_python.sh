#!/usr/bin/env bash
# The Python bindings' tests (part of scripts/test.sh): builds `crates/manigraph-py` with
# maturin into a virtual environment of its own beside the Cargo target folder, then runs
# its pytest suite against the `manigraph` command line built by `cargo test --release`.
# Needs python3 (3.9 or later) with venv and pip, and PyPI for maturin, numpy, pytest,
# mypy (whose stubtest checks the type stubs against the compiled module) and pyarrow
# (which writes a LeRobot dataset for the reader to read).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-$(pwd)/target}"
venv="$target/python-venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "maturin>=1.9,<2" "numpy>=1.21" "pytest>=7" "mypy>=1.18" "pyarrow>=14"
VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" \
    maturin develop --quiet --release --manifest-path crates/manigraph-py/Cargo.toml
MANIGRAPH_BIN="$target/release/manigraph" \
    "$venv/bin/python" -m pytest -q -p no:cacheprovider crates/manigraph-py/tests
