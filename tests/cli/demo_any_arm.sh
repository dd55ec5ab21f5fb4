#!/usr/bin/env bash
# `pa10cal demo --robot robots/ur5e.yaml`: the whole pipeline on a 6-axis twin (the embedded
# simulated arm, no bus): campaign, calibration, compensated trials, ISO 9283, report. The report
# names the arm and its joint count; the files speak its six joints; compensation works on it.
set -euo pipefail
pa10cal=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$pa10cal" demo --robot "$src/robots/ur5e.yaml" --sim-pace 0 --iso-cycles 3 --out-dir "$tmp/r" > "$tmp/demo.log" 2>&1 \
  || fail "demo: $(tail -5 "$tmp/demo.log")"
log="$tmp/demo.log"
grep -q '^demo: UR5e (6 joints), working box' "$log" || fail "the demo does not name the arm and its joint count"
grep -q '<h1>pa10cal demo: UR5e (6 joints), digital twin</h1>' "$tmp/r/index.html" || fail "the report does not name the arm"
grep -q 'embedded simulated arm' "$tmp/r/index.html" || fail "the report does not say which arm stood in"
head -1 "$tmp/r/grid_measurements.csv" | grep -q '^point_id,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,x_mm,y_mm,z_mm,ux_mm,uy_mm,uz_mm,pose_id,t_s$' \
  || fail "grid file columns: $(head -1 "$tmp/r/grid_measurements.csv")"
rows=$(($(wc -l < "$tmp/r/grid_measurements.csv") - 1))
[ "$rows" -eq 100 ] || fail "$rows grid points measured, not 100"
grep -q 'q6_cmd_rad' "$tmp/r/trial1_geometric_cycles.csv" || fail "cycle log without the sixth joint"
if grep -q 'q7_' "$tmp/r/trial1_geometric_cycles.csv"; then fail "cycle log with a seventh joint"; fi
# Table II rows: trial 1 mean of nominal and of the shipped method (mm).
nominal=$(awk '$1 == "nominal" {print $2; exit}' "$log")
geometric=$(awk '$1 == "geometric" {print $2; exit}' "$log")
shipped=$(sed -n 's/^demo: cross-validation ships \([a-z0-9_]*\) .*/\1/p' "$log")
[ -n "$shipped" ] || fail "no shipped method"
shipped_mm=$(awk -v m="$shipped" '$1 == m {print $2; exit}' "$log")
awk -v n="$nominal" -v g="$geometric" -v s="$shipped_mm" 'BEGIN { exit !(n > 1.0 && g < n / 10 && s <= g) }' \
  || fail "trial 1: nominal $nominal mm, geometric $geometric mm, shipped ($shipped) $shipped_mm mm"
if grep -q 'ABORTED' "$log"; then fail "a real-time run aborted: $(grep ABORTED "$log" | head -1)"; fi
grep -q '^worst pose: AP_P' "$log" || fail "no ISO 9283 table"
echo "PASS: UR5e demo: trial 1 nominal $nominal mm, geometric $geometric mm, shipped $shipped $shipped_mm mm; report names the arm"
