#!/usr/bin/env bash
# pa10cal select-points --candidates on the real Motoman poses: the chosen rows are rows of the
# input, verbatim and distinct; the same seed gives the same file; bad input names the file.
# Usage: select_points.sh PA10CAL SOURCE_DIR DATA_DIR (the real measurements: data/)
set -euo pipefail
pa10cal=$1 src=$2 datadir=$3
data=$datadir/motoman-left-leica/measurements.csv
robot=$src/robots/motoman-left.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for method in ga exchange; do
  "$pa10cal" select-points --robot "$robot" --candidates "$data" --count 8 --optimiser $method --seed 3 --criterion o1 \
    --out "$tmp/$method.csv" --history "$tmp/$method-history.csv" 2>"$tmp/$method.log"
  head -1 "$tmp/$method.csv" | cmp -s - <(head -1 "$data") || fail "$method: header differs from the input's"
  rows=$(grep -vc '^#' "$tmp/$method.csv" || true)
  [ "$rows" -eq 9 ] || fail "$method: expected a header and 8 rows, got $rows lines"
  grep -v '^#' "$tmp/$method.csv" | tail -n +2 | while IFS= read -r line; do
    grep -qxF -- "$line" "$data" || fail "$method: row not in the input: $line"
  done
  [ "$(grep -v '^#' "$tmp/$method.csv" | tail -n +2 | sort -u | wc -l)" -eq 8 ] || fail "$method: rows not distinct"
  grep -q 'O1 0\.1' "$tmp/$method.log" || fail "$method: no O1 on stderr: $(cat "$tmp/$method.log")"
  [ "$(wc -l < "$tmp/$method-history.csv")" -gt 1 ] || fail "$method: empty history"
  # Same seed, same choice.
  "$pa10cal" select-points --robot "$robot" --candidates "$data" --count 8 --optimiser $method --seed 3 --criterion o1 \
    --out "$tmp/$method-again.csv" 2>/dev/null
  cmp -s "$tmp/$method.csv" "$tmp/$method-again.csv" || fail "$method: the same seed chose differently"
  # The chosen rows are a valid joints file for `pa10cal oi`.
  "$pa10cal" oi --robot "$robot" --joints "$tmp/$method.csv" > "$tmp/$method-oi.txt" || fail "$method: oi refused the rows"
done

# The default with tolerances in the description: the accuracy criterion, with its prediction.
"$pa10cal" select-points --robot "$robot" --candidates "$data" --count 8 --out "$tmp/acc.csv" 2>"$tmp/acc.log"
grep -q "predicted mean verification error 0\.[0-9]* mm" "$tmp/acc.log" || fail "accuracy: no prediction: $(tail -2 "$tmp/acc.log")"
[ "$(grep -vc '^#' "$tmp/acc.csv")" -eq 9 ] || fail "accuracy: expected 8 rows"
# The plan: the smallest k whose predicted error reaches the target, the curve; an unreachable target says why.
"$pa10cal" select-points --robot "$robot" --candidates "$data" --target-accuracy-mm 0.1 --curve "$tmp/curve.csv" \
  --out "$tmp/plan.csv" 2>"$tmp/plan.log" || fail "plan: $(tail -3 "$tmp/plan.log")"
grep -q "the smallest k that reaches the target" "$tmp/plan.log" || fail "plan: no chosen k: $(cat "$tmp/plan.log")"
k=$(grep "the smallest k" "$tmp/plan.log" | awk '{print $1}')
[ "$(grep -vc '^#' "$tmp/plan.csv")" -eq $((k + 1)) ] || fail "plan: $k poses chosen, the file has other rows"
head -1 "$tmp/curve.csv" | grep -q "k,predicted_mean_mm,model_rms_mm" || fail "plan: curve header"
# The plan's plot (gnuplot is installed by scripts/setup.sh): a PNG and its data.
"$pa10cal" select-points --robot "$robot" --candidates "$data" --target-accuracy-mm 0.1 --plot "$tmp/plan.png" \
  --out "$tmp/plan2.csv" 2>"$tmp/plot.log" || fail "plot: $(tail -3 "$tmp/plot.log")"
[ "$(head -c 4 "$tmp/plan.png" | tail -c 3)" = PNG ] || fail "plot: no PNG: $(tail -2 "$tmp/plot.log")"
cmp -s <(grep -v '^#' "$tmp/curve.csv") <(grep -v '^#' "$tmp/plan.png.csv") || fail "plot: its data differ from --curve"
# The floor from a calibration's cross-validation: u = geometric CV mean / sqrt(8/pi), used by the plan.
"$pa10cal" calibrate --robot "$robot" --measurements "$data" --cv-methods geometric --out "$tmp/cv.json" >/dev/null 2>&1 ||
  fail "calibrate for --floor-from"
"$pa10cal" select-points --robot "$robot" --candidates "$data" --target-accuracy-mm 0.1 --floor-from "$tmp/cv.json" \
  --out "$tmp/plan3.csv" 2>"$tmp/floor.log" || fail "floor-from: $(tail -3 "$tmp/floor.log")"
