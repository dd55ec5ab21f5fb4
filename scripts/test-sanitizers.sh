#!/usr/bin/env bash
# The deterministic tests again under sanitizers (-fno-sanitize-recover: any report fails):
# 1. AddressSanitizer + UndefinedBehaviorSanitizer: unit, calib, compensator, KDL, tracker,
#    real-time loop, campaign and CAN (driver and controller emulator in lockstep on simulated
#    time, so the sanitizers' slow-down changes no outcome);
# 2. ThreadSanitizer: the threaded parts — tracker client and emulator, real-time loop and
#    campaign (tracker worker thread, tracker emulator threads), CAN.
# Left out: the allocation tests (the counting hook replaces nothing under ASan/TSan), vcan0
#    (UML) and the fuzzers (their own ASan build); and two accuracy experiments that run the
#    same code many times over for a statistic (`wobble auto`: Method I's CV over wobble orders,
#    157 s under ASan; `points chosen by O1 among the Motoman poses`: 89 s), whose code the
#    smaller tests run under the sanitizers (the wobbling twin, blocked folds and auto, the GA
#    and candidate-selection units); and the program filter after a three-reflector and a probe
#    campaign (two calibrations and 200 pose solves, 70 s under ASan before it was cut to 60
#    poses), whose tool campaigns and calibrations run under the sanitizers in `three reflectors
#    or a 6-DoF probe against one reflector` and whose filter in the one-reflector filter tests
#    (what it adds is Eigen's umeyama on the three nests); the release run keeps them. CI runs
#    this after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# -O1 -g1 (what the sanitizers' authors recommend: line tables are enough for their reports)
# compiles these builds in less than half the time of -O2 -g; the arithmetic is the same (no
# fast-math, no FMA contraction on x86-64 without -march), so are the tests' outcomes.
# The compensator and real-time tests load a Method II calibration trained by the CLI. Where the
# release build (scripts/test.sh) has made it, these builds take its files and its pa10cal instead
# of building the whole CLI again under each sanitizer to train the same network (about 4 min of
# CI each); the library code those tests exercise is still the sanitized one.
RELEASE_DIR=$(realpath -m "${PA10_BUILD_DIR:-build}")
REUSE=()
if [[ -f "$RELEASE_DIR/tests/generated/compiled_calibration.hpp" && -x "$RELEASE_DIR/tools/pa10cal" ]]; then
  REUSE=(-DPA10_REUSE_GENERATED_DIR="$RELEASE_DIR/tests/generated" -DPA10_REUSE_PA10CAL="$RELEASE_DIR/tools/pa10cal")
  echo "test-sanitizers: reusing the calibration and pa10cal of $RELEASE_DIR"
else
  REUSE=(-DPA10_REUSE_GENERATED_DIR= -DPA10_REUSE_PA10CAL=)
fi
configure() {  # dir sanitizers
  cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DPA10_SANITIZE="$2" -DPA10_VCAN_TESTS=OFF -DPA10_BUILD_BENCHMARKS=OFF "${REUSE[@]}" >/dev/null
}

ASAN_DIR=${PA10_ASAN_BUILD_DIR:-build-asan}
configure "$ASAN_DIR" "address;undefined"
# One goal (tests/CMakeLists.txt: pa10_asan_test_set): the unit, calib, compensator, KDL, tracker,
# rt, CAN and campaign tests, built in parallel across targets.
cmake --build "$ASAN_DIR" -j"$(nproc)" --target pa10_asan_test_set
(
  cd "$ASAN_DIR"
  ASAN_OPTIONS=detect_leaks=1:check_initialization_order=1:strict_init_order=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --output-on-failure -j"$(nproc)" -R '^(unit|calib|compensator|kdl|tracker|rt|can|campaign):' \
      -E '^calib:(wobble auto|real data: points chosen by O1|filter on the UR5e twin after a three-reflector)'
)

TSAN_DIR=${PA10_TSAN_BUILD_DIR:-build-tsan}
configure "$TSAN_DIR" "thread"
cmake --build "$TSAN_DIR" -j"$(nproc)" --target pa10_tsan_test_set  # tracker, rt, campaign, CAN
(
  cd "$TSAN_DIR"
  TSAN_OPTIONS=second_deadlock_stack=1 ctest --output-on-failure -j"$(nproc)" -R '^(tracker|rt|campaign|can):'
)
