#!/usr/bin/env bash
# import: a controller log (vendor joint names, degrees) and a SpatialAnalyzer-style point export
# (collection group target x y z, shuffled, with `//` comments) written here from a measurement
# file give that file's measurements back, row for row; by order too; what did not match is
# listed and stops the import unless --allow-unmatched; the result calibrates.
# Usage: import_cli.sh PA10CAL GENERATED_DIR
set -euo pipefail
pa10cal=$1 gen=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
in="$gen/grid_m.csv"   # the PA10 twin's 100 grid poses: q1_rad..q7_rad, x_mm, y_mm, z_mm
# The controller's log: Stop,A1..A7 in degrees (17 significant digits), a speed column.
awk -F, 'BEGIN { OFS = ","; pi = atan2(0, -1) } /^#/ { next } NR == 1 { print "Stop,A1,A2,A3,A4,A5,A6,A7,Speed"; next }
  { printf "S%03d", ++n; for (i = 1; i <= 7; i++) printf ",%.17g", $i * 180 / pi; print ",25" }' "$in" > "$tmp/log.csv"
# The tracker's export, SpatialAnalyzer style, in reverse order, space-separated, mm.
{
  echo "// SA Version: 2023.1.0815.7"
  echo "// Working frame: Tracker"
  awk -F, '/^#/ { next } NR == 1 { next } { printf "Robot Stops S%03d %.17g %.17g %.17g\n", ++n, $8, $9, $10 }' "$in" | tac
} > "$tmp/points.txt"
"$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,A7 --joint-units deg --points "$tmp/points.txt" \
  --out "$tmp/m.csv" > "$tmp/import.log" 2>&1 || fail "import: $(cat "$tmp/import.log")"
grep -q "100 stops, 100 points, matched by name: 100 measurements" "$tmp/import.log" || fail "summary: $(cat "$tmp/import.log")"
# Row for row: the joints to 1e-12 rad (the degrees' round trip), the positions to 1e-9 mm (mm -> m -> mm).
compare() {
  paste -d, <(grep -v '^#' "$in" | cut -d, -f1-10) <(grep -v '^#' "$1" | cut -d, -f1-10) | awk -F, '
    NR == 1 { next }
    { for (i = 1; i <= 7; i++) { d = $i - $(i + 10); if (d < 0) d = -d; if (d > 1e-12) { print "line " NR ": q" i " " $i " vs " $(i + 10); bad = 1 } }
      for (i = 8; i <= 10; i++) { d = $i - $(i + 10); if (d < 0) d = -d; if (d > 1e-9) { print "line " NR ": column " i " " $i " vs " $(i + 10); bad = 1 } } }
    END { if (NR != 101) { print NR " lines"; bad = 1 }; exit bad }'
}
compare "$tmp/m.csv" || fail "import differs from the campaign's file"
head -1 "$tmp/m.csv" | grep -q '^q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad,x_mm,y_mm,z_mm' || fail "header: $(head -1 "$tmp/m.csv")"
# By order: unnamed points in the log's order.
awk -F, '/^#/ { next } NR == 1 { next } { printf "%.17g\t%.17g\t%.17g\n", $8, $9, $10 }' "$in" > "$tmp/plain.txt"
"$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,A7 --joint-units deg --points "$tmp/plain.txt" \
  --out "$tmp/m2.csv" > "$tmp/import2.log" 2>&1 || fail "import by order: $(cat "$tmp/import2.log")"
grep -q "matched by order" "$tmp/import2.log" || fail "not by order: $(cat "$tmp/import2.log")"
compare "$tmp/m2.csv" || fail "import by order differs"
# A stop without its point and a stray point: listed, the import stops, --allow-unmatched writes the rest.
grep -v ' S042 ' "$tmp/points.txt" > "$tmp/missing.txt"
echo "Robot Stops Extra 1 2 3" >> "$tmp/missing.txt"
if "$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,A7 --joint-units deg --points "$tmp/missing.txt" \
    --out "$tmp/m3.csv" --report "$tmp/report.csv" > "$tmp/import3.log" 2>&1; then
  fail "an unmatched stop passed"
fi
grep -q "no point for stop 'S042' (.*log.csv:43)" "$tmp/import3.log" || fail "unmatched stop: $(cat "$tmp/import3.log")"
grep -q "no stop for point 'Robot::Stops::Extra'" "$tmp/import3.log" || fail "unmatched point: $(cat "$tmp/import3.log")"
[ ! -e "$tmp/m3.csv" ] || fail "a file was written despite unmatched rows"
grep -q '^stop,"S042",43$' "$tmp/report.csv" || fail "report: $(cat "$tmp/report.csv")"
"$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,A7 --joint-units deg --points "$tmp/missing.txt" \
  --out "$tmp/m3.csv" --allow-unmatched > /dev/null 2>&1 || fail "--allow-unmatched failed"
[ "$(grep -vc '^#' "$tmp/m3.csv")" -eq 100 ] || fail "--allow-unmatched: $(grep -vc '^#' "$tmp/m3.csv") lines, not 1 + 99"
# A wrong joint name is named with what the log has.
if "$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,J7 --points "$tmp/points.txt" --out "$tmp/m4.csv" 2> "$tmp/e4"; then
  fail "a missing joint column passed"
fi
grep -q "log.csv:1: J7: no such column (the log has: Stop, A1" "$tmp/e4" || fail "column message: $(cat "$tmp/e4")"
# Degrees read as radians: calibrate names the unit mistake.
"$pa10cal" import --stops "$tmp/log.csv" --joint-columns A1,A2,A3,A4,A5,A6,A7 --points "$tmp/points.txt" --out "$tmp/deg.csv" > /dev/null 2>&1
if "$pa10cal" calibrate --method geometric --measurements "$tmp/deg.csv" --out "$tmp/c.json" > /dev/null 2> "$tmp/e5"; then fail "degrees calibrated"; fi
grep -q "degrees under q[0-9]_rad" "$tmp/e5" || fail "degrees: $(cat "$tmp/e5")"
# The import calibrates.
"$pa10cal" calibrate --method geometric --measurements "$tmp/m.csv" --out "$tmp/c.json" > /dev/null 2>&1 || fail "calibrating the import failed"
echo "PASS: import gives the 100 poses back row for row, by name (shuffled) and by order; unmatched listed; it calibrates"
