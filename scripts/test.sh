#!/usr/bin/env bash
# All tests: install, build with warnings as errors, run every CTest test.
# CTest's summary is the last thing printed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PA10_BUILD_DIR=${PA10_BUILD_DIR:-build} bash scripts/build.sh -DPA10_WERROR=ON
cd "${PA10_BUILD_DIR:-build}"
ctest --output-on-failure -j"$(nproc)"
