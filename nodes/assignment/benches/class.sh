#!/bin/sh
# A class of STUDENTS graded at once through one router, each student's arm and FK node
# running on this machine as their PC would run them (nodes/assignment/benches/class.py).
#
#   sh nodes/assignment/benches/class.sh [STUDENTS] [CASES]     # 30 and 20 by default
#
# Needs the tests' venv (tests/run.sh makes it: .venv, or $BRACO_VENV) for eclipse-zenoh.
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
venv=${BRACO_VENV:-$root/.venv}
target=${CARGO_TARGET_DIR:-$root/target}
cargo build --release --bin braco --manifest-path "$root/Cargo.toml"
BRACO_BIN="$target/release/braco" "$venv/bin/python" "$root/nodes/assignment/benches/class.py" "${1:-30}" "${2:-20}"
