#!/usr/bin/env bash
# Installs what fibersweep needs and a fresh machine may lack. Idempotent: does nothing when
# everything is present. Needs root (or sudo) only when something must be installed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"

if ! command -v cargo >/dev/null 2>&1; then
    echo "setup: cargo not found; install Rust (https://rustup.rs) first" >&2
    exit 1
fi

# The system HDF5 library that the `hdf5-metno` crate links against, found through pkg-config.
if ! { command -v pkg-config >/dev/null 2>&1 && pkg-config --exists hdf5; }; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "setup: installing libhdf5-dev and pkg-config" >&2
    $sudo apt-get update -qq
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libhdf5-dev pkg-config >/dev/null
fi

# Python side: the packages the scripts and the notebook import and the build needs
# (scripts/requirements.txt: maturin builds the engine extension), pytest, and this checkout's
# `fibersweep` package (python/), editable, so the scripts read files with the code here.
if [ -s "$here/requirements.txt" ] && ! python3 -c "import pytest, $(paste -sd, "$here/requirements.txt" | sed 's/[<>=][^,]*//g')" >/dev/null 2>&1; then
    python3 -m pip install --quiet -r "$here/requirements.txt" pytest
fi
# patchelf: maturin's wheels carry the HDF5 library they link (a program, not a module to import).
command -v patchelf >/dev/null 2>&1 || python3 -m pip install --quiet patchelf
package="$(cd "$here/../python" && pwd)/fibersweep/__init__.py"
if [ "$(python3 -c 'import fibersweep, os; print(os.path.realpath(fibersweep.__file__))' 2>/dev/null)" != "$package" ]; then
    python3 -m pip install --quiet --no-build-isolation -e "$here/../python"
fi
