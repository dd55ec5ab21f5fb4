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
# One test more than cores: about a tenth of the cores' time is idle at -j"$(nproc)" (tests waiting
# on sockets, timeouts and the emulators' paced time); measured on 2 cores: 503 s at -j2, 430 s at -j3.
# The suite passes with another process keeping a core busy, and the vcan guest's clock counts
# instructions, so the extra load cannot fake a timing fault.
ctest --output-on-failure -j"$(( $(nproc) + 1 ))"
