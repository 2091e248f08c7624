#!/usr/bin/env bash
# Runs every test of braco: builds, runs the Rust tests, then the Python tests with the real
# eclipse-zenoh client in a venv this script creates (.venv, or $BRACO_VENV).
#
#   bash tests/run.sh
#
# A cold build takes 20-40 minutes on 2 cores (rerun and zenoh are most of it); later runs take a few.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
VENV=${BRACO_VENV:-$ROOT/.venv}

step() { printf '\n==> %s\n' "$*"; }

step "Python venv at $VENV (eclipse-zenoh, pytest, rerun-sdk)"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

step "cargo build (workspace, tests)"
cargo build --workspace --tests --bins

step "cargo test (Rust unit, integration and doc tests)"
cargo test --workspace

step "pytest (Python codec and clients against real braco processes)"
BRACO_BIN="$TARGET/debug/braco" "$VENV/bin/python" -m pytest -q msgs/python tests/python

step "all tests passed"
