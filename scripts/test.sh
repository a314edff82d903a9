#!/usr/bin/env bash
# The project's test command (README): every test of the default workspace members
# including doc tests, then the Python bindings' tests (scripts/test_python.sh: needs
# python3 with venv and pip, and PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
bash scripts/test_python.sh
