#!/usr/bin/env bash
# calibrate --method auto / residual, predict's uncertainty and coverage, correct's coverage
# column, and their errors, on the CLI. Usage: accuracy_cli.sh PA10CAL GENERATED_DIR
set -euo pipefail
pa10cal=$1 gen=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# (grep reads the whole help: grep -q on a pipe may exit first and, under pipefail, fail the writer by SIGPIPE)
grep -q -- "--cv-folds" <<<"$("$pa10cal" calibrate --help)" || fail "calibrate --help lacks --cv-folds"
# The default is auto: the table, the shipped method and the reason.
"$pa10cal" calibrate --measurements "$gen/grid_m.csv" --out "$tmp/c.json" > "$tmp/cal.log" 2> "$tmp/cal.err" \
  || fail "calibrate: $(tail -3 "$tmp/cal.err")"
grep -q "5-fold cross-validation over 100 poses" "$tmp/cal.log" || fail "no CV table: $(cat "$tmp/cal.log")"
grep -q "^shipped: " "$tmp/cal.log" || fail "no shipped line"
grep -q "cross-validation: fold 5 of 5 done" "$tmp/cal.err" || fail "no progress lines"
python3 - "$tmp/c.json" <<'PY' || fail "calibration file lacks the CV table or the sigmas"
import json, sys
c = json.load(open(sys.argv[1]))
cv = c["fit"]["cross_validation"]
assert cv["shipped"] == c["method"], (cv["shipped"], c["method"])
assert {r["method"] for r in cv["rows"]} == {"geometric", "method1", "nn", "residual", "method1_residual"}
assert all(p["std"] > 0 for p in c["parameters"] if p["identified"])
PY
# predict: sigma_mm and covered columns.
"$pa10cal" predict --calibration "$tmp/c.json" --joints "$gen/grid_q.csv" --out "$tmp/p.csv" 2> "$tmp/p.err"
head -1 "$tmp/p.csv" | grep -q "x_mm,y_mm,z_mm,sigma_mm,covered" || fail "predict header: $(head -1 "$tmp/p.csv")"
python3 - "$tmp/p.csv" <<'PY' || fail "predict: sigma not positive or a calibration pose not covered"
import csv, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
assert len(rows) == 100
assert all(float(r["sigma_mm"]) > 0 for r in rows)
assert all(r["covered"] in ("1", "1.0") for r in rows), [r["covered"] for r in rows][:5]
PY
# correct: status and coverage columns.
"$pa10cal" correct --calibration "$tmp/c.json" --targets "$gen/grid.csv" --out "$tmp/q.csv" 2> "$tmp/q.err" \
  || fail "correct refused grid targets: $(cat "$tmp/q.err")"
head -1 "$tmp/q.csv" | grep -q "status,coverage" || fail "correct header: $(head -1 "$tmp/q.csv")"
# Errors: too few poses for the residual model, geometric missing from the candidates.
head -9 "$gen/grid_m.csv" > "$tmp/m8.csv"
if "$pa10cal" calibrate --method residual --measurements "$tmp/m8.csv" --out "$tmp/r8.json" 2> "$tmp/e1.log"; then
  fail "a residual model from 8 poses was accepted"
fi
grep -q "needs at least 10 measurements" "$tmp/e1.log" || fail "unclear error: $(cat "$tmp/e1.log")"
[ ! -e "$tmp/r8.json" ] || fail "a file was written for a failed fit"
# auto with too few poses ships geometric and says why.
"$pa10cal" calibrate --measurements "$tmp/m8.csv" --out "$tmp/a8.json" > "$tmp/a8.log" 2>&1 || fail "auto on 8: $(tail -3 "$tmp/a8.log")"
grep -q "too few for 5-fold cross-validation" "$tmp/a8.log" || fail "auto on 8 poses did not say why: $(cat "$tmp/a8.log")"
if "$pa10cal" calibrate --measurements "$gen/grid_m.csv" --cv-methods method1,nn --out "$tmp/x.json" 2> "$tmp/e2.log"; then
  fail "auto without geometric was accepted"
fi
grep -q "geometric" "$tmp/e2.log" || fail "unclear error: $(cat "$tmp/e2.log")"
echo "calibrate auto (CV table, shipped, sigmas), predict (sigma_mm, covered), correct (coverage), errors named"
