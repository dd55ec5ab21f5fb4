#!/usr/bin/env bash
# The rooms' dependencies, from the CMake targets themselves (cmake --graphviz):
#   scripts/architecture.sh check [BUILD_DIR]  asserts the online rooms (runtime, drivers, the
#                                              pa10rt program) reach neither the offline
#                                              calibration nor a stand-in for hardware
#   scripts/architecture.sh graph OUT.svg|OUT.png  draws the project's libraries and programs (graphviz)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-check}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Only the project's own libraries and the two product programs; tests, benchmarks, emulators'
# mains and third-party targets are left out of the picture.
cat > "$work/CMakeGraphVizOptions.cmake" <<'OPT'
set(GRAPHVIZ_EXTERNAL_LIBS FALSE)
set(GRAPHVIZ_INTERFACE_LIBS FALSE)
set(GRAPHVIZ_GENERATE_PER_TARGET TRUE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
set(GRAPHVIZ_IGNORE_TARGETS "^pa10_(unit|calib|accuracy|can|tracker|campaign|kdl|alloc|compensator|rt|urdf)_tests$;^pa10_bench_;^pa10_catch_main$;^pa10_alloc_hook$;^pa10_capture_check$;^pa10_frame_decode$;^pa10-")
OPT
cmake -S "$src" -B "$work" -DPA10_BUILD_BENCHMARKS=OFF --graphviz="$work/deps.dot" > "$work/cmake.log" 2>&1 ||
  { cat "$work/cmake.log"; exit 1; }
case "$mode" in
  check)
    bad=0
    for t in pa10_runtime pa10_drivers pa10rt pa10_io; do
      f="$work/deps.dot.$t"
      [ -f "$f" ] || { echo "architecture: no dependency graph for $t" >&2; exit 1; }
      reached=$(sed -n 's/.*label = "\([A-Za-z0-9_-]*\).*/\1/p' "$f" | sort -u | grep -v "^$t\$" | tr '\n' ' ')
      echo "architecture: $t links: $reached"
      for forbidden in pa10_calib pa10_vcan pa10_experiments; do
        if echo " $reached " | grep -q " $forbidden "; then
          echo "architecture: FAIL: $t reaches $forbidden" >&2
          bad=1
        fi
      done
    done
    echo " $(sed -n 's/.*label = "\([A-Za-z0-9_-]*\).*/\1/p' "$work/deps.dot.pa10_runtime" | tr '\n' ' ') " | grep -q " pa10_io " ||
      { echo "architecture: FAIL: pa10_runtime does not link the io layer" >&2; bad=1; }
    [ $bad -eq 0 ] && echo "architecture: the runtime, the drivers and pa10rt link the io layer, never calib, vcan or the experiments"
    exit $bad ;;
  graph)
    out=${2:?usage: architecture.sh graph OUT.svg|OUT.png}
    command -v dot > /dev/null || { echo "architecture: graphviz's dot is missing (apt-get install graphviz)" >&2; exit 1; }
    dot -T"${out##*.}" "$work/deps.dot" > "$out"
    echo "architecture: wrote $out" ;;
  *) echo "usage: $0 check [BUILD_DIR] | graph OUT.svg|OUT.png" >&2; exit 2 ;;
esac
