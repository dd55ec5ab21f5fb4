# Sourced by run_vcan_tests.sh (uses its CYCLE, T, ok/ko, scenario). A campaign over vcan0 with the
# controller emulator and the tracker emulator as separate processes (the tracker learns the
# joint angles from the controller's feedback frames), both killed at a random point and
# restarted, then `--resume`: the file holds every point exactly once, equal to an uninterrupted
# run's within tracker noise. With CAMPAIGN_TOOL (a tool file) the tracker emulator carries it and
# the campaign measures each of its reflectors (or its 6-DoF probe) at every point: every
# (point, reflector) once.
TRK=$B/vcan/pa10-tracker-emulator
CAMPAIGN_POINTS=10
CAMPAIGN_TOOL=
CAMPAIGN_SMRS=0
CAMPAIGN_DRIFT=0

start_rig() {  # $1 dir, $2 tag
  chrt -f 30 "$EMU" --cycle-us "$CYCLE" --can vcan0 --state-file "$1/emu-$2.state" > "$1/emu-$2.log" 2>&1 &
  RIG_EMU=$!
  "$TRK" --can vcan0 --port 0 --seed 5 ${CAMPAIGN_TOOL:+--tool "$CAMPAIGN_TOOL"} > "$1/trk-$2.log" 2>&1 &
  RIG_TRK=$!
  local i
  for i in $(seq 50); do
    PORT=$(sed -n 's/.*tcp 127.0.0.1:\([0-9]*\).*/\1/p' "$1/trk-$2.log")
    [ -n "$PORT" ] && break
    sleep 0.1
  done
  sleep 0.2
}
kill_rig() { kill -"${1:-TERM}" "$RIG_EMU" "$RIG_TRK" 2>/dev/null; wait "$RIG_EMU" "$RIG_TRK" 2>/dev/null; }
campaign() {  # $1 dir, $2 out csv, extra args
  local d=$1 out=$2
  shift 2
  chrt -f 20 "$PA10CAL" campaign --can vcan0 --cycle-us "$CYCLE" --tracker "tcp://127.0.0.1:$PORT" --targets "$d/points.csv" \
    --frame tracker --max-velocity 0.5 ${CAMPAIGN_TOOL:+--tool "$CAMPAIGN_TOOL"} --drift-check-every "$CAMPAIGN_DRIFT" --out "$out" "$@"
}
# The campaign's fault message carries the worst gap between its cycles; > 3 cycles = a stall.
campaign_stalled() {  # $1 log
  local g
  g=$(sed -n 's/.*worst gap between cycles \([0-9]*\)\.[0-9]* ms.*/\1/p' "$1" | tail -1)
  [ -n "$g" ] && [ $((g * 1000)) -gt $((3 * CYCLE)) ] && { echo "campaign not scheduled for ${g} ms"; return 0; }
  return 1
}

