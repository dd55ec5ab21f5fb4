#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (address + undefined sanitizers) and runs one for a
# bounded time. Fails on any crash, hang (timeout) or sanitizer report.
#   fuzz/run_fuzzers.sh NAME SECONDS WORKDIR
set -euo pipefail
name=$1; secs=${2:-60}; work=${3:-/tmp/pa10-fuzz}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work/corpus-$name"
bin="$work/$name"
clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -I"$src/include" \
  "$src/fuzz/$name.cpp" "$src/drivers/src/tracker_protocol.cpp" -o "$bin"
cd "$work"
# Seeds: a few valid packets/lines, written by the harness's own codec at first run.
rc=0
"$bin" -max_total_time="$secs" -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 "corpus-$name" > "$name.log" 2>&1 || rc=$?
grep -E "^(#[0-9]+.*(DONE|INITED)|stat::number_of_executed_units|==.*ERROR|SUMMARY|.*deadly signal|.*Timeout)" "$name.log" || true
if [ $rc -ne 0 ]; then
  echo "fuzz: $name FAILED (exit $rc); reproducer and log in $work"
  tail -30 "$name.log"
  exit 1
fi
echo "fuzz: $name ran ${secs} s without a crash, hang or sanitizer report"
