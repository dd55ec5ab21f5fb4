#!/usr/bin/env bash
# The main job: install, build, run the demo on the embedded default.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/tools/pa10cal demo "$@"
