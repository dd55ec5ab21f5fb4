#!/usr/bin/env bash
# validate and restation on the CLI, on the twin (issue 37): a new campaign read by a tracker set
# up 2 m away and turned 30 degrees, a re-stationed calibration that correct and predict use, a
# joint whose zero moved, and the errors. Usage: validate_cli.sh PA10CAL GENERATED_DIR
set -euo pipefail
pa10cal=$1 gen=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cal=$gen/calibration_residual.json
# A new campaign of the same grid (another noise seed), the tracker moved; and one where joint
# 2's zero moved by 0.5 mrad after the calibration (the arm went to q2 + 0.5 mrad, the file says q2).
"$pa10cal" simulate --joints "$gen/grid_q.csv" --seed 7 --out "$tmp/new.csv"
python3 - "$gen/grid_q.csv" "$tmp/q2.csv" <<'PY'
import csv, sys
rows = list(csv.reader(l for l in open(sys.argv[1]) if not l.startswith("#")))
with open(sys.argv[2], "w") as f:
    f.write(",".join(rows[0]) + "\n")
    for r in rows[1:]:
        r[1] = repr(float(r[1]) + 0.5e-3)
        f.write(",".join(r) + "\n")
PY
"$pa10cal" simulate --joints "$tmp/q2.csv" --seed 7 --out "$tmp/q2m.csv"
python3 - "$tmp" <<'PY'
import csv, math, sys
d = sys.argv[1]
a = math.radians(30); c, s = math.cos(a), math.sin(a)
def move(x, y, z):  # about z by 30 degrees, then 2 m along (0.6, -0.8, 0)
    return c * x - s * y + 1200.0, s * x + c * y - 1600.0, z
def write(src, dst):
    rows = list(csv.DictReader(l for l in open(src) if not l.startswith("#")))
    with open(dst, "w") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            r["x_mm"], r["y_mm"], r["z_mm"] = (repr(v) for v in move(float(r["x_mm"]), float(r["y_mm"]), float(r["z_mm"])))
            w.writerow(r)
write(d + "/new.csv", d + "/moved.csv")
write(d + "/q2m.csv", d + "/q2moved.csv")
PY
python3 - "$tmp/q2moved.csv" "$gen/grid_q.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
q = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
with open(sys.argv[1], "w") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    for r, c in zip(rows, q):
        r["q2_rad"] = c["q2_rad"]  # the commanded joints, as the controller logs them
        w.writerow(r)
PY
# validate: the station found, the errors, the page, the per-pose file; nothing named.
"$pa10cal" validate --calibration "$cal" --measurements "$tmp/moved.csv" --out "$tmp/poses.csv" --out-dir "$tmp/report" \
  > "$tmp/v.log" 2> "$tmp/v.err" || fail "validate: $(cat "$tmp/v.err")"
