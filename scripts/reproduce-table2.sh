#!/usr/bin/env bash
# The main job: on a fresh machine, install what is missing, build, run the Table II sweep
# (converged outcomes) into results/table2.h5, check the file against the schema, and print
# Table II beside the paper's, then Table III (the class of each job's last half rotation). Arguments go to `fibersweep run` (e.g. --threads 8).
# About 20 s on this 2-core machine once built (bdf at tol 1e-8); a killed run keeps every finished job in the file.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cargo build --release --quiet -p sweep-runner
sweep="${SWEEP:-sweeps/table2.toml}"
out="results/$(basename "$sweep" .toml).h5"
./target/release/fibersweep run "$sweep" -o "$out" --force "$@"
python3 scripts/validate_results.py "$out" --complete
./target/release/fibersweep table "$out"
