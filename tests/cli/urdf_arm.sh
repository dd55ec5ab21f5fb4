#!/usr/bin/env bash
# A public URDF nobody here wrote (robots/public/panda.urdf: its q = 0 is outside joint 4's
# limits), end to end with no description written by hand: the demo chooses a working posture
# and box and says so, calibrates, ships a model within 0.05 mm on Trial 1, draws Fig. 13 in the
# arm's own box; `correct` with its calibration gives status 0 on every target of its grid.
# Then what a user gets wrong: a posture outside the limits or singular, a xacro file; and
# .URDF / .xml names. Usage: urdf_arm.sh PA10CAL SOURCE_DIR
set -euo pipefail
pa10cal=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
urdf="$src/robots/public/panda.urdf"
links=(--base-link panda_link0 --tip-link panda_link8)

"$pa10cal" demo --robot "$urdf" "${links[@]}" --sim-pace 0 --iso-cycles 3 --out-dir "$tmp/r" > "$tmp/demo.log" 2>&1 \
  || fail "demo: $(tail -5 "$tmp/demo.log")"
log="$tmp/demo.log"
line=$(grep 'a URDF has no reference posture: chose --reference-posture' "$log") || fail "the chosen posture is not said: $(head -3 "$log")"
side=$(sed -n 's/.*base frame; \([0-9]*\) x \([0-9]*\) x \([0-9]*\) mm.*/\1 \2 \3/p' <<<"$line")
awk -v s="$side" 'BEGIN { split(s, a, " "); exit !(a[1] >= 300 && a[2] >= 300 && a[3] >= 300) }' || fail "working box $side mm, not 300 a side"
grep -q '^demo: panda (7 joints), working box' "$log" || fail "the demo does not name the arm: $(grep '^demo:' "$log" | head -1)"
shipped=$(sed -n 's/^demo: cross-validation ships \([a-z0-9_]*\) .*/\1/p' "$log")
[ -n "$shipped" ] || fail "no shipped method"
nominal=$(awk '$1 == "nominal" {print $2; exit}' "$log")
shipped_mm=$(awk -v m="$shipped" '$1 == m {print $2; exit}' "$log")
awk -v s="$shipped_mm" -v n="$nominal" 'BEGIN { exit !(s <= 0.05 && n > 1) }' || fail "trial 1: nominal $nominal mm, shipped ($shipped) $shipped_mm mm"
[ -s "$tmp/r/fig13.png" ] || fail "no Fig. 13"
# Fig. 13's axes are the arm's box (the chosen one), not the PA10's 300..700 mm.
if grep -q 'xrange \[300:700\]' "$tmp/r/fig12_13.gp"; then fail "Fig. 13 drawn in the PA10's box"; fi

# panda_link8 lies on joint 7's axis: the demo's reflector went 50 mm off it, along the flange's x
# (the axis is its z), and the demo said so.
grep -q "sits on joint 7's axis, which no campaign can calibrate; here it is 50 mm off that axis, at (50.0, 0.0, 107.0) mm" "$log" \
  || fail "the demo's reflector move is not said: $(grep '^robot:' "$log" | head -2)"
# points lays its sets in the arm's box (the chosen one, for the demo's reflector), not in the PA10's.
"$pa10cal" points --robot "$urdf" "${links[@]}" --reflector-in-tip 0.05,0,0 --set grid --frame base --out "$tmp/grid_base.csv" 2> /dev/null || fail "points on the URDF"
span=$(awk -F, '/^#/ || NR == 1 { next } { if (n++ == 0 || $1 < lo) lo = $1; if (n == 1 || $1 > hi) hi = $1 } END { printf "%.0f", hi - lo }' "$tmp/grid_base.csv")
[ "$span" -eq "${side%% *}" ] || fail "points: grid spans $span mm in x, the chosen box ${side%% *} mm"

# correct with the URDF-imported calibration: every target of its own grid gets status 0.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print "x_mm,y_mm,z_mm"; next }
         { print $c["x_mm"] "," $c["y_mm"] "," $c["z_mm"] }' "$tmp/r/grid_measurements.csv" > "$tmp/targets.csv"
"$pa10cal" correct --calibration "$tmp/r/calibration_$shipped.json" --targets "$tmp/targets.csv" --out "$tmp/q.csv" > "$tmp/correct.log" 2>&1 \
  || fail "correct: $(tail -3 "$tmp/correct.log")"
bad=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "status") s = i; next } $s != 0 { n++ } END { print n + 0 }' "$tmp/q.csv")
rows=$(($(wc -l < "$tmp/q.csv") - 1))
[ "$rows" -eq 100 ] && [ "$bad" -eq 0 ] || fail "correct: $bad of $rows grid targets without status 0"

# A posture outside the limits names the joint; a singular one says which joint to move.
if "$pa10cal" fk --robot "$urdf" "${links[@]}" --reference-posture 0,0,0,0,0,0,0 --joints "$tmp/q.csv" --out "$tmp/p.csv" 2> "$tmp/e1"; then
  fail "a posture outside the limits was accepted"
