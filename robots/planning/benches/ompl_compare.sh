#!/bin/sh
# OMPL (RRTConnect + simplify, PyBullet collision checks) on the MotionBenchMaker Panda problems,
# then braco's bench on the same problems: the two tables of one run.
#
#   sh robots/planning/benches/ompl_compare.sh [PROBLEMS_PER_SET] [TIME_LIMIT_S]
#
# OMPL 2.0.1 and PyBullet 3.2.7 (with numpy, which PyBullet imports) come from PyPI (their wheels) into a venv of their own, made
# once and kept in $BRACO_BENCH_VENV (default /var/tmp/braco-bench-venv); the problems from
# benches/fetch_mbm.sh (or $BRACO_MBM). Pin it to a core: taskset -c 1 sh …
set -eu
here=$(cd "$(dirname "$0")" && pwd)
venv=${BRACO_BENCH_VENV:-/var/tmp/braco-bench-venv}
if ! "$venv/bin/python" -c "import numpy, ompl, pybullet, yaml" 2>/dev/null; then
    echo "making $venv with ompl 2.0.1 and pybullet 3.2.7 (once)" >&2
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q "ompl==2.0.1" "pybullet==3.2.7" "pyyaml" "numpy"
fi
problems=${BRACO_MBM:-$(sh "$here/fetch_mbm.sh")}
per_set=${1:-100}
# OMPL's and PyBullet's own chatter (info lines, missing textures) to stderr's bin.
"$venv/bin/python" "$here/ompl_compare.py" "$problems" "$per_set" "${2:-10}" 2>/dev/null | grep -v '^Info\|^Debug\|^Warning\|b3Warning\|not found \['
BRACO_MBM="$problems" BRACO_MBM_PROBLEMS="$per_set" cargo bench -p braco-planning --bench motion_bench_maker
