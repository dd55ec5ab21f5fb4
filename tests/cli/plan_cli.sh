#!/usr/bin/env bash
# pa10cal plan on the KR 6 R900: a grid's stops written as a KRL program (.src, .dat) and the
# stops CSV; the twin measures them; import matches the tracker's points back by name, the
# joints those planned and the points those measured. Each language writes its files; a stop the
# IK did not reach is refused with its line.
# Usage: plan_cli.sh PA10CAL SOURCE_DIR
set -euo pipefail
pa10cal=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
robot=(--robot "$src/robots/kr6r900sixx.yaml")
"$pa10cal" points "${robot[@]}" --set grid --frame base --out "$tmp/grid.csv" 2> /dev/null
"$pa10cal" ik "${robot[@]}" --targets "$tmp/grid.csv" --frame base --out "$tmp/q.csv" 2> /dev/null
"$pa10cal" plan "${robot[@]}" --joints "$tmp/q.csv" --out "$tmp/kr6_grid.src" --dwell 1.5 > "$tmp/o1" || fail "plan: $(cat "$tmp/o1")"
for f in kr6_grid.src kr6_grid.dat kr6_grid_stops.csv; do [ -s "$tmp/$f" ] || fail "$f not written"; done
[ "$(grep -c '^  PTP XS' "$tmp/kr6_grid.src")" -eq 100 ] || fail "the .src has not 100 PTP"
[ "$(grep -c '^  WAIT SEC 1.500$' "$tmp/kr6_grid.src")" -eq 100 ] || fail "the dwell"
[ "$(grep -c '^  DECL E6AXIS XS' "$tmp/kr6_grid.dat")" -eq 100 ] || fail "the .dat has not 100 points"
grep -q '^DEF kr6_grid( )$' "$tmp/kr6_grid.src" || fail "the DEF is not the file's name"
# The twin measures the stops; the tracker software names its points by the stop (S001, ...).
"$pa10cal" simulate "${robot[@]}" --joints "$tmp/kr6_grid_stops.csv" --out "$tmp/m.csv" 2> /dev/null
awk -F, '!/^#/ && NR > 1 && $1 != "q1_rad" { n++; printf "Plan::Grid::S%03d %s %s %s\n", n, $7, $8, $9 }' "$tmp/m.csv" > "$tmp/export.txt"
[ "$(wc -l < "$tmp/export.txt")" -eq 100 ] || fail "export: $(head -3 "$tmp/export.txt")"
"$pa10cal" import "${robot[@]}" --stops "$tmp/kr6_grid_stops.csv" --points "$tmp/export.txt" --out "$tmp/imported.csv" > "$tmp/o2" 2>&1 \
  || fail "import: $(cat "$tmp/o2")"
# The imported rows: the joints planned (the ik's, to the log's 9 decimals) and the points measured.
paste -d, <(grep -v '^#' "$tmp/q.csv" | tail -n +2 | cut -d, -f1-6) <(grep -v '^#' "$tmp/imported.csv" | tail -n +2 | cut -d, -f1-9) \
  <(grep -v '^#' "$tmp/m.csv" | tail -n +2 | cut -d, -f7-9) |
  awk -F, '{ for (j = 1; j <= 6; j++) { d = $j - $(j + 6); if (d < 0) d = -d; if (d > 1e-8) bad++ }
             for (k = 0; k < 3; k++) { d = $(13 + k) - $(16 + k); if (d < 0) d = -d; if (d > 1e-3) bad++ } ; rows++ }
           END { if (rows != 100 || bad) { print rows " rows, " bad " values differ"; exit 1 } }' || fail "the round trip"
# Each language writes its program.
for ext in script mod csv; do
  "$pa10cal" plan "${robot[@]}" --joints "$tmp/q.csv" --out "$tmp/p.$ext" > /dev/null || fail "plan .$ext"
  [ -s "$tmp/p.$ext" ] || fail "p.$ext not written"
