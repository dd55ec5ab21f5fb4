#!/usr/bin/env bash
# pa10cal filter on the sample programs with their twins' calibrations (URScript on a UR5e,
# RAPID on an IRB 140, KRL on a KR 6) and INFORM with the real Motoman right arm's: the computed target stops it with its line and nothing is
# written; --allow-partial writes it with only the targets' lines changed; the report names every
# target; --out = --program is refused.
# Usage: filter_cli.sh PA10CAL SOURCE_DIR
set -euo pipefail
pa10cal=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# A twin campaign of the arm's grid and its calibration: calibration ROBOT_YAML OUT_JSON.
calibration() {
  local robot=(--robot "$1") w="$tmp/$(basename "$1" .yaml)"
  "$pa10cal" points "${robot[@]}" --set grid --frame base --out "$w-grid.csv" 2> /dev/null
  "$pa10cal" ik "${robot[@]}" --targets "$w-grid.csv" --frame base --out "$w-q.csv" 2> /dev/null
  cut -d, -f1-6 "$w-q.csv" > "$w-q6.csv"
  "$pa10cal" simulate "${robot[@]}" --joints "$w-q6.csv" --out "$w-m.csv" 2> /dev/null
  "$pa10cal" calibrate "${robot[@]}" --method residual --measurements "$w-m.csv" --out "$2" > /dev/null 2>&1 || fail "calibrate $1"
}
prog="$src/programs/ur5e_pick_place.script"
calibration "$src/robots/ur5e.yaml" "$tmp/c.json"
if "$pa10cal" filter --calibration "$tmp/c.json" --program "$prog" --out "$tmp/f.script" > "$tmp/o1" 2> "$tmp/e1"; then
  fail "a computed target passed without --allow-partial"
fi
grep -q 'ur5e_pick_place.script:25: movel: its target `pose_trans(Place_p, p\[0, 0, -0.05, 0, 0, 0\])` is computed at run time' "$tmp/e1" \
  || fail "the computed target is not named: $(cat "$tmp/e1")"
[ ! -e "$tmp/f.script" ] || fail "written despite the stop"
"$pa10cal" filter --calibration "$tmp/c.json" --program "$prog" --out "$tmp/f.script" --report "$tmp/r.csv" --allow-partial > "$tmp/o2" 2> "$tmp/e2" \
  || fail "--allow-partial: $(cat "$tmp/e2")"
grep -q '^filter: 7 targets (5 poses, 2 joint lists): 7 corrected, 0 refused, 1 computed at run time$' "$tmp/o2" || fail "summary: $(cat "$tmp/o2")"
changed=$(diff <(cat "$prog") "$tmp/f.script" | grep -c '^>' || true)
[ "$changed" -eq 7 ] || fail "$changed lines changed, not the 7 targets' lines"
[ "$(wc -l < "$prog")" -eq "$(wc -l < "$tmp/f.script")" ] || fail "line count changed"
[ "$(grep -vc '^#' "$tmp/r.csv")" -eq 9 ] || fail "report: $(cat "$tmp/r.csv")"
grep -q '^9,pose,Approach_p,movej,' "$tmp/r.csv" || fail "report row of Approach_p: $(cat "$tmp/r.csv")"
cp "$prog" "$tmp/p.script"
if "$pa10cal" filter --calibration "$tmp/c.json" --program "$tmp/p.script" --out "$tmp/p.script" --allow-partial 2> "$tmp/e3"; then
  fail "--out = --program accepted"
fi
grep -q 'is the input program' "$tmp/e3" || fail "overwrite message: $(cat "$tmp/e3")"
cmp -s "$prog" "$tmp/p.script" || fail "the input was changed"
# RAPID on an IRB 140 calibration: the module's Offs target named at its line; with
# --allow-partial exactly the 5 targets' lines change.
mod="$src/programs/irb140_pick.mod"
calibration "$src/robots/irb140.yaml" "$tmp/ic.json"
if "$pa10cal" filter --calibration "$tmp/ic.json" --program "$mod" --out "$tmp/f.mod" > /dev/null 2> "$tmp/e4"; then
  fail "RAPID: a computed target passed"
fi
grep -q 'irb140_pick.mod:19: MoveL: its target `Offs(pApproach,0,0,50)` is computed at run time' "$tmp/e4" || fail "RAPID gap: $(cat "$tmp/e4")"
"$pa10cal" filter --calibration "$tmp/ic.json" --program "$mod" --out "$tmp/f.mod" --allow-partial > "$tmp/o5" 2> "$tmp/e5" || fail "RAPID: $(cat "$tmp/e5")"
grep -q '^filter: 5 targets (4 poses, 1 joint lists): 5 corrected, 0 refused, 1 computed at run time$' "$tmp/o5" || fail "RAPID summary: $(cat "$tmp/o5")"
changed=$(diff "$mod" "$tmp/f.mod" | grep -c '^>' || true)
[ "$changed" -eq 5 ] || fail "RAPID: $changed lines changed, not the 5 targets' lines"
# KRL on a KR 6 calibration: the .src and its .dat; without the controller's $config.dat the
# XHOME move (its tool from FHOME, declared there) and the computed XP2:{X -50} are named;
# --tcp stands for TOOL_DATA[1]; the .dat is written beside --out, 5 points' lines change there
# and the inline axis point's in the .src.
krl="$src/programs/kr6_pick.src"
calibration "$src/robots/kr6r900sixx.yaml" "$tmp/kc.json"
mkdir -p "$tmp/kout"
if "$pa10cal" filter --calibration "$tmp/kc.json" --program "$krl" --out "$tmp/kout/kr6_pick.src" --tcp 0.12,0,0,0,0,0 > /dev/null 2> "$tmp/e6"; then
  fail "KRL: computed targets passed"
