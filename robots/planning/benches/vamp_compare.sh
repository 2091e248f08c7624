#!/bin/sh
# VAMP (RRTConnect + simplify, its own spheres and SIMD collision checks) on the MotionBenchMaker
# Panda problems, then braco's bench on the same problems with VAMP's spheres: the two tables of
# one run, for the issue's "at most 2x VAMP".
#
#   sh robots/planning/benches/vamp_compare.sh [PROBLEMS_PER_SET]
#
# VAMP is built from the vamp-planner 0.6.4 sdist that benches/fetch_mbm.sh caches (its C++ and
# Python sources), as its own CMake build does it (-O3 -march=native), with its Python module for
# the Panda only, once, into $BRACO_MBM_CACHE/vamp-build; the module is then kept. Its CMake
# build fetches CPM.cmake, nigh, pdqsort, SIMDxorshift and nanobind from GitHub and needs Eigen 3
# (a system package); on a machine without GitHub, $BRACO_VAMP_DEPS names a folder that holds
# them (CPM.cmake, nigh/, pdqsort/, SIMDxorshift/, nanobind/ with ext/robin_map, and Eigen's
# CMake package under eigen/share/eigen3/cmake). Its Python side (numpy, pandas, pyyaml, fire,
# tqdm) goes into the bench venv, $BRACO_BENCH_VENV (default /var/tmp/braco-bench-venv). Pin it
# to a core: taskset -c 1 sh …
set -eu
here=$(cd "$(dirname "$0")" && pwd)
venv=${BRACO_BENCH_VENV:-/var/tmp/braco-bench-venv}
cache=${BRACO_MBM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/braco/mbm}
problems=${BRACO_MBM:-$(sh "$here/fetch_mbm.sh")}
per_set=${1:-100}
if ! "$venv/bin/python" -c "import numpy, pandas, yaml, fire, tqdm" 2>/dev/null; then
    echo "adding VAMP's Python dependencies to $venv (once)" >&2
    [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
    "$venv/bin/pip" install -q numpy pandas pyyaml fire tqdm
fi

src="$cache/vamp-src/vamp_planner-0.6.4"
build="$cache/vamp-build"
module=$(ls "$build"/_core_ext*.so 2>/dev/null | head -n 1 || true)
if [ -z "$module" ]; then
    echo "building VAMP 0.6.4 for the Panda into $build (once; a few minutes)" >&2
    sdist="$cache/vamp_planner-0.6.4.tar.gz"
    [ -f "$sdist" ] || { echo "no $sdist: benches/fetch_mbm.sh downloads it" >&2; exit 1; }
    rm -rf "$cache/vamp-src" && mkdir -p "$cache/vamp-src" && tar -xzf "$sdist" -C "$cache/vamp-src"
    set -- -DCMAKE_BUILD_TYPE=Release -DVAMP_ROBOT_MODULES=panda -DVAMP_ROBOT_STRUCTS=Panda \
        -DVAMP_INSTALL_CPP_LIBRARY=OFF -DVAMP_FORCE_COLORED_OUTPUT=OFF -DPython_EXECUTABLE="$venv/bin/python"
    if [ -n "${BRACO_VAMP_DEPS:-}" ]; then
        deps=$BRACO_VAMP_DEPS
        # CPM.cmake where VAMP's FetchInitCPM downloads it: a file with the expected hash is kept.
        mkdir -p "$build/cmake" && cp "$deps/CPM.cmake" "$build/cmake/CPM.cmake"
        set -- "$@" -DCPM_nigh_SOURCE="$deps/nigh" -DCPM_pdqsort_SOURCE="$deps/pdqsort" \
            -DCPM_SIMDxorshift_SOURCE="$deps/SIMDxorshift" -DCPM_nanobind_SOURCE="$deps/nanobind" \
            -DEigen3_DIR="$deps/eigen/share/eigen3/cmake"
    fi
    cmake -S "$src" -B "$build" "$@" >"$build.log" 2>&1 || { tail -n 30 "$build.log" >&2; exit 1; }
    cmake --build "$build" --target _core_ext -j "${BRACO_VAMP_JOBS:-1}" >>"$build.log" 2>&1 || { tail -n 30 "$build.log" >&2; exit 1; }
    module=$(ls "$build"/_core_ext*.so | head -n 1)
fi
# VAMP's Python package with the module just built in it, as its wheel lays it out.
pkg="$cache/vamp-python"
rm -rf "$pkg" && mkdir -p "$pkg" && cp -r "$src/src/vamp" "$pkg/vamp" && cp "$module" "$pkg/vamp/_core/"
PYTHONPATH="$pkg:$src/resources" "$venv/bin/python" "$here/vamp_compare.py" "$problems" "$per_set"
BRACO_MBM="$problems" BRACO_MBM_PROBLEMS="$per_set" BRACO_MBM_MODELS=panda_spherized.urdf \
    RUSTFLAGS="${RUSTFLAGS:--C target-cpu=native}" cargo bench -p braco-planning --bench motion_bench_maker