fi
grep -q 'joint 4 (panda_joint4) = 0 rad is outside its limits' "$tmp/e1" || fail "limits message: $(cat "$tmp/e1")"
iiwa="$src/robots/public/iiwa14.urdf"
if "$pa10cal" fk --robot "$iiwa" --base-link iiwa_link_0 --tip-link iiwa_link_ee --reference-posture 0,0,0,0,0,0,0 \
    --joints "$tmp/q.csv" --out "$tmp/p.csv" 2> "$tmp/e2"; then
  fail "a singular posture was accepted"
fi
grep -q 'singular posture.*moving joint [0-9]' "$tmp/e2" || fail "singularity message: $(cat "$tmp/e2")"
if "$pa10cal" fk --robot "$urdf" "${links[@]}" --reference-posture 0,0 --joints "$tmp/q.csv" 2> "$tmp/e3"; then fail "2 values for 7 joints accepted"; fi
grep -q -- '--reference-posture: 2 values for the 7 joints' "$tmp/e3" || fail "count message: $(cat "$tmp/e3")"

# .URDF and .xml are URDFs; a xacro file is named as one, with the way out.
cp "$urdf" "$tmp/PANDA.URDF"
cp "$urdf" "$tmp/panda.xml"
head -8 "$tmp/q.csv" | cut -d, -f1-7 > "$tmp/q7.csv"
for f in "$tmp/PANDA.URDF" "$tmp/panda.xml"; do
  "$pa10cal" fk --robot "$f" "${links[@]}" --joints "$tmp/q7.csv" --out "$tmp/p.csv" 2> "$tmp/e4" || fail "$f: $(cat "$tmp/e4")"
done
printf '<?xml version="1.0"?>\n<robot name="a" xmlns:xacro="http://www.ros.org/wiki/xacro">\n<xacro:include filename="b.xacro"/>\n</robot>\n' > "$tmp/arm.urdf.xacro"
cp "$tmp/arm.urdf.xacro" "$tmp/arm.urdf"
for f in "$tmp/arm.urdf.xacro" "$tmp/arm.urdf"; do
  if "$pa10cal" fk --robot "$f" --joints "$tmp/q7.csv" 2> "$tmp/e5"; then fail "$f: a xacro file was accepted"; fi
  grep -q 'a xacro file; pa10cal reads URDF. Expand it first' "$tmp/e5" || fail "xacro message: $(cat "$tmp/e5")"
done
# A URDF xacro wrote keeps its namespace, and often a macro call or a ${...} in a comment
# (example-robot-data's Talos, TIAGo, PR2): it is a URDF, and is read.
# (panda.urdf declares xmlns:xacro already.)
sed -e '0,/<link /s|<link |<!-- <xacro:property name="M_PI" value="${pi}"/> --><link |' "$urdf" > "$tmp/expanded.urdf"
grep -q '<!-- <xacro:property' "$tmp/expanded.urdf" || fail "the expanded URDF's comment was not written"
"$pa10cal" fk --robot "$tmp/expanded.urdf" "${links[@]}" --joints "$tmp/q7.csv" --out "$tmp/p_x.csv" 2> "$tmp/e8" || fail "an expanded URDF with xacro in a comment: $(cat "$tmp/e8")"
# No --base-link: the error names the root and the chains' ends.
if "$pa10cal" fk --robot "$urdf" --joints "$tmp/q7.csv" 2> "$tmp/e9"; then fail "a URDF without --base-link was accepted"; fi
grep -q -- "--base-link.*missing.*the root is 'panda_link0'.*moving joints" "$tmp/e9" || fail "missing base link message: $(cat "$tmp/e9")"
# describe: the YAML of the URDF chain loads as --robot and has the URDF's FK (and its posture).
"$pa10cal" describe --robot "$urdf" "${links[@]}" --out "$tmp/panda.yaml" > /dev/null 2> "$tmp/e6" || fail "describe: $(cat "$tmp/e6")"
grep -q '^#  - tolerances' "$tmp/panda.yaml" || fail "describe: no guidance for what to complete"
"$pa10cal" fk --robot "$tmp/panda.yaml" --joints "$tmp/q7.csv" --out "$tmp/p_yaml.csv" 2> "$tmp/e7" || fail "fk on the described YAML: $(cat "$tmp/e7")"
"$pa10cal" fk --robot "$urdf" "${links[@]}" --joints "$tmp/q7.csv" --out "$tmp/p_urdf.csv" 2> /dev/null
paste -d, <(grep -v '^#' "$tmp/p_yaml.csv") <(grep -v '^#' "$tmp/p_urdf.csv") | awk -F, 'NR > 1 { for (i = 1; i <= 3; i++) { d = $i - $(i + 3); if (d < 0) d = -d; if (d > 1e-9) bad = 1 } }
  END { exit bad }' || fail "describe's YAML and the URDF disagree in fk"
echo "PASS: panda.urdf demo: box $side mm, trial 1 nominal $nominal mm, shipped $shipped $shipped_mm mm; correct: 100/100 status 0"
