#!/usr/bin/env bash
# All tests: install, build with warnings as errors, run every CTest test.
# CTest's summary is the last thing printed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Without debug information: the same code (GCC's -g never changes what it generates), compiled
# and linked in about 60 % of the time (-O2 -g is the build type's default for everything else).
PA10_BUILD_DIR=${PA10_BUILD_DIR:-build} bash scripts/build.sh -DPA10_WERROR=ON -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -DNDEBUG"
cd "${PA10_BUILD_DIR:-build}"
ctest --output-on-failure -j"$(nproc)"
