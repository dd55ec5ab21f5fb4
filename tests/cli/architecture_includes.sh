#!/usr/bin/env bash
# The #include check of scripts/architecture.sh fails on an upward include: a copy of the tree
# with one scratch include per kind (a room's source, an installed header, a benchmark put back
# in a room's folder, pa10rt's sources) is refused naming the file; the tree itself passes.
# Usage: architecture_includes.sh SOURCE_DIR
set -euo pipefail
src=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
bash "$src/scripts/architecture.sh" includes > /dev/null || fail "the tree itself fails the include check"
copy() { rm -rf "$tmp/t"; mkdir -p "$tmp/t"; (cd "$src" && cp -r firmware_iface compensator io calib drivers runtime vcan experiments tools include bench "$tmp/t/"); }
expect_refused() {  # file include
  copy
  sed -i "1a #include \"$2\"" "$tmp/t/$1"
  if PA10_ARCH_SRC="$tmp/t" bash "$src/scripts/architecture.sh" includes > "$tmp/out" 2>&1; then fail "$1 including $2 passed"; fi
  grep -q "$1 includes \"$2\"" "$tmp/out" || fail "the message does not name $1: $(cat "$tmp/out")"
}
expect_refused runtime/src/session.cpp pa10/calib/pipeline.hpp
expect_refused include/pa10/io/csv.hpp pa10/vcan/twin.hpp
expect_refused compensator/src/kinematics.cpp pa10/io/csv.hpp
expect_refused include/pa10/drivers/arm.hpp pa10/runtime/session.hpp
expect_refused tools/common/run_command.cpp pa10/experiments/embedded.hpp
# A benchmark back in a room's folder is a room's file.
copy
cp "$tmp/t/bench/compensator_benchmark.cpp" "$tmp/t/compensator/"
if PA10_ARCH_SRC="$tmp/t" bash "$src/scripts/architecture.sh" includes > "$tmp/out" 2>&1; then fail "a benchmark in compensator/ passed"; fi
echo "architecture_includes: ok"
