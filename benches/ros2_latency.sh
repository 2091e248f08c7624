#!/bin/sh
# JointState latency braco -> rclpy through Zenoh's ROS 2 bridge, beside rclpy -> rclpy over
# Fast DDS, and what is lost, at 50 Hz and 1 kHz (benches/ros2_latency.py says how). As root
# (a network namespace of its own):
#
#   sh benches/ros2_latency.sh [SECONDS]      # 60 s per rate by default
set -eu
cd "$(dirname "$0")/.."
SECONDS_PER_RATE=${1:-60}
TARGET=${CARGO_TARGET_DIR:-$PWD/target}
cargo build --release --bin braco
eval "$(bash tests/ros2/setup.sh --release)"
VENV=${BRACO_VENV:-$PWD/.venv}
[ -x "$VENV/bin/python" ] || { python3 -m venv "$VENV" && "$VENV/bin/python" -m pip install -q -r tests/python/requirements.txt; }
"$VENV/bin/python" benches/ros2_latency.py --seconds "$SECONDS_PER_RATE" --bridge "$BRACO_ROS2_BRIDGE" \
    --ros-python "$BRACO_ROS2_PYTHON" --braco "$TARGET/release/braco"
