#!/bin/sh
# braco's path timing beside toppra's on the MotionBenchMaker paths braco planned.
#
#   sh robots/planning/benches/toppra_compare.sh [PROBLEMS_PER_SET]
#
# Plans the problems (the bench's first model), writes the paths, then times them with toppra
# 0.6.10 from PyPI in a venv of its own, made once and kept in $BRACO_BENCH_VENV
# (default /var/tmp/braco-bench-venv).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
venv=${BRACO_BENCH_VENV:-/var/tmp/braco-bench-venv}
if ! "$venv/bin/python" -c "import toppra" 2>/dev/null; then
    echo "making $venv with toppra 0.6.10 (once)" >&2
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q "toppra==0.6.10"
fi
paths=${BRACO_MBM_PATHS:-/var/tmp/braco-mbm-paths.jsonl}
BRACO_MBM_PATHS="$paths" BRACO_MBM_PROBLEMS="${1:-100}" cargo bench -p braco-planning --bench motion_bench_maker
"$venv/bin/python" "$here/toppra_compare.py" "$paths"