done
[ "$(grep -c '^  movej(\[' "$tmp/p.script")" -eq 100 ] || fail "URScript movej count"
[ "$(grep -c 'MoveAbsJ j' "$tmp/p.mod")" -eq 100 ] || fail "RAPID MoveAbsJ count"
# A stop the IK did not reach is refused with its line.
awk -F, 'BEGIN { OFS = "," } !/^#/ && NR > 1 && $1 != "q1_rad" && ++n == 7 { $7 = 2 } { print }' "$tmp/q.csv" > "$tmp/bad.csv"
if "$pa10cal" plan "${robot[@]}" --joints "$tmp/bad.csv" --out "$tmp/bad.src" 2> "$tmp/e3"; then fail "a status-2 stop planned"; fi
grep -q 'bad.csv:[0-9]*: status' "$tmp/e3" || fail "the refused stop is not named: $(cat "$tmp/e3")"
# A KRL module's file name is its DEF's: one KRL cannot name is refused.
if "$pa10cal" plan "${robot[@]}" --joints "$tmp/q.csv" --out "$tmp/kr6-grid.src" 2> "$tmp/e4"; then fail "a KRL file name with '-' accepted"; fi
grep -q "file name is its DEF's name" "$tmp/e4" || fail "the KRL name: $(cat "$tmp/e4")"
# Seven joints (the PA10): RAPID's jointtarget holds joints 1, 2, 4-7 in robax and joint 3 in eax_a,
# KRL's E6AXIS joint 3 in E1 by default; --external-joints picks another; URScript has none.
pa10=(--robot "$src/robots/pa10-7c.yaml")
"$pa10cal" points "${pa10[@]}" --set grid --frame base --out "$tmp/g7.csv" 2> /dev/null
"$pa10cal" ik "${pa10[@]}" --targets "$tmp/g7.csv" --frame base --out "$tmp/q7.csv" 2> /dev/null
"$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/p7.mod" > "$tmp/o7" || fail "plan, 7 joints, RAPID: $(cat "$tmp/o7")"
grep -q '^plan: joint 3 is eax_a' "$tmp/o7" || fail "plan does not say which joint is eax_a: $(cat "$tmp/o7")"
row=$(awk -F, '!/^#/ && $1 != "name" && NR > 1 { print; exit }' "$tmp/p7_stops.csv")
line=$(grep -m1 'CONST jointtarget j1:=' "$tmp/p7.mod"); line=${line#*:=}
awk -F, -v row="$row" -v line="$line" 'BEGIN {
    n = split(row, q, ","); gsub(/[^-0-9.,E+]/, "", line); m = split(line, v, ",")
    order[1] = 2; order[2] = 3; order[3] = 5; order[4] = 6; order[5] = 7; order[6] = 8; order[7] = 4  # robax 1,2,4-7; eax_a 3
    for (k = 1; k <= 7; k++) { d = v[k] - q[order[k]] * 180 / 3.14159265358979; if (d < 0) d = -d; if (d > 1e-4) bad++ }
    if (m != 12 || v[8] != "9E+09" || bad) { print "robax/extax: " line " for " row; exit 1 } }' || fail "the PA10's jointtarget"
"$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/p7.src" --external-joints 7 > "$tmp/o8" || fail "plan, 7 joints, KRL: $(cat "$tmp/o8")"
grep -q '^plan: joint 7 is E1' "$tmp/o8" || fail "plan --external-joints 7: $(cat "$tmp/o8")"
grep -q '^  DECL E6AXIS XS1={A1 [^,]*,A2 [^,]*,A3 [^,]*,A4 [^,]*,A5 [^,]*,A6 [^,]*,E1 [^,]*,E2 0.0' "$tmp/p7.dat" || fail "the PA10's E6AXIS: $(grep -m1 E6AXIS "$tmp/p7.dat")"
if "$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/x7.mod" --external-joints 9 2> "$tmp/e7"; then fail "--external-joints 9 of 7 accepted"; fi
grep -q 'external joint 9: the arm has joints 1..7' "$tmp/e7" || fail "--external-joints 9: $(cat "$tmp/e7")"
[ ! -e "$tmp/x7.mod" ] || fail "a refused plan was written"
if "$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/x7.script" --external-joints 3 2> "$tmp/e8"; then fail "URScript with external joints"; fi
grep -q 'no external axes' "$tmp/e8" || fail "URScript --external-joints: $(cat "$tmp/e8")"
# INFORM: pulse positions by the controller's pulses per degree, E (joint 3) last; without them refused.
if "$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/x7.jbi" > /dev/null 2> "$tmp/e9"; then fail "INFORM without pulses"; fi
grep -q -- '--pulses-per-degree' "$tmp/e9" || fail "INFORM without pulses: $(cat "$tmp/e9")"
"$pa10cal" plan "${pa10[@]}" --joints "$tmp/q7.csv" --out "$tmp/p7.jbi" --pulses-per-degree 1000,1000,900,800,700,600,1100 > "$tmp/o9" \
  || fail "plan INFORM: $(cat "$tmp/o9")"
[ -s "$tmp/p7.jbi" ] || fail "p7.jbi not written: $(cat "$tmp/o9")"
grep -q $'^//NAME P7\r$' "$tmp/p7.jbi" || fail "INFORM job name"
[ "$(grep -c $'^MOVJ C[0-9]\\{5\\} VJ=20.00 PL=0\r$' "$tmp/p7.jbi")" -eq 100 ] || fail "INFORM: 100 MOVJ"
[ "$(grep -c $'^TIMER T=2.00\r$' "$tmp/p7.jbi")" -eq 100 ] || fail "INFORM: the dwell"
awk -F, -v row="$row" 'BEGIN { split(row, q, ",") } /^C00000=/ { sub(/^C00000=/, ""); sub(/\r$/, ""); n = split($0, v, ",")
    per[1] = 1000; per[2] = 1000; per[3] = 900; per[4] = 800; per[5] = 700; per[6] = 600; per[7] = 1100
    order[1] = 2; order[2] = 3; order[3] = 5; order[4] = 6; order[5] = 7; order[6] = 8; order[7] = 4  # S L U R B T, then E = joint 3
    for (k = 1; k <= 7; k++) { d = v[k] - q[order[k]] * 180 / 3.14159265358979 * per[k]; if (d < 0) d = -d; if (d > 0.5 + 1e-6) bad++ }
    if (n != 7 || bad) { print "C00000: " $0 " for " row; exit 1 } ; found = 1 }
    END { if (!found) exit 1 }' "$tmp/p7.jbi" || fail "the PA10's pulse position"
echo "PASS: plan: 100 stops as KRL (.src/.dat), URScript, RAPID, INFORM and CSV; the twin's measurements import back to the planned joints; seven joints with eax_a / E1 / E"
