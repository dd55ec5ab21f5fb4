#!/usr/bin/env bash
# The deterministic tests again under sanitizers (-fno-sanitize-recover: any report fails):
# 1. AddressSanitizer + UndefinedBehaviorSanitizer: unit, calib, compensator, KDL, tracker,
#    real-time loop, campaign and CAN (driver and controller emulator in lockstep on simulated
#    time, so the sanitizers' slow-down changes no outcome);
# 2. ThreadSanitizer: the threaded parts — tracker client and emulator, real-time loop and
#    campaign (tracker worker thread, tracker emulator threads), CAN.
# Left out: the allocation tests (the counting hook replaces nothing under ASan/TSan), vcan0
#    (UML) and the fuzzers (their own ASan build). CI runs this after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# -O1 -g1 (what the sanitizers' authors recommend: line tables are enough for their reports)
# compiles these builds in less than half the time of -O2 -g; the arithmetic is the same (no
# fast-math, no FMA contraction on x86-64 without -march), so are the tests' outcomes.
configure() {  # dir sanitizers
  cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DPA10_SANITIZE="$2" -DPA10_VCAN_TESTS=OFF -DPA10_BUILD_BENCHMARKS=OFF >/dev/null
}

ASAN_DIR=${PA10_ASAN_BUILD_DIR:-build-asan}
configure "$ASAN_DIR" "address;undefined"
cmake --build "$ASAN_DIR" -j"$(nproc)" --target pa10_unit_tests pa10_calib_tests pa10_compensator_tests \
  pa10_kdl_tests pa10_tracker_tests pa10_rt_tests pa10_can_tests pa10_campaign_tests
(
  cd "$ASAN_DIR"
  ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --output-on-failure -j"$(nproc)" -R '^(unit|calib|compensator|kdl|tracker|rt|can|campaign):'
)

TSAN_DIR=${PA10_TSAN_BUILD_DIR:-build-tsan}
configure "$TSAN_DIR" "thread"
cmake --build "$TSAN_DIR" -j"$(nproc)" --target pa10_tracker_tests pa10_rt_tests pa10_campaign_tests pa10_can_tests
(
  cd "$TSAN_DIR"
  TSAN_OPTIONS=second_deadlock_stack=1 ctest --output-on-failure -j"$(nproc)" -R '^(tracker|rt|campaign|can):'
)
