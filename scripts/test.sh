#!/usr/bin/env bash
# The test command: installs what is missing, checks formatting and lints, then runs every test
# of the workspace in an optimised build (physics tests take hundreds of thousands of steps), then
# the Python package's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo fmt --all --check
cargo clippy --release --workspace --all-targets --quiet -- -D warnings
cargo test --workspace --release "$@"
# The Python package against a file the binary just built writes.
python3 -m pytest -q python/tests