grep -Eq "station \(rigid, on 100 poses\): moved (1999\.9|2000\.0)[0-9]* mm, turned (29\.99|30\.00)" "$tmp/v.log" || fail "station: $(cat "$tmp/v.log")"
grep -q "error of 100 poses (each with a station fitted on the others)" "$tmp/v.log" || fail "errors: $(cat "$tmp/v.log")"
grep -q "none: the arm matches its calibration" "$tmp/v.log" || fail "a change named on an unchanged arm: $(cat "$tmp/v.log")"
grep -q "<svg" "$tmp/report/validation.html" || fail "no map in the page"
[ "$(grep -vc '^#' "$tmp/poses.csv")" = 101 ] || fail "per-pose CSV: $(head -3 "$tmp/poses.csv")"
mean=$(sed -n 's/.*: mean \([0-9.]*\) mm, median.*/\1/p' "$tmp/v.log")
python3 -c "import sys; m = float('$mean'); sys.exit(0 if 0.005 < m < 0.5 else 1)" || fail "mean error $mean mm"
# --max-mm: exit 2 and say why.
set +e
"$pa10cal" validate --calibration "$cal" --measurements "$tmp/moved.csv" --max-mm 0.001 --no-changes > /dev/null 2> "$tmp/max.err"
rc=$?
set -e
[ "$rc" = 2 ] || fail "--max-mm 0.001 exited $rc"
grep -q "the mean error .* exceeds --max-mm 0.0010" "$tmp/max.err" || fail "--max-mm message: $(cat "$tmp/max.err")"
# Registered on 6 poses: the others evaluated.
"$pa10cal" validate --calibration "$cal" --measurements "$tmp/moved.csv" --register-on 6 --no-changes > "$tmp/v6.log"
grep -q "error of 94 poses (the poses that did not fit the station)" "$tmp/v6.log" || fail "register-on 6: $(cat "$tmp/v6.log")"
# Joint 2's zero moved: named, with its size.
"$pa10cal" validate --calibration "$cal" --measurements "$tmp/q2moved.csv" > "$tmp/q2.log" || fail "validate q2"
line=$(grep "joint 2 .* zero .* dq2" "$tmp/q2.log" | head -1) || fail "joint 2 not named: $(cat "$tmp/q2.log")"
size=$(sed -n 's/.* dq2 +\([0-9.]*\) +- .*/\1/p' <<<"$line")
python3 -c "import sys; sys.exit(0 if abs(float('$size') / 0.5 - 1) < 0.1 else 1)" || fail "joint 2's change $size mrad, not 0.5: $line"
# restation on 6 poses, then predict and correct at the new station.
{ head -1 "$tmp/moved.csv"; sed -n '2p;20p;40p;60p;80p;101p' "$tmp/moved.csv"; } > "$tmp/six.csv"
"$pa10cal" restation --calibration "$cal" --measurements "$tmp/six.csv" --out "$tmp/new.json" > "$tmp/r.log" || fail "restation: $(cat "$tmp/r.log")"
grep -q "restation: 6 poses" "$tmp/r.log" || fail "restation output: $(cat "$tmp/r.log")"
python3 -c "import json; s = json.load(open('$tmp/new.json'))['fit']['station']; assert s['poses'] == 6 and s['sigma_max_mm'] > 0, s"
"$pa10cal" predict --calibration "$tmp/new.json" --joints "$gen/grid_q.csv" --out "$tmp/pred.csv" 2> /dev/null
python3 - "$tmp/pred.csv" "$tmp/moved.csv" <<'PY' || fail "predictions at the new station far from its readings"
import csv, math, sys
p = list(csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#")))
m = list(csv.DictReader(l for l in open(sys.argv[2]) if not l.startswith("#")))
e = [math.dist([float(a[k]) for k in ("x_mm", "y_mm", "z_mm")], [float(b[k]) for k in ("x_mm", "y_mm", "z_mm")]) for a, b in zip(p, m)]
assert sum(e) / len(e) < 0.2, sum(e) / len(e)
PY
"$pa10cal" validate --calibration "$tmp/new.json" --measurements "$tmp/moved.csv" --register none --no-changes > "$tmp/vn.log"
grep -q "station: none" "$tmp/vn.log" || fail "register none: $(cat "$tmp/vn.log")"
cut -d, -f8-10 "$tmp/moved.csv" > "$tmp/targets.csv"
"$pa10cal" correct --calibration "$tmp/new.json" --targets "$tmp/targets.csv" --out "$tmp/cq.csv" 2> "$tmp/cq.err" || fail "correct at the new station: $(cat "$tmp/cq.err")"
# Errors: too few poses, a registration file naming a pose that is not there.
{ head -1 "$tmp/moved.csv"; sed -n '2,3p' "$tmp/moved.csv"; } > "$tmp/two.csv"
if "$pa10cal" restation --calibration "$cal" --measurements "$tmp/two.csv" --out "$tmp/bad.json" 2> "$tmp/e1.log"; then fail "2 poses accepted"; fi
grep -q "at least 3 poses" "$tmp/e1.log" || fail "unclear error: $(cat "$tmp/e1.log")"
[ ! -e "$tmp/bad.json" ] || fail "a file was written for a refused station"
printf 'row\n500\n' > "$tmp/rows.csv"
if "$pa10cal" validate --calibration "$cal" --measurements "$tmp/moved.csv" --register-on "$tmp/rows.csv" 2> "$tmp/e2.log"; then fail "row 500 accepted"; fi
grep -q "rows.csv:2: no measurement with row 500" "$tmp/e2.log" || fail "unclear error: $(cat "$tmp/e2.log")"
echo "validate (station, errors, page, --max-mm, --register-on, joint 2's zero named), restation (predict, correct), errors named"
