#!/usr/bin/env bash
# pa10cal iso9283 plan / campaign / report on the embedded twin, before and after compensation:
# AP drops at least 10x at every pose, RP stays within 10 %; errors name the file, line and
# field. Usage: iso9283_cli.sh PA10CAL CALIBRATION_JSON
set -euo pipefail
pa10cal=$1 cal=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
grep -q -- "--cube-side" <<<"$("$pa10cal" iso9283 plan --help)" || fail "plan --help lacks --cube-side"
grep -q -- "--compensated-plan" <<<"$("$pa10cal" iso9283 report --help)" || fail "report --help lacks --compensated-plan"
cycles=5
"$pa10cal" iso9283 plan --calibration "$cal" --cycles $cycles --out "$tmp/plan.csv" > /dev/null
"$pa10cal" iso9283 plan --calibration "$cal" --compensate --cycles $cycles --out "$tmp/plan_c.csv" > /dev/null
[ "$(grep -vc '^#' "$tmp/plan.csv")" -eq $((5 * cycles + 1)) ] || fail "plan rows"
"$pa10cal" campaign --joints "$tmp/plan.csv" --out "$tmp/before.csv" > "$tmp/c1.log" 2>&1 &
p1=$!
"$pa10cal" campaign --joints "$tmp/plan_c.csv" --out "$tmp/after.csv" > "$tmp/c2.log" 2>&1 || fail "campaign (compensated): $(tail -3 "$tmp/c2.log")"
wait $p1 || fail "campaign: $(tail -3 "$tmp/c1.log")"
"$pa10cal" iso9283 report --calibration "$cal" --plan "$tmp/plan.csv" --measurements "$tmp/before.csv" \
  --compensated-plan "$tmp/plan_c.csv" --compensated-measurements "$tmp/after.csv" --json "$tmp/iso.json" > "$tmp/report.txt"
cat "$tmp/report.txt"
grep -q "^P5 " "$tmp/report.txt" || fail "no P5 row"
grep -q "distance P2-P4" "$tmp/report.txt" || fail "no distance row"
python3 - "$tmp/iso.json" $cycles <<'PY' || fail "AP does not drop 10x or RP moved by more than 10 %"
import json, sys
j = json.load(open(sys.argv[1])); n = int(sys.argv[2])
a, b = j["uncompensated"], j["compensated"]
assert a["cycles"] == n and b["cycles"] == n
for pa, pb in zip(a["poses"], b["poses"]):
    assert pa["n"] == n and pb["n"] == n
    assert pa["ap_mm"] >= 10 * pb["ap_mm"], (pa["pose"], pa["ap_mm"], pb["ap_mm"])
    assert abs(pb["rp_mm"] - pa["rp_mm"]) <= 0.1 * pa["rp_mm"], (pa["pose"], pa["rp_mm"], pb["rp_mm"])
    assert 0.005 < pa["rp_mm"] < 0.2, pa["rp_mm"]  # the twin's scatter: tens of um
assert abs(b["distance"]["ad_mm"]) * 10 <= abs(a["distance"]["ad_mm"])
PY
# Errors: the plan was made with the calibration's registration, the report given none.
if "$pa10cal" iso9283 report --plan "$tmp/plan.csv" --measurements "$tmp/before.csv" 2> "$tmp/e1.log"; then fail "a mismatched registration was accepted"; fi
grep -q "plan.csv" "$tmp/e1.log" && grep -q "another one" "$tmp/e1.log" || fail "unclear error: $(cat "$tmp/e1.log")"
# Measurements of the compensated plan given as the uncompensated plan's.
if "$pa10cal" iso9283 report --calibration "$cal" --plan "$tmp/plan.csv" --measurements "$tmp/after.csv" 2> "$tmp/e2.log"; then
  fail "measurements of another plan were accepted"
fi
grep -q "after.csv:[0-9]*: q1_rad..q7_rad" "$tmp/e2.log" || fail "unclear error: $(cat "$tmp/e2.log")"
if "$pa10cal" iso9283 plan --compensate --out "$tmp/x.csv" 2> "$tmp/e3.log"; then fail "--compensate without a calibration"; fi
grep -q -- "--compensate needs --calibration" "$tmp/e3.log" || fail "unclear error: $(cat "$tmp/e3.log")"
if "$pa10cal" iso9283 plan --cube-side 3000 --out "$tmp/y.csv" 2> "$tmp/e4.log"; then fail "an unreachable cube was accepted"; fi
grep -q "P[1-5] .*unreachable" "$tmp/e4.log" || fail "unclear error: $(cat "$tmp/e4.log")"
echo "iso9283: AP down >= 10x at every pose, RP within 10 %, errors named"
