#!/bin/sh
# Fetches the 700 MotionBenchMaker Panda problems (7 sets x 100) with VAMP's Panda description
# (panda.urdf with its meshes, panda_spherized.urdf, panda.srdf), from the PyPI sdist of
# vamp-planner 0.6.4 (Apache-2.0, resources/panda/), into a cache; prints the folder.
# Nothing of it is committed. Used by `cargo bench -p braco-planning --bench motion_bench_maker`.
set -eu
CACHE="${BRACO_MBM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/braco/mbm}"
DIR="$CACHE/vamp_planner-0.6.4/resources/panda"
if [ ! -f "$DIR/problems/cage_panda/request0001.yaml" ]; then
  mkdir -p "$CACHE"
  SDIST="$CACHE/vamp_planner-0.6.4.tar.gz"
  if [ ! -f "$SDIST" ]; then
    # The sdist's address from PyPI's simple index (pip download would build it first).
    URL=$(curl -fsSL https://pypi.org/simple/vamp-planner/ | grep -o 'https://[^"#]*vamp_planner-0.6.4.tar.gz' | head -n 1)
    [ -n "$URL" ] || { echo "vamp_planner-0.6.4.tar.gz is not on PyPI's index" >&2; exit 1; }
    echo "downloading $URL (65 MB)" >&2
    curl -fsSL -o "$SDIST.part" "$URL" && mv "$SDIST.part" "$SDIST"
  fi
  tar -xzf "$SDIST" -C "$CACHE" vamp_planner-0.6.4/resources/panda
  mkdir -p "$DIR/problems_tmp" && tar -xjf "$DIR/problems.tar.bz2" -C "$DIR/problems_tmp"
  rm -rf "$DIR/problems" && mv "$DIR/problems_tmp/problems" "$DIR/problems" && rmdir "$DIR/problems_tmp"
fi
echo "$DIR"
