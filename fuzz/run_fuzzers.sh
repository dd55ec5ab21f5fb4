#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (address + undefined sanitizers) and runs one for a
# bounded time. Fails on any crash, hang (timeout) or sanitizer report.
#   fuzz/run_fuzzers.sh NAME SECONDS WORKDIR
set -euo pipefail
name=$1; secs=${2:-60}; work=${3:-/tmp/pa10-fuzz}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work/corpus-$name"
# Seed inputs that reach what a blind start would take long to find (the optional columns).
if [ -d "$src/fuzz/seeds/$name" ]; then cp -n "$src/fuzz/seeds/$name"/* "$work/corpus-$name"/; fi
bin="$work/$name"
# The sources each harness needs (compiled here with clang: libFuzzer + ASan + UBSan).
compensator=("$src"/compensator/src/*.cpp)
libs=()
case "$name" in
  fuzz_tcp_packets|fuzz_serial_lines) sources=("$src/drivers/src/tracker_protocol.cpp") ;;
  fuzz_can_frames) sources=("$src/drivers/src/pa10_driver.cpp" "$src/drivers/src/can_bus.cpp" "$src/drivers/src/clock.cpp"); libs=(-lpthread) ;;
  fuzz_csv_readers) sources=("$src/io/src/csv.cpp" "$src/io/src/import.cpp" "$src/io/src/text_file.cpp" "$src/calib/src/iso9283.cpp" "$src/runtime/src/program.cpp") ;;
  fuzz_robot_programs) sources=("$src/io/src/robot_program.cpp" "$src"/io/src/program_*.cpp "$src/io/src/text_file.cpp") ;;
  fuzz_calibration_json) sources=("$src/io/src/calibration_file.cpp" "$src/io/src/robot_io.cpp" "$src/io/src/model_data.cpp" "$src/io/src/text_file.cpp"
                                  "${compensator[@]}"); libs=(-lyaml-cpp) ;;
  fuzz_yaml_loaders) sources=("$src/io/src/robot_io.cpp" "$src/io/src/tool_io.cpp" "$src/io/src/calibration_file.cpp" "$src/io/src/text_file.cpp"
                              "$src/io/src/model_data.cpp" "$src/vcan/src/twin_config.cpp" "${compensator[@]}"); libs=(-lyaml-cpp) ;;
  fuzz_urdf_import) sources=("$src/io/src/urdf_io.cpp" "$src/io/src/robot_io.cpp" "$src/io/src/text_file.cpp" "${compensator[@]}")
                    libs=(-lurdfdom_model -lconsole_bridge -ltinyxml2 -lyaml-cpp) ;;
  *) echo "fuzz: unknown harness $name" >&2; exit 2 ;;
esac
# Each source is compiled once per work folder into obj/ (the harnesses share the compensator and
# the robot loader; concurrent runs take a lock per object), then linked with libFuzzer.
# -gline-tables-only: the sanitizers' and libFuzzer's stack traces need only line tables (full
# -g compiled the harnesses' sources in 1.25x the time: robot.cpp 29 s against 22 s here).
flags=(-std=c++20 -O1 -gline-tables-only -fno-sanitize-recover=all -I"$src/include" -I/usr/include/eigen3)
mkdir -p "$work/obj"
objs=()
for f in "$src/fuzz/$name.cpp" "${sources[@]}"; do
  rel=${f#"$src"/}
  o="$work/obj/${rel//\//_}.o"
  (
    flock 9
    if [ ! -f "$o" ] || [ -n "$(find "$f" "$src/include" "$(dirname "$f")" -name '*.hpp' -newer "$o" -print -quit)" ] ||
       [ "$f" -nt "$o" ]; then
      clang++ "${flags[@]}" -fsanitize=fuzzer-no-link,address,undefined -c "$f" -o "$o.tmp" && mv "$o.tmp" "$o"
    fi
  ) 9>"$o.lock"
  objs+=("$o")
done
if [ ! -x "$bin" ] || [ -n "$(find "${objs[@]}" -newer "$bin" -print -quit)" ]; then
  clang++ -fsanitize=fuzzer,address,undefined "${objs[@]}" "${libs[@]}" -o "$bin"
fi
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
