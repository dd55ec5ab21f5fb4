#!/usr/bin/env bash
# calibrate --tool keeps the campaign's tool file in the calibration (tool_nominal), and filter
# then needs no --tool: a three-nest campaign of the embedded PA10, calibrated with and without
# --tool. Without it, filter stops naming both ways out; with it, filter's program equals the
# one --tool FILE gives, byte for byte. (On the default twin the three nests' triangle, as the
# tracker measures it, is turned by 190-220 mrad from the registered nominal chain's: the twin's
# chain reflector is off its nominal place by its reflector_sigma_m, 10 mm, the nests by 0.3 mm.
# The corrections are as large, beyond filter's default 50 mrad bound, which is raised here.)
# Usage: calibrate_tool.sh PA10CAL SOURCE_DIR
set -euo pipefail
pa10cal=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
tool="$src/robots/tools/pa10-three-smr.yaml"
"$pa10cal" points --set grid --frame base --out "$tmp/grid.csv" 2> /dev/null
"$pa10cal" campaign --targets "$tmp/grid.csv" --frame base --tool "$tool" --sim-pace 0 --out "$tmp/m.csv" > /dev/null 2>&1 \
  || fail "campaign --tool"
[ "$(awk -F, 'NR > 1 {print $12}' "$tmp/m.csv" | sort -u | tr '\n' ' ')" = "0 1 2 " ] || fail "the campaign did not measure smr 0, 1 and 2"
"$pa10cal" calibrate --measurements "$tmp/m.csv" --method geometric --tool "$tool" --out "$tmp/c.json" > /dev/null 2> "$tmp/e1" \
  || fail "calibrate --tool: $(cat "$tmp/e1")"
"$pa10cal" calibrate --measurements "$tmp/m.csv" --method geometric --out "$tmp/c0.json" > /dev/null 2> "$tmp/e2" \
  || fail "calibrate: $(cat "$tmp/e2")"
grep -q '"tool_nominal"' "$tmp/c.json" || fail "calibrate --tool did not keep the tool (tool_nominal)"
if grep -q '"tool_nominal"' "$tmp/c0.json"; then fail "a calibration without --tool has tool_nominal"; fi
# A joints program of six of the campaign's postures.
{ echo "name,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,q7_rad"
  awk -F, 'NR > 1 && $12 == 0 && NR % 7 == 0 {print "p" NR "," $2 "," $3 "," $4 "," $5 "," $6 "," $7 "," $8}' "$tmp/m.csv" | head -6; } > "$tmp/prog.csv"
bounds=(--max-correction-mm 100 --max-correction-mrad 400)
if "$pa10cal" filter --calibration "$tmp/c0.json" --program "$tmp/prog.csv" --out "$tmp/f0.csv" "${bounds[@]}" > /dev/null 2> "$tmp/e3"; then
  fail "filter without a tool file after a three-nest calibration passed"
fi
grep -q "give the campaign's tool file" "$tmp/e3" && grep -q "calibrate with --tool" "$tmp/e3" || fail "the message: $(cat "$tmp/e3")"
[ ! -e "$tmp/f0.csv" ] || fail "written despite the error"
"$pa10cal" filter --calibration "$tmp/c.json" --program "$tmp/prog.csv" --out "$tmp/f.csv" "${bounds[@]}" > "$tmp/o4" 2> "$tmp/e4" \
  || fail "filter with the kept tool: $(cat "$tmp/e4")"
grep -q '^filter: 6 targets (0 poses, 6 joint lists): 6 corrected, 0 refused, 0 computed at run time$' "$tmp/o4" || fail "summary: $(cat "$tmp/o4")"
"$pa10cal" filter --calibration "$tmp/c.json" --tool "$tool" --program "$tmp/prog.csv" --out "$tmp/f1.csv" "${bounds[@]}" > /dev/null 2>&1 \
  || fail "filter --tool"
cmp -s "$tmp/f.csv" "$tmp/f1.csv" || fail "the kept tool and the tool file give different programs"
cmp -s "$tmp/prog.csv" "$tmp/f.csv" && fail "nothing corrected"
echo "PASS: calibrate --tool keeps the tool; filter uses it as --tool FILE would, byte for byte; without it the error names both ways out"