campaign_resume() {
  local d=$1 rc
  "$PA10CAL" points --set grid --frame tracker --out "$d/grid.csv" > /dev/null
  { grep -v '^#' "$d/grid.csv" | head -n $((CAMPAIGN_POINTS + 1)); } > "$d/points.csv"
  # Uninterrupted reference.
  start_rig "$d" ref
  campaign "$d" "$d/full.csv" > "$d/full.log" 2>&1
  rc=$?
  kill_rig
  cat "$d/full.log"
  if [ $rc -ne 0 ] && campaign_stalled "$d/full.log" > "$d/stall"; then return 2; fi
  [ $rc -eq 0 ] || { ko "uninterrupted campaign exited $rc"; return 1; }
  # Interrupted: both emulators killed (SIGKILL) at a random time, seeded and printed.
  local seed=${PA10_VCAN_SEED:-$RANDOM}
  local ms=$((8000 + (seed * 7919) % 9000))  # 8-17 s of a ~20 s campaign
  echo "campaign: emulators killed after ${ms} ms (seed $seed)"
  start_rig "$d" cut
  campaign "$d" "$d/cut.csv" > "$d/cut.log" 2>&1 &
  local cp=$!
  sleep "$((ms / 1000)).$(printf '%03d' $((ms % 1000)))"
  kill_rig KILL
  wait "$cp"
  rc=$?
  cat "$d/cut.log"
  local before
  before=$(grep -c '^[0-9]' "$d/cut.csv" 2>/dev/null || true)
  before=${before:-0}
  echo "campaign: $before points in the file when the emulators died (campaign exit $rc)"
  [ $rc -ne 0 ] || echo "campaign: finished before the kill"
  # Resume on a fresh controller and tracker; a measured stall ends a resume like any other
  # interruption, and it is resumed again (at most 3 times).
  local k
  for k in 1 2 3 4; do
    start_rig "$d" "resume$k"
    campaign "$d" "$d/cut.csv" --resume > "$d/resume$k.log" 2>&1
    rc=$?
    kill_rig
    cat "$d/resume$k.log"
    [ $rc -eq 0 ] && break
    if campaign_stalled "$d/resume$k.log" > "$d/stall"; then
      echo "REPEAT: resume $k interrupted by a stall ($(cat "$d/stall")); resuming again"
      repeats=$((repeats + 1))
      continue
    fi
    break
  done
  [ $rc -eq 0 ] || { ko "resumed campaign exited $rc"; return 1; }
  # Every point exactly once, and equal to the reference within tracker noise.
  if /usr/bin/python3 - "$d/full.csv" "$d/cut.csv" "$CAMPAIGN_POINTS" "$CAMPAIGN_SMRS" <<'PY'; then
import csv, math, sys
def rows(p):
    with open(p) as f:
        r = [x for x in csv.DictReader(l for l in f if not l.startswith('#'))]
    return r
def key(x):
    return (int(float(x['point_id'])), int(float(x.get('smr') or 0)))
full, cut, n = rows(sys.argv[1]), rows(sys.argv[2]), int(sys.argv[3])
# Drift checks (point ids < 0): each (check, reflector) once; the resumed file has its own checks.
checks = [key(x) for x in cut if x.get('drift_check') == '1']
if len(set(checks)) != len(checks):
    print(f"  drift checks measured twice: {sorted(checks)}"); sys.exit(1)
if any(k[0] >= 0 for k in checks) or any(key(x)[0] < 0 for x in cut if x.get('drift_check') != '1'):
    print("  drift-check rows and point ids disagree"); sys.exit(1)
if checks:
    print(f"  {len(checks)} drift-check rows, ids {sorted(set(k[0] for k in checks))}")
full = [x for x in full if x.get('drift_check') != '1']
cut = [x for x in cut if x.get('drift_check') != '1']
smrs = [int(s) for s in sys.argv[4].split(',')]
keys = [key(x) for x in cut]
want = sorted((i, s) for i in range(n) for s in smrs)
ok = True
if sorted(keys) != want:
    print(f"  (point, reflector) in the resumed file: {sorted(keys)} (want each of {len(want)} once)"); ok = False
ref = {key(x): x for x in full}
worst = worst_rot = 0.0
for x in cut:
    r = ref[key(x)]
    d = sum((float(x[c]) - float(r[c])) ** 2 for c in ('x_mm', 'y_mm', 'z_mm')) ** 0.5
    worst = max(worst, d)
    if 'qw' in x:
        dot = abs(sum(float(x[c]) * float(r[c]) for c in ('qw', 'qx', 'qy', 'qz')))
        worst_rot = max(worst_rot, 2 * math.acos(min(1.0, dot)))
print(f"  {len(cut)} rows, (point, reflector) unique: {len(set(keys)) == len(keys)}; largest difference to the uninterrupted run "
      f"{worst * 1000:.1f} um" + (f", {worst_rot * 1000:.3f} mrad" if 'qw' in cut[0] else ""))
sys.exit(0 if ok and worst < 0.05 and worst_rot < 1e-3 else 1)
PY
    local label=""
    [ -n "$CAMPAIGN_TOOL" ] && label=" with $(basename "$CAMPAIGN_TOOL")"
    [ "$CAMPAIGN_DRIFT" != 0 ] && label="$label and drift checks every $CAMPAIGN_DRIFT points"
    ok "campaign$label killed after $before rows and resumed: every reading once, equal within noise"
  else
    ko "campaign kill/resume comparison"
    return 1
  fi
  return 0
}

# The same with a tool: three reflectors per point, then a 6-DoF probe.
campaign_resume_smr3() {
  CAMPAIGN_TOOL=$SRC/robots/tools/pa10-three-smr.yaml CAMPAIGN_SMRS=0,1,2 CAMPAIGN_POINTS=8 CAMPAIGN_DRIFT=3 campaign_resume "$@"
}
campaign_resume_tmac() {
  CAMPAIGN_TOOL=$SRC/robots/tools/pa10-tmac.yaml CAMPAIGN_SMRS=0 CAMPAIGN_POINTS=8 campaign_resume "$@"
}
