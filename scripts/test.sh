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
# The Python package: the engine extension built from this checkout into it (the workspace's
# target, so only the extension's own crate and PyO3 compile), then its tests: the readers against
# files the binary just wrote, the engine against the binary, the notebook executed.
python3 -m pip install --quiet --root-user-action=ignore --no-build-isolation -e python
python3 -m pytest -q python/tests
