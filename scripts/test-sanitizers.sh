#!/usr/bin/env bash
# The deterministic test binaries again, built with AddressSanitizer + UndefinedBehaviorSanitizer
# (-fno-sanitize-recover: any report fails the test): unit, calib, compensator, KDL, tracker and
# real-time loop. Left out: the CAN and campaign tests (their 2 ms timing is not what ASan's
# slow-down should be judged by), the allocation tests (the counting hook replaces nothing under
# ASan), vcan0 (UML) and the fuzzers (their own ASan build). CI runs this after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${PA10_ASAN_BUILD_DIR:-build-asan}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPA10_SANITIZE="address;undefined" \
  -DPA10_VCAN_TESTS=OFF -DPA10_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)" --target pa10_unit_tests pa10_calib_tests pa10_compensator_tests \
  pa10_kdl_tests pa10_tracker_tests pa10_rt_tests
export ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1
export UBSAN_OPTIONS=print_stacktrace=1
cd "$BUILD_DIR"
ctest --output-on-failure -j"$(nproc)" -R '^(unit|calib|compensator|kdl|tracker|rt):'
