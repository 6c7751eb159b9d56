#!/usr/bin/env bash
# The test command: installs what is missing, then runs every test of the workspace in an
# optimised build (physics tests take hundreds of thousands of steps).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo test --workspace --release "$@"
