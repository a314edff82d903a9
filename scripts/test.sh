#!/usr/bin/env bash
# The project's test command (README): every test of the default workspace members
# including doc tests. Needs only the Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release
