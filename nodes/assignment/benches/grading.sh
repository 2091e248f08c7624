#!/bin/sh
# How long `braco grade` takes for one student, per kind, in a release build: a correct node of
# each kind (the bodies the tests use), 50 cases, the wall time and the grader's own time.
#
#   sh nodes/assignment/benches/grading.sh [CASES [KIND,KIND…]]
#
# Needs the tests' venv (tests/run.sh makes it: .venv, or $BRACO_VENV) for eclipse-zenoh.
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
venv=${BRACO_VENV:-$root/.venv}
target=${CARGO_TARGET_DIR:-$root/target}
cargo build --release --bin braco --manifest-path "$root/Cargo.toml"
BRACO_BIN="$target/release/braco" "$venv/bin/python" "$root/nodes/assignment/benches/grading.py" "${1:-50}" ${2:+"$2"}