want=$(python3 -c "import json,math,sys; c=json.load(open(sys.argv[1])); r=[r for r in c['fit']['cross_validation']['rows'] if r['method']=='geometric'][0]; print('%.3f' % (r['mean_mm']/math.sqrt(8/math.pi)))" "$tmp/cv.json")
grep -q "unmodelled $want mm per coordinate" "$tmp/floor.log" || fail "floor-from: the plan does not use $want mm: $(head -3 "$tmp/floor.log")"
grep -q "the unmodelled error as a smooth field from $tmp/cv.json" "$tmp/floor.log" ||
  fail "floor-from: the field of the file is not used: $(head -4 "$tmp/floor.log")"
# Motoman right's description carries a smooth unmodelled field: the plan names it; k = 12 of its 391 poses.
"$pa10cal" select-points --robot "$src/robots/motoman-right.yaml" --candidates "$datadir/motoman-right-leica/measurements.csv" \
  --target-accuracy-mm 2.6 --max-count 30 --out "$tmp/right.csv" 2>"$tmp/right.log" || fail "right: $(tail -3 "$tmp/right.log")"
grep -q "a smooth field, correlation length 380 mm, nugget 0.30" "$tmp/right.log" || fail "right: no field: $(head -3 "$tmp/right.log")"
grep -q "and the exchange" "$tmp/right.log" || fail "right: the default among candidates is not the GA + exchange: $(tail -2 "$tmp/right.log")"
if "$pa10cal" select-points --robot "$robot" --candidates "$data" --target-accuracy-mm 0.1 --floor-from "$data" \
  --out "$tmp/x.csv" 2>"$tmp/e1.log"; then
  fail "--floor-from a CSV was accepted"
fi
grep -q "measurements.csv" "$tmp/e1.log" || fail "floor-from: unclear error: $(cat "$tmp/e1.log")"
if "$pa10cal" select-points --robot "$robot" --candidates "$data" --target-accuracy-mm 0.05 --out "$tmp/none.csv" 2>"$tmp/none.log"; then
  fail "a target below the floor was accepted"
fi
grep -q "no number of poses removes it" "$tmp/none.log" || fail "unclear reason: $(tail -2 "$tmp/none.log")"
# Without tolerances the accuracy criterion is refused by name.
if "$pa10cal" select-points --robot "$src/robots/pa10-7c.yaml" --candidates "$data" --criterion accuracy --count 8 --out "$tmp/x.csv" 2>"$tmp/e0.log"; then
  fail "accuracy without tolerances was accepted"
fi
grep -q "tolerances" "$tmp/e0.log" || fail "unclear error: $(cat "$tmp/e0.log")"

# More points than candidates: refused, naming the file.
if "$pa10cal" select-points --robot "$robot" --candidates "$tmp/ga.csv" --count 9 2>"$tmp/err.log" >/dev/null; then
  fail "--count 9 of 8 candidates was accepted"
fi
grep -q "ga.csv has 8 postures" "$tmp/err.log" || fail "unclear error: $(cat "$tmp/err.log")"
# A broken joints file: the error names file, line and column.
{ head -3 "$data"; echo "999,6.2e-05,abc,0,0,0,0,0,0,0,0"; } > "$tmp/bad.csv"
if "$pa10cal" select-points --robot "$robot" --candidates "$tmp/bad.csv" --count 2 2>"$tmp/err2.log" >/dev/null; then
  fail "a non-numeric angle was accepted"
fi
grep -q "bad.csv" "$tmp/err2.log" && grep -q "q2_rad" "$tmp/err2.log" || fail "unclear error: $(cat "$tmp/err2.log")"

# PA10 end to end: grid -> IK -> choose 8 postures -> measure exactly those (embedded emulators)
# -> calibrate from the 8.
"$pa10cal" points --set grid --out "$tmp/grid.csv" 2>/dev/null
"$pa10cal" ik --targets "$tmp/grid.csv" --out "$tmp/grid_q.csv" 2>/dev/null
"$pa10cal" select-points --candidates "$tmp/grid_q.csv" --count 8 --out "$tmp/pa10_8.csv" 2>/dev/null
"$pa10cal" campaign --joints "$tmp/pa10_8.csv" --out "$tmp/m8.csv" > "$tmp/campaign.log" 2>&1 || fail "campaign --joints: $(tail -3 "$tmp/campaign.log")"
[ "$(grep -vc '^#' "$tmp/m8.csv")" -eq 9 ] || fail "campaign --joints did not measure the 8 postures"
"$pa10cal" calibrate --measurements "$tmp/m8.csv" --out "$tmp/cal8.json" > "$tmp/cal.log" 2>&1 || fail "calibrate from 8: $(tail -3 "$tmp/cal.log")"
# A posture outside the joint limits is refused before the arm moves, naming file, line, column.
{ head -1 "$tmp/grid_q.csv"; echo "0,0,0,3.5,0,0,0,0,0"; } > "$tmp/limits.csv"
if "$pa10cal" campaign --joints "$tmp/limits.csv" --out "$tmp/never.csv" 2>"$tmp/err3.log" >/dev/null; then
  fail "a posture outside the limits was driven"
fi
grep -q "limits.csv:2: q4_rad" "$tmp/err3.log" || fail "unclear error: $(cat "$tmp/err3.log")"
[ ! -e "$tmp/never.csv" ] || fail "a measurement file was started for a refused campaign"
echo "select-points --candidates: ga and exchange chose 8 distinct rows of the input, deterministic; bad input named;"
echo "PA10: 8 chosen grid postures measured with campaign --joints and calibrated"
