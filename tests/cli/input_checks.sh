#!/usr/bin/env bash
# calibrate refuses inputs in the wrong unit, naming the file and the column: positions in metres
# under x_mm, joints in degrees under q*_rad; and a description whose reflector sits on the last
# joint's axis, naming the field and the flag. --force calibrates anyway with a warning.
# Usage: input_checks.sh PA10CAL GENERATED_DIR SOURCE_DIR
set -euo pipefail
pa10cal=$1 gen=$2 src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
in="$gen/grid_m.csv"
# Scale the columns named in $2 (comma-separated) of the measurements by $1.
scale() {
  awk -F, -v OFS=, -v f="$1" -v cols="$2" 'NR == 1 { n = split(cols, c, ","); for (i = 1; i <= NF; i++) for (k = 1; k <= n; k++) if ($i == c[k]) s[i] = 1; print; next }
       /^#/ { print; next } { for (i in s) $i = $i * f; print }' "$in"
}
scale 0.001 x_mm,y_mm,z_mm > "$tmp/metres.csv"
scale 57.29577951308232 q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad > "$tmp/degrees.csv"

if "$pa10cal" calibrate --method geometric --measurements "$tmp/metres.csv" --out "$tmp/c.json" > /dev/null 2> "$tmp/e1"; then
  fail "metres under x_mm calibrated"
fi
grep -q "metres.csv, column x_mm,y_mm,z_mm: the measured positions are 0.00[0-9]* times the model.s.*metres under x_mm" "$tmp/e1" \
  || fail "metres: $(cat "$tmp/e1")"
[ ! -e "$tmp/c.json" ] || fail "a calibration was written from metres"

if "$pa10cal" calibrate --method geometric --measurements "$tmp/degrees.csv" --out "$tmp/c.json" > /dev/null 2> "$tmp/e2"; then
  fail "degrees under q_rad calibrated"
fi
grep -q "degrees.csv, column q[0-9]_rad: .* outside joint [0-9]'s limits.*degrees under q[0-9]_rad" "$tmp/e2" \
  || fail "degrees: $(cat "$tmp/e2")"

# The PA10 with its reflector at the flange's origin, on joint 7's axis.
sed 's/^reflector_in_flange:.*/reflector_in_flange: {x: 0.0, y: 0.0, z: 0.0}/' "$src/robots/pa10-7c.yaml" > "$tmp/on_axis.yaml"
grep -q 'reflector_in_flange: {x: 0.0, y: 0.0, z: 0.0}' "$tmp/on_axis.yaml" || fail "test setup: no reflector line in pa10-7c.yaml"
if "$pa10cal" calibrate --robot "$tmp/on_axis.yaml" --method geometric --measurements "$in" --out "$tmp/c.json" > /dev/null 2> "$tmp/e3"; then
  fail "a reflector on the last axis calibrated"
fi
grep -q "on_axis.yaml, reflector_in_flange: the reflector sits on joint 7's axis.*--reflector-in-tip" "$tmp/e3" || fail "reflector: $(cat "$tmp/e3")"

# --force: a warning, and the calibration runs.
"$pa10cal" calibrate --robot "$tmp/on_axis.yaml" --method geometric --measurements "$in" --out "$tmp/c.json" --force > /dev/null 2> "$tmp/e4" \
  || fail "--force: $(tail -3 "$tmp/e4")"
grep -q "warning: .*joint 7's axis.*--force: calibrating anyway" "$tmp/e4" || fail "--force warning: $(cat "$tmp/e4")"
[ -s "$tmp/c.json" ] || fail "--force wrote no calibration"
# The clean file passes without a word about its inputs.
"$pa10cal" calibrate --method geometric --measurements "$in" --out "$tmp/ok.json" > /dev/null 2> "$tmp/e5" || fail "clean: $(cat "$tmp/e5")"
if grep -q "times the model's\|outside joint\|axis" "$tmp/e5"; then fail "clean data warned: $(cat "$tmp/e5")"; fi
echo "PASS: metres, degrees and a reflector on the last axis named with file and column; --force warns"
