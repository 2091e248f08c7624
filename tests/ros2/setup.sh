#!/usr/bin/env bash
# The ROS 2 side of braco's ROS 2 tests and benchmark, built once and kept in a cache:
#   - Zenoh's ROS 2 bridge (zenoh-plugin-ros2dds 1.10.2 from crates.io, in tests/ros2/bridge),
#     built in release; cyclors builds Cyclone DDS 11 from its C sources, which needs cmake
#     and libclang (installed here with apt-get when run as root);
#   - a venv with ROS 2 Kilted's rclpy and messages from PyPI (Fast DDS; no ROS install),
#     and the Python cyclonedds wheel (a DDS peer for tf2_msgs, which PyPI has no wheel of).
#
#   bash tests/ros2/setup.sh            # prints the two paths when it is done (on stdout; the rest on stderr)
#   bash tests/ros2/setup.sh --release  # the bridge built with optimizations, for the benchmark
#
# The cache is ${BRACO_CACHE_DIR:-~/.cache/braco}/ros2, keyed on the bridge's sources and
# the pinned versions: a second run takes a second. Cold, on two cores: the debug bridge about
# 5 minutes, the release one about 13, the venv about one (docs/ros2.md). The tests read BRACO_ROS2_BRIDGE and BRACO_ROS2_PYTHON, else this cache.
set -euo pipefail
cd "$(dirname "$0")"
HERE=$PWD
CACHE=${BRACO_CACHE_DIR:-$HOME/.cache/braco}/ros2
mkdir -p "$CACHE"

ROS_PACKAGES="ros-rclpy==9.1.2 ros-rmw-fastrtps-cpp==9.3.3 ros-std-msgs==5.5.1 ros-sensor-msgs==5.5.1 \
ros-geometry-msgs==5.5.1 ros-trajectory-msgs==5.5.1 ros-rosgraph-msgs==2.3.0 cyclonedds==11.0.1"

PROFILE=dev
OUT=debug
if [ "${1:-}" = "--release" ]; then
    PROFILE=release
    OUT=release
fi
key=$(cat bridge/Cargo.toml bridge/Cargo.lock bridge/src/main.rs | sha256sum | cut -c1-16)
BRIDGE="$CACHE/braco-ros2-bridge-$OUT-$key"
if [ ! -x "$BRIDGE" ]; then
    if ! command -v cmake >/dev/null 2>&1 || ! ls /usr/lib/llvm-*/lib/libclang.so* >/dev/null 2>&1; then
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
            echo "installing cmake and libclang-dev (Cyclone DDS's build)" >&2
            DEBIAN_FRONTEND=noninteractive apt-get install -y -q cmake libclang-dev >/dev/null || {
                apt-get update -q >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -q cmake libclang-dev >/dev/null
            }
        else
            echo "the bridge's build needs cmake and libclang: apt-get install cmake libclang-dev" >&2
            exit 1
        fi
    fi
    echo "building Zenoh's ROS 2 bridge (zenoh-plugin-ros2dds 1.10.2, $PROFILE profile; minutes, once)" >&2
    start=$(date +%s)
    CARGO_TARGET_DIR="$CACHE/bridge-target" cargo build --profile "$PROFILE" --locked --manifest-path bridge/Cargo.toml >&2
    cp "$CACHE/bridge-target/$OUT/braco-ros2-bridge" "$BRIDGE.tmp" && mv "$BRIDGE.tmp" "$BRIDGE"
    echo "built the bridge in $(( $(date +%s) - start )) s" >&2
fi

VENV="$CACHE/venv"
stamp=$(echo "$ROS_PACKAGES" | sha256sum | cut -c1-16)
if [ ! -f "$VENV/.braco-$stamp" ]; then
    echo "installing ROS 2 Kilted's rclpy and messages from PyPI into $VENV" >&2
    rm -rf "$VENV"
    python3 -m venv "$VENV" >&2
    # shellcheck disable=SC2086
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check $ROS_PACKAGES >&2
    touch "$VENV/.braco-$stamp"
fi

echo "BRACO_ROS2_BRIDGE=$BRIDGE"
echo "BRACO_ROS2_PYTHON=$VENV/bin/python"
