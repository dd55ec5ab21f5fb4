#!/usr/bin/env bash
# run_crosscheck.sh FRAME_DECODE PA10_DBC CAPTURE.log: generated frames (boundaries + 2000 random
# sets, seed 7) and a real capture, each decoded by canmatrix (DBC) and by the C++ decoder.
set -euo pipefail
dec=$1 dbc=$2 capture=$3
here=$(cd "$(dirname "$0")" && pwd)
t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
"$dec" generate "$t/generated.log" 7 2000
rc=0
for f in "$t/generated.log" "$capture"; do
  "$dec" decode "$f" > "$t/cpp.jsonl"
  /usr/bin/python3 "$here/crosscheck.py" "$dbc" "$f" "$t/cpp.jsonl" || rc=1
done
exit $rc
