#!/usr/bin/env bash
# The rooms' dependencies, from the CMake targets themselves (cmake --graphviz):
#   scripts/architecture.sh check [BUILD_DIR]  asserts the online rooms (runtime, drivers, the
#                                              pa10rt program) reach neither the offline
#                                              calibration nor a stand-in for hardware
#                                              and that no room #includes the headers of a
#                                              room above it (the table in docs/architecture.md)
#   scripts/architecture.sh includes          the #include check alone (no configure)
#   scripts/architecture.sh graph OUT.svg|OUT.png  draws the project's libraries and programs (graphviz)
set -euo pipefail
src=${PA10_ARCH_SRC:-$(cd "$(dirname "$0")/.." && pwd)}  # PA10_ARCH_SRC: another tree (the checker's own test)
mode=${1:-check}

# What each room may include: its own headers and those of the rooms below it
# (docs/architecture.md). A room's files are its folder and include/pa10/<room>/; pa10rt's
# sources (tools/) only what the online programs may use. bench/, tests/ and fuzz/ sit above all.
check_includes() {
  local bad=0 room allowed files f inc r
  declare -A may=(
    [firmware_iface]="firmware_iface"
    [compensator]="compensator"
    [io]="io compensator"
    [calib]="calib io compensator"
    [drivers]="drivers firmware_iface compensator"
    [runtime]="runtime drivers io compensator firmware_iface"
    [vcan]="vcan drivers calib io compensator firmware_iface"
    [experiments]="experiments runtime calib vcan io drivers compensator firmware_iface"
    [pa10rt]="runtime io drivers compensator firmware_iface"
  )
  for room in "${!may[@]}"; do
    allowed=" ${may[$room]} "
    if [ "$room" = pa10rt ]; then
      files="tools/pa10rt.cpp $(cd "$src" && ls tools/common/*)"
    else
      files=$(cd "$src" && find "$room" "include/pa10/$room" \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) 2>/dev/null | sort)
    fi
    for f in $files; do
      while IFS= read -r inc; do
        r=${inc#pa10/}
        r=${r%%/*}
        if [[ "$allowed" != *" $r "* ]]; then
          echo "architecture: FAIL: $f includes \"$inc\": $room may include only ${may[$room]}" >&2
          bad=1
        fi
      done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\(pa10\/[^"]*\)".*/\1/p' "$src/$f")
    done
  done
  [ $bad -eq 0 ] && echo "architecture: no room includes a room above it"
  return $bad
}
if [ "$mode" = includes ]; then check_includes; exit $?; fi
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
      for forbidden in pa10_calib pa10_vcan pa10_experiments pa10_urdf; do
        if echo " $reached " | grep -q " $forbidden "; then
          echo "architecture: FAIL: $t reaches $forbidden" >&2
          bad=1
        fi
      done
    done
    echo " $(sed -n 's/.*label = "\([A-Za-z0-9_-]*\).*/\1/p' "$work/deps.dot.pa10_runtime" | tr '\n' ' ') " | grep -q " pa10_io " ||
      { echo "architecture: FAIL: pa10_runtime does not link the io layer" >&2; bad=1; }
    [ $bad -eq 0 ] && echo "architecture: the runtime, the drivers and pa10rt link the io layer, never calib, vcan, the experiments or URDF import (urdfdom)"
    check_includes || bad=1
    exit $bad ;;
  graph)
    out=${2:?usage: architecture.sh graph OUT.svg|OUT.png}
    command -v dot > /dev/null || { echo "architecture: graphviz's dot is missing (apt-get install graphviz)" >&2; exit 1; }
    dot -T"${out##*.}" "$work/deps.dot" > "$out"
    echo "architecture: wrote $out" ;;
  *) echo "usage: $0 check [BUILD_DIR] | includes | graph OUT.svg|OUT.png" >&2; exit 2 ;;
esac
