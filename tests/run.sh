#!/usr/bin/env bash
# Runs every test of braco: formatting and lint, builds, runs the Rust tests, then the Python
# tests with the real eclipse-zenoh client in a venv this script creates (.venv, or
# $BRACO_VENV); fails if any braco or rerun process the tests started is still running.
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

# Every process the suite starts inherits this mark; one still alive at the end was left behind.
export BRACO_TEST_RUN="braco-test-$$-$(date +%s)"
left_behind() {
    local p cmd
    for p in /proc/[0-9]*; do
        [ "${p#/proc/}" = "$$" ] && continue
        { tr '\0' '\n' < "$p/environ"; } 2>/dev/null | grep -qx "BRACO_TEST_RUN=$BRACO_TEST_RUN" || continue
        cmd=$({ tr '\0' ' ' < "$p/cmdline"; } 2>/dev/null)
        case "$(cat "$p/comm" 2>/dev/null) $cmd" in
            braco\ *|braco-ros2-brid*|rerun\ *|*"-m rerun"*|*bin/rerun\ *|*tests/ros2/peer.py*) printf '%s %s\n' "${p#/proc/}" "$cmd" ;;
        esac
    done
}
check_left_behind() {
    local left
    left=$(left_behind || true)
    if [ -n "$left" ]; then
        printf '\nFAILED: the tests left these processes running (now killed):\n%s\n' "$left" >&2
        printf '%s\n' "$left" | awk '{print $1}' | xargs -r kill -9 2>/dev/null || true
        return 1
    fi
}

step "Python venv at $VENV (eclipse-zenoh, pytest, rerun-sdk, playwright)"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

step "Chromium for the teach page's tests (Debian's package)"
if command -v chromium >/dev/null 2>&1; then
    chromium --version
elif [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >/dev/null || {
        apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >/dev/null
    } || echo "could not install chromium: the teach page's tests will skip, saying so"
    command -v chromium >/dev/null 2>&1 && chromium --version
else
    echo "no chromium, and no root to install it (apt-get install chromium): the teach page's tests will skip, saying so"
fi

step "cargo fmt --check (rustfmt.toml: the house style)"
cargo fmt --all -- --check

step "cargo clippy (every target, warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo build (workspace, tests)"
cargo build --workspace --tests --bins

step "cargo test (Rust unit, integration and doc tests)"
cargo test --workspace

step "The ROS 2 side for tests/python/test_ros2.py (tests/ros2/setup.sh: Zenoh's ROS 2 bridge and rclpy, built once, cached)"
if ros2_env=$(bash tests/ros2/setup.sh); then
    eval "$(printf '%s\n' "$ros2_env" | grep '^BRACO_ROS2_')"
    export BRACO_ROS2_BRIDGE BRACO_ROS2_PYTHON
    printf '%s\n' "$ros2_env"
elif [ "$(id -u)" = 0 ]; then
    # As root (CI) it must work: it installs what it needs.
    echo "FAILED: tests/ros2/setup.sh (above)" >&2
    exit 1
else
    echo "no ROS 2 side (see above): the ROS 2 tests will skip, saying so"
fi

step "pytest (Python codec and clients against real braco processes)"
status=0
BRACO_BIN="$TARGET/debug/braco" "$VENV/bin/python" -m pytest -q msgs/python tests/python || status=$?

step "no process left behind"
check_left_behind || status=1
[ "$status" = 0 ] || exit "$status"

step "all tests passed"
