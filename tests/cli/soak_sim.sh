#!/usr/bin/env bash
# The 1000-fault soak on the embedded arm in simulated time (deterministic for its seed):
# campaign passes over 9 grid points while faults are injected through the emulators' test hook;
# every point of every pass in the file exactly once, at least 300 points, at most 5 % of the
# runs stopped without an injected fault, and from the capture of the whole bus (candump -L
# format) the worst fault -> hold <= 3 cycles. The same run with a second seed must differ,
# the same seed twice must not (the capture byte for byte).
# Usage: soak_sim.sh PA10CAL CAPTURE_CHECK
set -euo pipefail
pa10cal=$1 check=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$pa10cal" points --set grid --frame tracker --out "$tmp/grid.csv" > /dev/null
{ grep -v '^#' "$tmp/grid.csv" | head -n 9; } > "$tmp/points.csv"
soak() {  # seed out-prefix
  "$pa10cal" soak --can loopback --targets "$tmp/points.csv" --out "$tmp/$2.csv" --faults 1000 --seed "$1" \
    --gap-min 100 --gap-max 600 --min-points 300 --max-spontaneous 0.05 --capture "$tmp/$2.log" 2> "$tmp/$2.err" > "$tmp/$2.out"
}
soak 1 a || { cat "$tmp/a.out"; tail -c 400 "$tmp/a.err"; echo "FAIL: soak (seed 1)"; exit 1; }
cat "$tmp/a.out"
"$check" soak "$tmp/a.log" || { echo "FAIL: capture check"; exit 1; }
soak 1 b || { echo "FAIL: soak (seed 1, again)"; exit 1; }
cmp -s "$tmp/a.log" "$tmp/b.log" || { echo "FAIL: the same seed gave another run"; exit 1; }
cmp -s "$tmp/a.csv" "$tmp/b.csv" || { echo "FAIL: the same seed gave other measurements"; exit 1; }
soak 2 c || { cat "$tmp/c.out"; echo "FAIL: soak (seed 2)"; exit 1; }
cmp -s "$tmp/a.log" "$tmp/c.log" && { echo "FAIL: another seed gave the same run"; exit 1; }
echo "soak (simulated time): 1000 faults, seeds 1 and 2 pass, seed 1 reproduced byte for byte"