fi
grep -q 'kr6_pick.src:25: PTP: its tool is set by FDAT_ACT = FHOME (line 22), which no file read declares' "$tmp/e6" || fail "KRL gap: $(cat "$tmp/e6")"
grep -q 'kr6_pick.src:44: LIN: its target `XP2:{X -50}` is computed at run time' "$tmp/e6" || fail "KRL gap: $(cat "$tmp/e6")"
"$pa10cal" filter --calibration "$tmp/kc.json" --program "$krl" --out "$tmp/kout/kr6_pick.src" --tcp 0.12,0,0,0,0,0 --allow-partial \
  --report "$tmp/kr.csv" > "$tmp/o7" 2> "$tmp/e7" || fail "KRL: $(cat "$tmp/e7")"
grep -q '^filter: 6 targets (5 poses, 1 joint lists): 6 corrected, 0 refused, 2 computed at run time$' "$tmp/o7" || fail "KRL summary: $(cat "$tmp/o7")"
[ "$(diff "$src/programs/kr6_pick.dat" "$tmp/kout/kr6_pick.dat" | grep -c '^>' || true)" -eq 5 ] || fail "KRL: the .dat's changed lines"
[ "$(diff "$krl" "$tmp/kout/kr6_pick.src" | grep -c '^>' || true)" -eq 1 ] || fail "KRL: the .src's changed lines"
grep -q '^14,pose,XP1,PTP,ok,.*kr6_pick.dat$' "$tmp/kr.csv" || fail "KRL report: $(cat "$tmp/kr.csv")"
cp "$krl" "$src/programs/kr6_pick.dat" "$tmp/"
if "$pa10cal" filter --calibration "$tmp/kc.json" --program "$tmp/kr6_pick.src" --out "$tmp/kr6_pick.src" --allow-partial 2> "$tmp/e8"; then
  fail "KRL: --out = --program accepted"
fi
# INFORM on the real Motoman right arm (data/, a geometric calibration): the job's P001 and IMOV
# named at their lines; a pulse position needs the controller's pulses per degree; with them,
# --tcp for its tool file 1 and --frame for its user frame 1, exactly the 5 positions' lines
# change and the CR LF line ends stay.
jbi="$src/programs/motoman_pick.jbi"
"$pa10cal" calibrate --robot "$src/robots/motoman-right.yaml" --measurements "$src/data/motoman-right-leica/measurements.csv" \
  --method geometric --out "$tmp/mc.json" > /dev/null 2>&1 || fail "calibrate the Motoman right arm"
if "$pa10cal" filter --calibration "$tmp/mc.json" --program "$jbi" --out "$tmp/f.jbi" --tcp 0,0,0.1,0,0,0 --frame 0.1,0,0,0,0,0 \
  --allow-partial 2> "$tmp/e9"; then fail "INFORM: a pulse position without --pulses-per-degree passed"; fi
grep -q 'motoman_pick.jbi:8: MOVJ: a pulse position: give the controller.s pulses per degree' "$tmp/e9" || fail "INFORM pulses: $(cat "$tmp/e9")"
if "$pa10cal" filter --calibration "$tmp/mc.json" --program "$jbi" --out "$tmp/f.jbi" --tcp 0,0,0.1,0,0,0 --frame 0.1,0,0,0,0,0 \
  --pulses-per-degree 1341,1341,1092,775,775,443 > /dev/null 2> "$tmp/e10"; then fail "INFORM: the computed targets passed"; fi
grep -q 'motoman_pick.jbi:35: MOVJ: its target `P001` is not one of the job.s positions' "$tmp/e10" || fail "INFORM gap: $(cat "$tmp/e10")"
grep -q 'motoman_pick.jbi:39: IMOV: a relative motion' "$tmp/e10" || fail "INFORM gap: $(cat "$tmp/e10")"
"$pa10cal" filter --calibration "$tmp/mc.json" --program "$jbi" --out "$tmp/f.jbi" --tcp 0,0,0.1,0,0,0 --frame 0.1,0,0,0,0,0 \
  --pulses-per-degree 1341,1341,1092,775,775,443 --allow-partial > "$tmp/o11" 2> "$tmp/e11" || fail "INFORM: $(cat "$tmp/e11")"
grep -q '^filter: 5 targets (4 poses, 1 joint lists): 5 corrected, 0 refused, 2 computed at run time$' "$tmp/o11" || fail "INFORM summary: $(cat "$tmp/o11")"
[ "$(diff "$jbi" "$tmp/f.jbi" | grep -c '^>' || true)" -eq 5 ] || fail "INFORM: the changed lines"
[ "$(grep -c $'\r$' "$tmp/f.jbi")" -eq "$(wc -l < "$jbi")" ] || fail "INFORM: the CR LF line ends"
echo "PASS: filter: URScript 7 targets, RAPID 5, KRL 6 and INFORM 5 corrected, the computed ones named and stopping, only the targets' lines changed"
